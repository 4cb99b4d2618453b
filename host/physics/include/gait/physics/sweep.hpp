#pragma once
/// \file
/// Robustness of a gait: the check run in K seeded worlds, each perturbed within the ranges the issue
/// names — every body's mass ±10 % and centre of mass ±5 mm (each axis), floor friction 0.3–0.8, every
/// servo's compliance slope ×2^±1 (16–64 around the factory 32), gear backlash 0–0.5° per servo (no
/// datasheet figure: a guess at cheap plastic gears), a start tilt of ±2° in roll and pitch, and, if
/// asked, a lateral push of a given impulse at a random time of the walk's middle half, to a random side.
/// The same seed gives the same world.

#include <cstdint>
#include <string>
#include <vector>

#include "gait/common/progress.hpp"
#include "gait/physics/check.hpp"

namespace gait::physics {

struct SweepOptions {
  int worlds = 10;
  std::uint64_t seed = 1;       ///< world k uses seed + k
  double push_n_s = 0.0;        ///< lateral push impulse; 0: no push
};

/// One perturbed world and how the gait did in it.
struct SweepWorld {
  std::uint64_t seed = 0;
  double mass_scale_min = 1.0, mass_scale_max = 1.0;  ///< the range of the bodies' mass factors drawn
  double friction = 0.0;
  double slope_factor = 1.0;
  double backlash_deg = 0.0;  ///< the largest drawn
  double tilt_roll_deg = 0.0, tilt_pitch_deg = 0.0;
  double push_at_s = 0.0, push_n_s = 0.0;  ///< signed: positive to the left
  bool walked = false;
  std::string verdict;        ///< "walks", or why not
  double fail_time_s = 0.0;   ///< walk time of the fall or fallback (0 if it walked)
  double strides_completed = 0.0;
  double forward_m = 0.0;
  double heading_drift_rad = 0.0;
};

struct SweepResult {
  std::vector<SweepWorld> worlds;
  double walked_share() const;
  /// The world that did worst: the earliest fall or fallback, else the largest slip; -1 if all walked.
  int worst() const;
};

/// Runs the check (check.firmware picks the driver) in options.worlds perturbed worlds, reporting each
/// world done to `progress` (task "sweep").
SweepResult run_sweep(const robot::Robot& robot, const table::Table& table, const CheckOptions& check,
                      const SweepOptions& options, const ProgressFn& progress = {});

}  // namespace gait::physics
