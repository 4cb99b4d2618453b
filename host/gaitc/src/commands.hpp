#pragma once
// gaitc's subcommands. Each parses its own arguments, prints its own --help, and returns an exit code;
// errors travel as exceptions to main(), which prints them as one line.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "gait/common/progress.hpp"
#include "gait/motion/gait_cycle.hpp"
#include "gait/motion/motion.hpp"
#include "gait/robot/robot.hpp"

namespace gaitc {

constexpr int kExitOk = 0;
constexpr int kExitInputError = 1;  ///< a file is missing, malformed or inconsistent
constexpr int kExitUsage = 2;       ///< the command line is wrong
constexpr int kExitInternal = 3;    ///< a bug in gaitc
/// The dynamics filter found no gait that passes the dense check: the motion is not feasible for the
/// robot under the given limits (the report says which constraint, when and by how much).
constexpr int kExitInfeasible = 4;
/// The physics check saw the robot fall, or a stance foot slip beyond its limit (gaitc check).
constexpr int kExitFell = 5;

int run_compile(const std::vector<std::string>& args);
int run_info(const std::vector<std::string>& args);
int run_export(const std::vector<std::string>& args);
int run_motion(const std::vector<std::string>& args);
int run_dynamics(const std::vector<std::string>& args);
int run_check(const std::vector<std::string>& args);
int run_twin(const std::vector<std::string>& args);
int run_import_mtn(const std::vector<std::string>& args);

/// Default robot files: the project's model, located at build time.
std::string default_urdf_path();
std::string default_servo_map_path();

/// A motion as `--motion` names it: the built-in walk, an OpenSim .mot recording, or a capture file
/// (.trc, .c3d, .bvh) solved onto the robot by marker IK, and the stride extracted from it.
struct MotionInput {
  gait::motion::GaitCycle cycle;
  /// The human leg coordinates the stride was fitted to: the .mot's columns, or for a capture file the
  /// marker IK's robot angles mapped back to them. Unset for the built-in walk.
  std::optional<gait::motion::Motion> recording;
  std::vector<std::string> notes;  ///< for a capture file: how its points became joint angles, for people
};
/// The task-space reference of `stride` (capture/task_space.hpp) as the human leg coordinates the
/// retarget maps onto exactly those robot joint angles; `note` gets one line on how well it was met.
gait::motion::Motion task_space_stride(const gait::motion::Motion& stride, const gait::robot::Robot& robot,
                                       std::string* note);
/// `robot` is the robot a capture file's markers are solved onto (eq. 18); `bvh_metres_per_unit` scales a
/// BVH skeleton.
MotionInput load_motion(const std::string& motion_spec, const gait::robot::Robot& robot, double bvh_metres_per_unit,
                        const gait::ProgressFn& progress);

}  // namespace gaitc
