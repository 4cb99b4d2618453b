#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "gait/common/angles.hpp"
#include "gait/retarget/periodic_spline.hpp"

namespace {

using gait::kPi;
using gait::retarget::PeriodicSpline;

constexpr double kPeriodS = 2.5;
constexpr std::size_t kKnots = 64;

std::vector<double> sampled(double (*f)(double), std::size_t knots, double period_s) {
  std::vector<double> values;
  for (std::size_t j = 0; j < knots; ++j) values.push_back(f(period_s * static_cast<double>(j) / static_cast<double>(knots)));
  return values;
}

// A smooth periodic test curve with two harmonics, and its exact derivatives.
double curve(double t_s) { return 0.4 * std::sin(2 * kPi * t_s / kPeriodS) + 0.1 * std::cos(4 * kPi * t_s / kPeriodS); }
double curve_velocity(double t_s) {
  return 0.4 * (2 * kPi / kPeriodS) * std::cos(2 * kPi * t_s / kPeriodS) -
         0.1 * (4 * kPi / kPeriodS) * std::sin(4 * kPi * t_s / kPeriodS);
}
double curve_acceleration(double t_s) {
  return -0.4 * std::pow(2 * kPi / kPeriodS, 2) * std::sin(2 * kPi * t_s / kPeriodS) -
         0.1 * std::pow(4 * kPi / kPeriodS, 2) * std::cos(4 * kPi * t_s / kPeriodS);
}

// An irregular sequence of knots, like a joint angle with a sharp feature.
std::vector<double> irregular_knots() {
  return {0.1, 0.3, 0.2, -0.4, -0.5, 0.0, 0.9, 1.0, 0.6, 0.2, 0.15, 0.12};
}

}  // namespace

// The spline passes through every sample (eq. 19 interpolates the capture's N + 1 points).
TEST(PeriodicSpline, PassesThroughItsKnots) {
  const std::vector<double> knots = irregular_knots();
  const PeriodicSpline spline(kPeriodS, knots);
  for (std::size_t j = 0; j < knots.size(); ++j)
    EXPECT_NEAR(spline.position(static_cast<double>(j) * spline.knot_spacing_s()), knots[j], 1e-12) << "knot " << j;
}

// Position, velocity and acceleration are continuous at every knot, the seam t = T included: C2, so the
// looped stride has no jump in q, q' or q''.
TEST(PeriodicSpline, IsC2AtEveryKnotAndAtTheSeam) {
  const PeriodicSpline spline(kPeriodS, irregular_knots());
  const double h = spline.knot_spacing_s();
  for (std::size_t j = 0; j < spline.knot_count(); ++j) {
    const auto& before = spline.segment((j + spline.knot_count() - 1) % spline.knot_count());
    const auto& after = spline.segment(j);
    const double q_end = before.c0 + h * (before.c1 + h * (before.c2 + h * before.c3));
    const double v_end = before.c1 + h * (2 * before.c2 + 3 * h * before.c3);
    const double a_end = 2 * before.c2 + 6 * h * before.c3;
    EXPECT_NEAR(q_end, after.c0, 1e-12) << "knot " << j;
    EXPECT_NEAR(v_end, after.c1, 1e-10) << "knot " << j;
    EXPECT_NEAR(a_end, 2 * after.c2, 1e-8) << "knot " << j;
  }
}

// Evaluation is periodic: one period later (or earlier) the spline is where it was.
TEST(PeriodicSpline, RepeatsEveryPeriod) {
  const PeriodicSpline spline(kPeriodS, irregular_knots());
  for (double t_s = 0.0; t_s < kPeriodS; t_s += 0.0371) {
    EXPECT_NEAR(spline.position(t_s + kPeriodS), spline.position(t_s), 1e-12);
    EXPECT_NEAR(spline.position(t_s - kPeriodS), spline.position(t_s), 1e-12);
    EXPECT_NEAR(spline.velocity(t_s + 3 * kPeriodS), spline.velocity(t_s), 1e-10);
  }
}

// Second route: through samples of a smooth periodic curve, q, q' and q'' (eqs. 19-20) converge to the
// curve's exact values; with 64 knots to 1e-5, 1e-3 and 0.05 of their amplitudes.
TEST(PeriodicSpline, ConvergesToASmoothCurveAndItsDerivatives) {
  const PeriodicSpline spline(kPeriodS, sampled(curve, kKnots, kPeriodS));
  for (double t_s = 0.0; t_s < kPeriodS; t_s += 0.0123) {
    EXPECT_NEAR(spline.position(t_s), curve(t_s), 1e-5) << "t = " << t_s;
    EXPECT_NEAR(spline.velocity(t_s), curve_velocity(t_s), 1e-3) << "t = " << t_s;
    EXPECT_NEAR(spline.acceleration(t_s), curve_acceleration(t_s), 0.05) << "t = " << t_s;
  }
}

// The analytic peak speed and position range match a dense sampling of the spline.
TEST(PeriodicSpline, PeakSpeedAndRangeMatchDenseSampling) {
  const PeriodicSpline spline(kPeriodS, irregular_knots());
  double peak = 0.0;
  double low = spline.position(0.0);
  double high = low;
  for (double t_s = 0.0; t_s < kPeriodS; t_s += 1e-5) {
    peak = std::max(peak, std::abs(spline.velocity(t_s)));
    low = std::min(low, spline.position(t_s));
    high = std::max(high, spline.position(t_s));
  }
  EXPECT_NEAR(spline.peak_speed(), peak, 1e-6);
  EXPECT_NEAR(spline.position_range().first, low, 1e-9);
  EXPECT_NEAR(spline.position_range().second, high, 1e-9);
  EXPECT_GE(spline.peak_speed(), peak);
}

// A constant joint stays constant, with zero velocity and acceleration (the held arms).
TEST(PeriodicSpline, KeepsAConstantConstant) {
  const PeriodicSpline spline(kPeriodS, std::vector<double>(10, 0.25));
  EXPECT_DOUBLE_EQ(spline.position(1.234), 0.25);
  EXPECT_DOUBLE_EQ(spline.velocity(1.234), 0.0);
  EXPECT_DOUBLE_EQ(spline.acceleration(1.234), 0.0);
  EXPECT_DOUBLE_EQ(spline.peak_speed(), 0.0);
}

// Fewer than three knots or a non-positive period cannot make a periodic cubic spline.
TEST(PeriodicSpline, RefusesDegenerateInput) {
  EXPECT_THROW(PeriodicSpline(kPeriodS, {1.0, 2.0}), std::invalid_argument);
  EXPECT_THROW(PeriodicSpline(0.0, irregular_knots()), std::invalid_argument);
}
