# host/filter tests: the B-spline basis, exact gradients against finite differences, and the filter on the
# built-in walk (dense check, raw retarget violations, periodicity, determinism, the task-space reference).
include(GoogleTest)
add_executable(test_filter test_filter.cpp)
target_link_libraries(test_filter PRIVATE gait_filter gait_capture gait_motion gait_retarget gait_robot GTest::gtest_main gait_host_warnings)
# The model files are compiled in: ctest's ENVIRONMENT list cannot pass two variables through
# gtest_discover_tests' PROPERTIES.
target_compile_definitions(test_filter PRIVATE "GAIT_BIOLOID_URDF=\"${GAIT_BIOLOID_URDF}\""
                                               "GAIT_BIOLOID_SERVO_MAP=\"${GAIT_BIOLOID_MODEL_DIR}/servo_map.csv\"")
# The double-support filter runs 25 s, over six minutes under the sanitizers (its step is checked in both
# stances): a test of its own, labelled slow-filter, which the sanitizer preset leaves out.
set(slow_filter_test "Filter.DoubleSupportPhasesPassTheDenseCheck")
gtest_discover_tests(test_filter TEST_PREFIX "filter." DISCOVERY_TIMEOUT 60 TEST_FILTER "-${slow_filter_test}")
add_test(NAME filter.${slow_filter_test} COMMAND test_filter --gtest_filter=${slow_filter_test})
set_tests_properties(filter.${slow_filter_test} PROPERTIES LABELS slow-filter)

# The support phase read back from a table (gait/filter/stride_support.hpp), on synthetic strides and the
# kinematic table of the built-in walk.
add_executable(test_stride_support test_stride_support.cpp)
target_link_libraries(test_stride_support PRIVATE gait_filter gait_table gait_motion gait_retarget gait_robot
                                                  GTest::gtest_main gait_host_warnings)
target_compile_definitions(test_stride_support PRIVATE "GAIT_BIOLOID_URDF=\"${GAIT_BIOLOID_URDF}\""
                                                       "GAIT_BIOLOID_SERVO_MAP=\"${GAIT_BIOLOID_MODEL_DIR}/servo_map.csv\"")
gtest_discover_tests(test_stride_support TEST_PREFIX "filter." DISCOVERY_TIMEOUT 60)
