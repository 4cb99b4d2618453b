#pragma once
/// \file
/// What a leg IK solve gives, frame by frame, and how the leg solver behind it stops and regularises: the
/// types the marker IK (marker_ik.hpp, eq. 18) and the task-space reference (task_space.hpp) share with
/// their common solver.

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "gait/motion/motion.hpp"

namespace gait::capture {

/// The leg solver's stopping rule and regularising weights.
struct LegSolverOptions {
  std::size_t max_iterations = 100;
  /// Stop when a step moves every joint less than this.
  double step_tolerance_rad = 1e-9;
  /// Weight (m²/rad²) of ‖q − q_previous‖² added to eq. (18). Tiny: it only decides the directions the
  /// three points do not fix (and keeps LM well posed at a straight knee), so the solution does not wander.
  double warm_start_weight_m2_per_rad2 = 1e-8;
  /// Weight (m²/rad²) of q² for the hip twist and the ankle roll, pulling them towards the robot's neutral
  /// pose. With a nearly straight knee the plane of hip, knee and ankle (which sets the twist) is ill
  /// defined, and a twist can be undone by an ankle roll at almost no cost in eq. (18), so unweighted they
  /// swing between their limits from frame to frame. 1e-4 trades 0.5 rad of twist against 5 mm of
  /// residual. On walking5.c3d it raises the rms residual from 0.4 mm (1e-5) to 1.1 mm and cuts the largest
  /// twist/roll change between 4 ms frames from 0.11 to 0.05 rad: a millimetre on the robot's 0.18 m leg
  /// is invisible, a shaking hip is not.
  double twist_roll_weight_m2_per_rad2 = 1e-4;
};

/// The residual of one target point over the frames.
struct TargetResidual {
  std::string name;       ///< e.g. "right knee"
  double rms_m = 0.0;     ///< root mean square of the distance, robot scale
  double max_m = 0.0;
  std::size_t max_frame = 0;
};

struct MarkerIkResult {
  std::string source;
  std::vector<std::string> joint_names;   ///< the 12 leg joints of the URDF, right leg first
  std::vector<double> time_s;
  std::vector<std::vector<double>> q_rad; ///< q_rad[frame][joint]
  std::vector<double> rms_residual_m;     ///< per frame, over the six target points
  std::vector<TargetResidual> targets;    ///< per target point, over the frames
  std::vector<std::size_t> frames_at_limit;  ///< per joint: frames whose solution sits on a joint limit
  std::array<double, 3> robot_segment_m{};   ///< thigh, shank, ankle-to-toe-point lengths used for scaling
  std::array<double, 2> foot_yaw_removed_rad{};  ///< median outward yaw of the human foot vectors, right, left
  std::array<double, 2> foot_pitch_added_rad{};  ///< downward pitch added to the human foot vectors, right, left
  std::size_t total_iterations = 0;
  /// > 0 when the frames are one period of a cycle (solve_task_space); 0 for a recording.
  double period_s = 0.0;

  /// The joint trajectories as a Motion (columns named after the URDF joints, radians; period_s kept).
  motion::Motion to_motion() const;
};

}  // namespace gait::capture
