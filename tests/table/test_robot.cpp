#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "gait/robot/robot.hpp"
#include "test_support.hpp"

namespace {

using gait::robot::Robot;

// The joint names of a leg, hip to ankle.
std::vector<std::string> leg_joint_names(const Robot& robot, gait::robot::LegSide side) {
  std::vector<std::string> names;
  for (int m : robot.legs[side].joint) names.push_back(robot.coordinate_name(m));
  return names;
}

}  // namespace

// Protects the robot description the stages receive: the project's robot has two legs of six joints in
// URDF chain order (hip yaw, roll, pitch, knee, ankle pitch, roll), each ending at its sole frame.
TEST(RobotDescription, LegsAreTheUrdfChainsToTheSoles) {
  const Robot robot = test_support::project_robot();
  EXPECT_EQ(leg_joint_names(robot, gait::robot::kRightLeg),
            (std::vector<std::string>{"r_hip_twist_joint", "r_hip_lateral_joint", "r_hip_swing_joint", "r_knee_joint",
                                      "r_ankle_swing_joint", "r_ankle_lateral_joint"}));
  EXPECT_EQ(leg_joint_names(robot, gait::robot::kLeftLeg),
            (std::vector<std::string>{"l_hip_twist_joint", "l_hip_lateral_joint", "l_hip_swing_joint", "l_knee_joint",
                                      "l_ankle_swing_joint", "l_ankle_lateral_joint"}));
  EXPECT_EQ(robot.legs[gait::robot::kRightLeg].sole_link, "r_sole_link");
  EXPECT_EQ(robot.biped.right_sole, robot.biped.model.frame_index("r_sole_link"));
  EXPECT_EQ(robot.biped.left_sole, robot.biped.model.frame_index("l_sole_link"));
  EXPECT_EQ(robot.joint_count(), 18);
  // The sole: the foot plate's collision box (models/bioloid_typea/README.md), the same on both feet.
  for (const gait::robot::Leg& leg : robot.legs) {
    EXPECT_DOUBLE_EQ(leg.sole_length_m, 0.101);
    EXPECT_DOUBLE_EQ(leg.sole_width_m, 0.061);
  }
}

// Protects the mirror map E: it swaps each right joint with its left namesake, arms included, and
// applied twice is the identity.
TEST(RobotDescription, MirrorSwapsRightAndLeftJoints) {
  const Robot robot = test_support::project_robot();
  ASSERT_EQ(robot.mirror.size(), 18u);
  for (int m = 0; m < robot.joint_count(); ++m) {
    const std::string& name = robot.coordinate_name(m);
    const std::string& mirrored = robot.coordinate_name(robot.mirror[static_cast<std::size_t>(m)]);
    EXPECT_EQ(mirrored.substr(2), name.substr(2)) << name;
    EXPECT_NE(mirrored.front(), name.front()) << name;
    EXPECT_EQ(robot.mirror[static_cast<std::size_t>(robot.mirror[static_cast<std::size_t>(m)])], m) << name;
  }
}

// Protects the one loader: the servo map's channels, the URDF joints and the multibody agree on every
// joint, so a stage can go from a servo to its coordinate and its limits without a name lookup of its own.
TEST(RobotDescription, EveryServoHasItsCoordinateAndJoint) {
  const Robot robot = test_support::project_robot();
  for (const gait::robot::ServoChannel& channel : robot.servos.channels) {
    const int m = robot.coordinate_of(channel);
    EXPECT_EQ(robot.coordinate_name(m), channel.joint);
    EXPECT_EQ(robot.joint_of(channel).name, channel.joint);
    EXPECT_EQ(robot.biped.model.bodies[static_cast<std::size_t>(m) + 1].upper_rad, robot.joint_of(channel).limits.upper_rad);
  }
}
