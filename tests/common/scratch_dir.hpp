// An empty scratch folder per test, under GAIT_TEST_WORK_DIR (a compile definition of each suite's
// CMakeLists.txt, inside its build folder), named after the running test so that failures leave their
// files where they can be read.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace gait_test {

inline std::filesystem::path scratch_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path dir =
      std::filesystem::path(GAIT_TEST_WORK_DIR) / (std::string(info->test_suite_name()) + "." + info->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace gait_test
