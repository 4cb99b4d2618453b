// The task-space reference (capture/task_space.hpp): the human legs' placement in space, solved on the
// robot. The human chain is checked against leg geometry worked out by hand for a planar stride, the
// robot's side through its own forward kinematics.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "gait/capture/task_space.hpp"
#include "gait/common/angles.hpp"
#include "gait/common/error.hpp"
#include "gait/dynamics/kinematics.hpp"
#include "gait/motion/builtin_walk.hpp"
#include "gait/motion/gait_cycle.hpp"

namespace gait::capture {
namespace {

const robot::Robot& bioloid() {
  static const robot::Robot loaded = robot::load_robot(GAIT_BIOLOID_URDF, GAIT_BIOLOID_SERVO_MAP);
  return loaded;
}

constexpr std::size_t kFrames = 64;
constexpr double kPeriodS = 1.0;

// A planar stride, the same on both legs: hip flexion a, knee flexion b, the foot pitched c against the
// ground (ankle angle b − a + c: Gait2354's flexion, knee and ankle axes are one axis, so the foot's
// pitch is their sum), every other coordinate 0.
motion::Motion planar_stride(double a_rad, double b_rad, double c_rad) {
  motion::Motion stride;
  stride.source = "planar stride";
  stride.period_s = kPeriodS;
  for (std::size_t k = 0; k < kFrames; ++k) stride.time_s.push_back(kPeriodS * static_cast<double>(k) / kFrames);
  for (motion::Side side : {motion::Side::kRight, motion::Side::kLeft})
    for (std::string_view coordinate : motion::kLegCoordinates) {
      double value = 0.0;
      if (coordinate == "hip_flexion") value = a_rad;
      if (coordinate == "knee_angle") value = -b_rad;  // negative in flexion
      if (coordinate == "ankle_angle") value = b_rad - a_rad + c_rad;
      stride.column_names.push_back(motion::side_column(coordinate, side));
      stride.column_units.push_back(motion::CoordinateUnit::kRadian);
      stride.columns.emplace_back(kFrames, value);
    }
  return stride;
}

// The robot's sole `side` (0 right, 1 left) at frame k of `solved`, by forward kinematics with the base at
// the identity (torso upright).
Eigen::Matrix3d robot_sole(const MarkerIkResult& solved, std::size_t k, int side) {
  const dynamics::Model& model = bioloid().biped.model;
  Eigen::VectorXd q = dynamics::neutralConfiguration(model);
  for (std::size_t j = 0; j < solved.joint_names.size(); ++j) q[model.bodies[model.body_index(solved.joint_names[j])].idx_q] = solved.q_rad[k][j];
  dynamics::Data data(model);
  dynamics::forwardKinematics(model, data, q);
  return dynamics::framePlacement(model, data, model.frame_index(side == 0 ? "r_sole_link" : "l_sole_link")).rotation;
}

// Protects the conventions end to end: the human standing straight, feet flat, is the robot's q = 0.
TEST(TaskSpace, StandingStraightIsTheRobotZeroPose) {
  const MarkerIkResult solved = solve_task_space(bioloid(), planar_stride(0.0, 0.0, 0.0));
  ASSERT_EQ(solved.q_rad.size(), kFrames);
  for (const auto& frame : solved.q_rad)
    for (double q : frame) EXPECT_NEAR(q, 0.0, 1e-7);
}

// Protects the human chain and the easing against joint angles worked out by hand with the URDF's sign
// convention (models/bioloid_typea/README.md: pitch about +y on both sides, positive = thigh backward,
// knee flexion, toes down): hip flexion a is hip pitch −a, knee flexion b is knee +b, and the sole's pitch
// hip + knee + ankle is 0 in stance and the human foot's, −c, eased by sin² of the swing phase in swing.
TEST(TaskSpace, PlanarLegFollowsTheHumanAndTheSwingSoleEasesIntoTheFootPitch) {
  const double a = 0.3, b = 0.5, c = -0.2;
  const MarkerIkResult solved = solve_task_space(bioloid(), planar_stride(a, b, c));
  for (int side = 0; side < 2; ++side) {
    for (std::size_t k = 0; k < kFrames; ++k) {
      // Swing: the left leg in the first half stride, the right in the second.
      const double into_swing = solved.time_s[k] / (0.5 * kPeriodS) - (side == 1 ? 0.0 : 1.0);
      const double share = into_swing >= 0.0 && into_swing <= 1.0 ? std::pow(std::sin(kPi * into_swing), 2) : 0.0;
      const double expected[6] = {0.0, 0.0, -a, b, a - b - share * c, 0.0};
      for (int j = 0; j < 6; ++j)
        EXPECT_NEAR(solved.q_rad[k][static_cast<std::size_t>(6 * side + j)], expected[j], 1e-6)
            << solved.joint_names[static_cast<std::size_t>(6 * side + j)] << " frame " << k << " share " << share;
    }
  }
  for (const TargetResidual& target : solved.targets) EXPECT_LT(target.max_m, 1e-7) << target.name;
}

// Protects what the option is for: on the built-in walk, with the torso upright, the stance sole is flat
// in every stance frame (so a filter that keeps the stance sole flat can keep the torso upright), the
// targets are met to a micrometre, no joint is held at a limit, and each knee bends as the human's.
TEST(TaskSpace, BuiltinWalkStanceSoleFlatUnderAnUprightTorso) {
  const motion::Motion stride = motion::builtin_walk().sample();
  const MarkerIkResult solved = solve_task_space(bioloid(), stride);
  double worst_tilt_rad = 0.0;
  for (std::size_t k = 0; k < solved.q_rad.size(); ++k) {
    const int stance = solved.time_s[k] < 0.5 * stride.period_s ? 0 : 1;
    worst_tilt_rad = std::max(worst_tilt_rad, std::acos(std::min(1.0, robot_sole(solved, k, stance)(2, 2))));
  }
  std::printf("builtin stance sole tilt at most %.2e rad\n", worst_tilt_rad);
  for (const TargetResidual& target : solved.targets) std::printf("builtin %-16s rms %.3f mm, max %.3f mm\n", target.name.c_str(), 1e3 * target.rms_m, 1e3 * target.max_m);
  EXPECT_LT(worst_tilt_rad, 1e-6);
  for (const TargetResidual& target : solved.targets) EXPECT_LT(target.max_m, 1e-6) << target.name;
  // The knee bends the human's way (the sole pose alone has a second solution, the knee bent the other
  // side of the leg's longest reach), by close to the human's flexion.
  const std::vector<double>& knee_angle = stride.column("knee_angle_r", "the test");
  const auto knee = static_cast<std::size_t>(std::find(solved.joint_names.begin(), solved.joint_names.end(), "r_knee_joint") -
                                             solved.joint_names.begin());
  double worst_knee_rad = 0.0;
  for (std::size_t k = 0; k < solved.q_rad.size(); ++k)
    worst_knee_rad = std::max(worst_knee_rad, std::abs(solved.q_rad[k][knee] + knee_angle[k]));
  std::printf("builtin knee at most %.3f rad from the human flexion\n", worst_knee_rad);
  EXPECT_LT(worst_knee_rad, 0.05);
  for (std::size_t j = 0; j < solved.frames_at_limit.size(); ++j) EXPECT_EQ(solved.frames_at_limit[j], 0u) << solved.joint_names[j];
}

// Protects the input check: a stride without a leg column is a one-line error naming the motion.
TEST(TaskSpace, MissingColumnNamesTheMotion) {
  motion::Motion stride = planar_stride(0.0, 0.0, 0.0);
  stride.column_names[3] = "knee_flexion_r";
  try {
    solve_task_space(bioloid(), stride);
    FAIL() << "expected an InputError";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("planar stride"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("knee_angle_r"), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace gait::capture
