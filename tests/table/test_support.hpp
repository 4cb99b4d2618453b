#pragma once

#include "../common/scratch_dir.hpp"
// Fixtures the table tests share: the project's robot model, the built-in walk compiled onto it, and a
// scratch folder per test in the build tree.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "gait/motion/builtin_walk.hpp"
#include "gait/retarget/retarget.hpp"
#include "gait/robot/robot.hpp"
#include "gait/table/compile.hpp"

namespace test_support {

inline std::string model_file(const std::string& name) { return std::string(GAIT_MODEL_DIR) + "/" + name; }

inline gait::robot::Robot project_robot() {
  return gait::robot::load_robot(model_file("bioloid_typea.urdf"), model_file("servo_map.csv"));
}

inline gait::retarget::RobotTrajectory builtin_trajectory(const gait::robot::Robot& robot) {
  return gait::retarget::retarget(gait::motion::builtin_walk().sample(), robot, {});
}

inline gait::table::CompiledTable compile_builtin(const gait::robot::Robot& robot,
                                                  const gait::table::TableOptions& options = {}) {
  return gait::table::compile_table(builtin_trajectory(robot), robot.servos, options);
}

using gait_test::scratch_dir;

}  // namespace test_support
