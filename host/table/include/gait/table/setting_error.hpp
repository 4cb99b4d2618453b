#pragma once
/// \file
/// The table stage's error for a setting its caller chose (a TableOptions field, the stride it is given,
/// an export rate) whose value cannot work. It names the setting by this library's own enum and says what
/// is wrong with its value; the command line maps the setting to the option the user typed and prints
/// `OPTION: PROBLEM` (gaitc: exit 2).

#include <stdexcept>
#include <string>

#include "gait/common/error.hpp"

namespace gait::table {

/// The settings of the table stage that a caller chooses.
enum class Setting {
  kKeyCount,    ///< KeyOptions::key_count
  kKeyPeriod,   ///< KeyOptions::key_period_s
  kStride,      ///< the trajectory's period (RobotTrajectory::period_s), which the key spacing must cover
  kExportRate,  ///< write_trajectory_csv()'s and export_row_count()'s rate_hz
};

/// What the setting is, for a message that no caller has mapped: e.g. "key count".
inline const char* setting_name(Setting setting) {
  switch (setting) {
    case Setting::kKeyCount: return "key count";
    case Setting::kKeyPeriod: return "key period";
    case Setting::kStride: return "stride";
    case Setting::kExportRate: return "export rate";
  }
  return "?";
}

/// A setting whose value cannot work, by itself or with the trajectory or table it is applied to.
class SettingError : public std::runtime_error {
 public:
  /// \param[in] problem what is wrong with the value, one sentence without the setting's name.
  SettingError(Setting setting, const std::string& problem)
      : std::runtime_error(one_line(std::string(setting_name(setting)) + ": " + problem)),
        setting_(setting),
        problem_(one_line(problem)) {}

  Setting setting() const noexcept { return setting_; }
  const std::string& problem() const noexcept { return problem_; }

 private:
  Setting setting_;
  std::string problem_;
};

}  // namespace gait::table
