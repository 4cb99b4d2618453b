#include "gait/filter/bspline.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace gait::filter {

ClampedCubicBSpline::ClampedCubicBSpline(double duration_s, int control_points)
    : duration_s_(duration_s), control_points_(control_points) {
  if (!(duration_s > 0.0)) throw std::invalid_argument("B-spline duration must be positive");
  if (control_points < kMinControlPoints)
    throw std::invalid_argument("a clamped cubic B-spline needs at least " + std::to_string(kMinControlPoints) +
                                " control points, got " + std::to_string(control_points));
  const int n_spans = spans();
  knots_s_.reserve(static_cast<std::size_t>(control_points + kSplineDegree + 1));
  for (int i = 0; i < kSplineDegree; ++i) knots_s_.push_back(0.0);
  for (int i = 0; i <= n_spans; ++i) knots_s_.push_back(duration_s * i / n_spans);
  for (int i = 0; i < kSplineDegree; ++i) knots_s_.push_back(duration_s);
}

BasisSample ClampedCubicBSpline::basis(double t_s) const {
  // The NURBS Book, algorithms A2.1 (span) and A2.3 (basis derivatives), for degree 3 and up to order 2.
  constexpr int p = kSplineDegree;
  const double t = std::clamp(t_s, 0.0, duration_s_);
  const int n_spans = spans();
  int local = std::min(static_cast<int>(t / span_s()), n_spans - 1);  // t = T belongs to the last span
  const int span = local + p;                                          // index of the knot left of t
  const std::vector<double>& u = knots_s_;

  double ndu[p + 1][p + 1];
  double left[p + 1], right[p + 1];
  ndu[0][0] = 1.0;
  for (int j = 1; j <= p; ++j) {
    left[j] = t - u[span + 1 - j];
    right[j] = u[span + j] - t;
    double saved = 0.0;
    for (int r = 0; r < j; ++r) {
      ndu[j][r] = right[r + 1] + left[j - r];
      const double temp = ndu[r][j - 1] / ndu[j][r];
      ndu[r][j] = saved + right[r + 1] * temp;
      saved = left[j - r] * temp;
    }
    ndu[j][j] = saved;
  }
  BasisSample out;
  out.first = span - p;
  constexpr int n_orders = 2;
  for (int j = 0; j <= p; ++j) out.value[0][j] = ndu[j][p];
  double a[2][p + 1];
  for (int r = 0; r <= p; ++r) {
    int s1 = 0, s2 = 1;
    a[0][0] = 1.0;
    for (int k = 1; k <= n_orders; ++k) {
      double d = 0.0;
      const int rk = r - k, pk = p - k;
      if (r >= k) {
        a[s2][0] = a[s1][0] / ndu[pk + 1][rk];
        d = a[s2][0] * ndu[rk][pk];
      }
      const int j1 = rk >= -1 ? 1 : -rk;
      const int j2 = (r - 1 <= pk) ? k - 1 : p - r;
      for (int j = j1; j <= j2; ++j) {
        a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[pk + 1][rk + j];
        d += a[s2][j] * ndu[rk + j][pk];
      }
      if (r <= pk) {
        a[s2][k] = -a[s1][k - 1] / ndu[pk + 1][r];
        d += a[s2][k] * ndu[r][pk];
      }
      out.value[k][r] = d;
      std::swap(s1, s2);
    }
  }
  // Multiply by the factors p!/(p-k)!.
  for (int r = 0; r <= p; ++r) {
    out.value[1][r] *= p;
    out.value[2][r] *= p * (p - 1);
  }
  return out;
}

double ClampedCubicBSpline::velocity_weight(int k) const {
  return kSplineDegree / (knots_s_[k + kSplineDegree + 1] - knots_s_[k + 1]);
}

std::array<double, 3> ClampedCubicBSpline::evaluate(const double* c, double t_s) const {
  const BasisSample b = basis(t_s);
  std::array<double, 3> q{0.0, 0.0, 0.0};
  for (int d = 0; d < 3; ++d)
    for (int i = 0; i < kSpanBasisCount; ++i) q[d] += b.value[d][i] * c[b.first + i];
  return q;
}

}  // namespace gait::filter
