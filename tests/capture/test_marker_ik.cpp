// Marker-based IK onto the Bioloid legs, eq. (18) (host/capture/src/marker_ik.cpp): a round trip through
// the robot's own forward kinematics, the joint limits, and the real joint-centre recordings (walking5.c3d,
// the CMU BVH clip) with their residuals.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "capture_test_support.hpp"
#include "gait/capture/bvh_reader.hpp"
#include "gait/capture/c3d_reader.hpp"
#include "gait/capture/gait_events.hpp"
#include "gait/capture/marker_ik.hpp"
#include "gait/dynamics/kinematics.hpp"

namespace gait::capture {
namespace {

using test::expect_input_error;
using test::reference_file;

const robot::Robot& robot() {
  static const robot::Robot loaded = robot::load_robot(GAIT_BIOLOID_URDF, GAIT_BIOLOID_SERVO_MAP);
  return loaded;
}

const IkMarkerMap& bvh_map() { return known_ik_maps().at(1); }
constexpr Point3_m kUpZ = {0.0, 0.0, 1.0};
constexpr std::size_t kJointsPerLeg = 6;

// The robot's own hip, knee, ankle and toe points at leg angles q (same for both legs, mirrored twist and
// roll) as a one-frame MarkerSet named like the CMU skeleton: markers the robot can reach exactly.
MarkerSet robot_markers(const std::vector<std::array<double, kJointsPerLeg>>& frames_q, double toe_ahead_m) {
  const dynamics::Model& model = robot().biped.model;
  dynamics::Data data(model);
  MarkerSet markers;
  markers.source = "robot-fk";
  markers.rate_hz = 100.0;
  const IkMarkerMap& map = bvh_map();
  markers.marker_names = map.all_markers();
  markers.positions_m.assign(markers.marker_names.size(), {});
  const std::array<std::array<const char*, kJointsPerLeg>, 2> joints = {{
      {"r_hip_twist_joint", "r_hip_lateral_joint", "r_hip_swing_joint", "r_knee_joint", "r_ankle_swing_joint", "r_ankle_lateral_joint"},
      {"l_hip_twist_joint", "l_hip_lateral_joint", "l_hip_swing_joint", "l_knee_joint", "l_ankle_swing_joint", "l_ankle_lateral_joint"}}};
  const std::array<std::array<const char*, 3>, 2> links = {{{"r_hip_lateral_link", "r_lower_leg_link", "r_ankle_lateral_link"},
                                                            {"l_hip_lateral_link", "l_lower_leg_link", "l_ankle_lateral_link"}}};
  const std::array<const char*, 2> soles = {"r_sole_link", "l_sole_link"};
  for (std::size_t k = 0; k < frames_q.size(); ++k) {
    markers.time_s.push_back(static_cast<double>(k) / markers.rate_hz);
    Eigen::VectorXd q = dynamics::neutralConfiguration(model);
    for (std::size_t s = 0; s < 2; ++s)
      for (std::size_t j = 0; j < kJointsPerLeg; ++j) q[model.bodies[static_cast<std::size_t>(model.body_index(joints[s][j]))].idx_q] = frames_q[k][j];
    dynamics::forwardKinematics(model, data, q);
    for (std::size_t s = 0; s < 2; ++s) {
      for (std::size_t p = 0; p < 3; ++p) {
        const Eigen::Vector3d x = dynamics::framePlacement(model, data, model.frame_index(links[s][p])).translation;
        markers.positions_m[s * 4 + p].push_back({x.x(), x.y(), x.z()});
      }
      const Eigen::Vector3d toe = dynamics::framePlacement(model, data, model.frame_index(soles[s])).act(Eigen::Vector3d(toe_ahead_m, 0, 0));
      markers.positions_m[s * 4 + 3].push_back({toe.x(), toe.y(), toe.z()});
    }
  }
  return markers;
}

// eq. (18) alone: no pull on twist and roll, no foot-yaw correction (the markers already point the
// robot's way). The warm-start term is left on; it biases the optimum by about w·Δq/|J|², 1e-7 m.
MarkerIkOptions pure_eq18() {
  MarkerIkOptions options;
  options.remove_foot_yaw = false;
  options.match_flat_foot_pitch = false;
  options.match_straight_leg = false;
  options.twist_roll_weight_m2_per_rad2 = 0.0;
  return options;
}
constexpr double kRoundTripResidual_m = 1e-6;

// Markers made by the robot's own forward kinematics are matched exactly, and the angles that made them
// come back: eq. (18) has a zero-residual minimum there and the solver finds it, frame after frame.
TEST(MarkerIk, RoundTripThroughRobotKinematics) {
  const MarkerIkOptions options = pure_eq18();
  const std::vector<std::array<double, kJointsPerLeg>> frames_q = {
      {0.10, 0.05, -0.40, 0.80, -0.30, 0.05}, {0.12, 0.04, -0.45, 0.90, -0.35, 0.06}, {0.05, -0.10, -0.90, 1.40, -0.50, -0.10}};
  const MarkerSet markers = robot_markers(frames_q, options.robot_toe_ahead_of_sole_m);
  const MarkerIkResult result = solve_marker_ik(robot(), markers, bvh_map(), kUpZ, options);
  ASSERT_EQ(result.q_rad.size(), frames_q.size());
  ASSERT_EQ(result.joint_names.size(), 2 * kJointsPerLeg);
  for (std::size_t k = 0; k < frames_q.size(); ++k) {
    EXPECT_LT(result.rms_residual_m[k], kRoundTripResidual_m) << "frame " << k;
    for (std::size_t s = 0; s < 2; ++s)
      for (std::size_t j = 0; j < kJointsPerLeg; ++j)
        EXPECT_NEAR(result.q_rad[k][s * kJointsPerLeg + j], frames_q[k][j], 1e-4) << "frame " << k << " " << result.joint_names[s * kJointsPerLeg + j];
  }
}

// Markers scaled by a constant keep their directions, so the scaling to robot lengths undoes the size
// difference: a twice-as-large "human" gives the same angles.
TEST(MarkerIk, ScalingToRobotSegmentsRemovesSize) {
  const MarkerIkOptions options = pure_eq18();
  MarkerSet markers = robot_markers({{0.10, 0.05, -0.40, 0.80, -0.30, 0.05}}, options.robot_toe_ahead_of_sole_m);
  const MarkerIkResult small = solve_marker_ik(robot(), markers, bvh_map(), kUpZ, options);
  for (auto& trajectory : markers.positions_m)
    for (Point3_m& p : trajectory)
      for (double& c : p) c *= 2.0;
  const MarkerIkResult large = solve_marker_ik(robot(), markers, bvh_map(), kUpZ, options);
  for (std::size_t j = 0; j < small.joint_names.size(); ++j) EXPECT_NEAR(large.q_rad[0][j], small.q_rad[0][j], 1e-5);
  EXPECT_LT(large.rms_residual_m[0], kRoundTripResidual_m);
}

// A pose beyond a joint limit (knee bent forwards, q_knee < 0) is held on the limit, counted, and shows
// as a residual instead of a violated limit.
TEST(MarkerIk, JointLimitsHoldAndShowAsResidual) {
  const MarkerIkOptions options = pure_eq18();
  const MarkerSet markers = robot_markers({{0.0, 0.0, -0.3, -0.4, 0.0, 0.0}}, options.robot_toe_ahead_of_sole_m);
  const MarkerIkResult result = solve_marker_ik(robot(), markers, bvh_map(), kUpZ, options);
  const std::size_t knee = 3;
  EXPECT_GE(result.q_rad[0][knee], 0.0);
  EXPECT_NEAR(result.q_rad[0][knee], 0.0, 1e-9);
  EXPECT_EQ(result.frames_at_limit[knee], 1u);
  EXPECT_GT(result.rms_residual_m[0], 1e-3);
}

void expect_within_limits(const MarkerIkResult& result) {
  for (std::size_t j = 0; j < result.joint_names.size(); ++j) {
    const dynamics::Model& model = robot().biped.model;
    const auto& body = model.bodies[static_cast<std::size_t>(model.body_index(result.joint_names[j]))];
    for (const std::vector<double>& q : result.q_rad) {
      ASSERT_GE(q[j], body.lower_rad) << result.joint_names[j];
      ASSERT_LE(q[j], body.upper_rad) << result.joint_names[j];
    }
  }
}

double range_of(const MarkerIkResult& result, std::size_t joint) {
  double low = std::numeric_limits<double>::infinity(), high = -low;
  for (const std::vector<double>& q : result.q_rad) {
    low = std::min(low, q[joint]);
    high = std::max(high, q[joint]);
  }
  return high - low;
}

// walking5's computed joint centres, over the frames where they are all seen: small residuals (the robot
// leg has the human leg's degrees of freedom), a walking knee range, and warm-started frames that follow
// each other smoothly.
TEST(MarkerIk, Walking5JointCentres) {
  const MarkerSet all = read_c3d(reference_file("c3d/walking5.c3d")).markers;
  const IkMarkerMap* map = find_ik_map(all);
  ASSERT_NE(map, nullptr);
  EXPECT_EQ(map->name, "walking5 joint centres");
  const FrameSpan span = visible_frames(all, map->all_markers());
  const MarkerSet markers = all.slice(span.first_frame, span.frame_count);
  const GaitEvents events = detect_gait_events(markers, detect_gait_layout(markers));
  Point3_m up{0.0, 0.0, 0.0};
  up[events.axes.vertical_axis] = events.axes.vertical_sign;
  const MarkerIkResult result = solve_marker_ik(robot(), markers, *map, up);
  ASSERT_EQ(result.q_rad.size(), markers.frame_count());
  expect_within_limits(result);
  for (const TargetResidual& target : result.targets) {
    EXPECT_LT(target.rms_m, 0.005) << target.name;  // 5 mm on a 0.18 m leg
    std::printf("walking5 %-12s rms %.2f mm, max %.2f mm\n", target.name.c_str(), 1e3 * target.rms_m, 1e3 * target.max_m);
  }
  const std::size_t right_knee = 3, right_twist = 0, left_twist = 6;
  EXPECT_GT(range_of(result, right_knee), 0.8);  // human walking flexes the knee by about 60 degrees
  EXPECT_LT(range_of(result, right_knee), 1.5);
  // The feet toe out (right foot vector turned to the right, left to the left) and that is taken out, so
  // the hips twist by little and never reach their ±0.5 rad limits.
  EXPECT_LT(result.foot_yaw_removed_rad[0], -0.2);
  EXPECT_GT(result.foot_yaw_removed_rad[1], 0.2);
  EXPECT_EQ(result.frames_at_limit[right_twist], 0u);
  EXPECT_EQ(result.frames_at_limit[left_twist], 0u);
  std::printf("walking5 foot yaw removed %.3f %.3f rad; twist ranges %.3f %.3f rad\n", result.foot_yaw_removed_rad[0],
              result.foot_yaw_removed_rad[1], range_of(result, right_twist), range_of(result, left_twist));
  // Warm-started frames follow each other smoothly, except where the data jumps: LKJC moves 31 mm in one
  // frame at 2.116 s (frame index 529, a glitch of the computed knee centre), and there the knee
  // follows. Elsewhere no joint moves more than 0.1 rad in 4 ms.
  constexpr double kMaxStepPerFrame_rad = 0.1;
  const std::size_t glitch = 529 - span.first_frame;
  double largest_step_rad = 0.0;
  std::size_t largest_at = 0;
  for (std::size_t k = 1; k < result.q_rad.size(); ++k)
    for (std::size_t j = 0; j < result.joint_names.size(); ++j) {
      const double step_rad = std::abs(result.q_rad[k][j] - result.q_rad[k - 1][j]);
      if (step_rad > largest_step_rad) {
        largest_step_rad = step_rad;
        largest_at = k;
      }
      if (k != glitch) {
        EXPECT_LT(step_rad, kMaxStepPerFrame_rad) << result.joint_names[j] << " frame " << k;
      }
    }
  EXPECT_EQ(largest_at, glitch);
  std::printf("walking5 largest joint step %.3f rad at frame %zu (the LKJC glitch)\n", largest_step_rad, largest_at);
  const motion::Motion motion = result.to_motion();
  EXPECT_EQ(motion.column_names.size(), 12u);
  EXPECT_EQ(motion.frame_count(), markers.frame_count());
}

// The BVH skeleton's joint positions take the same path (marker map of the CMU skeleton, y up).
TEST(MarkerIk, BvhSkeleton) {
  const MarkerSet markers = bvh_joint_positions(read_bvh(reference_file("bvh/scaled_131_01.bvh")), 1.0);
  const IkMarkerMap* map = find_ik_map(markers);
  ASSERT_NE(map, nullptr);
  const MarkerIkResult result = solve_marker_ik(robot(), markers, *map, {0.0, 1.0, 0.0});
  expect_within_limits(result);
  for (const TargetResidual& target : result.targets) {
    EXPECT_LT(target.rms_m, 0.01) << target.name;
    std::printf("bvh      %-12s rms %.2f mm, max %.2f mm\n", target.name.c_str(), 1e3 * target.rms_m, 1e3 * target.max_m);
  }
}

// A point the IK needs but the capture did not see is refused with its name and time.
TEST(MarkerIk, InvisibleMarkerIsRejected) {
  MarkerSet markers = robot_markers({{0.1, 0.0, -0.4, 0.8, -0.3, 0.0}}, 0.04);
  markers.positions_m[1][0] = {NAN, NAN, NAN};
  expect_input_error([&] { solve_marker_ik(robot(), markers, bvh_map(), kUpZ); }, "robot-fk", "marker 'RightKnee' is not visible at t = 0");
}

}  // namespace
}  // namespace gait::capture
