#pragma once
// The report directory of a filtered compile: report.json and series.csv from the filter's report
// writer, then the PNG plots and index.html from tools/plot_filter_report.py, run with the project's
// Python. Every file is written whole or not at all (a temporary file renamed over the target).

#include <filesystem>
#include <string>

#include "check_report.hpp"
#include "gait/filter/filter.hpp"

namespace gaitc {

/// The report directory gaitc writes without --report: the table path with its extension replaced by
/// ".report", beside the table (walk.gtbl -> walk.report/).
std::filesystem::path default_report_dir(const std::string& table_path);

/// The plot files tools/plot_filter_report.py writes into a report directory: the filter's five, the
/// physics check's two and its animation (only with a check), and the page showing them.
constexpr const char* kReportPlotFiles[] = {"joints.png", "torques.png", "zmp.png", "friction.png", "torso.png",
                                            "zmp_check.png", "torques_check.png", "walk.gif", "index.html"};
/// The files of a report that only a physics check makes: removed when a compile runs none, so that a
/// report directory never shows an earlier table's check.
constexpr const char* kCheckReportFiles[] = {kCheckSeriesFile, kCheckFramesFile, "zmp_check.png", "torques_check.png",
                                             "walk.gif"};
/// How many of them are plots without a check and with one (index.html aside).
constexpr int kFilterPlotCount = 5;
constexpr int kCheckPlotCount = 2;

/// Where the plots come from: the Python interpreter and the plotting script, configured at build time
/// (GAIT_PLOT_PYTHON, GAIT_PLOT_SCRIPT in CMake) and overridden by the environment variables
/// GAITC_PYTHON and GAITC_PLOT_SCRIPT.
struct PlotTool {
  std::string python;
  std::string script;
  static PlotTool configured();
};

/// Writes the report of `result` into `dir`, with the physics check `check` of its table when there is one
/// (report.json's "physics_check", check_series.csv and check_frames.csv; without one, "physics_check" is
/// null and the check's files of an earlier run are removed). The directory is created if it is missing, but not its
/// parent (so a mistyped path fails instead of growing a tree): InputError(dir, ...) if it cannot be made.
/// report.json and series.csv are always written (InputError if that fails); the plots and index.html
/// only when the plot tool runs, else one stderr line says why they were skipped and how to get them,
/// and plot files of an earlier run are removed so the directory never mixes two runs. `verbose` shows
/// the plotting command on stderr. Returns true if the plots were made.
bool write_filter_report(const std::filesystem::path& dir, const gait::filter::FilterResult& result,
                         const gait::filter::FilterOptions& options, const gait::robot::Robot& robot,
                         const CheckRun* check, const PlotTool& tool, bool verbose);

}  // namespace gaitc
