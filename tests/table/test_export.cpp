#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "gait/common/error.hpp"
#include "gait/common/text.hpp"
#include "gait/table/export.hpp"
#include "gait/table/setting_error.hpp"
#include "gait/table/table.hpp"
#include "test_support.hpp"

namespace {

using gait::table::Table;

constexpr double kMicrosPerSecond = 1e6;

std::vector<std::vector<std::string>> csv_rows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  for (std::string_view line : gait::split_lines(text)) {
    std::vector<std::string> fields;
    for (std::string_view field : gait::split_fields(line, ',')) fields.emplace_back(field);
    rows.push_back(std::move(fields));
  }
  return rows;
}

}  // namespace

// The export is what gt_interp_sample plays: at every row the units column times 16 is the interpolator's
// Q4 position exactly, the radians are its servo-map inverse, and the times are whole microseconds.
TEST(TableExport, EqualsTheSharedInterpolator) {
  const gait::robot::Robot robot = test_support::project_robot();
  const Table table(test_support::compile_builtin(robot).image, "builtin.gtbl");
  constexpr double kRateHz = 333.0;  // not a divisor of anything in the table, so rows fall between keys
  std::ostringstream csv;
  gait::table::write_trajectory_csv(table, robot.servos, kRateHz, csv);
  const auto rows = csv_rows(csv.str());
  ASSERT_EQ(rows.front().size(), 1u + 2u * table.view().joint_count);
  EXPECT_EQ(rows.front()[0], "t_s");
  EXPECT_EQ(rows.front()[1], "r_shoulder_swing_joint_rad");
  EXPECT_EQ(rows.front()[2], "r_shoulder_swing_joint_units");
  ASSERT_EQ(rows.size() - 1, gait::table::export_row_count(table, kRateHz));
  for (std::size_t r = 1; r < rows.size(); ++r) {
    const std::uint32_t t_us = static_cast<std::uint32_t>(std::llround(static_cast<double>(r - 1) * kMicrosPerSecond / kRateHz));
    EXPECT_EQ(std::llround(*gait::parse_double(rows[r][0]) * kMicrosPerSecond), t_us);
    const std::vector<std::int32_t> pos_q = table.sample_q(t_us);
    for (std::size_t j = 0; j < pos_q.size(); ++j) {
      const double units = *gait::parse_double(rows[r][2 + 2 * j]);
      EXPECT_EQ(units * GT_POS_ONE, pos_q[j]) << "row " << r << " joint " << j;
      EXPECT_NEAR(*gait::parse_double(rows[r][1 + 2 * j]), robot.servos.channels[j].rad_from_units(units), 1e-9);
    }
  }
}

// The rows run from 0 to the table's duration inclusive, so a looping table's export shows the seam.
TEST(TableExport, CoversTheWholeStrideIncludingItsEnd) {
  const gait::robot::Robot robot = test_support::project_robot();
  const Table table(test_support::compile_builtin(robot).image, "builtin.gtbl");
  const double rate_hz = kMicrosPerSecond / table.view().tick_us;
  std::ostringstream csv;
  gait::table::write_trajectory_csv(table, robot.servos, rate_hz, csv);
  const auto rows = csv_rows(csv.str());
  const double last_t_s = *gait::parse_double(rows.back()[0]);
  EXPECT_LE(last_t_s * kMicrosPerSecond, table.view().duration_us);
  EXPECT_GT(last_t_s * kMicrosPerSecond + table.view().tick_us, table.view().duration_us);
}

// A rate of zero, a negative or a sub-microsecond rate cannot be sampled and is an error of the export
// rate setting (gaitc reports it as --rate).
TEST(TableExport, RefusesImpossibleRates) {
  const gait::robot::Robot robot = test_support::project_robot();
  const Table table(test_support::compile_builtin(robot).image, "builtin.gtbl");
  std::ostringstream csv;
  for (double rate_hz : {0.0, -5.0, 2e6, std::nan("")}) {
    try {
      gait::table::write_trajectory_csv(table, robot.servos, rate_hz, csv);
      ADD_FAILURE() << rate_hz << " Hz was accepted";
    } catch (const gait::table::SettingError& error) {
      EXPECT_EQ(error.setting(), gait::table::Setting::kExportRate) << rate_hz;
      EXPECT_EQ(error.problem(), "must be a number of samples per second in (0, 1000000]") << rate_hz;
    }
  }
}

// A table that drives an ID the servo map does not have cannot be exported in radians; the servo map is named.
TEST(TableExport, NamesTheServoMapWhenAnIdIsUnknown) {
  gait::robot::Robot robot = test_support::project_robot();
  const Table table(test_support::compile_builtin(robot).image, "builtin.gtbl");
  robot.servos.channels.pop_back();  // drop ID 18
  robot.servos.source = "short_map.csv";
  std::ostringstream csv;
  try {
    gait::table::write_trajectory_csv(table, robot.servos, 100.0, csv);
    FAIL() << "exported a joint with no servo-map entry";
  } catch (const gait::InputError& error) {
    EXPECT_STREQ(error.what(), "short_map.csv: has no joint for Dynamixel ID 18, which builtin.gtbl drives");
  }
}
