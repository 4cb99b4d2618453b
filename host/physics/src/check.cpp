#include "gait/physics/check.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "gait/common/angles.hpp"
#include "gait/common/error.hpp"
#include "gait/common/text.hpp"
#include "gait/dxl.h"
#include "gait/physics/servos.hpp"
#include "gait/simbus/bus.hpp"

namespace gait::physics {
namespace {

constexpr double kMicrosecondsPerSecond = 1e6;
// A foot is the support foot when the floor carries this share of the robot's weight through it, and
// stops being it when the share falls below the second (hysteresis, so that a rocking foot is not counted
// as many steps). Its slide while it supports is slip; a lightly loaded foot brushing the floor in swing
// (stock Bioloid gaits shuffle) is not.
constexpr double kStanceWeightShare = 0.6;
constexpr double kLiftWeightShare = 0.4;
// The ZMP is reported while the feet carry this share of the weight.
constexpr double kZmpWeightShare = 0.2;
// A foot off the floor for less than this has not swung: its next landing continues the same stance.
constexpr double kSwingMinS = 0.05;
// The largest SYNC_WRITE: 18 servos of 2 bytes, plus framing.
constexpr std::size_t kPacketBytes = 256;

// One SYNC_WRITE to the bus, built with the shared codec.
void sync_write(simbus::Bus& bus, std::uint8_t address, std::uint8_t bytes_per_servo, const std::vector<std::uint8_t>& ids,
                const std::vector<std::uint8_t>& data) {
  std::array<std::uint8_t, kPacketBytes> packet{};
  const std::size_t length =
      dxl_encode_sync_write(packet.data(), packet.size(), address, bytes_per_servo, ids.data(), data.data(), ids.size());
  bus.feed(packet.data(), length);
}

void write_goals(simbus::Bus& bus, const std::vector<std::uint8_t>& ids, const std::vector<double>& goal_units) {
  std::vector<std::uint8_t> data;
  for (double units : goal_units) {
    const auto goal = static_cast<std::uint16_t>(std::clamp(std::lround(units), 0L, long{AX12A_POSITION_MAX}));
    data.push_back(dxl_lo(goal));
    data.push_back(dxl_hi(goal));
  }
  sync_write(bus, AX_GOAL_POSITION, 2, ids, data);
}

double tilt_of(const dynamics::SE3& base) { return std::acos(std::clamp(base.rotation(2, 2), -1.0, 1.0)); }

// Which way the torso's up axis leans, in the start heading's frame.
std::string lean_direction(const dynamics::SE3& base, double heading_rad) {
  const Eigen::Vector3d up = base.rotation.col(2);
  const double forward = std::cos(heading_rad) * up.x() + std::sin(heading_rad) * up.y();
  const double left = -std::sin(heading_rad) * up.x() + std::cos(heading_rad) * up.y();
  if (std::abs(forward) >= std::abs(left)) return forward > 0 ? "forward" : "backward";
  return left > 0 ? "to the left" : "to the right";
}

double heading_of(const dynamics::SE3& base) { return std::atan2(base.rotation(1, 0), base.rotation(0, 0)); }

double wrap_angle(double angle) { return std::remainder(angle, 2.0 * kPi); }

}  // namespace

CheckResult run_open_loop_check(const robot::Robot& robot, const table::Table& table, const CheckOptions& options) {
  const gt_table_t& view = table.view();
  // The table's joints, as servo-map channels and coordinates.
  std::vector<const robot::ServoChannel*> table_channels;
  for (std::uint8_t j = 0; j < view.joint_count; ++j) {
    const robot::ServoChannel* channel = robot.servos.find_id(view.dxl_id[j]);
    if (channel == nullptr)
      throw InputError(table.source(), "drives Dynamixel ID " + std::to_string(view.dxl_id[j]) + ", which the robot " +
                                           robot.model.name + " (" + robot.servos.source + ") does not have");
    table_channels.push_back(channel);
  }

  World world(robot, options.world);
  const int joints = world.joint_count();
  std::vector<std::uint8_t> ids;
  for (const robot::ServoChannel& channel : robot.servos.channels) ids.push_back(channel.dxl_id);
  simbus::Bus bus(ids);
  for (std::size_t channel : options.unplugged_channels) {
    simbus::Ax12Fault fault;
    fault.absent = true;
    bus.servo(ids.at(channel))->set_fault(fault);
  }
  ServoRig rig(robot, options.motor);

  // Standing in the zero pose, servos at power-up, then configured and powered.
  world.place_standing(Eigen::VectorXd::Zero(joints));
  if (options.initial_roll_rad != 0.0 || options.initial_pitch_rad != 0.0)
    world.tilt(options.initial_roll_rad, options.initial_pitch_rad);
  rig.power_up(world, bus);
  std::vector<std::uint8_t> slopes(ids.size() * 2, simbus::ax12_default::kComplianceSlope);
  for (std::size_t k = 0; k < ids.size(); ++k) {
    std::uint8_t slope = options.compliance_slope ? static_cast<std::uint8_t>(*options.compliance_slope) : simbus::ax12_default::kComplianceSlope;
    for (const auto& [id, value] : options.compliance_slope_by_id)
      if (id == ids[k]) slope = value;
    slopes[2 * k] = slopes[2 * k + 1] = slope;
  }
  sync_write(bus, AX_CW_COMPLIANCE_SLOPE, 2, ids, slopes);

  // Goals in servo-map order: the zero pose, until READY and the table move them.
  std::vector<double> standing_units, first_key_units;
  for (const robot::ServoChannel& channel : robot.servos.channels) standing_units.push_back(channel.units_from_rad(0.0));
  first_key_units = standing_units;
  const std::vector<std::int32_t> first_q = table.sample_q(0);
  std::vector<std::size_t> channel_of_table_joint;
  for (std::size_t j = 0; j < table_channels.size(); ++j) {
    const auto k = static_cast<std::size_t>(table_channels[j] - robot.servos.channels.data());
    channel_of_table_joint.push_back(k);
    first_key_units[k] = static_cast<double>(first_q[j]) / GT_POS_ONE;
  }
  if (options.torque_on) {
    sync_write(bus, AX_TORQUE_ENABLE, 1, ids, std::vector<std::uint8_t>(ids.size(), 1));
    write_goals(bus, ids, standing_units);
  }

  // The schedule, in microseconds from the start of the walk (negative: standing and READY).
  double ready_move_s = 0.0;
  for (std::size_t k = 0; k < ids.size(); ++k)
    ready_move_s = std::max(ready_move_s, std::abs(first_key_units[k] - standing_units[k]) / options.ready_speed_units_s);
  const double pre_walk_s = options.settle_s + ready_move_s + options.ready_pause_s;
  const double period_s = view.duration_us / kMicrosecondsPerSecond;
  const double walk_s = options.strides * period_s;
  const double total_s = pre_walk_s + walk_s + options.hold_after_s;
  const double step_s = world.step_s();
  const double tick_s = view.tick_us / kMicrosecondsPerSecond;
  const double weight_n = world.total_mass_kg() * options.world.gravity_m_s2;

  CheckResult result;
  result.joints.assign(ids.size(), {});
  std::vector<double> tracking_sum_sq(ids.size(), 0.0);
  std::size_t tracking_samples = 0;
  std::vector<double> goals = standing_units;
  double next_tick_s = 0.0, next_trace_s = 0.0;
  const double trace_period_s = 1.0 / options.trace_rate_hz;
  dynamics::SE3 walk_start_base;
  double start_heading = 0.0;
  // Stance tracking per foot: where the sole was when it took weight.
  std::array<bool, robot::kLegCount> stance{};
  std::array<Eigen::Vector2d, robot::kLegCount> slide_m{};
  slide_m.fill(Eigen::Vector2d::Zero());
  std::array<dynamics::SE3, robot::kLegCount> previous_sole{};
  std::array<Eigen::Vector3d, robot::kLegCount> previous_cop{};
  std::array<bool, robot::kLegCount> ever_loaded{};
  std::array<double, robot::kLegCount> airborne_s{}, lifted_s{};
  const std::array<int, robot::kLegCount> sole_frames{robot.legs[robot::kRightLeg].sole_frame,
                                                       robot.legs[robot::kLeftLeg].sole_frame};

  start_heading = heading_of(world.base_placement());
  const auto steps_total = static_cast<std::int64_t>(std::llround(total_s / step_s));
  for (std::int64_t n = 0; n < steps_total; ++n) {
    const double elapsed_s = static_cast<double>(n) * step_s;
    const double t_s = elapsed_s - pre_walk_s;  // walk time
    const bool walking = t_s >= 0.0 && t_s < walk_s;
    // The control tick: new goals, as the firmware would send them.
    if (options.torque_on && elapsed_s + 1e-9 >= next_tick_s) {
      next_tick_s += tick_s;
      const double since_settle_s = elapsed_s - options.settle_s;
      if (t_s >= 0.0) {
        const double played_s = std::min(t_s, walk_s);
        const auto played_us = static_cast<std::uint32_t>(std::llround(played_s * kMicrosecondsPerSecond));
        const std::vector<std::int32_t> pos_q = table.sample_q(played_us);
        for (std::size_t j = 0; j < pos_q.size(); ++j)
          goals[channel_of_table_joint[j]] = static_cast<double>(gt_goal_position(pos_q[j]));
      } else if (since_settle_s >= 0.0) {
        // READY, as the firmware ramps (app.c ramp_plan): every joint on one straight line in joint
        // space, the longest move at ready_speed, so that all arrive together.
        const double share = ready_move_s > 0.0 ? std::min(1.0, since_settle_s / ready_move_s) : 1.0;
        for (std::size_t k = 0; k < ids.size(); ++k)
          goals[k] = standing_units[k] + share * (first_key_units[k] - standing_units[k]);
      }
      write_goals(bus, ids, goals);
    }
    if (t_s >= 0.0 && result.standing_height_m == 0.0) {
      walk_start_base = world.base_placement();
      result.standing_height_m = walk_start_base.translation.z();
    }
    if (options.push && t_s >= options.push->at_s && t_s < options.push->at_s + options.push->duration_s)
      world.push_base(options.push->impulse_n_s / options.push->duration_s);

    rig.command(world, bus);
    world.step();
    rig.sense(world, bus);
    bus.step(options.world.step_us);

    const dynamics::SE3 base = world.base_placement();
    const double tilt = tilt_of(base);
    // Floor reaction and centre of pressure; each foot's share for its stance.
    double fz = 0.0;
    Eigen::Vector2d moment = Eigen::Vector2d::Zero();
    std::array<double, robot::kLegCount> foot_fz{};
    std::array<Eigen::Vector3d, robot::kLegCount> foot_moment{};
    foot_moment.fill(Eigen::Vector3d::Zero());
    for (const GroundContact& contact : world.ground_contacts()) {
      fz += contact.force_n.z();
      moment += contact.force_n.z() * contact.point_m.head<2>();
      for (std::size_t leg = 0; leg < robot::kLegCount; ++leg)
        if (robot.biped.model.frames[static_cast<std::size_t>(sole_frames[leg])].body == contact.body) {
          foot_fz[leg] += contact.force_n.z();
          foot_moment[leg] += contact.force_n.z() * contact.point_m;
        }
    }

    if (walking) {
      for (std::size_t k = 0; k < ids.size(); ++k) {
        const simbus::Ax12* servo = bus.servo(ids[k]);
        const double error = std::abs(static_cast<double>(servo->goal_position()) - servo->present_position());
        JointFigures& figures = result.joints[k];
        figures.peak_torque_nm = std::max(figures.peak_torque_nm, std::abs(rig.torque_nm(world, k)));
        figures.max_tracking_units = std::max(figures.max_tracking_units, error);
        tracking_sum_sq[k] += error * error;
      }
      ++tracking_samples;
      for (std::size_t leg = 0; leg < robot::kLegCount; ++leg) {
        const bool loaded = foot_fz[leg] > (stance[leg] ? kLiftWeightShare : kStanceWeightShare) * weight_n;
        const dynamics::SE3 sole = world.frame_placement(sole_frames[leg]);
        airborne_s[leg] = loaded ? 0.0 : airborne_s[leg] + step_s;
        if (loaded && !stance[leg]) {
          // A landing after a real swing is a new step; after a flicker of the contact, the same stance.
          if (!ever_loaded[leg] || lifted_s[leg] >= kSwingMinS) {
            slide_m[leg] = Eigen::Vector2d::Zero();
            ++result.steps;
          }
          ever_loaded[leg] = true;
        } else if (loaded) {
          // Slip: how far the foot's material point under its centre of pressure moved over the floor since
          // the landing (summed step by step, so that jitter cancels and a steady slide adds up). A foot rolling over an edge or its heel does not slide there; one sliding does.
          const Eigen::Vector3d moved = sole.act(previous_sole[leg].inverse().act(previous_cop[leg]));
          slide_m[leg] += (moved - previous_cop[leg]).head<2>();
          result.max_slip_m = std::max(result.max_slip_m, slide_m[leg].norm());
        }
        if (loaded) previous_cop[leg] = foot_moment[leg] / foot_fz[leg];
        previous_sole[leg] = sole;
        lifted_s[leg] = airborne_s[leg];
        stance[leg] = loaded;
      }
    }

    if (elapsed_s + 1e-9 >= next_trace_s) {
      next_trace_s += trace_period_s;
      TraceSample sample;
      sample.t_s = t_s;
      sample.base = base;
      for (int j = 0; j < joints; ++j) sample.q_rad.push_back(world.joint_angle_rad(j));
      for (std::size_t k = 0; k < ids.size(); ++k) {
        sample.torque_nm.push_back(rig.torque_nm(world, k));
        sample.goal_units.push_back(bus.servo(ids[k])->goal_position());
      }
      sample.com_m = world.center_of_mass_m();
      sample.normal_force_n = fz;
      sample.zmp_valid = fz > kZmpWeightShare * weight_n;
      if (sample.zmp_valid) sample.zmp_m = moment / fz;
      sample.tilt_rad = tilt;
      result.trace.push_back(std::move(sample));
    }

    // The verdict: tilt at any time (standing up included), then height once walking (READY may crouch).
    std::string reason;
    if (tilt > options.fall_tilt_rad)
      reason = "torso tilted " + fixed_text(deg_from_rad(tilt), 0) + " deg " + lean_direction(base, start_heading) +
               (t_s < 0.0 ? " while moving to the first key" : "");
    else if (t_s >= 0.0 && base.translation.z() < options.fall_height_share * result.standing_height_m)
      reason = "torso sank to " + fixed_text(100.0 * base.translation.z() / result.standing_height_m, 0) +
               " % of its standing height, leaning " + lean_direction(base, start_heading);
    if (!reason.empty()) {
      result.fell = true;
      result.fall_time_s = t_s;
      result.fall_reason = reason;
      break;
    }
  }

  const double walked_s = result.fell ? std::max(0.0, result.fall_time_s) : walk_s;
  if (result.standing_height_m == 0.0) walk_start_base = world.base_placement();
  result.strides_completed = period_s > 0.0 ? std::floor(walked_s / period_s + 1e-9) : 0.0;
  result.simulated_s = static_cast<double>(world.time_us()) / kMicrosecondsPerSecond;
  const dynamics::SE3 end_base = world.base_placement();
  const Eigen::Vector2d travel = (end_base.translation - walk_start_base.translation).head<2>();
  result.forward_m = std::cos(start_heading) * travel.x() + std::sin(start_heading) * travel.y();
  result.lateral_m = -std::sin(start_heading) * travel.x() + std::cos(start_heading) * travel.y();
  result.heading_drift_rad = wrap_angle(heading_of(end_base) - start_heading);
  for (std::size_t k = 0; k < ids.size(); ++k)
    result.joints[k].rms_tracking_units = tracking_samples ? std::sqrt(tracking_sum_sq[k] / static_cast<double>(tracking_samples)) : 0.0;
  result.slip_ok = result.max_slip_m <= options.slip_limit_m;
  return result;
}

}  // namespace gait::physics
