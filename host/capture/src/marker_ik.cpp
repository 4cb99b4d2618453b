#include "gait/capture/marker_ik.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "gait/common/error.hpp"
#include "gait/dynamics/kinematics.hpp"
#include "leg_solver.hpp"

namespace gait::capture {
namespace {

using namespace detail;

constexpr std::array<const char*, kLegTargets> kTargetNames = {"knee", "ankle", "toe"};
// A foot counts as flat on the ground where its ankle and toe points are both within this of their lowest
// over the recording: skin and soft tissue move the markers by millimetres while the foot is still, the
// heel rises by centimetres before toe off.
constexpr double kFootFlatBand_m = 0.01;

// How far `v` points below the horizontal plane of `up` (unit), in radians.
double downward_pitch_rad(const Vector3& v, const Vector3& up) {
  const double vertical = v.dot(up);
  return std::atan2(-vertical, (v - vertical * up).norm());
}

Vector3 point_of(const MarkerSet& markers, const std::string& name, std::size_t k) {
  const Point3_m& p = markers.marker(name, "the marker IK")[k];
  if (!is_visible(p))
    throw InputError(markers.source, "marker '" + name + "' is not visible at t = " + std::to_string(markers.time_s[k]) +
                                         " s (fill the gaps and cut to the visible frames before the IK)");
  return Vector3(p[0], p[1], p[2]);
}

}  // namespace

std::vector<std::string> IkMarkerMap::all_markers() const {
  std::vector<std::string> names;
  for (const LegPoints& leg : legs) names.insert(names.end(), {leg.hip, leg.knee, leg.ankle, leg.toe});
  return names;
}

const std::vector<IkMarkerMap>& known_ik_maps() {
  static const std::vector<IkMarkerMap> maps = {
      {"walking5 joint centres", {{{"RHJC", "RKJC", "RAJC", "RMT2"}, {"LHJC", "LKJC", "LAJC", "LMT2"}}}},
      {"CMU BVH skeleton", {{{"RightHip", "RightKnee", "RightAnkle", "RightToe"}, {"LeftHip", "LeftKnee", "LeftAnkle", "LeftToe"}}}},
  };
  return maps;
}

const IkMarkerMap* find_ik_map(const MarkerSet& markers) { return first_complete(known_ik_maps(), markers); }

MarkerIkResult solve_marker_ik(const robot::Robot& robot, const MarkerSet& markers, const IkMarkerMap& map,
                               const Point3_m& up_lab, const MarkerIkOptions& options) {
  const dynamics::Model& multibody = robot.biped.model;
  std::array<RobotLeg, kSides> legs = robot_legs(robot);
  for (RobotLeg& leg : legs) leg.offset_m[2] = Vector3(options.robot_toe_ahead_of_sole_m, 0.0, 0.0);
  MarkerIkResult result;
  result.source = markers.source;
  result.time_s = markers.time_s;
  IkResultRecorder recorder(result, robot, kTargetNames);

  // Robot geometry at the neutral pose: hip points and segment lengths (the same for both legs).
  Eigen::VectorXd q_full = dynamics::neutralConfiguration(multibody);
  dynamics::Data data(multibody);
  dynamics::forwardKinematics(multibody, data, q_full);
  std::array<Vector3, kSides> robot_hip;
  std::array<double, kLegTargets> segment_m{};
  std::array<double, kSides> robot_foot_pitch_rad{};
  // Thigh and shank: the rotation about the pelvis' lateral axis from straight down to the robot's segment
  // in its zero pose. The Bioloid's knee axis lies 14.5 mm behind its hip–ankle line, so its straight leg
  // (q = 0) has the thigh 11 degrees back and the shank 11 degrees forward; a human straight leg has both
  // straight down. Turning the human segments by these angles maps a straight leg onto a straight leg;
  // without it a straight human leg reads as a robot knee bent by 22 degrees. Walking keeps the hip's
  // abduction and rotation small, so the pelvis' lateral axis stands in for each segment's flexion axis.
  std::array<Eigen::Matrix3d, kLegTargets - 1> segment_tilt{};
  for (std::size_t s = 0; s < kSides; ++s) {
    robot_hip[s] = dynamics::framePlacement(multibody, data, legs[s].hip_frame).translation;
    {
      const Vector3 ankle = dynamics::framePlacement(multibody, data, legs[s].ankle_frame).translation;
      const Vector3 toe = dynamics::framePlacement(multibody, data, legs[s].sole_frame).act(legs[s].offset_m[2]);
      robot_foot_pitch_rad[s] = downward_pitch_rad(toe - ankle, Vector3::UnitZ());
    }
    Vector3 previous = robot_hip[s];
    for (int t = 0; t < kLegTargets; ++t) {
      const auto placement = dynamics::framePlacement(multibody, data, legs[s].frame[static_cast<std::size_t>(t)]);
      const Vector3 point = placement.act(legs[s].offset_m[static_cast<std::size_t>(t)]);
      segment_m[static_cast<std::size_t>(t)] = (point - previous).norm();
      if (t < kLegTargets - 1) {
        const Vector3 segment = point - previous;
        segment_tilt[static_cast<std::size_t>(t)] =
            Eigen::AngleAxisd(std::atan2(-segment.x(), -segment.z()), Vector3::UnitY()).toRotationMatrix();
      }
      previous = point;
    }
  }
  result.robot_segment_m = segment_m;

  Vector3 up(up_lab[0], up_lab[1], up_lab[2]);
  if (!(up.norm() > 0.0) || !up.allFinite()) throw std::invalid_argument("solve_marker_ik: up_lab is not a direction");
  up.normalize();

  // The human pelvis frame of frame k: origin between the hip centres, z up, y to the left hip, x forward.
  const auto pelvis_from_lab = [&](std::size_t k) {
    const Vector3 hip_right = point_of(markers, map.legs[0].hip, k), hip_left = point_of(markers, map.legs[1].hip, k);
    Vector3 left = hip_left - hip_right;
    left -= left.dot(up) * up;
    if (!(left.norm() > 0.0)) throw InputError(markers.source, "the hip centres coincide at t = " + std::to_string(markers.time_s[k]) + " s");
    left.normalize();
    Eigen::Matrix3d lab_from_pelvis;
    lab_from_pelvis.col(0) = left.cross(up);
    lab_from_pelvis.col(1) = left;
    lab_from_pelvis.col(2) = up;
    return Eigen::Matrix3d(lab_from_pelvis.transpose());
  };
  // The median yaw of each foot vector in the pelvis frame: the toe-out that is taken out.
  std::array<Eigen::Matrix3d, kSides> foot_turn;
  for (std::size_t s = 0; s < kSides; ++s) {
    std::vector<double> yaw_rad;
    for (std::size_t k = 0; k < markers.frame_count(); ++k) {
      const Vector3 foot = pelvis_from_lab(k) * (point_of(markers, map.legs[s].toe, k) - point_of(markers, map.legs[s].ankle, k));
      yaw_rad.push_back(std::atan2(foot.y(), foot.x()));
    }
    double median_rad = 0.0;
    if (options.remove_foot_yaw && !yaw_rad.empty()) {
      std::nth_element(yaw_rad.begin(), yaw_rad.begin() + static_cast<std::ptrdiff_t>(yaw_rad.size() / 2), yaw_rad.end());
      median_rad = yaw_rad[yaw_rad.size() / 2];
    }
    result.foot_yaw_removed_rad[s] = median_rad;
    foot_turn[s] = Eigen::AngleAxisd(-median_rad, Vector3::UnitZ()).toRotationMatrix();
    // Foot pitch: while the foot is flat on the ground the human ankle-to-toe vector points down by the
    // foot's own shape (ankle height over marker height), and so does the robot's, by a different angle
    // (0.04 m ahead of the ankle on a sole 33 mm below it). The difference is added to every frame's foot
    // vector, so that a flat human foot reads as a flat robot foot rather than as an ankle bent by it.
    // The foot is flat where ankle and toe point are both within kFootFlatBand_m of their lowest.
    double ankle_low_m = std::numeric_limits<double>::infinity(), toe_low_m = ankle_low_m;
    for (std::size_t k = 0; k < markers.frame_count(); ++k) {
      ankle_low_m = std::min(ankle_low_m, point_of(markers, map.legs[s].ankle, k).dot(up));
      toe_low_m = std::min(toe_low_m, point_of(markers, map.legs[s].toe, k).dot(up));
    }
    std::vector<double> flat_pitch_rad;
    for (std::size_t k = 0; k < markers.frame_count(); ++k) {
      const Vector3 ankle = point_of(markers, map.legs[s].ankle, k), toe = point_of(markers, map.legs[s].toe, k);
      if (ankle.dot(up) < ankle_low_m + kFootFlatBand_m && toe.dot(up) < toe_low_m + kFootFlatBand_m)
        flat_pitch_rad.push_back(downward_pitch_rad(toe - ankle, up));
    }
    result.foot_pitch_added_rad[s] = 0.0;
    if (options.match_flat_foot_pitch && !flat_pitch_rad.empty()) {
      std::nth_element(flat_pitch_rad.begin(), flat_pitch_rad.begin() + static_cast<std::ptrdiff_t>(flat_pitch_rad.size() / 2),
                       flat_pitch_rad.end());
      result.foot_pitch_added_rad[s] = robot_foot_pitch_rad[s] - flat_pitch_rad[flat_pitch_rad.size() / 2];
    }
  }

  std::array<LegSolver, kSides> solvers{LegSolver(multibody, legs[0], options), LegSolver(multibody, legs[1], options)};
  std::array<LegVector, kSides> q_warm{LegVector::Zero(), LegVector::Zero()};
  for (std::size_t k = 0; k < markers.frame_count(); ++k) {
    const Eigen::Matrix3d pelvis = pelvis_from_lab(k);
    for (std::size_t s = 0; s < kSides; ++s) {
      const LegPoints& human = map.legs[s];
      const std::array<Vector3, kLegTargets + 1> chain = {point_of(markers, human.hip, k), point_of(markers, human.knee, k),
                                                       point_of(markers, human.ankle, k), point_of(markers, human.toe, k)};
      // Scaling: human segment directions, robot segment lengths, from the robot's hip.
      std::array<Vector3, kLegTargets> targets;
      Vector3 previous = robot_hip[s];
      for (int t = 0; t < kLegTargets; ++t) {
        Vector3 direction = pelvis * (chain[static_cast<std::size_t>(t + 1)] - chain[static_cast<std::size_t>(t)]);
        if (t < kLegTargets - 1 && options.match_straight_leg) direction = segment_tilt[static_cast<std::size_t>(t)] * direction;
        if (t == kLegTargets - 1) {
          direction = foot_turn[s] * direction;
          // Pitched down about the foot's own horizontal lateral axis (up × foot), in the pelvis frame.
          const Vector3 lateral = Vector3::UnitZ().cross(direction);
          if (lateral.norm() > 0.0)
            direction = Eigen::AngleAxisd(result.foot_pitch_added_rad[s], lateral.normalized()) * direction;
        }
        if (!(direction.norm() > 0.0))
          throw InputError(markers.source, std::string(kSideNames[s]) + " " + kTargetNames[static_cast<std::size_t>(t)] + " coincides with the point above it");
        previous += direction.normalized() * segment_m[static_cast<std::size_t>(t)];
        targets[static_cast<std::size_t>(t)] = previous;
      }
      q_warm[s] = solvers[s].solve(q_warm[s], q_full, targets, result.total_iterations);
      recorder.add_leg(s, k, legs[s], q_warm[s], solvers[s].last_residual());
    }
  }
  recorder.finish();
  return result;
}

}  // namespace gait::capture
