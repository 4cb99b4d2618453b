// gaitc import-mtn as a user runs it: the stock walk imported, then read back by info and export; bad
// inputs as one-line errors with exit 1 and no output file left behind.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "gait/common/file_io.hpp"
#include "gaitc_process.hpp"

namespace {

using gaitc_test::gaitc;
using gaitc_test::scratch_dir;
namespace fs = std::filesystem;

const std::string kStock = std::string(GAIT_REFERENCE_DIR) + "/data/roboplus/bio_prm_soccertypea_en.mtn";

// Protects the command's happy path: the walk loop and the start–walk–stop chain become tables that
// gaitc info accepts and gaitc export samples, the fit line reports the error, and the compliance CSV
// has one row per servo.
TEST(GaitcImportMtn, TheStockWalkImportsAndReadsBack) {
  const fs::path dir = scratch_dir();
  const std::string table = (dir / "walk.gtbl").string();
  const std::string csv = (dir / "compliance.csv").string();
  const auto run = gaitc({"import-mtn", kStock, "--pages", "5,6", "-o", table, "--compliance-csv", csv}, dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("6 steps, 24 ticks of 8 ms = 0.192 s"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("played goal within 1 units of the engine's (max 1,"), std::string::npos) << run.out;
  const std::string compliance = gait::read_text_file(csv);
  EXPECT_EQ(compliance.rfind("time_s,dxl_id,level,slope\n0.000,1,7,128\n", 0), 0u) << compliance;
  EXPECT_NE(compliance.find("0.000,18,6,64\n"), std::string::npos) << compliance;
  const auto info = gaitc({"info", table}, dir);
  EXPECT_EQ(info.exit_code, 0) << info.err;
  EXPECT_NE(info.out.find("tick     8000 us"), std::string::npos) << info.out;
  const auto exported = gaitc({"export", table}, dir);
  EXPECT_EQ(exported.exit_code, 0) << exported.err;
  EXPECT_EQ(std::count(exported.out.begin(), exported.out.end(), '\n'), 1 + 25) << "a header and 25 ticks";

  const auto chain = gaitc({"import-mtn", kStock, "--pages", "3,5,6,7", "--repeat", "3", "-o", table}, dir);
  ASSERT_EQ(chain.exit_code, 0) << chain.err;
  EXPECT_NE(chain.out.find("(from rest to rest)"), std::string::npos) << chain.out;
  EXPECT_NE(chain.out.find("24 steps, 109 ticks"), std::string::npos) << chain.out;
  const auto help = gaitc({"import-mtn", "--help"}, dir);
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("usage: gaitc import-mtn"), std::string::npos);
}

// Protects the bad-input rule: a missing file, a truncated page, a step with the wrong count, a page
// the file lacks and a chain too long for a table are each one line on stderr, exit 1, no table.
TEST(GaitcImportMtn, BadInputsAreOneLineErrorsAndWriteNothing) {
  const fs::path dir = scratch_dir();
  const std::string text = gait::read_text_file(kStock);
  const std::string truncated = (dir / "truncated.mtn").string();
  gait::write_file_atomic(truncated, text.substr(0, text.find("page_end")));
  const std::string bad_step = (dir / "bad_step.mtn").string();
  std::string short_step = text;
  short_step.replace(short_step.find(" 0.000 1.000"), 12, " 1.000");
  gait::write_file_atomic(bad_step, short_step);
  const std::string output = (dir / "out.gtbl").string();
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"import-mtn", (dir / "missing.mtn").string(), "--pages", "5,6", "-o", output}, "missing.mtn: cannot read"},
      {{"import-mtn", truncated, "--pages", "1", "-o", output}, "truncated.mtn: line 9: the file ends inside page 1 (no page_end)"},
      {{"import-mtn", bad_step, "--pages", "1", "-o", output}, "bad_step.mtn: line 9: step= has 27 values"},
      {{"import-mtn", kStock, "--pages", "5,6,250", "-o", output}, "page 250 ('') has no steps"},
      {{"import-mtn", kStock, "--pages", "5,6", "--repeat", "40", "-o", output}, "more than a gait table"},
  };
  for (const Case& c : cases) {
    const auto run = gaitc(c.args, dir);
    EXPECT_EQ(run.exit_code, 1) << c.message << ": " << run.err;
    ASSERT_EQ(run.err_lines().size(), 1u) << run.err;
    EXPECT_EQ(run.err.rfind("gaitc: error: ", 0), 0u) << run.err;
    EXPECT_NE(run.err.find(c.message), std::string::npos) << run.err;
    EXPECT_FALSE(fs::exists(output)) << c.message;
  }
  // A malformed option is a usage error (exit 2), also with nothing written.
  const auto bad_list = gaitc({"import-mtn", kStock, "--pages", "5,x", "-o", output}, dir);
  EXPECT_EQ(bad_list.exit_code, 2) << bad_list.err;
  EXPECT_FALSE(fs::exists(output));
}

}  // namespace
