// The inputs several commands share: the default robot files and the --motion argument.

#include "commands.hpp"
#include "gait/motion/builtin_walk.hpp"
#include "gait/motion/mot_reader.hpp"
#include "gait/motion/stride.hpp"

namespace gaitc {

std::string default_urdf_path() { return GAIT_DEFAULT_URDF; }
std::string default_servo_map_path() { return GAIT_DEFAULT_SERVO_MAP; }

MotionInput load_motion(const std::string& motion_spec, const gait::ProgressFn& progress) {
  if (motion_spec == gait::motion::kBuiltinMotionName) return MotionInput{gait::motion::builtin_walk(), std::nullopt};
  gait::motion::Motion recording = gait::motion::read_mot(motion_spec);
  gait::motion::GaitCycle cycle = gait::motion::extract_stride(recording, progress);
  return MotionInput{std::move(cycle), std::move(recording)};
}

}  // namespace gaitc
