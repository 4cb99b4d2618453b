#include "gait/capture/gait_events.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include "gait/common/error.hpp"
#include "gait/common/text.hpp"

namespace gait::capture {
namespace {

constexpr std::size_t kAxes = 3;
constexpr std::size_t kSides = 2;
constexpr std::array<FootSide, kSides> kBothSides = {FootSide::kRight, FootSide::kLeft};
// The part of stance, from heel strike towards toe off, in which the heel is flat on the ground (loading
// response and mid-stance); later the heel rises and moves forward even overground.
constexpr double kFlatFootStanceFraction = 0.5;

std::size_t side_index(FootSide side) { return side == FootSide::kRight ? 0 : 1; }
const char* side_name(FootSide side) { return side == FootSide::kRight ? "right" : "left"; }

double dot(const Point3_m& a, const Point3_m& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Point3_m minus(const Point3_m& a, const Point3_m& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }

// The mean of the named markers at frame k, or nullopt if any of them is missing there.
std::optional<Point3_m> mean_point(const std::vector<const std::vector<Point3_m>*>& trajectories, std::size_t k) {
  Point3_m sum{0.0, 0.0, 0.0};
  for (const std::vector<Point3_m>* trajectory : trajectories) {
    const Point3_m& point_m = (*trajectory)[k];
    if (!is_visible(point_m)) return std::nullopt;
    for (std::size_t a = 0; a < kAxes; ++a) sum[a] += point_m[a];
  }
  for (double& value : sum) value /= static_cast<double>(trajectories.size());
  return sum;
}

struct LayoutTrajectories {
  std::vector<const std::vector<Point3_m>*> pelvis;
  std::array<const std::vector<Point3_m>*, kSides> heel{};
  std::array<const std::vector<Point3_m>*, kSides> toe{};
};

LayoutTrajectories trajectories_of(const MarkerSet& markers, const GaitMarkerLayout& layout) {
  constexpr const char* kNeededFor = "the gait-event detection";
  LayoutTrajectories t;
  for (const std::string& name : layout.pelvis) t.pelvis.push_back(&markers.marker(name, kNeededFor));
  for (std::size_t s = 0; s < kSides; ++s) {
    t.heel[s] = &markers.marker(layout.heel[s], kNeededFor);
    t.toe[s] = &markers.marker(layout.toe[s], kNeededFor);
  }
  return t;
}

WalkAxes walk_axes(const MarkerSet& markers, const LayoutTrajectories& t) {
  // Mean pelvis-minus-heel and heel-to-toe vectors over the frames where all of them are seen.
  Point3_m up_sum{0.0, 0.0, 0.0}, forward_sum{0.0, 0.0, 0.0};
  std::size_t used = 0;
  for (std::size_t k = 0; k < markers.frame_count(); ++k) {
    const std::optional<Point3_m> pelvis = mean_point(t.pelvis, k);
    if (!pelvis) continue;
    for (std::size_t s = 0; s < kSides; ++s) {
      const Point3_m& heel = (*t.heel[s])[k];
      const Point3_m& toe = (*t.toe[s])[k];
      if (!is_visible(heel) || !is_visible(toe)) continue;
      const Point3_m up = minus(*pelvis, heel), forward = minus(toe, heel);
      for (std::size_t a = 0; a < kAxes; ++a) {
        up_sum[a] += up[a];
        forward_sum[a] += forward[a];
      }
      ++used;
    }
  }
  if (used == 0) throw InputError(markers.source, "the pelvis and a foot are never seen in the same frame");
  WalkAxes axes;
  axes.vertical_axis = 0;
  for (std::size_t a = 1; a < kAxes; ++a)
    if (std::abs(up_sum[a]) > std::abs(up_sum[axes.vertical_axis])) axes.vertical_axis = a;
  axes.vertical_sign = up_sum[axes.vertical_axis] >= 0.0 ? 1.0 : -1.0;
  forward_sum[axes.vertical_axis] = 0.0;
  const double length = std::sqrt(dot(forward_sum, forward_sum));
  if (!(length > 0.0)) throw InputError(markers.source, "the feet have no horizontal heel-to-toe direction");
  for (std::size_t a = 0; a < kAxes; ++a) axes.forward[a] = forward_sum[a] / length;
  return axes;
}

// Frames where `signal` (NaN where unseen) has a maximum that no larger value beats within ±half_window
// frames, that is seen for `guard` frames on both sides, and that stands `excursion` above the lowest
// value on each side within the window.
std::vector<std::size_t> windowed_maxima(const std::vector<double>& signal, std::size_t half_window, std::size_t guard,
                                         double excursion) {
  std::vector<std::size_t> maxima;
  const std::size_t n = signal.size();
  for (std::size_t k = guard; k + guard < n; ++k) {
    bool accepted = std::isfinite(signal[k]);
    for (std::size_t j = k - guard; accepted && j <= k + guard; ++j) accepted = std::isfinite(signal[j]);
    if (!accepted) continue;
    const std::size_t first = k > half_window ? k - half_window : 0;
    const std::size_t last = std::min(n - 1, k + half_window);
    double lowest_before = signal[k], lowest_after = signal[k];
    for (std::size_t j = first; accepted && j <= last; ++j) {
      if (j == k || !std::isfinite(signal[j])) continue;
      // Ties go to the earlier frame, so a flat top yields one event.
      if (signal[j] > signal[k] || (signal[j] == signal[k] && j < k)) accepted = false;
      double& lowest = j < k ? lowest_before : lowest_after;
      lowest = std::min(lowest, signal[j]);
    }
    if (accepted && signal[k] - lowest_before >= excursion && signal[k] - lowest_after >= excursion) maxima.push_back(k);
  }
  return maxima;
}

}  // namespace

std::vector<std::string> GaitMarkerLayout::all_markers() const {
  std::vector<std::string> names = pelvis;
  for (std::size_t s = 0; s < kSides; ++s) {
    names.push_back(heel[s]);
    names.push_back(toe[s]);
  }
  return names;
}

const std::vector<GaitMarkerLayout>& known_gait_layouts() {
  static const std::vector<GaitMarkerLayout> layouts = {
      {"OpenSim Gait2354", {"V.Sacral", "R.ASIS", "L.ASIS"}, {"R.Heel", "L.Heel"}, {"R.Toe.Tip", "L.Toe.Tip"}},
      {"walking5 (Vicon CAL/MT2)", {"RASI", "LASI", "RPSI", "LPSI"}, {"RCAL", "LCAL"}, {"RMT2", "LMT2"}},
      {"Plug-in Gait", {"RASI", "LASI", "RPSI", "LPSI"}, {"RHEE", "LHEE"}, {"RTOE", "LTOE"}},
      {"CMU BVH skeleton", {"Hips"}, {"RightAnkle", "LeftAnkle"}, {"RightToe_End", "LeftToe_End"}},
  };
  return layouts;
}

const GaitMarkerLayout* find_gait_layout(const MarkerSet& markers) { return first_complete(known_gait_layouts(), markers); }

const GaitMarkerLayout& detect_gait_layout(const MarkerSet& markers) {
  if (const GaitMarkerLayout* layout = find_gait_layout(markers)) return *layout;
  std::vector<std::string> tried;
  for (const GaitMarkerLayout& layout : known_gait_layouts()) tried.push_back(layout.name);
  throw InputError(markers.source, "no known foot and pelvis markers (tried " + join(tried, ", ") + ")");
}

std::vector<GaitEvent> GaitEvents::of(GaitEventKind kind, FootSide side) const {
  std::vector<GaitEvent> selected;
  for (const GaitEvent& event : events)
    if (event.kind == kind && event.side == side) selected.push_back(event);
  return selected;
}

GaitEvents detect_gait_events(const MarkerSet& markers, const GaitMarkerLayout& layout, const GaitEventOptions& options) {
  const LayoutTrajectories t = trajectories_of(markers, layout);
  GaitEvents result;
  result.layout = &layout;
  result.axes = walk_axes(markers, t);
  const auto frames_in = [&markers](double duration_s) {
    return static_cast<std::size_t>(std::lround(duration_s * markers.rate_hz));
  };
  const std::size_t half_window = frames_in(options.extremum_half_window_s);
  const std::size_t guard = std::max<std::size_t>(1, frames_in(options.edge_guard_s));
  constexpr double kUnseen = std::numeric_limits<double>::quiet_NaN();

  for (const FootSide side : kBothSides) {
    const std::size_t s = side_index(side);
    // Forward distance of heel and toe ahead of the pelvis; heel strike maximises the first, toe off
    // minimises the second.
    std::vector<double> heel_ahead(markers.frame_count(), kUnseen), toe_behind(markers.frame_count(), kUnseen);
    for (std::size_t k = 0; k < markers.frame_count(); ++k) {
      const std::optional<Point3_m> pelvis = mean_point(t.pelvis, k);
      if (!pelvis) continue;
      if (is_visible((*t.heel[s])[k])) heel_ahead[k] = dot(minus((*t.heel[s])[k], *pelvis), result.axes.forward);
      if (is_visible((*t.toe[s])[k])) toe_behind[k] = -dot(minus((*t.toe[s])[k], *pelvis), result.axes.forward);
    }
    for (const std::size_t k : windowed_maxima(heel_ahead, half_window, guard, options.min_excursion_m))
      result.events.push_back({GaitEventKind::kHeelStrike, side, k, markers.time_s[k]});
    for (const std::size_t k : windowed_maxima(toe_behind, half_window, guard, options.min_excursion_m))
      result.events.push_back({GaitEventKind::kToeOff, side, k, markers.time_s[k]});
  }
  std::sort(result.events.begin(), result.events.end(), [](const GaitEvent& a, const GaitEvent& b) { return a.frame < b.frame; });
  return result;
}

FrameSpan stride_frames(const MarkerSet& markers, const GaitEvents& events, FootSide side) {
  const std::vector<GaitEvent> strikes = events.of(GaitEventKind::kHeelStrike, side);
  if (strikes.size() < 2)
    throw InputError(markers.source, "fewer than two " + std::string(side_name(side)) + " heel strikes (" +
                                         std::to_string(strikes.size()) + "): the recording holds no whole stride");
  return FrameSpan{strikes[0].frame, strikes[1].frame - strikes[0].frame};
}

TreadmillEstimate estimate_treadmill(const MarkerSet& markers, const GaitEvents& events) {
  if (!events.layout) throw std::logic_error("estimate_treadmill: events without a layout");
  const LayoutTrajectories t = trajectories_of(markers, *events.layout);
  const Point3_m& forward = events.axes.forward;
  TreadmillEstimate estimate;
  double heel_travel_m = 0.0, heel_time_s = 0.0;
  for (const FootSide side : kBothSides) {
    const std::vector<GaitEvent> strikes = events.of(GaitEventKind::kHeelStrike, side);
    const std::vector<GaitEvent> offs = events.of(GaitEventKind::kToeOff, side);
    const std::vector<Point3_m>& heel = *t.heel[side_index(side)];
    for (const GaitEvent& strike : strikes) {
      // The toe off that ends this stance: the first after the strike.
      const GaitEvent* off = nullptr;
      for (const GaitEvent& candidate : offs)
        if (candidate.frame > strike.frame) {
          off = &candidate;
          break;
        }
      if (!off) continue;
      const auto flat_frames = static_cast<std::size_t>(kFlatFootStanceFraction * static_cast<double>(off->frame - strike.frame));
      const std::size_t end = strike.frame + flat_frames;
      if (end == strike.frame || !is_visible(heel[strike.frame]) || !is_visible(heel[end])) continue;
      heel_travel_m += dot(minus(heel[end], heel[strike.frame]), forward);
      heel_time_s += markers.time_s[end] - markers.time_s[strike.frame];
    }
  }
  if (heel_time_s > 0.0) estimate.stance_heel_speed_m_s = heel_travel_m / heel_time_s;
  // Pelvis speed from its first and last seen positions.
  std::optional<std::size_t> first, last;
  for (std::size_t k = 0; k < markers.frame_count(); ++k)
    if (mean_point(t.pelvis, k)) {
      if (!first) first = k;
      last = k;
    }
  if (first && last && *last > *first)
    estimate.pelvis_speed_m_s = dot(minus(*mean_point(t.pelvis, *last), *mean_point(t.pelvis, *first)), forward) /
                                (markers.time_s[*last] - markers.time_s[*first]);
  estimate.on_treadmill = estimate.stance_heel_speed_m_s < -kTreadmillStanceSpeed_m_s &&
                          -estimate.stance_heel_speed_m_s > estimate.pelvis_speed_m_s;
  return estimate;
}

MarkerSet compensate_treadmill(const MarkerSet& markers, const GaitEvents& events, const TreadmillEstimate& estimate) {
  MarkerSet moved = markers;
  if (markers.frame_count() == 0) return moved;
  const double t0_s = markers.time_s.front();
  for (std::vector<Point3_m>& trajectory : moved.positions_m)
    for (std::size_t k = 0; k < trajectory.size(); ++k) {
      const double shift_m = -estimate.stance_heel_speed_m_s * (markers.time_s[k] - t0_s);
      for (std::size_t a = 0; a < kAxes; ++a) trajectory[k][a] += shift_m * events.axes.forward[a];  // NaN stays NaN
    }
  return moved;
}

}  // namespace gait::capture
