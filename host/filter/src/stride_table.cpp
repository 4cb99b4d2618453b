#include "gait/filter/stride_table.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace gait::filter {
namespace {

constexpr double kMicrosPerSecond = 1e6;
constexpr double kPositionScale = GT_POS_ONE;             // Q4
constexpr double kVelocityScale = 1 << GT_VEL_FRAC_BITS;  // Q2

// The support of stride time first_step ? in_step_s : T + in_step_s, for in_step_s in [0, T].
dynamics::Support stepSupport(bool first_step, double in_step_s, double double_support_s) {
  if (double_support_s > 0.0 && in_step_s <= double_support_s) return dynamics::Support::kDouble;
  return first_step ? dynamics::Support::kRight : dynamics::Support::kLeft;
}

}  // namespace

dynamics::Support strideSupport(double t_s, double step_s, double double_support_s) {
  const double stride_s = 2.0 * step_s;
  const double t = t_s - stride_s * std::floor(t_s / stride_s);
  const bool first_step = t < step_s;
  return stepSupport(first_step, first_step ? t : t - step_s, double_support_s);
}

dynamics::Support strideState(const StepProblem& problem, const std::vector<double>& x, double t_s, double* q_b,
                              double* qd_b, double* qdd_b) {
  const std::vector<int>& mirror = problem.mirror();
  const double T = problem.config().step_s;
  const dynamics::Support support = stepSupport(t_s < T, t_s < T ? t_s : t_s - T, problem.config().double_support_s);
  if (t_s < T) {
    problem.joint_state(x.data(), t_s, q_b, qd_b, qdd_b);
    return support;
  }
  const int nj = static_cast<int>(mirror.size());
  // Scratch of the mirror step: a thread-local buffer sized once, so sampling does not allocate.
  thread_local std::vector<double> q, qd, qdd;
  q.resize(nj);
  qd.resize(nj);
  qdd.resize(nj);
  problem.joint_state(x.data(), t_s - T, q.data(), qd.data(), qdd.data());
  for (int m = 0; m < nj; ++m) {
    q_b[m] = q[mirror[m]];
    qd_b[m] = qd[mirror[m]];
    qdd_b[m] = qdd[mirror[m]];
  }
  return support;
}

std::vector<std::uint8_t> writeStrideTable(const StepProblem& problem, const std::vector<double>& x,
                                           const robot::Robot& robot, const table::TableHeader& header) {
  const int nj = problem.biped().joint_count();
  const std::size_t joints = robot.servos.channels.size();
  const int spans = problem.spline().spans();
  const double T = problem.config().step_s;
  const double S = problem.config().double_support_s;
  const auto step_us = static_cast<std::uint64_t>(std::llround(T * kMicrosPerSecond));
  // The keys of one step: every knot, and the end of the double-support phase, so that the table shows
  // where it ends (StrideSupport reads it back). Splitting a knot span there loses nothing: the two
  // Hermite segments through the split point's position and velocity are the span's own cubic.
  std::vector<std::pair<double, std::uint32_t>> step_keys;  // (t_s, time_us)
  for (int k = 0; k < spans; ++k)
    step_keys.emplace_back(T * k / spans, static_cast<std::uint32_t>((static_cast<std::uint64_t>(k) * step_us + spans / 2) / spans));
  const auto ds_us = static_cast<std::uint32_t>(std::llround(S * kMicrosPerSecond));
  if (S > 0.0 && std::none_of(step_keys.begin(), step_keys.end(), [&](const auto& key) { return key.second == ds_us; })) {
    step_keys.emplace_back(S, ds_us);
    std::sort(step_keys.begin(), step_keys.end());
  }
  // Both steps of the stride; the writer closes the loop at 2T.
  std::vector<table::Key> keys;
  std::vector<double> q(nj), qd(nj), qdd(nj);
  for (int step = 0; step < 2; ++step) {
    for (const auto& [t_s, time_us] : step_keys) {
      strideState(problem, x, t_s + step * T, q.data(), qd.data(), qdd.data());
      table::Key key;
      key.time_us = static_cast<std::uint32_t>(time_us + step * step_us);
      for (std::size_t j = 0; j < joints; ++j) {
        const int m = robot.coordinate_of(robot.servos.channels[j]);
        key.q_rad.push_back(q[m]);
        key.qd_rad_s.push_back(qd[m]);
      }
      keys.push_back(std::move(key));
    }
  }
  return table::write_looping_table(keys, static_cast<std::uint32_t>(2 * step_us), robot.servos, header);
}

TablePlayer::TablePlayer(std::vector<std::uint8_t> image, const robot::Robot& robot) : image_(std::move(image)) {
  const robot::ServoMap& servos = robot.servos;
  const gt_status_t status = gt_table_open(&view_, image_.data(), image_.size());
  if (status != GT_OK) throw std::invalid_argument(std::string("not a valid gait table: ") + gt_status_text(status));
  gt_interp_init(&interp_);
  for (std::uint8_t j = 0; j < view_.joint_count; ++j) {
    const robot::ServoChannel* channel = servos.find_id(view_.dxl_id[j]);
    if (channel == nullptr) throw std::invalid_argument("the table drives ID " + std::to_string(view_.dxl_id[j]) +
                                                        ", which " + servos.source + " does not map");
    channels_.push_back(*channel);
    model_index_.push_back(robot.coordinate_of(*channel));
  }
  pos_q_.assign(GT_MAX_JOINTS, 0);
}

double TablePlayer::state(std::uint32_t t_us, double* q_b, double* qd_b, double* qdd_b) {
  gt_interp_sample(&interp_, &view_, t_us, pos_q_.data());
  if (view_.flags & GT_FLAG_LOOP) t_us %= view_.duration_us;
  // The segment holding t: keys are few and sampling runs forward, so step from the last one.
  if (gt_key_time_us(&view_, segment_) > t_us) segment_ = 0;
  while (segment_ + 2 < view_.key_count && gt_key_time_us(&view_, static_cast<std::uint16_t>(segment_ + 1)) <= t_us)
    ++segment_;
  const auto k1 = static_cast<std::uint16_t>(segment_ + 1);
  const double t0_us = gt_key_time_us(&view_, segment_);
  const double length_s = (gt_key_time_us(&view_, k1) - t0_us) / kMicrosPerSecond;
  const double s = (t_us - t0_us) / kMicrosPerSecond / length_s;
  double largest_disagreement = 0.0;
  for (std::uint8_t j = 0; j < view_.joint_count; ++j) {
    const double p0 = gt_key_position_q(&view_, segment_, j) / kPositionScale;
    const double p1 = gt_key_position_q(&view_, k1, j) / kPositionScale;
    const double m0 = gt_key_velocity_q(&view_, segment_, j) / kVelocityScale * length_s;
    const double m1 = gt_key_velocity_q(&view_, k1, j) / kVelocityScale * length_s;
    // Cubic Hermite basis and its derivatives in s.
    const double s2 = s * s, s3 = s2 * s;
    const double p = (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * m0 + (-2 * s3 + 3 * s2) * p1 + (s3 - s2) * m1;
    const double dp = (6 * s2 - 6 * s) * p0 + (3 * s2 - 4 * s + 1) * m0 + (-6 * s2 + 6 * s) * p1 + (3 * s2 - 2 * s) * m1;
    const double ddp = (12 * s - 6) * p0 + (6 * s - 4) * m0 + (-12 * s + 6) * p1 + (6 * s - 2) * m1;
    const double played_units = pos_q_[j] / kPositionScale;
    largest_disagreement = std::max(largest_disagreement, std::abs(played_units - p));
    const robot::ServoChannel& channel = channels_[j];
    const int m = model_index_[j];
    const double rad_per_unit = 1.0 / (channel.direction * robot::kServoUnitsPerRad);
    q_b[m] = channel.rad_from_units(played_units);
    qd_b[m] = dp / length_s * rad_per_unit;
    qdd_b[m] = ddp / (length_s * length_s) * rad_per_unit;
  }
  return largest_disagreement;
}

}  // namespace gait::filter
