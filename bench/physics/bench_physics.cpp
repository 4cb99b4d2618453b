// Benchmark of the physics check (not a test): simulated seconds per wall second of the open-loop check
// (gait/physics/check.hpp) on two runs, each repeated and reported as the median, with thread CPU time
// beside wall time (on a machine other jobs share, wall time measures them too):
//  1. standing: a table holding the zero pose, 10 s simulated (no settle, READY or hold);
//  2. the stock forward walk: pages 5,6 of the stock RoboPlus file imported as `gaitc import-mtn` does,
//     20 strides with the file's compliance, as README's `gaitc check` example runs it;
//  3. the same walk with the firmware in the loop (`gaitc check --firmware`, the balance gains README
//     uses), boot and gyro calibration included.
// Usage: bench_physics [runs] [solver_iterations] (default 5 runs, WorldParameters' iterations). Goals (issue
// 13): >= 50x real time open loop, >= 20x with the firmware in the loop.
#include <time.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "gait/physics/check.hpp"
#include "gait/roboplus/action_engine.hpp"
#include "gait/roboplus/mtn.hpp"
#include "gait/robot/robot.hpp"
#include "gait/table/table.hpp"
#include "gait/table/tick_table.hpp"
#include "gait/table/writer.hpp"

namespace {

constexpr double kGoalRealTime = 50.0;          // issue 13, open loop
constexpr double kGoalRealTimeFirmware = 20.0;  // issue 13, firmware in the loop
constexpr int kDefaultRuns = 5;
constexpr std::uint32_t kStandPeriodUs = 1'000'000;
constexpr int kStandStrides = 10;
constexpr int kWalkStrides = 20;

double thread_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// A looping table that holds the zero pose.
gait::table::Table standing_table(const gait::robot::Robot& robot) {
  gait::table::Key key;
  key.q_rad.assign(robot.servos.channels.size(), 0.0);
  key.qd_rad_s.assign(robot.servos.channels.size(), 0.0);
  return gait::table::Table(gait::table::write_looping_table({key}, kStandPeriodUs, robot.servos, {8000, "stand"}),
                            "stand.gtbl");
}

// The stock forward walk's stride pages, as `gaitc import-mtn FILE --pages 5,6` writes them.
gait::table::Table stock_walk_table(const gait::robot::Robot& robot) {
  const std::string path = GAIT_REFERENCE_DIR "/data/roboplus/bio_prm_soccertypea_en.mtn";
  const gait::roboplus::MtnFile file = gait::roboplus::read_mtn(path);
  const gait::roboplus::Schedule schedule = gait::roboplus::play(file, gait::roboplus::make_chain(file, {5, 6}, 1));
  std::vector<int> ids;
  for (const auto& channel : robot.servos.channels) ids.push_back(channel.dxl_id);
  gait::roboplus::ServoSchedule servos = gait::roboplus::for_servos(schedule, ids, robot.servos.source);
  gait::table::TickTrajectory trajectory;
  trajectory.tick_us = gait::roboplus::kEngineTickUs;
  trajectory.units = std::move(servos.units);
  trajectory.units_per_s = std::move(servos.units_per_s);
  trajectory.anchor_ticks = std::move(servos.step_end_ticks);
  gait::table::TableHeader header;
  header.tick_us = static_cast<std::uint16_t>(gait::roboplus::kEngineTickUs);
  header.name = "mtn 5,6";
  return gait::table::Table(gait::table::write_tick_table(trajectory, robot.servos, header, 1).image, "walk.gtbl");
}

struct Case {
  const char* name;
  const gait::table::Table* table;
  gait::physics::CheckOptions options;
  double goal;
};

}  // namespace

int main(int argc, char** argv) {
  const int runs = argc > 1 ? std::max(1, std::atoi(argv[1])) : kDefaultRuns;
  gait::physics::WorldParameters world;
  if (argc > 2) world.solver_iterations = std::max(1, std::atoi(argv[2]));
  const gait::robot::Robot robot = gait::robot::load_robot(GAIT_BIOLOID_URDF, GAIT_BIOLOID_SERVO_MAP);
  const gait::table::Table stand = standing_table(robot);
  const gait::table::Table walk = stock_walk_table(robot);

  std::vector<Case> cases;
  {
    gait::physics::CheckOptions options;
    options.world = world;
    options.settle_s = options.ready_pause_s = options.hold_after_s = 0.0;
    options.strides = kStandStrides;
    cases.push_back({"standing, 10 s", &stand, options, kGoalRealTime});
  }
  {
    gait::physics::CheckOptions options;  // README: --strides 20 --slope 1:128,2:128,15:64,16:64,17:64,18:64
    options.world = world;
    options.strides = kWalkStrides;
    options.compliance_slope_by_id = {{1, 128}, {2, 128}, {15, 64}, {16, 64}, {17, 64}, {18, 64}};
    cases.push_back({"stock walk, 20 strides", &walk, options, kGoalRealTime});
    options.firmware = true;  // README: ... --firmware (the firmware's default balance gains)
    cases.push_back({"stock walk, 20 strides, firmware in the loop", &walk, options, kGoalRealTimeFirmware});
  }

  std::printf("physics check, %d runs each, median (min-max); step %u us, %d solver iterations\n\n", runs,
              cases[0].options.world.step_us, cases[0].options.world.solver_iterations);
  std::printf("| run | simulated | wall | CPU | x real time (wall) | x real time (CPU) | goal | verdict (forward, lateral, heading) |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (const Case& c : cases) {
    std::vector<double> wall, cpu;
    gait::physics::CheckResult result;
    for (int r = 0; r < runs; ++r) {
      const double c0 = thread_cpu_s();
      const auto t0 = std::chrono::steady_clock::now();
      result = gait::physics::run_check(robot, *c.table, c.options);
      wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      cpu.push_back(thread_cpu_s() - c0);
    }
    const double sim = result.simulated_s;
    std::printf("| %s | %.2f s | %.3f s (%.3f-%.3f) | %.3f s | %.1fx | %.1fx | %.0fx | %s, %.0f strides, %.4f m, %.4f m, %.2f deg |\n",
                c.name, sim, median(wall), *std::min_element(wall.begin(), wall.end()),
                *std::max_element(wall.begin(), wall.end()), median(cpu), sim / median(wall), sim / median(cpu),
                c.goal, result.walked() ? "walks" : "FAILS", result.strides_completed, result.forward_m, result.lateral_m,
                result.heading_drift_rad * 180.0 / 3.14159265358979323846);
  }
  return 0;
}
