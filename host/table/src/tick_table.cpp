#include "gait/table/tick_table.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <set>
#include <stdexcept>
#include <string>

#include "gait/table.h"
#include "gait/table/table.hpp"

namespace gait::table {
namespace {

// A little under the Q2 velocity field's limit (32767 / 4 units/s).
constexpr double kSpeedMaxUnitsPerS = 8000.0;

Key key_at(const TickTrajectory& trajectory, std::size_t tick, const robot::ServoMap& servos) {
  Key key;
  key.time_us = static_cast<std::uint32_t>(tick * trajectory.tick_us);
  for (std::size_t j = 0; j < servos.channels.size(); ++j) {
    const robot::ServoChannel& channel = servos.channels[j];
    const double speed = std::clamp(trajectory.units_per_s[tick][j], -kSpeedMaxUnitsPerS, kSpeedMaxUnitsPerS);
    // The goal the trajectory sends at the tick, so that the played goal there is exactly it.
    key.q_rad.push_back(channel.rad_from_units(std::round(trajectory.units[tick][j])));
    key.qd_rad_s.push_back(speed / channel.units_per_s_from_rad_per_s(1.0));
  }
  return key;
}

}  // namespace

TickTable write_tick_table(const TickTrajectory& trajectory, const robot::ServoMap& servos, const TableHeader& header,
                           int tolerance_units) {
  if (trajectory.units.size() < 2 || trajectory.units_per_s.size() != trajectory.units.size() ||
      trajectory.tick_us == 0)
    throw std::logic_error("write_tick_table: a trajectory needs two ticks or more, each with a speed");
  const std::size_t last_tick = trajectory.units.size() - 1;
  const std::size_t max_gap = GT_SEGMENT_US_MAX / trajectory.tick_us;

  std::set<std::size_t> keys = {0};
  for (std::size_t tick : trajectory.anchor_ticks)
    if (tick < last_tick) keys.insert(tick);
  for (std::size_t tick = max_gap; tick < last_tick; tick += max_gap) keys.insert(tick);
  // Keep every segment within the format's longest: split where anchors left longer gaps.
  for (bool split = true; split;) {
    split = false;
    for (auto it = keys.begin(); it != keys.end(); ++it) {
      const std::size_t next = std::next(it) == keys.end() ? last_tick : *std::next(it);
      if (next - *it > max_gap) {
        keys.insert(*it + max_gap);
        split = true;
        break;
      }
    }
  }

  const auto goal = [&](std::size_t tick, std::size_t j) {
    return static_cast<int>(std::lround(trajectory.units[tick][j]));
  };
  while (true) {
    std::vector<Key> table_keys;
    for (std::size_t tick : keys) table_keys.push_back(key_at(trajectory, tick, servos));
    TickTable result;
    try {
      result.image = write_looping_table(table_keys, static_cast<std::uint32_t>(last_tick * trajectory.tick_us),
                                         servos, header);
    } catch (const std::length_error&) {
      throw std::length_error(std::to_string(keys.size() + 1) + " keys (and more) of " +
                              std::to_string(servos.channels.size()) + " joints are needed to play every tick within " +
                              std::to_string(tolerance_units) + " servo units, more than a gait table of at most " +
                              std::to_string(GT_TABLE_BYTES_MAX) + " bytes holds");
    }
    result.key_count = table_keys.size() + 1;
    const Table table(result.image, header.name);

    std::vector<std::size_t> worse;  // the worst tick of each segment outside the tolerance
    std::size_t segment_worst_tick = 0;
    int segment_worst = tolerance_units;
    double square_sum = 0.0;
    auto next_key = keys.begin();
    for (std::size_t tick = 0; tick <= last_tick; ++tick) {
      if (next_key != keys.end() && *next_key == tick) {
        if (segment_worst > tolerance_units) worse.push_back(segment_worst_tick);
        segment_worst = tolerance_units;
        ++next_key;
      }
      const std::vector<std::int32_t> played = table.sample_q(static_cast<std::uint32_t>(tick * trajectory.tick_us));
      for (std::size_t j = 0; j < played.size(); ++j) {
        const int error = std::abs(static_cast<int>(gt_goal_position(played[j])) - goal(tick, j));
        square_sum += static_cast<double>(error) * error;
        result.max_error_units = std::max(result.max_error_units, error);
        if (error > segment_worst) {
          segment_worst = error;
          segment_worst_tick = tick;
        }
      }
    }
    if (segment_worst > tolerance_units) worse.push_back(segment_worst_tick);
    if (worse.empty()) {
      result.rms_error_units =
          std::sqrt(square_sum / static_cast<double>((last_tick + 1) * servos.channels.size()));
      return result;
    }
    const std::size_t before = keys.size();
    keys.insert(worse.begin(), worse.end());
    if (keys.size() == before) throw std::logic_error("write_tick_table: a key tick plays off its own goal");
  }
}

}  // namespace gait::table
