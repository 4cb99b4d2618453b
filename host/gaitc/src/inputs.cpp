// The inputs several commands share: the default robot files and the --motion argument.

#include <algorithm>
#include <cmath>

#include "commands.hpp"
#include "console.hpp"
#include "gait/capture/capture_walk.hpp"
#include "gait/capture/task_space.hpp"
#include "gait/motion/builtin_walk.hpp"
#include "gait/motion/mot_reader.hpp"
#include "gait/motion/stride.hpp"
#include "gait/retarget/retarget.hpp"

namespace gaitc {
namespace {

// A capture file: markers → joint centres → marker IK on the robot (eq. 18) → the human coordinates the
// retarget takes → the symmetric stride fit, with the period and phase from the detected heel strikes.
MotionInput load_capture(const std::string& path, gait::capture::CaptureFormat file_format, const gait::robot::Robot& robot,
                         double bvh_metres_per_unit) {
  namespace capture = gait::capture;
  const capture::MarkerSet markers = capture::read_capture_points(path, file_format, bvh_metres_per_unit);
  const capture::CaptureWalk walk = capture::solve_capture_walk(robot, markers);
  gait::motion::Motion human = gait::retarget::human_leg_coordinates(walk.ik.to_motion(), robot);
  gait::motion::GaitCycle cycle = gait::motion::fit_symmetric_cycle(human, walk.stride_s, walk.right_heel_strike_s);
  cycle.phase0_event = "right heel strike (heel furthest ahead of the pelvis)";
  cycle.provenance = format("%zu points at %.0f Hz, marker IK onto the robot over %zu frames", markers.marker_count(),
                            markers.rate_hz, walk.points.frame_count());

  MotionInput input{std::move(cycle), std::move(human), {}};
  input.notes.push_back("points   " + walk.layout->name + "; joint centres " + walk.joint_centres);
  input.notes.push_back(format("stride   %.3f s, the mean of %zu heel-strike intervals; treadmill: %s", walk.stride_s,
                               walk.strides_seen, walk.treadmill.on_treadmill ? "yes (the IK works in the pelvis frame)" : "no"));
  double rms_sum_m2 = 0.0, max_m = 0.0;
  for (const capture::TargetResidual& target : walk.ik.targets) {
    rms_sum_m2 += target.rms_m * target.rms_m;
    max_m = std::max(max_m, target.max_m);
  }
  input.notes.push_back(format("ik       residual rms %.1f mm, max %.1f mm over the %zu target points (robot scale)",
                               1e3 * std::sqrt(rms_sum_m2 / static_cast<double>(walk.ik.targets.size())), 1e3 * max_m,
                               walk.ik.targets.size()));
  return input;
}

}  // namespace

gait::motion::Motion task_space_stride(const gait::motion::Motion& stride, const gait::robot::Robot& robot,
                                       std::string* note) {
  const gait::capture::MarkerIkResult solved = gait::capture::solve_task_space(robot, stride);
  double max_m = 0.0;
  for (const gait::capture::TargetResidual& target : solved.targets) max_m = std::max(max_m, target.max_m);
  *note = format("reference task space: torso upright, stance sole flat, swing sole tilted as the human foot; the "
                 "robot's soles within %.3f mm of their targets", 1e3 * max_m);
  return gait::retarget::human_leg_coordinates(solved.to_motion(), robot);
}

std::string default_urdf_path() { return GAIT_DEFAULT_URDF; }
std::string default_servo_map_path() { return GAIT_DEFAULT_SERVO_MAP; }

MotionInput load_motion(const std::string& motion_spec, const gait::robot::Robot& robot, double bvh_metres_per_unit,
                        const gait::ProgressFn& progress) {
  if (motion_spec == gait::motion::kBuiltinMotionName) return MotionInput{gait::motion::builtin_walk(), std::nullopt, {}};
  if (const auto format = gait::capture::capture_format_of(motion_spec))
    return load_capture(motion_spec, *format, robot, bvh_metres_per_unit);
  gait::motion::Motion recording = gait::motion::read_mot(motion_spec);
  gait::motion::GaitCycle cycle = gait::motion::extract_stride(recording, progress);
  return MotionInput{std::move(cycle), std::move(recording), {}};
}

}  // namespace gaitc
