#include "gait/filter/stride_table.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace gait::filter {
namespace {

constexpr double kMicrosPerSecond = 1e6;
constexpr double kPositionScale = GT_POS_ONE;             // Q4
constexpr double kVelocityScale = 1 << GT_VEL_FRAC_BITS;  // Q2
constexpr double kVelocityMaxQ = std::numeric_limits<std::int16_t>::max();

// The support of stride time first_step ? in_step_s : T + in_step_s, for in_step_s in [0, T].
dynamics::Support stepSupport(bool first_step, double in_step_s, double double_support_s) {
  if (double_support_s > 0.0 && in_step_s <= double_support_s) return dynamics::Support::kDouble;
  return first_step ? dynamics::Support::kRight : dynamics::Support::kLeft;
}

}  // namespace

std::vector<int> mirrorIndex(const dynamics::Model& model) {
  const int nj = model.njoints();
  std::vector<int> mirror(nj);
  for (int m = 0; m < nj; ++m) {
    const std::string& name = model.bodies[m + 1].joint_name;
    mirror[m] = m;
    const bool right = name.rfind("r_", 0) == 0, left = name.rfind("l_", 0) == 0;
    if (right || left) {
      const int partner = model.bodyIndex(std::string(right ? "l_" : "r_") + name.substr(2));
      if (partner > 0) mirror[m] = partner - 1;
    }
  }
  return mirror;
}

dynamics::Support strideSupport(double t_s, double step_s, double double_support_s) {
  const double stride_s = 2.0 * step_s;
  const double t = t_s - stride_s * std::floor(t_s / stride_s);
  const bool first_step = t < step_s;
  return stepSupport(first_step, first_step ? t : t - step_s, double_support_s);
}

dynamics::Support strideState(const StepProblem& problem, const std::vector<double>& x, const std::vector<int>& mirror,
                              double t_s, double* q_b, double* qd_b, double* qdd_b) {
  const double T = problem.config().step_s;
  const dynamics::Support support = stepSupport(t_s < T, t_s < T ? t_s : t_s - T, problem.config().double_support_s);
  if (t_s < T) {
    problem.jointState(x.data(), t_s, q_b, qd_b, qdd_b);
    return support;
  }
  const int nj = static_cast<int>(mirror.size());
  // Scratch of the mirror step: a thread-local buffer sized once, so sampling does not allocate.
  thread_local std::vector<double> q, qd, qdd;
  q.resize(nj);
  qd.resize(nj);
  qdd.resize(nj);
  problem.jointState(x.data(), t_s - T, q.data(), qd.data(), qdd.data());
  for (int m = 0; m < nj; ++m) {
    q_b[m] = q[mirror[m]];
    qd_b[m] = qd[mirror[m]];
    qdd_b[m] = qdd[mirror[m]];
  }
  return support;
}

std::vector<std::uint8_t> writeStrideTable(const StepProblem& problem, const std::vector<double>& x,
                                           const robot::ServoMap& servos, const std::string& name,
                                           std::uint16_t tick_us) {
  const dynamics::Model& model = problem.biped().model;
  const std::vector<int> mirror = mirrorIndex(model);
  const int nj = model.njoints();
  const std::size_t joints = servos.channels.size();
  std::vector<int> model_index(joints);
  std::vector<std::uint8_t> ids(joints);
  for (std::size_t j = 0; j < joints; ++j) {
    const int body = model.bodyIndex(servos.channels[j].joint);
    if (body < 0) throw std::invalid_argument(servos.source + ": " + servos.channels[j].joint + " is not a model joint");
    model_index[j] = body - 1;
    ids[j] = servos.channels[j].dxl_id;
  }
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
  const int per_step = static_cast<int>(step_keys.size());
  const int segments = 2 * per_step;  // both steps of the stride
  const gt_layout_t layout{static_cast<std::uint8_t>(joints), static_cast<std::uint16_t>(segments + 1), tick_us,
                           GT_FLAG_LOOP, ids.data(), name.c_str()};
  std::vector<std::uint8_t> image(gt_image_bytes(layout.joint_count, layout.key_count));
  if (image.empty() || gt_image_init(image.data(), image.size(), &layout) == 0)
    throw std::invalid_argument("a stride of " + std::to_string(segments + 1) + " keys does not fit a table");
  std::vector<double> q(nj), qd(nj), qdd(nj);
  std::vector<std::int16_t> pos_q(joints), vel_q(joints), first_pos(joints), first_vel(joints);
  for (int k = 0; k <= segments; ++k) {
    const bool second_step = k >= per_step;
    const auto& key = step_keys[static_cast<std::size_t>(k % per_step)];
    const auto time_us = k == segments ? static_cast<std::uint32_t>(2 * step_us)
                                       : static_cast<std::uint32_t>(key.second + (second_step ? step_us : 0));
    if (k == segments) {  // GT_FLAG_LOOP: the last key repeats the first exactly
      pos_q = first_pos;
      vel_q = first_vel;
    } else {
      strideState(problem, x, mirror, key.first + (second_step ? T : 0.0), q.data(), qd.data(), qdd.data());
      for (std::size_t j = 0; j < joints; ++j) {
        const robot::ServoChannel& channel = servos.channels[j];
        const double units = channel.units_from_rad(q[model_index[j]]);
        const long p = std::lround(units * kPositionScale);
        if (p < 0 || p > GT_POS_MAX_Q)
          throw std::invalid_argument(channel.joint + " would need servo position " + std::to_string(units) +
                                      ", outside 0..1023");
        const double v = std::round(channel.units_per_s_from_rad_per_s(qd[model_index[j]]) * kVelocityScale);
        if (std::abs(v) > kVelocityMaxQ)
          throw std::invalid_argument(channel.joint + " moves faster than a table stores");
        pos_q[j] = static_cast<std::int16_t>(p);
        vel_q[j] = static_cast<std::int16_t>(v);
      }
      if (k == 0) {
        first_pos = pos_q;
        first_vel = vel_q;
      }
    }
    gt_image_set_key(image.data(), static_cast<std::uint16_t>(k), time_us, pos_q.data(), vel_q.data());
  }
  gt_image_seal(image.data());
  gt_table_t view;
  const gt_status_t status = gt_table_open(&view, image.data(), image.size());
  if (status != GT_OK) throw std::logic_error(std::string("the stride table fails its own check: ") + gt_status_text(status));
  return image;
}

TablePlayer::TablePlayer(std::vector<std::uint8_t> image, const robot::ServoMap& servos, const dynamics::Model& model)
    : image_(std::move(image)) {
  const gt_status_t status = gt_table_open(&view_, image_.data(), image_.size());
  if (status != GT_OK) throw std::invalid_argument(std::string("not a valid gait table: ") + gt_status_text(status));
  gt_interp_init(&interp_);
  for (std::uint8_t j = 0; j < view_.joint_count; ++j) {
    const robot::ServoChannel* channel = servos.find_id(view_.dxl_id[j]);
    if (channel == nullptr) throw std::invalid_argument("the table drives ID " + std::to_string(view_.dxl_id[j]) +
                                                        ", which " + servos.source + " does not map");
    const int body = model.bodyIndex(channel->joint);
    if (body < 0) throw std::invalid_argument(channel->joint + " is not a model joint");
    channels_.push_back(*channel);
    model_index_.push_back(body - 1);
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
