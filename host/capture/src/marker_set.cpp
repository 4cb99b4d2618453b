#include "gait/capture/marker_set.hpp"

#include <cmath>
#include <cstdio>
#include <unordered_set>

#include "gait/common/error.hpp"
#include "gait/common/text.hpp"

namespace gait::capture {
namespace {

// The markers a call is about: the named ones (each must exist), or all of them.
std::vector<std::size_t> marker_indices(const MarkerSet& markers, const std::vector<std::string>& names,
                                        std::string_view needed_for) {
  std::vector<std::size_t> indices;
  if (names.empty()) {
    for (std::size_t m = 0; m < markers.marker_count(); ++m) indices.push_back(m);
    return indices;
  }
  for (const std::string& name : names) {
    const std::optional<std::size_t> m = markers.find_marker(name);
    if (!m) throw InputError(markers.source, "no marker " + quoted(name) + " (needed for " + std::string(needed_for) + ")");
    indices.push_back(*m);
  }
  return indices;
}

std::string format_seconds(double time_s) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", time_s);
  return text;
}

}  // namespace

double metres_per_unit(std::string_view unit) {
  if (unit == "mm") return 1e-3;
  if (unit == "cm") return 1e-2;
  if (unit == "m") return 1.0;
  return 0.0;
}

bool is_visible(const Point3_m& point_m) {
  return std::isfinite(point_m[0]) && std::isfinite(point_m[1]) && std::isfinite(point_m[2]);
}

std::optional<std::size_t> MarkerSet::find_marker(std::string_view name) const {
  for (std::size_t m = 0; m < marker_names.size(); ++m)
    if (marker_names[m] == name) return m;
  return std::nullopt;
}

const std::vector<Point3_m>& MarkerSet::marker(std::string_view name, std::string_view needed_for) const {
  const std::optional<std::size_t> m = find_marker(name);
  if (!m) throw InputError(source, "no marker " + quoted(name) + " (needed for " + std::string(needed_for) + ")");
  return positions_m[*m];
}

MarkerSet MarkerSet::slice(std::size_t first_frame, std::size_t count) const {
  if (first_frame > frame_count() || count > frame_count() - first_frame)
    throw std::out_of_range("MarkerSet::slice: frames outside the recording");
  MarkerSet part;
  part.source = source;
  part.rate_hz = rate_hz;
  part.marker_names = marker_names;
  const auto first = static_cast<std::ptrdiff_t>(first_frame);
  const auto last = static_cast<std::ptrdiff_t>(first_frame + count);
  part.time_s.assign(time_s.begin() + first, time_s.begin() + last);
  for (const std::vector<Point3_m>& trajectory : positions_m)
    part.positions_m.emplace_back(trajectory.begin() + first, trajectory.begin() + last);
  return part;
}

void validate(const MarkerSet& markers) {
  const std::string& file = markers.source;
  if (!(markers.rate_hz > 0.0) || !std::isfinite(markers.rate_hz))
    throw InputError(file, "sampling rate " + format_seconds(markers.rate_hz) + " Hz is not a positive number");
  if (markers.positions_m.size() != markers.marker_names.size())
    throw InputError(file, "marker names and trajectories differ in number");
  std::unordered_set<std::string> seen;
  for (const std::string& name : markers.marker_names) {
    if (name.empty()) throw InputError(file, "a marker has an empty name");
    if (!seen.insert(name).second) throw InputError(file, "marker " + quoted(name) + " appears twice");
  }
  for (std::size_t m = 0; m < markers.marker_count(); ++m)
    if (markers.positions_m[m].size() != markers.frame_count())
      throw InputError(file, "marker " + quoted(markers.marker_names[m]) + " has " +
                                 std::to_string(markers.positions_m[m].size()) + " samples for " +
                                 std::to_string(markers.frame_count()) + " frames");
  for (std::size_t k = 0; k < markers.frame_count(); ++k) {
    if (!std::isfinite(markers.time_s[k])) throw InputError(file, "frame " + std::to_string(k + 1) + ": time is not a number");
    if (k > 0 && !(markers.time_s[k] > markers.time_s[k - 1]))
      throw InputError(file, "frame " + std::to_string(k + 1) + ": time " + format_seconds(markers.time_s[k]) +
                                 " s does not increase (previous " + format_seconds(markers.time_s[k - 1]) + " s)");
  }
}

GapReport fill_gaps(MarkerSet& markers, const GapPolicy& policy, const std::vector<std::string>& markers_needed) {
  GapReport report;
  for (const std::size_t m : marker_indices(markers, markers_needed, "the gap filling")) {
    std::vector<Point3_m>& trajectory = markers.positions_m[m];
    const std::string& name = markers.marker_names[m];
    const std::size_t frames = trajectory.size();
    std::size_t k = 0;
    bool any_visible = false;
    while (k < frames) {
      if (is_visible(trajectory[k])) {
        any_visible = true;
        ++k;
        continue;
      }
      const std::size_t first = k;
      while (k < frames && !is_visible(trajectory[k])) ++k;
      Gap gap{name, first, k - first, 0.0};
      if (first == 0 || k == frames) {
        // No sample on one side: nothing to interpolate from, and extrapolating a limb is guesswork.
        gap.duration_s = markers.time_s[k == frames ? frames - 1 : k] - markers.time_s[first];
        if (gap.frame_count < frames) report.edges.push_back(gap);
        continue;
      }
      const double t0_s = markers.time_s[first - 1];
      const double t1_s = markers.time_s[k];
      gap.duration_s = t1_s - t0_s;
      if (gap.duration_s > policy.max_interpolated_gap_s)
        throw InputError(markers.source, "marker " + quoted(name) + ": gap of " + std::to_string(gap.frame_count) +
                                             " frames (" + format_seconds(gap.duration_s) + " s) at t = " +
                                             format_seconds(markers.time_s[first]) + " s is longer than the " +
                                             format_seconds(policy.max_interpolated_gap_s) +
                                             " s that may be interpolated");
      const Point3_m& before = trajectory[first - 1];
      const Point3_m& after = trajectory[k];
      for (std::size_t j = first; j < k; ++j) {
        // Interpolate in time, not in frame index, so that uneven sampling is honoured.
        const double fraction = (markers.time_s[j] - t0_s) / (t1_s - t0_s);
        for (std::size_t axis = 0; axis < 3; ++axis)
          trajectory[j][axis] = before[axis] + fraction * (after[axis] - before[axis]);
      }
      report.interpolated.push_back(gap);
    }
    if (!any_visible && frames > 0) throw InputError(markers.source, "marker " + quoted(name) + " is never visible");
  }
  return report;
}

FrameSpan visible_frames(const MarkerSet& markers, const std::vector<std::string>& markers_needed) {
  const std::vector<std::size_t> indices = marker_indices(markers, markers_needed, "the visible span");
  FrameSpan best;
  std::size_t run_start = 0;
  for (std::size_t k = 0; k <= markers.frame_count(); ++k) {
    bool all_visible = k < markers.frame_count();
    for (std::size_t i = 0; all_visible && i < indices.size(); ++i)
      all_visible = is_visible(markers.positions_m[indices[i]][k]);
    if (all_visible) continue;
    if (k - run_start > best.frame_count) best = FrameSpan{run_start, k - run_start};
    run_start = k + 1;
  }
  return best;
}

std::string describe(const GapReport& report) {
  std::string text;
  const auto line = [&text](const Gap& gap, const char* what) {
    text += gap.marker + ": frames " + std::to_string(gap.first_frame + 1) + "-" +
            std::to_string(gap.first_frame + gap.frame_count) + " (" + format_seconds(gap.duration_s) + " s) " + what + "\n";
  };
  for (const Gap& gap : report.interpolated) line(gap, "interpolated");
  for (const Gap& gap : report.edges) line(gap, "not visible (recording edge)");
  return text;
}

}  // namespace gait::capture
