#include "gait/roboplus/action_engine.hpp"

#include <cmath>
#include <string>

#include "gait/common/error.hpp"
#include "gait/common/text.hpp"

namespace gait::roboplus {
namespace {

// The Action engine's speed and accel bytes are "32 = normal".
constexpr int kNormalSpeed = 32;

struct StepRef {
  const MtnPage* page = nullptr;
  std::size_t step = 0;
  const MtnStep& data() const { return page->steps[step]; }
};

struct Timing {
  int ticks = 1;
  int accel = 0;
  int pause = 0;
};

Timing timing_of(const MtnPage& page, const MtnStep& step) {
  const int speed = std::max(1, static_cast<int>(std::lround(kNormalSpeed * page.speed_rate)));
  Timing timing;
  timing.ticks = std::max(1, kNormalSpeed * step.time_units / speed);
  timing.pause = kNormalSpeed * step.pause_units / speed;
  timing.accel = page.inertial_force;
  if (timing.ticks <= 2 * timing.accel) timing.accel = (timing.ticks - 1) / 2;
  return timing;
}

// One joint's path through one step: speed ramps v_in -> v_main over A ticks, holds, and (ZERO_FINISH)
// ramps to 0 over the last A ticks; t in ticks from the step's start.
struct StepPath {
  double start = 0.0;
  double v_in = 0.0;
  double v_main = 0.0;
  int ticks = 1;
  int accel = 0;
  bool zero_finish = true;

  double position(double t) const {
    const double a = accel;
    const double pre = std::min(t, a);
    double p = start + v_in * pre + (a > 0 ? (v_main - v_in) * pre * pre / (2 * a) : 0.0);
    if (t <= a) return p;
    const double post_start = ticks - a;
    p += v_main * (std::min(t, post_start) - a);
    if (t <= post_start) return p;
    const double u = t - post_start;
    return p + v_main * u - (zero_finish ? v_main * u * u / (2 * a) : 0.0);
  }
  double speed(double t) const {
    if (t < accel) return v_in + (v_main - v_in) * t / accel;
    const double post_start = ticks - accel;
    if (t <= post_start || !zero_finish) return v_main;
    return v_main * (1.0 - (t - post_start) / accel);
  }
  // Speed at the end of the step: 0 after a ZERO_FINISH with a POST section, else the main speed.
  double end_speed() const { return zero_finish && accel > 0 ? 0.0 : v_main; }
  double start_speed() const { return accel > 0 ? v_in : v_main; }
};

bool strictly_through(double before, double at, double after) {
  return (before < at && at < after) || (before > at && at > after);
}

}  // namespace

PageChain make_chain(const MtnFile& file, const std::vector<int>& listed, int repeat) {
  if (listed.empty()) throw InputError(file.source, "no pages to play");
  if (repeat < 1) throw InputError(file.source, "a repeat count below 1");
  for (int number : listed)
    if (file.page(number).steps.empty())
      throw InputError(file.source, "page " + std::to_string(number) + " ('" + file.page(number).name +
                                        "') has no steps");
  // The first run of listed pages that loops through its own Next links.
  std::size_t run_begin = 0, run_end = 0;  // [begin, end), empty if none
  for (std::size_t i = 0; i < listed.size() && run_end == 0; ++i) {
    for (std::size_t j = i; j < listed.size(); ++j) {
      if (file.page(listed[j]).next == listed[i]) {
        run_begin = i;
        run_end = j + 1;
        break;
      }
      if (j + 1 == listed.size() || file.page(listed[j]).next != listed[j + 1]) break;
    }
  }
  if (repeat > 1 && run_end == 0)
    throw InputError(file.source, "no run of the listed pages loops through its Next links, so there is "
                                  "nothing to repeat");
  PageChain chain;
  chain.loops = run_begin == 0 && run_end == listed.size();
  const auto append = [&](int number) {
    for (int i = 0; i < std::max(1, file.page(number).repeat); ++i) chain.pages.push_back(number);
  };
  for (std::size_t i = 0; i < listed.size(); ++i) {
    if (i == run_begin && run_end > 0 && !chain.loops) {
      for (int r = 0; r < repeat; ++r)
        for (std::size_t k = run_begin; k < run_end; ++k) append(listed[k]);
      i = run_end - 1;
      continue;
    }
    append(listed[i]);
  }
  if (chain.loops && repeat > 1) {
    const std::vector<int> once = chain.pages;
    for (int r = 1; r < repeat; ++r) chain.pages.insert(chain.pages.end(), once.begin(), once.end());
  }
  return chain;
}

int Schedule::goal(std::size_t tick, std::size_t id) const {
  return static_cast<int>(std::lround(position[tick][id]));
}

Schedule play(const MtnFile& file, const PageChain& chain) {
  std::vector<StepRef> pass;
  for (int number : chain.pages) {
    const MtnPage& page = file.page(number);
    for (std::size_t s = 0; s < page.steps.size(); ++s) pass.push_back({&page, s});
  }
  if (pass.empty()) throw InputError(file.source, "no steps to play");
  const std::size_t passes = chain.loops ? 2 : 1;

  // Disabled IDs hold the first step's position; enabled ones start from the last step's.
  std::array<double, kMtnIdCount> target{};
  std::array<double, kMtnIdCount> carry{};
  for (std::size_t id = 0; id < kMtnIdCount; ++id)
    target[id] = (file.enabled[id] ? pass.back() : pass.front()).data().position[id];

  std::vector<std::array<double, kMtnIdCount>> position{target};
  std::vector<std::array<double, kMtnIdCount>> left_speed{carry};  // zero: at rest before the chain
  std::vector<std::array<double, kMtnIdCount>> right_speed;
  std::vector<PlayedStep> played;
  std::size_t pass_start_tick = 0;

  for (std::size_t p = 0; p < passes; ++p) {
    if (p == 1) pass_start_tick = position.size() - 1;
    for (std::size_t k = 0; k < pass.size(); ++k) {
      const StepRef& ref = pass[k];
      const MtnStep& step = ref.data();
      const Timing timing = timing_of(*ref.page, step);
      const bool last = k + 1 == pass.size();
      const MtnStep* ahead = !last ? &pass[k + 1].data() : chain.loops ? &pass.front().data() : nullptr;
      played.push_back({ref.page->number, ref.step, position.size() - 1, timing.ticks, timing.accel, timing.pause});

      std::array<StepPath, kMtnIdCount> paths{};
      std::array<double, kMtnIdCount> step_start_speed{};
      for (std::size_t id = 0; id < kMtnIdCount; ++id) {
        StepPath& path = paths[id];
        path.start = target[id];
        path.ticks = timing.ticks;
        path.accel = timing.accel;
        if (!file.enabled[id]) {
          path.v_in = path.v_main = 0.0;
          continue;
        }
        const double goal = step.position[id];
        path.v_in = carry[id];
        path.zero_finish = ahead == nullptr || timing.pause > 0 ||
                           !strictly_through(path.start, goal, ahead->position[id]);
        const double half_accel = 0.5 * timing.accel;
        const double displacement = goal - path.start - path.v_in * half_accel;
        path.v_main = displacement / (path.zero_finish ? timing.ticks - timing.accel : timing.ticks - half_accel);
        carry[id] = path.zero_finish ? 0.0 : path.v_main;
        target[id] = goal;
        step_start_speed[id] = path.start_speed();
      }
      right_speed.push_back(step_start_speed);
      for (int t = 1; t <= timing.ticks; ++t) {
        std::array<double, kMtnIdCount> at{}, speed{};
        for (std::size_t id = 0; id < kMtnIdCount; ++id) {
          // The last tick writes the exact target.
          at[id] = t == timing.ticks ? target[id] : paths[id].position(t);
          speed[id] = t == timing.ticks ? paths[id].end_speed() : paths[id].speed(t);
        }
        position.push_back(at);
        left_speed.push_back(speed);
        if (t < timing.ticks) right_speed.push_back(speed);
      }
      for (int t = 0; t < timing.pause; ++t) {
        right_speed.push_back({});
        position.push_back(target);
        left_speed.push_back({});
      }
    }
  }
  // After the chain: the next pass's start (a loop) or rest.
  right_speed.push_back(chain.loops ? right_speed[pass_start_tick] : std::array<double, kMtnIdCount>{});

  Schedule schedule;
  schedule.loops = chain.loops;
  for (std::size_t tick = pass_start_tick; tick < position.size(); ++tick) {
    schedule.position.push_back(position[tick]);
    std::array<double, kMtnIdCount> mean{};
    for (std::size_t id = 0; id < kMtnIdCount; ++id) mean[id] = 0.5 * (left_speed[tick][id] + right_speed[tick][id]);
    schedule.velocity.push_back(mean);
  }
  for (PlayedStep& step : played) {
    if (step.first_tick < pass_start_tick) continue;
    step.first_tick -= pass_start_tick;
    schedule.steps.push_back(step);
  }
  return schedule;
}

ServoSchedule for_servos(const Schedule& schedule, const std::vector<int>& dxl_ids, const std::string& source) {
  for (int id : dxl_ids)
    if (id < 0 || id >= static_cast<int>(kMtnIdCount))
      throw InputError(source, "ID " + std::to_string(id) + " is not one of a motion file's IDs 0..25");
  constexpr double kTicksPerSecond = 1e6 / kEngineTickUs;
  ServoSchedule out;
  for (std::size_t tick = 0; tick < schedule.position.size(); ++tick) {
    std::vector<double> units, speed;
    for (int id : dxl_ids) {
      units.push_back(schedule.position[tick][static_cast<std::size_t>(id)]);
      speed.push_back(schedule.velocity[tick][static_cast<std::size_t>(id)] * kTicksPerSecond);
    }
    out.units.push_back(std::move(units));
    out.units_per_s.push_back(std::move(speed));
  }
  for (const PlayedStep& step : schedule.steps) {
    out.step_end_ticks.push_back(step.first_tick + static_cast<std::size_t>(step.ticks));
    out.step_end_ticks.push_back(step.first_tick + static_cast<std::size_t>(step.ticks + step.pause_ticks));
  }
  return out;
}

std::string compliance_csv(const MtnFile& file, const Schedule& schedule, const std::vector<int>& dxl_ids) {
  std::string csv = "time_s,dxl_id,level,slope\n";
  std::vector<int> level(dxl_ids.size(), -1);
  for (const PlayedStep& step : schedule.steps) {
    const MtnPage& page = file.page(step.page);
    for (std::size_t j = 0; j < dxl_ids.size(); ++j) {
      const int id = dxl_ids[j];
      if (id < 0 || id >= static_cast<int>(kMtnIdCount) || page.compliance[static_cast<std::size_t>(id)] == level[j])
        continue;
      level[j] = page.compliance[static_cast<std::size_t>(id)];
      csv += fixed_text(static_cast<double>(step.first_tick) * kEngineTickUs * 1e-6, 3) + "," + std::to_string(id) +
             "," + std::to_string(level[j]) + "," + std::to_string(MtnPage::slope_of_level(level[j])) + "\n";
    }
  }
  return csv;
}

}  // namespace gait::roboplus
