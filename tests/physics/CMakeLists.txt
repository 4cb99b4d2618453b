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
# The robust walk's test filters for a minute (several under the sanitizers): a test of its own, labelled
# slow-filter, which the host suite runs and the sanitizer preset leaves out (CMakePresets.json).
set(slow_filter_test "CheckCommand.RobustBuiltinWalkWalksAndItsPostureWeightsMatter")
gtest_discover_tests(test_physics TEST_PREFIX "physics." DISCOVERY_TIMEOUT 60 TEST_FILTER "-${slow_filter_test}")
add_test(NAME physics.${slow_filter_test} COMMAND test_physics --gtest_filter=${slow_filter_test})
set_tests_properties(physics.${slow_filter_test} PROPERTIES LABELS slow-filter TIMEOUT 600)

if(NOT DEFINED GAIT_VENV_PYTHON)
  set(GAIT_VENV_PYTHON "${CMAKE_SOURCE_DIR}/.venv/bin/python")
endif()
# The digital twin driven by the real PyPI dynamixel-sdk over its pseudo-terminal.
add_test(NAME physics.twin.dynamixel_sdk
         COMMAND "${GAIT_VENV_PYTHON}" -m pytest -q -p no:cacheprovider "${CMAKE_CURRENT_SOURCE_DIR}/test_twin_sdk.py")
set_tests_properties(physics.twin.dynamixel_sdk PROPERTIES
  ENVIRONMENT "GAITC_PROGRAM=$<TARGET_FILE:gaitc>;GAIT_STOCK_MTN=${GAIT_REFERENCE_DIR}/data/roboplus/bio_prm_soccertypea_en.mtn;PYTHONDONTWRITEBYTECODE=1"
  TIMEOUT 120)
