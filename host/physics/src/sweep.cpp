#include "gait/physics/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "gait/common/angles.hpp"
#include "gait/common/text.hpp"
#include "gait/simbus/ax12.hpp"

namespace gait::physics {
namespace {

constexpr double kMassSpread = 0.10;
constexpr double kComSpreadM = 0.005;
constexpr double kFrictionMin = 0.3, kFrictionMax = 0.8;
constexpr double kSlopeOctaves = 1.0;  // slope x 2^[-1, 1]
constexpr double kBacklashMaxDeg = 0.5;
constexpr double kTiltMaxDeg = 2.0;
constexpr int kSlopeMin = 1, kSlopeMax = 254;
// Traces are not kept in a sweep: one sample a second is enough to see where a world ended.
constexpr double kSweepTraceRateHz = 1.0;

}  // namespace

double SweepResult::walked_share() const {
  if (worlds.empty()) return 0.0;
  const auto walked = std::count_if(worlds.begin(), worlds.end(), [](const SweepWorld& w) { return w.walked; });
  return static_cast<double>(walked) / static_cast<double>(worlds.size());
}

int SweepResult::worst() const {
  int worst = -1;
  for (std::size_t i = 0; i < worlds.size(); ++i) {
    if (worlds[i].walked) continue;
    if (worst < 0 || worlds[i].fail_time_s < worlds[static_cast<std::size_t>(worst)].fail_time_s) worst = static_cast<int>(i);
  }
  return worst;
}

SweepResult run_sweep(const robot::Robot& robot, const table::Table& table, const CheckOptions& check,
                      const SweepOptions& options, const ProgressFn& progress) {
  SweepResult result;
  const double walk_s = check.strides * table.view().duration_us * 1e-6;
  for (int k = 0; k < options.worlds; ++k) {
    SweepWorld world;
    world.seed = options.seed + static_cast<std::uint64_t>(k);
    std::mt19937_64 random(world.seed);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    auto between = [&](double low, double high) { return low + (high - low) * (unit(random) + 1.0) / 2.0; };

    robot::Robot perturbed = robot;
    world.mass_scale_min = world.mass_scale_max = 1.0;
    for (auto& body : perturbed.biped.model.bodies) {
      const double scale = 1.0 + kMassSpread * unit(random);
      world.mass_scale_min = std::min(world.mass_scale_min, scale);
      world.mass_scale_max = std::max(world.mass_scale_max, scale);
      body.inertia.mass_kg *= scale;
      body.inertia.inertia_com_kg_m2 *= scale;
      for (int axis = 0; axis < 3; ++axis) body.inertia.com_m[axis] += kComSpreadM * unit(random);
    }
    CheckOptions options_k = check;
    options_k.seed = world.seed;
    options_k.trace_rate_hz = kSweepTraceRateHz;
    world.friction = between(kFrictionMin, kFrictionMax);
    options_k.world.friction = world.friction;
    world.slope_factor = std::pow(2.0, kSlopeOctaves * unit(random));
    const int base_slope = check.compliance_slope.value_or(simbus::ax12_default::kComplianceSlope);
    auto scaled = [&](int slope) {
      return std::clamp(static_cast<int>(std::lround(slope * world.slope_factor)), kSlopeMin, kSlopeMax);
    };
    options_k.compliance_slope = scaled(base_slope);
    for (auto& [id, slope] : options_k.compliance_slope_by_id) slope = static_cast<std::uint8_t>(scaled(slope));
    world.backlash_deg = 0.0;
    std::vector<simbus::Ax12Motor> motors(robot.servos.channels.size(), check.motor);
    for (auto& motor : motors) {
      const double backlash_deg = between(0.0, kBacklashMaxDeg);
      world.backlash_deg = std::max(world.backlash_deg, backlash_deg);
      motor.backlash_rad = rad_from_deg(backlash_deg);
    }
    options_k.motors = motors;
    world.tilt_roll_deg = kTiltMaxDeg * unit(random);
    world.tilt_pitch_deg = kTiltMaxDeg * unit(random);
    options_k.initial_roll_rad = rad_from_deg(world.tilt_roll_deg);
    options_k.initial_pitch_rad = rad_from_deg(world.tilt_pitch_deg);
    if (options.push_n_s != 0.0) {
      Push push;
      push.at_s = between(0.25 * walk_s, 0.75 * walk_s);
      world.push_n_s = (unit(random) < 0.0 ? -1.0 : 1.0) * options.push_n_s;
      world.push_at_s = push.at_s;
      push.impulse_n_s = Eigen::Vector3d(0.0, world.push_n_s, 0.0);
      options_k.push = push;
    }

    const CheckResult run = run_check(perturbed, table, options_k);
    world.walked = run.walked();
    world.strides_completed = run.strides_completed;
    world.forward_m = run.forward_m;
    world.heading_drift_rad = run.heading_drift_rad;
    if (world.walked) {
      world.verdict = "walks";
    } else if (run.fell) {
      world.verdict = "falls: " + run.fall_reason;
      world.fail_time_s = run.fall_time_s;
    } else if (run.firmware_fell_back) {
      world.verdict = "firmware fell back: " + run.fallback_causes;
      world.fail_time_s = run.fallback_time_s;
    } else if (run.firmware_never_walked) {
      world.verdict = "never walked: the firmware did not stand ready at the first key";
      world.fail_time_s = 0.0;
    } else {
      world.verdict = "slips " + fixed_text(1e3 * run.max_slip_m, 1) + " mm";
      world.fail_time_s = walk_s;
    }
    result.worlds.push_back(world);
    report(progress, "sweep", static_cast<std::size_t>(k + 1), static_cast<std::size_t>(options.worlds));
  }
  return result;
}

}  // namespace gait::physics
