# Runs tools/make_builtin_walk.py into OUTPUT and fails unless the result equals the COMMITTED file.
execute_process(
  COMMAND "${PYTHON}" "${SCRIPT}" --ik "${IK}" --grf "${GRF}" -o "${OUTPUT}"
  RESULT_VARIABLE status)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "make_builtin_walk.py failed (${status})")
endif()
file(READ "${OUTPUT}" regenerated)
file(READ "${COMMITTED}" committed)
if(NOT regenerated STREQUAL committed)
  message(FATAL_ERROR "${COMMITTED} differs from what tools/make_builtin_walk.py makes of the reference data "
                      "(${OUTPUT}); rerun the script and commit its output")
endif()
