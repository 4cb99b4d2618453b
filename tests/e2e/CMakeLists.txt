# The thin path end to end: built-in walk -> gaitc compile -> table -> firmware core on the POSIX board
# -> simulated Dynamixel bus. Needs the real gaitc program, the firmware core and the bus model.
if(TARGET gaitc AND TARGET gait_firmware_core AND TARGET gait_firmware_test_support AND TARGET gait_simbus)
  add_executable(test_e2e test_builtin_walk_on_simulated_bus.cpp)
  target_link_libraries(test_e2e PRIVATE gait_firmware_bioloid gait_firmware_test_support gait_simbus gait_shared
                        GTest::gtest_main)
  target_compile_definitions(test_e2e PRIVATE "GAITC_PROGRAM=\"$<TARGET_FILE:gaitc>\"")
  add_dependencies(test_e2e gaitc)
  if(CMAKE_CXX_FLAGS MATCHES "-fsanitize")
    target_compile_definitions(test_e2e PRIVATE GAIT_SANITIZER_BUILD=1)
  endif()
  include(GoogleTest)
  gtest_discover_tests(test_e2e)
endif()
