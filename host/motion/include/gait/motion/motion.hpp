#pragma once
/// \file
/// Motion: named joint-coordinate trajectories sampled at common times, in SI units (radians for angles,
/// metres for translations), whatever the unit of the file they came from.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace gait::motion {

enum class CoordinateUnit { kRadian, kMetre };

/// A motion: `frame_count()` samples of each named coordinate.
struct Motion {
  std::string source;                    ///< the file it came from as the user named it, or "builtin"
  std::vector<double> time_s;            ///< sample times, strictly increasing
  std::vector<std::string> column_names; ///< coordinate names, without "time"
  std::vector<CoordinateUnit> column_units;   ///< unit of each column
  std::vector<std::vector<double>> columns;   ///< columns[c][k]: coordinate c at time_s[k]
  /// 0 for a recording. > 0 for one period of a cyclic motion: frame k is at k · period_s / frame_count(),
  /// and the frame after the last would repeat frame 0.
  double period_s = 0.0;

  std::size_t frame_count() const { return time_s.size(); }
  double duration_s() const { return time_s.empty() ? 0.0 : time_s.back() - time_s.front(); }
  /// Mean sampling rate: (frames - 1) / duration.
  double mean_rate_hz() const;
  std::optional<std::size_t> find_column(std::string_view name) const;
  /// The samples of column `name`. Throws InputError(source, "no column 'name' ...") if there is none;
  /// `needed_for` finishes that sentence ("needed by the retarget").
  const std::vector<double>& column(std::string_view name, std::string_view needed_for) const;
};

}  // namespace gait::motion
