#pragma once
/// \file
/// The URDF as the compiler needs it: the revolute joints, their limits, and the direction of each joint
/// axis in the root link's frame at q = 0. The retarget derives its sign conventions from those axes, so
/// the URDF stays the one source of truth for them.

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

namespace gait::robot {

/// Limits of a revolute joint, from its URDF `<limit>` element.
struct JointLimits {
  double lower_rad = 0.0;
  double upper_rad = 0.0;
  double velocity_rad_s = 0.0;  ///< largest joint speed
  double effort_nm = 0.0;       ///< largest joint torque
};

/// A revolute joint of the URDF.
struct RobotJoint {
  std::string name;
  JointLimits limits;
  /// Unit vector of the joint axis at q = 0 (every joint at zero), in the root link's frame. Positive q
  /// turns the child link about this axis by the right-hand rule.
  Eigen::Vector3d axis_in_root = Eigen::Vector3d::Zero();
};

/// The revolute joints of a robot, as read from its URDF.
struct RobotModel {
  std::string source;     ///< the URDF file, as the user named it
  std::string name;       ///< `<robot name=...>`
  std::string root_link;  ///< the link every chain starts from (the floating base)
  std::vector<RobotJoint> joints;  ///< every revolute joint, sorted by name

  /// The revolute joint called `joint_name`, or nullptr.
  const RobotJoint* find_joint(std::string_view joint_name) const;
};

/// Reads and checks a URDF: it must parse (urdfdom), and every revolute joint must have limits with
/// lower < upper and a non-zero axis. Throws InputError(urdf_path, ...) with urdfdom's own reason.
RobotModel load_robot_model(const std::string& urdf_path);

}  // namespace gait::robot
