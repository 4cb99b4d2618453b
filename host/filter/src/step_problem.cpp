#include "gait/filter/step_problem.hpp"

#include <Eigen/Cholesky>
#include <unsupported/Eigen/AutoDiff>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "gait/dynamics/center_of_mass.hpp"

namespace gait::filter {
namespace {

// AutoDiff directions: q, q̇, q̈ of the 12 leg joints. A fixed size keeps the derivative vectors on the
// stack, so the point evaluation never touches the heap.
constexpr int kStateDerivs = 3 * kFilteredJointCount;
using Derivs = Eigen::Matrix<double, kStateDerivs, 1>;
using AD = Eigen::AutoDiffScalar<Derivs>;

// Rows of one collocation point (see the file comment of step_problem.hpp).
constexpr int kRowNormal = 0;
constexpr int kRowFriction = 1;
constexpr int kRowTorque = 2;  // 1 row per joint: Γ² ≤ limit²
constexpr int kSoleCorners = 4;
// The corner signs (x, y) of the sole rectangle.
constexpr std::array<std::array<double, 2>, kSoleCorners> kCornerSign = {{{1, 1}, {1, -1}, {-1, 1}, {-1, -1}}};

// Rows are scaled so that 1 is a physically relevant amount: a centimetre for positions.
constexpr double kLengthScaleM = 0.01;
// Two collocation times this close are one point.
constexpr double kSameTimeS = 1e-9;

// Composite Gauss–Legendre, 5 nodes (exact to degree 9) on each of kQuadratureSubdivisions pieces of a
// knot span: products of two cubic basis functions (degree 6) are integrated exactly, the reference
// (a spline on another grid) to well below a micro-radian².
constexpr int kQuadratureSubdivisions = 4;
constexpr std::array<double, 5> kGaussNode = {0.0, -0.5384693101056831, 0.5384693101056831, -0.9061798459386640,
                                              0.9061798459386640};
constexpr std::array<double, 5> kGaussWeight = {0.5688888888888889, 0.4786286704993665, 0.4786286704993665,
                                                0.2369268850561891, 0.2369268850561891};

}  // namespace

std::array<int, kFilteredJointCount> filteredCoordinates(const robot::Robot& robot) {
  std::array<int, kFilteredJointCount> coordinates{};
  for (int j = 0; j < kFilteredJointCount; ++j)
    coordinates[static_cast<std::size_t>(j)] = robot.legs[static_cast<std::size_t>(j & 1)].joint[legJointOf(j)];
  return coordinates;
}

const char* constraintKindName(ConstraintKind kind) {
  switch (kind) {
    case ConstraintKind::kNormalForce: return "normal_force";
    case ConstraintKind::kFriction: return "friction";
    case ConstraintKind::kTorque: return "torque";
    case ConstraintKind::kZmp: return "zmp";
    case ConstraintKind::kSwingHeight: return "swing_height";
    case ConstraintKind::kFootGap: return "foot_gap";
    case ConstraintKind::kJointVelocity: return "joint_velocity";
    case ConstraintKind::kPeriodicPosition: return "periodic_position";
    case ConstraintKind::kPeriodicVelocity: return "periodic_velocity";
    case ConstraintKind::kSwingOnGround: return "swing_on_ground";
    case ConstraintKind::kSwingFlat: return "swing_flat";
    case ConstraintKind::kFootLoad: return "foot_load";
    case ConstraintKind::kTrailingSoleFixed: return "trailing_sole_fixed";
    case ConstraintKind::kTorsoTilt: return "torso_tilt";
    case ConstraintKind::kCapturePoint: return "capture_point";
  }
  return "?";
}

struct StepProblem::AutoDiffState {
  explicit AutoDiffState(const dynamics::Biped& source)
      : biped(source.cast<AD>()),
        cd(this->biped.model),
        q(dynamics::VectorX<AD>::Zero(source.joint_count())),
        qd(dynamics::VectorX<AD>::Zero(source.joint_count())),
        qdd(dynamics::VectorX<AD>::Zero(source.joint_count())) {}
  dynamics::BipedTpl<AD> biped;
  dynamics::ContactDataTpl<AD> cd;
  dynamics::VectorX<AD> q, qd, qdd;
  dynamics::SE3Tpl<AD> stance;  // identity: the stance sole defines the world frame
};

namespace {
// Rows of a point, computed at every point, each point's constraints a subset (see the constructor):
// normal force, friction (right sole), 1 per joint; the centre of pressure inside the shrunk sole, 4 for
// the right sole (in single support: the ZMP) and 4 for the left (double support); 4 swing-sole heights,
// 4 foot gaps; double support's left friction and both feet's load; the torso's tilt (pitch and roll,
// each way) and the capture point (4 sides of its rectangle); then the left sole's placement:
// height, two tilt components, x, y and the yaw component R(1,0) (equalities: the first 3 at t = 0, all
// 6 at the points that hold the trailing sole).
constexpr int kDoubleSupportRows = 3;  // left friction, right load, left load
constexpr int kSolePlacementRows = 6;
constexpr int kEqualityPointRows = 3;  // at t = 0: height and tilt
int rowZmp(int nj) { return kRowTorque + nj; }
int rowHeight(int nj) { return rowZmp(nj) + 2 * kSoleCorners; }
int rowGap(int nj) { return rowHeight(nj) + kSoleCorners; }
int rowDoubleSupport(int nj) { return rowGap(nj) + kSoleCorners; }
constexpr int kTorsoRows = 4;
constexpr int kCaptureRows = 6;  // 4 in single support
int rowTorso(int nj) { return rowDoubleSupport(nj) + kDoubleSupportRows; }
int rowCapture(int nj) { return rowTorso(nj) + kTorsoRows; }
// Values for the posture cost, no constraint: the capture point (x, y) and the torso's R(2,0), R(2,1).
constexpr int kPostureRows = 4;
int rowPosture(int nj) { return rowCapture(nj) + kCaptureRows; }
int rowEquality(int nj) { return rowPosture(nj) + kPostureRows; }
int pointRows(int nj) { return rowEquality(nj) + kSolePlacementRows; }
// The placement rows that are differences from point 0's (x, y, yaw); the others are absolute.
constexpr int kFirstRelativePlacementRow = 3;
}  // namespace

StepProblem::StepProblem(const robot::Robot& robot, const StepConfig& config, const ReferenceFn& reference)
    : biped_(robot.biped),
      mirror_(robot.mirror),
      config_(config),
      spline_(config.step_s, config.control_points),
      leg_model_index_(filteredCoordinates(robot)) {
  config_.sole_length_m = robot.legs[robot::kRightLeg].sole_length_m;
  config_.sole_width_m = robot.legs[robot::kRightLeg].sole_width_m;
  const dynamics::Model& model = biped_.model;
  const int nj = biped_.joint_count();
  if (config.collocation_points < kMinCollocationPoints || config.collocation_points % 2 == 0)
    throw std::invalid_argument("the number of collocation points must be odd and at least 3 (t = T/2 is one)");
  if (!(config.torque_max_nm > 0.0) || !(config.torque_margin >= 0.0 && config.torque_margin < 1.0))
    throw std::invalid_argument("the torque limit must be positive and its margin in [0, 1)");
  if (!(config.mu > 0.0)) throw std::invalid_argument("the friction coefficient must be positive");
  if (!(config_.zmp_margin_m >= 0.0) || 2.0 * config_.zmp_margin_m >= std::min(config_.sole_length_m, config_.sole_width_m))
    throw std::invalid_argument("the ZMP margin must be non-negative and leave part of the sole");
  if (!(config.double_support_s >= 0.0) || !(config.double_support_s < 0.5 * config.step_s))
    throw std::invalid_argument("the double-support phase must be at least 0 and shorter than half the step");
  if (std::isfinite(config.capture_margin_m) && !(config.double_support_s > 0.0))
    throw std::invalid_argument("the capture-point margin needs a double-support phase: the capture point cannot jump "
                                "from one sole to the other at an instantaneous change of support");
  if (std::isfinite(config.capture_margin_m) && 2.0 * config.capture_margin_m >= std::min(config_.sole_length_m, config_.sole_width_m))
    throw std::invalid_argument("the capture-point margin must leave part of the sole");
  if (!(config.torso_tilt_max_rad > 0.0)) throw std::invalid_argument("the torso tilt bound must be positive");
  if (config_.fixed_q_b.empty()) config_.fixed_q_b.assign(nj, 0.0);
  if (static_cast<int>(config_.fixed_q_b.size()) != nj)
    throw std::invalid_argument("the fixed pose has " + std::to_string(config_.fixed_q_b.size()) + " joints, the model " +
                                std::to_string(nj));
  // The joints the filter does not move must be their own mirror image.
  for (int m = 0; m < nj; ++m) {
    const bool filtered = std::find(leg_model_index_.begin(), leg_model_index_.end(), m) != leg_model_index_.end();
    if (!filtered && config_.fixed_q_b[m] != config_.fixed_q_b[mirror_[m]])
      throw std::invalid_argument("the arm pose is not mirror symmetric at " + model.bodies[m + 1].joint_name);
  }
  weight_n_ = model.total_mass() * kGravityM_s2;
  const int K = config.control_points;
  const int n = variable_count();
  const int N = config.collocation_points;

  // Bounds: joint position limits on the control points (convex hull).
  lower_.resize(n);
  upper_.resize(n);
  for (int j = 0; j < kFilteredJointCount; ++j) {
    const auto& body = model.bodies[leg_model_index_[j] + 1];
    for (int k = 0; k < K; ++k) {
      lower_[j * K + k] = body.lower_rad + config.position_margin_rad;
      upper_[j * K + k] = body.upper_rad - config.position_margin_rad;
    }
  }

  // Collocation points: the uniform grid, and with a double-support phase its end and the swing's middle.
  const double S = config.double_support_s, T = config.step_s;
  const double mid_swing_s = 0.5 * (S + T);
  for (int i = 0; i < N; ++i) times_.push_back(T * i / (N - 1));
  const auto on_grid = [&](double t) {
    return std::any_of(times_.begin(), times_.end(), [&](double u) { return std::abs(u - t) <= kSameTimeS; });
  };
  // The trailing sole is held at its t = 0 placement at M points spread over (0, S]. Its deviation
  // from there is, to first order, a C2 piecewise cubic on the spline's knots, zero at t = 0; M = 3 +
  // the knots inside (0, S) zeros make it vanish, and more points would only repeat those rows
  // (nearly dependent equalities, on which SLSQP stalls).
  std::vector<double> holding_times;
  if (S > 0.0) {
    int interior_knots = 0;
    for (int k = 1; k < spline_.spans(); ++k) interior_knots += k * spline_.span_s() < S - kSameTimeS;
    const int M = kSplineDegree + interior_knots;
    for (int k = 1; k <= M; ++k) holding_times.push_back(S * k / M);
    for (double t : holding_times)
      if (!on_grid(t)) times_.push_back(t);
    if (!on_grid(mid_swing_s)) times_.push_back(mid_swing_s);
    std::sort(times_.begin(), times_.end());
  }
  const int points = static_cast<int>(times_.size());
  basis_.resize(points);
  double_support_.resize(points);
  std::vector<char> holds_trailing_sole(points, 0);
  for (int i = 0; i < points; ++i) {
    basis_[i] = spline_.basis(times_[i]);
    // The phase's last point, t = S, is single support: the trailing sole still stands there but is
    // unloaded, so the stance sole alone must carry the robot from that instant on (a point on both feet
    // there let the ZMP jump out of the stance sole when the split ended).
    double_support_[i] = S > 0.0 && times_[i] < S - kSameTimeS;
    for (double t : holding_times) holds_trailing_sole[i] |= std::abs(times_[i] - t) <= kSameTimeS;
    if (std::abs(times_[i] - mid_swing_s) <= kSameTimeS) mid_swing_point_ = i;
  }

  // Inequality rows: each point's, then the linear velocity rows.
  rows_per_point_ = pointRows(nj);
  // Γ² ≤ Γ_lim² in units of Γ_max²: one row per joint instead of +Γ and −Γ. Half the torque rows make
  // SLSQP's least-squares subproblem, most of the solve's time, a third cheaper; the row's gradient
  // vanishes only at Γ = 0, far from the limit.
  const double torque_scale = config.torque_max_nm * config.torque_max_nm;
  // Point p < points is collocation point p; p >= points is the mirrored step's, T later.
  const auto point_row = [&](int p, int local, ConstraintKind kind, int joint, double scale, const char* unit) {
    const int i = p % points;
    inequality_info_.push_back({kind, joint, times_[i] + (p >= points ? T : 0.0), scale, unit});
    inequality_rows_.push_back(p * rows_per_point_ + local);
  };
  // Each point twice: the step as planned (right stance) and its mirror image E q(t), the next step (left
  // stance), which the stride plays; the robot is not left–right symmetric (the torso's centre of mass
  // lies 7.9 mm right of its middle), so the mirrored step meets its limits only if it is checked too.
  const int evaluated_points = 2 * points;
  for (int p = 0; p < evaluated_points; ++p) {
    const int i = p % points;
    const bool both_feet = in_double_support(i);
    point_row(p, kRowNormal, ConstraintKind::kNormalForce, -1, weight_n_, "N");
    point_row(p, kRowFriction, ConstraintKind::kFriction, -1, weight_n_, "N (|Ft|²−μ²Fn² over mg)");
    for (int j = 0; j < kFilteredJointCount; ++j) {
      const int m = leg_model_index_[j];
      point_row(p, kRowTorque + m, ConstraintKind::kTorque, m, torque_scale, "(N·m)² (Γ²−Γlim²)");
    }
    for (int c = 0; c < (both_feet ? 2 : 1) * kSoleCorners; ++c)
      point_row(p, rowZmp(nj) + c, ConstraintKind::kZmp, -1, kLengthScaleM, "m");
    // The swing sole is on the ground (equalities) at the step's ends and in double support.
    const bool swing_on_ground = both_feet || i == 0 || i == points - 1;
    if (!swing_on_ground)
      for (int c = 0; c < kSoleCorners; ++c)
        point_row(p, rowHeight(nj) + c, ConstraintKind::kSwingHeight, -1, kLengthScaleM, "m");
    for (int c = 0; c < kSoleCorners; ++c) point_row(p, rowGap(nj) + c, ConstraintKind::kFootGap, -1, kLengthScaleM, "m");
    if (std::isfinite(config.torso_tilt_max_rad))
      for (int r = 0; r < kTorsoRows; ++r) point_row(p, rowTorso(nj) + r, ConstraintKind::kTorsoTilt, -1, 1.0, "(sin)");
    if (std::isfinite(config.capture_margin_m))
      for (int r = 0; r < (both_feet ? kCaptureRows : kSoleCorners); ++r)
        point_row(p, rowCapture(nj) + r, ConstraintKind::kCapturePoint, -1, kLengthScaleM, "m");
    if (both_feet) {
      point_row(p, rowDoubleSupport(nj), ConstraintKind::kFriction, -1, weight_n_, "N (|Ft|²−μ²Fn² over mg)");
      point_row(p, rowDoubleSupport(nj) + 1, ConstraintKind::kFootLoad, -1, weight_n_, "N");
      point_row(p, rowDoubleSupport(nj) + 2, ConstraintKind::kFootLoad, -1, weight_n_, "N");
    }
  }
  for (int j = 0; j < kFilteredJointCount; ++j) {
    const double limit = model.bodies[leg_model_index_[j] + 1].velocity_rad_s;
    for (int k = 0; k + 1 < K; ++k) {
      inequality_info_.push_back({ConstraintKind::kJointVelocity, j, -1.0, limit, "rad/s"});
      inequality_info_.push_back({ConstraintKind::kJointVelocity, j, -1.0, limit, "rad/s"});
    }
  }
  for (int j = 0; j < kFilteredJointCount; ++j) equality_info_.push_back({ConstraintKind::kPeriodicPosition, j, -1.0, 1.0, "rad"});
  for (int j = 0; j < kFilteredJointCount; ++j) equality_info_.push_back({ConstraintKind::kPeriodicVelocity, j, -1.0, 1.0, "rad/s"});
  equality_info_.push_back({ConstraintKind::kSwingOnGround, -1, 0.0, kLengthScaleM, "m"});
  equality_info_.push_back({ConstraintKind::kSwingFlat, -1, 0.0, 1.0, "rad"});
  equality_info_.push_back({ConstraintKind::kSwingFlat, -1, 0.0, 1.0, "rad"});
  for (int r = 0; r < kEqualityPointRows; ++r) equality_rows_.push_back(rowEquality(nj) + r);
  // In double support the trailing sole stays where it was at t = 0: flat on the ground, not moved.
  for (int i = 1; i < points; ++i) {
    if (!holds_trailing_sole[i]) continue;
    for (int r = 0; r < kSolePlacementRows; ++r) {
      const bool angle = r == 1 || r == 2 || r == 5;
      equality_info_.push_back({ConstraintKind::kTrailingSoleFixed, -1, times_[i], angle ? 1.0 : kLengthScaleM, angle ? "rad" : "m"});
      equality_rows_.push_back(i * rows_per_point_ + rowEquality(nj) + r);
    }
  }

  // Cost matrices by quadrature.
  gram_.assign(K * K, 0.0);
  std::vector<double> accel_gram(K * K, 0.0);
  linear_.assign(kFilteredJointCount * K, 0.0);
  constant_.assign(kFilteredJointCount, 0.0);
  const double piece_s = spline_.span_s() / kQuadratureSubdivisions;
  for (int span = 0; span < spline_.spans(); ++span)
    for (int piece = 0; piece < kQuadratureSubdivisions; ++piece) {
      const double mid_s = (span * kQuadratureSubdivisions + piece + 0.5) * piece_s;
      for (std::size_t g = 0; g < kGaussNode.size(); ++g) {
        const double t = mid_s + 0.5 * piece_s * kGaussNode[g];
        const double w = 0.5 * piece_s * kGaussWeight[g] / config.step_s;
        const BasisSample b = spline_.basis(t);
        for (int a = 0; a < kSpanBasisCount; ++a)
          for (int c = 0; c < kSpanBasisCount; ++c) {
            gram_[(b.first + a) * K + b.first + c] += w * b.value[0][a] * b.value[0][c];
            accel_gram[(b.first + a) * K + b.first + c] += w * b.value[2][a] * b.value[2][c];
          }
        for (int j = 0; j < kFilteredJointCount; ++j) {
          const double r = reference(j, t);
          for (int a = 0; a < kSpanBasisCount; ++a) linear_[j * K + b.first + a] += w * b.value[0][a] * r;
          constant_[j] += w * r * r;
        }
      }
    }
  const double t4 = std::pow(config.step_s, 4);
  quad_.resize(K * K);
  for (int e = 0; e < K * K; ++e) quad_[e] = gram_[e] + config.smoothing_weight * t4 * accel_gram[e];

  point_value_.assign(static_cast<std::size_t>(evaluated_points) * rows_per_point_, 0.0);
  point_deriv_.assign(static_cast<std::size_t>(evaluated_points) * rows_per_point_ * kStateDerivs, 0.0);
  cached_x_.assign(n, 0.0);
  g_buffer_.assign(inequality_count(), 0.0);
  h_buffer_.assign(equality_count(), 0.0);
  ad_ = std::make_unique<AutoDiffState>(biped_);
}

StepProblem::~StepProblem() = default;

void StepProblem::joint_state(const double* x, double t_s, double* q_b, double* qd_b, double* qdd_b) const {
  const int K = config_.control_points;
  const int nj = biped_.joint_count();
  for (int m = 0; m < nj; ++m) {
    q_b[m] = config_.fixed_q_b[m];
    qd_b[m] = 0.0;
    qdd_b[m] = 0.0;
  }
  const BasisSample b = spline_.basis(t_s);
  for (int j = 0; j < kFilteredJointCount; ++j) {
    const int m = leg_model_index_[j];
    double s[3] = {0.0, 0.0, 0.0};
    for (int d = 0; d < 3; ++d)
      for (int a = 0; a < kSpanBasisCount; ++a) s[d] += b.value[d][a] * x[j * K + b.first + a];
    q_b[m] = s[0];
    qd_b[m] = s[1];
    qdd_b[m] = s[2];
  }
}

void StepProblem::evaluate(const double* x) {
  const int n = variable_count();
  if (cache_valid_ && std::equal(x, x + n, cached_x_.begin())) return;
  const int K = config_.control_points;
  const int nj = biped_.joint_count();
  const int points = static_cast<int>(times_.size());
  AutoDiffState& s = *ad_;
  const double torque_limit = config_.torque_max_nm * (1.0 - config_.torque_margin);
  const double x_hi = 0.5 * config_.sole_length_m - config_.zmp_margin_m;
  const double y_hi = 0.5 * config_.sole_width_m - config_.zmp_margin_m;
  const double f_min = config_.min_normal_force_fraction * weight_n_;
  const double half_l = 0.5 * config_.sole_length_m, half_w = 0.5 * config_.sole_width_m;
  const double zmp_scale = weight_n_ * kLengthScaleM;
  const double weight2 = weight_n_ * weight_n_;

  for (int m = 0; m < nj; ++m) {
    s.q[m] = AD(config_.fixed_q_b[m], Derivs::Zero());
    s.qd[m] = AD(0.0, Derivs::Zero());
    s.qdd[m] = AD(0.0, Derivs::Zero());
  }
  for (int p = 0; p < 2 * points; ++p) {
    const int i = p % points;
    // The mirrored step: joint m takes E q's value, q[mirror[m]]; in single support the left sole stands
    // at the world origin and the right one swings on its −y side.
    const bool mirrored = p >= points;
    const BasisSample& b = basis_[i];
    for (int j = 0; j < kFilteredJointCount; ++j) {
      double v[3] = {0.0, 0.0, 0.0};
      for (int d = 0; d < 3; ++d)
        for (int a = 0; a < kSpanBasisCount; ++a) v[d] += b.value[d][a] * x[j * K + b.first + a];
      const int m = mirrored ? mirror_[leg_model_index_[j]] : leg_model_index_[j];
      s.q[m] = AD(v[0], kStateDerivs, j);
      s.qd[m] = AD(v[1], kStateDerivs, kFilteredJointCount + j);
      s.qdd[m] = AD(v[2], kStateDerivs, 2 * kFilteredJointCount + j);
    }
    const bool both_feet = in_double_support(i);
    const bool left_stance = mirrored && !both_feet;
    const auto& sol = both_feet ? dynamics::contactInverseDynamics(s.biped, s.cd, dynamics::Support::kDouble, s.stance,
                                                                    s.q, s.qd, s.qdd,
                                                                    dynamics::ContactTolerances::unchecked())
                                : dynamics::contactInverseDynamics(s.biped, s.cd,
                                                                    left_stance ? dynamics::Support::kLeft : dynamics::Support::kRight,
                                                                    s.stance, s.q, s.qd, s.qdd);
    // The foot at the world origin (the stance sole; in double support the right one) and the other.
    const dynamics::Vector6<AD>& w = left_stance ? sol.left.wrench_world : sol.right.wrench_world;
    double* value = &point_value_[static_cast<std::size_t>(p) * rows_per_point_];
    double* deriv = &point_deriv_[static_cast<std::size_t>(p) * rows_per_point_ * kStateDerivs];
    const auto store = [&](int row, const AD& scaled) {
      value[row] = scaled.value();
      Eigen::Map<Derivs>(deriv + row * kStateDerivs) = scaled.derivatives();
    };
    // A foot's centre of pressure inside its shrunk sole, each side as a moment inequality on the wrench
    // in the sole's frame (x = −M_y/F_z, y = M_x/F_z: the ZMP bound for F_z > 0, smooth when F_z is not).
    const auto store_pressure_centre = [&](int row, const AD& force_z, const AD& moment_x, const AD& moment_y) {
      store(row + 0, (-moment_y - x_hi * force_z) / zmp_scale);
      store(row + 1, (moment_y - x_hi * force_z) / zmp_scale);
      store(row + 2, (moment_x - y_hi * force_z) / zmp_scale);
      store(row + 3, (-moment_x - y_hi * force_z) / zmp_scale);
    };
    const auto friction_row = [&](const dynamics::Vector6<AD>& wrench) {
      return AD((wrench[0] * wrench[0] + wrench[1] * wrench[1] - config_.mu * config_.mu * wrench[2] * wrench[2]) / weight2);
    };
    const dynamics::SE3Tpl<AD> swing =
        dynamics::framePlacement(s.biped.model, s.cd.data, left_stance ? s.biped.right_sole : s.biped.left_sole);
    const dynamics::Vector6<AD>& w_left = left_stance ? sol.right.wrench_world : sol.left.wrench_world;
    store(kRowNormal, (AD(f_min) - w[2] - w_left[2]) / weight_n_);
    store(kRowFriction, friction_row(w));
    for (int m = 0; m < nj; ++m) {
      const AD drive_nm = sol.tau_nm[m] + config_.servo_damping_nm_s_per_rad * s.qd[m];
      store(kRowTorque + m, (drive_nm * drive_nm - torque_limit * torque_limit) /
                                (config_.torque_max_nm * config_.torque_max_nm));
    }
    const int rz = rowZmp(nj);
    store_pressure_centre(rz, w[2], w[3], w[4]);
    if (both_feet) {
      // The left wrench in the left sole's frame, about its centre.
      const dynamics::Vector3<AD> force = swing.rotation.transpose() * w_left.template head<3>();
      const dynamics::Vector3<AD> moment =
          swing.rotation.transpose() * (w_left.template tail<3>() - dynamics::cross(swing.translation, w_left.template head<3>()));
      store_pressure_centre(rz + kSoleCorners, force[2], moment[0], moment[1]);
      const int rd = rowDoubleSupport(nj);
      store(rd + 0, friction_row(w_left));
      store(rd + 1, -w[2] / weight_n_);
      store(rd + 2, -w_left[2] / weight_n_);
    }
    // The swing (left) sole.
    const double required_height = i == mid_swing_point_ ? std::max(config_.swing_clearance_m, config_.swing_height_margin_m)
                                                         : config_.swing_height_margin_m;
    const double required_y = half_w + config_.foot_gap_m;
    for (int c = 0; c < kSoleCorners; ++c) {
      const double dx = kCornerSign[c][0] * half_l, dy = kCornerSign[c][1] * half_w;
      const AD z = swing.translation.z() + swing.rotation(2, 0) * dx + swing.rotation(2, 1) * dy;
      const AD y = swing.translation.y() + swing.rotation(1, 0) * dx + swing.rotation(1, 1) * dy;
      store(rowHeight(nj) + c, (AD(required_height) - z) / kLengthScaleM);
      store(rowGap(nj) + c, (AD(required_y) - (left_stance ? -y : y)) / kLengthScaleM);  // outward from the stance sole
    }
    // The torso's z axis in the world: its x component is −sin(pitch), its y component cos(pitch)·sin(roll).
    const dynamics::Matrix3<AD>& torso = sol.base_pose.rotation;
    if (std::isfinite(config_.torso_tilt_max_rad)) {
      const double sin_max = std::sin(config_.torso_tilt_max_rad);
      store(rowTorso(nj) + 0, torso(2, 0) - sin_max);
      store(rowTorso(nj) + 1, -torso(2, 0) - sin_max);
      store(rowTorso(nj) + 2, torso(2, 1) - sin_max);
      store(rowTorso(nj) + 3, -torso(2, 1) - sin_max);
    }
    store(rowPosture(nj) + 2, torso(2, 0));
    store(rowPosture(nj) + 3, torso(2, 1));
    if (std::isfinite(config_.capture_margin_m) || config_.capture_weight > 0.0) {
      dynamics::Vector3<AD> com, com_velocity;
      dynamics::centerOfMassState(s.biped.model, s.cd.data, com, com_velocity);
      const AD omega = sqrt(AD(kGravityM_s2) / com.z());
      const AD px = com.x() + com_velocity.x() / omega, py = com.y() + com_velocity.y() / omega;
      store(rowPosture(nj) + 0, px / kLengthScaleM);
      store(rowPosture(nj) + 1, py / kLengthScaleM);
      // The rows, when there is a margin (without one the capture point feeds the posture cost only).
      const bool rows = std::isfinite(config_.capture_margin_m);
      const double x_room = half_l - config_.capture_margin_m, y_room = half_w - config_.capture_margin_m;
      if (rows && !both_feet) {  // inside the stance sole, shrunk
        store(rowCapture(nj) + 0, (px - x_room) / kLengthScaleM);
        store(rowCapture(nj) + 1, (-px - x_room) / kLengthScaleM);
        store(rowCapture(nj) + 2, (py - y_room) / kLengthScaleM);
        store(rowCapture(nj) + 3, (-py - y_room) / kLengthScaleM);
      } else if (rows) {
        // Inside the hull of both shrunk soles: the stance sole's rectangle swept along the offset o to
        // the trailing sole (their yaw differs by a few degrees at most; the dense check uses the exact
        // hull). Its sides: the rectangle's four, moved out to whichever end of o lies further, and two
        // parallel to o, at the rectangle's half-extent across o.
        const AD ox = swing.translation.x(), oy = swing.translation.y();
        const AD hull_x_hi = (ox.value() > 0.0 ? ox : AD(0.0)) + x_room, hull_x_lo = (ox.value() < 0.0 ? ox : AD(0.0)) - x_room;
        const AD hull_y_hi = (oy.value() > 0.0 ? oy : AD(0.0)) + y_room, hull_y_lo = (oy.value() < 0.0 ? oy : AD(0.0)) - y_room;
        store(rowCapture(nj) + 0, (px - hull_x_hi) / kLengthScaleM);
        store(rowCapture(nj) + 1, (hull_x_lo - px) / kLengthScaleM);
        store(rowCapture(nj) + 2, (py - hull_y_hi) / kLengthScaleM);
        store(rowCapture(nj) + 3, (hull_y_lo - py) / kLengthScaleM);
        const AD length = sqrt(ox * ox + oy * oy);
        const AD nx = -oy / length, ny = ox / length;  // across o
        const AD across = nx * (px - 0.5 * ox) + ny * (py - 0.5 * oy);
        const AD half_across = x_room * (nx.value() >= 0.0 ? nx : AD(-nx)) + y_room * (ny.value() >= 0.0 ? ny : AD(-ny));
        store(rowCapture(nj) + 4, (across - half_across) / kLengthScaleM);
        store(rowCapture(nj) + 5, (-across - half_across) / kLengthScaleM);
      }
    }
    const int re = rowEquality(nj);
    store(re + 0, swing.translation.z() / kLengthScaleM);
    store(re + 1, swing.rotation(0, 2));
    store(re + 2, swing.rotation(1, 2));
    store(re + 3, swing.translation.x() / kLengthScaleM);
    store(re + 4, swing.translation.y() / kLengthScaleM);
    store(re + 5, swing.rotation(1, 0));
  }
  std::copy(x, x + n, cached_x_.begin());
  cache_valid_ = true;
}

double StepProblem::tracking_cost(const double* x) const {
  const int K = config_.control_points;
  double J = 0.0;
  for (int j = 0; j < kFilteredJointCount; ++j) {
    const double* c = x + j * K;
    for (int a = 0; a < K; ++a) {
      double gc = 0.0;
      for (int e = 0; e < K; ++e) gc += gram_[a * K + e] * c[e];
      J += c[a] * gc - 2.0 * linear_[j * K + a] * c[a];
    }
    J += constant_[j];
  }
  return J;
}

double StepProblem::cost(const double* x, double* grad) {
  const int K = config_.control_points;
  double J = 0.0;
  for (int j = 0; j < kFilteredJointCount; ++j) {
    const double* c = x + j * K;
    for (int a = 0; a < K; ++a) {
      double qc = 0.0;
      for (int e = 0; e < K; ++e) qc += quad_[a * K + e] * c[e];
      J += c[a] * qc - 2.0 * linear_[j * K + a] * c[a];
      if (grad != nullptr) grad[j * K + a] = 2.0 * (qc - linear_[j * K + a]);
    }
    J += constant_[j];
  }
  if (config_.capture_weight > 0.0 || config_.torso_weight > 0.0) {
    evaluate(x);
    const int nj = biped_.joint_count();
    const int points = static_cast<int>(times_.size());
    // Means over the points (the capture point's over the single-support ones), in the cost's rad².
    int single = 0;
    for (int i = 0; i < points; ++i) single += !in_double_support(i);
    // Both steps, the planned one and its mirror image.
    const double capture_w = config_.capture_weight * kLengthScaleM * kLengthScaleM / std::max(1, 2 * single);
    const double torso_w = config_.torso_weight / (2 * points);
    for (int p = 0; p < 2 * points; ++p) {
      const int i = p % points;
      const int base = p * rows_per_point_ + rowPosture(nj);
      for (int r = 0; r < kPostureRows; ++r) {
        const bool capture_row = r < 2;
        const double w = capture_row ? (in_double_support(i) ? 0.0 : capture_w) : torso_w;
        if (w == 0.0) continue;
        const double v = point_value_[base + r];
        J += w * v * v;
        if (grad != nullptr) chain_point_row(base + r, 2.0 * w * v, grad);
      }
    }
  }
  return J;
}

// Adds the derivative of point row `point_row` (point · rows + local), chained through that point's
// B-spline basis, times `sign`, to the Jacobian row `out` (n entries).
void StepProblem::chain_point_row(int point_row, double sign, double* out) const {
  const int K = config_.control_points;
  const double* d = &point_deriv_[static_cast<std::size_t>(point_row) * kStateDerivs];
  const BasisSample& b = basis_[(point_row / rows_per_point_) % static_cast<int>(times_.size())];
  for (int j = 0; j < kFilteredJointCount; ++j)
    for (int order = 0; order < 3; ++order) {
      const double dv = sign * d[order * kFilteredJointCount + j];
      if (dv == 0.0) continue;
      for (int a = 0; a < kSpanBasisCount; ++a) out[j * K + b.first + a] += dv * b.value[order][a];
    }
}

void StepProblem::inequalities(const double* x, double* g, double* jac) {
  evaluate(x);
  const int K = config_.control_points;
  const int n = variable_count();
  if (jac != nullptr) std::fill(jac, jac + static_cast<std::size_t>(inequality_count()) * n, 0.0);
  int row = 0;
  for (const int point_row : inequality_rows_) {
    g[row] = point_value_[point_row];
    if (jac != nullptr) chain_point_row(point_row, 1.0, jac + static_cast<std::size_t>(row) * n);
    ++row;
  }
  for (int j = 0; j < kFilteredJointCount; ++j) {
    const double limit = inequality_info_[row].scale;
    for (int k = 0; k + 1 < K; ++k) {
      const double w = spline_.velocity_weight(k) / limit;
      const double d = w * (x[j * K + k + 1] - x[j * K + k]);
      for (int sign = 1; sign >= -1; sign -= 2) {
        g[row] = sign * d - 1.0;
        if (jac != nullptr) {
          jac[static_cast<std::size_t>(row) * n + j * K + k + 1] = sign * w;
          jac[static_cast<std::size_t>(row) * n + j * K + k] = -sign * w;
        }
        ++row;
      }
    }
  }
}

void StepProblem::equalities(const double* x, double* h, double* jac) {
  evaluate(x);
  const int K = config_.control_points;
  const int n = variable_count();
  if (jac != nullptr) std::fill(jac, jac + static_cast<std::size_t>(equality_count()) * n, 0.0);
  const auto set = [&](int row, int var, double v) {
    if (jac != nullptr) jac[static_cast<std::size_t>(row) * n + var] += v;
  };
  int row = 0;
  for (int j = 0; j < kFilteredJointCount; ++j, ++row) {  // q(T) = E q(0)
    const int e = mirrorLegJoint(j);
    h[row] = x[j * K + K - 1] - x[e * K];
    set(row, j * K + K - 1, 1.0);
    set(row, e * K, -1.0);
  }
  const double w_end = spline_.velocity_weight(K - 2), w_start = spline_.velocity_weight(0);
  for (int j = 0; j < kFilteredJointCount; ++j, ++row) {  // q̇(T) = E q̇(0)
    const int e = mirrorLegJoint(j);
    h[row] = w_end * (x[j * K + K - 1] - x[j * K + K - 2]) - w_start * (x[e * K + 1] - x[e * K]);
    set(row, j * K + K - 1, w_end);
    set(row, j * K + K - 2, -w_end);
    set(row, e * K + 1, -w_start);
    set(row, e * K, w_start);
  }
  // The swing sole's placement rows; a trailing sole's x, y and yaw relative to point 0's.
  const int placement_base = rowEquality(biped_.joint_count());
  for (const int point_row : equality_rows_) {
    const int local = point_row % rows_per_point_;
    const bool relative = point_row >= rows_per_point_ && local - placement_base >= kFirstRelativePlacementRow;
    h[row] = point_value_[point_row] - (relative ? point_value_[local] : 0.0);
    if (jac != nullptr) {
      chain_point_row(point_row, 1.0, jac + static_cast<std::size_t>(row) * n);
      if (relative) chain_point_row(local, -1.0, jac + static_cast<std::size_t>(row) * n);
    }
    ++row;
  }
}

double StepProblem::max_violation(const double* x, const ConstraintInfo** worst) {
  inequalities(x, g_buffer_.data(), nullptr);
  equalities(x, h_buffer_.data(), nullptr);
  double largest = 0.0;
  if (worst != nullptr) *worst = nullptr;
  for (int r = 0; r < inequality_count(); ++r)
    if (g_buffer_[r] > largest) {
      largest = g_buffer_[r];
      if (worst != nullptr) *worst = &inequality_info_[r];
    }
  for (int r = 0; r < equality_count(); ++r)
    if (std::abs(h_buffer_[r]) > largest) {
      largest = std::abs(h_buffer_[r]);
      if (worst != nullptr) *worst = &equality_info_[r];
    }
  return largest;
}

std::vector<double> StepProblem::reference_fit() const {
  const int K = config_.control_points;
  const Eigen::Map<const Eigen::MatrixXd> gram(gram_.data(), K, K);  // symmetric: row/column order agree
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(gram);
  std::vector<double> x(variable_count());
  for (int j = 0; j < kFilteredJointCount; ++j) {
    const Eigen::VectorXd c = ldlt.solve(Eigen::Map<const Eigen::VectorXd>(&linear_[j * K], K));
    for (int k = 0; k < K; ++k) x[j * K + k] = std::clamp(c[k], lower_[j * K + k], upper_[j * K + k]);
  }
  return x;
}

}  // namespace gait::filter
