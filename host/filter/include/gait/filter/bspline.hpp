#pragma once
/// \file
/// Clamped uniform cubic B-spline on [0, T]: the decision variables of the dynamics filter. A joint's
/// trajectory over one step is q(t) = Σ_k B_k(t) c_k with K control points c_k. Clamping makes
/// q(0) = c_0 and q(T) = c_{K-1}, so the step's boundary conditions are linear in the control points, and
/// the convex-hull property bounds q and dq/dt by their control points: a linear sufficient condition
/// for the joint position and velocity limits over the whole step, not only at collocation points.

#include <array>
#include <cstddef>
#include <vector>

namespace gait::filter {

/// Cubic: C2 trajectories, so the joint accelerations (and the torques) are continuous inside a step.
constexpr int kSplineDegree = 3;
/// Basis functions that are non-zero on one knot span (degree + 1).
constexpr int kSpanBasisCount = kSplineDegree + 1;
/// The smallest K with one interior knot span: a single Bézier cubic.
constexpr int kMinControlPoints = kSplineDegree + 1;

/// The non-zero basis functions at one time: B_{first + i}^{(d)}(t) = value[d][i] for derivative order
/// d = 0 (position), 1 (1/s), 2 (1/s²).
struct BasisSample {
  int first = 0;
  std::array<std::array<double, kSpanBasisCount>, 3> value{};
};

class ClampedCubicBSpline {
 public:
  /// \param[in] duration_s T > 0; \param[in] control_points K >= kMinControlPoints.
  ClampedCubicBSpline(double duration_s, int control_points);

  double duration_s() const { return duration_s_; }
  int control_points() const { return control_points_; }
  int spans() const { return control_points_ - kSplineDegree; }
  double span_s() const { return duration_s_ / spans(); }
  const std::vector<double>& knots_s() const { return knots_s_; }

  /// The basis functions and their first two derivatives at t in [0, T] (clamped into it).
  BasisSample basis(double t_s) const;

  /// The velocity curve is a quadratic B-spline whose control points are
  /// d_k = velocity_weight(k) · (c_{k+1} − c_k), k = 0..K−2 (1/s).
  double velocity_weight(int k) const;

  /// q, dq/dt, d²q/dt² at t for control points c (size K).
  std::array<double, 3> evaluate(const double* c, double t_s) const;

 private:
  double duration_s_;
  int control_points_;
  std::vector<double> knots_s_;  // K + degree + 1 knots, the end ones repeated degree + 1 times
};

}  // namespace gait::filter
