#pragma once
/// \file
/// MarkerSet: the paper's X_h (§3.1) — the Cartesian trajectories of m named points (skin markers, or the
/// joint centres of a BVH skeleton) sampled at common times, in metres whatever the file's unit. A sample
/// the capture system did not see is NaN in all three coordinates.

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace gait::capture {

/// A point in the capture's laboratory frame, metres: {x, y, z}.
using Point3_m = std::array<double, 3>;

/// Metres per unit for the length-unit names the capture formats use ("mm", "cm", "m"), or 0 if unknown.
double metres_per_unit(std::string_view unit);

/// True if the sample holds a position (the capture saw the marker); false for a gap (NaN).
bool is_visible(const Point3_m& point_m);

/// The trajectories of named points at common times.
struct MarkerSet {
  std::string source;                        ///< the file it came from, as the user named it
  double rate_hz = 0.0;                      ///< the sampling rate the file declares
  std::vector<double> time_s;                ///< sample times, strictly increasing
  std::vector<std::string> marker_names;     ///< unique names, in file order
  /// positions_m[marker][frame]; NaN coordinates where the marker was not seen.
  std::vector<std::vector<Point3_m>> positions_m;

  std::size_t frame_count() const { return time_s.size(); }
  std::size_t marker_count() const { return marker_names.size(); }
  double duration_s() const { return time_s.empty() ? 0.0 : time_s.back() - time_s.front(); }
  std::optional<std::size_t> find_marker(std::string_view name) const;
  /// The trajectory of marker `name`. Throws InputError(source, "no marker 'name' (needed for ...)") if
  /// there is none; `needed_for` finishes that sentence ("the heel-strike detection").
  const std::vector<Point3_m>& marker(std::string_view name, std::string_view needed_for) const;
  /// Frames [first, first + count) of every marker, times kept as they are.
  MarkerSet slice(std::size_t first_frame, std::size_t frame_count) const;
};

/// The first of `sets` (marker layouts, IK maps: anything with all_markers()) whose every marker
/// `markers` has, or nullptr.
template <typename MarkerNames>
const MarkerNames* first_complete(const std::vector<MarkerNames>& sets, const MarkerSet& markers) {
  for (const MarkerNames& set : sets) {
    bool complete = true;
    for (const std::string& name : set.all_markers()) complete = complete && markers.find_marker(name).has_value();
    if (complete) return &set;
  }
  return nullptr;
}

/// Checks the invariants every reader promises (sizes agree, names unique and non-empty, times finite and
/// strictly increasing, rate positive); throws InputError(source, ...) naming the first violation.
void validate(const MarkerSet& markers);

/// How gaps (runs of invisible samples) are treated.
struct GapPolicy {
  /// The longest interior gap that is filled by linear interpolation. Longer gaps are rejected: over a
  /// long gap a straight line no longer follows a limb that swings through a step.
  double max_interpolated_gap_s = 0.1;
};

/// One run of consecutive invisible samples of one marker.
struct Gap {
  std::string marker;
  std::size_t first_frame = 0;  ///< index (0-based) of the first missing frame
  std::size_t frame_count = 0;  ///< number of missing frames
  double duration_s = 0.0;      ///< time from the last sample before the gap to the first after it
};

/// What fill_gaps() did.
struct GapReport {
  std::vector<Gap> interpolated;  ///< interior gaps filled by linear interpolation
  /// Gaps at the start or the end of the recording (the marker was outside the capture volume): they
  /// have no sample on one side, so they stay NaN; visible_frames() finds the span where markers are seen.
  std::vector<Gap> edges;
};

/// Fills the short interior gaps of the markers named in `markers_needed` (every marker if empty) by
/// linear interpolation in time and reports them. Throws InputError(source, "marker M: gap of N frames
/// (S s) at t = T s is longer than the S_max s that may be interpolated") for a longer interior gap, and
/// InputError(source, "marker M is never visible") for a needed marker without any sample.
GapReport fill_gaps(MarkerSet& markers, const GapPolicy& policy, const std::vector<std::string>& markers_needed = {});

/// The longest run of frames [first, first + count) in which every marker of `markers_needed` (every
/// marker if empty) is visible; count 0 if there is none.
struct FrameSpan {
  std::size_t first_frame = 0;
  std::size_t frame_count = 0;
};
FrameSpan visible_frames(const MarkerSet& markers, const std::vector<std::string>& markers_needed = {});

/// One line per gap, for people: "R.Heel: frames 12-14 (0.05 s) interpolated".
std::string describe(const GapReport& report);

}  // namespace gait::capture
