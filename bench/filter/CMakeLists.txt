# The dynamics filter's benchmark (not a test): one step with 96 variables and 25 collocation points.
add_executable(bench_filter bench_filter.cpp)
target_link_libraries(bench_filter PRIVATE gait_filter gait_motion gait_retarget gait_robot gait_host_warnings)
target_compile_definitions(bench_filter PRIVATE "GAIT_BIOLOID_URDF=\"${GAIT_BIOLOID_URDF}\""
                                                "GAIT_BIOLOID_SERVO_MAP=\"${GAIT_BIOLOID_MODEL_DIR}/servo_map.csv\"")
