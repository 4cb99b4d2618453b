#pragma once
// The report directory of a filtered compile: report.json and series.csv from the filter's report
// writer, then the PNG plots and index.html from tools/plot_filter_report.py, run with the project's
// Python. Every file is written whole or not at all (a temporary file renamed over the target).

#include <filesystem>
#include <string>

#include "gait/filter/filter.hpp"

namespace gaitc {

/// The report directory gaitc writes without --report: the table path with its extension replaced by
/// ".report", beside the table (walk.gtbl -> walk.report/).
std::filesystem::path default_report_dir(const std::string& table_path);

/// The plot files tools/plot_filter_report.py writes into a report directory.
constexpr const char* kReportPlotFiles[] = {"joints.png", "torques.png", "zmp.png", "friction.png", "torso.png", "index.html"};

/// Where the plots come from: the Python interpreter and the plotting script, configured at build time
/// (GAIT_PLOT_PYTHON, GAIT_PLOT_SCRIPT in CMake) and overridden by the environment variables
/// GAITC_PYTHON and GAITC_PLOT_SCRIPT.
struct PlotTool {
  std::string python;
  std::string script;
  static PlotTool configured();
};

/// Writes the report of `result` into `dir`. The directory is created if it is missing, but not its
/// parent (so a mistyped path fails instead of growing a tree): InputError(dir, ...) if it cannot be made.
/// report.json and series.csv are always written (InputError if that fails); the plots and index.html
/// only when the plot tool runs, else one stderr line says why they were skipped and how to get them,
/// and plot files of an earlier run are removed so the directory never mixes two runs. `verbose` shows
/// the plotting command on stderr. Returns true if the plots were made.
bool write_filter_report(const std::filesystem::path& dir, const gait::filter::FilterResult& result,
                         const gait::filter::FilterOptions& options, const PlotTool& tool, bool verbose);

}  // namespace gaitc
