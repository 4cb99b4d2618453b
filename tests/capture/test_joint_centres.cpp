// Joint centres from skin-marker clusters (host/capture/src/joint_centres.cpp) and the whole capture path
// (host/capture/src/capture_walk.cpp): a synthetic leg whose centres are known, then the OpenSim
// subject01 markers, whose joint angles OpenSim's own IK gives in subject01_walk1_ik.mot, the second
// route the marker path is checked against.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "capture_test_support.hpp"
#include "gait/capture/bvh_reader.hpp"
#include "gait/capture/c3d_reader.hpp"
#include "gait/capture/capture_walk.hpp"
#include "gait/capture/joint_centres.hpp"
#include "gait/capture/trc_reader.hpp"
#include "gait/motion/gait_cycle.hpp"
#include "gait/motion/mot_reader.hpp"
#include "gait/retarget/retarget.hpp"
#include "gait/robot/robot.hpp"

namespace gait::capture {
namespace {

using Eigen::Vector3d;
using test::expect_input_error;
using test::reference_file;

constexpr double kPi = 3.14159265358979323846;

const robot::Robot& robot() {
  static const robot::Robot loaded = robot::load_robot(GAIT_BIOLOID_URDF, GAIT_BIOLOID_SERVO_MAP);
  return loaded;
}

Eigen::Matrix3d pitch(double angle_rad) { return Eigen::AngleAxisd(angle_rad, Vector3d::UnitY()).toRotationMatrix(); }

// A walking-like Gait2354 marker set on a leg of hinges about the lab's y axis (x forward, y left, z up):
// hip centre by the regression's own rule, knee and ankle straight below it at rest, the foot's midline
// and metatarsal markers symmetric about the ankle's sagittal plane. `knee_m`, `ankle_m` receive the true centres (right leg).
struct SyntheticLeg {
  MarkerSet markers;
  std::vector<Vector3d> knee_m, ankle_m;
};

SyntheticLeg synthetic_walk(double noise_m) {
  constexpr std::size_t kFrames = 120;
  constexpr double kRateHz = 60.0, kStrideS = 1.2, kSegmentM = 0.40;
  std::mt19937 random(7);
  std::normal_distribution<double> noise(0.0, noise_m);
  SyntheticLeg leg;
  MarkerSet& m = leg.markers;
  m.source = "synthetic.trc";
  m.rate_hz = kRateHz;
  const JointCentreModel& model = known_joint_centre_models().front();
  m.marker_names = model.all_markers();
  m.positions_m.assign(m.marker_names.size(), std::vector<Point3_m>(kFrames));
  auto put = [&](const std::string& name, std::size_t k, const Vector3d& p) {
    const std::size_t i = *m.find_marker(name);
    m.positions_m[i][k] = {p.x() + noise(random), p.y() + noise(random), p.z() + noise(random)};
  };
  for (std::size_t k = 0; k < kFrames; ++k) {
    const double t = static_cast<double>(k) / kRateHz;
    m.time_s.push_back(t);
    const Vector3d pelvis(0.3 * t, 0.0, 1.0);  // walking forward at 0.3 m/s
    put("R.ASIS", k, pelvis + Vector3d(0.0, -0.125, 0.0));
    put("L.ASIS", k, pelvis + Vector3d(0.0, 0.125, 0.0));
    put("V.Sacral", k, pelvis + Vector3d(-0.15, 0.0, 0.0));
    for (std::size_t s = 0; s < 2; ++s) {
      const double side = s == 0 ? -1.0 : 1.0;  // y of the right leg is negative
      const std::string p = s == 0 ? "R." : "L.";
      const double phase = 2.0 * kPi * t / kStrideS + (s == 0 ? 0.0 : kPi);
      const double hip = 0.35 * std::sin(phase), knee = 0.45 * (1.0 - std::cos(phase)), ankle = 0.25 * std::sin(phase + 1.0);
      // Where Harrington's regression puts it for this pelvis (see HipFollowsHarringtonRegression).
      const Vector3d hip_m = pelvis + Vector3d(-0.0459, side * 0.0898, -0.0859);
      const Eigen::Matrix3d thigh = pitch(-hip), shank = pitch(-hip + knee), foot = pitch(-hip + knee - ankle);
      const Vector3d knee_m = hip_m + thigh * Vector3d(0.0, 0.0, -kSegmentM);
      const Vector3d ankle_m = knee_m + shank * Vector3d(0.0, 0.0, -kSegmentM);
      if (s == 0) {
        leg.knee_m.push_back(knee_m);
        leg.ankle_m.push_back(ankle_m);
      }
      put(p + "Thigh.Upper", k, hip_m + thigh * Vector3d(0.05, side * 0.06, -0.15));
      put(p + "Thigh.Front", k, hip_m + thigh * Vector3d(0.07, side * 0.02, -0.25));
      put(p + "Thigh.Rear", k, hip_m + thigh * Vector3d(-0.05, side * 0.05, -0.20));
      put(p + "Shank.Upper", k, knee_m + shank * Vector3d(0.05, side * 0.05, -0.10));
      put(p + "Shank.Front", k, knee_m + shank * Vector3d(0.06, 0.0, -0.20));
      put(p + "Shank.Rear", k, knee_m + shank * Vector3d(-0.04, side * 0.05, -0.18));
      put(p + "Heel", k, ankle_m + foot * Vector3d(-0.05, 0.0, -0.06));
      put(p + "Midfoot.Sup", k, ankle_m + foot * Vector3d(0.07, 0.0, -0.01));
      put(p + "Toe.Tip", k, ankle_m + foot * Vector3d(0.17, 0.0, -0.05));
      put(p + "Midfoot.Lat", k, ankle_m + foot * Vector3d(0.08, side * 0.04, -0.05));
      put(p + "Toe.Med", k, ankle_m + foot * Vector3d(0.14, -side * 0.035, -0.06));
      put(p + "Toe.Lat", k, ankle_m + foot * Vector3d(0.14, side * 0.035, -0.06));
    }
  }
  return leg;
}

Vector3d point(const MarkerSet& markers, const std::string& name, std::size_t frame) {
  const Point3_m& p = markers.marker(name, "the test")[frame];
  return Vector3d(p[0], p[1], p[2]);
}

// Protects the knee and ankle estimates: on exact hinge motion both centres come back exactly (SCoRE's
// least squares, the hinge's free direction fixed by the mechanical-axis and midline-plane rules).
TEST(JointCentres, SyntheticHingesAreRecovered) {
  SyntheticLeg leg = synthetic_walk(0.0);
  const JointCentreFit fit = add_joint_centres(leg.markers, known_joint_centre_models().front());
  EXPECT_LT(fit.knee_rms_m[0], 1e-9);
  EXPECT_LT(fit.ankle_rms_m[0], 1e-9);
  for (std::size_t k = 0; k < leg.knee_m.size(); ++k) {
    EXPECT_LT((point(leg.markers, "R.KJC", k) - leg.knee_m[k]).norm(), 1e-6) << "frame " << k;
    EXPECT_LT((point(leg.markers, "R.AJC", k) - leg.ankle_m[k]).norm(), 1e-6) << "frame " << k;
  }
}

// Protects the estimates' robustness: millimetre marker noise (skin and camera) moves the centres by
// millimetres, not centimetres.
TEST(JointCentres, NoisyMarkersGiveCentresWithinMillimetres) {
  SyntheticLeg leg = synthetic_walk(0.001);
  add_joint_centres(leg.markers, known_joint_centre_models().front());
  double knee_sq = 0.0, ankle_sq = 0.0;
  for (std::size_t k = 0; k < leg.knee_m.size(); ++k) {
    knee_sq += (point(leg.markers, "R.KJC", k) - leg.knee_m[k]).squaredNorm();
    ankle_sq += (point(leg.markers, "R.AJC", k) - leg.ankle_m[k]).squaredNorm();
  }
  EXPECT_LT(std::sqrt(knee_sq / static_cast<double>(leg.knee_m.size())), 0.005);
  EXPECT_LT(std::sqrt(ankle_sq / static_cast<double>(leg.ankle_m.size())), 0.005);
}

// Protects the hip regression: Harrington et al. 2007 in the pelvis frame, worked by hand for a pelvis
// 250 mm wide and 150 mm deep: 45.9 mm posterior, 85.9 mm inferior, 89.8 mm lateral of mid-ASIS.
TEST(JointCentres, HipFollowsHarringtonRegression) {
  SyntheticLeg leg = synthetic_walk(0.0);
  add_joint_centres(leg.markers, known_joint_centre_models().front());
  const Vector3d mid_asis = 0.5 * (point(leg.markers, "R.ASIS", 0) + point(leg.markers, "L.ASIS", 0));
  const Vector3d right = point(leg.markers, "R.HJC", 0) - mid_asis, left = point(leg.markers, "L.HJC", 0) - mid_asis;
  EXPECT_NEAR(right.x(), -0.0459, 1e-9);
  EXPECT_NEAR(right.z(), -0.0859, 1e-9);
  EXPECT_NEAR(right.y(), -0.0898, 1e-9);
  EXPECT_NEAR(left.y(), 0.0898, 1e-9);
}

// Protects the rejection of a joint the motion cannot reveal: a leg that never bends.
TEST(JointCentres, StillKneeIsRejected) {
  SyntheticLeg leg = synthetic_walk(0.0);
  MarkerSet still = leg.markers.slice(0, 1);
  for (int copy = 1; copy < 30; ++copy) {
    still.time_s.push_back(still.time_s.back() + 1.0 / still.rate_hz);
    for (auto& trajectory : still.positions_m) trajectory.push_back(trajectory.front());
  }
  expect_input_error([&] { add_joint_centres(still, known_joint_centre_models().front()); }, "synthetic.trc", "hardly moves");
}

// OpenSim's IK angle of `column` (degrees in the file, radians here) at time t, linearly interpolated.
double mot_value(const motion::Motion& mot, const std::string& column, double t_s) {
  const std::vector<double>& values = mot.column(column, "the test");
  std::size_t i = 1;
  while (i + 1 < mot.time_s.size() && mot.time_s[i] < t_s) ++i;
  const double w = (t_s - mot.time_s[i - 1]) / (mot.time_s[i] - mot.time_s[i - 1]);
  return values[i - 1] + w * (values[i] - values[i - 1]);
}

// Protects the marker path on the paper's data, checked against OpenSim's own IK of the same trial:
// subject01's skin markers through the estimated joint centres, eq. (18) on the robot, and back to the
// human coordinates (retarget::human_leg_coordinates, the mapping `gaitc compile` uses) follow
// subject01_walk1_ik.mot. Each coordinate's shape agrees within 4 degrees rms once a constant offset is
// taken out, and the offset stays under 6 degrees: what remains comes from the two models (OpenSim's
// tilted pelvis and moving knee centre against the robot's upright torso and hinges, the regression's
// hip centre). Measured: offsets -4.6 .. 1.6 degrees, rms 1.2 .. 3.3 degrees. And the heel strikes give
// the stride the .mot's own fit finds (1.235 s, tests/motion).
TEST(CaptureWalk, Subject01MarkersAgreeWithOpenSimIk) {
  constexpr double kMaxShapeRmsDeg = 4.0, kMaxOffsetDeg = 6.0, kDegPerRad = 180.0 / kPi;
  const std::string trc = reference_file("opensim/subject01_walk1.trc");
  const CaptureWalk walk = solve_capture_walk(robot(), read_trc(trc));
  EXPECT_NE(walk.joint_centres.find("Gait2354"), std::string::npos) << walk.joint_centres;
  EXPECT_NEAR(walk.stride_s, 1.235, 0.05);
  const motion::Motion mot = motion::read_mot(reference_file("opensim/subject01_walk1_ik.mot"));
  const robot::Robot bioloid = robot::load_robot(GAIT_BIOLOID_URDF, GAIT_BIOLOID_SERVO_MAP);
  const motion::Motion ours = retarget::human_leg_coordinates(walk.ik.to_motion(), bioloid);
  for (const char* coordinate : {"hip_flexion", "hip_adduction", "knee_angle", "ankle_angle"}) {
    for (const motion::Side side : {motion::Side::kRight, motion::Side::kLeft}) {
      const std::string column = motion::side_column(coordinate, side);
      const std::vector<double>& q = ours.column(column, "the test");
      std::vector<double> difference_rad;
      for (std::size_t k = 0; k < ours.frame_count(); ++k)
        if (ours.time_s[k] >= mot.time_s.front() && ours.time_s[k] <= mot.time_s.back())
          difference_rad.push_back(q[k] - mot_value(mot, column, ours.time_s[k]));
      ASSERT_GT(difference_rad.size(), 50u);
      double offset_rad = 0.0, spread_rad2 = 0.0;
      for (double d : difference_rad) offset_rad += d / static_cast<double>(difference_rad.size());
      for (double d : difference_rad) spread_rad2 += (d - offset_rad) * (d - offset_rad) / static_cast<double>(difference_rad.size());
      const double offset_deg = offset_rad * kDegPerRad, shape_rms_deg = std::sqrt(spread_rad2) * kDegPerRad;
      RecordProperty(column + "_offset_deg", std::to_string(offset_deg));
      RecordProperty(column + "_shape_rms_deg", std::to_string(shape_rms_deg));
      EXPECT_LT(std::abs(offset_deg), kMaxOffsetDeg) << column;
      EXPECT_LT(shape_rms_deg, kMaxShapeRmsDeg) << column;
    }
  }
}

// Protects the capture path for every format: each of the real files yields a walk on the robot with a
// stride in the human range and a small IK residual.
TEST(CaptureWalk, EveryFormatGivesAWalk) {
  for (const auto& [file, unit_m] : {std::pair<std::string, double>{"opensim/subject01_walk1.trc", 1.0},
                                     {"c3d/walking5.c3d", 1.0},
                                     {"bvh/scaled_131_01.bvh", 1.0}}) {
    const std::string path = reference_file(file);
    const CaptureWalk walk = solve_capture_walk(robot(), read_capture_points(path, *capture_format_of(path), unit_m));
    EXPECT_GT(walk.stride_s, 0.8) << file;
    EXPECT_LT(walk.stride_s, 2.0) << file;
    for (const TargetResidual& target : walk.ik.targets) EXPECT_LT(target.rms_m, 0.01) << file << " " << target.name;
  }
}

// Protects the one-line error for a capture without a walk's points.
TEST(CaptureWalk, MarkersWithoutLegsAreRejected) {
  MarkerSet markers;
  markers.source = "arms.trc";
  markers.rate_hz = 60.0;
  markers.time_s = {0.0, 1.0 / 60.0};
  markers.marker_names = {"R.Wrist"};
  markers.positions_m = {{{0.0, 0.0, 1.0}, {0.0, 0.0, 1.0}}};
  expect_input_error([&] { solve_capture_walk(robot(), markers); }, "arms.trc", "no known foot and pelvis markers");
}

}  // namespace
}  // namespace gait::capture
