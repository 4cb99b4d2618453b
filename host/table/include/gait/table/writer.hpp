#pragma once
/// \file
/// The one table writer: keys in (joint angles and speeds at key times), gait table image out. It turns
/// angles into servo units through the servo map, quantises them (positions Q4, velocities Q2), closes
/// the loop (the last key repeats the first, GT_FLAG_LOOP) and writes the image with the shared C writer,
/// which the firmware's reader checks. The kinematic compile and the dynamics filter both write with it.

#include <cstdint>
#include <string>
#include <vector>

#include "gait/robot/servo_map.hpp"

namespace gait::table {

/// One key: its time from the table start and every joint's angle and speed, in servo-map order.
struct Key {
  std::uint32_t time_us = 0;
  std::vector<double> q_rad;
  std::vector<double> qd_rad_s;
};

/// What the header says besides the keys.
struct TableHeader {
  std::uint16_t tick_us = 0;
  std::string name;  ///< longer than GT_NAME_BYTES is cut
};

/// Writes one looping period: `keys` from time 0 in increasing order, then at `period_us` the first key
/// again. Throws InputError(servos.source, ...) if a joint would leave the servo range 0..1023 or need a
/// speed the format cannot store (naming the joint, its ID and the time), std::length_error if the keys
/// do not fit a table, and std::logic_error if the result fails the firmware's own check.
std::vector<std::uint8_t> write_looping_table(const std::vector<Key>& keys, std::uint32_t period_us,
                                              const robot::ServoMap& servos, const TableHeader& header);

}  // namespace gait::table
