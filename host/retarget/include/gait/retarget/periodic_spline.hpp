#pragma once
/// \file
/// Periodic cubic spline through uniformly spaced samples of one period: the reference trajectory of the
/// paper's §3.3. On segment j (t_j ≤ t < t_j + h) the joint follows a cubic (eq. 19), and its velocity and
/// acceleration are that cubic's derivatives (eq. 20). The spline is C2 everywhere, the seam t = T
/// included, so a looped trajectory has no jerk spike where one stride meets the next.

#include <cstddef>
#include <utility>
#include <vector>

namespace gait::retarget {

/// One segment, q(τ) = c0 + c1 τ + c2 τ² + c3 τ³ with τ = t − t_j. These are the paper's C0ij..C3ij,
/// written in the segment's own time τ instead of the absolute t, which keeps the cubic well conditioned.
struct SplineSegment {
  double c0 = 0.0;
  double c1 = 0.0;
  double c2 = 0.0;
  double c3 = 0.0;
};

class PeriodicSpline {
 public:
  /// \param[in] period_s the period T > 0.
  /// \param[in] knots N >= 3 samples, knots[j] = q(j · T / N); the sample at T would repeat knots[0].
  PeriodicSpline(double period_s, std::vector<double> knots);

  double period_s() const { return period_s_; }
  std::size_t knot_count() const { return knots_.size(); }
  double knot_spacing_s() const { return period_s_ / static_cast<double>(knots_.size()); }
  const std::vector<double>& knots() const { return knots_; }
  const SplineSegment& segment(std::size_t j) const { return segments_[j]; }

  /// q(t), eq. 19; t is taken modulo the period.
  double position(double t_s) const;
  /// dq/dt, eq. 20.
  double velocity(double t_s) const;
  /// d²q/dt², eq. 20.
  double acceleration(double t_s) const;

  /// The largest |dq/dt| over a period, exact: dq/dt is a quadratic on each segment.
  double peak_speed() const;
  /// The smallest and largest q over a period, exact: the extremes of each cubic segment.
  std::pair<double, double> position_range() const;

 private:
  // The segment holding t (wrapped into [0, T)) and the time τ into it.
  std::pair<std::size_t, double> locate(double t_s) const;

  double period_s_;
  std::vector<double> knots_;
  std::vector<SplineSegment> segments_;
};

}  // namespace gait::retarget
