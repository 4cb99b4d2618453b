#include "gait/capture/capture_walk.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>

#include "gait/capture/bvh_reader.hpp"
#include "gait/capture/c3d_reader.hpp"
#include "gait/capture/joint_centres.hpp"
#include "gait/capture/trc_reader.hpp"
#include "gait/common/error.hpp"

namespace gait::capture {
namespace {

std::string lowercase_extension(const std::string& path) {
  const std::size_t dot = path.find_last_of('.');
  const std::size_t slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string extension = path.substr(dot);
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return extension;
}

std::vector<std::string> joined(std::vector<std::string> a, const std::vector<std::string>& b) {
  for (const std::string& name : b)
    if (std::find(a.begin(), a.end(), name) == a.end()) a.push_back(name);
  return a;
}

}  // namespace

std::optional<CaptureFormat> capture_format_of(const std::string& path) {
  const std::string extension = lowercase_extension(path);
  if (extension == ".trc") return CaptureFormat::kTrc;
  if (extension == ".c3d") return CaptureFormat::kC3d;
  if (extension == ".bvh") return CaptureFormat::kBvh;
  return std::nullopt;
}

MarkerSet read_capture_points(const std::string& path, CaptureFormat format, double bvh_metres_per_unit) {
  switch (format) {
    case CaptureFormat::kTrc: return read_trc(path);
    case CaptureFormat::kC3d: return read_c3d(path).markers;
    case CaptureFormat::kBvh: return bvh_joint_positions(read_bvh(path), bvh_metres_per_unit);
  }
  throw InputError(path, "unknown capture format");
}

CaptureWalk solve_capture_walk(const robot::Robot& robot, const MarkerSet& markers) {
  CaptureWalk walk;
  walk.layout = &detect_gait_layout(markers);
  walk.ik_map = find_ik_map(markers);
  const JointCentreModel* centres = walk.ik_map ? nullptr : find_joint_centre_model(markers);
  if (!walk.ik_map && !centres)
    throw InputError(markers.source, "no joint centres for the IK: none of the known point sets (walking5 HJC/KJC/AJC, "
                                     "CMU BVH joints) nor the skin markers to estimate them from (Gait2354 clusters)");
  const std::vector<std::string> needed =
      joined(walk.layout->all_markers(), walk.ik_map ? walk.ik_map->all_markers() : centres->all_markers());

  const FrameSpan span = visible_frames(markers, needed);
  if (span.frame_count == 0) throw InputError(markers.source, "the foot, pelvis and IK points are never all seen together");
  walk.points = markers.slice(span.first_frame, span.frame_count);
  walk.gaps = fill_gaps(walk.points, GapPolicy{}, needed);
  if (centres) {
    const JointCentreFit fit = add_joint_centres(walk.points, *centres);
    walk.ik_map = &centres->added;
    char text[160];
    std::snprintf(text, sizeof text, "estimated from %s (SCoRE residual knee %.1f/%.1f mm, ankle %.1f/%.1f mm right/left)",
                  centres->name.c_str(), 1e3 * fit.knee_rms_m[0], 1e3 * fit.knee_rms_m[1], 1e3 * fit.ankle_rms_m[0],
                  1e3 * fit.ankle_rms_m[1]);
    walk.joint_centres = text;
  } else {
    walk.joint_centres = "as recorded (" + walk.ik_map->name + ")";
  }

  walk.events = detect_gait_events(walk.points, *walk.layout);
  walk.treadmill = estimate_treadmill(walk.points, walk.events);
  double stride_sum_s = 0.0;
  for (const FootSide side : {FootSide::kRight, FootSide::kLeft}) {
    const std::vector<GaitEvent> strikes = walk.events.of(GaitEventKind::kHeelStrike, side);
    for (std::size_t i = 1; i < strikes.size(); ++i) {
      stride_sum_s += strikes[i].time_s - strikes[i - 1].time_s;
      ++walk.strides_seen;
    }
  }
  if (walk.strides_seen == 0)
    throw InputError(markers.source, "holds no whole stride: no foot strikes the ground twice where every point is seen");
  walk.stride_s = stride_sum_s / static_cast<double>(walk.strides_seen);
  const std::vector<GaitEvent> right_strikes = walk.events.of(GaitEventKind::kHeelStrike, FootSide::kRight);
  if (right_strikes.empty()) throw InputError(markers.source, "has no right heel strike to start the stride at");
  walk.right_heel_strike_s = right_strikes.front().time_s;

  Point3_m up{0.0, 0.0, 0.0};
  up[walk.events.axes.vertical_axis] = walk.events.axes.vertical_sign;
  walk.ik = solve_marker_ik(robot, walk.points, *walk.ik_map, up);
  return walk;
}

}  // namespace gait::capture
