#pragma once
/// \file
/// The task-space reference: rather than copying each human joint angle onto its
/// robot joint, take what the human legs do in space and solve the robot's legs for it, per frame:
///
/// - the torso upright (a GaitCycle carries no pelvis coordinates; a walking pelvis tilts and lists by a
///   few degrees only);
/// - each knee and ankle where the human leg puts them, scaled to the robot: the human thigh and shank
///   rotations (the Gait2354 coordinates through the human leg chain, composed in its order) applied to
///   the robot's own thigh and shank at q = 0, from the robot's hip (the marker IK's rule: human segment
///   directions, robot segment lengths, a straight leg onto the straight leg);
/// - the stance sole flat (right for the first half stride, which starts at the right heel strike, left
///   for the second), turned about the vertical as the human foot is;
/// - the swing sole tilted as the human foot is against the ground, eased in and out by sin² of the
///   swing phase, so that it leaves and meets the ground flat, as the step model needs. (The swing
///   spans the whole step even with the filter's --double-support-s: starting it after the phase made
///   the trailing sole drift past the dense check at 0.4 s and barely changed the torso at 0.2 s.)
///
/// Why: the joint-space retarget puts the human ankle angle on a robot whose stance sole is flat, so all
/// the human foot's roll over heel and toes at heel strike and push-off tilts the robot's whole body
/// instead; the robot also composes its hip rotations in another order (yaw, roll, pitch from the torso
/// down) than Gait2354 (flexion, adduction, rotation). Each leg is solved onto its sole's pose (the ankle
/// and two points on the sole) by the marker IK's leg solver; the knee target only picks which way the
/// knee bends. A pitch–roll ankle cannot tilt a sole about every axis, so the knee ends up to a couple of
/// millimetres from where the human chain puts it.

#include "gait/capture/marker_ik.hpp"
#include "gait/robot/robot.hpp"
#include "gait/motion/motion.hpp"

namespace gait::capture {

struct TaskSpaceOptions {
  /// The two sole target points lie this far ahead of and to the side of the sole centre.
  double sole_point_lever_m = 0.04;
};

/// Solves the robot's legs for the task-space targets of every frame of `stride`: one period of a
/// symmetric walk (period_s set) whose phase 0 is the right heel strike, with the columns `<c>_r` and
/// `<c>_l` of every motion::kLegCoordinates entry in radians (GaitCycle::sample()). The result's
/// `targets` are each leg's ankle, sole-front and sole-side points, `robot_segment_m` thigh and shank,
/// `period_s` the stride's; no foot yaw is taken out or pitch added. The robot's legs are solved as in
/// solve_marker_ik. Throws InputError naming the motion for a missing column.
MarkerIkResult solve_task_space(const robot::Robot& robot, const motion::Motion& stride, const TaskSpaceOptions& options = {});

}  // namespace gait::capture
