#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "gait/common/file_io.hpp"
#include "gait/common/text.hpp"
#include "gait/table/table.hpp"
#include "gaitc_process.hpp"

namespace {

namespace fs = std::filesystem;

constexpr int kExitInputError = 1;
constexpr int kExitUsage = 2;

using gaitc_test::gaitc;
using gaitc_test::GaitcRun;
using gaitc_test::scratch_dir;

std::string walk_ik_path() { return std::string(GAIT_REFERENCE_DIR) + "/data/opensim/subject01_walk1_ik.mot"; }

// The files in `dir`: after a failed run there must be none, not even a temporary one.
std::vector<std::string> files_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename().string());
  return names;
}

// A failed run: the given exit code, exactly one stderr line, starting "gaitc: error: <prefix>".
void expect_one_line_error(const GaitcRun& run, int exit_code, const std::string& prefix) {
  EXPECT_EQ(run.exit_code, exit_code) << run.err;
  const std::vector<std::string> lines = run.err_lines();
  ASSERT_EQ(lines.size(), 1u) << run.err;
  EXPECT_EQ(lines.front().rfind("gaitc: error: " + prefix, 0), 0u) << lines.front();
}

void write_text(const fs::path& path, const std::string& text) { gait::write_file_atomic(path.string(), text); }

}  // namespace

// Every subcommand, and gaitc itself, answers --help with its usage on stdout and exit 0.
TEST(GaitcCli, HasHelpOnEverySubcommand) {
  const fs::path dir = scratch_dir();
  const GaitcRun top = gaitc({"--help"}, dir);
  EXPECT_EQ(top.exit_code, 0);
  EXPECT_EQ(top.out.rfind("usage: gaitc <command>", 0), 0u);
  for (const char* command : {"compile", "info", "export", "motion"}) {
    const GaitcRun run = gaitc({command, "--help"}, dir);
    EXPECT_EQ(run.exit_code, 0) << command;
    EXPECT_EQ(run.out.rfind(std::string("usage: gaitc ") + command, 0), 0u) << run.out;
    EXPECT_TRUE(run.err.empty()) << run.err;
  }
}

// The demo: the built-in walk compiles with every default into a valid table, the summary shows the
// stride, the table size and every joint, and a second run writes the same bytes.
TEST(GaitcCli, CompilesTheBuiltinWalkReproducibly) {
#ifdef GAIT_SANITIZER_BUILD
  GTEST_SKIP() << "the default compile runs the dynamics filter, about 10 minutes per run in the sanitizer "
                  "build; the host build runs this test, and KinematicCompileIsDeterministic runs here";
#endif
  const fs::path dir = scratch_dir();
  const fs::path table_path = dir / "builtin.gtbl";
  const GaitcRun run = gaitc({"compile", "--motion", "builtin", "-o", table_path.string()}, dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const gait::table::Table table = gait::table::Table::read(table_path.string());
  EXPECT_EQ(table.view().joint_count, 18u);
  EXPECT_NE(run.out.find("stride   "), std::string::npos);
  EXPECT_NE(run.out.find(std::to_string(table.image().size()) + " bytes"), std::string::npos);
  for (const char* joint : {"r_shoulder_swing_joint", "r_knee_joint", "l_ankle_lateral_joint"})
    EXPECT_NE(run.out.find(joint), std::string::npos) << joint;
  EXPECT_EQ(files_in(dir), std::vector<std::string>{"builtin.gtbl"});

  ASSERT_EQ(gaitc({"compile", "--motion", "builtin", "-q", "-o", (dir / "again.gtbl").string()}, dir).exit_code, 0);
  EXPECT_EQ(gait::read_binary_file((dir / "again.gtbl").string()), table.image());
}

// The kinematic path alone (retarget, spline, keys) is deterministic too, and its summary gives the
// stride rule and each joint's source coordinate.
TEST(GaitcCli, KinematicCompileIsDeterministic) {
  const fs::path dir = scratch_dir();
  const GaitcRun first = gaitc({"compile", "--kinematic", "--motion", "builtin", "-o", (dir / "a.gtbl").string()}, dir);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  EXPECT_NE(first.out.find("-knee_angle_r"), std::string::npos) << first.out;
  ASSERT_EQ(gaitc({"compile", "--kinematic", "--motion", "builtin", "-q", "-o", (dir / "b.gtbl").string()}, dir).exit_code, 0);
  EXPECT_EQ(gait::read_binary_file((dir / "a.gtbl").string()), gait::read_binary_file((dir / "b.gtbl").string()));
}

// A real OpenSim recording compiles too, and the summary reports the stride found in it.
TEST(GaitcCli, CompilesAnOpenSimRecording) {
  const fs::path dir = scratch_dir();
  const GaitcRun run = gaitc({"compile", "--kinematic", "--motion", walk_ik_path(), "-o", (dir / "walk.gtbl").string()}, dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("found in the data"), std::string::npos) << run.out;
  EXPECT_NO_THROW(gait::table::Table::read((dir / "walk.gtbl").string()));
}

// A missing motion file: exit 1, one line naming it, and no table written.
TEST(GaitcCli, MissingMotionFileIsOneLineAndWritesNothing) {
  const fs::path dir = scratch_dir();
  const std::string missing = (dir / "nowhere.mot").string();
  const GaitcRun run = gaitc({"compile", "--motion", missing, "-o", (dir / "out.gtbl").string()}, dir);
  expect_one_line_error(run, kExitInputError, missing + ": cannot read: No such file or directory");
  EXPECT_TRUE(files_in(dir).empty());
}

// A malformed motion file: exit 1, one line naming the file and the line, and no table written.
TEST(GaitcCli, MalformedMotionFileIsOneLineAndWritesNothing) {
  const fs::path dir = scratch_dir();
  std::string text = gait::read_text_file(walk_ik_path());
  text.resize(text.size() / 2);  // cut mid-row
  const fs::path motion = dir / "cut.mot";
  write_text(motion, text);
  const GaitcRun run = gaitc({"compile", "--motion", motion.string(), "-o", (dir / "out.gtbl").string()}, dir);
  expect_one_line_error(run, kExitInputError, motion.string() + ": line ");
  EXPECT_EQ(files_in(dir), std::vector<std::string>{"cut.mot"});
}

// A broken URDF: exit 1, one line naming it (urdfdom's own log is not printed), and no table written.
TEST(GaitcCli, BrokenUrdfIsOneLineAndWritesNothing) {
  const fs::path dir = scratch_dir();
  const fs::path urdf = dir / "broken.urdf";
  write_text(urdf, "<robot name=\"x\"><link name=\"a\">");
  const GaitcRun run =
      gaitc({"compile", "--kinematic", "--motion", "builtin", "--robot", urdf.string(), "-o", (dir / "out.gtbl").string()}, dir);
  expect_one_line_error(run, kExitInputError, urdf.string() + ": not a valid URDF");
  EXPECT_EQ(files_in(dir), std::vector<std::string>{"broken.urdf"});
}

// A failed compile leaves an existing table as it was: outputs are replaced whole or not at all.
TEST(GaitcCli, FailedCompileKeepsTheOldTable) {
  const fs::path dir = scratch_dir();
  const fs::path table = dir / "walk.gtbl";
  ASSERT_EQ(gaitc({"compile", "--kinematic", "--motion", "builtin", "-q", "-o", table.string()}, dir).exit_code, 0);
  const std::vector<std::uint8_t> before = gait::read_binary_file(table.string());
  const GaitcRun run = gaitc({"compile", "--motion", (dir / "none.mot").string(), "-o", table.string()}, dir);
  EXPECT_EQ(run.exit_code, kExitInputError);
  EXPECT_EQ(gait::read_binary_file(table.string()), before);
  EXPECT_EQ(files_in(dir), std::vector<std::string>{"walk.gtbl"});
}

// An output folder that does not exist is an error naming the output.
TEST(GaitcCli, UnwritableOutputIsOneLine) {
  const fs::path dir = scratch_dir();
  const std::string output = (dir / "no" / "such" / "dir.gtbl").string();
  expect_one_line_error(gaitc({"compile", "--kinematic", "--motion", "builtin", "-o", output}, dir), kExitInputError,
                        output + ": cannot write: No such file or directory");
}

// info checks a table as the firmware does; a damaged one is exit 1 with the file and the reason.
TEST(GaitcCli, InfoShowsAGoodTableAndRejectsADamagedOne) {
  const fs::path dir = scratch_dir();
  const fs::path table = dir / "walk.gtbl";
  ASSERT_EQ(gaitc({"compile", "--kinematic", "--motion", "builtin", "-q", "-o", table.string()}, dir).exit_code, 0);
  const GaitcRun good = gaitc({"info", table.string()}, dir);
  EXPECT_EQ(good.exit_code, 0) << good.err;
  EXPECT_NE(good.out.find("valid gait table"), std::string::npos);
  std::vector<std::uint8_t> bytes = gait::read_binary_file(table.string());
  bytes[100] ^= 0x40;
  gait::write_file_atomic(table.string(), bytes.data(), bytes.size());
  expect_one_line_error(gaitc({"info", table.string()}, dir), kExitInputError,
                        table.string() + ": not a valid gait table: CRC-32 mismatch");
}

// export writes the same CSV to a file as to stdout; from a bad table it writes no file at all.
TEST(GaitcCli, ExportsToAFileOrNothing) {
  const fs::path dir = scratch_dir();
  const fs::path table = dir / "walk.gtbl";
  ASSERT_EQ(gaitc({"compile", "--kinematic", "--motion", "builtin", "-q", "-o", table.string()}, dir).exit_code, 0);
  const GaitcRun to_stdout = gaitc({"export", table.string(), "--format", "csv", "--rate", "50"}, dir);
  ASSERT_EQ(to_stdout.exit_code, 0) << to_stdout.err;
  EXPECT_EQ(to_stdout.out.rfind("t_s,r_shoulder_swing_joint_rad,r_shoulder_swing_joint_units,", 0), 0u);
  const fs::path csv = dir / "walk.csv";
  ASSERT_EQ(gaitc({"export", table.string(), "--rate", "50", "-o", csv.string()}, dir).exit_code, 0);
  EXPECT_EQ(gait::read_text_file(csv.string()), to_stdout.out);

  const fs::path junk = dir / "junk.gtbl";
  write_text(junk, "not a table at all, but long enough to hold a header of sixty-four bytes......");
  const fs::path junk_csv = dir / "junk.csv";
  expect_one_line_error(gaitc({"export", junk.string(), "--rate", "50", "-o", junk_csv.string()}, dir), kExitInputError,
                        junk.string() + ": not a valid gait table: not a gait table (bad magic)");
  EXPECT_FALSE(fs::exists(junk_csv));
}

// motion summarises a recording: its frames and the stride found in it.
TEST(GaitcCli, SummarisesAMotion) {
  const fs::path dir = scratch_dir();
  const GaitcRun run = gaitc({"motion", walk_ik_path()}, dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("frames   73 at 60.0 Hz"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("stride   1.23"), std::string::npos) << run.out;
  const GaitcRun builtin = gaitc({"motion", "builtin"}, dir);
  EXPECT_EQ(builtin.exit_code, 0);
  EXPECT_NE(builtin.out.find("Delp et al. 2007"), std::string::npos);
}

// Command-line mistakes are exit 2 with one line that points at --help.
TEST(GaitcCli, UsageErrorsAreExitTwo) {
  const fs::path dir = scratch_dir();
  expect_one_line_error(gaitc({"compile", "--motion", "builtin", "--bogus", "-o", "x"}, dir), kExitUsage,
                        "compile: unknown option '--bogus' (see 'gaitc compile --help')");
  expect_one_line_error(gaitc({"compile", "-o", "x.gtbl"}, dir), kExitUsage, "compile: missing --motion");
  expect_one_line_error(gaitc({"compile", "--kinematic", "--motion", "builtin", "--keys", "many", "-o", "x.gtbl"}, dir),
                        kExitUsage,
                        "--keys: expected an integer in 0..65535, found 'many'");
  expect_one_line_error(gaitc({"frobnicate"}, dir), kExitUsage, "unknown command 'frobnicate'");
  EXPECT_TRUE(files_in(dir).empty());
}
