#include "gait/filter/stride_support.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "gait/common/angles.hpp"
#include "gait/dynamics/kinematics.hpp"
#include "gait/filter/dense_check.hpp"
#include "gait/filter/stride_table.hpp"
#include "gait/table.h"

namespace gait::filter {
namespace {

// A key and its mirror hold the same angle through two servo channels: each is rounded to Q4 on its own,
// so they differ by at most one Q4 step; the small excess absorbs the floating-point conversions.
constexpr double kMirrorToleranceRad = 1.0 / GT_POS_ONE / robot::kServoUnitsPerRad + 1e-9;
// The double-support phase is measured at the dense check's rate.
constexpr std::uint32_t kScanStepUs = 1000;

// printf into a std::string, for the one-line reasons.
template <typename... Args> std::string text(const char* pattern, Args... args) {
  char buffer[200];
  std::snprintf(buffer, sizeof buffer, pattern, args...);
  return buffer;
}

// Why the table `view` of `image` is no filter stride, or "" if it is one; then *step_us is T.
std::string unplannedReason(const gt_table_t& view, const std::vector<std::uint8_t>& image, const robot::Robot& robot,
                            std::uint32_t* step_us_out, std::uint32_t* double_support_us_out) {
  const robot::ServoMap& servos = robot.servos;
  const dynamics::Biped& biped = robot.biped;
  // 1. The filter's layout: a loop of two steps with one key per knot each.
  if ((view.flags & GT_FLAG_LOOP) == 0) return "the table does not loop";
  if (view.key_count < 3 || view.key_count % 2 == 0)
    return "it has " + std::to_string(view.key_count) + " keys, not two steps of equal key counts";
  const auto half = static_cast<std::uint16_t>((view.key_count - 1) / 2);
  const std::uint32_t step_us = gt_key_time_us(&view, half);
  if (2u * step_us != view.duration_us) return "its middle key is not at half its duration";

  // 2. The second step is the mirror image of the first.
  const dynamics::Model& model = biped.model;
  const int nj = biped.joint_count();
  const std::vector<int>& mirror = robot.mirror;
  // A joint the servo map does not know: the export names that problem itself.
  for (std::uint8_t j = 0; j < view.joint_count; ++j) {
    if (servos.find_id(view.dxl_id[j]) == nullptr)
      return "the robot has no joint for Dynamixel ID " + std::to_string(view.dxl_id[j]);
  }
  TablePlayer player(image, robot);
  std::vector<double> q_first(nj, 0.0), q_second(nj, 0.0), qd(nj), qdd(nj);
  for (std::uint16_t k = 0; k < half; ++k) {
    const std::uint32_t t_us = gt_key_time_us(&view, k);
    if (gt_key_time_us(&view, static_cast<std::uint16_t>(k + half)) != t_us + step_us)
      return "its second half is not timed as its first";
    player.state(t_us, q_first.data(), qd.data(), qdd.data());
    player.state(t_us + step_us, q_second.data(), qd.data(), qdd.data());
    for (int m = 0; m < nj; ++m) {
      const double off_rad = std::abs(q_second[m] - q_first[mirror[m]]);
      if (off_rad > kMirrorToleranceRad)
        return "its second half is not the mirror image of its first (" + model.bodies[m + 1].joint_name +
               text(" at %.3f s is %.2f deg off)", (t_us + step_us) * 1e-6, deg_from_rad(off_rad));
    }
  }

  // 3. Both soles flat on the ground where the filter's steps begin: the swing sole's height and tilt
  // in the stance sole's frame, as the dense check measures them at the step ends.
  const CheckLimits limits;
  dynamics::Data data(model);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(model.nq);
  q[6] = 1.0;  // the base at the origin, identity quaternion (x, y, z, w)
  for (const bool right_stance : {true, false}) {
    const std::uint32_t t_us = right_stance ? 0 : step_us;
    player.state(t_us, q_first.data(), qd.data(), qdd.data());
    q.tail(nj) = Eigen::Map<const Eigen::VectorXd>(q_first.data(), nj);
    dynamics::forwardKinematics(model, data, q);
    const dynamics::SE3Tpl<double> stance = dynamics::framePlacement(model, data, right_stance ? biped.right_sole : biped.left_sole);
    const dynamics::SE3Tpl<double> swing = dynamics::framePlacement(model, data, right_stance ? biped.left_sole : biped.right_sole);
    const dynamics::SE3Tpl<double> swing_in_stance = stance.inverse() * swing;
    const double height_m = std::abs(swing_in_stance.translation.z());
    const double tilt_rad = std::acos(std::clamp(swing_in_stance.rotation(2, 2), -1.0, 1.0));
    if (height_m > limits.ground_tolerance_m || tilt_rad > limits.ground_tilt_rad)
      return text("its steps do not start with both soles flat on the ground (at %.3f s the swing sole is "
                  "%.1f mm off the stance sole's plane and tilted %.1f deg)",
                  t_us * 1e-6, 1e3 * height_m, deg_from_rad(tilt_rad));
  }
  // 4. The trailing (left) sole leaves the ground within the step: a filter step may begin with a
  // double-support phase, during which that sole stands where it stood at t = 0 (within the dense
  // check's ground tolerance and drift bound).
  const auto left_in_right = [&](std::uint32_t t_us) {
    player.state(t_us, q_first.data(), qd.data(), qdd.data());
    q.tail(nj) = Eigen::Map<const Eigen::VectorXd>(q_first.data(), nj);
    dynamics::forwardKinematics(model, data, q);
    return dynamics::framePlacement(model, data, biped.right_sole).inverse() *
           dynamics::framePlacement(model, data, biped.left_sole);
  };
  const dynamics::SE3Tpl<double> at_start = left_in_right(0);
  std::uint32_t standing_us = 0;
  for (std::uint32_t t_us = kScanStepUs; t_us < step_us; t_us += kScanStepUs) {
    const dynamics::SE3Tpl<double> now = left_in_right(t_us);
    const double height_m = std::abs(now.translation.z());
    const double moved_m = (now.translation - at_start.translation).norm();
    if (height_m > limits.ground_tolerance_m || moved_m > kTrailingSoleDriftM) break;
    standing_us = t_us;
  }
  if (standing_us + kScanStepUs >= step_us) return "its trailing sole never leaves the ground";
  // The filter puts a key where the phase ends; the sole then rises slowly (it left at rest), so the
  // phase is the last key it still stood at.
  std::uint32_t double_support_us = 0;
  for (std::uint16_t k = 1; k < half; ++k)
    if (gt_key_time_us(&view, k) <= standing_us) double_support_us = gt_key_time_us(&view, k);
  *double_support_us_out = double_support_us;
  *step_us_out = step_us;
  return "";
}

}  // namespace

StrideSupport::StrideSupport(const std::vector<std::uint8_t>& image, const robot::Robot& robot) {
  gt_table_t view;
  const gt_status_t status = gt_table_open(&view, image.data(), image.size());
  if (status != GT_OK) throw std::invalid_argument(std::string("not a valid gait table: ") + gt_status_text(status));
  duration_us_ = view.duration_us;
  why_unplanned_ = unplannedReason(view, image, robot, &step_us_, &double_support_us_);
  planned_ = why_unplanned_.empty();
}

const char* StrideSupport::at(std::uint32_t t_us) const {
  if (!planned_) return "none";
  // The filter's own phase rule, with the double-support phase the table shows.
  constexpr double kSecondsPerMicro = 1e-6;
  return dynamics::supportName(
      strideSupport(t_us * kSecondsPerMicro, step_us_ * kSecondsPerMicro, double_support_us_ * kSecondsPerMicro));
}

}  // namespace gait::filter
