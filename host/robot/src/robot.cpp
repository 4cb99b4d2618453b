#include "gait/robot/robot.hpp"

#include <cassert>

namespace gait::robot {

const RobotJoint& Robot::joint_of(const ServoChannel& channel) const {
  const RobotJoint* joint = model.find_joint(channel.joint);
  assert(joint != nullptr && "the servo map was checked against this model");
  return *joint;
}

Robot load_robot(const std::string& urdf_path, const std::string& servo_map_path) {
  Robot robot;
  robot.model = load_robot_model(urdf_path);
  robot.servos = load_servo_map(servo_map_path, robot.model);
  return robot;
}

}  // namespace gait::robot
