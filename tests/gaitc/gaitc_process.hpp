// Runs the gaitc program as a user does, for the command-line tests: a scratch folder per test and the
// exit code, stdout and stderr of one run. GAITC_PATH and GAIT_TEST_WORK_DIR come from tests/gaitc/CMakeLists.txt.
#pragma once

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "gait/common/file_io.hpp"
#include "gait/common/text.hpp"
#include "../common/scratch_dir.hpp"

namespace gaitc_test {

namespace fs = std::filesystem;

struct GaitcRun {
  int exit_code = -1;
  std::string out;
  std::string err;
  std::vector<std::string> err_lines() const {
    std::vector<std::string> lines;
    for (std::string_view line : gait::split_lines(err)) lines.emplace_back(line);
    return lines;
  }
};

using gait_test::scratch_dir;

// An environment variable set for one gaitc run only.
struct EnvVar {
  std::string name;
  std::string value;
};

// Runs gaitc with `args` (and `env` added to its environment), its stdout and stderr captured through
// files in `dir`.
inline GaitcRun gaitc(const std::vector<std::string>& args, const fs::path& dir, const std::vector<EnvVar>& env = {}) {
  const std::string out_path = (dir / "gaitc.stdout").string();
  const std::string err_path = (dir / "gaitc.stderr").string();
  std::vector<std::string> argv_strings = {GAITC_PATH};
  argv_strings.insert(argv_strings.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& arg : argv_strings) argv.push_back(arg.data());
  argv.push_back(nullptr);
  const pid_t child = ::fork();
  if (child == 0) {
    const int out_fd = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err_fd = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(out_fd, STDOUT_FILENO);
    ::dup2(err_fd, STDERR_FILENO);
    for (const EnvVar& var : env) ::setenv(var.name.c_str(), var.value.c_str(), 1);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  GaitcRun run;
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.out = gait::read_text_file(out_path);
  run.err = gait::read_text_file(err_path);
  fs::remove(out_path);
  fs::remove(err_path);
  return run;
}

// `gaitc compile` options for the paper's filter alone: no double support, no capture margin, no posture
// terms (the walking recipe's defaults off). It compiles in about a second where the defaults take about a
// minute, and its gait falls in the physics check: for the tests of the command line's behaviour that need
// a filtered table but not one that walks (with --no-check, or expecting the gate to reject it).
inline const std::vector<std::string> kPaperFilter = {"--double-support-s", "0",   "--capture-margin-mm", "off",
                                                      "--torso-tilt-max-deg", "off", "--capture-weight",    "0",
                                                      "--torso-weight",       "0"};

// `args` followed by `more`.
inline std::vector<std::string> joined(std::vector<std::string> args, const std::vector<std::string>& more) {
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

}  // namespace gaitc_test
