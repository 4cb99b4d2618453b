# Tests of the physics check: the Bullet multibody against the description's own kinematics and inverse
# dynamics, the AX-12A servo model on the joints, and the open-loop check's verdicts.
if(DEFINED GAIT_BIOLOID_MODEL_DIR)
  set(test_model_dir "${GAIT_BIOLOID_MODEL_DIR}")
else()
  set(test_model_dir "${PROJECT_SOURCE_DIR}/models/bioloid_typea")
endif()

add_executable(test_physics test_world.cpp test_servos.cpp test_check.cpp test_cross_check.cpp)
target_link_libraries(test_physics PRIVATE gait_physics gait_table gait_robot gait_dynamics gait_simbus gait_common
                                           GTest::gtest_main gait_host_warnings)
target_compile_definitions(test_physics PRIVATE
  GAIT_MODEL_DIR="${test_model_dir}"
  GAIT_REFERENCE_DIR="${GAIT_REFERENCE_DIR}"
  GAITC_PROGRAM="$<TARGET_FILE:gaitc>"
  GAIT_TEST_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work")
add_dependencies(test_physics gaitc)
include(GoogleTest)
gtest_discover_tests(test_physics TEST_PREFIX "physics." DISCOVERY_TIMEOUT 60)
