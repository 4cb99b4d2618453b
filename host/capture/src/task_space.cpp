#include "gait/capture/task_space.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "gait/common/angles.hpp"
#include "gait/common/error.hpp"
#include "gait/dynamics/kinematics.hpp"
#include "gait/motion/gait_cycle.hpp"
#include "leg_solver.hpp"

namespace gait::capture {
namespace {

using namespace detail;
using motion::Side;

constexpr std::array<const char*, kLegTargets> kTargetNames = {"ankle", "sole front", "sole side"};
constexpr std::array<Side, kSides> kSideOrder = {Side::kRight, Side::kLeft};
constexpr std::size_t kHipCoordinates = 3;  // flexion, adduction, rotation: the thigh's rotation
constexpr std::size_t kKneeCoordinate = 3;  // then the shank's
// In the solve that picks the knee's side, the knee counts a tenth of the sole points.
constexpr double kKneeTargetScale = 0.1;
// Warm-start weight (m²/rad²): this problem has no free directions, so far less than the marker IK's.
constexpr double kWarmStartWeight_m2_per_rad2 = 1e-12;

// The rotations of one human leg at one frame, in the pelvis frame (identity: the leg straight, the foot
// flat and forward, as at all coordinates 0).
struct HumanLeg {
  Eigen::Matrix3d thigh, shank, foot;
};

// Forward kinematics of the Gait2354 leg chain, rotations composed from the pelvis down.
HumanLeg human_leg(const std::array<const std::vector<double>*, motion::kLegCoordinates.size()>& columns, Side side,
                   std::size_t k) {
  HumanLeg leg;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  for (std::size_t c = 0; c < motion::kLegCoordinates.size(); ++c) {
    const auto a = motion::leg_coordinate_axis(c, side);
    rotation = rotation * Eigen::AngleAxisd((*columns[c])[k], Eigen::Vector3d(a[0], a[1], a[2])).toRotationMatrix();
    if (c + 1 == kHipCoordinates) leg.thigh = rotation;
    if (c == kKneeCoordinate) leg.shank = rotation;
  }
  leg.foot = rotation;
  return leg;
}

// Yaw, pitch and roll of R = Rz(yaw) · Ry(pitch) · Rx(roll).
Eigen::Vector3d yaw_pitch_roll(const Eigen::Matrix3d& r) {
  return {std::atan2(r(1, 0), r(0, 0)), std::atan2(-r(2, 0), std::hypot(r(0, 0), r(1, 0))), std::atan2(r(2, 1), r(2, 2))};
}

Eigen::Matrix3d from_yaw_pitch_roll(double yaw, double pitch, double roll) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// How much of the human foot's tilt the sole takes at time t: none in stance, sin² of the swing phase in
// swing. The right leg stands for the first half of the stride (phase 0 is its heel strike), the left for
// the second.
double tilt_share(Side side, double t_s, double period_s) {
  const double half_s = 0.5 * period_s;
  const double swing_start_s = side == Side::kRight ? half_s : 0.0;
  const double into_swing_s = t_s - swing_start_s;
  if (into_swing_s < 0.0 || into_swing_s > half_s) return 0.0;
  const double s = std::sin(kPi * into_swing_s / half_s);
  return s * s;
}

}  // namespace

MarkerIkResult solve_task_space(const robot::Robot& robot, const motion::Motion& stride, const TaskSpaceOptions& options) {
  if (!(stride.period_s > 0.0)) throw std::invalid_argument("solve_task_space: the motion must be one period of a cycle");
  // Each leg is solved twice per frame. The sole's pose alone (ankle and two sole points: six
  // coordinates for six joints) has two solutions, the knee bent either side of the leg's longest
  // reach; so the first solve aims at the knee too, which picks the human's, and the second, from there,
  // puts the sole exactly.
  const dynamics::Model& multibody = robot.biped.model;
  std::array<RobotLeg, kSides> legs = robot_legs(robot);
  std::array<RobotLeg, kSides> branch_legs = legs;
  const double lever_m = options.sole_point_lever_m;
  for (std::size_t s = 0; s < kSides; ++s) {
    // The side point lies inward (towards the other foot), on the sole either way.
    const std::array<Vector3, kLegTargets> offsets = {Vector3::Zero(), Vector3(lever_m, 0.0, 0.0), Vector3(0.0, s == 0 ? lever_m : -lever_m, 0.0)};
    legs[s].frame = {legs[s].ankle_frame, legs[s].sole_frame, legs[s].sole_frame};
    legs[s].offset_m = offsets;
    branch_legs[s].frame = {legs[s].knee_frame, legs[s].sole_frame, legs[s].sole_frame};
    branch_legs[s].offset_m = offsets;
    branch_legs[s].target_scale = {kKneeTargetScale, 1.0, 1.0};
  }

  // The robot's segments at q = 0 (its straight leg, as for the retarget and the marker IK): hip → knee,
  // knee → ankle, and ankle → sole in the sole's frame.
  Eigen::VectorXd q_full = dynamics::neutralConfiguration(multibody);
  dynamics::Data data(multibody);
  dynamics::forwardKinematics(multibody, data, q_full);
  std::array<Vector3, kSides> robot_hip, thigh_m, shank_m, sole_from_ankle_m;
  for (std::size_t s = 0; s < kSides; ++s) {
    robot_hip[s] = dynamics::framePlacement(multibody, data, legs[s].hip_frame).translation;
    const Vector3 knee = dynamics::framePlacement(multibody, data, legs[s].knee_frame).translation;
    const Vector3 ankle = dynamics::framePlacement(multibody, data, legs[s].ankle_frame).translation;
    const auto sole = dynamics::framePlacement(multibody, data, legs[s].sole_frame);
    thigh_m[s] = knee - robot_hip[s];
    shank_m[s] = ankle - knee;
    sole_from_ankle_m[s] = sole.rotation.transpose() * (sole.translation - ankle);
  }

  std::array<std::array<const std::vector<double>*, motion::kLegCoordinates.size()>, kSides> columns{};
  for (std::size_t s = 0; s < kSides; ++s)
    for (std::size_t c = 0; c < motion::kLegCoordinates.size(); ++c)
      columns[s][c] = &stride.column(motion::side_column(motion::kLegCoordinates[c], kSideOrder[s]), "needed by the task-space reference");

  MarkerIkResult result;
  result.source = stride.source;
  result.time_s = stride.time_s;
  result.period_s = stride.period_s;
  result.robot_segment_m = {thigh_m[0].norm(), shank_m[0].norm(), 0.0};
  IkResultRecorder recorder(result, robot, kTargetNames);
  // Determined (six joints, six coordinates): no pull towards the neutral pose, a tiny warm-start term.
  LegSolverOptions solver_options;
  solver_options.twist_roll_weight_m2_per_rad2 = 0.0;
  solver_options.warm_start_weight_m2_per_rad2 = kWarmStartWeight_m2_per_rad2;
  std::array<LegSolver, kSides> solvers{LegSolver(multibody, legs[0], solver_options), LegSolver(multibody, legs[1], solver_options)};
  std::array<LegSolver, kSides> branch_solvers{LegSolver(multibody, branch_legs[0], solver_options),
                                               LegSolver(multibody, branch_legs[1], solver_options)};
  std::array<LegVector, kSides> q_warm{LegVector::Zero(), LegVector::Zero()};
  for (std::size_t k = 0; k < stride.frame_count(); ++k) {
    for (std::size_t s = 0; s < kSides; ++s) {
      // The human rotations on the robot's segments, from the robot's hip.
      const HumanLeg human = human_leg(columns[s], kSideOrder[s], k);
      const Vector3 knee = robot_hip[s] + human.thigh * thigh_m[s];
      const Vector3 ankle = knee + human.shank * shank_m[s];
      const Eigen::Vector3d ypr = yaw_pitch_roll(human.foot);
      const double share = tilt_share(kSideOrder[s], stride.time_s[k], stride.period_s);
      const Eigen::Matrix3d sole_rotation = from_yaw_pitch_roll(ypr[0], share * ypr[1], share * ypr[2]);
      const Vector3 sole = ankle + sole_rotation * sole_from_ankle_m[s];
      const Vector3 sole_front = sole + sole_rotation * legs[s].offset_m[1], sole_side = sole + sole_rotation * legs[s].offset_m[2];
      q_warm[s] = branch_solvers[s].solve(q_warm[s], q_full, {knee, sole_front, sole_side}, result.total_iterations);
      q_warm[s] = solvers[s].solve(q_warm[s], q_full, {ankle, sole_front, sole_side}, result.total_iterations);
      recorder.add_leg(s, k, legs[s], q_warm[s], solvers[s].last_residual());
    }
  }
  recorder.finish();
  return result;
}

}  // namespace gait::capture
