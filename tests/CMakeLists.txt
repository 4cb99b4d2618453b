# Every test runs under ctest; the README's test command runs ctest in the host and sanitizer builds.
set(GAIT_VENV_PYTHON "${CMAKE_SOURCE_DIR}/.venv/bin/python" CACHE FILEPATH "Python of the project venv")
set(GAIT_TEST_SUITES structure shared model dynamics filter motion capture roboplus table gaitc simbus physics firmware e2e tools fuzz)
foreach(suite IN LISTS GAIT_TEST_SUITES)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${suite}/CMakeLists.txt")
    add_subdirectory(${suite})
  endif()
endforeach()
