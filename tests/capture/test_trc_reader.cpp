// The .trc reader (host/capture/src/trc_reader.cpp) on OpenSim's subject01_walk1.trc, checked against the
// numbers in the file's text, and on small hand-written files for each malformed-input error.

#include <gtest/gtest.h>

#include <cmath>

#include "capture_test_support.hpp"
#include "gait/capture/trc_reader.hpp"

namespace gait::capture {
namespace {

using test::expect_input_error;
using test::reference_file;

constexpr double kMetresPerMm = 1e-3;
// The file prints six decimals of a millimetre; parsing and scaling add only rounding.
constexpr double kTolerance_m = 1e-12;

const MarkerSet& walk() {
  static const MarkerSet markers = read_trc(reference_file("opensim/subject01_walk1.trc"));
  return markers;
}

// The header's counts and rate, and the 0-2.5 s span, come through (reference notes §1.2).
TEST(TrcReader, Subject01HeaderFacts) {
  const MarkerSet& markers = walk();
  EXPECT_EQ(markers.marker_count(), 41u);
  EXPECT_EQ(markers.frame_count(), 151u);
  EXPECT_DOUBLE_EQ(markers.rate_hz, 60.0);
  EXPECT_DOUBLE_EQ(markers.time_s.front(), 0.0);
  EXPECT_DOUBLE_EQ(markers.time_s.back(), 2.5);
  EXPECT_EQ(markers.marker_names.front(), "R.ASIS");
  EXPECT_EQ(markers.marker_names.back(), "Top.Head");
  ASSERT_TRUE(markers.find_marker("R.Heel"));
  EXPECT_EQ(*markers.find_marker("R.Heel"), 15u);  // the 16th name on the names line
}

// Values of the first and last rows, as printed in the file (mm), come out in metres.
TEST(TrcReader, Subject01ValuesInMetres) {
  const MarkerSet& markers = walk();
  // Row 1: "1  0.000000  617.247620  1055.275020  170.781980 ..." (R.ASIS).
  const Point3_m& r_asis = markers.marker("R.ASIS", "the test")[0];
  EXPECT_NEAR(r_asis[0], 617.247620 * kMetresPerMm, kTolerance_m);
  EXPECT_NEAR(r_asis[1], 1055.275020 * kMetresPerMm, kTolerance_m);
  EXPECT_NEAR(r_asis[2], 170.781980 * kMetresPerMm, kTolerance_m);
  // Row 151 ends "... 614.139710  1776.270510  23.298670" (Top.Head).
  const Point3_m& head = markers.marker("Top.Head", "the test")[150];
  EXPECT_NEAR(head[0], 614.139710 * kMetresPerMm, kTolerance_m);
  EXPECT_NEAR(head[1], 1776.270510 * kMetresPerMm, kTolerance_m);
  EXPECT_NEAR(head[2], 23.298670 * kMetresPerMm, kTolerance_m);
  for (const auto& trajectory : markers.positions_m)
    for (const Point3_m& point_m : trajectory) ASSERT_TRUE(is_visible(point_m));  // the file has no gaps
}

// A small valid file with `rows` data rows (two markers), used to build the malformed variants.
std::string small_trc(const std::string& units = "mm", const std::string& rows = "1\t0.00\t1\t2\t3\t4\t5\t6\n2\t0.01\t7\t8\t9\t10\t11\t12\n",
                      int frames = 2, int markers = 2) {
  return "PathFileType\t4\t(X/Y/Z)\tsmall.trc\n"
         "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n"
         "100\t100\t" + std::to_string(frames) + "\t" + std::to_string(markers) + "\t" + units + "\n"
         "Frame#\tTime\tHeel\t\t\tToe\t\t\n"
         "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n"
         "\n" + rows;
}

// Metres and centimetres files are scaled by their own unit, not assumed to be millimetres.
TEST(TrcReader, UnitsFollowTheHeader) {
  EXPECT_DOUBLE_EQ(parse_trc(small_trc("m"), "m.trc").positions_m[1][1][2], 12.0);
  EXPECT_DOUBLE_EQ(parse_trc(small_trc("cm"), "cm.trc").positions_m[1][1][2], 0.12);
  EXPECT_DOUBLE_EQ(parse_trc(small_trc("mm"), "mm.trc").positions_m[1][1][2], 0.012);
}

// An empty X/Y/Z triple is a gap (NaN), not zero.
TEST(TrcReader, EmptyCellsAreGaps) {
  const MarkerSet markers = parse_trc(small_trc("mm", "1\t0.00\t1\t2\t3\t\t\t\n2\t0.01\t7\t8\t9\t10\t11\t12\n"), "gap.trc");
  EXPECT_FALSE(is_visible(markers.positions_m[1][0]));
  EXPECT_TRUE(is_visible(markers.positions_m[1][1]));
}

// Units other than mm, cm, m are refused by name.
TEST(TrcReader, UnknownUnitsAreRejected) {
  expect_input_error([] { parse_trc(small_trc("inches"), "u.trc"); }, "u.trc", "unknown units 'inches'");
}

// Fewer rows than NumFrames means the file was cut.
TEST(TrcReader, TruncatedFileIsRejected) {
  expect_input_error([] { parse_trc(small_trc("mm", "1\t0.00\t1\t2\t3\t4\t5\t6\n"), "t.trc"); }, "t.trc",
                     "truncated: NumFrames is 2 but 1 data rows follow");
  expect_input_error([] { parse_trc("PathFileType\t4\n", "h.trc"); }, "h.trc", "truncated: the header needs 5 lines");
}

// A row without every marker's three columns names the line and the expected count.
TEST(TrcReader, MissingColumnsAreRejected) {
  expect_input_error([] { parse_trc(small_trc("mm", "1\t0.00\t1\t2\t3\t4\t5\t6\n2\t0.01\t7\t8\t9\t10\n"), "c.trc"); }, "c.trc",
                     "line 8: has 6 columns, expected 8");
}

// A marker with only some of its coordinates is a broken row, not a gap.
TEST(TrcReader, PartialSampleIsRejected) {
  expect_input_error([] { parse_trc(small_trc("mm", "1\t0.00\t1\t2\t3\t4\t\t6\n2\t0.01\t7\t8\t9\t10\t11\t12\n"), "p.trc"); }, "p.trc",
                     "line 7: marker 'Toe' has only some of X, Y, Z");
}

// NumMarkers must match the names line, so a missing marker is caught before the data.
TEST(TrcReader, MissingMarkerNameIsRejected) {
  expect_input_error([] { parse_trc(small_trc("mm", "", 0, 3), "n.trc"); }, "n.trc", "NumMarkers is 3 but 2 marker names follow");
}

// Time that stalls or goes back is refused at its line.
TEST(TrcReader, TimeMustIncrease) {
  expect_input_error([] { parse_trc(small_trc("mm", "1\t0.01\t1\t2\t3\t4\t5\t6\n2\t0.01\t7\t8\t9\t10\t11\t12\n"), "time.trc"); },
                     "time.trc", "line 8: time 0.01 s does not increase");
}

// A cell that is not a number names the marker.
TEST(TrcReader, BadNumberIsRejected) {
  expect_input_error([] { parse_trc(small_trc("mm", "1\t0.00\t1\t2\t3\t4\t5\tx6\n2\t0.01\t7\t8\t9\t10\t11\t12\n"), "b.trc"); }, "b.trc",
                     "marker 'Toe': 'x6' is not a number");
}

// A file of another kind is named as such.
TEST(TrcReader, NotATrcFile) {
  expect_input_error([] { parse_trc("Coordinates\nversion=1\nnRows=1\nnColumns=2\nendheader\n", "ik.mot"); }, "ik.mot", "not a .trc file");
}

}  // namespace
}  // namespace gait::capture
