#include "gait/table/export.hpp"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "gait/common/error.hpp"
#include "gait/table/setting_error.hpp"

namespace gait::table {
namespace {

constexpr double kMicrosPerSecond = 1e6;
// Progress is reported every this many rows, so the callback costs nothing next to the formatting.
constexpr std::size_t kProgressRows = 4096;
// Longest formatted number: sign, 4 integer digits, point, 9 decimals, with room to spare.
constexpr std::size_t kNumberBytes = 32;

std::uint32_t sample_time_us(std::size_t row, double rate_hz) {
  return static_cast<std::uint32_t>(std::llround(static_cast<double>(row) * kMicrosPerSecond / rate_hz));
}

void check_rate(double rate_hz) {
  if (!(rate_hz > 0.0) || !(rate_hz <= kExportRateMaxHz))
    throw SettingError(Setting::kExportRate, "must be a number of samples per second in (0, " +
                                    std::to_string(static_cast<long>(kExportRateMaxHz)) + "]");
}

// snprintf with the "C" locale's '.', which every CSV reader expects.
// Adding 0.0 turns -0.0 (a zero angle through a negative servo direction) into 0.0.
void append_number(std::string& line, const char* format, double value) {
  char text[kNumberBytes];
  std::snprintf(text, sizeof text, format, value + 0.0);
  line += text;
}

}  // namespace

std::size_t export_row_count(const Table& table, double rate_hz) {
  check_rate(rate_hz);
  std::size_t rows = 0;
  while (sample_time_us(rows, rate_hz) <= table.view().duration_us) ++rows;
  return rows;
}

void write_trajectory_csv(const Table& table, const robot::ServoMap& servos, double rate_hz, std::ostream& out,
                          const ProgressFn& progress, const SupportFn& support) {
  const gt_table_t& view = table.view();
  std::vector<const robot::ServoChannel*> channels;
  for (std::uint8_t j = 0; j < view.joint_count; ++j) {
    const robot::ServoChannel* channel = servos.find_id(view.dxl_id[j]);
    if (channel == nullptr)
      throw InputError(servos.source, "has no joint for Dynamixel ID " + std::to_string(view.dxl_id[j]) + ", which " +
                                          table.source() + " drives");
    channels.push_back(channel);
  }
  const std::size_t rows = export_row_count(table, rate_hz);

  std::string line = "t_s";
  for (const robot::ServoChannel* channel : channels) line += "," + channel->joint + "_rad," + channel->joint + "_units";
  if (support) line += ",support";
  out << line << '\n';
  for (std::size_t row = 0; row < rows; ++row) {
    const std::uint32_t t_us = sample_time_us(row, rate_hz);
    const std::vector<std::int32_t> pos_q = table.sample_q(t_us);
    line.clear();
    append_number(line, "%.6f", static_cast<double>(t_us) / kMicrosPerSecond);
    for (std::size_t j = 0; j < pos_q.size(); ++j) {
      const double units = static_cast<double>(pos_q[j]) / GT_POS_ONE;
      line += ',';
      append_number(line, "%.9f", channels[j]->rad_from_units(units));
      line += ',';
      append_number(line, "%.4f", units);
    }
    if (support) {
      line += ',';
      line += support(t_us);
    }
    out << line << '\n';
    if (row % kProgressRows == 0 || row + 1 == rows) report(progress, "export", row + 1, rows);
  }
}

}  // namespace gait::table
