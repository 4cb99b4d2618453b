#pragma once
/// \file
/// The trajectory of a table exactly as the firmware plays it, as CSV.
///
/// Format (one row per sample, one column pair per joint in the table's joint order, and the support
/// column when a SupportFn is given):
///
///     t_s,r_shoulder_swing_joint_rad,r_shoulder_swing_joint_units,...,support
///     0.000000,0.000000000,235.0000,...,right
///
/// Samples are at t = round(i · 10⁶ / rate) µs, i = 0, 1, ... up to and including the table's duration.
/// `t_s` has 6 decimals (whole microseconds, the interpolator's time unit). `<joint>_units` is
/// gt_interp_sample()'s Q4 position divided by 16, with 4 decimals, which is exact. `<joint>_rad` is the
/// servo map's inverse of that position. The goal position the firmware sends a servo is gt_goal_position()
/// of the Q4 value: `<joint>_units` rounded half up and clamped to 0..1023. `support` is the SupportFn's
/// text for the sample's time (gaitc export: the support the filter planned, gait/filter/stride_support.hpp).

#include <cstddef>
#include <cstdint>
#include <functional>
#include <ostream>

#include "gait/common/progress.hpp"
#include "gait/robot/servo_map.hpp"
#include "gait/table/table.hpp"

namespace gait::table {

/// Highest export rate: one sample per microsecond, the interpolator's time resolution.
constexpr double kExportRateMaxHz = 1e6;

/// The text of the last column at a table time (µs), e.g. "right".
using SupportFn = std::function<const char*(std::uint32_t t_us)>;

/// Rows write_trajectory_csv() writes at rate_hz (header not counted).
std::size_t export_row_count(const Table& table, double rate_hz);

/// Writes the CSV above. Throws SettingError(Setting::kExportRate, ...) for a rate outside
/// (0, kExportRateMaxHz] (export_row_count() too), and
/// InputError(servos.source, ...) if the servo map has no joint for one of the table's Dynamixel IDs.
void write_trajectory_csv(const Table& table, const robot::ServoMap& servos, double rate_hz, std::ostream& out,
                          const ProgressFn& progress = {}, const SupportFn& support = {});

}  // namespace gait::table
