#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include "gait/common/angles.hpp"
#include "gait/common/error.hpp"
#include "gait/common/file_io.hpp"
#include "gait/motion/builtin_walk.hpp"
#include "gait/retarget/retarget.hpp"
#include "gait/robot/robot.hpp"
#include "test_support.hpp"

namespace {

using gait::retarget::RetargetOptions;
using gait::retarget::RobotTrajectory;

gait::robot::Robot project_robot() {
  return gait::robot::load_robot(test_support::model_file("bioloid_typea.urdf"), test_support::model_file("servo_map.csv"));
}

const gait::retarget::JointTrajectory& joint(const RobotTrajectory& trajectory, const std::string& name) {
  for (const auto& j : trajectory.joints)
    if (j.joint == name) return j;
  throw std::out_of_range("no joint " + name);
}

RobotTrajectory retarget_builtin(const RetargetOptions& options = {}) {
  return gait::retarget::retarget(gait::motion::builtin_walk().sample(), project_robot(), options);
}

}  // namespace

// Each leg joint follows its human coordinate with the sign the URDF's axes give: the project's model
// turns every leg joint the opposite way to OpenSim (knee flexion positive, hip flexion negative, ...).
TEST(Retarget, MapsLegCoordinatesWithSignsFromTheUrdfAxes) {
  const RobotTrajectory trajectory = retarget_builtin();
  const std::pair<const char*, const char*> expected[] = {
      {"r_hip_twist_joint", "hip_rotation_r"},   {"l_hip_lateral_joint", "hip_adduction_l"},
      {"r_hip_swing_joint", "hip_flexion_r"},    {"l_knee_joint", "knee_angle_l"},
      {"r_ankle_swing_joint", "ankle_angle_r"},  {"l_ankle_lateral_joint", "subtalar_angle_l"},
  };
  for (const auto& [robot_joint, coordinate] : expected) {
    EXPECT_EQ(joint(trajectory, robot_joint).human_coordinate, coordinate);
    EXPECT_EQ(joint(trajectory, robot_joint).sign, -1) << robot_joint;
  }
  // OpenSim's knee flexion is negative; the robot's knee (axis +y) flexes positive, up to about 70 deg.
  const auto [knee_low, knee_high] = joint(trajectory, "r_knee_joint").spline.position_range();
  EXPECT_GT(gait::deg_from_rad(knee_high), 65.0);
  EXPECT_GT(knee_low, -1e-9);
}

// The 18 trajectories come in servo-map order, and the joints no human angle drives (the arms) hold the
// URDF zero pose.
TEST(Retarget, HoldsTheArmsAtTheZeroPose) {
  const RobotTrajectory trajectory = retarget_builtin();
  ASSERT_EQ(trajectory.joints.size(), 18u);
  EXPECT_EQ(trajectory.joints.front().joint, "r_shoulder_swing_joint");
  EXPECT_EQ(trajectory.joints.back().joint, "l_ankle_lateral_joint");
  for (const char* arm : {"r_shoulder_swing_joint", "l_shoulder_lateral_joint", "r_elbow_joint"}) {
    EXPECT_TRUE(joint(trajectory, arm).human_coordinate.empty());
    EXPECT_EQ(joint(trajectory, arm).spline.peak_speed(), 0.0);
    EXPECT_EQ(joint(trajectory, arm).spline.position(0.7), gait::retarget::kHeldAngleRad);
  }
}

// Default timing: the stride is slowed until the fastest joint uses half its URDF velocity limit, rounded
// up to 10 ms, so that joint sits just under half its limit and none is above.
TEST(Retarget, DefaultStrideKeepsEveryJointUnderHalfItsSpeedLimit) {
  const gait::robot::Robot robot = project_robot();
  const RobotTrajectory trajectory = gait::retarget::retarget(gait::motion::builtin_walk().sample(), robot, {});
  EXPECT_GT(trajectory.time_scale, 1.0);
  EXPECT_NEAR(std::round(trajectory.period_s / gait::retarget::kStrideRoundingS) * gait::retarget::kStrideRoundingS,
              trajectory.period_s, 1e-12);
  double highest_fraction = 0.0;
  for (const auto& j : trajectory.joints) {
    const double fraction = j.spline.peak_speed() / robot.model.find_joint(j.joint)->limits.velocity_rad_s;
    EXPECT_LE(fraction, gait::retarget::kDefaultSpeedFraction) << j.joint;
    highest_fraction = std::max(highest_fraction, fraction);
  }
  // Rounding up by at most 10 ms of a ~2.7 s stride lowers the top speed by less than 1 %.
  EXPECT_GT(highest_fraction, gait::retarget::kDefaultSpeedFraction * 0.99);
  EXPECT_TRUE(trajectory.warnings.empty());
}

// --stride-s and --time-scale set the stride, and speeds scale inversely with it.
TEST(Retarget, HonoursAnExplicitStrideOrTimeScale) {
  RetargetOptions by_stride;
  by_stride.stride_s = 4.0;
  RetargetOptions by_scale;
  by_scale.time_scale = 2.0;
  const RobotTrajectory slow = retarget_builtin(by_stride);
  const RobotTrajectory doubled = retarget_builtin(by_scale);
  EXPECT_DOUBLE_EQ(slow.period_s, 4.0);
  EXPECT_DOUBLE_EQ(doubled.period_s, 2.0 * doubled.human_period_s);
  const double ratio = joint(slow, "r_knee_joint").spline.peak_speed() / joint(doubled, "r_knee_joint").spline.peak_speed();
  EXPECT_NEAR(ratio, doubled.period_s / slow.period_s, 1e-9);
}

// A stride faster than the servos allow is compiled but warned about, joint by joint.
TEST(Retarget, WarnsAboutJointsFasterThanTheirLimit) {
  RetargetOptions fast;
  fast.stride_s = 0.5;
  const RobotTrajectory trajectory = retarget_builtin(fast);
  ASSERT_FALSE(trajectory.warnings.empty());
  EXPECT_NE(trajectory.warnings.front().find("rad/s limit"), std::string::npos) << trajectory.warnings.front();
}

// Samples beyond a joint limit (a hyperextended knee) are clamped onto the limit, with a warning.
TEST(Retarget, ClampsToJointLimitsWithAWarning) {
  gait::motion::Motion stride = gait::motion::builtin_walk().sample();
  auto& knee = stride.columns[*stride.find_column("knee_angle_r")];
  knee[3] = gait::rad_from_deg(5.0);  // 5 deg of hyperextension: the robot knee would go to -5 deg
  const RobotTrajectory trajectory = gait::retarget::retarget(stride, project_robot(), {});
  const auto& robot_knee = joint(trajectory, "r_knee_joint");
  EXPECT_EQ(robot_knee.clamped_knots, 1u);
  EXPECT_NEAR(gait::deg_from_rad(robot_knee.worst_excess_rad), 5.0, 1e-9);
  EXPECT_EQ(robot_knee.spline.knots()[3], project_robot().model.find_joint("r_knee_joint")->limits.lower_rad);
  ASSERT_EQ(trajectory.warnings.size(), 1u);
  EXPECT_EQ(trajectory.warnings.front().rfind("r_knee_joint: 1 of 74 samples beyond the joint limits", 0), 0u)
      << trajectory.warnings.front();
}

// A URDF whose hip-roll axis does not lie along the human adduction axis cannot be retargeted, and the
// error names the URDF and the joint.
TEST(Retarget, RefusesAUrdfWhoseAxisDoesNotMatchTheHumanJoint) {
  const auto dir = test_support::scratch_dir();
  std::string urdf = gait::read_text_file(test_support::model_file("bioloid_typea.urdf"));
  const std::string joint_tag = "<joint name=\"r_hip_lateral_joint\"";
  const std::size_t axis = urdf.find("<axis xyz=\"-1 0 0\"/>", urdf.find(joint_tag));
  ASSERT_NE(axis, std::string::npos);
  urdf.replace(axis, std::string("<axis xyz=\"-1 0 0\"/>").size(), "<axis xyz=\"0 0 1\"/>");
  const std::string tilted = (dir / "tilted.urdf").string();
  gait::write_file_atomic(tilted, urdf);
  const gait::robot::Robot robot = gait::robot::load_robot(tilted, test_support::model_file("servo_map.csv"));
  try {
    gait::retarget::retarget(gait::motion::builtin_walk().sample(), robot, {});
    FAIL() << "retarget accepted a hip roll about z";
  } catch (const gait::InputError& error) {
    EXPECT_EQ(error.file(), tilted);
    EXPECT_NE(error.problem().find("joint r_hip_lateral_joint: axis (0, 0, 1)"), std::string::npos) << error.what();
  }
}
