# Tests of the roboplus stage: the .mtn reader on both stock files and on broken ones, the engine model's
# schedule against ticks computed by hand, the table fitted to it as gt_interp_sample plays it, and the
# stock poses against the URDF's joint limits.
add_executable(test_roboplus test_mtn_reader.cpp test_action_engine.cpp test_stock_poses.cpp)
target_link_libraries(test_roboplus PRIVATE gait_roboplus gait_table gait_robot gait_common gait_shared
                                           GTest::gtest_main gait_host_warnings)
target_compile_definitions(test_roboplus PRIVATE
  GAIT_REFERENCE_DIR="${GAIT_REFERENCE_DIR}"
  GAIT_BIOLOID_URDF="${GAIT_BIOLOID_URDF}"
  "GAIT_BIOLOID_SERVO_MAP=\"${GAIT_BIOLOID_MODEL_DIR}/servo_map.csv\"")
include(GoogleTest)
gtest_discover_tests(test_roboplus TEST_PREFIX "roboplus.")
