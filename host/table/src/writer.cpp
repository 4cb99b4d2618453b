#include "gait/table/writer.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "gait/common/error.hpp"
#include "gait/common/text.hpp"
#include "gait/table.h"

namespace gait::table {
namespace {

constexpr double kMicrosPerSecond = 1e6;
constexpr double kPositionScale = GT_POS_ONE;             // Q4
constexpr double kVelocityScale = 1 << GT_VEL_FRAC_BITS;  // Q2
constexpr double kVelocityMaxQ = std::numeric_limits<std::int16_t>::max();

std::int16_t position_q(const robot::ServoChannel& channel, double q_rad, double t_s, const std::string& servo_source) {
  const double units = channel.units_from_rad(q_rad);
  const long q = std::lround(units * kPositionScale);
  if (q < 0 || q > GT_POS_MAX_Q)
    throw InputError(servo_source, channel.joint + " (ID " + std::to_string(channel.dxl_id) + ") would need servo position " +
                                       fixed_text(units, 1) + " at t = " + fixed_text(t_s, 3) + " s, outside 0.." +
                                       std::to_string(GT_SERVO_POSITION_MAX) + ": check its zero offset and direction");
  return static_cast<std::int16_t>(q);
}

std::int16_t velocity_q(const robot::ServoChannel& channel, double qdot_rad_s, double t_s,
                        const std::string& servo_source) {
  const double units_per_s = channel.units_per_s_from_rad_per_s(qdot_rad_s);
  const double q = std::round(units_per_s * kVelocityScale);
  if (std::abs(q) > kVelocityMaxQ)
    throw InputError(servo_source, channel.joint + " (ID " + std::to_string(channel.dxl_id) + ") would move at " +
                                       fixed_text(units_per_s, 0) + " units/s at t = " + fixed_text(t_s, 3) +
                                       " s, more than a table stores (" + fixed_text(kVelocityMaxQ / kVelocityScale, 0) +
                                       "); use a longer stride");
  return static_cast<std::int16_t>(q);
}

}  // namespace

std::vector<std::uint8_t> write_looping_table(const std::vector<Key>& keys, std::uint32_t period_us,
                                              const robot::ServoMap& servos, const TableHeader& header) {
  const std::size_t joint_count = servos.channels.size();
  if (joint_count == 0 || joint_count > GT_MAX_JOINTS)
    throw std::logic_error("write_looping_table: " + std::to_string(joint_count) + " joints");
  std::vector<std::uint8_t> dxl_ids;
  for (const robot::ServoChannel& channel : servos.channels) dxl_ids.push_back(channel.dxl_id);
  const std::size_t key_count = keys.size() + 1;  // and the loop seam
  const std::uint32_t image_bytes =
      key_count <= UINT16_MAX ? gt_image_bytes(static_cast<std::uint8_t>(joint_count), static_cast<std::uint16_t>(key_count)) : 0;
  if (keys.empty() || image_bytes == 0)
    throw std::length_error(std::to_string(key_count) + " keys of " + std::to_string(joint_count) +
                            " joints do not fit a gait table of at most " + std::to_string(GT_TABLE_BYTES_MAX) + " bytes");
  const gt_layout_t layout{static_cast<std::uint8_t>(joint_count), static_cast<std::uint16_t>(key_count), header.tick_us,
                           GT_FLAG_LOOP, dxl_ids.data(), header.name.c_str()};
  std::vector<std::uint8_t> image(image_bytes);
  if (gt_image_init(image.data(), image.size(), &layout) == 0)
    throw std::logic_error("write_looping_table: the layout does not fit its own image size");

  std::vector<std::int16_t> pos_q(joint_count), vel_q(joint_count);
  std::vector<std::int16_t> first_pos_q, first_vel_q;
  for (std::size_t k = 0; k < keys.size(); ++k) {
    const Key& key = keys[k];
    if (key.q_rad.size() != joint_count || key.qd_rad_s.size() != joint_count)
      throw std::logic_error("write_looping_table: a key without one angle and one speed per servo");
    const double t_s = key.time_us / kMicrosPerSecond;
    for (std::size_t j = 0; j < joint_count; ++j) {
      pos_q[j] = position_q(servos.channels[j], key.q_rad[j], t_s, servos.source);
      vel_q[j] = velocity_q(servos.channels[j], key.qd_rad_s[j], t_s, servos.source);
    }
    if (k == 0) {
      first_pos_q = pos_q;
      first_vel_q = vel_q;
    }
    gt_image_set_key(image.data(), static_cast<std::uint16_t>(k), key.time_us, pos_q.data(), vel_q.data());
  }
  // The loop seam: the last key repeats the first exactly, as GT_FLAG_LOOP requires.
  gt_image_set_key(image.data(), static_cast<std::uint16_t>(keys.size()), period_us, first_pos_q.data(), first_vel_q.data());
  gt_image_seal(image.data());

  // The firmware's own check: a table this compiler writes must open.
  gt_table_t view;
  const gt_status_t status = gt_table_open(&view, image.data(), image.size());
  if (status != GT_OK)
    throw std::logic_error(std::string("write_looping_table: the table fails its own check: ") + gt_status_text(status));
  return image;
}

}  // namespace gait::table
