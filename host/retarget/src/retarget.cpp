#include "gait/retarget/retarget.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include "gait/common/angles.hpp"
#include "gait/common/error.hpp"
#include "gait/common/text.hpp"
#include "gait/motion/gait_cycle.hpp"

namespace gait::retarget {
namespace {

using motion::Side;

// The human coordinate each joint of a robot leg takes, in the leg's chain order (robot::LegJoint); its axis
// is motion::kLegCoordinateAxesRight's.
constexpr std::array<std::string_view, robot::kLegJointCount> kLegJointCoordinates = {
    "hip_rotation", "hip_adduction", "hip_flexion", "knee_angle", "ankle_angle", "subtalar_angle"};

// Every coordinate a gait cycle carries drives exactly one robot joint, and no joint takes anything else.
constexpr bool maps_every_leg_coordinate_once() {
  if (kLegJointCoordinates.size() != motion::kLegCoordinates.size()) return false;
  for (std::string_view coordinate : motion::kLegCoordinates) {
    int uses = 0;
    for (std::string_view taken : kLegJointCoordinates) uses += taken == coordinate ? 1 : 0;
    if (uses != 1) return false;
  }
  return true;
}
static_assert(maps_every_leg_coordinate_once(), "the retarget maps each of motion::kLegCoordinates once");

robot::LegSide leg_side(Side side) { return side == Side::kRight ? robot::kRightLeg : robot::kLeftLeg; }

std::string vector_text(const Eigen::Vector3d& v) {
  std::ostringstream text;
  text.precision(3);
  text << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return text.str();
}

// +1 or −1: the direction of the robot joint relative to the human coordinate, from the URDF's axis.
int joint_sign(const robot::RobotJoint& joint, const Eigen::Vector3d& human_axis, std::string_view coordinate,
               const std::string& urdf_source) {
  const double alignment = joint.axis_in_root.dot(human_axis);
  if (std::abs(alignment) < std::cos(rad_from_deg(kAxisToleranceDeg)))
    throw InputError(urdf_source, "joint " + joint.name + ": axis " + vector_text(joint.axis_in_root) +
                                      " at q = 0 is more than " + fixed_text(kAxisToleranceDeg, 0) +
                                      " deg away from the axis of the human " + std::string(coordinate) + ", ±" +
                                      vector_text(human_axis));
  return alignment > 0.0 ? 1 : -1;
}

struct Mapping {
  std::string column;  // e.g. "knee_angle_r"
  int sign = 0;
};

// The human column and sign of every leg joint, keyed by URDF joint name: right leg, then left, each from
// the hip down.
std::vector<std::pair<std::string, Mapping>> leg_mappings(const robot::Robot& robot) {
  std::vector<std::pair<std::string, Mapping>> mappings;
  for (Side side : {Side::kRight, Side::kLeft}) {
    const robot::Leg& leg = robot.legs[leg_side(side)];
    for (std::size_t k = 0; k < robot::kLegJointCount; ++k) {
      const std::string_view coordinate = kLegJointCoordinates[k];
      const std::size_t c = static_cast<std::size_t>(
          std::find(motion::kLegCoordinates.begin(), motion::kLegCoordinates.end(), coordinate) - motion::kLegCoordinates.begin());
      const auto axis = motion::leg_coordinate_axis(c, side);  // c is in range: maps_every_leg_coordinate_once
      const Eigen::Vector3d human_axis(axis[0], axis[1], axis[2]);
      const robot::RobotJoint& joint = robot.joint_of_coordinate(leg.joint[k]);
      const int sign = joint_sign(joint, human_axis, coordinate, robot.model.source);
      mappings.push_back({joint.name, Mapping{motion::side_column(coordinate, side), sign}});
    }
  }
  return mappings;
}

// Moves knots beyond the joint's limits onto them, counting how many and how far.
void clamp_to_limits(std::vector<double>& knots, const robot::JointLimits& limits, std::size_t& clamped,
                     double& worst_excess_rad) {
  for (double& q_rad : knots) {
    const double excess_rad = std::max(limits.lower_rad - q_rad, q_rad - limits.upper_rad);
    if (excess_rad <= 0.0) continue;
    ++clamped;
    worst_excess_rad = std::max(worst_excess_rad, excess_rad);
    q_rad = std::clamp(q_rad, limits.lower_rad, limits.upper_rad);
  }
}

struct Timing {
  double period_s;
  TimingRule rule;
};

Timing choose_timing(const RetargetOptions& options, double human_period_s, const std::vector<JointTrajectory>& joints,
                     const robot::Robot& robot) {
  if (options.stride_s) return {*options.stride_s, TimingRule::kStride};
  if (options.time_scale) return {*options.time_scale * human_period_s, TimingRule::kTimeScale};
  // Speeds scale with 1 / time scale, so the slowest joint relative to its limit sets the scale.
  double scale = 1.0;
  for (const JointTrajectory& trajectory : joints) {
    if (trajectory.human_coordinate.empty()) continue;
    const robot::RobotJoint& joint = *robot.model.find_joint(trajectory.joint);
    scale = std::max(scale, trajectory.spline.peak_speed() / (kDefaultSpeedFraction * joint.limits.velocity_rad_s));
  }
  const double period_s = std::ceil(scale * human_period_s / kStrideRoundingS) * kStrideRoundingS;
  return {period_s, TimingRule::kSpeedFraction};
}

}  // namespace

motion::Motion human_leg_coordinates(const motion::Motion& robot_legs, const robot::Robot& robot) {
  motion::Motion human;
  human.source = robot_legs.source;
  human.time_s = robot_legs.time_s;
  human.period_s = robot_legs.period_s;
  for (const auto& [joint, mapping] : leg_mappings(robot)) {
    // sign is +1 or -1, so the robot angle sign * human maps back with the same sign.
    human.column_names.push_back(mapping.column);
    human.column_units.push_back(motion::CoordinateUnit::kRadian);
    std::vector<double> column = robot_legs.column(joint, "as a robot leg joint");
    for (double& value_rad : column) value_rad *= mapping.sign;
    human.columns.push_back(std::move(column));
  }
  return human;
}

RobotTrajectory retarget(const motion::Motion& stride, const robot::Robot& robot, const RetargetOptions& options) {
  if (!(stride.period_s > 0.0)) throw std::invalid_argument("retarget: the motion must be one period of a cycle");
  if (options.stride_s && options.time_scale) throw std::invalid_argument("retarget: both stride_s and time_scale set");

  RobotTrajectory result;
  result.source = stride.source;
  result.human_period_s = stride.period_s;
  const std::vector<std::pair<std::string, Mapping>> mappings = leg_mappings(robot);

  // Knots in human time first: the default timing rule needs the human joint speeds.
  for (const robot::ServoChannel& channel : robot.servos.channels) {
    const robot::RobotJoint& joint = robot.joint_of(channel);
    const auto mapped = std::find_if(mappings.begin(), mappings.end(),
                                     [&](const auto& entry) { return entry.first == channel.joint; });
    std::vector<double> knots;
    std::string column;
    int sign = 0;
    if (mapped != mappings.end()) {
      column = mapped->second.column;
      sign = mapped->second.sign;
      for (double human_rad : stride.column(column, "needed by the retarget")) knots.push_back(sign * human_rad);
    } else {
      knots.assign(stride.frame_count(), kHeldAngleRad);
    }
    std::size_t clamped = 0;
    double worst_excess_rad = 0.0;
    clamp_to_limits(knots, joint.limits, clamped, worst_excess_rad);
    if (clamped > 0) {
      result.warnings.push_back(joint.name + ": " + std::to_string(clamped) + " of " + std::to_string(knots.size()) +
                                " samples beyond the joint limits [" + fixed_text(deg_from_rad(joint.limits.lower_rad), 1) +
                                ", " + fixed_text(deg_from_rad(joint.limits.upper_rad), 1) +
                                "] deg, clamped (at most " + fixed_text(deg_from_rad(worst_excess_rad), 2) +
                                " deg beyond)");
    }
    result.joints.push_back(
        JointTrajectory{channel.joint, column, sign, PeriodicSpline(stride.period_s, std::move(knots)), clamped,
                        worst_excess_rad});
  }

  const Timing timing = choose_timing(options, stride.period_s, result.joints, robot);
  result.period_s = timing.period_s;
  result.time_scale = timing.period_s / stride.period_s;
  result.timing_rule = timing.rule;
  for (JointTrajectory& trajectory : result.joints) {
    trajectory.spline = PeriodicSpline(result.period_s, trajectory.spline.knots());
    const robot::RobotJoint& joint = *robot.model.find_joint(trajectory.joint);
    const double peak_rad_s = trajectory.spline.peak_speed();
    if (peak_rad_s > joint.limits.velocity_rad_s)
      result.warnings.push_back(joint.name + ": needs " + fixed_text(peak_rad_s, 2) + " rad/s at a " +
                                fixed_text(result.period_s, 3) + " s stride, above its " +
                                fixed_text(joint.limits.velocity_rad_s, 2) + " rad/s limit");
  }
  return result;
}

}  // namespace gait::retarget
