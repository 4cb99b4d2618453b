// The engine model against ticks worked out by hand from the notes' rules, and the table fitted to its
// schedule as the firmware's interpolator plays it.

#include <gtest/gtest.h>

#include <cstdlib>
#include <vector>

#include "gait/common/error.hpp"
#include "gait/robot/robot.hpp"
#include "gait/roboplus/action_engine.hpp"
#include "gait/table.h"
#include "gait/table/table.hpp"
#include "gait/table/tick_table.hpp"
#include "roboplus_test_support.hpp"

namespace {

using gait::roboplus::make_chain;
using gait::roboplus::play;
using gait::roboplus::Schedule;
using roboplus_test::soccer_file;

std::vector<int> goals(const Schedule& schedule, std::size_t id, std::size_t from_tick, std::size_t count) {
  std::vector<int> out;
  for (std::size_t tick = from_tick; tick < from_tick + count; ++tick) out.push_back(schedule.goal(tick, id));
  return out;
}

// Protects the timing rules: ticks = floor(32·T / round(32·rate)), accel = ctrl_inertial_force clamped
// to (ticks − 1)/2. Stock walk: ff_r_l/ff_l_r have T = 9 (0.072 s) at rate 2.0 → 288/64 = 4 ticks,
// inertial force 32 → A = 1; F_R_S rate 2.1 → speed 67: T = 9 → 4 ticks, T = 12 → 5 ticks (A = 2 from
// 5 clamped); F_R_E rate 1.5 → speed 48: T = 12 → 8 ticks, A = 5 clamped to 3.
TEST(ActionEngine, StepTimesFollowTheSpeedRateAndTheAccelClamp) {
  const Schedule walk = play(soccer_file(), make_chain(soccer_file(), {5, 6}, 1));
  ASSERT_TRUE(walk.loops);
  ASSERT_EQ(walk.steps.size(), 6u);
  EXPECT_EQ(walk.tick_count(), 24u) << "one stride: 6 steps of 4 ticks = 0.192 s";
  for (const auto& step : walk.steps) {
    EXPECT_EQ(step.ticks, 4);
    EXPECT_EQ(step.accel_ticks, 1);
    EXPECT_EQ(step.pause_ticks, 0);
  }
  const Schedule chain = play(soccer_file(), make_chain(soccer_file(), {3, 5, 6, 7}, 2));
  EXPECT_FALSE(chain.loops);
  std::vector<int> ticks, accel;
  for (const auto& step : chain.steps) {
    ticks.push_back(step.ticks);
    accel.push_back(step.accel_ticks);
  }
  EXPECT_EQ(ticks, (std::vector<int>{4, 4, 5, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 8, 8, 8}));
  EXPECT_EQ(accel, (std::vector<int>{1, 1, 2, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 3, 3, 3}));
  EXPECT_EQ(chain.tick_count(), 13u + 2 * 24u + 24u);
  EXPECT_EQ(chain.steps[3].page, 5);
  EXPECT_EQ(chain.steps[3].first_tick, 13u);
}

// Protects a pause: P units of 8 ms at rate r hold floor(32·P / round(32·r)) ticks after the step, at
// the target. Page 36 plays at rate 1.5 (speed 48) with pauses of 0.296 s = 37 units → 24 ticks.
TEST(ActionEngine, PausesHoldTheTarget) {
  const auto& page = soccer_file().page(36);
  ASSERT_DOUBLE_EQ(page.speed_rate, 1.5);
  const Schedule schedule = play(soccer_file(), make_chain(soccer_file(), {36}, 1));
  bool paused = false;
  for (std::size_t s = 0; s < schedule.steps.size(); ++s) {
    const auto& step = schedule.steps[s];
    EXPECT_EQ(step.ticks, std::max(1, 32 * page.steps[s].time_units / 48));
    EXPECT_EQ(step.pause_ticks, 32 * page.steps[s].pause_units / 48);
    for (int t = 0; t <= step.pause_ticks; ++t)
      for (std::size_t id = 1; id <= 18; ++id)
        EXPECT_EQ(schedule.goal(step.first_tick + static_cast<std::size_t>(step.ticks + t), id), page.steps[s].position[id]);
    paused = paused || step.pause_ticks == 24;
  }
  EXPECT_TRUE(paused) << "page 36 has a 0.296 s pause";
}

// Protects the per-step profile and the finish types. The right hip pitch (ID 11) in the walk loop goes
// 271 (end of ff_l_r) → 261 → 301 → 331 (ff_r_l) → 341 → 241 → 271 (ff_l_r); N = 4, A = 1.
//  step 1, 271 → 261, then up: a turn, ZERO_FINISH, from rest: v = −10 / (N − A) = −3.333 units/tick;
//          ticks 271 − v/2·… : 269.33, 266.00, 262.67, 261 → 269, 266, 263, 261;
//  step 2, 261 → 301 → 331 keeps rising: NONE_ZERO_FINISH from rest: v = 40 / (N − A/2) = 11.4286;
//          261 + 5.714 = 266.71, 278.14, 289.57, 301 → 267, 278, 290, 301, ending at v = 11.4286;
//  step 3, 301 → 331 → 341 rising: NONE_ZERO, v_in = 11.4286: v = (30 − 11.4286/2) / 3.5 = 6.9388;
//          tick 1 = 301 + (11.4286 + 6.9388)/2 = 310.18, then 317.12, 324.06, 331 → 310, 317, 324, 331.
// The right knee (ID 13) 160 → 80 → 160 in ff_l_r steps 2–3: turns, ZERO: v = −80/3: 146.67, 120, 93.33,
// 80 → 147, 120, 93, 80.
TEST(ActionEngine, StepsAccelerateCruiseAndFinishAsTheLookAheadSays) {
  const Schedule walk = play(soccer_file(), make_chain(soccer_file(), {5, 6}, 1));
  EXPECT_EQ(goals(walk, 11, 0, 13), (std::vector<int>{271, 269, 266, 263, 261, 267, 278, 290, 301, 310, 317, 324, 331}));
  EXPECT_EQ(goals(walk, 13, 16, 9), (std::vector<int>{160, 147, 120, 93, 80, 93, 120, 147, 160}));
  // The speed carried out of step 2 is the speed step 3 starts with (units per tick).
  EXPECT_NEAR(walk.velocity[8][11], 40.0 / 3.5, 1e-9);
  EXPECT_DOUBLE_EQ(walk.velocity[16][13], 0.0);
  // The loop's seam: the last tick repeats the first, position and speed.
  for (std::size_t id = 0; id < gait::roboplus::kMtnIdCount; ++id) {
    EXPECT_DOUBLE_EQ(walk.position[24][id], walk.position[0][id]);
    EXPECT_DOUBLE_EQ(walk.velocity[24][id], walk.velocity[0][id]);
  }
}

// Protects the chain rules: the run that loops through its Next links repeats, other pages play once,
// and a chain that does not loop starts and ends at rest in the pose it ends in.
TEST(ActionEngine, TheLoopingRunOfAChainRepeats) {
  EXPECT_EQ(make_chain(soccer_file(), {3, 5, 6, 7}, 3).pages, (std::vector<int>{3, 5, 6, 5, 6, 5, 6, 7}));
  EXPECT_EQ(make_chain(soccer_file(), {5, 6}, 2).pages, (std::vector<int>{5, 6, 5, 6}));
  EXPECT_TRUE(make_chain(soccer_file(), {6, 5}, 1).loops);
  EXPECT_FALSE(make_chain(soccer_file(), {5}, 1).loops);
  EXPECT_THROW(make_chain(soccer_file(), {1, 3}, 2), gait::InputError) << "nothing loops, nothing to repeat";
  EXPECT_THROW(make_chain(soccer_file(), {254}, 1), gait::InputError) << "an empty page";
  EXPECT_THROW(make_chain(soccer_file(), {256}, 1), gait::InputError);
  const Schedule chain = play(soccer_file(), make_chain(soccer_file(), {3, 5, 6, 7}, 1));
  const auto& last = soccer_file().page(7).steps.back();
  for (std::size_t id = 1; id <= 18; ++id) {
    EXPECT_EQ(chain.goal(0, id), last.position[id]);
    EXPECT_EQ(chain.goal(chain.tick_count(), id), last.position[id]);
    EXPECT_DOUBLE_EQ(chain.velocity[0][id], 0.0);
    EXPECT_DOUBLE_EQ(chain.velocity[chain.tick_count()][id], 0.0);
  }
}

// Protects the import's promise: the fitted table, played by gt_interp_sample at every 8 ms tick and
// rounded by gt_goal_position, is within the tolerance of the engine's goal, for every page of the stock
// file that has steps (played alone, from rest) and for the walk loop, at tolerances 0 and 1 unit.
TEST(ActionEngine, TheImportedTablePlaysTheEngineScheduleWithinTheTolerance) {
  const gait::robot::Robot robot = gait::robot::load_robot(GAIT_BIOLOID_URDF, GAIT_BIOLOID_SERVO_MAP);
  const auto check = [&](const std::vector<int>& pages, int tolerance) {
    const Schedule schedule = play(soccer_file(), make_chain(soccer_file(), pages, 1));
    std::vector<int> ids;
    for (const auto& channel : robot.servos.channels) ids.push_back(channel.dxl_id);
    gait::roboplus::ServoSchedule servo_schedule = gait::roboplus::for_servos(schedule, ids, "servo map");
    gait::table::TickTrajectory trajectory{gait::roboplus::kEngineTickUs, servo_schedule.units,
                                           servo_schedule.units_per_s, servo_schedule.step_end_ticks};
    const gait::table::TickTable fitted = gait::table::write_tick_table(trajectory, robot.servos, {8000, "t"}, tolerance);
    const gait::table::Table table(fitted.image, "fitted");
    ASSERT_EQ(table.view().duration_us, schedule.tick_count() * 8000u);
    int worst = 0;
    for (std::size_t tick = 0; tick <= schedule.tick_count(); ++tick) {
      const std::vector<std::int32_t> played = table.sample_q(static_cast<std::uint32_t>(tick * 8000));
      for (std::size_t j = 0; j < played.size(); ++j)
        worst = std::max(worst, std::abs(gt_goal_position(played[j]) - schedule.goal(tick, robot.servos.channels[j].dxl_id)));
    }
    EXPECT_LE(worst, tolerance) << "pages " << pages.front();
    EXPECT_EQ(worst, fitted.max_error_units);
  };
  check({5, 6}, 0);
  check({5, 6}, 1);
  check({3, 5, 6, 7}, 1);
  for (const auto& page : soccer_file().pages)
    if (!page.steps.empty()) check({page.number}, 1);
}

}  // namespace
