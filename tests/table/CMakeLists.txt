# Tests of the robot description and the table stage: URDF and servo-map loading, rad <-> servo units,
# keyframe compilation through the shared writer, reading back through gt_table_open, and the export
# of what gt_interp_sample plays.
if(DEFINED GAIT_BIOLOID_MODEL_DIR)
  set(test_model_dir "${GAIT_BIOLOID_MODEL_DIR}")
else()
  set(test_model_dir "${PROJECT_SOURCE_DIR}/models/bioloid_typea")
endif()

add_executable(test_table test_robot_model.cpp test_robot.cpp test_servo_map.cpp test_table_compile.cpp test_table_read.cpp test_export.cpp)
target_link_libraries(test_table PRIVATE gait_table gait_retarget gait_motion gait_robot gait_common gait_shared
                                         GTest::gtest_main gait_host_warnings)
target_compile_definitions(test_table PRIVATE
  GAIT_MODEL_DIR="${test_model_dir}"
  GAIT_TEST_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work")
include(GoogleTest)
gtest_discover_tests(test_table)
