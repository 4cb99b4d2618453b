#pragma once

#include "../common/scratch_dir.hpp"
// Paths the motion tests share: the reference data beside the checkout (GAIT_REFERENCE_DIR) and a scratch
// folder per test in the build tree.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "gait/common/file_io.hpp"

namespace test_support {

inline std::string reference_file(const std::string& relative) {
  return std::string(GAIT_REFERENCE_DIR) + "/" + relative;
}
inline std::string walk_ik_path() { return reference_file("data/opensim/subject01_walk1_ik.mot"); }
inline std::string model_file(const std::string& name) { return std::string(GAIT_MODEL_DIR) + "/" + name; }

/// The OpenSim example walk as text; fails the test if the reference folder is missing.
inline std::string walk_ik_text() {
  const std::string path = walk_ik_path();
  EXPECT_TRUE(std::filesystem::exists(path)) << "reference data missing: " << path << " (GAIT_REFERENCE_DIR)";
  return gait::read_text_file(path);
}

using gait_test::scratch_dir;

}  // namespace test_support
