#include "gait/table/compile.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "gait/common/error.hpp"
#include "gait/common/text.hpp"
#include "gait/table.h"
#include "gait/table/writer.hpp"
#include "gait/table/setting_error.hpp"

namespace gait::table {
namespace {

constexpr double kMicrosPerSecond = 1e6;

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

}  // namespace

CompiledTable compile_table(const retarget::RobotTrajectory& trajectory, const robot::ServoMap& servos,
                            const TableOptions& options) {
  const std::size_t joint_count = trajectory.joints.size();
  if (joint_count == 0 || joint_count > GT_MAX_JOINTS)
    throw std::invalid_argument("compile_table: " + std::to_string(joint_count) + " joints");
  const auto duration_us = static_cast<std::uint32_t>(std::lround(trajectory.period_s * kMicrosPerSecond));
  const KeyLayout layout =
      choose_layout(options.keys, trajectory.joints.front().spline.knot_count(), duration_us, joint_count);

  if (servos.channels.size() != joint_count)
    throw std::logic_error("compile_table: the trajectory has other joints than the servo map");
  for (std::size_t j = 0; j < joint_count; ++j)
    if (trajectory.joints[j].joint != servos.channels[j].joint)
      throw std::logic_error("compile_table: the trajectory is not in servo-map order at " + trajectory.joints[j].joint);

  // Integer key times, spread evenly; the loop seam at the whole stride.
  std::vector<Key> keys(layout.segments);
  for (std::size_t k = 0; k < layout.segments; ++k) {
    Key& key = keys[k];
    key.time_us = static_cast<std::uint32_t>((static_cast<std::uint64_t>(k) * duration_us + layout.segments / 2) / layout.segments);
    const double t_s = static_cast<double>(key.time_us) / kMicrosPerSecond;
    for (const retarget::JointTrajectory& joint : trajectory.joints) {
      key.q_rad.push_back(joint.spline.position(t_s));
      key.qd_rad_s.push_back(joint.spline.velocity(t_s));
    }
  }
  CompiledTable compiled;
  compiled.image = write_looping_table(keys, duration_us, servos, TableHeader{options.tick_us, options.name});
  const std::size_t key_count = layout.segments + 1;
  compiled.key_count = key_count;
  compiled.duration_us = duration_us;
  compiled.key_rule = layout.rule;
  return compiled;
}

}  // namespace gait::table
