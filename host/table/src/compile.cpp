#include "gait/table/compile.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "gait/common/error.hpp"
#include "gait/table.h"
#include "gait/table/setting_error.hpp"

namespace gait::table {
namespace {

constexpr double kMicrosPerSecond = 1e6;
constexpr double kPositionScale = GT_POS_ONE;                // Q4
constexpr double kVelocityScale = 1 << GT_VEL_FRAC_BITS;     // Q2
constexpr double kVelocityMaxQ = std::numeric_limits<std::int16_t>::max();

std::string fixed_text(double value, int decimals) {
  std::ostringstream text;
  text.precision(decimals);
  text << std::fixed << value;
  return text.str();
}

std::size_t bank_segments_max(std::size_t joint_count) {
  return (GT_TABLE_BYTES_MAX - GT_HEADER_BYTES) / GT_KEY_BYTES(joint_count) - 1;
}

struct KeyLayout {
  std::size_t segments;
  KeyRule rule;
};

// Checks a layout the caller asked for through `setting`.
void check_requested(std::size_t segments, std::uint32_t duration_us, std::size_t joint_count, Setting setting) {
  if (segments < kMinSegments)
    throw SettingError(setting, "a looping table needs at least " + std::to_string(kMinSegments + 1) +
                                  " keys (the last repeats the first)");
  const std::size_t segments_max = bank_segments_max(joint_count);
  if (segments > segments_max)
    throw SettingError(setting, std::to_string(segments + 1) + " keys of " + std::to_string(joint_count) + " joints take " +
                                  std::to_string(GT_HEADER_BYTES + (segments + 1) * GT_KEY_BYTES(joint_count)) +
                                  " bytes, more than a bank's " + std::to_string(GT_TABLE_BYTES_MAX) + " (at most " +
                                  std::to_string(segments_max + 1) + " keys)");
  const double spacing_us = static_cast<double>(duration_us) / static_cast<double>(segments);
  if (spacing_us > GT_SEGMENT_US_MAX)
    throw SettingError(setting, "keys " + fixed_text(spacing_us / 1000.0, 1) + " ms apart; the format allows at most " +
                                  std::to_string(GT_SEGMENT_US_MAX / 1000) + " ms");
}

KeyLayout choose_layout(const KeyOptions& keys, std::size_t knot_count, std::uint32_t duration_us,
                        std::size_t joint_count) {
  if (keys.key_count) {
    const std::size_t segments = *keys.key_count > 0 ? *keys.key_count - 1 : 0;
    check_requested(segments, duration_us, joint_count, Setting::kKeyCount);
    return {segments, KeyRule::kKeyCount};
  }
  if (keys.key_period_s) {
    const auto segments = static_cast<std::size_t>(
        std::max(1L, std::lround(static_cast<double>(duration_us) / kMicrosPerSecond / *keys.key_period_s)));
    check_requested(segments, duration_us, joint_count, Setting::kKeyPeriod);
    return {segments, KeyRule::kKeyPeriod};
  }
  const std::size_t segments_max = bank_segments_max(joint_count);
  if (knot_count > segments_max) return {segments_max, KeyRule::kBankCapacity};
  const std::size_t segments_min = (duration_us + GT_SEGMENT_US_MAX - 1) / GT_SEGMENT_US_MAX;
  if (segments_min > segments_max)
    throw SettingError(Setting::kStride, "a stride of " + fixed_text(duration_us / kMicrosPerSecond, 1) +
                                        " s needs keys more than " + std::to_string(GT_SEGMENT_US_MAX / 1000) +
                                        " ms apart or more than a bank holds; choose a shorter stride");
  if (knot_count < segments_min) return {segments_min, KeyRule::kLongestSegment};
  return {knot_count, KeyRule::kSplineKnots};
}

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
    throw InputError(servo_source, channel.joint + " would move at " + fixed_text(units_per_s, 0) + " units/s at t = " +
                                       fixed_text(t_s, 3) + " s, more than a table stores (" +
                                       fixed_text(kVelocityMaxQ / kVelocityScale, 0) + "); use a longer stride");
  return static_cast<std::int16_t>(q);
}

}  // namespace

CompiledTable compile_table(const retarget::RobotTrajectory& trajectory, const robot::ServoMap& servos,
                            const TableOptions& options) {
  const std::size_t joint_count = trajectory.joints.size();
  if (joint_count == 0 || joint_count > GT_MAX_JOINTS)
    throw std::invalid_argument("compile_table: " + std::to_string(joint_count) + " joints");
  const auto duration_us = static_cast<std::uint32_t>(std::lround(trajectory.period_s * kMicrosPerSecond));
  const KeyLayout layout =
      choose_layout(options.keys, trajectory.joints.front().spline.knot_count(), duration_us, joint_count);

  std::vector<const robot::ServoChannel*> channels;
  std::vector<std::uint8_t> dxl_ids;
  for (const retarget::JointTrajectory& joint : trajectory.joints) {
    const robot::ServoChannel* channel = servos.find_joint(joint.joint);
    if (channel == nullptr) throw std::invalid_argument("compile_table: no servo for " + joint.joint);
    channels.push_back(channel);
    dxl_ids.push_back(channel->dxl_id);
  }

  const auto key_count = static_cast<std::uint16_t>(layout.segments + 1);
  const gt_layout_t table_layout{static_cast<std::uint8_t>(joint_count), key_count, options.tick_us, GT_FLAG_LOOP,
                                 dxl_ids.data(), options.name.c_str()};
  CompiledTable compiled;
  compiled.image.resize(gt_image_bytes(table_layout.joint_count, key_count));
  if (compiled.image.empty() || gt_image_init(compiled.image.data(), compiled.image.size(), &table_layout) == 0)
    throw std::logic_error("compile_table: the checked layout does not fit a table image");

  std::vector<std::int16_t> first_pos_q;
  std::vector<std::int16_t> first_vel_q;
  for (std::size_t k = 0; k <= layout.segments; ++k) {
    // Integer key times, spread evenly; the last is the whole stride.
    const auto time_us = static_cast<std::uint32_t>(
        (static_cast<std::uint64_t>(k) * duration_us + layout.segments / 2) / layout.segments);
    std::vector<std::int16_t> pos_q(joint_count);
    std::vector<std::int16_t> vel_q(joint_count);
    if (k == layout.segments) {
      // The loop seam: the last key repeats the first exactly, as GT_FLAG_LOOP requires.
      pos_q = first_pos_q;
      vel_q = first_vel_q;
    } else {
      const double t_s = static_cast<double>(time_us) / kMicrosPerSecond;
      for (std::size_t j = 0; j < joint_count; ++j) {
        const retarget::PeriodicSpline& spline = trajectory.joints[j].spline;
        pos_q[j] = position_q(*channels[j], spline.position(t_s), t_s, servos.source);
        vel_q[j] = velocity_q(*channels[j], spline.velocity(t_s), t_s, servos.source);
      }
      if (k == 0) {
        first_pos_q = pos_q;
        first_vel_q = vel_q;
      }
    }
    gt_image_set_key(compiled.image.data(), static_cast<std::uint16_t>(k), time_us, pos_q.data(), vel_q.data());
  }
  gt_image_seal(compiled.image.data());

  // The firmware's own check: a table this compiler writes must open.
  gt_table_t view;
  const gt_status_t status = gt_table_open(&view, compiled.image.data(), compiled.image.size());
  if (status != GT_OK)
    throw std::logic_error(std::string("compile_table: the compiled table fails its own check: ") + gt_status_text(status));
  compiled.key_count = key_count;
  compiled.duration_us = duration_us;
  compiled.key_rule = layout.rule;
  return compiled;
}

}  // namespace gait::table
