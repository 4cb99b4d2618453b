#include "filter_report.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string_view>
#include <system_error>
#include <vector>

#include "gait/common/error.hpp"
#include "gait/common/file_io.hpp"

namespace gaitc {
namespace {

namespace fs = std::filesystem;

// The child's exit status when exec fails: the shell's "command not found".
constexpr int kExecFailedExit = 127;
// tools/plot_filter_report.py exits with this when its Python has no matplotlib.
constexpr int kNoMatplotlibExit = 3;
// What to do when the plots cannot be made, in the one line that says so.
constexpr const char* kHowToPlot =
    "run tools/install-deps to make the project's .venv, or set GAITC_PYTHON to a Python with matplotlib";

struct ChildRun {
  int exit_code = -1;  // -1: killed by a signal
  std::string output;  // stdout and stderr together
};

// Runs argv[0] (searched in PATH like a shell does) with argv, its stdout and stderr captured. No shell
// sits in between, so paths with spaces or quotes pass unchanged.
ChildRun run_child(const std::vector<std::string>& args) {
  int pipe_fds[2];
  if (::pipe(pipe_fds) != 0) throw std::system_error(errno, std::generic_category(), "pipe");
  std::vector<std::string> strings = args;
  std::vector<char*> argv;
  for (std::string& s : strings) argv.push_back(s.data());
  argv.push_back(nullptr);
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t child = ::fork();
  if (child < 0) {
    const int fork_errno = errno;
    ::close(pipe_fds[0]);
    ::close(pipe_fds[1]);
    throw std::system_error(fork_errno, std::generic_category(), "fork");
  }
  if (child == 0) {
    ::dup2(pipe_fds[1], STDOUT_FILENO);
    ::dup2(pipe_fds[1], STDERR_FILENO);
    ::close(pipe_fds[0]);
    ::close(pipe_fds[1]);
    ::execvp(argv[0], argv.data());
    ::_exit(kExecFailedExit);
  }
  ::close(pipe_fds[1]);
  ChildRun run;
  char buffer[4096];
  for (;;) {
    const ssize_t n = ::read(pipe_fds[0], buffer, sizeof buffer);
    if (n > 0) {
      run.output.append(buffer, static_cast<std::size_t>(n));
    } else if (n == 0 || errno != EINTR) {
      break;
    }
  }
  ::close(pipe_fds[0]);
  int status = 0;
  while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

// The last non-empty line of a program's output (a Python traceback ends with the exception).
std::string last_line(std::string_view text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r' || text.back() == ' ')) text.remove_suffix(1);
  const std::size_t start = text.rfind('\n');
  return std::string(start == std::string_view::npos ? text : text.substr(start + 1));
}

// Plot files of an earlier run would describe another gait than the report.json beside them.
void remove_stale_plots(const fs::path& dir) {
  std::error_code ignored;
  for (const char* name : kReportPlotFiles) fs::remove(dir / name, ignored);
}

std::string environment_or(const char* name, const char* fallback) {
  const char* value = std::getenv(name);
  return value != nullptr && *value != '\0' ? std::string(value) : std::string(fallback);
}

}  // namespace

fs::path default_report_dir(const std::string& table_path) {
  fs::path dir(table_path);
  dir.replace_extension(".report");
  return dir;
}

PlotTool PlotTool::configured() {
  return PlotTool{environment_or("GAITC_PYTHON", GAITC_DEFAULT_PYTHON),
                  environment_or("GAITC_PLOT_SCRIPT", GAITC_DEFAULT_PLOT_SCRIPT)};
}

bool write_filter_report(const fs::path& dir, const gait::filter::FilterResult& result,
                         const gait::filter::FilterOptions& options, const gait::robot::Robot& robot,
                         const CheckRun* check, const PlotTool& tool, bool verbose) {
  std::error_code error;
  fs::create_directory(dir, error);
  if (error) throw gait::InputError(dir.string(), "cannot create the report directory: " + error.message());
  if (!fs::is_directory(dir)) throw gait::InputError(dir.string(), "cannot create the report directory: it is a file");
  gait::write_file_atomic((dir / "report.json").string(),
                          gait::filter::reportJson(result, options, [&](gait::JsonWriter& json) {
                            write_check_json(json, robot, check);
                          }));
  gait::write_file_atomic((dir / "series.csv").string(), gait::filter::seriesCsv(result));
  std::string kept = dir.string() + " has report.json and series.csv";
  if (check != nullptr) {
    gait::write_file_atomic((dir / kCheckSeriesFile).string(), check_series_csv(robot, result, *check));
    gait::write_file_atomic((dir / kCheckFramesFile).string(), check_frames_csv(robot, *check));
    kept = dir.string() + " has report.json, series.csv, " + kCheckSeriesFile + " and " + kCheckFramesFile;
  } else {
    // The check of an earlier compile would be read as this table's.
    std::error_code ignored;
    for (const char* name : kCheckReportFiles) fs::remove(dir / name, ignored);
  }

  if (!fs::is_regular_file(tool.script)) {
    remove_stale_plots(dir);
    std::fprintf(stderr, "gaitc: plots skipped: no plot script %s (set GAITC_PLOT_SCRIPT to tools/plot_filter_report.py); %s\n",
                 tool.script.c_str(), kept.c_str());
    return false;
  }
  if (verbose) std::fprintf(stderr, "gaitc: plotting: %s %s %s\n", tool.python.c_str(), tool.script.c_str(), dir.c_str());
  const ChildRun run = run_child({tool.python, tool.script, dir.string()});
  if (run.exit_code == 0) return true;
  remove_stale_plots(dir);
  if (run.exit_code == kExecFailedExit) {
    std::fprintf(stderr, "gaitc: plots skipped: cannot run %s (%s); %s\n", tool.python.c_str(), kHowToPlot, kept.c_str());
  } else if (run.exit_code == kNoMatplotlibExit) {
    std::fprintf(stderr, "gaitc: plots skipped: %s has no matplotlib (%s); %s\n", tool.python.c_str(), kHowToPlot,
                 kept.c_str());
  } else {
    const std::string how = run.exit_code < 0 ? "was killed" : "exited " + std::to_string(run.exit_code);
    std::fprintf(stderr, "gaitc: warning: plots failed: %s %s: %s; %s\n", tool.script.c_str(), how.c_str(),
                 last_line(run.output).c_str(), kept.c_str());
  }
  return false;
}

}  // namespace gaitc
