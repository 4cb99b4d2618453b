#include "gait/retarget/periodic_spline.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace gait::retarget {
namespace {

// A cyclic tridiagonal system needs three unknowns; with fewer the corner terms land on the diagonal.
constexpr std::size_t kMinKnots = 3;

// Solves the tridiagonal system sub[i] x[i-1] + diag[i] x[i] + super[i] x[i+1] = rhs[i] (Thomas algorithm;
// sub[0] and super[n-1] are ignored). The spline's systems are diagonally dominant, so no pivoting.
std::vector<double> solve_tridiagonal(const std::vector<double>& sub, std::vector<double> diag,
                                      const std::vector<double>& super, std::vector<double> rhs) {
  const std::size_t n = diag.size();
  for (std::size_t i = 1; i < n; ++i) {
    const double factor = sub[i] / diag[i - 1];
    diag[i] -= factor * super[i - 1];
    rhs[i] -= factor * rhs[i - 1];
  }
  std::vector<double> x(n);
  x[n - 1] = rhs[n - 1] / diag[n - 1];
  for (std::size_t i = n - 1; i-- > 0;) x[i] = (rhs[i] - super[i] * x[i + 1]) / diag[i];
  return x;
}

// Solves the cyclic tridiagonal system with constant bands (a, b, a) and corners a, by the
// Sherman–Morrison correction of an ordinary tridiagonal solve (Numerical Recipes §2.7).
std::vector<double> solve_cyclic_constant(double off_diagonal, double diagonal, const std::vector<double>& rhs) {
  const std::size_t n = rhs.size();
  const double gamma = -diagonal;
  const std::vector<double> band(n, off_diagonal);
  std::vector<double> diag(n, diagonal);
  diag[0] -= gamma;
  diag[n - 1] -= off_diagonal * off_diagonal / gamma;
  const std::vector<double> x = solve_tridiagonal(band, diag, band, rhs);
  std::vector<double> u(n, 0.0);
  u[0] = gamma;
  u[n - 1] = off_diagonal;
  const std::vector<double> z = solve_tridiagonal(band, diag, band, u);
  const double factor = (x[0] + off_diagonal * x[n - 1] / gamma) / (1.0 + z[0] + off_diagonal * z[n - 1] / gamma);
  std::vector<double> solution(n);
  for (std::size_t i = 0; i < n; ++i) solution[i] = x[i] - factor * z[i];
  return solution;
}

}  // namespace

PeriodicSpline::PeriodicSpline(double period_s, std::vector<double> knots)
    : period_s_(period_s), knots_(std::move(knots)) {
  if (!(period_s_ > 0.0)) throw std::invalid_argument("PeriodicSpline: the period must be positive");
  if (knots_.size() < kMinKnots) throw std::invalid_argument("PeriodicSpline: needs at least 3 knots");
  const std::size_t n = knots_.size();
  const double h = knot_spacing_s();
  // Second derivatives M_j at the knots: continuity of q' gives M_{j-1} + 4 M_j + M_{j+1} =
  // 6 (q_{j+1} - 2 q_j + q_{j-1}) / h², cyclic in j.
  std::vector<double> rhs(n);
  for (std::size_t j = 0; j < n; ++j) {
    const double previous = knots_[(j + n - 1) % n];
    const double next = knots_[(j + 1) % n];
    rhs[j] = 6.0 * (next - 2.0 * knots_[j] + previous) / (h * h);
  }
  const std::vector<double> second = solve_cyclic_constant(1.0, 4.0, rhs);
  segments_.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    const double next_value = knots_[(j + 1) % n];
    const double next_second = second[(j + 1) % n];
    SplineSegment& s = segments_[j];
    s.c0 = knots_[j];
    s.c1 = (next_value - knots_[j]) / h - h * (2.0 * second[j] + next_second) / 6.0;
    s.c2 = second[j] / 2.0;
    s.c3 = (next_second - second[j]) / (6.0 * h);
  }
}

std::pair<std::size_t, double> PeriodicSpline::locate(double t_s) const {
  double wrapped_s = std::fmod(t_s, period_s_);
  if (wrapped_s < 0.0) wrapped_s += period_s_;
  const double h = knot_spacing_s();
  // Rounding can put t a hair past the last knot's segment; clamp the index, not the time.
  const std::size_t j = std::min(static_cast<std::size_t>(wrapped_s / h), knots_.size() - 1);
  return {j, wrapped_s - static_cast<double>(j) * h};
}

double PeriodicSpline::position(double t_s) const {
  const auto [j, tau] = locate(t_s);
  const SplineSegment& s = segments_[j];
  return s.c0 + tau * (s.c1 + tau * (s.c2 + tau * s.c3));
}

double PeriodicSpline::velocity(double t_s) const {
  const auto [j, tau] = locate(t_s);
  const SplineSegment& s = segments_[j];
  return s.c1 + tau * (2.0 * s.c2 + tau * 3.0 * s.c3);
}

double PeriodicSpline::acceleration(double t_s) const {
  const auto [j, tau] = locate(t_s);
  const SplineSegment& s = segments_[j];
  return 2.0 * s.c2 + 6.0 * s.c3 * tau;
}

double PeriodicSpline::peak_speed() const {
  const double h = knot_spacing_s();
  double peak = 0.0;
  for (const SplineSegment& s : segments_) {
    const auto speed = [&](double tau) { return std::abs(s.c1 + tau * (2.0 * s.c2 + tau * 3.0 * s.c3)); };
    peak = std::max({peak, speed(0.0), speed(h)});
    // The velocity's own extreme, where the acceleration 2 c2 + 6 c3 τ vanishes inside the segment.
    if (s.c3 != 0.0) {
      const double tau = -s.c2 / (3.0 * s.c3);
      if (tau > 0.0 && tau < h) peak = std::max(peak, speed(tau));
    }
  }
  return peak;
}

std::pair<double, double> PeriodicSpline::position_range() const {
  const double h = knot_spacing_s();
  double low = knots_.front();
  double high = knots_.front();
  for (const SplineSegment& s : segments_) {
    const auto value = [&](double tau) { return s.c0 + tau * (s.c1 + tau * (s.c2 + tau * s.c3)); };
    const auto include = [&](double tau) {
      if (tau < 0.0 || tau > h) return;
      low = std::min(low, value(tau));
      high = std::max(high, value(tau));
    };
    include(0.0);
    include(h);
    // Interior extremes: roots of q' = c1 + 2 c2 τ + 3 c3 τ².
    const double a = 3.0 * s.c3;
    const double b = 2.0 * s.c2;
    const double c = s.c1;
    if (a == 0.0) {
      if (b != 0.0) include(-c / b);
      continue;
    }
    const double discriminant = b * b - 4.0 * a * c;
    if (discriminant < 0.0) continue;
    const double root = std::sqrt(discriminant);
    include((-b + root) / (2.0 * a));
    include((-b - root) / (2.0 * a));
  }
  return {low, high};
}

}  // namespace gait::retarget
