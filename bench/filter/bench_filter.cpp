// Benchmark of the dynamics filter on the built-in walk (not a test; bench/README.md):
//  1. one step solve with 96 variables (12 joints × 8 control points) and 25 collocation points;
//  2. the whole filter: solve, stride table, dense 1 kHz check, refinements.
// Usage: bench_filter [step_s]. Goals (issue 6): ≤ 1 s and ≤ 2 s on the project's 2-core machine.
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>

#include "gait/filter/filter.hpp"
#include "gait/filter/reference.hpp"
#include "gait/filter/solve.hpp"
#include "gait/motion/builtin_walk.hpp"
#include "gait/robot/robot.hpp"

int main(int argc, char** argv) {
  using namespace gait;
  using clock = std::chrono::steady_clock;
  filter::FilterOptions options;
  if (argc > 1) options.step.step_s = std::atof(argv[1]);
  const robot::Robot robot = robot::load_robot(GAIT_BIOLOID_URDF, GAIT_BIOLOID_SERVO_MAP);
  const retarget::RobotTrajectory raw = retarget::retarget(motion::builtin_walk().sample(), robot, {});
  const filter::RetargetReference reference(raw, robot, options.step.step_s);

  filter::StepProblem problem(robot, options.step, reference.step_function());
  const std::vector<double> x0 = problem.reference_fit();
  std::vector<double> g(problem.inequality_count()), jac(problem.inequality_count() * problem.variable_count());
  const auto t0 = clock::now();
  problem.inequalities(x0.data(), g.data(), jac.data());
  const double eval_s = std::chrono::duration<double>(clock::now() - t0).count();
  std::printf("step problem: %d variables, %d inequality rows, %d equality rows; constraints + Jacobian %.1f ms\n",
              problem.variable_count(), problem.inequality_count(), problem.equality_count(), 1e3 * eval_s);
  // CPU time beside wall time: on a shared machine the wall time measures the other users too.
  const auto cpu_s = [] { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; };
  const double cpu0 = cpu_s();
  const filter::StepSolution s = filter::solveStep(problem, x0, options.solver);
  std::printf("one step solve: %.3f s wall, %.3f s CPU, %d evaluations, %s, feasible %s\n", s.solve_time_s,
              cpu_s() - cpu0, s.evaluations, s.status.c_str(), s.feasible ? "yes" : "no");

  const auto t1 = clock::now();
  const double cpu1 = cpu_s();
  const filter::FilterResult result = filter::runFilter(robot, raw, options);
  const double full_s = std::chrono::duration<double>(clock::now() - t1).count();
  std::printf("whole filter (solve, table, dense check, %d refinements): %.3f s wall, %.3f s CPU, dense check %s\n",
              result.refinements_used, full_s, cpu_s() - cpu1, result.passed ? "passes" : "fails");
  return result.passed ? 0 : 1;
}
