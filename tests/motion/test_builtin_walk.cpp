#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "gait/common/angles.hpp"
#include "gait/common/error.hpp"
#include "gait/motion/builtin_walk.hpp"
#include "gait/motion/mot_reader.hpp"
#include "test_support.hpp"

namespace {

using gait::motion::CoordinateFit;
using gait::motion::GaitCycle;
using gait::motion::Side;

// How closely the built-in walk must reproduce the recording it was fitted to, per coordinate and over
// both legs: the fit residuals it states are 0.64..1.37 deg RMS, so 1.5 deg RMS and 5 deg at worst.
constexpr double kReproductionRmsDeg = 1.5;
constexpr double kReproductionMaxDeg = 5.0;
// The residual the script states and the one recomputed here differ by the 6 decimals it writes.
constexpr double kStatedResidualToleranceDeg = 1e-3;

std::string parse_error(const std::string& text) {
  try {
    gait::motion::parse_cycle_csv(text, "cycle.csv");
  } catch (const gait::InputError& error) {
    return error.what();
  }
  return "";
}

const char* const kTinyCycle =
    "source,test\nperiod_s,1.0\nharmonics,1\nsource_rate_hz,10\nphase0_source_time_s,0\nphase0_event,test\n"
    "coordinate,fit,rms_residual_deg,a0_deg,a1_deg,b1_deg\n";

}  // namespace

// The embedded walk parses and carries the stride the force plates gave (1.234 s), six harmonics and the
// six leg coordinates of Gait2354.
TEST(BuiltinWalk, ParsesTheEmbeddedCoefficients) {
  const GaitCycle cycle = gait::motion::builtin_walk();
  EXPECT_EQ(cycle.source, "builtin");
  EXPECT_NEAR(cycle.period_s, 1.234, 0.001);
  EXPECT_NEAR(cycle.phase0_source_time_s, 0.618, 0.001);
  EXPECT_DOUBLE_EQ(cycle.source_rate_hz, 60.0);
  EXPECT_EQ(cycle.harmonic_count(), 6u);
  ASSERT_EQ(cycle.coordinates.size(), gait::motion::kLegCoordinates.size());
  for (std::size_t c = 0; c < cycle.coordinates.size(); ++c)
    EXPECT_EQ(cycle.coordinates[c].name, gait::motion::kLegCoordinates[c]);
  EXPECT_NE(cycle.provenance.find("Delp et al. 2007"), std::string::npos);
}

// Second route: evaluated at the recording's own samples, the built-in cycle reproduces the OpenSim walk
// within the stated tolerance, on both legs, and recomputes the residual the script wrote.
TEST(BuiltinWalk, ReproducesTheRecordingAtItsSamples) {
  const GaitCycle cycle = gait::motion::builtin_walk();
  const gait::motion::Motion recording = gait::motion::read_mot(test_support::walk_ik_path());
  for (const gait::motion::CycleCoordinate& coordinate : cycle.coordinates) {
    if (coordinate.fit == CoordinateFit::kLocked) continue;
    double squared_sum = 0.0;
    double worst_deg = 0.0;
    std::size_t samples = 0;
    for (Side side : {Side::kRight, Side::kLeft}) {
      const auto& recorded = recording.column(gait::motion::side_column(coordinate.name, side), "test");
      for (std::size_t k = 0; k < recording.frame_count(); ++k) {
        const double t_s = recording.time_s[k] - cycle.phase0_source_time_s;
        const double error_deg = gait::deg_from_rad(cycle.angle_rad(coordinate, side, t_s) - recorded[k]);
        squared_sum += error_deg * error_deg;
        worst_deg = std::max(worst_deg, std::abs(error_deg));
        ++samples;
      }
    }
    const double rms_deg = std::sqrt(squared_sum / static_cast<double>(samples));
    EXPECT_LT(rms_deg, kReproductionRmsDeg) << coordinate.name;
    EXPECT_LT(worst_deg, kReproductionMaxDeg) << coordinate.name;
    EXPECT_NEAR(rms_deg, gait::deg_from_rad(coordinate.rms_residual_rad), kStatedResidualToleranceDeg) << coordinate.name;
  }
}

// The locked subtalar coordinate really is constant on each side of the recording, so holding it at 0
// loses no motion.
TEST(BuiltinWalk, LockedCoordinatesAreConstantInTheRecording) {
  const GaitCycle cycle = gait::motion::builtin_walk();
  const gait::motion::Motion recording = gait::motion::read_mot(test_support::walk_ik_path());
  const gait::motion::CycleCoordinate* subtalar = cycle.find("subtalar_angle");
  ASSERT_NE(subtalar, nullptr);
  EXPECT_EQ(subtalar->fit, CoordinateFit::kLocked);
  for (Side side : {Side::kRight, Side::kLeft}) {
    const auto& recorded = recording.column(gait::motion::side_column("subtalar_angle", side), "test");
    const auto [low, high] = std::minmax_element(recorded.begin(), recorded.end());
    EXPECT_LT(gait::deg_from_rad(*high - *low), 0.01);
    EXPECT_DOUBLE_EQ(cycle.angle_rad(*subtalar, side, 0.3), 0.0);
  }
}

// Sampled, the cycle is one period of a symmetric walk: the left columns are the right ones shifted by
// half the stride (74 frames, so exactly 37 frames).
TEST(BuiltinWalk, SampledStrideIsHalfPeriodSymmetric) {
  const GaitCycle cycle = gait::motion::builtin_walk();
  const gait::motion::Motion stride = cycle.sample();
  ASSERT_EQ(stride.frame_count(), 74u);
  EXPECT_DOUBLE_EQ(stride.period_s, cycle.period_s);
  const std::size_t half = stride.frame_count() / 2;
  const auto& right = stride.column("knee_angle_r", "test");
  const auto& left = stride.column("knee_angle_l", "test");
  for (std::size_t k = 0; k < stride.frame_count(); ++k)
    EXPECT_NEAR(left[(k + half) % stride.frame_count()], right[k], 1e-12) << "frame " << k;
}

// The coefficient format is checked strictly: keys, header, field counts, fit names and locked rows.
TEST(BuiltinWalk, RejectsMalformedCycleText) {
  EXPECT_EQ(parse_error(std::string(kTinyCycle) + "knee_angle,fitted,0.1,1,2,3\n"), "");
  EXPECT_EQ(parse_error(std::string(kTinyCycle) + "knee_angle,fitted,0.1,1,2\n"),
            "cycle.csv: line 8: expected 6 fields, found 5");
  EXPECT_EQ(parse_error(std::string(kTinyCycle) + "knee_angle,guessed,0.1,1,2,3\n"),
            "cycle.csv: line 8: fit must be fitted or locked, found 'guessed'");
  EXPECT_EQ(parse_error(std::string(kTinyCycle) + "subtalar_angle,locked,0,1,0,0\n"),
            "cycle.csv: line 8: a locked coordinate must have all coefficients 0");
  EXPECT_EQ(parse_error("period_s,1.0\ncoordinate,fit\n"), "cycle.csv: no source line before the coordinate table");
  EXPECT_EQ(parse_error("source,x\nperiod_s,-1\nharmonics,1\nsource_rate_hz,10\nphase0_source_time_s,0\n"
                        "phase0_event,x\ncoordinate,fit,rms_residual_deg,a0_deg,a1_deg,b1_deg\n"),
            "cycle.csv: line 2: period_s must be a positive number, found '-1'");
  EXPECT_EQ(parse_error(std::string(kTinyCycle).replace(std::string(kTinyCycle).find("b1_deg"), 6, "c1_deg")),
            "cycle.csv: line 7: expected the header 'coordinate,fit,rms_residual_deg,a0_deg,a1_deg,b1_deg'");
}
