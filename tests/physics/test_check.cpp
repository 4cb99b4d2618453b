// The open-loop check's verdicts, from the library and from `gaitc check`: a table that holds the
// standing pose stands; limp servos or an unplugged knee make the robot fall; today's compiled walks get
// their honest verdict (they fall); the figures are deterministic; bad tables are refused in one line.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <unistd.h>

#include "gait/common/file_io.hpp"
#include "gait/physics/check.hpp"
#include "gait/physics/sweep.hpp"
#include "gait/table/writer.hpp"
#include "physics_test_support.hpp"

namespace {

namespace fs = std::filesystem;
using gait::physics::CheckOptions;
using gait::physics::run_open_loop_check;

// A looping table that holds the zero pose (legs straight, arms hanging) for `period_us`.
gait::table::Table standing_table(const gait::robot::Robot& robot, std::uint32_t period_us = 1'000'000) {
  gait::table::Key key;
  key.q_rad.assign(robot.servos.channels.size(), 0.0);
  key.qd_rad_s.assign(robot.servos.channels.size(), 0.0);
  auto image = gait::table::write_looping_table({key}, period_us, robot.servos, {8000, "stand"});
  return gait::table::Table(std::move(image), "stand.gtbl");
}

struct Output {
  int status = 0;
  std::string text;
};
Output run(const std::string& command) {
  Output out;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  char buffer[4096];
  while (std::size_t n = fread(buffer, 1, sizeof buffer, pipe)) out.text.append(buffer, n);
  const int status = pclose(pipe);
  out.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

class CheckCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("gait-check-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

// The standing pose, held by powered servos through the whole check (settle, READY, 60 strides of 1 s,
// hold): it does not fall, barely moves and no foot slips.
TEST(PhysicsCheck, StandingTableStandsForAMinute) {
  const auto& robot = physics_test::bioloid();
  CheckOptions options;
  options.strides = 60;
  const auto result = run_open_loop_check(robot, standing_table(robot), options);
  EXPECT_TRUE(result.walked()) << result.fall_reason;
  EXPECT_EQ(result.strides_completed, 60.0);
  EXPECT_LT(std::abs(result.forward_m), 0.005);
  EXPECT_LT(std::abs(result.lateral_m), 0.005);
  EXPECT_LT(result.max_slip_m, 0.003);
}

// With torque off the same table ends in a fall: the check sees a collapse as a fall.
TEST(PhysicsCheck, LimpRobotFalls) {
  const auto& robot = physics_test::bioloid();
  CheckOptions options;
  options.strides = 3;
  options.torque_on = false;
  const auto result = run_open_loop_check(robot, standing_table(robot), options);
  EXPECT_TRUE(result.fell);
  EXPECT_FALSE(result.walked());
}

// An unplugged right knee servo leaves that joint limp: the robot standing on it falls.
TEST(PhysicsCheck, UnpluggedKneeServoMakesTheRobotFall) {
  const auto& robot = physics_test::bioloid();
  CheckOptions options;
  options.strides = 5;
  for (std::size_t k = 0; k < robot.servos.channels.size(); ++k)
    if (robot.servos.channels[k].dxl_id == 13) options.unplugged_channels.push_back(k);
  ASSERT_EQ(options.unplugged_channels.size(), 1u);
  // Crouched as the stock Init pose is (hip flexed more than the ankle, so the centre of mass stays over
  // the feet), so that the knee carries weight.
  gait::table::Key key;
  key.q_rad.assign(robot.servos.channels.size(), 0.0);
  key.qd_rad_s.assign(robot.servos.channels.size(), 0.0);
  for (std::size_t k = 0; k < robot.servos.channels.size(); ++k) {
    const int m = robot.coordinate_of(robot.servos.channels[k]);
    for (const auto& leg : robot.legs) {
      if (m == leg.joint[gait::robot::kHipPitch]) key.q_rad[k] = -0.7;
      if (m == leg.joint[gait::robot::kKnee]) key.q_rad[k] = 1.2;
      if (m == leg.joint[gait::robot::kAnklePitch]) key.q_rad[k] = -0.5;
    }
  }
  gait::table::Table crouch(gait::table::write_looping_table({key}, 1'000'000, robot.servos, {8000, "crouch"}),
                            "crouch.gtbl");
  const auto held = run_open_loop_check(robot, crouch, CheckOptions{});
  EXPECT_TRUE(held.walked()) << "with every servo plugged the crouch holds: " << held.fall_reason;
  const auto result = run_open_loop_check(robot, crouch, options);
  EXPECT_TRUE(result.fell);
}

// The same table and options give the same figures to the last digit.
TEST(PhysicsCheck, FiguresAreDeterministic) {
  const auto& robot = physics_test::bioloid();
  CheckOptions options;
  options.strides = 2;
  options.initial_roll_rad = 0.02;
  const auto a = run_open_loop_check(robot, standing_table(robot), options);
  const auto b = run_open_loop_check(robot, standing_table(robot), options);
  ASSERT_EQ(a.trace.size(), b.trace.size());
  for (std::size_t i = 0; i < a.trace.size(); ++i) {
    EXPECT_EQ(a.trace[i].base.translation, b.trace[i].base.translation) << i;
    EXPECT_EQ(a.trace[i].q_rad, b.trace[i].q_rad) << i;
  }
  EXPECT_EQ(a.forward_m, b.forward_m);
}

// The walks the check was built to reject (issue 13) still fall: the paper's filter alone (no double
// support, no capture margin, no posture terms: the defaults before the robust recipe) and the raw
// kinematic retarget, written past the compile's gate, both get the verdict "falls", with where and why,
// and exit status 5.
TEST_F(CheckCommand, PaperFilterAndRawRetargetFall) {
  const std::string paper_filter =
      " --double-support-s 0 --capture-margin-mm off --torso-tilt-max-deg off --capture-weight 0 --torso-weight 0";
  for (const std::string& flags : {paper_filter, std::string(" --kinematic")}) {
    const std::string table = path("walk.gtbl");
    ASSERT_EQ(run(std::string(GAITC_PROGRAM) + " compile --motion builtin" + flags + " --no-check --no-report -q -o " +
                  table).status,
              0);
    const Output out = run(std::string(GAITC_PROGRAM) + " check " + table + " --strides 5");
    EXPECT_EQ(out.status, 5) << flags << ": " << out.text;
    EXPECT_NE(out.text.find("FALLS: torso"), std::string::npos) << flags << ": " << out.text;
  }
}

// The first filtered gait that walks (issue 14), gaitc compile's defaults: the built-in walk with the
// robustness bounds (torso within 5° of upright, the capture point 5 mm inside the support, 0.2 s of
// double support) and the posture weights passes the compile's gate (the firmware in the loop) and walks
// 5 strides from standing open loop on compliant servos; the same bounds without the weights (which leave
// the gait on its bounds' edges), written past the gate, fall. Slow (a minute of filtering): labelled
// slow-filter, outside the sanitizer run.
TEST_F(CheckCommand, RobustBuiltinWalkWalksAndItsPostureWeightsMatter) {
  for (const bool weights : {true, false}) {
    const std::string table = path(weights ? "robust.gtbl" : "bounds_only.gtbl");
    const std::string flags = weights ? "" : " --capture-weight 0 --torso-weight 0 --no-check";
    ASSERT_EQ(run(std::string(GAITC_PROGRAM) + " compile --motion builtin" + flags + " --no-report -q -o " + table).status, 0)
        << flags;
    const Output out = run(std::string(GAITC_PROGRAM) + " check " + table + " --strides 5");
    if (weights) {
      EXPECT_EQ(out.status, 0) << out.text;
      EXPECT_NE(out.text.find("WALKS: 5 strides"), std::string::npos) << out.text;
    } else {
      EXPECT_EQ(out.status, 5) << out.text;
      EXPECT_NE(out.text.find("FALLS: torso"), std::string::npos) << out.text;
    }
  }
}

// A table the robot cannot play is refused with one line naming the file, exit 1, and nothing is
// simulated: a truncated table, a table that drives a servo the robot lacks, and a robot without soles.
TEST_F(CheckCommand, TablesForAnotherRobotOrTruncatedAreRefused) {
  const auto& robot = physics_test::bioloid();
  const auto table = standing_table(robot);
  std::vector<std::uint8_t> truncated(table.image().begin(), table.image().begin() + 40);
  gait::write_file_atomic(path("short.gtbl"), truncated.data(), truncated.size());
  Output out = run(std::string(GAITC_PROGRAM) + " check " + path("short.gtbl"));
  EXPECT_EQ(out.status, 1) << out.text;
  EXPECT_NE(out.text.find("short.gtbl"), std::string::npos) << out.text;
  EXPECT_EQ(std::count(out.text.begin(), out.text.end(), '\n'), 1) << out.text;

  // The same joints with ID 18 renumbered 40.
  std::string map;
  {
    std::ifstream in(GAIT_MODEL_DIR "/servo_map.csv");
    std::string line;
    while (std::getline(in, line)) map += line + "\n";
  }
  gait::write_file_atomic(path("other_map.csv"), map);
  gait::robot::Robot other = gait::robot::load_robot(GAIT_MODEL_DIR "/bioloid_typea.urdf", path("other_map.csv"));
  for (auto& channel : other.servos.channels)
    if (channel.dxl_id == 18) channel.dxl_id = 40;
  const auto foreign = standing_table(other);
  gait::write_file_atomic(path("foreign.gtbl"), foreign.image().data(), foreign.image().size());
  out = run(std::string(GAITC_PROGRAM) + " check " + path("foreign.gtbl"));
  EXPECT_EQ(out.status, 1) << out.text;
  EXPECT_NE(out.text.find("Dynamixel ID 40"), std::string::npos) << out.text;
  EXPECT_EQ(std::count(out.text.begin(), out.text.end(), '\n'), 1) << out.text;

  // A URDF whose feet have no collision boxes: the robot has no soles to stand on.
  std::string urdf;
  {
    std::ifstream in(GAIT_MODEL_DIR "/bioloid_typea.urdf");
    urdf.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  for (std::size_t at; (at = urdf.find("<collision>")) != std::string::npos;)
    urdf.erase(at, urdf.find("</collision>", at) + std::string("</collision>").size() - at);
  gait::write_file_atomic(path("no_soles.urdf"), urdf);
  gait::write_file_atomic(path("stand.gtbl"), table.image().data(), table.image().size());
  out = run(std::string(GAITC_PROGRAM) + " check " + path("stand.gtbl") + " --robot " + path("no_soles.urdf"));
  EXPECT_EQ(out.status, 1) << out.text;
  EXPECT_NE(out.text.find("no_soles.urdf"), std::string::npos) << out.text;
  EXPECT_EQ(std::count(out.text.begin(), out.text.end(), '\n'), 1) << out.text;
}

// Ground truth from the real robot: the stock RoboPlus motions walk on real Bioloid Premiums, so a twin in
// which they do not is wrong. The Init page, imported, stands for a minute; the stock forward walk's
// stride pages (ff_r_l <-> ff_l_r), imported and played with the file's compliance levels (slope 2^level:
// 128 on the shoulders, 64 on the ankles, 32 elsewhere), walk 20 strides forward.
TEST_F(CheckCommand, StockInitPageStandsAndStockWalkWalksTwentyStrides) {
  const std::string mtn = std::string(GAIT_REFERENCE_DIR) + "/data/roboplus/bio_prm_soccertypea_en.mtn";
  const std::string gaitc = GAITC_PROGRAM;
  const std::string file_compliance = " --slope 1:128,2:128,15:64,16:64,17:64,18:64";
  ASSERT_EQ(run(gaitc + " import-mtn " + mtn + " --pages 1 -o " + path("init.gtbl")).status, 0);
  Output out = run(gaitc + " check " + path("init.gtbl") + " --strides 60" + file_compliance);
  EXPECT_EQ(out.status, 0) << out.text;

  ASSERT_EQ(run(gaitc + " import-mtn " + mtn + " --pages 5,6 -o " + path("walk.gtbl")).status, 0);
  out = run(gaitc + " check " + path("walk.gtbl") + " --strides 20 --json" + file_compliance);
  EXPECT_EQ(out.status, 0) << out.text;
  EXPECT_NE(out.text.find("\"walked\": true"), std::string::npos) << out.text;
  EXPECT_NE(out.text.find("\"strides_completed\": 20"), std::string::npos) << out.text;
  const auto forward = out.text.find("\"forward_m\": ");
  ASSERT_NE(forward, std::string::npos);
  EXPECT_GT(std::stod(out.text.substr(forward + 13)), 0.5) << "20 strides of about 4 cm forward";
  // Each stance's slip is reported: two stances a stride.
  const auto slips = out.text.find("\"step_slips_mm\": [");
  ASSERT_NE(slips, std::string::npos) << out.text;
  const std::string list = out.text.substr(slips, out.text.find(']', slips) - slips);
  EXPECT_GE(std::count(list.begin(), list.end(), ','), 39) << list;
}

// Firmware in the loop: the firmware core on the POSIX board, against the simulated servos and the GS-12
// model, boots, calibrates its gyro at rest (OK), moves to the first key itself, walks the stock stride
// pages 20 strides when asked, with its default balance gains (tuned in this twin, firmware/README.md),
// and stops at READY.
TEST_F(CheckCommand, StockWalkWithTheFirmwareInTheLoopWalksAndStops) {
  const std::string mtn = std::string(GAIT_REFERENCE_DIR) + "/data/roboplus/bio_prm_soccertypea_en.mtn";
  const std::string gaitc = GAITC_PROGRAM;
  ASSERT_EQ(run(gaitc + " import-mtn " + mtn + " --pages 5,6 -o " + path("walk.gtbl")).status, 0);
  const std::string flags = " --firmware --strides 20 --json --slope 1:128,2:128,15:64,16:64,17:64,18:64";
  const Output out = run(gaitc + " check " + path("walk.gtbl") + flags);
  EXPECT_EQ(out.status, 0) << out.text;
  EXPECT_NE(out.text.find("\"walked\": true"), std::string::npos) << out.text;
  EXPECT_NE(out.text.find("\"firmware_gyro\": \"OK"), std::string::npos) << out.text;
  std::size_t at = 0;
  for (const char* state : {"BOOT", "CALIBRATE", "READY", "WALK", "STOPPING", "READY"}) {
    at = out.text.find(std::string("\"state\": \"") + state + "\"", at);
    ASSERT_NE(at, std::string::npos) << state << " missing or out of order: " << out.text;
    ++at;
  }
  EXPECT_EQ(out.text.find("FALLBACK"), std::string::npos) << out.text;
}

// A hard lateral push mid-walk knocks the robot over, and the firmware's fall detection (the gyro rates)
// fires FALLBACK before the torso passes 60 degrees; it ends in SAFE with every servo's torque off.
TEST_F(CheckCommand, HardPushMakesItFallAndTheFirmwareFallsBackInTime) {
  const std::string mtn = std::string(GAIT_REFERENCE_DIR) + "/data/roboplus/bio_prm_soccertypea_en.mtn";
  const std::string gaitc = GAITC_PROGRAM;
  ASSERT_EQ(run(gaitc + " import-mtn " + mtn + " --pages 5,6 -o " + path("walk.gtbl")).status, 0);
  const Output out = run(gaitc + " check " + path("walk.gtbl") +
                         " --firmware --strides 20 --json --slope 1:128,2:128,15:64,16:64,17:64,18:64"
                         " --push-lateral-n-s 1.0");
  EXPECT_EQ(out.status, 5) << out.text;
  EXPECT_NE(out.text.find("\"fell\": true"), std::string::npos) << out.text;
  EXPECT_NE(out.text.find("\"firmware_fell_back\": true"), std::string::npos) << out.text;
  EXPECT_NE(out.text.find("\"firmware_final_state\": \"SAFE\""), std::string::npos) << out.text;
  EXPECT_NE(out.text.find("\"torque_off_at_end\": true"), std::string::npos) << out.text;
  const auto tilt = out.text.find("\"fallback_tilt_deg\": ");
  ASSERT_NE(tilt, std::string::npos) << out.text;
  EXPECT_LT(std::stod(out.text.substr(tilt + 21)), 60.0) << out.text;
}

// A servo unplugged before the run stops answering the firmware's status polls: the firmware falls back
// (servo not answering) instead of walking, and the check fails.
TEST(PhysicsCheck, UnpluggedServoWithTheFirmwareEndsInFallback) {
  const auto& robot = physics_test::bioloid();
  CheckOptions options;
  options.firmware = true;
  options.strides = 3;
  for (std::size_t k = 0; k < robot.servos.channels.size(); ++k)
    if (robot.servos.channels[k].dxl_id == 5) options.unplugged_channels.push_back(k);  // right elbow
  const auto result = run_firmware_check(robot, standing_table(robot), options);
  EXPECT_FALSE(result.walked());
  EXPECT_TRUE(result.firmware_fell_back || result.firmware_never_walked);
  EXPECT_NE(result.fallback_causes.find("servo not answering"), std::string::npos) << result.fallback_causes;
  ASSERT_FALSE(result.firmware_states.empty());
  bool fell_back = false;
  for (const auto& state : result.firmware_states) fell_back = fell_back || state.state == "FALLBACK" || state.state == "SAFE";
  EXPECT_TRUE(fell_back);
}

// A sweep draws its worlds from the seed: the same seed gives the same worlds and verdicts, each world's
// perturbations lie inside the documented ranges, and worlds differ from one another.
TEST(PhysicsSweep, WorldsComeFromTheSeedWithinTheirRanges) {
  const auto& robot = physics_test::bioloid();
  CheckOptions check;
  check.strides = 1;
  gait::physics::SweepOptions sweep;
  sweep.worlds = 3;
  sweep.seed = 11;
  sweep.push_n_s = 0.2;
  const auto table = standing_table(robot, 500'000);
  const auto a = gait::physics::run_sweep(robot, table, check, sweep);
  const auto b = gait::physics::run_sweep(robot, table, check, sweep);
  ASSERT_EQ(a.worlds.size(), 3u);
  for (std::size_t i = 0; i < a.worlds.size(); ++i) {
    const auto& w = a.worlds[i];
    EXPECT_EQ(w.seed, 11u + i);
    EXPECT_EQ(w.verdict, b.worlds[i].verdict);
    EXPECT_EQ(w.forward_m, b.worlds[i].forward_m);
    EXPECT_GE(w.mass_scale_min, 0.9);
    EXPECT_LE(w.mass_scale_max, 1.1);
    EXPECT_GE(w.friction, 0.3);
    EXPECT_LE(w.friction, 0.8);
    EXPECT_GE(w.slope_factor, 0.5);
    EXPECT_LE(w.slope_factor, 2.0);
    EXPECT_LE(w.backlash_deg, 0.5);
    EXPECT_LE(std::abs(w.tilt_roll_deg), 2.0);
    EXPECT_LE(std::abs(w.tilt_pitch_deg), 2.0);
    EXPECT_EQ(std::abs(w.push_n_s), 0.2);
  }
  EXPECT_NE(a.worlds[0].friction, a.worlds[1].friction);
}

}  // namespace
