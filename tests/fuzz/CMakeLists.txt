# libFuzzer targets (clang -fsanitize=fuzzer) for the three parsers that take bytes from outside:
#   fuzz_controller  the controller protocol on the PC link, through the whole firmware core
#   fuzz_status      status packets on the Dynamixel bus, through the parser and the servo monitor
#   fuzz_table       the gait table loader and the flash bank selection
# Each runs briefly under ctest (a fixed seed and run count, capped in time), with AddressSanitizer and
# UndefinedBehaviorSanitizer. With clang as the C compiler they are ordinary targets; otherwise they are
# built by a separate clang invocation. Without a clang that links libFuzzer (probed at configure time)
# they are skipped with a message, and nothing else in the build is affected.
set(fuzz_root "${CMAKE_SOURCE_DIR}")
# The code under test is compiled into each target, so that libFuzzer's coverage instrumentation sees it.
set(fuzz_sources
  "${fuzz_root}/shared/src/crc32.c" "${fuzz_root}/shared/src/table.c" "${fuzz_root}/shared/src/dxl.c"
  "${fuzz_root}/firmware/core/app.c" "${fuzz_root}/firmware/core/bank.c" "${fuzz_root}/firmware/core/monitor.c"
  "${fuzz_root}/firmware/core/balance.c" "${fuzz_root}/firmware/core/player.c" "${fuzz_root}/firmware/core/gyro.c"
  "${fuzz_root}/firmware/core/controller.c" "${fuzz_root}/firmware/board/posix/board_posix.c"
  "${fuzz_root}/firmware/robot/bioloid.c")
set(fuzz_includes
  "${fuzz_root}/shared/include" "${fuzz_root}/firmware/core" "${fuzz_root}/firmware/board"
  "${fuzz_root}/firmware/board/posix" "${fuzz_root}/firmware/robot" "${CMAKE_CURRENT_SOURCE_DIR}")
set(fuzz_flags -g -O1 -std=c11 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
set(fuzz_targets controller status table)
# A bounded run: deterministic (fixed seed), 20000 inputs, never more than 20 s.
set(fuzz_run_args -seed=1 -runs=20000 -max_total_time=20 -max_len=4096)

find_program(GAIT_CLANG NAMES clang clang-14 DOC "clang with libFuzzer (libclang-rt-*-dev), for tests/fuzz")
if(CMAKE_C_COMPILER_ID STREQUAL "Clang")
  set(fuzz_compiler "${CMAKE_C_COMPILER}")
else()
  set(fuzz_compiler "${GAIT_CLANG}")
endif()
# A clang without the libFuzzer runtime must not break the build: probe it once, at configure time.
if(fuzz_compiler AND NOT DEFINED GAIT_FUZZ_WORKS)
  set(probe_dir "${CMAKE_CURRENT_BINARY_DIR}/probe")
  file(MAKE_DIRECTORY "${probe_dir}")
  file(WRITE "${probe_dir}/probe.c"
    "#include <stddef.h>\n#include <stdint.h>\nint LLVMFuzzerTestOneInput(const uint8_t *d, size_t n);\n"
    "int LLVMFuzzerTestOneInput(const uint8_t *d, size_t n) { (void)d; (void)n; return 0; }\n")
  execute_process(COMMAND "${fuzz_compiler}" ${fuzz_flags} "${probe_dir}/probe.c" -o "${probe_dir}/probe"
                  RESULT_VARIABLE probe_rc OUTPUT_QUIET ERROR_QUIET)
  if(probe_rc EQUAL 0)
    set(GAIT_FUZZ_WORKS ON CACHE INTERNAL "the fuzz compiler links -fsanitize=fuzzer")
  else()
    set(GAIT_FUZZ_WORKS OFF CACHE INTERNAL "the fuzz compiler links -fsanitize=fuzzer")
  endif()
endif()
if(NOT GAIT_FUZZ_WORKS)
  message(STATUS "tests/fuzz: no clang that links -fsanitize=fuzzer (install clang and libclang-rt-*-dev); "
                 "the fuzz targets are not built or run")
  return()
endif()

if(CMAKE_C_COMPILER_ID STREQUAL "Clang")
  foreach(t IN LISTS fuzz_targets)
    add_executable(fuzz_${t} fuzz_${t}.c ${fuzz_sources})
    target_include_directories(fuzz_${t} PRIVATE ${fuzz_includes})
    target_compile_options(fuzz_${t} PRIVATE ${fuzz_flags})
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer,address,undefined)
    set(fuzz_${t}_exe "$<TARGET_FILE:fuzz_${t}>")
  endforeach()
else()
  list(TRANSFORM fuzz_includes PREPEND "-I" OUTPUT_VARIABLE fuzz_include_flags)
  foreach(t IN LISTS fuzz_targets)
    # In bin/, so that the file and the target of the same name do not collide.
    set(exe "${CMAKE_CURRENT_BINARY_DIR}/bin/fuzz_${t}")
    add_custom_command(OUTPUT "${exe}"
      COMMAND "${CMAKE_COMMAND}" -E make_directory "${CMAKE_CURRENT_BINARY_DIR}/bin"
      COMMAND "${GAIT_CLANG}" ${fuzz_flags} ${fuzz_include_flags} "${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${t}.c"
              ${fuzz_sources} -o "${exe}"
      DEPENDS fuzz_${t}.c fuzz_support.h ${fuzz_sources}
      IMPLICIT_DEPENDS C "${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${t}.c"
      COMMENT "Building fuzz_${t} with ${GAIT_CLANG} -fsanitize=fuzzer"
      VERBATIM)
    add_custom_target(fuzz_${t} ALL DEPENDS "${exe}")
    set(fuzz_${t}_exe "${exe}")
  endforeach()
endif()

# fuzz_table starts from the sample table (tests/firmware), so it gets past the CRC check; the corpus is
# a fresh directory in the build tree, never the source tree.
foreach(t IN LISTS fuzz_targets)
  set(corpus "${CMAKE_CURRENT_BINARY_DIR}/corpus_${t}")
  add_test(NAME fuzz.${t}.corpus
           COMMAND "${CMAKE_COMMAND}" -E make_directory "${corpus}")
  set_tests_properties(fuzz.${t}.corpus PROPERTIES FIXTURES_SETUP fuzz_${t}_corpus)
  add_test(NAME fuzz.${t} COMMAND "${fuzz_${t}_exe}" ${fuzz_run_args} "${corpus}")
  # RUN_SERIAL: a fuzzer keeps a core busy for seconds, which would skew the timing-sensitive tests
  # (the emulator's tick rate, the real-time runs) if they ran beside it.
  set_tests_properties(fuzz.${t} PROPERTIES FIXTURES_REQUIRED fuzz_${t}_corpus TIMEOUT 120 LABELS fuzz RUN_SERIAL TRUE)
endforeach()
if(TARGET gait_sample_table_file)
  add_test(NAME fuzz.table.seed COMMAND "${CMAKE_COMMAND}" -E copy
           "${CMAKE_BINARY_DIR}/tests/firmware/sample.gtbl" "${CMAKE_CURRENT_BINARY_DIR}/corpus_table/sample.gtbl")
  set_tests_properties(fuzz.table.seed PROPERTIES FIXTURES_SETUP fuzz_table_corpus DEPENDS fuzz.table.corpus)
endif()
