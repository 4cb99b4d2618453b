// gaitc motion FILE.trc|.c3d|.bvh: the marker path of the paper (§3.1, X_h) as a user sees it.

#include "capture_summary.hpp"

#include <algorithm>
#include <cstdio>

#include "commands.hpp"
#include "gait/capture/bvh_reader.hpp"
#include "gait/capture/capture_walk.hpp"
#include "gait/capture/c3d_reader.hpp"
#include "gait/capture/gait_events.hpp"
#include "gait/capture/marker_ik.hpp"
#include "gait/capture/trc_reader.hpp"
#include "gait/common/angles.hpp"
#include "gait/common/error.hpp"
#include "gait/dynamics/model.hpp"

namespace gaitc {
namespace {

namespace capture = gait::capture;

// Names listed before "..." on the markers line: enough to recognise a marker set at a glance.
constexpr std::size_t kListedMarkers = 8;

void print_markers(const capture::MarkerSet& markers, const char* kind) {
  std::printf("motion   %s: %s\n", markers.source.c_str(), kind);
  std::printf("frames   %zu at %.1f Hz, t = %.3f .. %.3f s (%.3f s)\n", markers.frame_count(), markers.rate_hz,
              markers.time_s.empty() ? 0.0 : markers.time_s.front(), markers.time_s.empty() ? 0.0 : markers.time_s.back(),
              markers.duration_s());
  std::string names;
  for (std::size_t m = 0; m < markers.marker_count() && m < kListedMarkers; ++m) names += (m ? ", " : "") + markers.marker_names[m];
  if (markers.marker_count() > kListedMarkers) names += ", ...";
  std::printf("markers  %zu: %s\n", markers.marker_count(), names.c_str());
}

void print_times(const char* label, const std::vector<capture::GaitEvent>& events) {
  std::printf("  %-18s", label);
  if (events.empty()) std::printf(" none");
  for (const capture::GaitEvent& event : events) std::printf(" %.3f", event.time_s);
  std::printf(" s\n");
}

// The whole capture path (joint centres, marker IK onto the robot, eq. 18) as `gaitc compile` takes it:
// residuals per target point and the range of each leg joint.
void print_ik(const capture::MarkerSet& markers) {
  const gait::robot::Robot robot = gait::robot::load_robot(default_urdf_path(), default_servo_map_path());
  const capture::CaptureWalk walk = capture::solve_capture_walk(robot, markers);
  const capture::MarkerIkResult& ik = walk.ik;
  std::printf("\nik       %s onto %s, t = %.3f .. %.3f s (eq. 18, robot segments %.1f/%.1f/%.1f mm)\n", walk.ik_map->name.c_str(),
              default_urdf_path().c_str(), walk.points.time_s.front(), walk.points.time_s.back(), 1e3 * ik.robot_segment_m[0],
              1e3 * ik.robot_segment_m[1], 1e3 * ik.robot_segment_m[2]);
  std::printf("         joint centres %s\n", walk.joint_centres.c_str());
  std::printf("         stride %.3f s (mean of %zu heel-strike intervals), phase 0 at the right heel strike t = %.3f s\n",
              walk.stride_s, walk.strides_seen, walk.right_heel_strike_s);
  std::printf("         foot toe-out taken out: right %.1f deg, left %.1f deg\n", gait::deg_from_rad(ik.foot_yaw_removed_rad[0]),
              gait::deg_from_rad(ik.foot_yaw_removed_rad[1]));
  std::printf("%-24s %10s %10s %10s\n", "residual", "rms mm", "max mm", "at t s");
  for (const capture::TargetResidual& target : ik.targets)
    std::printf("%-24s %10.2f %10.2f %10.3f\n", target.name.c_str(), 1e3 * target.rms_m, 1e3 * target.max_m, ik.time_s[target.max_frame]);
  std::printf("%-24s %10s %10s %10s\n", "joint", "min deg", "max deg", "at limit");
  for (std::size_t j = 0; j < ik.joint_names.size(); ++j) {
    double low = ik.q_rad.front()[j], high = low;
    for (const std::vector<double>& q : ik.q_rad) {
      low = std::min(low, q[j]);
      high = std::max(high, q[j]);
    }
    std::printf("%-24s %10.1f %10.1f %10zu\n", ik.joint_names[j].c_str(), gait::deg_from_rad(low), gait::deg_from_rad(high),
                ik.frames_at_limit[j]);
  }
}

// Events, strides and treadmill over the span where the gait markers are all seen.
void print_gait(const capture::MarkerSet& markers, const capture::GaitMarkerLayout& layout) {
  const capture::FrameSpan span = capture::visible_frames(markers, layout.all_markers());
  if (span.frame_count == 0) throw gait::InputError(markers.source, "the foot and pelvis markers are never all seen together");
  capture::MarkerSet walk = markers.slice(span.first_frame, span.frame_count);
  const capture::GapReport gaps = capture::fill_gaps(walk, capture::GapPolicy{}, layout.all_markers());
  std::printf("layout   %s: pelvis", layout.name.c_str());
  for (const std::string& name : layout.pelvis) std::printf(" %s", name.c_str());
  std::printf(", heels %s %s, toes %s %s\n", layout.heel[0].c_str(), layout.heel[1].c_str(), layout.toe[0].c_str(), layout.toe[1].c_str());
  std::printf("visible  frames %zu-%zu (t = %.3f .. %.3f s) with every one of them seen\n", span.first_frame + 1,
              span.first_frame + span.frame_count, walk.time_s.front(), walk.time_s.back());
  std::printf("gaps     %zu interpolated\n", gaps.interpolated.size());
  for (const capture::Gap& gap : gaps.interpolated)
    std::printf("  %s: frames %zu-%zu (%.3f s)\n", gap.marker.c_str(), span.first_frame + gap.first_frame + 1,
                span.first_frame + gap.first_frame + gap.frame_count, gap.duration_s);

  const capture::GaitEvents events = capture::detect_gait_events(walk, layout);
  const char axis_names[] = {'x', 'y', 'z'};
  std::printf("axes     up = %c%c, forward = (%.2f, %.2f, %.2f)\n", events.axes.vertical_sign > 0 ? '+' : '-',
              axis_names[events.axes.vertical_axis], events.axes.forward[0], events.axes.forward[1], events.axes.forward[2]);
  std::printf("events\n");
  using capture::FootSide;
  using capture::GaitEventKind;
  print_times("right heel strike", events.of(GaitEventKind::kHeelStrike, FootSide::kRight));
  print_times("right toe off", events.of(GaitEventKind::kToeOff, FootSide::kRight));
  print_times("left heel strike", events.of(GaitEventKind::kHeelStrike, FootSide::kLeft));
  print_times("left toe off", events.of(GaitEventKind::kToeOff, FootSide::kLeft));
  for (const FootSide side : {FootSide::kRight, FootSide::kLeft}) {
    const char* name = side == FootSide::kRight ? "right" : "left";
    try {
      const capture::FrameSpan stride = capture::stride_frames(walk, events, side);
      std::printf("stride   %-5s %.3f s, t = %.3f .. %.3f s\n", name, walk.time_s[stride.first_frame + stride.frame_count] - walk.time_s[stride.first_frame],
                  walk.time_s[stride.first_frame], walk.time_s[stride.first_frame + stride.frame_count]);
    } catch (const gait::InputError& error) {
      std::printf("stride   %-5s none: %s\n", name, error.problem().c_str());
    }
  }
  const capture::TreadmillEstimate treadmill = capture::estimate_treadmill(walk, events);
  std::printf("treadmill %s: stance heels %.2f m/s, pelvis %.2f m/s along forward\n", treadmill.on_treadmill ? "yes" : "no",
              treadmill.stance_heel_speed_m_s, treadmill.pelvis_speed_m_s);
  if (treadmill.on_treadmill) std::printf("         belt %.2f m/s: compensating makes the stance heels still\n", -treadmill.stance_heel_speed_m_s);
  try {
    print_ik(markers);
  } catch (const gait::InputError& error) {
    std::printf("\nik       none: %s\n", error.problem().c_str());
  }
}

}  // namespace

bool is_capture_file(const std::string& path) { return capture::capture_format_of(path).has_value(); }

void print_capture_summary(const std::string& path, double bvh_metres_per_unit) {
  const auto format = capture::capture_format_of(path);
  capture::MarkerSet markers;
  if (format == capture::CaptureFormat::kTrc) {
    markers = capture::read_trc(path);
    print_markers(markers, "marker file (.trc)");
  } else if (format == capture::CaptureFormat::kC3d) {
    const capture::C3dFile file = capture::read_c3d(path);
    markers = file.markers;
    print_markers(markers, file.float_format ? "C3D, float frames" : "C3D, integer frames");
    std::printf("units    %s in the file, metres here\n", file.point_units.c_str());
    std::printf("analog   %zu channels at %.1f Hz, %zu force plates\n", file.analog.labels.size(), file.analog.rate_hz,
                file.force_plate_count);
  } else {
    const capture::BvhMotion motion = capture::read_bvh(path);
    markers = capture::bvh_joint_positions(motion, bvh_metres_per_unit);
    print_markers(markers, "BVH skeleton, joint centres by forward kinematics");
    std::printf("channels %zu per frame; 1 unit = %.6g m\n", motion.channel_count, bvh_metres_per_unit);
  }
  std::printf("\n");
  // A valid file need not hold a walk (no foot markers): that is not an error here.
  if (const capture::GaitMarkerLayout* layout = capture::find_gait_layout(markers)) {
    print_gait(markers, *layout);
  } else {
    try {
      capture::detect_gait_layout(markers);
    } catch (const gait::InputError& error) {
      std::printf("gait     none: %s\n", error.problem().c_str());
    }
  }
}

}  // namespace gaitc
