#pragma once
/// \file
/// GaitCycle: one stride of a left–right symmetric human walk, each leg coordinate a short Fourier series
/// of the stride phase. The right leg follows the series at time t, the left leg the same series at
/// t − T/2: in a symmetric walk the left leg does what the right leg did half a stride earlier. The
/// built-in walk and the stride extracted from a recording are both GaitCycles.

#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "gait/motion/motion.hpp"

namespace gait::motion {

enum class Side { kRight, kLeft };

/// OpenSim's side suffix of a coordinate: "_r" or "_l".
std::string_view side_suffix(Side side);
/// `coordinate` + side suffix, e.g. "knee_angle_r": the column name of an OpenSim IK file.
std::string side_column(std::string_view coordinate, Side side);

/// The leg coordinates of OpenSim's Gait2354 model that a walking cycle carries, without side suffix. The
/// retarget maps each onto one leg joint of the robot; mtp_angle (the toes) has no robot joint.
constexpr std::array<std::string_view, 6> kLegCoordinates = {"hip_flexion", "hip_adduction", "hip_rotation",
                                                             "knee_angle",  "ankle_angle",   "subtalar_angle"};
/// The axis about which a positive value of each kLegCoordinates entry turns the RIGHT leg, in the pelvis
/// frame of REP 103 (x forward, y left, z up), from the Gait2354 model's conventions; the left leg's axis
/// is the mirror image (−x, y, −z). The list runs down the leg in the order Gait2354 composes the
/// rotations: the hip's flexion, then adduction, then rotation, the knee, the ankle, the subtalar joint.
/// (Gait2354's ankle and subtalar axes are oblique; these are the anatomical axes they are named after.)
constexpr std::array<std::array<double, 3>, kLegCoordinates.size()> kLegCoordinateAxesRight = {{
    {0, -1, 0},  // hip_flexion > 0 swings the thigh forward: about the right-pointing axis, −y
    {1, 0, 0},   // hip_adduction > 0 swings the right thigh toward the midline (left): about +x
    {0, 0, 1},   // hip_rotation > 0 is internal rotation: the right toes turn left, about +z
    {0, -1, 0},  // knee_angle shares the flexion axis and is negative in flexion (range −120..+10 deg)
    {0, -1, 0},  // ankle_angle > 0 is dorsiflexion, toes up: about −y
    {1, 0, 0},   // subtalar_angle > 0 is inversion: the right sole turns toward the midline, about +x
}};
/// The axis of leg coordinate `index` (of kLegCoordinates) on `side`: the right leg's, or its mirror
/// image through the sagittal plane, which maps a rotation axis (a pseudovector) to (−x, y, −z).
constexpr std::array<double, 3> leg_coordinate_axis(std::size_t index, Side side) {
  const std::array<double, 3>& right = kLegCoordinateAxesRight[index];
  return side == Side::kRight ? right : std::array<double, 3>{-right[0], right[1], -right[2]};
}

/// q(φ) = mean + Σ_{k=1..H} (cos_k cos kφ + sin_k sin kφ), with the stride phase φ = 2π t / T.
struct FourierSeries {
  double mean_rad = 0.0;
  std::vector<double> cos_rad;  ///< cos_rad[k - 1]: coefficient of cos kφ
  std::vector<double> sin_rad;  ///< sin_rad[k - 1]: coefficient of sin kφ

  std::size_t harmonic_count() const { return cos_rad.size(); }
  double value_rad(double phase_rad) const;
};

/// How a coordinate of a cycle was obtained from its recording.
enum class CoordinateFit {
  kFitted,  ///< least-squares fit of both legs
  /// Constant on each side of the recording: the IK model had the coordinate locked, so its value is the
  /// subject's calibrated posture, not motion. The cycle holds it at 0, the robot's zero pose.
  kLocked,
};

std::string_view fit_name(CoordinateFit fit);

struct CycleCoordinate {
  std::string name;  ///< without side suffix, e.g. "knee_angle"
  CoordinateFit fit = CoordinateFit::kFitted;
  FourierSeries series;
  double rms_residual_rad = 0.0;  ///< of the fit against the recording, both legs
};

struct GaitCycle {
  std::string source;      ///< "builtin" or the recording's file name
  std::string provenance;  ///< one line: what recording, by whom
  double period_s = 0.0;   ///< the human stride, T
  /// Sampling rate of the recording the cycle came from; sample() samples the cycle as densely.
  double source_rate_hz = 0.0;
  double phase0_source_time_s = 0.0;  ///< time in the recording that phase 0 corresponds to
  std::string phase0_event;           ///< what happens at phase 0, e.g. "right heel strike"
  std::vector<CycleCoordinate> coordinates;

  const CycleCoordinate* find(std::string_view name) const;
  std::size_t harmonic_count() const;
  /// The coordinate's angle on one side at time t_s after phase 0.
  double angle_rad(const CycleCoordinate& coordinate, Side side, double t_s) const;
  /// Frames per stride of sample(): the recording's rate times the stride, rounded.
  std::size_t frames_per_stride() const;
  /// One stride as a periodic Motion (period_s set): frames_per_stride() frames at k · T / N, with the
  /// columns `<coordinate>_r` and `<coordinate>_l` of every coordinate, in radians.
  Motion sample() const;
};

}  // namespace gait::motion
