// End to end: the built-in walk compiled by the real gaitc program, loaded into the flash bank of the
// firmware core running on the POSIX board, streaming to the simulated AX-12A bus. What the servos are
// told at every tick must be what the host's reference interpolation of the table says, and what
// `gaitc export` prints: the table is the contract, and host and firmware read it the same way.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "app.h"
#include "bioloid.h"
#include "board_posix.h"
#include "firmware_test_support.h"
#include "gait/simbus/bus.hpp"
#include "gait/table.h"

namespace {

namespace fs = std::filesystem;

// Periods of the walk to play: more than two, so the loop seam is crossed twice.
constexpr double kPeriodsToPlay = 2.5;

// Wires the firmware's Dynamixel port to the simulated bus: what the firmware sends is fed to the bus,
// and the bus's status replies come back as received bytes.
struct BusLink {
  gait::simbus::Bus bus;
  std::deque<uint8_t> replies;

  static void tx(void *ctx, const uint8_t *bytes, size_t length) {
    auto *link = static_cast<BusLink *>(ctx);
    for (const auto &status : link->bus.feed(bytes, length))
      link->replies.insert(link->replies.end(), status.bytes.begin(), status.bytes.end());
  }
  static size_t rx(void *ctx, uint8_t *out, size_t capacity) {
    auto *link = static_cast<BusLink *>(ctx);
    size_t n = 0;
    for (; n < capacity && !link->replies.empty(); ++n) {
      out[n] = link->replies.front();
      link->replies.pop_front();
    }
    return n;
  }
};

std::string run(const std::string &command) {
  std::string output;
  FILE *pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return "popen failed";
  char buffer[4096];
  while (size_t n = fread(buffer, 1, sizeof buffer, pipe)) output.append(buffer, n);
  int status = pclose(pipe);
  if (status != 0) output = "exit status " + std::to_string(status) + ": " + output;
  else output.clear();
  return output;
}

std::vector<uint8_t> read_file(const fs::path &path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The `<joint>_units` columns of a `gaitc export` CSV, one row per sample, in the table's joint order.
std::vector<std::vector<double>> read_export_units(const fs::path &path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<size_t> unit_columns;
  {
    std::stringstream header(line);
    std::string name;
    for (size_t column = 0; std::getline(header, name, ','); ++column) {
      const std::string suffix = "_units";
      if (name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
        unit_columns.push_back(column);
    }
  }
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream row(line);
    std::string cell;
    while (std::getline(row, cell, ',')) cells.push_back(cell);
    std::vector<double> units;
    for (size_t column : unit_columns) units.push_back(std::stod(cells.at(column)));
    rows.push_back(units);
  }
  return rows;
}

class BuiltinWalkEndToEnd : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("gait-e2e-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    table_path_ = dir_ / "builtin.gtbl";
#ifndef GAIT_SANITIZER_BUILD
    const std::string recipe;  // gaitc compile's defaults: the table the demo writes
#else
    // The default recipe's filter takes many minutes in the sanitizers' Debug build; the table is the
    // contract here, so the paper's filter (seconds) serves, written past the physics check's gate.
    const std::string recipe =
        " --double-support-s 0 --capture-margin-mm off --torso-tilt-max-deg off --capture-weight 0 --torso-weight 0"
        " --no-check";
#endif
    ASSERT_EQ(run(std::string(GAITC_PROGRAM) + " compile --motion builtin" + recipe + " -o " + table_path_.string()), "");
    image_ = read_file(table_path_);
    ASSERT_EQ(gt_table_open(&table_, image_.data(), image_.size()), GT_OK);
    board_posix_reset();
    board_posix_set_dxl_hooks(BusLink::tx, BusLink::rx, &link_);
  }
  void TearDown() override {
    board_posix_reset();
    fs::remove_all(dir_);
  }

  fs::path dir_, table_path_;
  std::vector<uint8_t> image_;
  gt_table_t table_{};
  BusLink link_;
};

// At every control tick of a walk the firmware sends one SYNC_WRITE, and afterwards every servo's Goal
// Position equals the host's interpolation of the table at that frame's time, across the loop seam.
TEST_F(BuiltinWalkEndToEnd, ServoGoalsEqualTheHostInterpolationAtEveryTick) {
  ASSERT_TRUE(board_posix_set_table(image_.data(), image_.size()));
  board_init();
  app_config_t config{true, 0, false, bioloid_robot};
  app_t app;
  app_init(&app, &config);
  ASSERT_EQ(app.tick_us, table_.tick_us);
  ASSERT_TRUE(board_tick_start(app.tick_us));

  const uint32_t ticks = static_cast<uint32_t>(kPeriodsToPlay * table_.duration_us / table_.tick_us);
  size_t frames_checked = 0;
  for (uint32_t tick = 0; tick < ticks; ++tick) {
    uint32_t elapsed = board_tick_wait();
    ASSERT_EQ(elapsed, 1u);
    size_t before = link_.bus.sync_write_count();
    app_tick(&app, elapsed);
    link_.bus.step(table_.tick_us);
    size_t after = link_.bus.sync_write_count();
    if (frames_checked > 0) ASSERT_EQ(after, before + 1) << "tick " << tick << ": a walking tick sends one frame";
    if (after == before) continue;
    // Frame n of the walk plays the table at n ticks.
    const uint32_t frame_index = static_cast<uint32_t>(after - 1);
    const uint32_t t_us = (frame_index * table_.tick_us) % table_.duration_us;
    const std::vector<uint16_t> expected = fwtest::reference_goals(image_, t_us);
    for (uint8_t j = 0; j < table_.joint_count; ++j) {
      auto goal = link_.bus.goal_position(table_.dxl_id[j]);
      ASSERT_TRUE(goal.has_value()) << "no servo with ID " << int(table_.dxl_id[j]);
      ASSERT_EQ(*goal, expected[j]) << "frame " << frame_index << " (t = " << t_us << " us), ID "
                                    << int(table_.dxl_id[j]);
    }
    ++frames_checked;
  }
  EXPECT_EQ(app.state, APP_STATE_WALK);
  // The host's own export of the table, sampled at the control rate, names the same goals: frame n of the
  // first period is export row n rounded to a servo unit.
  const fs::path export_path = dir_ / "builtin.csv";
  const double rate_hz = 1e6 / table_.tick_us;
  ASSERT_EQ(run(std::string(GAITC_PROGRAM) + " export " + table_path_.string() + " --format csv --rate " +
                std::to_string(rate_hz) + " -o " + export_path.string()),
            "");
  const auto exported = read_export_units(export_path);
  const uint32_t frames_per_period = table_.duration_us / table_.tick_us;
  ASSERT_GE(exported.size(), frames_per_period);
  for (uint32_t n = 0; n < frames_per_period; ++n) {
    ASSERT_EQ(exported[n].size(), table_.joint_count);
    const std::vector<uint16_t> played = fwtest::reference_goals(image_, n * table_.tick_us);
    for (uint8_t j = 0; j < table_.joint_count; ++j)
      ASSERT_EQ(static_cast<uint16_t>(std::floor(exported[n][j] + 0.5)), played[j]) << "export row " << n;
  }
  EXPECT_GE(frames_checked, ticks - 2) << "the walk starts within two ticks of boot";
  EXPECT_EQ(link_.bus.bad_checksum_count(), 0u);
}

}  // namespace
