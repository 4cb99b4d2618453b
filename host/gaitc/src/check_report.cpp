#include "check_report.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "gait/common/angles.hpp"
#include "gait/common/text.hpp"
#include "gait/dynamics/kinematics.hpp"
#include "gait/simbus/ax12_drive.hpp"

namespace gaitc {
namespace {

using gait::fixed_text;
using gait::dynamics::SE3;
using gait::physics::TraceSample;

// Digits of the CSV cells: 0.01 mm, 0.001 N·m, 1 ms.
constexpr int kMetreDecimals = 5;
constexpr int kTorqueDecimals = 4;
constexpr int kTimeDecimals = 3;
constexpr int kAngleDecimals = 4;
// A frame closer than this to its body's origin adds nothing to the stick figure.
constexpr double kSamePointM = 1e-4;

// One point of the stick figure: `offset` in the frame `frame` (a frame of the model), or in body `body`'s
// frame when `frame` is -1.
struct FigurePoint {
  std::string name;
  int parent = -1;  // the point it is drawn from; -1: none
  int body = 0;
  int frame = -1;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
};

// The stick figure of the description: every body's origin joined to its parent's, every fixed link's
// origin (the feet, the soles) joined to its body's, and each sole's heel and toe joined to the sole.
std::vector<FigurePoint> figure_points(const gait::robot::Robot& robot) {
  const gait::dynamics::Model& model = robot.biped.model;
  std::vector<FigurePoint> points;
  for (std::size_t i = 0; i < model.bodies.size(); ++i)
    points.push_back({model.bodies[i].link_name, model.bodies[i].parent, static_cast<int>(i), -1, Eigen::Vector3d::Zero()});
  std::vector<int> point_of_frame(model.frames.size(), -1);
  for (std::size_t f = 0; f < model.frames.size(); ++f) {
    const auto& frame = model.frames[f];
    if (frame.placement.translation.norm() < kSamePointM) {
      point_of_frame[f] = frame.body;
      continue;
    }
    point_of_frame[f] = static_cast<int>(points.size());
    points.push_back({frame.name, frame.body, frame.body, static_cast<int>(f), Eigen::Vector3d::Zero()});
  }
  for (const gait::robot::Leg& leg : robot.legs) {
    const int sole = point_of_frame[static_cast<std::size_t>(leg.sole_frame)];
    const int heel = static_cast<int>(points.size());
    points.push_back({leg.sole_link + "_heel", sole, 0, leg.sole_frame, Eigen::Vector3d(-0.5 * leg.sole_length_m, 0.0, 0.0)});
    points.push_back({leg.sole_link + "_toe", heel, 0, leg.sole_frame, Eigen::Vector3d(0.5 * leg.sole_length_m, 0.0, 0.0)});
  }
  return points;
}

// The configuration q (model layout) of a trace sample: its torso pose and joint angles.
Eigen::VectorXd configuration(const gait::dynamics::Model& model, const TraceSample& sample) {
  Eigen::VectorXd q = gait::dynamics::neutralConfiguration(model);
  q.head<3>() = sample.base.translation;
  const Eigen::Quaterniond orientation(sample.base.rotation);
  q.segment<4>(3) << orientation.x(), orientation.y(), orientation.z(), orientation.w();
  for (std::size_t j = 0; j < sample.q_rad.size(); ++j) q[7 + static_cast<Eigen::Index>(j)] = sample.q_rad[j];
  return q;
}

// Every `stride`-th trace sample.
std::vector<const TraceSample*> decimated(const std::vector<TraceSample>& trace, std::size_t stride) {
  std::vector<const TraceSample*> kept;
  for (std::size_t k = 0; k < trace.size(); k += stride) kept.push_back(&trace[k]);
  return kept;
}

// The decimation that keeps at most `rows_max` of `samples`.
std::size_t stride_for_rows(std::size_t samples, std::size_t rows_max) {
  return std::max<std::size_t>(1, (samples + rows_max - 1) / rows_max);
}

// The decimation of the trace to about `rate_hz`.
std::size_t stride_for_rate(const gait::physics::CheckOptions& options, double rate_hz) {
  return std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(options.trace_rate_hz / rate_hz)));
}

double yaw_of(const SE3& placement) { return std::atan2(placement.rotation(1, 0), placement.rotation(0, 0)); }

// The filter's plan at walk time t: the dense-check sample at the same time of the stride (the table
// loops, so the plan repeats every stride).
struct Plan {
  std::size_t sample = 0;
  gait::dynamics::Support support = gait::dynamics::Support::kRight;
  // The sole whose frame the plan's ZMP is in: the stance sole, in double support the leading one.
  std::size_t frame_leg = gait::robot::kRightLeg;
};

std::optional<Plan> plan_at(const gait::filter::FilterResult& filter, double t_s, double walk_s) {
  const gait::filter::DenseCheck& c = filter.check;
  const double stride_s = 2.0 * filter.final_config.step_s;
  if (c.time_s.empty() || t_s < 0.0 || t_s >= walk_s || stride_s <= 0.0) return std::nullopt;
  const double phase_s = std::fmod(t_s, stride_s);
  const auto at = std::lower_bound(c.time_s.begin(), c.time_s.end(), phase_s);
  std::size_t k = static_cast<std::size_t>(at - c.time_s.begin());
  if (k == c.time_s.size() || (k > 0 && phase_s - c.time_s[k - 1] < c.time_s[k] - phase_s)) k = k > 0 ? k - 1 : 0;
  Plan plan;
  plan.sample = k;
  plan.support = static_cast<gait::dynamics::Support>(c.support[k]);
  plan.frame_leg = phase_s < filter.final_config.step_s ? gait::robot::kRightLeg : gait::robot::kLeftLeg;
  return plan;
}

// The model coordinate of each leg joint, with its servo channel, in the servo map's order.
struct LegJoint {
  std::string name;
  std::size_t channel = 0;
  std::optional<std::size_t> planned;  // its row in the filter's check
};

std::vector<LegJoint> leg_joints(const gait::robot::Robot& robot, const gait::filter::FilterResult& filter) {
  std::vector<LegJoint> joints;
  for (std::size_t k = 0; k < robot.servos.channels.size(); ++k) {
    const int m = robot.coordinate_of(robot.servos.channels[k]);
    bool in_leg = false;
    for (const gait::robot::Leg& leg : robot.legs) in_leg = in_leg || std::count(leg.joint.begin(), leg.joint.end(), m) > 0;
    if (!in_leg) continue;
    LegJoint joint{robot.servos.channels[k].joint, k, std::nullopt};
    const auto& names = filter.check.joint_names;
    const auto found = std::find(names.begin(), names.end(), joint.name);
    if (found != names.end()) joint.planned = static_cast<std::size_t>(found - names.begin());
    joints.push_back(joint);
  }
  return joints;
}

std::string cell(double value, int decimals) { return std::isfinite(value) ? fixed_text(value, decimals) : std::string(); }

}  // namespace

std::string check_verdict_text(const gait::physics::CheckResult& result, const gait::physics::CheckOptions& options) {
  if (result.fell && result.fell_before_walk)
    return "FALLS: " + result.fall_reason + ", before the walk began";
  if (result.fell)
    return "FALLS: " + result.fall_reason + " at " + fixed_text(result.fall_time_s, 2) + " s into the walk, after " +
           fixed_text(result.strides_completed, 0) + " of " + std::to_string(options.strides) + " strides";
  if (result.firmware_fell_back)
    return "FALLBACK: the firmware fell back (" + result.fallback_causes + ") without a fall";
  if (result.firmware_never_walked)
    return "NO WALK: the firmware never stood ready at the first key (last state " + result.firmware_final_state + ")";
  if (!result.slip_ok)
    return "SLIPS: a stance foot slid " + fixed_text(1e3 * result.max_slip_m, 1) + " mm in one step (limit " +
           fixed_text(1e3 * options.slip_limit_m, 0) + " mm)";
  return "WALKS: " + std::to_string(options.strides) + " strides";
}

void write_check_json(gait::JsonWriter& json, const gait::robot::Robot& robot, const CheckRun* run) {
  json.key("physics_check");
  if (run == nullptr) {
    json.null();
    return;
  }
  const gait::physics::CheckResult& r = run->result;
  const gait::physics::CheckOptions& o = run->options;
  json.begin_object();
  json.member("mode", o.firmware ? "firmware in the loop" : "open loop");
  json.member("verdict", r.fell ? "falls" : (r.slip_ok ? "walks" : "slips"));
  json.member("summary", check_verdict_text(r, o));
  json.member("walked", r.walked()).member("fell", r.fell);
  json.key("fall_time_s");
  if (r.fell) json.value(r.fall_time_s); else json.null();
  json.member("fall_reason", r.fall_reason);
  json.member("strides_planned", o.strides).member("strides_completed", r.strides_completed);
  json.member("forward_m", r.forward_m).member("lateral_m", r.lateral_m);
  json.member("heading_drift_deg", gait::deg_from_rad(r.heading_drift_rad));
  json.member("steps", r.steps).member("max_slip_m", r.max_slip_m).member("slip_limit_m", o.slip_limit_m);
  json.member("fall_tilt_deg", gait::deg_from_rad(o.fall_tilt_rad)).member("fall_height_share", o.fall_height_share);
  json.member("standing_height_m", r.standing_height_m).member("simulated_s", r.simulated_s);
  json.member("friction", o.world.friction);
  json.member("stall_torque_nm", gait::simbus::Ax12Motor::kStallTorqueReferenceNm);
  json.member("steady_torque_nm", kSteadyLoadShareOfStall * gait::simbus::Ax12Motor::kStallTorqueReferenceNm);
  const gait::robot::Leg& leg = robot.legs[gait::robot::kRightLeg];
  json.member("sole_length_m", leg.sole_length_m).member("sole_width_m", leg.sole_width_m);
  json.key("joints").begin_array();
  for (std::size_t k = 0; k < r.joints.size(); ++k) {
    const auto& channel = robot.servos.channels[k];
    json.begin_object(gait::JsonWriter::Layout::kInline);
    json.member("joint", channel.joint).member("dxl_id", static_cast<int>(channel.dxl_id));
    json.member("peak_torque_nm", r.joints[k].peak_torque_nm);
    json.member("max_tracking_units", r.joints[k].max_tracking_units);
    json.member("rms_tracking_units", r.joints[k].rms_tracking_units);
    json.end_object();
  }
  json.end_array();
  json.member("series", kCheckSeriesFile).member("frames", kCheckFramesFile).member("frame_rate_hz", kFrameRateHz);
  // The stick figure of check_frames.csv: point k is drawn from point parents[k] (-1: none).
  const std::vector<FigurePoint> points = figure_points(robot);
  json.key("figure_points").begin_array(gait::JsonWriter::Layout::kInline);
  for (const FigurePoint& p : points) json.value(p.name);
  json.end_array();
  json.key("figure_parents").begin_array(gait::JsonWriter::Layout::kInline);
  for (const FigurePoint& p : points) json.value(p.parent);
  json.end_array();
  json.end_object();
}

std::string check_series_csv(const gait::robot::Robot& robot, const gait::filter::FilterResult& filter,
                             const CheckRun& run) {
  const gait::dynamics::Model& model = robot.biped.model;
  gait::dynamics::Data data(model);
  const gait::filter::DenseCheck& plan_check = filter.check;
  const std::vector<LegJoint> joints = leg_joints(robot, filter);
  const double walk_s = run.options.strides * 2.0 * filter.final_config.step_s;  // a table is one stride
  std::string csv = "t_s,support,zmp_x_m,zmp_y_m,planned_zmp_x_m,planned_zmp_y_m,zmp_sole_x_m,zmp_sole_y_m,"
                    "planned_zmp_sole_x_m,planned_zmp_sole_y_m,r_sole_x_m,r_sole_y_m,r_sole_z_m,r_sole_yaw_rad,"
                    "l_sole_x_m,l_sole_y_m,l_sole_z_m,l_sole_yaw_rad,com_x_m,com_y_m,com_z_m,normal_force_n,tilt_deg";
  for (const LegJoint& joint : joints) csv += ",tau_" + joint.name + "_nm";
  for (const LegJoint& joint : joints) csv += ",planned_tau_" + joint.name + "_nm";
  csv += "\n";
  const double nan = std::nan("");
  const auto& trace = run.result.trace;
  for (const TraceSample* s : decimated(trace, stride_for_rows(trace.size(), kSeriesRowsMax))) {
    gait::dynamics::forwardKinematics(model, data, configuration(model, *s));
    std::array<SE3, gait::robot::kLegCount> soles;
    for (std::size_t leg = 0; leg < gait::robot::kLegCount; ++leg)
      soles[leg] = gait::dynamics::framePlacement(model, data, robot.legs[leg].sole_frame);
    const std::optional<Plan> plan = plan_at(filter, s->t_s, walk_s);
    // The planned ZMP is in the planned stance sole's frame; on the floor it is where that sole really is.
    Eigen::Vector2d zmp_sole(nan, nan), planned_sole(nan, nan), planned_world(nan, nan);
    if (plan) {
      const SE3& sole = soles[plan->frame_leg];
      const double yaw = yaw_of(sole);
      const Eigen::Rotation2Dd sole_from_floor(-yaw);
      if (s->zmp_valid) zmp_sole = sole_from_floor * (s->zmp_m - sole.translation.head<2>());
      planned_sole = Eigen::Vector2d(plan_check.zmp_x_m[plan->sample], plan_check.zmp_y_m[plan->sample]);
      planned_world = sole.translation.head<2>() + Eigen::Rotation2Dd(yaw) * planned_sole;
    }
    csv += fixed_text(s->t_s, kTimeDecimals) + "," + (plan ? gait::dynamics::supportName(plan->support) : "none");
    for (double v : {s->zmp_valid ? s->zmp_m.x() : nan, s->zmp_valid ? s->zmp_m.y() : nan, planned_world.x(),
                     planned_world.y(), zmp_sole.x(), zmp_sole.y(), planned_sole.x(), planned_sole.y()})
      csv += "," + cell(v, kMetreDecimals);
    for (const SE3& sole : soles)
      csv += "," + cell(sole.translation.x(), kMetreDecimals) + "," + cell(sole.translation.y(), kMetreDecimals) + "," +
             cell(sole.translation.z(), kMetreDecimals) + "," + cell(yaw_of(sole), kAngleDecimals);
    csv += "," + cell(s->com_m.x(), kMetreDecimals) + "," + cell(s->com_m.y(), kMetreDecimals) + "," +
           cell(s->com_m.z(), kMetreDecimals) + "," + cell(s->normal_force_n, kTimeDecimals) + "," +
           cell(gait::deg_from_rad(s->tilt_rad), kTimeDecimals);
    for (const LegJoint& joint : joints) csv += "," + cell(s->torque_nm[joint.channel], kTorqueDecimals);
    for (const LegJoint& joint : joints)
      csv += "," + cell(plan && joint.planned ? plan_check.torque_nm[*joint.planned][plan->sample] : nan, kTorqueDecimals);
    csv += "\n";
  }
  return csv;
}

std::string check_frames_csv(const gait::robot::Robot& robot, const CheckRun& run) {
  const gait::dynamics::Model& model = robot.biped.model;
  gait::dynamics::Data data(model);
  const std::vector<FigurePoint> points = figure_points(robot);
  std::string csv = "t_s";
  for (const FigurePoint& p : points)
    for (const char* axis : {"_x_m", "_y_m", "_z_m"}) csv += "," + p.name + axis;
  csv += "\n";
  for (const TraceSample* s : decimated(run.result.trace, stride_for_rate(run.options, kFrameRateHz))) {
    gait::dynamics::forwardKinematics(model, data, configuration(model, *s));
    csv += fixed_text(s->t_s, kTimeDecimals);
    for (const FigurePoint& p : points) {
      const SE3 placement = p.frame >= 0 ? gait::dynamics::framePlacement(model, data, p.frame)
                                         : data.oMi[static_cast<std::size_t>(p.body)];
      const Eigen::Vector3d at = placement.act(p.offset);
      for (int axis = 0; axis < 3; ++axis) csv += "," + fixed_text(at[axis], kMetreDecimals);
    }
    csv += "\n";
  }
  return csv;
}

}  // namespace gaitc
