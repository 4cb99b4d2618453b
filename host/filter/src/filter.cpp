#include "gait/filter/filter.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "gait/common/angles.hpp"
#include "gait/common/json.hpp"
#include "gait/common/text.hpp"
#include "gait/dynamics/kinematics.hpp"
#include "gait/filter/reference.hpp"
#include "gait/filter/stride_table.hpp"
#include "gait/table/table.hpp"

namespace gait::filter {
namespace {

constexpr double kMicrosPerSecond = 1e6;
/// Progress goes to the log every this many evaluations (and at the last).
constexpr int kLogEvery = 5;
/// The knee flexion of the fallback start's crouch (rad, crouchOffset): as the stock RoboPlus Init pose
/// but shallower, so that the legs keep their reach for the step.
constexpr double kCrouchStartKneeRad = 0.6;
/// Extra tightening on top of a failed constraint's excess, so one refinement does not land exactly on
/// the limit again: 2 % of the limit's scale.
constexpr double kTighteningFraction = 0.02;
/// Tightening stops here: a torque margin above 90 % or a friction coefficient below a tenth of the
/// requested one would no longer describe the robot, only the optimiser's struggle.
constexpr double kTorqueMarginMax = 0.9;
constexpr double kFrictionFloorFraction = 0.1;
/// The ZMP and capture-point margins tighten to at most this share of the sole's half width.
constexpr double kSoleMarginMaxFraction = 0.9;
/// Fresh SLSQP starts from a stalled iterate, while its largest violation (scaled rows) is below
/// kRestartViolationMax, i.e. nearly feasible; a far-off iterate goes to the crouch start instead.
constexpr int kStalledRestarts = 4;
constexpr double kRestartViolationMax = 0.05;
/// The continuation's stages (continuationStages): torso bounds as multiples of the target's, then the
/// capture point let out of its support by these amounts (m).
constexpr double kTorsoContinuation[] = {4.0, 2.0, 1.0};
constexpr double kCaptureContinuationM[] = {0.03, 0.015};

// A symmetric crouch held still: it meets the mirror conditions and the swing sole lies flat at t = 0,
// whatever the reference looks like. The solver then moves the weight over the stance foot.
std::vector<double> crouchStart(const StepProblem& problem) {
  const int K = problem.config().control_points;
  std::vector<double> x(problem.variable_count(), 0.0);
  for (int j = 0; j < kFilteredJointCount; ++j) {
    const double q = crouchOffset(legJointOf(j)) * kCrouchStartKneeRad;
    for (int k = 0; k < K; ++k) x[j * K + k] = q;
  }
  return x;
}

// The relaxed problems the first solve goes through on its way to `target`: the paper's, without the torso
// bound and the capture point; the torso bound at four and two times its value, then its value; the
// capture point let out of the support by 30 and 15 mm. None when the target has no robustness bound.
std::vector<StepConfig> continuationStages(const StepConfig& target) {
  std::vector<StepConfig> stages;
  const bool torso = std::isfinite(target.torso_tilt_max_rad), capture = std::isfinite(target.capture_margin_m);
  if (!torso && !capture) return stages;
  StepConfig stage = target;
  stage.torso_tilt_max_rad = std::numeric_limits<double>::infinity();
  stage.capture_margin_m = -std::numeric_limits<double>::infinity();
  stages.push_back(stage);
  if (torso) {
    for (const double factor : kTorsoContinuation) {
      stage.torso_tilt_max_rad = factor * target.torso_tilt_max_rad;
      stages.push_back(stage);
    }
  }
  if (capture) {
    for (const double out_m : kCaptureContinuationM) {
      stage.capture_margin_m = target.capture_margin_m - out_m;
      stages.push_back(stage);
    }
  }
  return stages;
}

}  // namespace

void tighten(StepConfig& config, const DenseCheck& check, double weight_n) {
  // A sole margin stops short of leaving no sole: the next round then fails its check again, and the
  // filter reports that check, rather than a margin the step model rejects.
  const double sole_margin_max_m = kSoleMarginMaxFraction * 0.5 * std::min(config.sole_length_m, config.sole_width_m);
  const auto capped = [&](double margin_m) { return std::min(margin_m, sole_margin_max_m); };
  for (const ConstraintCheck& c : check.checks) {
    if (c.passed()) continue;
    const double excess = c.excess();
    const double length_step_m = excess + kTighteningFraction * config.sole_width_m;
    switch (c.kind) {
      case CheckKind::kTorque:
      case CheckKind::kServoDrive:
        config.torque_margin = std::min(kTorqueMarginMax, config.torque_margin + excess / c.limit + kTighteningFraction);
        break;
      case CheckKind::kZmpMargin: config.zmp_margin_m = capped(config.zmp_margin_m + length_step_m); break;
      case CheckKind::kFrictionRatio:
        config.mu = std::max(kFrictionFloorFraction * config.mu, config.mu - excess - kTighteningFraction * config.mu);
        break;
      case CheckKind::kNormalForce: config.min_normal_force_fraction += excess / weight_n + kTighteningFraction; break;
      case CheckKind::kSwingSoleHeight: config.swing_height_margin_m += length_step_m; break;
      case CheckKind::kSwingClearanceMidStep: config.swing_clearance_m += length_step_m; break;
      case CheckKind::kFootGap: config.foot_gap_m += length_step_m; break;
      case CheckKind::kCapturePoint: config.capture_margin_m = capped(config.capture_margin_m + length_step_m); break;
      case CheckKind::kTorsoTilt:
        config.torso_tilt_max_rad = std::max(kTighteningFraction * config.torso_tilt_max_rad,
                                             config.torso_tilt_max_rad - excess - kTighteningFraction * c.limit);
        break;
      // No margin to tighten: the joint limits hold on the control points (and so, by the convex hull,
      // on the whole spline), the step ends and the trailing sole are equalities; only the next round's
      // denser collocation acts on these.
      case CheckKind::kJointPosition:
      case CheckKind::kJointSpeed:
      case CheckKind::kSwingSoleOffGroundAtStepEnds:
      case CheckKind::kSwingSoleTiltAtStepEnds:
      case CheckKind::kTrailingSoleDrift:
      case CheckKind::kTrailingSoleTurn: break;
    }
  }
}

double robotLegLengthM(const robot::Robot& robot) {
  const dynamics::Model& model = robot.biped.model;
  dynamics::Data data(model);
  dynamics::forwardKinematics(model, data, dynamics::neutralConfiguration(model));
  const robot::Leg& leg = robot.legs[robot::kRightLeg];
  const double hip_z_m = data.oMi[static_cast<std::size_t>(leg.joint[robot::kHipPitch]) + 1].translation.z();
  return hip_z_m - dynamics::framePlacement(model, data, leg.sole_frame).translation.z();
}

FilterResult runFilter(const robot::Robot& robot, const retarget::RobotTrajectory& raw, const FilterOptions& options,
                       const LogFn& log) {
  const dynamics::Biped& biped = robot.biped;
  const auto say = [&](const std::string& line) {
    if (log) log(line);
  };
  const dynamics::Model& model = biped.model;
  const double T = options.step.step_s;
  const double S = options.step.double_support_s;
  const double weight_n = model.total_mass() * kGravityM_s2;
  FilterResult result;
  result.human_step_s = 0.5 * raw.human_period_s;
  result.froude_step_s = result.human_step_s * std::sqrt(robotLegLengthM(robot) / kHumanLegLengthM);

  const RetargetReference reference(raw, robot, T, options.crouch_rad);
  const StateFn reference_state = [&](double t, double* q, double* qd, double* qdd) {
    reference.state(t, q, qd, qdd);
    return strideSupport(t, T, S);
  };
  StepConfig config = options.step;
  config.sole_length_m = robot.legs[robot::kRightLeg].sole_length_m;
  config.sole_width_m = robot.legs[robot::kRightLeg].sole_width_m;
  const CheckLimits limits = CheckLimits::from_config(config, weight_n);
  result.raw_check = denseCheck(biped, limits, T, S, reference_state, reference_state);

  // SLSQP stalls on a nearly feasible iterate (a line search that cannot cut the violation any more);
  // starting it afresh there, with a new quasi-Newton model, usually finishes the job.
  const ProgressCallback progress = [&](const SolveProgress& p) {
    if (p.evaluation % kLogEvery == 0 || p.evaluation == 1)
      say("filter:   iteration " + std::to_string(p.evaluation) + "  cost " + fixed_text(p.cost, 6) + " rad²  largest violation " +
          fixed_text(p.max_violation, 6) + (p.worst ? std::string(" (") + constraintKindName(p.worst->kind) + ")" : ""));
  };
  const auto solveWithRestarts = [&](StepProblem& problem, const std::vector<double>& x0) {
    StepSolution solution = solveStep(problem, x0, options.solver, progress);
    result.total_evaluations += solution.evaluations;
    result.total_solve_time_s += solution.solve_time_s;
    for (int restart = 0; restart < kStalledRestarts && !solution.feasible; ++restart) {
      const double before = solution.max_violation;
      say("filter: stalled with the largest violation " + fixed_text(before, 6) + "; restarting SLSQP there");
      StepSolution again = solveStep(problem, solution.x, options.solver, progress);
      result.total_evaluations += again.evaluations;
      result.total_solve_time_s += again.solve_time_s;
      const bool better = again.feasible || again.max_violation < before;
      if (better) solution = std::move(again);
      if (!better || solution.max_violation > kRestartViolationMax) break;
    }
    return solution;
  };
  std::vector<double> x;
  for (int round = 0; round <= options.refinements; ++round) {
    StepProblem problem(robot, config, reference.step_function());
    say("filter: round " + std::to_string(round) + ", " + std::to_string(problem.variable_count()) + " variables, " +
        std::to_string(config.collocation_points) + " collocation points, torque margin " +
        fixed_text(100 * config.torque_margin, 1) + " %, ZMP margin " + fixed_text(1000 * config.zmp_margin_m, 1) +
        " mm, swing sole height margin " + fixed_text(1000 * config.swing_height_margin_m, 1) + " mm");
    bool from_reference = x.empty();
    if (from_reference) {
      x = problem.reference_fit();
      // The robustness bounds cut the reference's neighbourhood out of the feasible set; SLSQP finds
      // their gait from the paper's (unbounded) one, tightened a stage at a time.
      for (const StepConfig& stage : continuationStages(config)) {
        StepProblem relaxed(robot, stage, reference.step_function());
        const StepSolution step = solveWithRestarts(relaxed, x);
        say("filter: continuation (torso tilt " + fixed_text(deg_from_rad(stage.torso_tilt_max_rad), 1) + " deg, capture margin " +
            fixed_text(1000 * stage.capture_margin_m, 1) + " mm): largest violation " + fixed_text(step.max_violation, 6));
        x = step.x;
      }
    }
    StepSolution solution = solveWithRestarts(problem, x);
    if (!solution.feasible && from_reference) {
      say("filter: no feasible step from the reference (largest violation " + fixed_text(solution.max_violation, 4) +
          "); restarting from a symmetric crouch");
      solution = solveWithRestarts(problem, crouchStart(problem));
    }
    say("filter: " + solution.status + " after " + std::to_string(solution.evaluations) + " evaluations, " +
        fixed_text(solution.solve_time_s, 2) + " s, cost " + fixed_text(solution.cost, 6) + " rad²");
    result.solution = solution;
    result.final_config = config;
    result.refinements_used = round;
    x = solution.x;
    result.x = x;
    if (!solution.feasible) {
      const ConstraintInfo* worst = nullptr;
      const double v = problem.max_violation(x.data(), &worst);
      std::ostringstream text;
      text << "the optimiser found no step that meets every constraint at the collocation points: the largest violation is "
           << (worst ? constraintKindName(worst->kind) : "?");
      if (worst != nullptr && worst->joint >= 0) {
        // Torque rows name a model joint; velocity and periodicity rows a leg joint.
        const bool model_joint = worst->kind == ConstraintKind::kTorque;
        text << " of " << robot.coordinate_name(model_joint ? worst->joint : problem.leg_model_index()[worst->joint]);
      }
      if (worst != nullptr && worst->time_s >= 0.0) text << " at t = " << fixed_text(worst->time_s, 3) << " s";
      if (worst != nullptr) text << ", " << v * worst->scale << " " << worst->unit << " beyond its limit";
      result.failure = text.str();
      return result;
    }
    std::vector<std::uint8_t> table = writeStrideTable(problem, x, robot, {options.tick_us, options.table_name});
    TablePlayer player(table, robot);
    double disagreement = 0.0;
    const StateFn played = [&](double t, double* q, double* qd, double* qdd) {
      disagreement = player.state(static_cast<std::uint32_t>(std::llround(t * kMicrosPerSecond)), q, qd, qdd);
      return strideSupport(t, T, S);
    };
    result.check = denseCheck(biped, limits, T, S, played, reference_state, [&] { return disagreement; });
    if (result.check.passed()) {
      say("filter: the dense check passes (" + std::to_string(result.check.samples) + " samples at 1 kHz)");
      result.passed = true;
      result.table = std::move(table);
      return result;
    }
    say("filter: the dense check fails:\n" + result.check.failure_text());
    tighten(config, result.check, weight_n);
    config.collocation_points = 2 * (config.collocation_points - 1) + 1;
  }
  result.failure = "the dense check of the played table still fails after " + std::to_string(options.refinements) +
                   " refinements:\n" + result.check.failure_text();
  return result;
}

namespace {

// A number of report.json and series.csv: six significant digits, as much as a plot or a reader needs.
constexpr int kReportDigits = 6;

// A series.csv cell: "null" for a non-finite number (no ZMP without a normal force), as report.json has it.
std::string number(double v) {
  if (!std::isfinite(v)) return "null";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*g", kReportDigits, v);
  return buffer;
}

// A per-joint summary: one inline object from joint name to value.
void perJoint(JsonWriter& json, const char* key, const DenseCheck& check, const std::vector<double>& values) {
  json.key(key).begin_object(JsonWriter::Layout::kInline);
  for (std::size_t m = 0; m < values.size(); ++m) json.member(check.joint_names[m], values[m]);
  json.end_object();
}

// A range as an inline [min, max] array, in degrees.
void degreeRange(JsonWriter& json, const char* key, double min_rad, double max_rad) {
  json.key(key).begin_array(JsonWriter::Layout::kInline);
  json.value(deg_from_rad(min_rad)).value(deg_from_rad(max_rad));
  json.end_array();
}

void gaitSummary(JsonWriter& json, const DenseCheck& check) {
  json.begin_object();
  perJoint(json, "rms_deviation_deg", check, check.rms_deviation_deg);
  perJoint(json, "max_torque_ratio", check, check.max_torque_ratio);
  double worst_ratio = 0.0;
  for (double r : check.max_torque_ratio) worst_ratio = std::max(worst_ratio, r);
  json.member("max_torque_ratio_all", worst_ratio);
  json.member("min_zmp_margin_mm", 1000.0 * check.min_zmp_margin_m);
  json.member("max_friction_ratio", check.max_friction_ratio);
  json.member("min_normal_force_n", check.min_normal_force_n);
  degreeRange(json, "torso_pitch_deg", check.min_torso_pitch_rad, check.max_torso_pitch_rad);
  degreeRange(json, "torso_roll_deg", check.min_torso_roll_rad, check.max_torso_roll_rad);
  json.member("dense_check_passed", check.passed());
  json.key("checks").begin_array();
  for (const ConstraintCheck& c : check.checks) {
    json.begin_object(JsonWriter::Layout::kInline);
    json.member("name", checkKindName(c.kind));
    json.member("unit", c.unit);
    json.member("bound", c.upper ? "max" : "min");
    json.member("limit", c.limit);
    json.member("worst", c.worst);
    json.member("time_s", c.time_s);
    json.member("joint", c.joint);
    json.member("passed", c.passed());
    json.end_object();
  }
  json.end_array();
  json.end_object();
}

}  // namespace

std::string seriesCsv(const FilterResult& r) {
  const DenseCheck& f = r.check;
  const DenseCheck& raw = r.raw_check;
  // A run that failed in the optimiser never checked a table: the rows are the raw retarget's, with the
  // filtered columns empty, so that the report of a failed run still shows what the human walk asks for.
  const bool filtered = f.samples > 0;
  const std::vector<std::string>& names = raw.joint_names;
  std::ostringstream o;
  o << "time_s,support";
  for (const std::string& name : names) o << ",q_" << name << "_rad";
  for (const std::string& name : names) o << ",qref_" << name << "_rad";
  for (const std::string& name : names) o << ",tau_" << name << "_nm";
  for (const std::string& name : names) o << ",rawtau_" << name << "_nm";
  o << ",zmp_x_m,zmp_y_m,raw_zmp_x_m,raw_zmp_y_m,normal_force_n,tangential_force_n,raw_normal_force_n,"
       "raw_tangential_force_n,trailing_x_m,trailing_y_m,trailing_yaw_rad,torso_pitch_rad,torso_roll_rad,"
       "raw_torso_pitch_rad,raw_torso_roll_rad\n";
  const std::size_t n = filtered ? std::min(f.time_s.size(), raw.time_s.size()) : raw.time_s.size();
  const std::size_t nj = names.size();
  // A filtered column's cell: empty when the run has no filtered samples.
  const auto cell = [filtered](const std::vector<double>* series, std::size_t k) {
    return filtered ? number((*series)[k]) : std::string();
  };
  for (std::size_t k = 0; k < n; ++k) {
    const int support = filtered ? f.support[k] : raw.support[k];
    o << number(filtered ? f.time_s[k] : raw.time_s[k]) << "," << dynamics::supportName(static_cast<dynamics::Support>(support));
    for (std::size_t m = 0; m < nj; ++m) o << "," << cell(filtered ? &f.q_rad[m] : nullptr, k);
    // The raw retarget's own trajectory is the reference.
    for (std::size_t m = 0; m < nj; ++m) o << "," << number(raw.q_rad[m][k]);
    for (std::size_t m = 0; m < nj; ++m) o << "," << cell(filtered ? &f.torque_nm[m] : nullptr, k);
    for (std::size_t m = 0; m < nj; ++m) o << "," << number(raw.torque_nm[m][k]);
    o << "," << cell(&f.zmp_x_m, k) << "," << cell(&f.zmp_y_m, k) << "," << number(raw.zmp_x_m[k]) << ","
      << number(raw.zmp_y_m[k]) << "," << cell(&f.normal_force_n, k) << "," << cell(&f.tangential_force_n, k) << ","
      << number(raw.normal_force_n[k]) << "," << number(raw.tangential_force_n[k]);
    // Where the trailing sole stands in double support (the filtered gait's, else the raw one's).
    const DenseCheck& feet = filtered ? f : raw;
    o << "," << number(feet.trailing_x_m[k]) << "," << number(feet.trailing_y_m[k]) << "," << number(feet.trailing_yaw_rad[k]);
    o << "," << cell(&f.torso_pitch_rad, k) << "," << cell(&f.torso_roll_rad, k) << "," << number(raw.torso_pitch_rad[k]) << ","
      << number(raw.torso_roll_rad[k]) << "\n";
  }
  return o.str();
}

std::string reportJson(const FilterResult& r, const FilterOptions& options, const std::function<void(JsonWriter&)>& more) {
  JsonWriter json(2, kReportDigits);
  json.begin_object();
  json.member("passed", r.passed);
  json.member("failure", r.failure);
  json.member("step_s", options.step.step_s);
  json.member("stride_s", 2.0 * options.step.step_s);
  json.member("human_step_s", r.human_step_s);
  json.member("froude_step_s", r.froude_step_s);
  json.member("control_points_per_joint", options.step.control_points);
  json.member("variables", kFilteredJointCount * options.step.control_points);
  json.member("collocation_points", r.final_config.collocation_points);
  json.member("refinements", r.refinements_used);
  json.member("torque_max_nm", options.step.torque_max_nm);
  json.member("optimiser_torque_margin", r.final_config.torque_margin);
  json.member("mu", options.step.mu);
  json.member("zmp_margin_mm", 1000.0 * options.step.zmp_margin_m);
  json.member("solve_time_s", r.total_solve_time_s);
  json.member("iterations", r.total_evaluations);
  json.member("tracking_cost_rad2", r.solution.tracking_cost);
  json.member("solver_status", r.solution.status);
  json.member("max_interpolator_disagreement_units", r.check.max_interpolator_disagreement_units);
  // The table's CRC-32 ties a report directory to the table it describes; a failed run wrote no table.
  json.key("table_crc32");
  if (r.table.empty()) {
    json.null();
  } else {
    char text[16];
    std::snprintf(text, sizeof text, "0x%08x", table::Table(r.table, options.table_name).crc32());
    json.value(text);
  }
  json.member("double_support_s", options.step.double_support_s);
  json.member("support", options.step.double_support_s > 0.0
                             ? "double support on [0, double_support_s], right single support to step_s, double "
                               "support on [step_s, step_s + double_support_s], left single support to stride_s"
                             : "right single support on [0, step_s), left on [step_s, stride_s)");
  // A run that failed in the optimiser checked no table: there is no filtered gait to summarise.
  json.key("filtered");
  if (r.check.samples > 0) {
    gaitSummary(json, r.check);
  } else {
    json.null();
  }
  json.key("raw_retarget");
  gaitSummary(json, r.raw_check);
  if (more) more(json);
  json.end_object();
  return json.str();
}

}  // namespace gait::filter
