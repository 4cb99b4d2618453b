#pragma once
/// \file
/// The dynamics filter end to end: the retargeted stride → the step problem → SLSQP → the stride table →
/// the dense check on that table, refined until the check passes: each refinement doubles the collocation
/// intervals (the new points lie between the old ones, where the check found the violations) and
/// tightens the optimiser's margin of every constraint that failed by the amount it failed by. If the
/// check still fails after the last refinement, the result says which constraint failed, when and by how
/// much, and carries no table.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "gait/common/json.hpp"
#include "gait/filter/dense_check.hpp"
#include "gait/filter/solve.hpp"
#include "gait/filter/step_problem.hpp"
#include "gait/retarget/retarget.hpp"
#include "gait/robot/robot.hpp"
#include "gait/table.h"

namespace gait::filter {

/// Refinement rounds after the first solve: 25 → 49 → 97 → 193 collocation points.
constexpr int kDefaultRefinements = 3;
/// The human leg length for the Froude-similar step time T_human·√(l_robot / l_human): the hip height of
/// an adult (Winter's anthropometry: 0.53 of a 1.75 m stature). The robot's is its hip pitch axis above
/// its sole at q = 0 (robotLegLengthM).
constexpr double kHumanLegLengthM = 0.53 * 1.75;
/// The robot's leg length: the height of the right hip pitch axis above the right sole at q = 0.
double robotLegLengthM(const robot::Robot& robot);

struct FilterOptions {
  StepConfig step;
  SolverOptions solver;
  int refinements = kDefaultRefinements;
  /// Knee flexion added to the human reference (RetargetReference): how low the robot walks.
  double crouch_rad = 0.0;
  std::uint16_t tick_us = GT_TICK_US_MAX;  ///< the table's control tick (the format's slowest, 125 Hz)
  std::string table_name;
};

struct FilterResult {
  bool passed = false;
  std::vector<std::uint8_t> table;  ///< empty unless passed
  StepConfig final_config;          ///< the collocation count and margins of the last solve
  std::vector<double> x;            ///< its control points
  StepSolution solution;            ///< of the last solve
  int total_evaluations = 0;
  double total_solve_time_s = 0.0;
  int refinements_used = 0;
  DenseCheck check;      ///< the filtered table
  DenseCheck raw_check;  ///< the raw retarget, re-timed to the same step, for comparison
  double human_step_s = 0.0;
  double froude_step_s = 0.0;
  std::string failure;  ///< when !passed: which constraint, when, by how much
};

/// One refinement's new optimiser margins after a failed dense check: for each failed check with a margin
/// in `config` (torque, ZMP, friction, normal force, swing sole height, mid-step clearance, foot gap),
/// that margin moves by the check's excess plus 2 % of its scale (the torque margin at most to 90 %, μ at
/// least to a tenth). Passed checks and kinds without a margin change nothing. `weight_n` scales the
/// normal force's excess to the fraction StepConfig::min_normal_force_fraction holds.
void tighten(StepConfig& config, const DenseCheck& check, double weight_n);

/// One line of progress for stderr.
using LogFn = std::function<void(const std::string&)>;

/// Filters `raw` (the retarget of a stride onto `robot`) into a table for `robot`.
FilterResult runFilter(const robot::Robot& robot, const retarget::RobotTrajectory& raw, const FilterOptions& options,
                       const LogFn& log = {});

/// series.csv of a filter result, one row per dense-check sample (the plots' data): time, support, per
/// joint the filtered q, the reference q, the filtered and the raw torque, then the filtered and raw ZMP
/// (stance sole frame) and the stance foot's normal and tangential force. A run that failed in the
/// optimiser checked no table: its rows are the raw retarget's, with the filtered cells empty.
std::string seriesCsv(const FilterResult& result);

/// report.json of a filter result (the README lists its fields), pretty-printed, deterministic. `filtered`
/// is null for a run that failed in the optimiser; `table_crc32` is the written table's CRC, null when
/// no table was written. `more` (optional) appends the caller's own members to the top-level object, after
/// the filter's: gaitc adds the physics check of the written table (the filter knows no physics).
std::string reportJson(const FilterResult& result, const FilterOptions& options,
                       const std::function<void(JsonWriter&)>& more = {});

}  // namespace gait::filter
