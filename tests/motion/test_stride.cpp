#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>
#include <string>

#include "gait/common/angles.hpp"
#include "gait/common/error.hpp"
#include "gait/motion/builtin_walk.hpp"
#include "gait/motion/mot_reader.hpp"
#include "gait/motion/stride.hpp"
#include "test_support.hpp"

namespace {

using gait::kPi;
using gait::rad_from_deg;
using gait::motion::Side;

// A synthetic symmetric walk: every leg coordinate is a known periodic curve of the stride phase, the left
// leg half a stride behind the right; subtalar is locked at different constants on each side.
constexpr double kSyntheticPeriodS = 1.1;
constexpr double kSyntheticRateHz = 100.0;
constexpr double kSyntheticStartS = 0.3;
constexpr double kSyntheticDurationS = 1.0;  // less than a stride, as in the OpenSim example

double synthetic_angle_rad(std::string_view coordinate, double phase_rad) {
  if (coordinate == "hip_flexion") return rad_from_deg(5 + 20 * std::cos(phase_rad) + 3 * std::sin(2 * phase_rad));
  if (coordinate == "knee_angle") return rad_from_deg(-30 + 25 * std::cos(phase_rad + 1) + 10 * std::cos(2 * phase_rad));
  if (coordinate == "ankle_angle") return rad_from_deg(4 + 8 * std::sin(phase_rad - 0.5));
  if (coordinate == "hip_adduction") return rad_from_deg(-2 + 4 * std::sin(phase_rad));
  if (coordinate == "hip_rotation") return rad_from_deg(-8 + 3 * std::cos(3 * phase_rad));
  return 0.0;
}

gait::motion::Motion synthetic_walk() {
  gait::motion::Motion motion;
  motion.source = "synthetic.mot";
  const auto frames = static_cast<std::size_t>(kSyntheticDurationS * kSyntheticRateHz) + 1;
  for (std::size_t k = 0; k < frames; ++k) motion.time_s.push_back(kSyntheticStartS + static_cast<double>(k) / kSyntheticRateHz);
  for (std::string_view coordinate : gait::motion::kLegCoordinates) {
    for (Side side : {Side::kRight, Side::kLeft}) {
      std::vector<double> column;
      for (double t_s : motion.time_s) {
        const double delay_s = side == Side::kLeft ? kSyntheticPeriodS / 2 : 0.0;
        const double locked_rad = rad_from_deg(side == Side::kRight ? 5.0 : 12.0);
        column.push_back(coordinate == "subtalar_angle" ? locked_rad
                                                        : synthetic_angle_rad(coordinate, 2 * kPi * (t_s - delay_s) / kSyntheticPeriodS));
      }
      motion.column_names.push_back(gait::motion::side_column(coordinate, side));
      motion.column_units.push_back(gait::motion::CoordinateUnit::kRadian);
      motion.columns.push_back(std::move(column));
    }
  }
  return motion;
}

std::string extraction_error(const gait::motion::Motion& motion) {
  try {
    gait::motion::extract_stride(motion);
  } catch (const gait::InputError& error) {
    return error.what();
  }
  return "";
}

}  // namespace

// The period search recovers a known stride exactly from less than one stride of data, and the cycle
// reproduces the walk it came from; the locked coordinate is recognised as such.
TEST(StrideExtraction, RecoversAKnownPeriodFromLessThanAStride) {
  const gait::motion::Motion walk = synthetic_walk();
  const gait::motion::GaitCycle cycle = gait::motion::extract_stride(walk);
  EXPECT_NEAR(cycle.period_s, kSyntheticPeriodS, 1e-5);
  EXPECT_EQ(cycle.find("subtalar_angle")->fit, gait::motion::CoordinateFit::kLocked);
  for (const auto& coordinate : cycle.coordinates) {
    if (coordinate.fit == gait::motion::CoordinateFit::kLocked) continue;
    for (Side side : {Side::kRight, Side::kLeft}) {
      const auto& recorded = walk.column(gait::motion::side_column(coordinate.name, side), "test");
      for (std::size_t k = 0; k < walk.frame_count(); ++k)
        EXPECT_NEAR(cycle.angle_rad(coordinate, side, walk.time_s[k] - cycle.phase0_source_time_s), recorded[k], 1e-6)
            << coordinate.name << " frame " << k;
    }
  }
}

// The phase origin is the right ankle's most forward instant: on the synthetic leg it is where the
// two-segment ankle position peaks, checked here by brute force on a fine grid.
TEST(StrideExtraction, PutsPhaseZeroWhereTheRightAnkleIsFurthestForward) {
  const gait::motion::GaitCycle cycle = gait::motion::extract_stride(synthetic_walk());
  const auto ankle_forward = [](double t_s) {
    const double phase_rad = 2 * kPi * t_s / kSyntheticPeriodS;
    const double hip = synthetic_angle_rad("hip_flexion", phase_rad);
    const double knee = synthetic_angle_rad("knee_angle", phase_rad);
    return 0.40 * std::sin(hip) + 0.425 * std::sin(hip + knee);
  };
  double best_t_s = 0.0;
  for (double t_s = 0.0; t_s < kSyntheticPeriodS; t_s += 1e-5)
    if (ankle_forward(t_s) > ankle_forward(best_t_s)) best_t_s = t_s;
  const double found_s = std::fmod(cycle.phase0_source_time_s, kSyntheticPeriodS);
  EXPECT_NEAR(found_s, best_t_s, 1e-4);
}

// Second route on the real walk: the period found from the joint angles alone agrees with the force
// plates' 1.234 s within 5 ms, its phase 0 lies within 30 ms of the force-plate heel strike, and the two
// cycles agree within 0.5 deg RMS.
TEST(StrideExtraction, AgreesWithTheForcePlatesOnTheOpenSimWalk) {
  const gait::motion::Motion recording = gait::motion::read_mot(test_support::walk_ik_path());
  const gait::motion::GaitCycle found = gait::motion::extract_stride(recording);
  const gait::motion::GaitCycle builtin = gait::motion::builtin_walk();
  EXPECT_NEAR(found.period_s, builtin.period_s, 0.005);
  EXPECT_NEAR(found.phase0_source_time_s, builtin.phase0_source_time_s, 0.030);
  for (const auto& coordinate : found.coordinates) {
    double squared_sum = 0.0;
    for (double t_s : recording.time_s) {
      const double difference = found.angle_rad(coordinate, Side::kRight, t_s - found.phase0_source_time_s) -
                                builtin.angle_rad(*builtin.find(coordinate.name), Side::kRight, t_s - builtin.phase0_source_time_s);
      squared_sum += difference * difference;
    }
    EXPECT_LT(gait::deg_from_rad(std::sqrt(squared_sum / static_cast<double>(recording.frame_count()))), 0.5)
        << coordinate.name;
  }
}

// A recording without a leg column is refused with the file and the column named.
TEST(StrideExtraction, NamesAMissingLegColumn) {
  gait::motion::Motion walk = synthetic_walk();
  const std::size_t index = *walk.find_column("knee_angle_l");
  walk.column_names.erase(walk.column_names.begin() + static_cast<std::ptrdiff_t>(index));
  walk.columns.erase(walk.columns.begin() + static_cast<std::ptrdiff_t>(index));
  walk.column_units.erase(walk.column_units.begin() + static_cast<std::ptrdiff_t>(index));
  EXPECT_EQ(extraction_error(walk), "synthetic.mot: no column 'knee_angle_l' (a leg coordinate of the stride fit)");
}

// Too little data for half a stride, or legs that do not move, are errors rather than a made-up stride.
TEST(StrideExtraction, RefusesWhatIsNotAWalk) {
  gait::motion::Motion short_walk = synthetic_walk();
  const std::size_t frames = 31;  // 0.3 s at 100 Hz
  short_walk.time_s.resize(frames);
  for (auto& column : short_walk.columns) column.resize(frames);
  EXPECT_EQ(extraction_error(short_walk),
            "synthetic.mot: lasts 0.300 s, less than half of the shortest stride searched (0.800 s)");

  gait::motion::Motion standing = synthetic_walk();
  for (auto& column : standing.columns) std::fill(column.begin(), column.end(), 0.0);
  EXPECT_EQ(extraction_error(standing), "synthetic.mot: hip_flexion does not move: not a walk");
}
