#pragma once
/// \file
/// The dynamics filter's optimisation problem (paper §3.4, eq. 21), kept apart from the solver: one step
/// in right single support of duration T, from a double-support pose q(0) to its mirror image
/// q(T) = E q(0), q̇(T) = E q̇(0) (paper (vi)), so the next step is the mirror of this one and the stride
/// loops without a seam.
///
/// Variables: the 12 leg joints as clamped cubic B-splines, K control points each (x[j·K + k], leg joint
/// j in kLegJoints order). The arms hold a fixed, mirror-symmetric pose; they are part of the dynamics.
///
/// Cost: J = (1/T)∫‖q_ref − q_d‖² dt (eq. 21) + w_s · T⁴ · (1/T)∫‖q̈_d‖² dt. Both are quadratic forms
/// in the control points and are integrated exactly by Gauss quadrature at construction. The second
/// term is the only regularisation: it is off by default (the B-spline Gram matrix already makes J
/// strictly convex); StepConfig::smoothing_weight documents when to use it.
///
/// Constraints at N collocation points t_i = i·T/(N−1), from contactInverseDynamics with the right sole
/// flat at the world origin (which is constraint (iii)): normal force ≥ F_min; |F_t|² ≤ μ²F_n²;
/// (Γ_j + d·q̇_j)² ≤ (Γ_max(1 − margin))² for the 12 leg joints (the paper's Γmax ∈ R¹², on the servo's
/// drive: StepConfig::servo_damping_nm_s_per_rad; one row per joint rather than
/// two for ±Γ, because SLSQP's subproblem grows with the rows; the fixed arms need a few per cent of
/// Γ_max, which the dense check verifies, and their 6 rows per point would slow that subproblem by a
/// seventh); the ZMP inside the stance sole shrunk by the margin (as moments:
/// −M_y ≤ x_max F_z etc., which is the ZMP bound for F_z > 0 and stays smooth when F_z is not); the four
/// corners of the swing sole above the ground (and at least the clearance at mid-step); the swing sole
/// clear of the stance sole sideways. Linear: the joint velocity limits on the velocity control points
/// (convex hull: they hold over the whole step). Bounds: the joint position limits on the control
/// points (the same argument). Equalities: q(T) = E q(0), q̇(T) = E q̇(0), and the swing sole flat on the
/// ground at t = 0 (at t = T this then follows from the mirror map).
///
/// With a double-support phase S (StepConfig::double_support_s) the step begins on both feet: on [0, S]
/// the points use contactInverseDynamics' double support (the least-|Γ|² wrench split); the normal
/// force row bounds both feet's sum, each foot gets its friction row, a load row (the split may not pull)
/// and four centre-of-pressure rows inside its own shrunk sole, which keeps the ZMP inside the hull of
/// both (paper (v)); the trailing sole has no height rows but equalities that hold it at its t = 0
/// placement (height, tilt, x, y, yaw) at M = 3 + (knots inside (0, S)) points spread over (0, S]:
/// as many as make its first-order deviation, a C2 piecewise cubic, vanish, and no more (further
/// points repeat those rows, and SLSQP stalls on nearly dependent equalities). S and the swing's middle
/// (S + T)/2 are added to the collocation points.
///
/// Every inequality row is evaluated twice per collocation point: on the step as planned and on its mirror
/// image E q(t) in left stance, the next step of the stride. The model is not left–right symmetric (the
/// URDF's torso centre of mass lies 7.9 mm right of the middle), so a step that meets its limits can
/// have a mirror image that does not; the equalities are the planned step's only.
///
/// Gradients are exact: forward-mode AutoDiff through contactInverseDynamics in (q, q̇, q̈) of the 12 leg
/// joints (36 directions), chained with the B-spline basis. Evaluating at a new x fills a cache that the
/// cost and constraint callbacks share; every buffer is sized in the constructor.

#include <array>
#include <cstddef>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "gait/dynamics/contact.hpp"
#include "gait/filter/bspline.hpp"
#include "gait/robot/robot.hpp"

namespace gait::filter {

/// The joints the filter optimises: both legs', right and left alternating from the hip down. Filtered
/// joint j is joint j / 2 (robot::LegJoint) of leg j % 2 (robot::LegSide), so the mirror partner of
/// filtered joint j is j ^ 1.
constexpr int kFilteredJointCount = static_cast<int>(robot::kLegCount * robot::kLegJointCount);
constexpr int mirrorLegJoint(int leg_joint) { return leg_joint ^ 1; }
constexpr robot::LegJoint legJointOf(int leg_joint) { return static_cast<robot::LegJoint>(leg_joint >> 1); }
/// The actuated coordinate (q_b index) of every filtered joint.
std::array<int, kFilteredJointCount> filteredCoordinates(const robot::Robot& robot);

/// The fewest collocation points: both ends and mid-step.
constexpr int kMinCollocationPoints = 3;

/// Standard gravity, for forces expressed as fractions of the robot's weight.
constexpr double kGravityM_s2 = 9.81;

/// AX-12A stall torque (ROBOTIS e-manual), the paper's Γmax; the URDF carries the same effort limit.
constexpr double kAx12StallTorqueNm = 1.5;
/// The AX-12A's torque–speed line: stall torque over no-load speed (59 rev/min), both at 12 V (ROBOTIS
/// e-manual; the servo model of host/simbus/ax12_drive.hpp, Ax12Motor::damping_nm_s_per_rad). A DC motor
/// turning at q̇ gives Γ = Γ_stall·duty − d·q̇, so |Γ + d·q̇| ≤ Γ_stall is what full duty can give.
constexpr double kAx12DampingNmSPerRad = kAx12StallTorqueNm / (59.0 * 2.0 * 3.14159265358979323846 / 60.0);

/// The filter's robustness bounds (issue 14), off by default until a default set of them gives gaits
/// that walk in the physics check (see the README's "Gaits that walk" for what they give today).
constexpr double kTorsoTiltUnboundedRad = std::numeric_limits<double>::infinity();
constexpr double kCaptureMarginOffM = -std::numeric_limits<double>::infinity();

struct StepConfig {
  double step_s = 1.0;          ///< T, the duration of one single-support step
  int control_points = 8;       ///< K per leg joint: 12 × 8 = 96 variables by default
  int collocation_points = 25;  ///< N, including both ends; odd, so that t = T/2 is one of them
  double torque_max_nm = kAx12StallTorqueNm;  ///< Γ_max
  /// d of the servo's torque–speed line: the torque rows bound Γ + d·q̇, the drive a motor must give at
  /// that speed, not Γ alone (0: the paper's |Γ| ≤ Γ_max, as if the servo gave stall torque at any speed).
  double servo_damping_nm_s_per_rad = kAx12DampingNmSPerRad;
  /// The optimiser keeps |Γ| ≤ Γ_max·(1 − torque_margin): the headroom the torque needs between the
  /// collocation points, where it is not constrained (the issue measured > 15 % overshoot at N = 25).
  double torque_margin = 0.15;
  double mu = 0.5;              ///< friction coefficient (paper: μ = 0.5)
  /// The control points keep this far inside the joint position limits. The table the firmware plays
  /// is the spline sampled at its knots, quantised to 1/16 servo unit and joined by Hermite cubics, which
  /// can leave the spline's convex hull by a little; a walk that rests on a limit (a human knee straight
  /// at heel strike, the Bioloid's knee stopping at 0) then crossed it by 0.0003 rad in the dense check.
  double position_margin_rad = 0.005;
  /// F_min as a fraction of the robot's weight: the stance foot must stay firmly loaded, not just touch.
  double min_normal_force_fraction = 0.2;
  double zmp_margin_m = 0.005;  ///< distance the ZMP keeps from the sole's edge
  /// The sole's rectangle, centred on the sole frame: the robot's (robot::Leg, its foot's collision box).
  /// Not a choice: runFilter() and StepProblem set it from the robot they are given.
  double sole_length_m = 0.0;
  double sole_width_m = 0.0;
  /// The lowest corner of the swing sole at mid-step: enough to clear a floor seam or a carpet's pile.
  double swing_clearance_m = 0.01;
  /// Height the swing sole's corners keep above the ground at the interior collocation points. 0 asks
  /// only that they stay above it; the refinement raises it when the dense check finds the sole dipping
  /// below the ground between collocation points.
  double swing_height_margin_m = 0.0;
  /// Sideways gap kept between the swing sole and the stance sole (the hips are only 77 mm apart).
  double foot_gap_m = 0.004;
  /// S: each step begins with both soles on the ground for this long (the leading sole just landed,
  /// the trailing one not yet lifted), then the trailing sole swings for T − S. 0 (the default): the
  /// paper's instantaneous double support. In [0, S] the trailing sole is held at its t = 0 placement
  /// (equalities at the collocation points there), the wrench is split between the feet as
  /// contactInverseDynamics does (least |Γ|²), and each foot's centre of pressure stays inside its own
  /// sole shrunk by the ZMP margin, so the ZMP stays inside their convex hull (paper (v)).
  double double_support_s = 0.0;
  /// The torso's tilt from upright, pitch or roll, at most this at every collocation point (rows
  /// |R_wt(2,0)| ≤ sin and |R_wt(2,1)| ≤ sin on the torso's attitude in the stance sole's frame).
  /// Without it the joint-space cost leans the torso wherever the human ankle puts it (20–29° on the
  /// Bioloid), and such a gait falls from standing; infinity leaves it free, as in the paper.
  double torso_tilt_max_rad = kTorsoTiltUnboundedRad;
  /// The capture point ξ = c + ċ/ω, ω = √(g / c_z), stays this far inside the support: in single support
  /// inside the stance sole shrunk by the margin, so that the robot could stop on it at any instant; in
  /// double support inside the convex hull of both shrunk soles (the stance sole's rectangle swept to the
  /// trailing sole: six sides). It needs a double-support phase (the capture point cannot jump from one
  /// sole to the other).
  /// −infinity: off (the paper's ZMP-only gait, which starts only with the momentum it plans); a
  /// negative margin lets it out by that much (the filter's continuation starts there).
  double capture_margin_m = kCaptureMarginOffM;
  /// Posture cost terms added to J (rad² per unit): capture_weight · mean over the single-support
  /// points of |ξ_xy|² (m², the capture point's distance from the stance sole's centre), and
  /// torso_weight · mean over all points of sin²(pitch) + (cos·sin roll)² of the torso. 0: off. Unlike
  /// the bounds, which only keep a gait off the edges, they pull it towards the middle, where the
  /// margins a robot from rest needs are.
  double capture_weight = 0.0;
  double torso_weight = 0.0;
  /// Weight w_s of the acceleration regulariser (see the file comment); 0 disables it. A small value
  /// (1e-5) smooths the torque between collocation points at a negligible tracking cost.
  double smoothing_weight = 0.0;
  /// Arm pose (rad), model order of the full joint vector; leg entries are ignored. Must be mirror
  /// symmetric (each left arm joint equal to its right partner) for the stride to loop.
  std::vector<double> fixed_q_b;
};

/// The reference q_ref of leg joint j (kLegJoints order) at time t in [0, T] of the step.
using ReferenceFn = std::function<double(int leg_joint, double t_s)>;

enum class ConstraintKind {
  kNormalForce,    ///< F_min − F_n (N)
  kFriction,       ///< (|F_t|² − μ²F_n²) / (m g) (N)
  kTorque,         ///< (Γ + d·q̇)² − (Γ_max(1 − margin))² ((N·m)²)
  kZmp,            ///< ZMP beyond the shrunk sole, times F_z / (m g) (m)
  kSwingHeight,    ///< required height − swing sole corner height (m)
  kFootGap,        ///< required gap − swing sole corner's lateral distance from the stance sole (m)
  kJointVelocity,  ///< |velocity control point| − limit (rad/s)
  kPeriodicPosition,  ///< q(T) − E q(0) (rad)
  kPeriodicVelocity,  ///< q̇(T) − E q̇(0) (rad/s)
  kSwingOnGround,     ///< swing sole height at t = 0 (m)
  kSwingFlat,         ///< swing sole tilt component at t = 0 (rad)
  kFootLoad,          ///< −F_n of one foot in double support: the split may not pull on the ground (N)
  kTrailingSoleFixed, ///< trailing sole's move from its t = 0 placement in double support (m, rad)
  kTorsoTilt,         ///< |sin| of the torso's pitch or roll component − sin(bound)
  kCapturePoint,      ///< capture point beyond its support rectangle shrunk by the margin (m)
};
const char* constraintKindName(ConstraintKind kind);

/// What one row of the constraint vector means. Rows are scaled to order 1 for the solver:
/// physical value = row value × scale (in `unit`).
struct ConstraintInfo {
  ConstraintKind kind;
  int joint = -1;         ///< model joint index (torque), leg joint (velocity, periodicity), or -1
  double time_s = 0.0;    ///< collocation time, or −1 for rows not tied to a time
  double scale = 1.0;
  const char* unit = "";
};

class StepProblem {
 public:
  StepProblem(const robot::Robot& robot, const StepConfig& config, const ReferenceFn& reference);
  ~StepProblem();
  StepProblem(const StepProblem&) = delete;
  StepProblem& operator=(const StepProblem&) = delete;

  const StepConfig& config() const { return config_; }
  const ClampedCubicBSpline& spline() const { return spline_; }
  const dynamics::Biped& biped() const { return biped_; }
  /// The mirror map E over the actuated coordinates (robot::Robot::mirror).
  const std::vector<int>& mirror() const { return mirror_; }
  int variable_count() const { return kFilteredJointCount * config_.control_points; }
  int inequality_count() const { return static_cast<int>(inequality_info_.size()); }
  int equality_count() const { return static_cast<int>(equality_info_.size()); }
  const std::vector<ConstraintInfo>& inequality_info() const { return inequality_info_; }
  const std::vector<ConstraintInfo>& equality_info() const { return equality_info_; }
  const std::vector<double>& lower_bounds() const { return lower_; }
  const std::vector<double>& upper_bounds() const { return upper_; }
  /// Model index (into q_b) of each leg joint.
  const std::array<int, kFilteredJointCount>& leg_model_index() const { return leg_model_index_; }
  double weight_n() const { return weight_n_; }

  /// The cost J (rad²) and, if grad is not null, its gradient.
  double cost(const double* x, double* grad);
  /// The tracking part of J alone, eq. 21 (rad²).
  double tracking_cost(const double* x) const;
  /// The scaled inequality rows g(x) ≤ 0 and, if jac is not null, their Jacobian (row-major, m × n).
  void inequalities(const double* x, double* g, double* jac);
  /// The scaled equality rows h(x) = 0 and their Jacobian.
  void equalities(const double* x, double* h, double* jac);
  /// The largest violation over all rows, in scaled units (0 if feasible), and which row.
  double max_violation(const double* x, const ConstraintInfo** worst = nullptr);

  /// The least-squares B-spline fit of the reference: the unconstrained minimiser of J, clamped into
  /// the bounds.
  std::vector<double> reference_fit() const;
  /// The full joint state (model order) at time t for variables x.
  void joint_state(const double* x, double t_s, double* q_b, double* qd_b, double* qdd_b) const;

  /// Times of the collocation points: N uniform ones, then (with a double-support phase) its end S and
  /// the swing's middle (S + T)/2 where they are not on that grid, in increasing order.
  const std::vector<double>& collocation_times() const { return times_; }
  /// Whether collocation point i lies in the double-support phase.
  bool in_double_support(int i) const { return double_support_[i] != 0; }

 private:
  struct AutoDiffState;  // the AutoDiff model and scratch, kept out of this header
  void evaluate(const double* x);
  void chain_point_row(int point_row, double sign, double* out) const;

  dynamics::Biped biped_;
  std::vector<int> mirror_;
  StepConfig config_;
  ClampedCubicBSpline spline_;
  std::array<int, kFilteredJointCount> leg_model_index_{};
  double weight_n_ = 0.0;
  std::vector<double> times_;
  std::vector<char> double_support_;     // per collocation point
  int mid_swing_point_ = 0;              // the point at the swing's middle (clearance)
  std::vector<BasisSample> basis_;       // at each collocation time
  std::vector<double> lower_, upper_;
  std::vector<ConstraintInfo> inequality_info_, equality_info_;
  // Where each point-derived row comes from: point · rows_per_point + its row in the point. The
  // inequalities' are first in inequality_info_ (the linear velocity rows follow), the equalities'
  // follow the 24 periodicity rows.
  std::vector<int> inequality_rows_, equality_rows_;
  // Cost: J = Σ_j c_jᵀ Q c_j − 2 b_jᵀ c_j + r_j, Q = G + w_s T⁴ R.
  std::vector<double> gram_, quad_;                 // K × K, row-major: G and Q
  std::vector<double> linear_;                      // 12 × K: b_j
  std::vector<double> constant_;                    // 12: r_j
  // Cache of the point evaluations: per collocation point, the point rows and their derivatives with
  // respect to (q, q̇, q̈) of the 12 leg joints.
  int rows_per_point_ = 0;
  std::vector<double> cached_x_;
  bool cache_valid_ = false;
  std::vector<double> point_value_;   // N × rows_per_point
  std::vector<double> point_deriv_;   // N × rows_per_point × 36
  std::vector<double> g_buffer_, h_buffer_;  // for max_violation
  std::unique_ptr<AutoDiffState> ad_;
};

}  // namespace gait::filter
