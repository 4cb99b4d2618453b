add_executable(test_shared test_crc32.cpp test_table.cpp test_dxl.cpp)
target_link_libraries(test_shared PRIVATE gait_shared GTest::gtest_main)
include(GoogleTest)
gtest_discover_tests(test_shared)
