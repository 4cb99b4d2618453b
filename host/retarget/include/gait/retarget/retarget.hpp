#pragma once
/// \file
/// Kinematic retarget of one human stride onto the robot: each of the 12 leg joints takes one human leg
/// coordinate (hip_rotation → hip yaw, hip_adduction → hip roll, hip_flexion → hip pitch, knee_angle →
/// knee, ankle_angle → ankle pitch, subtalar_angle → ankle roll), with the sign that makes the robot joint
/// turn the same way as the human one; the stride is slowed to a pace the servos can follow; every
/// joint becomes a periodic cubic spline (paper eqs. 19–20), clamped to its URDF limits. Joints with no
/// human counterpart (the arms) hold the URDF zero pose. The dynamics filter of a later stage replaces
/// this kinematic mapping and its timing rule.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "gait/motion/motion.hpp"
#include "gait/retarget/periodic_spline.hpp"
#include "gait/robot/robot.hpp"

namespace gait::retarget {

/// Default timing: the human stride is slowed until no driven joint needs more than this fraction of its
/// URDF velocity limit. The AX-12A's torque falls linearly from stall at rest to zero at its no-load speed,
/// so at half that speed a servo still has half its 1.5 N·m, about what a single-support hip roll needs
/// (0.74 N·m, reference notes §3.3). The human walk is never sped up.
constexpr double kDefaultSpeedFraction = 0.5;
/// The default stride is rounded up to a multiple of this, for a readable duration.
constexpr double kStrideRoundingS = 0.01;
/// A URDF joint axis may be this far off the human axis it takes (tilted brackets) and still map.
constexpr double kAxisToleranceDeg = 15.0;
/// Angle held by joints that no human coordinate drives: the URDF zero pose (for the Type A model,
/// arms hanging; models/bioloid_typea/README.md).
constexpr double kHeldAngleRad = 0.0;

/// How the robot stride is timed. At most one of the two is set; neither selects the default rule.
struct RetargetOptions {
  std::optional<double> stride_s;    ///< duration of the robot stride
  std::optional<double> time_scale;  ///< robot stride / human stride
};

/// Why the robot stride has the duration it has.
enum class TimingRule {
  kStride,         ///< RetargetOptions::stride_s, as asked
  kTimeScale,      ///< RetargetOptions::time_scale, as asked
  kSpeedFraction,  ///< the default: peak joint speed at most kDefaultSpeedFraction of the URDF velocity limit
};

/// One joint of the robot over one stride.
struct JointTrajectory {
  std::string joint;             ///< URDF joint
  std::string human_coordinate;  ///< the .mot column it follows, e.g. "knee_angle_r"; empty if held
  int sign = 0;                  ///< q_rad = sign · human angle (driven joints only)
  PeriodicSpline spline;         ///< q(t) over the robot stride
  std::size_t clamped_knots = 0; ///< knots moved onto a joint limit
  double worst_excess_rad = 0.0; ///< the furthest any knot was beyond its limit
};

/// The robot's stride: one trajectory per servo, in servo-map order (Dynamixel ID).
struct RobotTrajectory {
  std::string source;       ///< the motion it came from
  double human_period_s = 0.0;
  double period_s = 0.0;    ///< robot stride
  double time_scale = 0.0;  ///< period_s / human_period_s
  TimingRule timing_rule = TimingRule::kSpeedFraction;  ///< why this stride, for the summary
  std::vector<JointTrajectory> joints;
  std::vector<std::string> warnings;  ///< clamped joints, joints faster than their limit
};

/// Retargets `stride`, one period of a symmetric human walk (Motion::period_s > 0, e.g.
/// GaitCycle::sample()), onto `robot`. Throws InputError if a human column is missing (naming the
/// motion) or a URDF axis does not match its human axis (naming the URDF).
RobotTrajectory retarget(const motion::Motion& stride, const robot::Robot& robot, const RetargetOptions& options);

/// The inverse of the leg-joint mapping: robot leg-joint trajectories (columns named after the URDF
/// joints, radians, e.g. capture::MarkerIkResult::to_motion()) as the human coordinates that retarget()
/// would map onto them (`hip_flexion_r`, ...), so that a walk solved on the robot by marker IK goes
/// through the same stride fit and retarget as an OpenSim .mot. Throws InputError naming the motion for a
/// missing leg joint, and as retarget() for the robot files.
motion::Motion human_leg_coordinates(const motion::Motion& robot_legs, const robot::Robot& robot);

}  // namespace gait::retarget
