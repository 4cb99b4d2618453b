# host/dynamics tests. Pinocchio (PyPI `pin`, in the project venv) is the oracle: pinocchio_oracle.py runs
# first as a ctest fixture and writes reference values that test_dynamics_vs_pinocchio compares against.
include(GoogleTest)

set(DYNAMICS_ORACLE_FILE "${CMAKE_CURRENT_BINARY_DIR}/pinocchio_oracle.txt")
add_test(NAME dynamics.pinocchio_oracle
         COMMAND ${GAIT_VENV_PYTHON} "${CMAKE_CURRENT_SOURCE_DIR}/pinocchio_oracle.py" "${GAIT_BIOLOID_URDF}"
                 "${DYNAMICS_ORACLE_FILE}")
set_tests_properties(dynamics.pinocchio_oracle PROPERTIES FIXTURES_SETUP dynamics_oracle)

add_executable(test_dynamics_vs_pinocchio test_dynamics_vs_pinocchio.cpp)
target_link_libraries(test_dynamics_vs_pinocchio PRIVATE gait_dynamics gait_robot gait_host_warnings GTest::gtest_main)
target_compile_definitions(test_dynamics_vs_pinocchio PRIVATE GAIT_BIOLOID_URDF="${GAIT_BIOLOID_URDF}"
                           "GAIT_BIOLOID_SERVO_MAP=\"${GAIT_BIOLOID_MODEL_DIR}/servo_map.csv\""
                           GAIT_PINOCCHIO_ORACLE="${DYNAMICS_ORACLE_FILE}")
gtest_discover_tests(test_dynamics_vs_pinocchio TEST_PREFIX "dynamics."
                     PROPERTIES FIXTURES_REQUIRED dynamics_oracle)

add_executable(test_dynamics test_dynamics.cpp)
target_link_libraries(test_dynamics PRIVATE gait_dynamics gait_robot gait_host_warnings GTest::gtest_main)
target_compile_definitions(test_dynamics PRIVATE GAIT_BIOLOID_URDF="${GAIT_BIOLOID_URDF}"
                                                "GAIT_BIOLOID_SERVO_MAP=\"${GAIT_BIOLOID_MODEL_DIR}/servo_map.csv\"")
gtest_discover_tests(test_dynamics TEST_PREFIX "dynamics.")
