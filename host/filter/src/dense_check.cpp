#include "gait/filter/dense_check.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <sstream>

#include "gait/common/angles.hpp"
#include "gait/dynamics/center_of_mass.hpp"

namespace gait::filter {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// What each kind of check reports: its name, the unit of its values, and whether its limit is a
// maximum (value <= limit) or a minimum.
struct KindSpec {
  CheckKind kind;
  const char* name;
  const char* unit;
  bool upper;
};
constexpr KindSpec kKindSpecs[] = {
    {CheckKind::kTorque, "torque", "N·m", true},
    {CheckKind::kNormalForce, "normal_force", "N", false},
    {CheckKind::kFrictionRatio, "friction_ratio", "", true},
    {CheckKind::kZmpMargin, "zmp_margin", "m", false},
    {CheckKind::kJointPosition, "joint_position_beyond_limit", "rad", true},
    {CheckKind::kJointSpeed, "joint_speed_over_limit", "rad/s", true},
    {CheckKind::kSwingSoleHeight, "swing_sole_height", "m", false},
    {CheckKind::kSwingClearanceMidStep, "swing_clearance_mid_step", "m", false},
    {CheckKind::kFootGap, "foot_gap", "m", false},
    {CheckKind::kSwingSoleOffGroundAtStepEnds, "swing_sole_off_ground_at_step_ends", "m", true},
    {CheckKind::kSwingSoleTiltAtStepEnds, "swing_sole_tilt_at_step_ends", "rad", true},
    {CheckKind::kTrailingSoleDrift, "trailing_sole_drift", "m", true},
    {CheckKind::kTrailingSoleTurn, "trailing_sole_turn", "rad", true},
    {CheckKind::kTorsoTilt, "torso_tilt", "rad", true},
    {CheckKind::kCapturePoint, "capture_point_margin", "m", false},
    {CheckKind::kServoDrive, "servo_drive", "N·m", true},
};
constexpr bool specsInKindOrder() {
  for (std::size_t k = 0; k < std::size(kKindSpecs); ++k)
    if (static_cast<std::size_t>(kKindSpecs[k].kind) != k) return false;
  return std::size(kKindSpecs) == kCheckKindCount;
}
static_assert(specsInKindOrder(), "kKindSpecs lists every CheckKind once, in the enum's order");

const KindSpec& spec(CheckKind kind) { return kKindSpecs[static_cast<std::size_t>(kind)]; }

// Tracks the worst sample of one constraint.
struct Tracker {
  ConstraintCheck check;
  bool any = false;
  void add(double value, double t_s, const std::string& joint = {}) {
    // Not a number (no ZMP without a normal force) counts as the worst possible value.
    if (std::isnan(value)) value = check.upper ? kInfinity : -kInfinity;
    if (!any || (check.upper ? value > check.worst : value < check.worst)) {
      check.worst = value;
      check.time_s = t_s;
      check.joint = joint;
      any = true;
    }
  }
};

Tracker tracker(CheckKind kind, double limit) {
  Tracker t;
  t.check.kind = kind;
  t.check.unit = spec(kind).unit;
  t.check.upper = spec(kind).upper;
  t.check.limit = limit;
  return t;
}

// Signed distance (m) of point p from the boundary of the convex hull of `points`: positive inside.
// Andrew's monotone chain, then the nearest edge; a handful of points, so no cleverness.
double hullMargin(const Eigen::Vector2d& p, std::vector<Eigen::Vector2d> points) {
  std::sort(points.begin(), points.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  const auto turn = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> hull(2 * points.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {  // lower hull, counter-clockwise
    while (k >= 2 && turn(hull[k - 2], hull[k - 1], points[i]) <= 0.0) --k;
    hull[k++] = points[i];
  }
  for (std::size_t i = points.size() - 1, lower = k + 1; i-- > 0;) {  // upper hull
    while (k >= lower && turn(hull[k - 2], hull[k - 1], points[i]) <= 0.0) --k;
    hull[k++] = points[i];
  }
  double margin = kInfinity;
  for (std::size_t e = 0; e + 1 < k; ++e) {
    const Eigen::Vector2d edge = hull[e + 1] - hull[e];
    margin = std::min(margin, turn(hull[e], hull[e + 1], p) / edge.norm());
  }
  return margin;
}

}  // namespace

CheckLimits CheckLimits::from_config(const StepConfig& config, double weight_n) {
  CheckLimits limits;
  limits.torque_max_nm = config.torque_max_nm;
  limits.mu = config.mu;
  limits.min_normal_force_n = config.min_normal_force_fraction * weight_n;
  limits.zmp_margin_m = config.zmp_margin_m;
  limits.sole_length_m = config.sole_length_m;
  limits.sole_width_m = config.sole_width_m;
  limits.swing_clearance_m = config.swing_clearance_m;
  limits.foot_gap_m = config.foot_gap_m;
  limits.torso_tilt_max_rad = config.torso_tilt_max_rad;
  limits.servo_damping_nm_s_per_rad = config.servo_damping_nm_s_per_rad;
  limits.capture_margin_m = config.capture_margin_m;
  return limits;
}

const char* checkKindName(CheckKind kind) { return spec(kind).name; }

bool DenseCheck::passed() const {
  return std::all_of(checks.begin(), checks.end(), [](const ConstraintCheck& c) { return c.passed(); });
}

const ConstraintCheck* DenseCheck::find(CheckKind kind) const {
  for (const ConstraintCheck& c : checks)
    if (c.kind == kind) return &c;
  return nullptr;
}

std::string DenseCheck::failure_text() const {
  std::ostringstream text;
  text.precision(4);
  for (const ConstraintCheck& c : checks) {
    if (c.passed()) continue;
    text << checkKindName(c.kind) << (c.joint.empty() ? "" : " (" + c.joint + ")") << ": " << c.worst << " " << c.unit << " at t = "
         << c.time_s << " s, limit " << (c.upper ? "<= " : ">= ") << c.limit << " " << c.unit << ", beyond it by "
         << c.excess() << " " << c.unit << "\n";
  }
  return text.str();
}

DenseCheck denseCheck(const dynamics::Biped& biped, const CheckLimits& limits, double step_s, double double_support_s,
                      const StateFn& state,
                      const StateFn& reference, const std::function<double()>& disagreement, double rate_hz) {
  const dynamics::Model& model = biped.model;
  const int nj = biped.joint_count();
  dynamics::ContactData cd(model);
  const dynamics::SE3Tpl<double> stance_pose;  // the stance sole defines the world frame
  Eigen::VectorXd q(nj), qd(nj), qdd(nj), q_ref(nj), qd_ref(nj), qdd_ref(nj);
  const double half_l = 0.5 * limits.sole_length_m, half_w = 0.5 * limits.sole_width_m;

  Tracker torque = tracker(CheckKind::kTorque, limits.torque_max_nm);
  Tracker normal = tracker(CheckKind::kNormalForce, limits.min_normal_force_n);
  Tracker friction = tracker(CheckKind::kFrictionRatio, limits.mu);
  Tracker zmp = tracker(CheckKind::kZmpMargin, limits.zmp_margin_m);
  Tracker position = tracker(CheckKind::kJointPosition, 0.0);
  Tracker velocity = tracker(CheckKind::kJointSpeed, 0.0);
  Tracker height = tracker(CheckKind::kSwingSoleHeight, -limits.ground_tolerance_m);
  Tracker clearance = tracker(CheckKind::kSwingClearanceMidStep, limits.swing_clearance_m - limits.ground_tolerance_m);
  Tracker gap = tracker(CheckKind::kFootGap, limits.foot_gap_m - limits.ground_tolerance_m);
  Tracker touchdown = tracker(CheckKind::kSwingSoleOffGroundAtStepEnds, limits.ground_tolerance_m);
  Tracker tilt = tracker(CheckKind::kSwingSoleTiltAtStepEnds, limits.ground_tilt_rad);
  Tracker drift = tracker(CheckKind::kTrailingSoleDrift, kTrailingSoleDriftM);
  Tracker turn = tracker(CheckKind::kTrailingSoleTurn, limits.ground_tilt_rad);
  Tracker torso_tilt = tracker(CheckKind::kTorsoTilt, limits.torso_tilt_max_rad);
  Tracker capture = tracker(CheckKind::kCapturePoint, limits.capture_margin_m);
  Tracker drive = tracker(CheckKind::kServoDrive, limits.torque_max_nm);

  DenseCheck out;
  out.joint_names.resize(nj);
  for (int m = 0; m < nj; ++m) out.joint_names[m] = model.bodies[m + 1].joint_name;
  out.max_torque_ratio.assign(nj, 0.0);
  out.torque_nm.assign(nj, {});
  out.q_rad.assign(nj, {});
  if (reference) out.q_ref_rad.assign(nj, {});
  std::vector<double> squared_deviation(nj, 0.0);
  out.min_zmp_margin_m = kInfinity;
  out.min_normal_force_n = kInfinity;
  out.min_torso_pitch_rad = out.min_torso_roll_rad = kInfinity;
  out.max_torso_pitch_rad = out.max_torso_roll_rad = -kInfinity;

  const double stride_s = 2.0 * step_s;
  const auto sample_count = static_cast<int>(std::llround(stride_s * rate_hz));
  // The regular samples, then the mid-step instants and the step ends, where the swing sole must be
  // clear of the ground, and on it.
  std::vector<double> times;
  for (int k = 0; k < sample_count; ++k) times.push_back(k / rate_hz);
  const std::size_t regular = times.size();
  const double mid_swing_s = 0.5 * (double_support_s + step_s);
  for (double t : {mid_swing_s, step_s + mid_swing_s}) times.push_back(t);
  for (double t : {0.0, step_s}) times.push_back(t);

  const dynamics::ContactTolerances checked, unchecked = dynamics::ContactTolerances::unchecked();
  dynamics::SE3Tpl<double> trailing_at_start;  // the trailing sole where the current double support began
  bool was_double = false;
  std::vector<Eigen::Vector2d> sole_corners(2 * 4);
  for (std::size_t k = 0; k < times.size(); ++k) {
    const double t = times[k];
    const dynamics::Support support = state(t, q.data(), qd.data(), qdd.data());
    const bool right = support == dynamics::Support::kRight;
    const bool both = support == dynamics::Support::kDouble;
    // In double support the world is the right sole's frame and the left sole is "the other" one; the
    // trailing sole drifts a little between the optimiser's points, which the drift check bounds.
    const int swing_frame = right || both ? biped.left_sole : biped.right_sole;
    const auto& s = dynamics::contactInverseDynamics(biped, cd, support, stance_pose, q, qd, qdd, both ? unchecked : checked);
    const dynamics::FootContactTpl<double>& foot = right || both ? s.right : s.left;
    const dynamics::SE3Tpl<double> swing = dynamics::framePlacement(model, cd.data, swing_frame);
    // Corners of the swing sole: lowest height, and the smallest lateral distance from the stance sole.
    double min_z = kInfinity, min_gap = kInfinity;
    const double outward = right || both ? 1.0 : -1.0;  // the left sole lies on +y of the right one
    for (double sx : {-1.0, 1.0})
      for (double sy : {-1.0, 1.0}) {
        const Eigen::Vector3d corner = swing.translation + swing.rotation * Eigen::Vector3d(sx * half_l, sy * half_w, 0.0);
        min_z = std::min(min_z, corner.z());
        min_gap = std::min(min_gap, outward * corner.y() - half_w);
      }
    if (k >= regular + 2) {  // a step end: the swing sole touches down flat (or stands, in double support)
      touchdown.add(std::abs(swing.translation.z()), t);
      tilt.add(std::acos(std::clamp(swing.rotation(2, 2), -1.0, 1.0)), t);
      continue;
    }
    if (k >= regular) {  // a mid-swing instant
      clearance.add(min_z, t);
      continue;
    }
    const bool first_step = t < step_s;
    // The leading sole's frame in the world: the right sole's (the world) in the first step, the left's
    // in the second, whose double support begins with the left sole just landed.
    const dynamics::SE3Tpl<double> leading = !both || first_step ? stance_pose : swing;
    double trailing_x = std::numeric_limits<double>::quiet_NaN(), trailing_y = trailing_x, trailing_yaw = trailing_x;
    if (both) {
      if (!was_double) trailing_at_start = swing;
      const dynamics::SE3Tpl<double> moved = trailing_at_start.inverse() * swing;
      drift.add(moved.translation.norm(), t);
      turn.add(std::acos(std::clamp(0.5 * (moved.rotation.trace() - 1.0), -1.0, 1.0)), t);
      const dynamics::SE3Tpl<double> trailing = leading.inverse() * (first_step ? swing : stance_pose);
      trailing_x = trailing.translation.x();
      trailing_y = trailing.translation.y();
      trailing_yaw = std::atan2(trailing.rotation(1, 0), trailing.rotation(0, 0));
    } else {
      height.add(min_z, t);
    }
    was_double = both;
    gap.add(min_gap, t);
    for (int m = 0; m < nj; ++m) {
      const auto& body = model.bodies[m + 1];
      torque.add(std::abs(s.tau_nm[m]), t, body.joint_name);
      drive.add(std::abs(s.tau_nm[m] + limits.servo_damping_nm_s_per_rad * qd[m]), t, body.joint_name);
      out.max_torque_ratio[m] = std::max(out.max_torque_ratio[m], std::abs(s.tau_nm[m]) / limits.torque_max_nm);
      position.add(std::max(q[m] - body.upper_rad, body.lower_rad - q[m]), t, body.joint_name);
      velocity.add(std::abs(qd[m]) - body.velocity_rad_s, t, body.joint_name);
      out.torque_nm[m].push_back(s.tau_nm[m]);
      out.q_rad[m].push_back(q[m]);
    }
    // Both feet's sums in double support; the other foot carries nothing in single support.
    const dynamics::FootContactTpl<double>& other = right || both ? s.left : s.right;
    const double normal_n = foot.normal_force_n + other.normal_force_n;
    const double friction_ratio = std::max(foot.friction_ratio, other.friction_ratio);
    const Eigen::Vector3d zmp_leading = leading.inverse().act(s.zmp_world_m);
    const double zx = zmp_leading.x(), zy = zmp_leading.y();
    double margin = -kInfinity;
    if (both) {  // the support polygon: both soles' corners in the leading sole's frame
      std::size_t c = 0;
      for (const dynamics::SE3Tpl<double>* sole : {&stance_pose, &swing})
        for (double sx : {-1.0, 1.0})
          for (double sy : {-1.0, 1.0})
            sole_corners[c++] = leading.inverse().act(sole->act(Eigen::Vector3d(sx * half_l, sy * half_w, 0.0))).head<2>();
    }
    if (std::isfinite(zx) && std::isfinite(zy)) {
      if (both) {
        margin = hullMargin(Eigen::Vector2d(zx, zy), sole_corners);
      } else {
        margin = std::min(half_l - std::abs(zx), half_w - std::abs(zy));
      }
    }
    normal.add(normal_n, t);
    friction.add(friction_ratio, t);
    zmp.add(margin, t);
    out.min_zmp_margin_m = std::min(out.min_zmp_margin_m, margin);
    out.max_friction_ratio = std::max(out.max_friction_ratio, friction_ratio);
    out.min_normal_force_n = std::min(out.min_normal_force_n, normal_n);
    // The torso in the leading sole's frame, whose z is up (the sole lies flat on the ground; the raw
    // retarget's trailing sole need not): its last row gives the tilt, pitch about y (x tipping down),
    // then roll about x.
    const Eigen::Matrix3d torso = leading.rotation.transpose() * s.base_pose.rotation;
    const double torso_pitch = std::atan2(-torso(2, 0), std::hypot(torso(2, 1), torso(2, 2)));
    const double torso_roll = std::atan2(torso(2, 1), torso(2, 2));
    out.min_torso_pitch_rad = std::min(out.min_torso_pitch_rad, torso_pitch);
    out.max_torso_pitch_rad = std::max(out.max_torso_pitch_rad, torso_pitch);
    out.min_torso_roll_rad = std::min(out.min_torso_roll_rad, torso_roll);
    out.max_torso_roll_rad = std::max(out.max_torso_roll_rad, torso_roll);
    torso_tilt.add(std::max(std::abs(torso_pitch), std::abs(torso_roll)), t);
    {
      Eigen::Vector3d com, com_velocity;
      dynamics::centerOfMassState(model, cd.data, com, com_velocity);
      const Eigen::Vector3d capture_world(com.x() + com_velocity.x() * std::sqrt(com.z() / kGravityM_s2),
                                          com.y() + com_velocity.y() * std::sqrt(com.z() / kGravityM_s2), 0.0);
      const Eigen::Vector3d capture_leading = leading.inverse().act(capture_world);
      const double capture_margin =
          both ? hullMargin(capture_leading.head<2>(), sole_corners)
               : std::min(half_l - std::abs(capture_leading.x()), half_w - std::abs(capture_leading.y()));
      capture.add(capture_margin, t);
      out.capture_x_m.push_back(capture_leading.x());
      out.capture_y_m.push_back(capture_leading.y());
    }
    out.torso_pitch_rad.push_back(torso_pitch);
    out.torso_roll_rad.push_back(torso_roll);
    if (disagreement)
      out.max_interpolator_disagreement_units = std::max(out.max_interpolator_disagreement_units, disagreement());
    if (reference) {
      reference(t, q_ref.data(), qd_ref.data(), qdd_ref.data());
      for (int m = 0; m < nj; ++m) {
        squared_deviation[m] += (q[m] - q_ref[m]) * (q[m] - q_ref[m]);
        out.q_ref_rad[m].push_back(q_ref[m]);
      }
    }
    out.time_s.push_back(t);
    out.support.push_back(static_cast<int>(support));
    out.zmp_x_m.push_back(zx);
    out.zmp_y_m.push_back(zy);
    out.normal_force_n.push_back(normal_n);
    const Eigen::Vector2d tangential = (foot.wrench_world + other.wrench_world).head<2>();
    out.tangential_force_n.push_back(tangential.norm());
    out.trailing_x_m.push_back(trailing_x);
    out.trailing_y_m.push_back(trailing_y);
    out.trailing_yaw_rad.push_back(trailing_yaw);
  }
  out.samples = static_cast<int>(regular);
  if (reference) {
    out.rms_deviation_deg.resize(nj);
    for (int m = 0; m < nj; ++m) out.rms_deviation_deg[m] = deg_from_rad(std::sqrt(squared_deviation[m] / static_cast<double>(regular)));
  }
  for (Tracker* t : {&torque, &normal, &friction, &zmp, &position, &velocity, &height, &clearance, &gap, &touchdown, &tilt})
    out.checks.push_back(t->check);
  if (double_support_s > 0.0)
    for (Tracker* t : {&drift, &turn}) out.checks.push_back(t->check);
  if (std::isfinite(limits.torso_tilt_max_rad)) out.checks.push_back(torso_tilt.check);
  if (std::isfinite(limits.capture_margin_m)) out.checks.push_back(capture.check);
  if (limits.servo_damping_nm_s_per_rad > 0.0) out.checks.push_back(drive.check);
  return out;
}

}  // namespace gait::filter
