// The two stock motion files of ../shared/data/roboplus, for the roboplus tests.
#pragma once

#include <string>

#include "gait/roboplus/mtn.hpp"

namespace roboplus_test {

inline std::string stock_path(const std::string& name) {
  return std::string(GAIT_REFERENCE_DIR) + "/data/roboplus/" + name;
}
inline const char* const kStockFiles[] = {"bio_prm_soccertypea_en.mtn", "bio_prm_legs_soccertypea_en.mtn"};

inline const gait::roboplus::MtnFile& soccer_file() {
  static const gait::roboplus::MtnFile file = gait::roboplus::read_mtn(stock_path(kStockFiles[0]));
  return file;
}

}  // namespace roboplus_test
