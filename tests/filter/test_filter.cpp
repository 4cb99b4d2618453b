// Tests of the dynamics filter (host/filter).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "gait/capture/task_space.hpp"
#include "gait/common/angles.hpp"
#include "gait/filter/bspline.hpp"
#include "gait/filter/filter.hpp"
#include "gait/filter/reference.hpp"
#include "gait/filter/stride_support.hpp"
#include "gait/filter/stride_table.hpp"
#include "gait/motion/builtin_walk.hpp"
#include "gait/robot/robot.hpp"

#include "../common/allocation_counter.hpp"  // this binary's operator new counts

namespace {

using namespace gait;

// The model, robot and built-in retarget, loaded once for all tests.
struct Inputs {
  robot::Robot robot = robot::load_robot(GAIT_BIOLOID_URDF, GAIT_BIOLOID_SERVO_MAP);
  retarget::RobotTrajectory raw = retarget::retarget(motion::builtin_walk().sample(), robot, {});
};
const Inputs& inputs() {
  static const Inputs loaded;
  return loaded;
}

// The default filter on the built-in walk, run once and shared by the tests that inspect its result.
const filter::FilterResult& builtinResult() {
  static const filter::FilterResult result =
      filter::runFilter(inputs().robot, inputs().raw, filter::FilterOptions());
  return result;
}

// Protects the basis: partition of unity, clamped ends, and its derivatives equal finite differences.
TEST(BSpline, BasisSumsToOneAndDerivativesMatchFiniteDifferences) {
  const filter::ClampedCubicBSpline spline(1.3, 8);
  const std::vector<double> c = {0.1, -0.4, 0.7, 0.2, -0.3, 0.5, 0.9, -0.2};
  for (double t = 0.0; t <= 1.3; t += 0.0371) {
    const filter::BasisSample b = spline.basis(t);
    double sum = 0.0;
    for (double v : b.value[0]) sum += v;
    EXPECT_NEAR(sum, 1.0, 1e-12);
    const double h = 1e-5;
    if (t < h || t > 1.3 - h) continue;
    const auto q = spline.evaluate(c.data(), t);
    const auto qp = spline.evaluate(c.data(), t + h), qm = spline.evaluate(c.data(), t - h);
    EXPECT_NEAR(q[1], (qp[0] - qm[0]) / (2 * h), 1e-6);
    EXPECT_NEAR(q[2], (qp[1] - qm[1]) / (2 * h), 1e-4);
  }
  EXPECT_DOUBLE_EQ(spline.evaluate(c.data(), 0.0)[0], c.front());
  EXPECT_DOUBLE_EQ(spline.evaluate(c.data(), 1.3)[0], c.back());
  // The clamped end slope is the first velocity control point.
  EXPECT_NEAR(spline.evaluate(c.data(), 0.0)[1], spline.velocity_weight(0) * (c[1] - c[0]), 1e-12);
}

// The largest relative differences between the exact Jacobians of a step problem (inequalities,
// equalities) and central finite differences of the same functions; the cost gradient is checked inline.
std::pair<double, double> jacobianErrors(const filter::StepConfig& config) {
  const Inputs& in = inputs();
  const filter::RetargetReference reference(in.raw, in.robot, config.step_s);
  filter::StepProblem problem(in.robot, config, reference.step_function());
  std::vector<double> x = problem.reference_fit();
  // Move off the fit so no term is at a stationary point.
  for (std::size_t i = 0; i < x.size(); ++i) x[i] += 0.02 * std::sin(1.7 * static_cast<double>(i));
  const int n = problem.variable_count(), mi = problem.inequality_count(), me = problem.equality_count();
  std::vector<double> grad(n), g(mi), jg(static_cast<std::size_t>(mi) * n), h(me), jh(static_cast<std::size_t>(me) * n);
  problem.cost(x.data(), grad.data());
  problem.inequalities(x.data(), g.data(), jg.data());
  problem.equalities(x.data(), h.data(), jh.data());
  const double step = 1e-6;
  std::vector<double> gp(mi), gm(mi), hp(me), hm(me);
  double worst_ineq = 0.0, worst_eq = 0.0;
  for (int v = 0; v < n; ++v) {
    std::vector<double> xp = x, xm = x;
    xp[v] += step;
    xm[v] -= step;
    EXPECT_NEAR(grad[v], (problem.cost(xp.data(), nullptr) - problem.cost(xm.data(), nullptr)) / (2 * step), 1e-6);
    problem.inequalities(xp.data(), gp.data(), nullptr);
    problem.inequalities(xm.data(), gm.data(), nullptr);
    problem.equalities(xp.data(), hp.data(), nullptr);
    problem.equalities(xm.data(), hm.data(), nullptr);
    for (int r = 0; r < mi; ++r) {
      const double fd = (gp[r] - gm[r]) / (2 * step);
      worst_ineq = std::max(worst_ineq, std::abs(fd - jg[static_cast<std::size_t>(r) * n + v]) / (1.0 + std::abs(fd)));
    }
    for (int r = 0; r < me; ++r) {
      const double fd = (hp[r] - hm[r]) / (2 * step);
      worst_eq = std::max(worst_eq, std::abs(fd - jh[static_cast<std::size_t>(r) * n + v]) / (1.0 + std::abs(fd)));
    }
  }
  return {worst_ineq, worst_eq};
}

// Protects the exact gradients handed to SLSQP: cost, inequality and equality Jacobians equal central
// finite differences of the same functions.
TEST(StepProblem, GradientsMatchFiniteDifferences) {
  filter::StepConfig config;
  config.collocation_points = 5;  // few points: the finite differences need 2n evaluations
  config.smoothing_weight = 1e-4;  // the regulariser's gradient is checked too
  const auto [worst_ineq, worst_eq] = jacobianErrors(config);
  EXPECT_LT(worst_ineq, 1e-5);
  EXPECT_LT(worst_eq, 1e-5);
}

// Protects the double-support rows' gradients: both feet's centres of pressure, friction and load
// (through the least-|Γ|² wrench split), and the trailing sole's placement relative to t = 0.
TEST(StepProblem, DoubleSupportGradientsMatchFiniteDifferences) {
  filter::StepConfig config;
  config.collocation_points = 5;
  config.double_support_s = 0.2;
  const auto [worst_ineq, worst_eq] = jacobianErrors(config);
  EXPECT_LT(worst_ineq, 1e-5);
  EXPECT_LT(worst_eq, 1e-5);
}

// Protects the robustness rows' gradients: the torso's tilt and the capture point (centre of mass and its
// velocity, ω from its height) in single support and inside the six-sided hull in double support, and
// the posture terms of the cost.
TEST(StepProblem, RobustnessGradientsMatchFiniteDifferences) {
  filter::StepConfig config;
  config.collocation_points = 5;
  config.double_support_s = 0.2;
  config.torso_tilt_max_rad = 0.1;
  config.capture_margin_m = 0.01;
  config.capture_weight = 100.0;
  config.torso_weight = 1.0;
  const auto [worst_ineq, worst_eq] = jacobianErrors(config);
  EXPECT_LT(worst_ineq, 1e-5);
  EXPECT_LT(worst_eq, 1e-5);
}

// Protects the rule that the optimiser's inner loop allocates nothing: a new iterate's cost, constraints
// and Jacobians (AutoDiff through the contact dynamics, single and double support) touch no heap.
TEST(StepProblem, EvaluationAllocatesNothing) {
  const Inputs& in = inputs();
  for (const double double_support_s : {0.0, 0.2}) {
    filter::StepConfig config;
    config.double_support_s = double_support_s;
    if (double_support_s > 0.0) {  // with the robustness rows, which need the double support
      config.torso_tilt_max_rad = 0.1;
      config.capture_margin_m = 0.01;
    }
    const filter::RetargetReference reference(in.raw, in.robot, config.step_s);
    filter::StepProblem problem(in.robot, config, reference.step_function());
    std::vector<double> x = problem.reference_fit();
    const int n = problem.variable_count(), mi = problem.inequality_count(), me = problem.equality_count();
    std::vector<double> grad(n), g(mi), jg(static_cast<std::size_t>(mi) * n), h(me), jh(static_cast<std::size_t>(me) * n);
    x[0] += 0.01;  // a new iterate: the evaluation cache must refill
    const long allocations = gait_test::allocations_during([&] {
      problem.cost(x.data(), grad.data());
      problem.inequalities(x.data(), g.data(), jg.data());
      problem.equalities(x.data(), h.data(), jh.data());
      problem.max_violation(x.data());
    });
    EXPECT_EQ(allocations, 0) << "double support " << double_support_s << " s (-1: the counter saw nothing)";
  }
}

// Protects the acceptance criterion: the filtered built-in walk passes every constraint of the dense
// 1 kHz check on the played table, and a table is produced.
TEST(Filter, BuiltinWalkPassesTheDenseCheck) {
  const filter::FilterResult& r = builtinResult();
  ASSERT_TRUE(r.passed) << r.failure;
  EXPECT_FALSE(r.table.empty());
  for (const filter::ConstraintCheck& c : r.check.checks) EXPECT_TRUE(c.passed()) << filter::checkKindName(c.kind) << " " << c.worst;
  for (double ratio : r.check.max_torque_ratio) EXPECT_LE(ratio, 1.0);
  EXPECT_GE(r.check.min_zmp_margin_m, filter::StepConfig().zmp_margin_m);
  EXPECT_LE(r.check.max_friction_ratio, filter::StepConfig().mu);
}

// Protects the paper's Figure 4 finding: the raw retarget, timed the same, exceeds the servo torque and
// puts its ZMP outside the stance sole.
TEST(Filter, RawRetargetViolatesTorqueAndZmp) {
  const filter::FilterResult& r = builtinResult();
  const filter::ConstraintCheck* torque = r.raw_check.find(filter::CheckKind::kTorque);
  const filter::ConstraintCheck* zmp = r.raw_check.find(filter::CheckKind::kZmpMargin);
  ASSERT_NE(torque, nullptr);
  ASSERT_NE(zmp, nullptr);
  EXPECT_FALSE(torque->passed()) << torque->worst;
  EXPECT_FALSE(zmp->passed()) << zmp->worst;
  EXPECT_LT(r.raw_check.min_zmp_margin_m, 0.0);  // outside the sole, not only inside the margin
}

// Protects the step model's mirror map: the played table at t = T is the mirror image of t = 0, and the
// stride loops (t = 2T equals t = 0), up to the table's quantisation.
TEST(Filter, StrideIsPeriodicAndMirrorSymmetric) {
  const filter::FilterResult& r = builtinResult();
  ASSERT_TRUE(r.passed) << r.failure;
  const dynamics::Model& model = inputs().robot.biped.model;
  const std::vector<int>& mirror = inputs().robot.mirror;
  filter::TablePlayer player(r.table, inputs().robot);
  const int nj = model.joint_count();
  std::vector<double> q0(nj), qd0(nj), a(nj), qT(nj), qdT(nj), q2T(nj), qd2T(nj);
  const auto step_us = static_cast<std::uint32_t>(std::llround(filter::StepConfig().step_s * 1e6));
  player.state(0, q0.data(), qd0.data(), a.data());
  player.state(step_us, qT.data(), qdT.data(), a.data());
  player.state(2 * step_us, q2T.data(), qd2T.data(), a.data());
  // One Q4 step of the position (1/16 unit) and one Q2 step of the velocity (1/4 unit/s), in radians.
  const double position_quantum_rad = 1.0 / (GT_POS_ONE * robot::kServoUnitsPerRad);
  const double velocity_quantum_rad_s = 1.0 / ((1 << GT_VEL_FRAC_BITS) * robot::kServoUnitsPerRad);
  for (int m = 0; m < nj; ++m) {
    EXPECT_NEAR(qT[m], q0[mirror[m]], 2 * position_quantum_rad) << model.bodies[m + 1].joint_name;
    EXPECT_NEAR(qdT[m], qd0[mirror[m]], 2 * velocity_quantum_rad_s) << model.bodies[m + 1].joint_name;
    EXPECT_NEAR(q2T[m], q0[m], position_quantum_rad) << model.bodies[m + 1].joint_name;
  }
}

// Protects the double-support option (paper (v)): each step begins with 0.2 s on both feet; the played
// table passes every check, including the trailing sole standing still and the ZMP inside the hull of both
// soles; the table gets a key where the phase ends, and reading the table back gives the same phases.
TEST(Filter, DoubleSupportPhasesPassTheDenseCheck) {
  filter::FilterOptions options;
  options.step.double_support_s = 0.2;
  const filter::FilterResult r = filter::runFilter(inputs().robot, inputs().raw, options);
  ASSERT_TRUE(r.passed) << r.failure;
  for (const filter::ConstraintCheck& c : r.check.checks) EXPECT_TRUE(c.passed()) << filter::checkKindName(c.kind) << " " << c.worst;
  ASSERT_NE(r.check.find(filter::CheckKind::kTrailingSoleDrift), nullptr);
  EXPECT_LE(r.check.find(filter::CheckKind::kTrailingSoleDrift)->worst, filter::kTrailingSoleDriftM);
  EXPECT_GE(r.check.min_zmp_margin_m, options.step.zmp_margin_m);
  // Double-support samples exist in both steps and carry the trailing sole's place.
  int double_samples = 0;
  for (std::size_t k = 0; k < r.check.support.size(); ++k)
    if (r.check.support[k] == static_cast<int>(dynamics::Support::kDouble)) {
      ++double_samples;
      EXPECT_TRUE(std::isfinite(r.check.trailing_x_m[k]));
    }
  EXPECT_EQ(double_samples, 2 * 201);  // [0, 0.2] and [1.0, 1.2] at 1 kHz
  const filter::StrideSupport plan(r.table, inputs().robot);
  ASSERT_TRUE(plan.planned()) << plan.why_unplanned();
  EXPECT_EQ(plan.double_support_us(), 200000u);
  EXPECT_STREQ(plan.at(100000), "double");
  EXPECT_STREQ(plan.at(500000), "right");
  EXPECT_STREQ(plan.at(1100000), "double");
  EXPECT_STREQ(plan.at(1500000), "left");
}

// Protects the task-space reference (capture/task_space.hpp): filtered towards it, the built-in walk
// passes the dense check with the torso within 5 degrees of upright in pitch, where the joint-space
// reference, whose human ankle angles tilt the whole robot over its flat stance sole, pitches it through
// more than twice that span.
TEST(Filter, TaskSpaceReferenceKeepsTheTorsoUpright) {
  const Inputs& in = inputs();
  const motion::Motion robot_legs = capture::solve_task_space(in.robot, motion::builtin_walk().sample()).to_motion();
  const retarget::RobotTrajectory task = retarget::retarget(retarget::human_leg_coordinates(robot_legs, in.robot), in.robot, {});
  const filter::FilterResult r = filter::runFilter(in.robot, task, filter::FilterOptions());
  ASSERT_TRUE(r.passed) << r.failure;
  // The reference stands upright at its frames, and to a tenth of a degree along the periodic spline the
  // retarget draws through them.
  EXPECT_NEAR(r.raw_check.min_torso_pitch_rad, 0.0, rad_from_deg(0.1));
  EXPECT_NEAR(r.raw_check.max_torso_pitch_rad, 0.0, rad_from_deg(0.1));
  EXPECT_LT(std::max(-r.check.min_torso_pitch_rad, r.check.max_torso_pitch_rad), rad_from_deg(5.0));
  const filter::DenseCheck& joint = builtinResult().check;
  const double task_span = r.check.max_torso_pitch_rad - r.check.min_torso_pitch_rad;
  const double joint_span = joint.max_torso_pitch_rad - joint.min_torso_pitch_rad;
  std::printf("torso pitch span: task-space reference %.1f deg, joint-space %.1f deg\n", deg_from_rad(task_span), deg_from_rad(joint_span));
  EXPECT_GT(joint_span, 2.0 * task_span);
}

// Protects the torso bound: with it, the joint reference (whose torso leans 12–17° with the human ankle)
// filters into a gait whose torso stays within the bound at every 1 kHz sample of the played table, and
// the dense check names the bound among its checks.
TEST(Filter, TorsoBoundHoldsOnThePlayedTable) {
  filter::FilterOptions options;
  options.step.torso_tilt_max_rad = rad_from_deg(5.0);
  const filter::FilterResult r = filter::runFilter(inputs().robot, inputs().raw, options);
  ASSERT_TRUE(r.passed) << r.failure;
  ASSERT_NE(r.check.find(filter::CheckKind::kTorsoTilt), nullptr);
  EXPECT_TRUE(r.check.find(filter::CheckKind::kTorsoTilt)->passed());
  for (const double angle : {r.check.min_torso_pitch_rad, r.check.max_torso_pitch_rad, r.check.min_torso_roll_rad,
                             r.check.max_torso_roll_rad})
    EXPECT_LE(std::abs(angle), rad_from_deg(5.0));
  // The unbounded filter leans further than that: the bound is not idle.
  EXPECT_GT(std::max(-builtinResult().check.min_torso_pitch_rad, builtinResult().check.max_torso_pitch_rad), rad_from_deg(10.0));
}

// Protects determinism: the same input gives a byte-identical table.
TEST(Filter, SameInputGivesByteIdenticalTable) {
  const filter::FilterResult& first = builtinResult();
  const filter::FilterResult second =
      filter::runFilter(inputs().robot, inputs().raw, filter::FilterOptions());
  ASSERT_TRUE(first.passed && second.passed);
  EXPECT_EQ(first.table, second.table);
}

// The names of the dense check's kinds are the names report.json, tools/plot_filter_report.py and the
// filter's failure message show; renaming one breaks every reader of an existing report, so they are
// pinned here, and each is a distinct name.
TEST(DenseCheck, KindNamesAreTheReportNames) {
  const std::vector<std::string> names = {
      "torque", "normal_force", "friction_ratio", "zmp_margin", "joint_position_beyond_limit",
      "joint_speed_over_limit", "swing_sole_height", "swing_clearance_mid_step", "foot_gap",
      "swing_sole_off_ground_at_step_ends", "swing_sole_tilt_at_step_ends", "trailing_sole_drift",
      "trailing_sole_turn", "torso_tilt", "capture_point_margin", "servo_drive"};
  ASSERT_EQ(names.size(), filter::kCheckKindCount);
  for (std::size_t k = 0; k < filter::kCheckKindCount; ++k)
    EXPECT_EQ(filter::checkKindName(static_cast<filter::CheckKind>(k)), names[k]) << k;
}

// `config` with the robot's soles, as runFilter() and StepProblem set them.
filter::StepConfig withRobotSoles(filter::StepConfig config) {
  config.sole_length_m = inputs().robot.legs[robot::kRightLeg].sole_length_m;
  config.sole_width_m = inputs().robot.legs[robot::kRightLeg].sole_width_m;
  return config;
}

// The dense check of a reference with double support: every kind, once, in the enum's order.
filter::DenseCheck denseCheckOfTheReference(const filter::StepConfig& config) {
  const Inputs& in = inputs();
  const filter::RetargetReference reference(in.raw, in.robot, config.step_s);
  const filter::StateFn state = [&](double t, double* q, double* qd, double* qdd) {
    reference.state(t, q, qd, qdd);
    return filter::strideSupport(t, config.step_s, config.double_support_s);
  };
  const double weight_n = in.robot.biped.model.total_mass() * filter::kGravityM_s2;
  return filter::denseCheck(in.robot.biped, filter::CheckLimits::from_config(withRobotSoles(config), weight_n), config.step_s,
                            config.double_support_s, state, state);
}

// The report's checks carry the kinds' names, in the order of the check, and find() looks a check up by
// its kind; the report's layout (one inline object per check, six significant digits) is pinned by the
// first check's whole line.
TEST(DenseCheck, ReportNamesEachCheckByItsKind) {
  filter::FilterOptions options;
  options.step.double_support_s = 0.2;
  options.step.torso_tilt_max_rad = 0.1;  // the robustness bounds, so that their kinds are checked too
  options.step.capture_margin_m = 0.01;
  filter::FilterResult result;
  result.raw_check = denseCheckOfTheReference(options.step);
  result.check = result.raw_check;
  const std::vector<filter::ConstraintCheck>& checks = result.check.checks;
  ASSERT_EQ(checks.size(), filter::kCheckKindCount);
  for (std::size_t k = 0; k < checks.size(); ++k) {
    const auto kind = static_cast<filter::CheckKind>(k);
    EXPECT_EQ(checks[k].kind, kind) << k;
    EXPECT_EQ(result.check.find(kind), &checks[k]) << k;
  }
  const std::string json = filter::reportJson(result, options);
  std::size_t at = 0;
  for (const filter::ConstraintCheck& c : checks) {
    at = json.find(std::string("{\"name\": \"") + filter::checkKindName(c.kind) + "\", ", at);
    ASSERT_NE(at, std::string::npos) << filter::checkKindName(c.kind) << " in order\n" << json;
  }
  const filter::ConstraintCheck& torque = checks.front();
  char line[512];
  std::snprintf(line, sizeof line,
                "\n      {\"name\": \"torque\", \"unit\": \"N·m\", \"bound\": \"max\", \"limit\": %.6g, "
                "\"worst\": %.6g, \"time_s\": %.6g, \"joint\": \"%s\", \"passed\": %s}",
                torque.limit, torque.worst, torque.time_s, torque.joint.c_str(), torque.passed() ? "true" : "false");
  EXPECT_NE(json.find(line), std::string::npos) << line << "\n" << json;
  // No table: its CRC is null, and the report ends its last object and line.
  EXPECT_NE(json.find("\n  \"table_crc32\": null,\n"), std::string::npos) << json;
  EXPECT_EQ(json.rfind("\n  }\n}\n"), json.size() - 7) << json;
  // Without double support the two trailing-sole kinds are not checked, nor the bounds that are off.
  const filter::DenseCheck plain = denseCheckOfTheReference(filter::StepConfig());
  EXPECT_EQ(plain.find(filter::CheckKind::kTrailingSoleDrift), nullptr);
  EXPECT_EQ(plain.find(filter::CheckKind::kTorsoTilt), nullptr);
  EXPECT_EQ(plain.find(filter::CheckKind::kCapturePoint), nullptr);
  filter::StepConfig rigid;
  rigid.servo_damping_nm_s_per_rad = 0.0;  // the paper's |Γ| ≤ Γ_max alone
  EXPECT_EQ(denseCheckOfTheReference(rigid).find(filter::CheckKind::kServoDrive), nullptr);
}

// The margin the refinement tightens for a failed check of each kind: its value in a StepConfig, and +1
// if tightening raises it, -1 if it lowers it (μ). Kinds without one give nullptr: the switch names every
// kind, so a new kind cannot be added without saying which margin, if any, tightens it.
std::pair<double filter::StepConfig::*, int> tightenedMargin(filter::CheckKind kind) {
  using C = filter::StepConfig;
  switch (kind) {
    case filter::CheckKind::kTorque:
    case filter::CheckKind::kServoDrive: return {&C::torque_margin, +1};
    case filter::CheckKind::kNormalForce: return {&C::min_normal_force_fraction, +1};
    case filter::CheckKind::kFrictionRatio: return {&C::mu, -1};
    case filter::CheckKind::kZmpMargin: return {&C::zmp_margin_m, +1};
    case filter::CheckKind::kSwingSoleHeight: return {&C::swing_height_margin_m, +1};
    case filter::CheckKind::kSwingClearanceMidStep: return {&C::swing_clearance_m, +1};
    case filter::CheckKind::kFootGap: return {&C::foot_gap_m, +1};
    case filter::CheckKind::kCapturePoint: return {&C::capture_margin_m, +1};
    case filter::CheckKind::kTorsoTilt: return {&C::torso_tilt_max_rad, -1};
    case filter::CheckKind::kJointPosition:
    case filter::CheckKind::kJointSpeed:
    case filter::CheckKind::kSwingSoleOffGroundAtStepEnds:
    case filter::CheckKind::kSwingSoleTiltAtStepEnds:
    case filter::CheckKind::kTrailingSoleDrift:
    case filter::CheckKind::kTrailingSoleTurn: return {nullptr, 0};
  }
  return {nullptr, 0};
}

// Protects the refinement: a failed check of each kind moves its own margin, by at least the excess it
// failed by, and no other; a passed check moves nothing. The kinds, not their names, select the margin,
// so renaming a check in the report cannot turn its tightening off.
TEST(Filter, TighteningReactsToEachFailedCheckKind) {
  const std::vector<double filter::StepConfig::*> margins = {
      &filter::StepConfig::torque_margin,         &filter::StepConfig::min_normal_force_fraction,
      &filter::StepConfig::mu,                    &filter::StepConfig::zmp_margin_m,
      &filter::StepConfig::swing_height_margin_m, &filter::StepConfig::swing_clearance_m,
      &filter::StepConfig::foot_gap_m,            &filter::StepConfig::position_margin_rad,
      &filter::StepConfig::capture_margin_m,      &filter::StepConfig::torso_tilt_max_rad};
  const double weight_n = 20.0, excess = 0.003;
  filter::StepConfig before = withRobotSoles(filter::StepConfig());
  before.torso_tilt_max_rad = 0.1;  // the robustness bounds on, so that they have a value to move
  before.capture_margin_m = 0.01;
  for (std::size_t k = 0; k < filter::kCheckKindCount; ++k) {
    const auto kind = static_cast<filter::CheckKind>(k);
    filter::ConstraintCheck failed;
    failed.kind = kind;
    failed.upper = true;
    failed.limit = 1.5;
    failed.worst = failed.limit + excess;
    filter::DenseCheck check;
    check.checks = {failed};
    filter::StepConfig after = before;
    filter::tighten(after, check, weight_n);
    const auto [moved, direction] = tightenedMargin(kind);
    for (double filter::StepConfig::*margin : margins) {
      if (margin != moved) {
        EXPECT_EQ(after.*margin, before.*margin) << filter::checkKindName(kind);
        continue;
      }
      const double change = direction * (after.*margin - before.*margin);
      // Torque and normal force grow by the excess relative to their limit and the weight.
      const double least = kind == filter::CheckKind::kTorque || kind == filter::CheckKind::kServoDrive ? excess / failed.limit
                           : kind == filter::CheckKind::kNormalForce ? excess / weight_n
                                                                     : excess;
      EXPECT_GT(change, least) << filter::checkKindName(kind);
    }
    EXPECT_EQ(after.collocation_points, before.collocation_points);

    check.checks.front().worst = failed.limit - excess;  // now within its limit
    filter::StepConfig unchanged = before;
    filter::tighten(unchanged, check, weight_n);
    for (double filter::StepConfig::*margin : margins)
      EXPECT_EQ(unchanged.*margin, before.*margin) << filter::checkKindName(kind) << " passed";
  }
}

// Protects the refinement's end: a ZMP or capture-point check failed by more than the sole has tightens its
// margin only to short of the sole's half width, so the next round is still a valid step problem (which
// then fails its check and is reported) rather than one the step model rejects.
TEST(Filter, TighteningKeepsPartOfTheSole) {
  filter::StepConfig config = withRobotSoles(filter::StepConfig());
  config.double_support_s = 0.2;
  config.capture_margin_m = 0.01;
  filter::DenseCheck check;
  for (const filter::CheckKind kind : {filter::CheckKind::kZmpMargin, filter::CheckKind::kCapturePoint}) {
    filter::ConstraintCheck failed;
    failed.kind = kind;
    failed.upper = false;
    failed.limit = 0.005;
    failed.worst = -0.1;  // 105 mm outside: more than the whole sole
    check.checks.push_back(failed);
  }
  for (int round = 0; round < 3; ++round) filter::tighten(config, check, 20.0);
  const double half_sole_m = 0.5 * std::min(config.sole_length_m, config.sole_width_m);
  EXPECT_LT(config.zmp_margin_m, half_sole_m);
  EXPECT_LT(config.capture_margin_m, half_sole_m);
  EXPECT_GT(config.zmp_margin_m, 0.5 * half_sole_m);
  const Inputs& in = inputs();
  const filter::RetargetReference reference(in.raw, in.robot, config.step_s);
  EXPECT_NO_THROW(filter::StepProblem(in.robot, config, reference.step_function()));
}

// Protects the failure path: an impossible torque limit gives no table and names the failing constraint.
TEST(Filter, InfeasibleLimitsGiveNoTableAndAReason) {
  filter::FilterOptions options;
  options.step.torque_max_nm = 0.05;  // a thirtieth of the AX-12A's stall torque: it cannot even stand
  options.refinements = 0;
  options.solver.max_evaluations = 20;  // enough to show it stays infeasible, and keeps the test short
  const filter::FilterResult r = filter::runFilter(inputs().robot, inputs().raw, options);
  EXPECT_FALSE(r.passed);
  EXPECT_TRUE(r.table.empty());
  EXPECT_FALSE(r.failure.empty());
}

}  // namespace

namespace {

// Protects the dense check's purpose: a step that meets every constraint at a few collocation points
// violates some between them, the check reports which, when and by how much, and no table is written.
TEST(Filter, SparseCollocationFailsTheDenseCheckWithoutRefinement) {
  gait::filter::FilterOptions options;
  options.step.collocation_points = 5;  // the knots' spacing: the torque and ZMP are free in between
  options.refinements = 0;
  const gait::filter::FilterResult r =
      gait::filter::runFilter(inputs().robot, inputs().raw, options);
  ASSERT_TRUE(r.solution.feasible) << r.failure;  // feasible at its collocation points...
  EXPECT_FALSE(r.passed);                          // ...but not as played
  EXPECT_TRUE(r.table.empty());
  EXPECT_NE(r.failure.find(" at t = "), std::string::npos) << r.failure;
  EXPECT_NE(r.failure.find("beyond it by"), std::string::npos) << r.failure;
}

}  // namespace
