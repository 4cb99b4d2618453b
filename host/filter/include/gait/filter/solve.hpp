#pragma once
/// \file
/// Solving a StepProblem with NLopt's SLSQP (gradient-based SQP; the paper's choice of a local NLP solver
/// with exact gradients). The solver only sees the problem through its cost, constraint and bound
/// callbacks; which iterate is returned is decided here: the lowest-cost one that meets every constraint
/// within the feasibility tolerance, because SLSQP can stop on a round-off limit after it has been
/// feasible.

#include <functional>
#include <string>
#include <vector>

#include "gait/filter/step_problem.hpp"

namespace gait::filter {

struct SolverOptions {
  int max_evaluations = 400;  ///< objective evaluations (SLSQP: about one per line-search step)
  /// A scaled constraint row counts as met within this: 1e-3 of Γ_max², of m·g, of a centimetre (10 µm)
  /// or of a radian, far inside the dense check's tolerances, which then judges the table by the
  /// physical limits. SLSQP often stalls a little above 1e-4 on the trailing sole's equalities.
  double feasibility_tolerance = 1e-3;
  double ftol_rel = 1e-8;  ///< relative cost change that ends the search
  double xtol_rel = 1e-7;  ///< relative step in the control points that ends the search
};

struct SolveProgress {
  int evaluation = 0;
  double cost = 0.0;           ///< J (rad²)
  double max_violation = 0.0;  ///< largest scaled row violation
  const ConstraintInfo* worst = nullptr;
};
using ProgressCallback = std::function<void(const SolveProgress&)>;

struct StepSolution {
  std::vector<double> x;  ///< the returned control points
  double cost = 0.0;      ///< J with the regulariser
  double tracking_cost = 0.0;  ///< eq. 21 alone (rad²)
  double max_violation = 0.0;
  bool feasible = false;
  int evaluations = 0;
  double solve_time_s = 0.0;
  std::string status;  ///< NLopt's result or exception text
};

StepSolution solveStep(StepProblem& problem, const std::vector<double>& x0, const SolverOptions& options,
                       const ProgressCallback& progress = {});

}  // namespace gait::filter
