// Gait events, stride cutting and treadmill compensation (host/capture/src/gait_events.cpp) on the OpenSim
// treadmill walk (events checked against its force plates) and the overground walking5.c3d.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "capture_test_support.hpp"
#include "gait/capture/c3d_reader.hpp"
#include "gait/capture/gait_events.hpp"
#include "gait/capture/trc_reader.hpp"

namespace gait::capture {
namespace {

using test::expect_input_error;
using test::reference_file;

// Zeni's coordinate method is within about two frames of force-plate events in its paper; at 60 Hz that
// is 33 ms.
constexpr double kEventTolerance_s = 0.035;

const MarkerSet& treadmill_walk() {
  static const MarkerSet markers = read_trc(reference_file("opensim/subject01_walk1.trc"));
  return markers;
}

double nearest_time(const std::vector<GaitEvent>& events, double time_s) {
  double best = events.empty() ? NAN : events.front().time_s;
  for (const GaitEvent& event : events)
    if (std::abs(event.time_s - time_s) < std::abs(best - time_s)) best = event.time_s;
  return best;
}

// The OpenSim layout is found by its marker names, y is up, and the subject faces +x.
TEST(GaitEvents, Subject01LayoutAndAxes) {
  const GaitMarkerLayout& layout = detect_gait_layout(treadmill_walk());
  EXPECT_EQ(layout.name, "OpenSim Gait2354");
  const GaitEvents events = detect_gait_events(treadmill_walk(), layout);
  EXPECT_EQ(events.axes.vertical_axis, 1u);
  EXPECT_EQ(events.axes.vertical_sign, 1.0);
  EXPECT_GT(events.axes.forward[0], 0.99);
}

// Heel strikes and toe offs match the force plates of subject01_walk1_grf.mot (Fz > 20 N, reference notes
// §1.2): right strikes 0.618 and 1.853 s, right off 0.165 and 1.410 s, left strike 1.247 s, left off 0.788
// and 2.018 s.
TEST(GaitEvents, Subject01EventsMatchForcePlates) {
  const GaitEvents events = detect_gait_events(treadmill_walk(), detect_gait_layout(treadmill_walk()));
  const auto strikes_r = events.of(GaitEventKind::kHeelStrike, FootSide::kRight);
  const auto offs_r = events.of(GaitEventKind::kToeOff, FootSide::kRight);
  const auto strikes_l = events.of(GaitEventKind::kHeelStrike, FootSide::kLeft);
  const auto offs_l = events.of(GaitEventKind::kToeOff, FootSide::kLeft);
  ASSERT_EQ(strikes_r.size(), 2u);
  EXPECT_NEAR(strikes_r[0].time_s, 0.618, kEventTolerance_s);
  EXPECT_NEAR(strikes_r[1].time_s, 1.853, kEventTolerance_s);
  ASSERT_EQ(offs_r.size(), 2u);
  EXPECT_NEAR(offs_r[0].time_s, 0.165, kEventTolerance_s);
  EXPECT_NEAR(offs_r[1].time_s, 1.410, kEventTolerance_s);
  EXPECT_NEAR(nearest_time(strikes_l, 1.247), 1.247, kEventTolerance_s);
  EXPECT_NEAR(nearest_time(offs_l, 0.788), 0.788, kEventTolerance_s);
  EXPECT_NEAR(nearest_time(offs_l, 2.018), 2.018, kEventTolerance_s);
}

// One right stride runs from strike to strike: 1.235 s by the force plates.
TEST(GaitEvents, Subject01StrideIsCut) {
  const MarkerSet& markers = treadmill_walk();
  const GaitEvents events = detect_gait_events(markers, detect_gait_layout(markers));
  const FrameSpan span = stride_frames(markers, events, FootSide::kRight);
  const MarkerSet stride = markers.slice(span.first_frame, span.frame_count);
  const double period_s = static_cast<double>(span.frame_count) / markers.rate_hz;
  EXPECT_NEAR(period_s, 1.235, 2 * kEventTolerance_s);
  EXPECT_EQ(stride.frame_count(), span.frame_count);
  EXPECT_DOUBLE_EQ(stride.time_s.front(), markers.time_s[span.first_frame]);
}

// The treadmill is recognised, and compensation makes the stance heel still and the pelvis travel at the
// belt speed. Foot-flat heel travel in the file's numbers is 1.0-1.1 m/s (R.Heel x from 0.62 to 1.0 s).
TEST(GaitEvents, Subject01TreadmillIsCompensated) {
  const MarkerSet& markers = treadmill_walk();
  const GaitEvents events = detect_gait_events(markers, detect_gait_layout(markers));
  const TreadmillEstimate estimate = estimate_treadmill(markers, events);
  EXPECT_TRUE(estimate.on_treadmill);
  EXPECT_LT(estimate.stance_heel_speed_m_s, -0.9);
  EXPECT_GT(estimate.stance_heel_speed_m_s, -1.2);
  EXPECT_LT(std::abs(estimate.pelvis_speed_m_s), 0.05);  // walking in place

  const MarkerSet overground = compensate_treadmill(markers, events, estimate);
  const TreadmillEstimate after = estimate_treadmill(overground, events);
  EXPECT_NEAR(after.stance_heel_speed_m_s, 0.0, 1e-9);
  EXPECT_NEAR(after.pelvis_speed_m_s, -estimate.stance_heel_speed_m_s, 0.05);
  EXPECT_FALSE(after.on_treadmill);
}

// Contact interval of a force plate: where Fz departs from its unloaded baseline by more than 20 N (the
// reference notes' threshold). walking5's plates are not zeroed (they read 15-19 N unloaded), and a foot
// is on a plate for well under half the trial, so the median is the baseline.
struct Contact {
  double begin_s = NAN, end_s = NAN;
};
Contact plate_contact(const C3dFile& file, const std::string& fz_label) {
  constexpr double kContactForce_N = 20.0;
  Contact contact;
  for (std::size_t c = 0; c < file.analog.labels.size(); ++c) {
    if (file.analog.labels[c] != fz_label) continue;
    const std::vector<double>& fz = file.analog.samples[c];
    std::vector<double> sorted = fz;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
    const double baseline_N = sorted[sorted.size() / 2];
    for (std::size_t s = 0; s < fz.size(); ++s) {
      if (std::abs(fz[s] - baseline_N) <= kContactForce_N) continue;
      const double t_s = static_cast<double>(s) / file.analog.rate_hz;
      if (std::isnan(contact.begin_s)) contact.begin_s = t_s;
      contact.end_s = t_s;
    }
  }
  return contact;
}

// Overground (walking5.c3d, -x direction, z up) is not taken for a treadmill, strides last about 0.95-1.0 s
// (reference notes §2.2), and the events agree with the file's own force plates: the right foot lands on
// FP2 and leaves it, the left foot leaves FP1.
TEST(GaitEvents, Walking5OvergroundEventsMatchForcePlates) {
  const C3dFile file = read_c3d(reference_file("c3d/walking5.c3d"));
  const MarkerSet& markers = file.markers;
  const GaitMarkerLayout& layout = detect_gait_layout(markers);
  EXPECT_EQ(layout.name, "walking5 (Vicon CAL/MT2)");
  const GaitEvents events = detect_gait_events(markers, layout);
  EXPECT_EQ(events.axes.vertical_axis, 2u);
  EXPECT_LT(events.axes.forward[0], -0.99);
  const FrameSpan stride = stride_frames(markers, events, FootSide::kRight);
  EXPECT_NEAR(static_cast<double>(stride.frame_count) / markers.rate_hz, 0.97, 0.05);
  const TreadmillEstimate estimate = estimate_treadmill(markers, events);
  EXPECT_FALSE(estimate.on_treadmill);
  EXPECT_GT(estimate.pelvis_speed_m_s, 1.0);

  const Contact fp1 = plate_contact(file, "Fz1"), fp2 = plate_contact(file, "Fz2");
  EXPECT_NEAR(fp1.end_s, 2.47, 0.01);  // the reference notes' 1.97-2.47 s and 2.38-2.96 s
  EXPECT_NEAR(fp2.begin_s, 2.38, 0.01);
  EXPECT_NEAR(fp2.end_s, 2.96, 0.02);
  EXPECT_NEAR(nearest_time(events.of(GaitEventKind::kHeelStrike, FootSide::kRight), fp2.begin_s), fp2.begin_s, kEventTolerance_s);
  EXPECT_NEAR(nearest_time(events.of(GaitEventKind::kToeOff, FootSide::kRight), fp2.end_s), fp2.end_s, kEventTolerance_s);
  EXPECT_NEAR(nearest_time(events.of(GaitEventKind::kToeOff, FootSide::kLeft), fp1.end_s), fp1.end_s, kEventTolerance_s);
}

// A recording without known foot markers names the layouts it tried.
TEST(GaitEvents, UnknownLayoutIsRejected) {
  MarkerSet markers;
  markers.source = "arm.trc";
  markers.rate_hz = 100.0;
  markers.marker_names = {"Wrist"};
  markers.positions_m = {{}};
  expect_input_error([&] { detect_gait_layout(markers); }, "arm.trc", "no known foot and pelvis markers (tried OpenSim Gait2354");
}

// A recording shorter than a stride cannot be cut.
TEST(GaitEvents, NoWholeStrideIsRejected) {
  const MarkerSet& markers = treadmill_walk();
  const MarkerSet part = markers.slice(0, 60);  // the first second: one right heel strike
  const GaitEvents events = detect_gait_events(part, detect_gait_layout(part));
  expect_input_error([&] { stride_frames(part, events, FootSide::kRight); }, part.source, "fewer than two right heel strikes (1)");
}

}  // namespace
}  // namespace gait::capture
