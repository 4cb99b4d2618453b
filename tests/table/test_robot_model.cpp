#include <gtest/gtest.h>

#include <string>

#include "gait/common/error.hpp"
#include "gait/common/file_io.hpp"
#include "gait/robot/robot_model.hpp"
#include "test_support.hpp"

namespace {

std::string load_error(const std::string& path) {
  try {
    gait::robot::load_urdf(path).model;
  } catch (const gait::InputError& error) {
    return error.what();
  }
  return "";
}

}  // namespace

// The project's URDF loads with its 18 revolute joints, their limits, and axes expressed in the torso
// frame (the model README: pitch +y both sides, roll -x right / +x left, yaw -z right / +z left).
TEST(RobotModel, LoadsTheProjectUrdfWithAxesInTheRootFrame) {
  const gait::robot::RobotModel model = gait::robot::load_urdf(test_support::model_file("bioloid_typea.urdf")).model;
  EXPECT_EQ(model.root_link, "torso_link");
  EXPECT_EQ(model.joints.size(), 18u);
  const gait::robot::RobotJoint* knee = model.find_joint("r_knee_joint");
  ASSERT_NE(knee, nullptr);
  EXPECT_TRUE(knee->axis_in_root.isApprox(Eigen::Vector3d(0, 1, 0)));
  EXPECT_DOUBLE_EQ(knee->limits.lower_rad, 0.0);
  EXPECT_DOUBLE_EQ(knee->limits.upper_rad, 2.6155);  // the servo's travel end, which the stock motions reach
  EXPECT_GT(knee->limits.velocity_rad_s, 0.0);
  EXPECT_TRUE(model.find_joint("r_hip_lateral_joint")->axis_in_root.isApprox(Eigen::Vector3d(-1, 0, 0)));
  EXPECT_TRUE(model.find_joint("l_hip_twist_joint")->axis_in_root.isApprox(Eigen::Vector3d(0, 0, 1)));
  EXPECT_EQ(model.find_joint("r_foot_joint"), nullptr);  // fixed joints are not servo joints
}

// Joint origins rotate the axes of the joints below them: a child axis given as local z under a parent
// turned 90 deg about x points along -y in the root frame.
TEST(RobotModel, ComposesOriginRotationsDownTheChain) {
  const auto dir = test_support::scratch_dir();
  const std::string path = (dir / "chain.urdf").string();
  gait::write_file_atomic(path, R"(<robot name="chain">
  <link name="base"/><link name="a"/><link name="b"/>
  <joint name="first" type="revolute"><parent link="base"/><child link="a"/>
    <origin rpy="1.5707963267948966 0 0"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="second" type="revolute"><parent link="a"/><child link="b"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>)");
  const gait::robot::RobotModel model = gait::robot::load_urdf(path).model;
  EXPECT_TRUE(model.find_joint("first")->axis_in_root.isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_TRUE(model.find_joint("second")->axis_in_root.isApprox(Eigen::Vector3d(0, -1, 0), 1e-12));
}

// A malformed URDF is one line naming the file, with urdfdom's reason instead of its console output.
TEST(RobotModel, ReportsAMalformedUrdfInOneLine) {
  const auto dir = test_support::scratch_dir();
  const std::string path = (dir / "broken.urdf").string();
  gait::write_file_atomic(path, "<robot name=\"broken\"><link name=\"a\"/><joint name=\"j\" type=\"revolute\">");
  const std::string error = load_error(path);
  EXPECT_EQ(error.rfind(path + ": not a valid URDF: ", 0), 0u) << error;
  EXPECT_EQ(error.find('\n'), std::string::npos);
}

// Limits that cannot be played (lower >= upper, no speed) are refused with the joint named.
TEST(RobotModel, RefusesUnusableLimits) {
  const auto dir = test_support::scratch_dir();
  const std::string path = (dir / "limits.urdf").string();
  gait::write_file_atomic(path, R"(<robot name="limits">
  <link name="base"/><link name="a"/>
  <joint name="j" type="revolute"><parent link="base"/><child link="a"/>
    <axis xyz="0 0 1"/><limit lower="1" upper="-1" effort="1" velocity="1"/></joint>
</robot>)");
  EXPECT_EQ(load_error(path), path + ": joint j: lower limit 1 rad is not below upper limit -1 rad");
}

// A missing URDF names the file and the system's reason.
TEST(RobotModel, ReportsAMissingFile) {
  EXPECT_EQ(load_error("no/such/robot.urdf"), "no/such/robot.urdf: cannot read: No such file or directory");
}
