# Tests of the gaitc command line, run as a separate process the way a user runs it: exit codes, the
# one-line errors, no partial output files, --help everywhere, the built-in demo and its determinism.
add_executable(test_gaitc test_gaitc_cli.cpp test_gaitc_robot.cpp test_gaitc_import_mtn.cpp)
target_link_libraries(test_gaitc PRIVATE gait_table gait_common GTest::gtest_main gait_host_warnings)
add_dependencies(test_gaitc gaitc)
target_compile_definitions(test_gaitc PRIVATE
  GAIT_PROJECT_VERSION="${PROJECT_VERSION}"
  GAITC_PATH="$<TARGET_FILE:gaitc>"
  GAIT_REFERENCE_DIR="${GAIT_REFERENCE_DIR}"
  GAIT_BIOLOID_URDF="${GAIT_BIOLOID_URDF}"
  "GAIT_BIOLOID_SERVO_MAP=\"${GAIT_BIOLOID_MODEL_DIR}/servo_map.csv\""
  GAIT_TEST_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work"
  # The Python gaitc plots its reports with (host/gaitc/CMakeLists.txt): the report tests expect the plots
  # exactly when it can import matplotlib.
  GAIT_PLOT_PYTHON="${GAIT_PLOT_PYTHON}")
include(GoogleTest)
gtest_discover_tests(test_gaitc)
# The default compile runs the dynamics filter, which takes minutes in the sanitizers' Debug build; there
# the CLI tests check the kinematic path and leave the full default compile to the host build.
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  target_compile_definitions(test_gaitc PRIVATE GAIT_SANITIZER_BUILD=1)
endif()


# gaitc dynamics against the library called directly, the standing-robot physics, the bad-input rules.
add_executable(test_gaitc_dynamics test_gaitc_dynamics.cpp)
target_link_libraries(test_gaitc_dynamics PRIVATE gait_dynamics gait_robot gait_common GTest::gtest_main gait_host_warnings)
add_dependencies(test_gaitc_dynamics gaitc)
target_compile_definitions(test_gaitc_dynamics PRIVATE
  GAITC_PATH="$<TARGET_FILE:gaitc>" GAIT_BIOLOID_URDF="${GAIT_BIOLOID_URDF}"
  "GAIT_BIOLOID_SERVO_MAP=\"${GAIT_BIOLOID_MODEL_DIR}/servo_map.csv\""
  GAIT_TEST_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work")
gtest_discover_tests(test_gaitc_dynamics)
