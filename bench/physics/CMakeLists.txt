# The physics check's benchmark (not a test): simulated seconds per wall second, open loop.
add_executable(bench_physics bench_physics.cpp)
target_link_libraries(bench_physics PRIVATE gait_physics gait_roboplus gait_table gait_robot gait_host_warnings)
target_compile_definitions(bench_physics PRIVATE "GAIT_BIOLOID_URDF=\"${GAIT_BIOLOID_URDF}\""
                                                 "GAIT_BIOLOID_SERVO_MAP=\"${GAIT_BIOLOID_MODEL_DIR}/servo_map.csv\""
                                                 "GAIT_REFERENCE_DIR=\"${GAIT_REFERENCE_DIR}\"")
