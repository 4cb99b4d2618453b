# Tests of the simulated Dynamixel bus: GoogleTest against the library, and a pytest that drives the
# gait-simbus program over a pseudo-terminal with the real DynamixelSDK from PyPI.
add_executable(test_simbus test_ax12.cpp test_motion.cpp test_bus.cpp test_pty.cpp)
target_link_libraries(test_simbus PRIVATE gait_simbus gait_host_warnings GTest::gtest_main)
include(GoogleTest)
gtest_discover_tests(test_simbus TEST_PREFIX "simbus.")

if(NOT DEFINED GAIT_VENV_PYTHON)
  set(GAIT_VENV_PYTHON "${CMAKE_SOURCE_DIR}/.venv/bin/python")
endif()
# The program under test reaches the pytest as GAIT_SIMBUS; -B and -p no:cacheprovider keep the run
# from writing bytecode or .pytest_cache into the source tree.
add_test(NAME simbus.dynamixel_sdk
         COMMAND "${CMAKE_COMMAND}" -E env "GAIT_SIMBUS=$<TARGET_FILE:gait-simbus>"
                 "${GAIT_VENV_PYTHON}" -B -m pytest -q -p no:cacheprovider
                 "${CMAKE_CURRENT_SOURCE_DIR}/test_simbus_sdk.py")
