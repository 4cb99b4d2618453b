#pragma once
// What the physics tests share: the project's robot, loaded once per test binary.
#include "gait/robot/robot.hpp"

namespace physics_test {

inline const gait::robot::Robot& bioloid() {
  static const gait::robot::Robot robot =
      gait::robot::load_robot(GAIT_MODEL_DIR "/bioloid_typea.urdf", GAIT_MODEL_DIR "/servo_map.csv");
  return robot;
}

}  // namespace physics_test
