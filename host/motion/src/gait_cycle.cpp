#include "gait/motion/gait_cycle.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "gait/common/angles.hpp"

namespace gait::motion {
namespace {

// Fewer frames than this per stride cannot carry even the fundamental and its first harmonics.
constexpr std::size_t kMinFramesPerStride = 8;

}  // namespace

std::string_view side_suffix(Side side) { return side == Side::kRight ? "_r" : "_l"; }

std::string side_column(std::string_view coordinate, Side side) {
  return std::string(coordinate) + std::string(side_suffix(side));
}

std::string_view fit_name(CoordinateFit fit) { return fit == CoordinateFit::kFitted ? "fitted" : "locked"; }

double FourierSeries::value_rad(double phase_rad) const {
  double value = mean_rad;
  for (std::size_t k = 1; k <= harmonic_count(); ++k) {
    const double angle = static_cast<double>(k) * phase_rad;
    value += cos_rad[k - 1] * std::cos(angle) + sin_rad[k - 1] * std::sin(angle);
  }
  return value;
}

const CycleCoordinate* GaitCycle::find(std::string_view name) const {
  const auto found = std::find_if(coordinates.begin(), coordinates.end(),
                                  [&](const CycleCoordinate& coordinate) { return coordinate.name == name; });
  return found == coordinates.end() ? nullptr : &*found;
}

std::size_t GaitCycle::harmonic_count() const {
  return coordinates.empty() ? 0 : coordinates.front().series.harmonic_count();
}

double GaitCycle::angle_rad(const CycleCoordinate& coordinate, Side side, double t_s) const {
  const double delay_s = side == Side::kLeft ? period_s / 2.0 : 0.0;
  return coordinate.series.value_rad(2.0 * kPi * (t_s - delay_s) / period_s);
}

std::size_t GaitCycle::frames_per_stride() const {
  return static_cast<std::size_t>(std::lround(period_s * source_rate_hz));
}

Motion GaitCycle::sample() const {
  const std::size_t frames = frames_per_stride();
  if (frames < kMinFramesPerStride)
    throw std::logic_error("gait cycle sampled with " + std::to_string(frames) + " frames per stride");
  Motion motion;
  motion.source = source;
  motion.period_s = period_s;
  for (std::size_t k = 0; k < frames; ++k)
    motion.time_s.push_back(period_s * static_cast<double>(k) / static_cast<double>(frames));
  for (const CycleCoordinate& coordinate : coordinates) {
    for (Side side : {Side::kRight, Side::kLeft}) {
      motion.column_names.push_back(side_column(coordinate.name, side));
      motion.column_units.push_back(CoordinateUnit::kRadian);
      std::vector<double> column;
      column.reserve(frames);
      for (double t_s : motion.time_s) column.push_back(angle_rad(coordinate, side, t_s));
      motion.columns.push_back(std::move(column));
    }
  }
  return motion;
}

}  // namespace gait::motion
