// Gap handling of MarkerSet (host/capture/src/marker_set.cpp): short interior gaps are interpolated and
// reported, long ones rejected, recording edges reported and left alone; plus the visible span of
// walking5.c3d, whose markers enter and leave the capture volume.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "capture_test_support.hpp"
#include "gait/capture/c3d_reader.hpp"
#include "gait/capture/marker_set.hpp"

namespace gait::capture {
namespace {

using test::expect_input_error;
using test::reference_file;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kRate_hz = 100.0;

// One marker "M" sampled at 100 Hz with x = frame index (metres), NaN where `missing` says.
MarkerSet ramp(std::size_t frames, const std::vector<std::size_t>& missing) {
  MarkerSet markers;
  markers.source = "ramp.trc";
  markers.rate_hz = kRate_hz;
  markers.marker_names = {"M"};
  markers.positions_m.assign(1, {});
  for (std::size_t k = 0; k < frames; ++k) {
    markers.time_s.push_back(static_cast<double>(k) / kRate_hz);
    markers.positions_m[0].push_back({static_cast<double>(k), 1.0, 2.0});
  }
  for (std::size_t k : missing) markers.positions_m[0][k] = {kNaN, kNaN, kNaN};
  return markers;
}

// A 3-frame interior gap is filled on the straight line between its neighbours and reported.
TEST(MarkerSetGaps, ShortGapIsInterpolatedAndReported) {
  MarkerSet markers = ramp(10, {4, 5, 6});
  const GapReport report = fill_gaps(markers, GapPolicy{});
  ASSERT_EQ(report.interpolated.size(), 1u);
  EXPECT_EQ(report.interpolated[0].marker, "M");
  EXPECT_EQ(report.interpolated[0].first_frame, 4u);
  EXPECT_EQ(report.interpolated[0].frame_count, 3u);
  EXPECT_NEAR(report.interpolated[0].duration_s, 0.04, 1e-12);
  for (std::size_t k = 4; k <= 6; ++k) EXPECT_NEAR(markers.positions_m[0][k][0], static_cast<double>(k), 1e-9);
  EXPECT_EQ(describe(report), "M: frames 5-7 (0.04 s) interpolated\n");
}

// A gap longer than the policy allows is rejected with the marker, size and time in one line.
TEST(MarkerSetGaps, LongGapIsRejected) {
  MarkerSet markers = ramp(40, {5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16});
  expect_input_error([&] { fill_gaps(markers, GapPolicy{}); }, "ramp.trc",
                     "marker 'M': gap of 12 frames (0.13 s) at t = 0.05 s is longer than the 0.1 s that may be interpolated");
}

// Gaps touching the start or end have nothing to interpolate from: reported as edges, left NaN.
TEST(MarkerSetGaps, EdgeGapsAreReportedNotFilled) {
  MarkerSet markers = ramp(10, {0, 1, 9});
  const GapReport report = fill_gaps(markers, GapPolicy{});
  EXPECT_TRUE(report.interpolated.empty());
  ASSERT_EQ(report.edges.size(), 2u);
  EXPECT_FALSE(is_visible(markers.positions_m[0][0]));
  EXPECT_FALSE(is_visible(markers.positions_m[0][9]));
  const FrameSpan span = visible_frames(markers);
  EXPECT_EQ(span.first_frame, 2u);
  EXPECT_EQ(span.frame_count, 7u);
}

// A needed marker with no sample at all is an error, and an absent one is named.
TEST(MarkerSetGaps, NeverVisibleOrAbsentMarkerIsRejected) {
  MarkerSet markers = ramp(3, {0, 1, 2});
  expect_input_error([&] { fill_gaps(markers, GapPolicy{}); }, "ramp.trc", "marker 'M' is never visible");
  expect_input_error([&] { fill_gaps(markers, GapPolicy{}, {"Heel"}); }, "ramp.trc", "no marker 'Heel' (needed for the gap filling)");
}

// Only the named markers are checked, so an unused marker's long gap does not reject the file.
TEST(MarkerSetGaps, OnlyNeededMarkersAreChecked) {
  MarkerSet markers = ramp(40, {5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16});
  markers.marker_names.push_back("Other");
  markers.positions_m.push_back(markers.positions_m[0]);
  markers.marker_names[0] = "Unused";
  for (std::size_t k = 5; k <= 16; ++k) markers.positions_m[1][k] = {static_cast<double>(k), 1.0, 2.0};
  EXPECT_TRUE(fill_gaps(markers, GapPolicy{}, {"Other"}).interpolated.empty());
}

// walking5's markers are all in view only in frames 464-913 (1-based; found with py-c3d), and slicing
// keeps exactly that span.
TEST(MarkerSetGaps, Walking5VisibleSpan) {
  const C3dFile file = read_c3d(reference_file("c3d/walking5.c3d"));
  const FrameSpan span = visible_frames(file.markers);
  EXPECT_EQ(span.first_frame, 463u);
  EXPECT_EQ(span.frame_count, 450u);
  MarkerSet visible = file.markers.slice(span.first_frame, span.frame_count);
  const GapReport report = fill_gaps(visible, GapPolicy{});
  EXPECT_TRUE(report.interpolated.empty());
  EXPECT_TRUE(report.edges.empty());
  EXPECT_NEAR(visible.time_s.front(), 463.0 / 250.0, 1e-12);
}

// validate() catches a reader bug or a hand-built set whose times stall.
TEST(MarkerSetGaps, ValidateRejectsStalledTime) {
  MarkerSet markers = ramp(3, {});
  markers.time_s[2] = markers.time_s[1];
  expect_input_error([&] { validate(markers); }, "ramp.trc", "frame 3: time 0.01 s does not increase");
}

}  // namespace
}  // namespace gait::capture
