#pragma once
/// \file
/// Marker-based inverse kinematics onto the robot's legs: the paper's eq. (18),
///
///     q_ref(t_k) = argmin_q  Σ_i ‖ X_h,i(t_k) − f_i(q) ‖²     within the joint limits,
///
/// solved per frame and per leg by projected Levenberg–Marquardt, warm-started from the previous frame,
/// with two small regularising terms (MarkerIkOptions) for the directions three points per leg do not fix.
///
/// The human and the robot differ in size and proportions, so the markers are first scaled to the robot:
/// in a pelvis frame (origin midway between the hip centres, z up, y towards the left hip), each
/// leg's hip → knee → ankle → toe chain keeps the human segment directions and takes the robot's segment
/// lengths, starting from the robot's hip. The torso is held upright: pelvis tilt and list go into the hip
/// angles, which is what an upright-walking robot needs. The human foot vector (ankle → toe marker) points
/// outwards by some 20° (toe-out, and the toe marker sits off the foot axis); the robot's feet should point
/// forward, so each foot vector is turned about the vertical by its median yaw over the recording (the
/// single-point foot cannot tell yaw from roll, and an uncorrected toe-out drives the hip twist or ankle
/// roll onto a limit). In the same way each foot vector is pitched so that a foot flat on the ground
/// points down as steeply as the robot's (the human ankle sits higher over its toe marker than the
/// robot's over its toe point), and the thigh and shank are turned by the robot's own bend at q = 0 (its
/// knee axis lies behind its hip–ankle line), so that a straight human leg reads as a straight robot leg.
/// f_i(q) are the robot's knee, ankle and a toe point on its sole (forward kinematics of host/dynamics);
/// its hips do not move with the leg joints.

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "gait/capture/ik_result.hpp"
#include "gait/capture/marker_set.hpp"
#include "gait/robot/robot.hpp"
#include "gait/motion/motion.hpp"

namespace gait::capture {

/// The human points of one leg: joint centres and a forefoot marker.
struct LegPoints {
  std::string hip, knee, ankle, toe;
};

/// Which markers (or BVH joints) are the leg points of a recording; legs[0] right, legs[1] left.
struct IkMarkerMap {
  std::string name;
  std::array<LegPoints, 2> legs;

  std::vector<std::string> all_markers() const;
};

/// The maps known to the project: walking5.c3d's computed joint centres (RHJC/RKJC/RAJC with RMT2) and
/// the CMU BVH skeleton (RightHip/RightKnee/RightAnkle/RightToe). OpenSim's subject01 .trc has skin
/// markers only (no joint centres), so it has no map yet.
const std::vector<IkMarkerMap>& known_ik_maps();
/// The first known map whose markers all exist, or nullptr.
const IkMarkerMap* find_ik_map(const MarkerSet& markers);

/// The marker IK's options: the leg solver's, and how the human points are fitted to the robot.
struct MarkerIkOptions : LegSolverOptions {
  /// The robot's toe point: this far ahead of the sole centre, on the sole. The human toe point is a
  /// forefoot marker near the ground (MT2 head, the BVH toe joint), about two thirds of the foot ahead of
  /// the ankle; the Bioloid sole centre lies under its ankle, so 0.04 m puts the point on the front half
  /// of its foot.
  double robot_toe_ahead_of_sole_m = 0.04;
  /// Turn each human foot vector by its median yaw (see the file comment). Off only to test the solver
  /// on markers that already point the robot's way.
  bool remove_foot_yaw = true;
  /// Pitch each human foot vector so that, where the foot is flat on the ground, it points down as
  /// steeply as the robot's ankle-to-toe-point vector (see marker_ik.cpp). Off only to test the solver.
  bool match_flat_foot_pitch = true;
  /// Turn the human thigh and shank by the robot leg's bend at q = 0, so that straight maps to straight
  /// (see the file comment). Off only to test the solver on markers made by the robot's own kinematics.
  bool match_straight_leg = true;
};


/// Solves eq. (18) for every frame of `markers`, which must have every point of `map` visible in every
/// frame (fill gaps and cut to visible_frames() first). `up_lab` is the lab's up direction (any length),
/// e.g. the vertical axis of detect_gait_events()' WalkAxes. The robot's legs (robot::Robot::legs) are solved:
/// hip, knee and ankle at the origins of the hip roll's, knee's and ankle roll's links, the toe on the sole.
/// Throws InputError(markers.source, ...) for a missing or invisible point or a degenerate pelvis.
MarkerIkResult solve_marker_ik(const robot::Robot& robot, const MarkerSet& markers, const IkMarkerMap& map,
                               const Point3_m& up_lab, const MarkerIkOptions& options = {});

}  // namespace gait::capture
