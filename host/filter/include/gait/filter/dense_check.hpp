#pragma once
/// \file
/// The dense check: every constraint of the step model, evaluated at 1 kHz over a whole stride of a
/// trajectory as it will be played (for a table: TablePlayer, i.e. the firmware's own interpolator).
/// Collocation constrains the solution only at its collocation points; this check is what decides
/// whether a table may be written. The limits checked are the physical ones (Γ_max without the
/// optimiser's headroom, the sole shrunk by the requested ZMP margin, μ, F_min).

#include <cstddef>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "gait/dynamics/contact.hpp"
#include "gait/filter/step_problem.hpp"

namespace gait::filter {

/// The firmware plays positions quantised to 1/16 servo unit (0.018°); through a 0.18 m leg that moves a
/// sole by about 0.06 mm. A "sole on the ground" may be off by this much.
constexpr double kGroundToleranceM = 0.5e-3;
/// How far a trailing sole may creep in double support. The optimiser holds it still at its collocation
/// points only; between them the two legs' splines are not an exact closed chain, and the servos'
/// compliance takes up the difference (AX-12A: one servo unit, 0.29°, of play is a few tenths of a mm).
constexpr double kTrailingSoleDriftM = 1e-3;
/// The dense check's sampling rate: 1 kHz resolves the 8 ms control tick eight times over.
constexpr double kDenseCheckRateHz = 1000.0;

struct CheckLimits {
  double torque_max_nm = kAx12StallTorqueNm;
  double mu = 0.5;
  double min_normal_force_n = 0.0;
  double zmp_margin_m = 0.0;
  double sole_length_m = 0.0;  ///< the sole's rectangle, centred on the sole frame
  double sole_width_m = 0.0;
  double swing_clearance_m = 0.0;
  double foot_gap_m = 0.0;
  double ground_tolerance_m = kGroundToleranceM;
  double ground_tilt_rad = dynamics::ContactTolerances().ground_tilt_rad;
  double servo_damping_nm_s_per_rad = 0.0;  ///< d of |Γ + d·q̇| ≤ Γ_max; checked when positive
  double torso_tilt_max_rad = std::numeric_limits<double>::infinity();  ///< checked when finite
  double capture_margin_m = -std::numeric_limits<double>::infinity();  ///< checked when finite
  /// The limits a StepConfig asks for (without its optimiser margins).
  static CheckLimits from_config(const StepConfig& config, double weight_n);
};

/// The joint state (model order) at stride time t, and which sole is the stance sole.
using StateFn = std::function<dynamics::Support(double t_s, double* q_b, double* qd_b, double* qdd_b)>;

/// The constraints the dense check evaluates, in the order of DenseCheck::checks. The refinement (runFilter) tightens the optimiser's margin of each
/// failed kind that has one, so a new kind must say there whether it has. The trailing sole's two are
/// checked only with a double-support phase, the torso, the capture point and the servo drive only when
/// the limits ask.
enum class CheckKind {
  kTorque,                        ///< |Γ| of every joint ≤ Γ_max (N·m)
  kNormalForce,                   ///< both feet's normal force ≥ F_min (N)
  kFrictionRatio,                 ///< |F_t| / F_n ≤ μ
  kZmpMargin,                     ///< the ZMP's distance inside the support polygon ≥ the margin (m)
  kJointPosition,                 ///< how far a joint is beyond its URDF position limit ≤ 0 (rad)
  kJointSpeed,                    ///< how far a joint is faster than its URDF velocity limit ≤ 0 (rad/s)
  kSwingSoleHeight,               ///< the swing sole's lowest corner in single support ≥ −tolerance (m)
  kSwingClearanceMidStep,         ///< that corner at mid-swing ≥ the clearance − tolerance (m)
  kFootGap,                       ///< the soles' sideways gap ≥ the gap − tolerance (m)
  kSwingSoleOffGroundAtStepEnds,  ///< the swing sole's height at t = 0 and T ≤ tolerance (m)
  kSwingSoleTiltAtStepEnds,       ///< its tilt there ≤ the ground tilt tolerance (rad)
  kTrailingSoleDrift,             ///< how far the trailing sole creeps in double support ≤ kTrailingSoleDriftM (m)
  kTrailingSoleTurn,              ///< how far it turns there ≤ the ground tilt tolerance (rad)
  kTorsoTilt,                     ///< the torso's pitch and roll from upright ≤ the bound (rad)
  kCapturePoint,                  ///< the capture point's distance inside the support ≥ the margin (m)
  kServoDrive,                    ///< |Γ + d·q̇| of every joint ≤ Γ_max: the servo's torque–speed line (N·m)
};
constexpr std::size_t kCheckKindCount = static_cast<std::size_t>(CheckKind::kServoDrive) + 1;

/// The name of a check everywhere it is shown: report.json ("checks"[].name, which
/// tools/plot_filter_report.py and other consumers read), DenseCheck::failure_text() and so the filter's
/// failure message, e.g. "torque", "zmp_margin", "swing_clearance_mid_step".
const char* checkKindName(CheckKind kind);

/// The worst sample of one constraint.
struct ConstraintCheck {
  CheckKind kind = CheckKind::kTorque;
  std::string unit;   ///< of limit, worst and excess(), e.g. "N·m"; empty for a ratio
  bool upper = true;  ///< the constraint is value ≤ limit (else value ≥ limit)
  double limit = 0.0;
  double worst = 0.0; ///< the sample closest to (or furthest beyond) the limit
  double time_s = 0.0;
  std::string joint;  ///< for per-joint constraints
  bool passed() const { return upper ? worst <= limit : worst >= limit; }
  /// How far beyond the limit (positive = violated), in `unit`.
  double excess() const { return upper ? worst - limit : limit - worst; }
};

struct DenseCheck {
  int samples = 0;
  std::vector<ConstraintCheck> checks;
  bool passed() const;
  /// The check of `kind`, or nullptr if it was not checked (the double-support kinds without that phase).
  const ConstraintCheck* find(CheckKind kind) const;
  /// One line per failed constraint: which, when, by how much.
  std::string failure_text() const;

  // Summary numbers (the report's).
  std::vector<std::string> joint_names;      ///< model order
  std::vector<double> max_torque_ratio;      ///< max |Γ| / Γ_max per joint
  std::vector<double> rms_deviation_deg;     ///< per joint against the reference (if one was given)
  double min_zmp_margin_m = 0.0;             ///< negative: outside the sole
  double max_friction_ratio = 0.0;
  double min_normal_force_n = 0.0;
  double max_interpolator_disagreement_units = 0.0;  ///< TablePlayer's integer vs float position
  /// The torso's pitch (positive: leaning forward) and roll (positive: leaning right) against the ground,
  /// the ZYX angles of its attitude with the stance sole flat: how upright the gait looks.
  double min_torso_pitch_rad = 0.0, max_torso_pitch_rad = 0.0;
  double min_torso_roll_rad = 0.0, max_torso_roll_rad = 0.0;

  // Time series at the check rate, for the plots.
  std::vector<double> time_s;
  std::vector<int> support;                    ///< dynamics::Support: 0 right, 1 left, 2 double
  std::vector<std::vector<double>> torque_nm;  ///< [joint][sample]
  std::vector<std::vector<double>> q_rad, q_ref_rad;
  std::vector<double> zmp_x_m, zmp_y_m;        ///< in the stance (double support: the leading) sole's frame
  std::vector<double> normal_force_n, tangential_force_n;  ///< both feet's sum in double support
  std::vector<double> torso_pitch_rad, torso_roll_rad;
  /// The capture point c + ċ·√(c_z/g), in the same frame as the ZMP.
  std::vector<double> capture_x_m, capture_y_m;
  /// In double support: the trailing sole's centre in the leading sole's frame (NaN otherwise), for
  /// drawing the support polygon.
  std::vector<double> trailing_x_m, trailing_y_m, trailing_yaw_rad;
};

/// Samples [0, stride_s) at rate_hz plus the swing's middle instants (clearance) and the step ends
/// (touchdown). In single support the ZMP must lie inside the stance sole; in double support (steps of
/// step_s beginning with double_support_s of it) inside the convex hull of both soles, and the trailing
/// sole must not move. `disagreement` (optional) receives, per sample, the interpolator disagreement of a
/// TablePlayer; `reference` (optional) gives the RMS deviation.
DenseCheck denseCheck(const dynamics::Biped& biped, const CheckLimits& limits, double step_s, double double_support_s,
                      const StateFn& state,
                      const StateFn& reference = {}, const std::function<double()>& disagreement = {},
                      double rate_hz = kDenseCheckRateHz);

}  // namespace gait::filter
