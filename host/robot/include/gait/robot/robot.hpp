#pragma once
/// \file
/// The robot description of the compiler: the URDF model and the servo map that was checked against it.

#include <string>

#include "gait/robot/robot_model.hpp"
#include "gait/robot/servo_map.hpp"

namespace gait::robot {

struct Robot {
  RobotModel model;
  ServoMap servos;  ///< every channel's joint is a revolute joint of `model`

  /// The URDF joint a servo channel drives; the servo map's check guarantees it exists.
  const RobotJoint& joint_of(const ServoChannel& channel) const;
};

/// Loads the URDF, then the servo map checked against it. Throws InputError naming the faulty file.
Robot load_robot(const std::string& urdf_path, const std::string& servo_map_path);

}  // namespace gait::robot
