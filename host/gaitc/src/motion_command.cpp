// gaitc motion: what a motion file holds, and the stride compile would take from it.

#include <algorithm>
#include <cstdio>

#include "arguments.hpp"
#include "capture_summary.hpp"
#include "commands.hpp"
#include "console.hpp"
#include "gait/common/angles.hpp"
#include "gait/common/error.hpp"
#include "gait/motion/builtin_walk.hpp"
#include "gait/motion/mot_reader.hpp"
#include "gait/motion/stride.hpp"

namespace gaitc {
namespace {

const char* const kHelp =
    "usage: gaitc motion [--bvh-unit-m M] FILE|builtin\n"
    "\n"
    "Summarises an OpenSim .mot file (frames, rate, every column's range) and the stride that compile\n"
    "takes from it: the period and phase found by the left/right half-stride fit, and the fit residual\n"
    "of each leg coordinate. For 'builtin', summarises the built-in walk and its provenance.\n"
    "For marker files (.trc, .c3d) and BVH skeletons (.bvh): frames, rate, markers, gaps, and the heel\n"
    "strikes, toe offs, strides and treadmill found from the foot markers.\n"
    "\n"
    "  --bvh-unit-m M  metres per BVH length unit (default 1; CMU conversions: 0.056444)\n";

void print_recording(const gait::motion::Motion& recording) {
  std::printf("motion   %s: OpenSim motion file\n", recording.source.c_str());
  std::printf("frames   %zu at %.1f Hz, t = %.3f .. %.3f s (%.3f s)\n", recording.frame_count(), recording.mean_rate_hz(),
              recording.time_s.front(), recording.time_s.back(), recording.duration_s());
  std::printf("columns  %zu besides time\n\n", recording.column_names.size());
  std::printf("%-24s %10s %10s  %s\n", "column", "min", "max", "unit");
  for (std::size_t c = 0; c < recording.column_names.size(); ++c) {
    const auto [low, high] = std::minmax_element(recording.columns[c].begin(), recording.columns[c].end());
    const bool angle = recording.column_units[c] == gait::motion::CoordinateUnit::kRadian;
    std::printf("%-24s %10.3f %10.3f  %s\n", recording.column_names[c].c_str(), angle ? gait::deg_from_rad(*low) : *low,
                angle ? gait::deg_from_rad(*high) : *high, angle ? "deg" : "m");
  }
  std::printf("\n");
}

void print_cycle(const gait::motion::GaitCycle& cycle, bool extracted) {
  if (extracted) {
    std::printf("stride   %.4f s, from the left/right half-stride fit over %.3f .. %.3f s\n", cycle.period_s,
                gait::motion::kStrideSearchMinS, gait::motion::kStrideSearchMaxS);
    std::printf("phase 0  t = %.4f s: %s\n", cycle.phase0_source_time_s, cycle.phase0_event.c_str());
  } else {
    std::printf("motion   %s: %s\n", cycle.source.c_str(), cycle.provenance.c_str());
    std::printf("stride   %.4f s, phase 0 = %s (t = %.4f s of the recording)\n", cycle.period_s,
                cycle.phase0_event.c_str(), cycle.phase0_source_time_s);
  }
  std::printf("model    %zu harmonics; left leg = right leg half a stride later; %zu samples per stride\n\n",
              cycle.harmonic_count(), cycle.frames_per_stride());
  std::printf("%-16s %-7s %12s %9s %9s %9s\n", "coordinate", "fit", "rms res deg", "mean deg", "min deg", "max deg");
  const gait::motion::Motion stride = cycle.sample();
  for (const gait::motion::CycleCoordinate& coordinate : cycle.coordinates) {
    const std::vector<double>& right =
        stride.column(gait::motion::side_column(coordinate.name, gait::motion::Side::kRight), "of the sampled cycle");
    const auto [low, high] = std::minmax_element(right.begin(), right.end());
    std::printf("%-16s %-7s %12.3f %9.2f %9.2f %9.2f\n", coordinate.name.c_str(),
                std::string(gait::motion::fit_name(coordinate.fit)).c_str(), gait::deg_from_rad(coordinate.rms_residual_rad),
                gait::deg_from_rad(coordinate.series.mean_rad), gait::deg_from_rad(*low), gait::deg_from_rad(*high));
  }
}

}  // namespace

int run_motion(const std::vector<std::string>& args) {
  const Arguments arguments("motion", args, {{"--bvh-unit-m", "", true}});
  if (arguments.help()) {
    std::fputs(kHelp, stdout);
    return kExitOk;
  }
  const std::string motion_spec = arguments.single_positional("FILE|builtin");
  if (motion_spec == gait::motion::kBuiltinMotionName) {
    print_cycle(gait::motion::builtin_walk(), false);
    return kExitOk;
  }
  if (is_capture_file(motion_spec)) {
    print_capture_summary(motion_spec, arguments.positive_number("--bvh-unit-m").value_or(1.0));
    return kExitOk;
  }
  const gait::motion::Motion recording = gait::motion::read_mot(motion_spec);
  print_recording(recording);
  // A valid .mot need not be a walk: then there is no stride to report, and that is not an error here.
  try {
    print_cycle(gait::motion::extract_stride(recording, terminal_progress()), true);
  } catch (const gait::InputError& error) {
    std::printf("stride   none: %s\n", error.problem().c_str());
  }
  return kExitOk;
}

}  // namespace gaitc
