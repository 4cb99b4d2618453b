#pragma once
// The physics check's part of a compile: its one-line verdict (gaitc check prints the same), and what it
// adds to the filter report: the verdict and figures in report.json, the trace-derived series beside the
// filter's plan (check_series.csv) and the link positions of the simulated walk (check_frames.csv), from
// which tools/plot_filter_report.py draws zmp_check.png, torques_check.png and walk.gif.

#include <string>

#include "gait/common/json.hpp"
#include "gait/filter/filter.hpp"
#include "gait/physics/check.hpp"
#include "gait/robot/robot.hpp"

namespace gaitc {

/// ROBOTIS's AX-12A page: "Stable motions are possible with robots designed for loads with 1/5 or less of
/// the stall torque" (../shared/reference/cm530-and-dynamixel.md §7): the steady-load line of the plots.
constexpr double kSteadyLoadShareOfStall = 0.2;
/// The animation's frame rate (every tenth sample of the 125 Hz trace): enough to see a step and a fall,
/// few enough frames that walk.gif stays small and quick to draw for a walk of several strides.
constexpr double kFrameRateHz = 12.5;
/// At most this many rows in check_series.csv: the trace is decimated to fit (125 Hz covers 40 s).
constexpr std::size_t kSeriesRowsMax = 5000;

/// The files the check adds to a report directory.
constexpr const char* kCheckSeriesFile = "check_series.csv";
constexpr const char* kCheckFramesFile = "check_frames.csv";

/// The verdict in one line: "FALLS: torso tilted 50 deg backward at 0.42 s into the walk, after 0 of 5
/// strides", "SLIPS: ..." or "WALKS: 5 strides".
std::string check_verdict_text(const gait::physics::CheckResult& result, const gait::physics::CheckOptions& options);

/// A run of the check with what it was run with, for the report.
struct CheckRun {
  gait::physics::CheckOptions options;
  gait::physics::CheckResult result;
};

/// report.json's "physics_check" member: the verdict, the figures, per servo the peak torque and tracking
/// error, the stall and steady-load torques, the soles' size, and the stick figure's points (names and
/// parents, the columns of check_frames.csv). `run` null (no check): null.
void write_check_json(gait::JsonWriter& json, const gait::robot::Robot& robot, const CheckRun* run);

/// check_series.csv: per trace sample (125 Hz, decimated to kSeriesRowsMax rows), the walk time, the
/// planned support, the measured ZMP and the planned one (the filter's, at the same time of the stride)
/// in the world and in the planned stance sole's frame, both soles' placement on the floor, the centre
/// of mass, floor force and tilt, and per leg joint the torque in the physics and the filter's planned
/// torque. Before the walk starts (READY) and after it (the hold) the planned cells are empty.
std::string check_series_csv(const gait::robot::Robot& robot, const gait::filter::FilterResult& filter,
                             const CheckRun& run);

/// check_frames.csv: at kFrameRateHz, the world position of every stick-figure point (each body's
/// origin, the fixed links' origins, each sole's heel and toe) from the trace's torso pose and joint
/// angles through the description's forward kinematics.
std::string check_frames_csv(const gait::robot::Robot& robot, const CheckRun& run);

}  // namespace gaitc
