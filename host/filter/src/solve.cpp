#include "gait/filter/solve.hpp"

#include <nlopt.hpp>
#include <chrono>
#include <limits>
#include <stdexcept>

namespace gait::filter {
namespace {

struct Context {
  StepProblem* problem;
  const SolverOptions* options;
  const ProgressCallback* progress;
  int evaluations = 0;
  std::vector<double> best_x;
  double best_cost = std::numeric_limits<double>::infinity();
  // Fallback when no iterate is feasible: the least infeasible one.
  std::vector<double> least_bad_x;
  double least_violation = std::numeric_limits<double>::infinity();
};

double objective(unsigned n, const double* x, double* grad, void* data) {
  Context& c = *static_cast<Context*>(data);
  const double J = c.problem->cost(x, grad);
  const ConstraintInfo* worst = nullptr;
  const double violation = c.problem->max_violation(x, &worst);
  ++c.evaluations;
  if (violation <= c.options->feasibility_tolerance && J < c.best_cost) {
    c.best_cost = J;
    c.best_x.assign(x, x + n);
  }
  if (violation < c.least_violation) {
    c.least_violation = violation;
    c.least_bad_x.assign(x, x + n);
  }
  if (*c.progress) (*c.progress)(SolveProgress{c.evaluations, J, violation, worst});
  return J;
}

void inequality(unsigned, double* result, unsigned, const double* x, double* grad, void* data) {
  static_cast<Context*>(data)->problem->inequalities(x, result, grad);
}

void equality(unsigned, double* result, unsigned, const double* x, double* grad, void* data) {
  static_cast<Context*>(data)->problem->equalities(x, result, grad);
}

std::string resultText(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS: return "success";
    case nlopt::STOPVAL_REACHED: return "stopval reached";
    case nlopt::FTOL_REACHED: return "cost tolerance reached";
    case nlopt::XTOL_REACHED: return "step tolerance reached";
    case nlopt::MAXEVAL_REACHED: return "evaluation limit reached";
    case nlopt::MAXTIME_REACHED: return "time limit reached";
    default: return "nlopt result " + std::to_string(static_cast<int>(r));
  }
}

}  // namespace

StepSolution solveStep(StepProblem& problem, const std::vector<double>& x0, const SolverOptions& options,
                       const ProgressCallback& progress) {
  const auto start = std::chrono::steady_clock::now();
  const unsigned n = static_cast<unsigned>(problem.variable_count());
  if (x0.size() != n) throw std::invalid_argument("solveStep: the start has the wrong size");
  Context context{&problem, &options, &progress, 0, {}, std::numeric_limits<double>::infinity(), {},
                  std::numeric_limits<double>::infinity()};
  nlopt::opt opt(nlopt::LD_SLSQP, n);
  opt.set_lower_bounds(problem.lower_bounds());
  opt.set_upper_bounds(problem.upper_bounds());
  opt.set_min_objective(objective, &context);
  opt.add_inequality_mconstraint(inequality, &context,
                                 std::vector<double>(problem.inequality_count(), options.feasibility_tolerance));
  opt.add_equality_mconstraint(equality, &context,
                               std::vector<double>(problem.equality_count(), options.feasibility_tolerance));
  opt.set_maxeval(options.max_evaluations);
  opt.set_ftol_rel(options.ftol_rel);
  opt.set_xtol_rel(options.xtol_rel);

  std::vector<double> x = x0;
  for (unsigned i = 0; i < n; ++i)  // SLSQP needs a start inside the bounds
    x[i] = std::min(std::max(x[i], problem.lower_bounds()[i]), problem.upper_bounds()[i]);
  StepSolution solution;
  double final_cost = 0.0;
  try {
    solution.status = resultText(opt.optimize(x, final_cost));
  } catch (const nlopt::roundoff_limited&) {
    solution.status = "round-off limited";
  } catch (const std::exception& e) {
    solution.status = std::string("stopped: ") + e.what();
  }
  // The final x, if feasible, competes with the best feasible iterate seen.
  const double final_violation = problem.max_violation(x.data());
  const double final_J = problem.cost(x.data(), nullptr);
  if (final_violation <= options.feasibility_tolerance && final_J <= context.best_cost) {
    context.best_cost = final_J;
    context.best_x = x;
  }
  if (!context.best_x.empty()) {
    solution.x = context.best_x;
  } else {
    solution.x = final_violation <= context.least_violation ? x : context.least_bad_x;
  }
  solution.cost = problem.cost(solution.x.data(), nullptr);
  solution.tracking_cost = problem.tracking_cost(solution.x.data());
  solution.max_violation = problem.max_violation(solution.x.data());
  solution.feasible = solution.max_violation <= options.feasibility_tolerance;
  solution.evaluations = context.evaluations;
  solution.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return solution;
}

}  // namespace gait::filter
