#pragma once
/// \file
/// A capture file (.trc, .c3d, .bvh) turned into the robot's leg-joint trajectories of a walk: the marker
/// path of the paper, X_h → q_ref (§3.1–3.2, eq. 18), end to end.
///
///   1. read the points (markers, or a BVH skeleton's joint centres by forward kinematics), in metres;
///   2. find the foot and pelvis markers (GaitMarkerLayout) and the joint-centre points of the IK
///      (IkMarkerMap); recordings with skin markers only get their joint centres estimated first
///      (joint_centres.hpp);
///   3. keep the longest span in which all of them are seen, fill its short gaps (reported);
///   4. detect heel strikes and toe offs; the stride is the mean time between heel strikes of the same foot;
///   5. solve eq. (18) frame by frame over the span.
///
/// Treadmill walking needs no compensation here: the IK works in the pelvis frame, where belt travel
/// does not show. estimate_treadmill() still reports it.

#include <optional>
#include <string>
#include <vector>

#include "gait/capture/gait_events.hpp"
#include "gait/capture/marker_ik.hpp"
#include "gait/capture/marker_set.hpp"
#include "gait/robot/robot.hpp"

namespace gait::capture {

enum class CaptureFormat { kTrc, kC3d, kBvh };

/// The format a file name says (by its extension, any case), or nullopt for anything else.
std::optional<CaptureFormat> capture_format_of(const std::string& path);

/// Reads the points of a capture file of format `format`, in metres. A BVH file's joint centres come out
/// at `bvh_metres_per_unit` metres per file unit.
MarkerSet read_capture_points(const std::string& path, CaptureFormat format, double bvh_metres_per_unit);

/// The walk of one recording, solved onto the robot.
struct CaptureWalk {
  /// The points over the span used: every layout and IK point seen in every frame (gaps filled), joint
  /// centres added where the file has none.
  MarkerSet points;
  const GaitMarkerLayout* layout = nullptr;
  const IkMarkerMap* ik_map = nullptr;
  std::string joint_centres;  ///< how the IK points were obtained, for people
  GapReport gaps;             ///< filled within the span
  GaitEvents events;          ///< over the span
  TreadmillEstimate treadmill;
  double stride_s = 0.0;      ///< mean time between heel strikes of the same foot
  std::size_t strides_seen = 0;  ///< heel-strike intervals averaged into stride_s
  double right_heel_strike_s = 0.0;  ///< the first right heel strike: phase 0 of the stride
  MarkerIkResult ik;
};

/// Steps 2–5 above on the points of one recording. Throws InputError(markers.source, ...) when the file
/// holds no usable walk: no known marker set, the points never seen together, a gap too long to fill,
/// no stride (fewer than two heel strikes of one foot), no right heel strike.
CaptureWalk solve_capture_walk(const robot::Robot& robot, const MarkerSet& markers);

}  // namespace gait::capture
