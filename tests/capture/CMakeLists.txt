# host/capture tests. py-c3d (PyPI `c3d`, in the project venv) is the C3D oracle: c3d_oracle.py runs first
# as a ctest fixture and writes the values test_c3d_reader compares against. The data files are read in
# place from GAIT_REFERENCE_DIR, never copied.
include(GoogleTest)

set(CAPTURE_C3D_FILE "${GAIT_REFERENCE_DIR}/data/c3d/walking5.c3d")
set(CAPTURE_ORACLE_FILE "${CMAKE_CURRENT_BINARY_DIR}/c3d_oracle.txt")
add_test(NAME capture.c3d_oracle
         COMMAND ${GAIT_VENV_PYTHON} "${CMAKE_CURRENT_SOURCE_DIR}/c3d_oracle.py" "${CAPTURE_C3D_FILE}" "${CAPTURE_ORACLE_FILE}")
set_tests_properties(capture.c3d_oracle PROPERTIES FIXTURES_SETUP capture_c3d_oracle)

add_executable(test_capture test_trc_reader.cpp test_c3d_reader.cpp test_bvh_reader.cpp test_marker_set.cpp
                            test_gait_events.cpp test_marker_ik.cpp test_joint_centres.cpp test_task_space.cpp)
target_link_libraries(test_capture PRIVATE gait_capture gait_retarget gait_robot gait_common GTest::gtest_main gait_host_warnings)
# Paths are compiled in rather than passed through ENVIRONMENT: gtest_discover_tests splits a PROPERTIES
# value at ';', which would drop every variable after the first.
target_compile_definitions(test_capture PRIVATE "GAIT_REFERENCE_DIR=\"${GAIT_REFERENCE_DIR}\""
                                                "GAIT_C3D_ORACLE_FILE=\"${CAPTURE_ORACLE_FILE}\""
                                                "GAIT_BIOLOID_URDF=\"${GAIT_BIOLOID_URDF}\""
                                                "GAIT_BIOLOID_SERVO_MAP=\"${GAIT_BIOLOID_MODEL_DIR}/servo_map.csv\"")
gtest_discover_tests(test_capture TEST_PREFIX "capture." PROPERTIES FIXTURES_REQUIRED capture_c3d_oracle)

# gaitc motion and compile on capture files, as a separate process (summaries, tables, exit codes,
# one-line errors). The sanitizer tree skips the filtered compile, which takes minutes there.
if(TARGET gaitc)
  set(capture_cli_flags "")
  if(CMAKE_CXX_FLAGS MATCHES "-fsanitize")
    set(capture_cli_flags "--sanitized")
  endif()
  add_test(NAME capture.gaitc_motion_cli
           COMMAND ${Python3_EXECUTABLE} "${CMAKE_CURRENT_SOURCE_DIR}/gaitc_motion_cli.py" "$<TARGET_FILE:gaitc>"
                   "${GAIT_REFERENCE_DIR}/data" "${CMAKE_CURRENT_BINARY_DIR}/cli_work" ${capture_cli_flags})
endif()
