#pragma once
/// \file
/// A looping gait table from a trajectory given at every control tick (an imported stock motion): the
/// fewest keys, found greedily, with which the firmware's interpolator plays every tick's goal position
/// within a tolerance of the trajectory's. Keys take the trajectory's goal (its path rounded to a whole
/// unit) and speed at their tick, and the table is written by the one writer (writer.hpp).

#include <cstddef>
#include <cstdint>
#include <vector>

#include "gait/robot/servo_map.hpp"
#include "gait/table/writer.hpp"

namespace gait::table {

/// One period of a motion at every tick: ticks 0..T, joint j driven by servos.channels[j]. Tick T is the
/// seam and must repeat tick 0.
struct TickTrajectory {
  std::uint32_t tick_us = 0;
  std::vector<std::vector<double>> units;        ///< [tick][joint] goal path, servo units
  std::vector<std::vector<double>> units_per_s;  ///< [tick][joint] its speed
  std::vector<std::size_t> anchor_ticks;         ///< ticks that are keys whatever the fit (e.g. step ends)
};

struct TickTable {
  std::vector<std::uint8_t> image;
  std::size_t key_count = 0;         ///< keys in the table, the closing (seam) key included
  int max_error_units = 0;           ///< largest |played goal − trajectory goal| over every tick and joint
  double rms_error_units = 0.0;      ///< over every tick and joint
};

/// Writes `trajectory` as a looping table whose played goal position (gt_interp_sample at each tick
/// time, rounded by gt_goal_position) is within `tolerance_units` of the trajectory's goal (its path
/// rounded to a whole unit) at every tick. Keys start at tick 0, the anchors and one tick per second
/// (the format's longest segment); the worst tick of every segment outside the tolerance becomes a key
/// until none is. Speeds beyond what a table stores are clamped (a key's speed is free; only its
/// position is pinned). Throws std::length_error if the keys do not fit a table, and what
/// write_looping_table() throws.
TickTable write_tick_table(const TickTrajectory& trajectory, const robot::ServoMap& servos, const TableHeader& header,
                           int tolerance_units);

}  // namespace gait::table
