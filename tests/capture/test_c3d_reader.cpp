// The C3D reader (host/capture/src/c3d_reader.cpp) on OpenSim's walking5.c3d, checked value by value against
// py-c3d (c3d_oracle.py, run first as a ctest fixture), and on small files written by capture_test_support.hpp.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "capture_test_support.hpp"
#include "gait/capture/c3d_reader.hpp"
#include "gait/common/file_io.hpp"

namespace gait::capture {
namespace {

using test::expect_input_error;
using test::make_c3d;
using test::reference_file;
using test::SyntheticC3d;

constexpr double kMetresPerMm = 1e-3;
// Both routes decode the same 32-bit floats; only the mm → m product may round differently.
constexpr double kPointTolerance_m = 1e-12;
constexpr double kAnalogTolerance = 1e-9;

const std::string& walking5_path() {
  static const std::string path = reference_file("c3d/walking5.c3d");
  return path;
}
const C3dFile& walking5() {
  static const C3dFile file = read_c3d(walking5_path());
  return file;
}

struct Oracle {
  std::size_t points = 0, frames = 0, first_frame = 0, analog_channels = 0, force_plates = 0;
  double rate_hz = 0.0, analog_rate_hz = 0.0;
  std::string units;
  std::vector<std::string> labels;
  struct Point { std::size_t frame, marker; bool seen; double x, y, z; };
  std::vector<Point> samples;
  struct Analog { std::size_t channel, sample; double value; };
  std::vector<Analog> analog;
};

const Oracle& oracle() {
  static const Oracle parsed = [] {
    Oracle o;
    std::ifstream in(GAIT_C3D_ORACLE_FILE);
    EXPECT_TRUE(in.good()) << GAIT_C3D_ORACLE_FILE << " is missing: run the capture.c3d_oracle fixture (ctest does)";
    std::string line;
    while (std::getline(in, line)) {
      std::istringstream fields(line);
      std::string kind;
      fields >> kind;
      if (kind == "meta") {
        fields >> o.points >> o.rate_hz >> o.frames >> o.first_frame >> o.analog_channels >> o.analog_rate_hz >> o.force_plates >> o.units;
      } else if (kind == "label") {
        std::size_t index = 0;
        std::string name;
        fields >> index >> name;
        o.labels.push_back(name);
      } else if (kind == "point" || kind == "gap") {
        Oracle::Point p{0, 0, kind == "point", 0.0, 0.0, 0.0};
        fields >> p.frame >> p.marker;
        if (p.seen) fields >> p.x >> p.y >> p.z;
        o.samples.push_back(p);
      } else if (kind == "analog") {
        Oracle::Analog a{};
        fields >> a.channel >> a.sample >> a.value;
        o.analog.push_back(a);
      }
    }
    return o;
  }();
  return parsed;
}

// The header and parameter facts (counts, rates, units, labels) agree with py-c3d and the reference notes.
TEST(C3dReader, Walking5MetadataMatchesPyC3d) {
  const C3dFile& file = walking5();
  const Oracle& o = oracle();
  EXPECT_EQ(file.markers.marker_count(), 40u);
  EXPECT_EQ(file.markers.frame_count(), 1103u);
  EXPECT_DOUBLE_EQ(file.markers.rate_hz, 250.0);
  EXPECT_EQ(file.point_units, "mm");
  EXPECT_TRUE(file.float_format);
  EXPECT_EQ(file.force_plate_count, 2u);
  EXPECT_EQ(file.analog.labels.size(), 12u);
  EXPECT_DOUBLE_EQ(file.analog.rate_hz, 2000.0);
  EXPECT_EQ(file.analog.labels.front(), "Fx1");
  EXPECT_EQ(file.analog.labels.back(), "Mz2");

  EXPECT_EQ(file.markers.marker_count(), o.points);
  EXPECT_EQ(file.markers.frame_count(), o.frames);
  EXPECT_EQ(file.first_frame, o.first_frame);
  EXPECT_DOUBLE_EQ(file.markers.rate_hz, o.rate_hz);
  EXPECT_EQ(file.analog.labels.size(), o.analog_channels);
  EXPECT_DOUBLE_EQ(file.analog.rate_hz, o.analog_rate_hz);
  EXPECT_EQ(file.force_plate_count, o.force_plates);
  EXPECT_EQ(file.point_units, o.units);
  EXPECT_EQ(file.markers.marker_names, o.labels);
}

// Every sampled point (seen or not) equals py-c3d's decoding, converted from mm to metres.
TEST(C3dReader, Walking5PointsMatchPyC3d) {
  const C3dFile& file = walking5();
  const Oracle& o = oracle();
  ASSERT_GT(o.samples.size(), 1000u);
  std::size_t seen = 0;
  for (const Oracle::Point& p : o.samples) {
    const Point3_m& point_m = file.markers.positions_m.at(p.marker).at(p.frame);
    ASSERT_EQ(is_visible(point_m), p.seen) << "frame " << p.frame << " marker " << p.marker;
    if (!p.seen) continue;
    ++seen;
    EXPECT_NEAR(point_m[0], p.x * kMetresPerMm, kPointTolerance_m);
    EXPECT_NEAR(point_m[1], p.y * kMetresPerMm, kPointTolerance_m);
    EXPECT_NEAR(point_m[2], p.z * kMetresPerMm, kPointTolerance_m);
  }
  EXPECT_GT(seen, 100u);
}

// Analog samples come out after ANALOG:OFFSET, SCALE and GEN_SCALE exactly as py-c3d applies them.
TEST(C3dReader, Walking5AnalogMatchesPyC3d) {
  const C3dFile& file = walking5();
  const Oracle& o = oracle();
  ASSERT_FALSE(o.analog.empty());
  for (const Oracle::Analog& a : o.analog) EXPECT_NEAR(file.analog.samples.at(a.channel).at(a.sample), a.value, kAnalogTolerance);
  EXPECT_EQ(file.analog.samples.front().size(), file.markers.frame_count() * 8u);  // 2000 Hz / 250 Hz
}

// Frame times follow the header's first frame and POINT:RATE: frame k is at k / 250 s.
TEST(C3dReader, Walking5TimesFollowTheRate) {
  const MarkerSet& markers = walking5().markers;
  EXPECT_DOUBLE_EQ(markers.time_s.front(), 0.0);
  EXPECT_NEAR(markers.time_s.back(), 1102.0 / 250.0, 1e-12);
}

// Integer frames are counts of POINT:SCALE, and a negative residual word marks a gap.
TEST(C3dReader, IntegerFramesAreScaledAndGapsAreNaN) {
  SyntheticC3d spec;
  spec.labels = {"HEEL", "TOE"};
  spec.scale = 0.1f;
  spec.frames = {{{{100.0f, -50.0f, 12.3f, 2.0f}}, {{1.0f, 2.0f, 3.0f, -1.0f}}},
                 {{{200.0f, -60.0f, 12.4f, 2.0f}}, {{4.0f, 5.0f, 6.0f, 2.0f}}}};
  const C3dFile file = parse_c3d(make_c3d(spec), "int.c3d");
  EXPECT_FALSE(file.float_format);
  ASSERT_EQ(file.markers.marker_names, (std::vector<std::string>{"HEEL", "TOE"}));
  ASSERT_EQ(file.markers.frame_count(), 2u);
  // 12.3 mm is stored as 123 counts of 0.1 mm. The scale is a 32-bit float (0.1 + 1.5e-9), so values
  // carry its relative error of 1.5e-8.
  constexpr double kScaleTolerance_m = 1e-8;
  EXPECT_NEAR(file.markers.positions_m[0][0][2], 0.0123, kScaleTolerance_m);
  EXPECT_NEAR(file.markers.positions_m[0][1][0], 0.2, kScaleTolerance_m);
  EXPECT_FALSE(is_visible(file.markers.positions_m[1][0]));
  EXPECT_NEAR(file.markers.positions_m[1][1][1], 0.005, kScaleTolerance_m);
  EXPECT_NEAR(file.markers.time_s[1], 0.01, 1e-12);
}

// Float frames (negative POINT:SCALE) are read as they are, in POINT:UNITS; metres need no conversion.
TEST(C3dReader, FloatFramesInMetres) {
  SyntheticC3d spec;
  spec.labels = {"A"};
  spec.scale = -0.01f;
  spec.units = "m";
  spec.frames = {{{{0.25f, 0.5f, 1.0f, 0.0f}}}};
  const C3dFile file = parse_c3d(make_c3d(spec), "float.c3d");
  EXPECT_TRUE(file.float_format);
  EXPECT_DOUBLE_EQ(file.markers.positions_m[0][0][0], 0.25);
  EXPECT_DOUBLE_EQ(file.markers.positions_m[0][0][2], 1.0);
}

SyntheticC3d one_point_file() {
  SyntheticC3d spec;
  spec.labels = {"A"};
  spec.frames = {{{{1.0f, 2.0f, 3.0f, 1.0f}}}, {{{1.0f, 2.0f, 3.0f, 1.0f}}}};
  return spec;
}

// A file cut inside its frames names the frames it needed and the bytes it has.
TEST(C3dReader, TruncatedFramesAreRejected) {
  std::vector<std::uint8_t> bytes = read_binary_file(walking5_path());
  bytes.resize(bytes.size() / 2);
  expect_input_error([&] { parse_c3d(bytes, "cut.c3d"); }, "cut.c3d", "truncated: 1103 frames need");
}

// A file shorter than its header block is truncated, not read past its end.
TEST(C3dReader, TruncatedHeaderIsRejected) {
  const std::vector<std::uint8_t> bytes(100, 0);
  expect_input_error([&] { parse_c3d(bytes, "tiny.c3d"); }, "tiny.c3d", "truncated: the header block");
}

// Without the 0x50 key byte the file is not a C3D file.
TEST(C3dReader, MissingKeyIsRejected) {
  std::vector<std::uint8_t> bytes = make_c3d(one_point_file());
  bytes[1] = 0;
  expect_input_error([&] { parse_c3d(bytes, "x.c3d"); }, "x.c3d", "not a C3D file");
}

// DEC and MIPS files are refused by name rather than decoded as garbage.
TEST(C3dReader, NonIntelProcessorsAreRejected) {
  SyntheticC3d spec = one_point_file();
  spec.processor = 85;
  expect_input_error([&] { parse_c3d(make_c3d(spec), "dec.c3d"); }, "dec.c3d", "DEC (VAX floats) processor; only Intel");
  spec.processor = 86;
  expect_input_error([&] { parse_c3d(make_c3d(spec), "sgi.c3d"); }, "sgi.c3d", "MIPS (big-endian) processor");
  spec.processor = 7;
  expect_input_error([&] { parse_c3d(make_c3d(spec), "odd.c3d"); }, "odd.c3d", "unknown processor type 7");
}

// POINT:UNITS other than mm, cm or m cannot be converted to metres.
TEST(C3dReader, UnknownUnitsAreRejected) {
  SyntheticC3d spec = one_point_file();
  spec.units = "in";
  expect_input_error([&] { parse_c3d(make_c3d(spec), "inch.c3d"); }, "inch.c3d", "unknown POINT:UNITS 'in'");
}

// Fewer labels than points is a broken parameter section, not a set of nameless markers.
TEST(C3dReader, MissingLabelsAreRejected) {
  SyntheticC3d spec = one_point_file();
  std::vector<std::uint8_t> bytes = make_c3d(spec);
  bytes[2] = 2;  // the header now claims two points: POINT:USED says one, but it is read first
  // POINT:USED is the authority; make it claim two as well (its value byte follows "USED", link, type, dims).
  const std::string used = "USED";
  const auto at = std::search(bytes.begin() + 512, bytes.begin() + 1024, used.begin(), used.end());
  ASSERT_NE(at, bytes.begin() + 1024);
  *(at + static_cast<std::ptrdiff_t>(used.size()) + 4) = 2;
  expect_input_error([&] { parse_c3d(bytes, "labels.c3d"); }, "labels.c3d", "POINT:LABELS names 1 of the 2 points");
}

// The reader reports a missing file through the shared error type, naming the path.
TEST(C3dReader, MissingFileNamesThePath) {
  expect_input_error([] { read_c3d("/nonexistent/walk.c3d"); }, "/nonexistent/walk.c3d", "cannot read");
}

}  // namespace
}  // namespace gait::capture
