#pragma once
/// \file
/// Gait events from foot markers, one stride cut from them, and treadmill compensation.
///
/// Events follow the coordinate method of Zeni, Richards & Higginson (2008, Gait & Posture 27:710): along
/// the walking direction and relative to the pelvis, the heel is furthest forward at heel strike and the
/// toe furthest back at toe off. Being relative to the pelvis, the method works the same overground and on
/// a treadmill. The walking direction is the mean heel-to-toe direction of the feet in the horizontal
/// plane, which needs neither pelvis travel (absent on a treadmill) nor a lab convention; the vertical
/// axis is the lab axis along which the pelvis sits furthest from the heels.
///
/// On a treadmill (the OpenSim subject01 walk) the stance foot is carried backwards by the belt. Adding
/// the belt travel to every marker turns the recording into overground walking with a still stance foot,
/// which the support-polygon logic downstream expects.

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "gait/capture/marker_set.hpp"

namespace gait::capture {

enum class FootSide { kRight, kLeft };

/// Which markers play the pelvis, heel and toe in a recording.
struct GaitMarkerLayout {
  std::string name;                       ///< e.g. "OpenSim Gait2354"
  std::vector<std::string> pelvis;        ///< averaged into one pelvis point
  std::array<std::string, 2> heel;        ///< [right, left]
  std::array<std::string, 2> toe;         ///< [right, left]

  std::vector<std::string> all_markers() const;
};

/// The layouts known to the project: OpenSim's Gait2354 marker set (subject01_walk1.trc), the Vicon-style
/// set of OpenSim's walking5.c3d (RCAL/RMT2), Plug-in Gait (RHEE/RTOE) and the CMU BVH skeleton
/// (Hips, RightAnkle/RightToe_End, the ankle standing in for the heel).
const std::vector<GaitMarkerLayout>& known_gait_layouts();
/// The first known layout whose markers all exist, or nullptr.
const GaitMarkerLayout* find_gait_layout(const MarkerSet& markers);
/// find_gait_layout(), or InputError(source, "no known foot and pelvis markers (tried ...)") if none.
const GaitMarkerLayout& detect_gait_layout(const MarkerSet& markers);

/// The lab axes of a walk.
struct WalkAxes {
  std::size_t vertical_axis = 1;         ///< 0, 1 or 2: x, y or z of the lab frame
  double vertical_sign = 1.0;            ///< +1 if up is the positive direction of that axis
  Point3_m forward{};                    ///< horizontal unit vector of the walking direction
};

enum class GaitEventKind { kHeelStrike, kToeOff };

struct GaitEvent {
  GaitEventKind kind = GaitEventKind::kHeelStrike;
  FootSide side = FootSide::kRight;
  std::size_t frame = 0;  ///< frame index in the MarkerSet
  double time_s = 0.0;
};

struct GaitEvents {
  const GaitMarkerLayout* layout = nullptr;  ///< the layout given to detect_gait_events(); must outlive this
  WalkAxes axes;
  std::vector<GaitEvent> events;  ///< in time order

  std::vector<GaitEvent> of(GaitEventKind kind, FootSide side) const;
};

/// Detection settings.
struct GaitEventOptions {
  /// An extremum counts only if no larger one lies within this time on either side. Strides of the
  /// same foot are at least 0.8 s apart (150 steps/min, the fast end of walking), so 0.3 s keeps one
  /// event per stride yet leaves room for one just inside the recording.
  double extremum_half_window_s = 0.3;
  /// The signal must be seen this long on both sides of an extremum. Where a marker enters or leaves the
  /// capture volume the signal is cut, and the cut end would look like an extremum; 0.05 s (3 frames at
  /// 60 Hz) is enough to see it turn, and keeps events that close to the end of a recording.
  double edge_guard_s = 0.05;
  /// On each side within the window, the signal must fall at least this far below the extremum. The heel
  /// swings some 0.3 m either side of the pelvis when walking; standing still it wanders by millimetres,
  /// which must not read as steps.
  double min_excursion_m = 0.05;
};

/// Finds the heel strikes and toe offs of both feet. Frames where a needed marker is missing are skipped.
/// Throws InputError(source, ...) if the layout's markers are absent or no foot is ever seen.
GaitEvents detect_gait_events(const MarkerSet& markers, const GaitMarkerLayout& layout, const GaitEventOptions& options = {});

/// Frames [first heel strike, next heel strike of the same foot) of `side`: one stride.
/// InputError(source, "fewer than two <side> heel strikes ...") if the recording holds no whole stride.
FrameSpan stride_frames(const MarkerSet& markers, const GaitEvents& events, FootSide side);

/// The treadmill estimate and its compensation.
struct TreadmillEstimate {
  /// Mean speed of the stance heels along the walking direction over the first half of each stance (heel
  /// strike to halfway to toe off, while the heel is flat), m/s: about 0 overground, minus the belt speed
  /// on a treadmill.
  double stance_heel_speed_m_s = 0.0;
  /// Mean speed of the pelvis along the walking direction, m/s.
  double pelvis_speed_m_s = 0.0;
  /// The stance heels move back faster than kTreadmillStanceSpeed_m_s and faster than the pelvis moves
  /// forward: on a belt the pelvis stays and the stance foot goes back; overground it is the other way
  /// round, and a foot that slides back while the body advances (a stylised walk) is not a belt.
  bool on_treadmill = false;
};
/// Stance heels that move backwards faster than this may be carried by a belt: overground the heel is
/// still from heel strike to heel rise (the first ~60 % of stance), so its mean speed over the first half
/// of stance stays well below (0.13 m/s in walking5.c3d, against 1.0 m/s on subject01's belt).
constexpr double kTreadmillStanceSpeed_m_s = 0.2;

TreadmillEstimate estimate_treadmill(const MarkerSet& markers, const GaitEvents& events);
/// Every marker moved by −stance_heel_speed · (t − t0) along the walking direction, so that the stance
/// heels stay still on average. Returns the compensated copy; `markers` is left as it was.
MarkerSet compensate_treadmill(const MarkerSet& markers, const GaitEvents& events, const TreadmillEstimate& estimate);

}  // namespace gait::capture
