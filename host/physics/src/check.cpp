#include "gait/physics/check.hpp"

#include <algorithm>
#include <chrono>
#include <thread>
#include <array>
#include <cmath>
#include <deque>
#include <memory>
#include <random>
#include <string>

#include "gait/common/angles.hpp"
#include "gait/common/error.hpp"
#include "gait/common/text.hpp"
#include "gait/dxl.h"
#include "gait/physics/gyro.hpp"
#include "gait/physics/servos.hpp"
#include "gait/simbus/bus.hpp"

#include <unistd.h>

extern "C" {
#include "app.h"
#include "bioloid.h"
#include "board_posix.h"
}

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
// Firmware in the loop: how long the robot may take to boot, calibrate and reach the first key before the
// run gives up, and how long it is watched after a fallback began (the crouch, torque off, the fall).
constexpr double kFirmwareStartLimitS = 20.0;
constexpr double kAfterFallbackS = 2.0;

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

std::string fallback_causes_text(std::uint32_t causes) {
  static const std::pair<std::uint32_t, const char*> kNames[] = {
      {FALLBACK_SERVO_OVERLOAD, "servo overload"}, {FALLBACK_SERVO_OVERHEAT, "servo overheating"},
      {FALLBACK_SERVO_VOLTAGE, "servo input voltage"}, {FALLBACK_SERVO_TIMEOUT, "servo not answering"},
      {FALLBACK_SERVO_CORRUPT, "servo replies corrupt"}, {FALLBACK_BATTERY_LOW, "battery low"},
      {FALLBACK_FALL_TILT, "fall (tilt)"}, {FALLBACK_FALL_RATE, "fall (rate)"},
      {FALLBACK_GYRO_LOST, "gyro lost"}, {FALLBACK_COMMAND, "command"},
  };
  std::string text;
  for (const auto& [bit, name] : kNames)
    if (causes & bit) text += (text.empty() ? "" : ", ") + std::string(name);
  return text.empty() ? "unknown" : text;
}

// One check run: the world with the robot standing on it, the bus of simulated servos on its joints, and
// everything the verdict and figures are made of, observed after every physics step. The two drivers
// below (the open-loop player and the firmware) only decide what goals the bus gets.
class Run {
 public:
  Run(const robot::Robot& robot, const table::Table& table, const CheckOptions& options)
      : robot_(robot), options_(options), world_(robot, options.world), bus_(ids_of(robot)), rig_(robot, options.motor) {
    const gt_table_t& view = table.view();
    for (std::uint8_t j = 0; j < view.joint_count; ++j) {
      const robot::ServoChannel* channel = robot.servos.find_id(view.dxl_id[j]);
      if (channel == nullptr)
        throw InputError(table.source(), "drives Dynamixel ID " + std::to_string(view.dxl_id[j]) + ", which the robot " +
                                             robot.model.name + " (" + robot.servos.source + ") does not have");
      channel_of_table_joint_.push_back(static_cast<std::size_t>(channel - robot.servos.channels.data()));
    }
    ids_ = ids_of(robot);
    for (std::size_t k = 0; k < options.motors.size() && k < ids_.size(); ++k) rig_.set_motor(k, options.motors[k]);
    for (std::size_t channel : options.unplugged_channels) {
      simbus::Ax12Fault fault;
      fault.absent = true;
      bus_.servo(ids_.at(channel))->set_fault(fault);
    }
    // Standing in the zero pose, the servos at power-up and configured (slopes) but not yet powered.
    world_.place_standing(Eigen::VectorXd::Zero(world_.joint_count()));
    if (options.initial_roll_rad != 0.0 || options.initial_pitch_rad != 0.0)
      world_.tilt(options.initial_roll_rad, options.initial_pitch_rad);
    rig_.power_up(world_, bus_);
    std::vector<std::uint8_t> slopes(ids_.size() * 2);
    for (std::size_t k = 0; k < ids_.size(); ++k) {
      auto slope = static_cast<std::uint8_t>(options.compliance_slope.value_or(simbus::ax12_default::kComplianceSlope));
      for (const auto& [id, value] : options.compliance_slope_by_id)
        if (id == ids_[k]) slope = value;
      slopes[2 * k] = slopes[2 * k + 1] = slope;
    }
    sync_write(bus_, AX_CW_COMPLIANCE_SLOPE, 2, ids_, slopes);
    // Powered, holding the zero pose: a real robot is held up by hand until its controller moves it; here
    // the servos do it, so the run starts standing still (the firmware calibrates its gyro at rest).
    for (const robot::ServoChannel& channel : robot.servos.channels) standing_units_.push_back(channel.units_from_rad(0.0));
    if (options.torque_on) {
      sync_write(bus_, AX_TORQUE_ENABLE, 1, ids_, std::vector<std::uint8_t>(ids_.size(), 1));
      write_goals(bus_, ids_, standing_units_);
    }

    weight_n_ = world_.total_mass_kg() * options.world.gravity_m_s2;
    start_heading_ = heading_of(world_.base_placement());
    walk_start_base_ = world_.base_placement();
    result_.joints.assign(ids_.size(), {});
    tracking_sum_sq_.assign(ids_.size(), 0.0);
    slide_m_.fill(Eigen::Vector2d::Zero());
    sole_frames_ = {robot.legs[robot::kRightLeg].sole_frame, robot.legs[robot::kLeftLeg].sole_frame};
  }

  World& world() { return world_; }
  const std::vector<double>& standing_units() const { return standing_units_; }
  simbus::Bus& bus() { return bus_; }
  const std::vector<std::uint8_t>& ids() const { return ids_; }
  const std::vector<std::size_t>& channel_of_table_joint() const { return channel_of_table_joint_; }
  bool fell() const { return result_.fell; }
  double time_s() const { return static_cast<double>(world_.time_us()) / kMicrosecondsPerSecond; }

  // The walk starts now: travel, heading and the standing height count from here.
  void start_walk() {
    walk_start_s_ = time_s();
    walk_start_base_ = world_.base_placement();
    result_.standing_height_m = walk_start_base_.translation.z();
    walking_ = true;
  }
  void end_walk() {
    if (walking_) walk_end_s_ = time_s();
    walking_ = false;
  }
  bool walking() const { return walking_; }
  // When the walk is to start (run time), for times of a run that ends before it does.
  void plan_walk_start(double run_s) { planned_walk_start_s_ = run_s; }
  double walk_time_s() const { return walk_start_s_ ? time_s() - *walk_start_s_ : 0.0; }

  // One physics step and its observation.
  void step() {
    if (options_.push && walk_start_s_) {
      const double t = walk_time_s();
      if (t >= options_.push->at_s && t < options_.push->at_s + options_.push->duration_s)
        world_.push_base(options_.push->impulse_n_s / options_.push->duration_s);
    }
    rig_.command(world_, bus_);
    world_.step();
    rig_.sense(world_, bus_);
    bus_.step(options_.world.step_us);
    observe();
  }

  // The walk's time of a run time (negative before the walk started).
  double walk_time_of(double run_s) const { return run_s - walk_start_s_.value_or(time_s()); }

  CheckResult finish(double period_s, double walk_s) {
    // Times become walk times.
    const double start = walk_start_s_.value_or(planned_walk_start_s_.value_or(time_s()));
    for (TraceSample& sample : result_.trace) sample.t_s -= start;
    for (FirmwareState& state : result_.firmware_states) state.t_s -= start;
    if (result_.fell) result_.fall_time_s -= start;
    if (result_.firmware_fell_back) result_.fallback_time_s -= start;
    const double walked_s = result_.fell ? std::max(0.0, result_.fall_time_s)
                            : walk_end_s_ ? *walk_end_s_ - start
                                          : std::min(walk_s, walk_time_s());
    result_.strides_completed =
        period_s > 0.0 && walk_start_s_ ? std::min<double>(options_.strides, std::floor(walked_s / period_s + 1e-9)) : 0.0;
    result_.simulated_s = time_s();
    const dynamics::SE3 end_base = world_.base_placement();
    const Eigen::Vector2d travel = (end_base.translation - walk_start_base_.translation).head<2>();
    result_.forward_m = std::cos(start_heading_) * travel.x() + std::sin(start_heading_) * travel.y();
    result_.lateral_m = -std::sin(start_heading_) * travel.x() + std::cos(start_heading_) * travel.y();
    result_.heading_drift_rad = wrap_angle(heading_of(end_base) - start_heading_);
    for (std::size_t k = 0; k < ids_.size(); ++k)
      result_.joints[k].rms_tracking_units =
          tracking_samples_ ? std::sqrt(tracking_sum_sq_[k] / static_cast<double>(tracking_samples_)) : 0.0;
    for (std::size_t leg = 0; leg < robot::kLegCount; ++leg)
      if (ever_loaded_[leg]) result_.step_slips_m.push_back(stance_slip_m_[leg]);  // the stances still open
    result_.slip_ok = result_.max_slip_m <= options_.slip_limit_m;
    return std::move(result_);
  }

  CheckResult& result() { return result_; }

 private:
  static std::vector<std::uint8_t> ids_of(const robot::Robot& robot) {
    std::vector<std::uint8_t> ids;
    for (const robot::ServoChannel& channel : robot.servos.channels) ids.push_back(channel.dxl_id);
    return ids;
  }

  void observe() {
    const dynamics::SE3 base = world_.base_placement();
    const double tilt = tilt_of(base);
    // Floor reaction and centre of pressure; each foot's share for its stance.
    double fz = 0.0;
    Eigen::Vector3d floor_force = Eigen::Vector3d::Zero();
    Eigen::Vector2d moment = Eigen::Vector2d::Zero();
    std::array<double, robot::kLegCount> foot_fz{};
    std::array<Eigen::Vector3d, robot::kLegCount> foot_moment{};
    foot_moment.fill(Eigen::Vector3d::Zero());
    for (const GroundContact& contact : world_.ground_contacts()) {
      fz += contact.force_n.z();
      floor_force += contact.force_n;
      moment += contact.force_n.z() * contact.point_m.head<2>();
      for (std::size_t leg = 0; leg < robot::kLegCount; ++leg)
        if (robot_.biped.model.frames[static_cast<std::size_t>(sole_frames_[leg])].body == contact.body) {
          foot_fz[leg] += contact.force_n.z();
          foot_moment[leg] += contact.force_n.z() * contact.point_m;
        }
    }

    if (walking_) {
      for (std::size_t k = 0; k < ids_.size(); ++k) {
        const simbus::Ax12* servo = bus_.servo(ids_[k]);
        const double error = std::abs(static_cast<double>(servo->goal_position()) - servo->present_position());
        JointFigures& figures = result_.joints[k];
        figures.peak_torque_nm = std::max(figures.peak_torque_nm, std::abs(rig_.torque_nm(world_, k)));
        figures.max_tracking_units = std::max(figures.max_tracking_units, error);
        tracking_sum_sq_[k] += error * error;
      }
      ++tracking_samples_;
      const Eigen::Vector3d rate = world_.base_angular_velocity_local();
      result_.peak_roll_rate_deg_s = std::max(result_.peak_roll_rate_deg_s, std::abs(deg_from_rad(rate.x())));
      result_.peak_pitch_rate_deg_s = std::max(result_.peak_pitch_rate_deg_s, std::abs(deg_from_rad(rate.y())));
      const double step_s = world_.step_s();
      for (std::size_t leg = 0; leg < robot::kLegCount; ++leg) {
        const bool loaded = foot_fz[leg] > (stance_[leg] ? kLiftWeightShare : kStanceWeightShare) * weight_n_;
        const dynamics::SE3 sole = world_.frame_placement(sole_frames_[leg]);
        airborne_s_[leg] = loaded ? 0.0 : airborne_s_[leg] + step_s;
        if (loaded && !stance_[leg]) {
          // A landing after a real swing is a new step; after a flicker of the contact, the same stance.
          if (!ever_loaded_[leg] || lifted_s_[leg] >= kSwingMinS) {
            if (ever_loaded_[leg]) result_.step_slips_m.push_back(stance_slip_m_[leg]);
            slide_m_[leg] = Eigen::Vector2d::Zero();
            stance_slip_m_[leg] = 0.0;
            ++result_.steps;
          }
          ever_loaded_[leg] = true;
        } else if (loaded) {
          // Slip: how far the foot's material point under its centre of pressure moved over the floor since
          // the landing (summed step by step, so that jitter cancels and a steady slide adds up). A foot
          // rolling over an edge or its heel does not slide there; one sliding does.
          const Eigen::Vector3d moved = sole.act(previous_sole_[leg].inverse().act(previous_cop_[leg]));
          slide_m_[leg] += (moved - previous_cop_[leg]).head<2>();
          stance_slip_m_[leg] = std::max(stance_slip_m_[leg], slide_m_[leg].norm());
          result_.max_slip_m = std::max(result_.max_slip_m, stance_slip_m_[leg]);
        }
        if (loaded) previous_cop_[leg] = foot_moment[leg] / foot_fz[leg];
        previous_sole_[leg] = sole;
        lifted_s_[leg] = airborne_s_[leg];
        stance_[leg] = loaded;
      }
    }

    fz_sum_ += fz;
    floor_force_sum_ += floor_force;
    moment_sum_ += moment;
    ++steps_since_trace_;
    const double now_s = time_s();
    if (now_s + 1e-9 >= next_trace_s_) {
      next_trace_s_ += 1.0 / options_.trace_rate_hz;
      TraceSample sample;
      sample.t_s = now_s;
      sample.base = base;
      for (int j = 0; j < world_.joint_count(); ++j) sample.q_rad.push_back(world_.joint_angle_rad(j));
      for (std::size_t k = 0; k < ids_.size(); ++k) {
        sample.torque_nm.push_back(rig_.torque_nm(world_, k));
        sample.goal_units.push_back(bus_.servo(ids_[k])->goal_position());
      }
      sample.com_m = world_.center_of_mass_m();
      // Floor force and centre of pressure averaged over the steps since the last sample: the servos'
      // hunting shakes the robot faster than the trace samples, and a sampled value would alias it.
      const double steps = static_cast<double>(std::max<std::size_t>(1, steps_since_trace_));
      sample.normal_force_n = fz_sum_ / steps;
      sample.floor_force_n = floor_force_sum_ / steps;
      sample.zmp_valid = sample.normal_force_n > kZmpWeightShare * weight_n_;
      if (sample.zmp_valid) sample.zmp_m = moment_sum_ / fz_sum_;
      fz_sum_ = 0.0;
      floor_force_sum_.setZero();
      moment_sum_.setZero();
      steps_since_trace_ = 0;
      sample.tilt_rad = tilt;
      result_.trace.push_back(std::move(sample));
    }

    if (result_.fell) return;
    // The verdict: tilt at any time (standing up included), then height once walking (READY may crouch).
    std::string reason;
    if (tilt > options_.fall_tilt_rad)
      reason = "torso tilted " + fixed_text(deg_from_rad(tilt), 0) + " deg " + lean_direction(base, start_heading_) +
               (walk_start_s_ ? "" : " while moving to the first key");
    else if (walk_start_s_ && base.translation.z() < options_.fall_height_share * result_.standing_height_m)
      reason = "torso sank to " + fixed_text(100.0 * base.translation.z() / result_.standing_height_m, 0) +
               " % of its standing height, leaning " + lean_direction(base, start_heading_);
    if (!reason.empty()) {
      result_.fell = true;
      result_.fell_before_walk = !walk_start_s_.has_value();
      result_.fall_time_s = now_s;
      result_.fall_reason = reason;
    }
  }

  const robot::Robot& robot_;
  const CheckOptions& options_;
  World world_;
  simbus::Bus bus_;
  ServoRig rig_;
  std::vector<std::uint8_t> ids_;
  std::vector<std::size_t> channel_of_table_joint_;
  std::vector<double> standing_units_;  // the zero pose's goals, servo-map order
  double weight_n_ = 0.0;
  double start_heading_ = 0.0;
  dynamics::SE3 walk_start_base_;
  std::optional<double> walk_start_s_, walk_end_s_, planned_walk_start_s_;
  bool walking_ = false;
  CheckResult result_;
  std::vector<double> tracking_sum_sq_;
  std::size_t tracking_samples_ = 0;
  double next_trace_s_ = 0.0;
  // Floor force sums since the last trace sample.
  double fz_sum_ = 0.0;
  Eigen::Vector3d floor_force_sum_ = Eigen::Vector3d::Zero();
  Eigen::Vector2d moment_sum_ = Eigen::Vector2d::Zero();
  std::size_t steps_since_trace_ = 0;
  // Stance tracking per foot.
  std::array<int, robot::kLegCount> sole_frames_{};
  std::array<bool, robot::kLegCount> stance_{};
  std::array<bool, robot::kLegCount> ever_loaded_{};
  std::array<double, robot::kLegCount> airborne_s_{}, lifted_s_{};
  std::array<Eigen::Vector2d, robot::kLegCount> slide_m_{};
  std::array<double, robot::kLegCount> stance_slip_m_{};  // the largest slide of the stance so far
  std::array<dynamics::SE3, robot::kLegCount> previous_sole_{};
  std::array<Eigen::Vector3d, robot::kLegCount> previous_cop_{};
};

// The firmware's Dynamixel port on the simulated bus: what it sends is fed to the bus at once, and the
// servos' replies come back as received bytes (their return delay, 0.5 ms, is within the tick).
struct BusLink {
  simbus::Bus* bus = nullptr;
  std::deque<std::uint8_t> replies;

  static void tx(void* ctx, const std::uint8_t* bytes, std::size_t length) {
    auto* link = static_cast<BusLink*>(ctx);
    for (const auto& status : link->bus->feed(bytes, length))
      link->replies.insert(link->replies.end(), status.bytes.begin(), status.bytes.end());
  }
  static std::size_t rx(void* ctx, std::uint8_t* out, std::size_t capacity) {
    auto* link = static_cast<BusLink*>(ctx);
    std::size_t n = 0;
    for (; n < capacity && !link->replies.empty(); ++n) {
      out[n] = link->replies.front();
      link->replies.pop_front();
    }
    return n;
  }
};

}  // namespace

CheckResult run_open_loop_check(const robot::Robot& robot, const table::Table& table, const CheckOptions& options) {
  Run run(robot, table, options);
  const std::vector<std::uint8_t>& ids = run.ids();
  const gt_table_t& view = table.view();

  // Goals in servo-map order: the zero pose, until READY and the table move them.
  const std::vector<double>& standing_units = run.standing_units();
  std::vector<double> first_key_units = standing_units;
  const std::vector<std::int32_t> first_q = table.sample_q(0);
  for (std::size_t j = 0; j < first_q.size(); ++j)
    first_key_units[run.channel_of_table_joint()[j]] = static_cast<double>(first_q[j]) / GT_POS_ONE;

  // The schedule, in seconds of run time: settle, READY, pause, the walk, the hold.
  double ready_move_s = 0.0;
  for (std::size_t k = 0; k < ids.size(); ++k)
    ready_move_s = std::max(ready_move_s, std::abs(first_key_units[k] - standing_units[k]) / options.ready_speed_units_s);
  const double walk_start_s = options.settle_s + ready_move_s + options.ready_pause_s;
  run.plan_walk_start(walk_start_s);
  const double period_s = view.duration_us / kMicrosecondsPerSecond;
  const double walk_s = options.strides * period_s;
  const double total_s = walk_start_s + walk_s + options.hold_after_s;
  const double step_s = run.world().step_s();
  const double tick_s = view.tick_us / kMicrosecondsPerSecond;

  std::vector<double> goals = standing_units;
  double next_tick_s = 0.0;
  const auto steps_total = static_cast<std::int64_t>(std::llround(total_s / step_s));
  for (std::int64_t n = 0; n < steps_total && !run.fell(); ++n) {
    const double now_s = static_cast<double>(n) * step_s;
    if (!run.walking() && now_s + 1e-9 >= walk_start_s && now_s < walk_start_s + walk_s) run.start_walk();
    if (run.walking() && now_s + 1e-9 >= walk_start_s + walk_s) run.end_walk();
    // The control tick: new goals, as the firmware would send them.
    if (options.torque_on && now_s + 1e-9 >= next_tick_s) {
      next_tick_s += tick_s;
      const double since_settle_s = now_s - options.settle_s;
      if (now_s + 1e-9 >= walk_start_s) {
        const double played_s = std::min(now_s - walk_start_s, walk_s);
        const auto played_us = static_cast<std::uint32_t>(std::llround(std::max(0.0, played_s) * kMicrosecondsPerSecond));
        const std::vector<std::int32_t> pos_q = table.sample_q(played_us);
        for (std::size_t j = 0; j < pos_q.size(); ++j)
          goals[run.channel_of_table_joint()[j]] = static_cast<double>(gt_goal_position(pos_q[j]));
      } else if (since_settle_s >= 0.0) {
        // READY, as the firmware ramps (app.c ramp_plan): every joint on one straight line in joint
        // space, the longest move at ready_speed, so that all arrive together.
        const double share = ready_move_s > 0.0 ? std::min(1.0, since_settle_s / ready_move_s) : 1.0;
        for (std::size_t k = 0; k < ids.size(); ++k)
          goals[k] = standing_units[k] + share * (first_key_units[k] - standing_units[k]);
      }
      write_goals(run.bus(), ids, goals);
    }
    run.step();
  }
  return run.finish(period_s, walk_s);
}

namespace {

// The firmware core, unmodified, on the POSIX board (virtual time unless the caller paces it), its
// Dynamixel port on the run's bus and its gyro ports fed by the GS-12 model; the table in flash bank 0,
// as the CM-530 image carries it. The POSIX board is one per process: so is this.
class FirmwareOnBoard {
 public:
  FirmwareOnBoard(Run& run, const table::Table& table, const CheckOptions& options)
      : run_(run), app_(std::make_unique<app_t>()), noise_(options.seed) {
    link_.bus = &run.bus();
    board_posix_reset();
    board_posix_set_dxl_hooks(BusLink::tx, BusLink::rx, &link_);
    if (!board_posix_set_table(table.image().data(), table.image().size()))
      throw InputError(table.source(), "does not fit the firmware's flash bank");
    board_init();
    const app_config_t config{false, GYRO_SAMPLES_DEFAULT, true, bioloid_robot};
    app_init(app_.get(), &config);
    if (!board_tick_start(app_->tick_us)) throw InputError(table.source(), "has a control tick the board cannot run");
    if (options.balance_gains) {
      // The balance gains (hip roll, knee, ankle pitch, ankle roll), set as a front end sets them over
      // the PC link.
      app_command_t gains{};
      gains.kind = APP_COMMAND_SET_GAINS;
      gains.first = 0;
      gains.count = BALANCE_GROUPS;
      for (unsigned g = 0; g < BALANCE_GROUPS; ++g) gains.gain[g] = (*options.balance_gains)[g];
      if (!app_command(app_.get(), &gains)) throw std::invalid_argument("balance gains refused by the firmware");
    }
    record_state();
  }
  ~FirmwareOnBoard() { board_posix_reset(); }
  FirmwareOnBoard(const FirmwareOnBoard&) = delete;
  FirmwareOnBoard& operator=(const FirmwareOnBoard&) = delete;

  app_t& app() { return *app_; }
  double tick_s() const { return app_->tick_us / kMicrosecondsPerSecond; }

  // One control tick at the run's present time: the gyro as the ADC samples it, then the app's tick.
  // False if the board ended the run.
  bool tick() {
    const Eigen::Vector3d rate = run_.world().base_angular_velocity_local();
    board_posix_set_adc(BOARD_ADC_GYRO_X, gyro_.adc_sample(deg_from_rad(rate.x()), standard_normal_(noise_)), true);
    board_posix_set_adc(BOARD_ADC_GYRO_Y, gyro_.adc_sample(deg_from_rad(rate.y()), standard_normal_(noise_)), true);
    if (board_tick_wait() == 0) return false;
    app_tick(app_.get(), 1);
    record_state();
    CheckResult& result = run_.result();
    if (!fallback_s_ && (app_->state == APP_STATE_FALLBACK || app_->state == APP_STATE_SAFE)) {
      fallback_s_ = run_.time_s();
      result.firmware_fell_back = true;
      result.fallback_causes = fallback_causes_text(app_->fault_log.causes);
      result.fallback_time_s = run_.time_s();
      result.fallback_tilt_rad = tilt_of(run_.world().base_placement());
      run_.end_walk();
    }
    return true;
  }
  const std::optional<double>& fallback_s() const { return fallback_s_; }

  // The end of the run: the firmware's last state, its gyro calibration, whether torque is off.
  void finish() {
    CheckResult& result = run_.result();
    result.firmware_torque_off = true;
    for (std::uint8_t id : run_.ids()) result.firmware_torque_off = result.firmware_torque_off && !run_.bus().servo(id)->torque_enabled();
    result.firmware_final_state = app_state_name(app_->state);
    result.firmware_gyro = std::string(gyro_status_name(app_->gyro.status)) + " (sd " + std::to_string(app_->gyro.sd[0]) +
                           ", " + std::to_string(app_->gyro.sd[1]) + " ADC units)";
  }

 private:
  void record_state() {
    CheckResult& result = run_.result();
    const char* name = app_state_name(app_->state);
    if (result.firmware_states.empty() || result.firmware_states.back().state != name)
      result.firmware_states.push_back({run_.time_s(), name});
  }

  Run& run_;
  BusLink link_;
  std::unique_ptr<app_t> app_;
  const Gs12 gyro_;
  std::mt19937_64 noise_;
  std::normal_distribution<double> standard_normal_{0.0, 1.0};
  std::optional<double> fallback_s_;
};

// The PC link of the twin on a file descriptor (the master side of a pseudo-terminal).
struct FdLink {
  int fd = -1;
  static void tx(void* ctx, const std::uint8_t* bytes, std::size_t length) {
    const int fd = static_cast<FdLink*>(ctx)->fd;
    while (length > 0) {
      const ssize_t n = ::write(fd, bytes, length);
      if (n <= 0) return;  // the client went away: what it misses is lost, as on a serial line
      bytes += n;
      length -= static_cast<std::size_t>(n);
    }
  }
  static std::size_t rx(void* ctx, std::uint8_t* out, std::size_t capacity) {
    const ssize_t n = ::read(static_cast<FdLink*>(ctx)->fd, out, capacity);
    return n > 0 ? static_cast<std::size_t>(n) : 0;
  }
};

}  // namespace

CheckResult run_firmware_check(const robot::Robot& robot, const table::Table& table, const CheckOptions& options) {
  Run run(robot, table, options);
  const double period_s = table.view().duration_us / kMicrosecondsPerSecond;
  const double walk_s = options.strides * period_s;
  // Standing still first, as a user holds a real robot until the servos have taken its weight.
  while (run.time_s() + 1e-9 < options.settle_s) run.step();
  FirmwareOnBoard firmware(run, table, options);
  app_t& app = firmware.app();
  CheckResult& result = run.result();
  bool walk_requested = false, stop_requested = false;
  std::optional<double> done_s;
  double next_tick_s = run.time_s();
  for (;;) {
    const double now_s = run.time_s();
    if (now_s + 1e-9 >= next_tick_s) {
      next_tick_s += firmware.tick_s();
      if (!firmware.tick()) break;
      // The operator: WALK once READY stands at the first key, STOP after N strides.
      if (!walk_requested && app.state == APP_STATE_READY && app.posed) {
        app_request_walk(&app);
        walk_requested = true;
      }
      if (!run.walking() && !stop_requested && !firmware.fallback_s() && app.state == APP_STATE_WALK) run.start_walk();
      if (run.walking() && !stop_requested && run.walk_time_s() + 1e-9 >= walk_s) {
        app_request_stop(&app);
        stop_requested = true;
      }
      if (stop_requested && run.walking() && app.state == APP_STATE_READY) {
        run.end_walk();
        done_s = now_s;
      }
    }
    if (done_s && now_s >= *done_s + options.hold_after_s) break;
    if (firmware.fallback_s() && now_s >= *firmware.fallback_s() + kAfterFallbackS) break;
    if (!walk_requested && now_s >= kFirmwareStartLimitS) break;
    if (!firmware.fallback_s() && run.fell() && now_s >= result.fall_time_s + kAfterFallbackS) break;
    run.step();
  }
  firmware.finish();
  result.firmware_never_walked = !walk_requested;
  return run.finish(period_s, walk_s);
}

CheckResult run_twin(const robot::Robot& robot, const table::Table& table, const CheckOptions& options,
                     const TwinOptions& twin) {
  Run run(robot, table, options);
  while (run.time_s() + 1e-9 < options.settle_s) run.step();
  FirmwareOnBoard firmware(run, table, options);
  FdLink pc{twin.pc_fd};
  board_posix_set_pc_hooks(FdLink::tx, FdLink::rx, &pc);
  app_t& app = firmware.app();
  // Wall-clock pacing: the simulated time after the settle runs with the wall clock.
  const auto wall_start = std::chrono::steady_clock::now();
  const double sim_start_s = run.time_s();
  double next_tick_s = sim_start_s;
  while (!(twin.keep_running && !twin.keep_running()) &&
         !(twin.seconds > 0.0 && run.time_s() - sim_start_s >= twin.seconds)) {
    const double now_s = run.time_s();
    if (now_s + 1e-9 >= next_tick_s) {
      next_tick_s += firmware.tick_s();
      std::this_thread::sleep_until(wall_start + std::chrono::duration<double>(now_s - sim_start_s));
      if (!firmware.tick()) break;
      // Walking, as the firmware says: the figures count from the first WALK.
      if (!run.walking() && app.state == APP_STATE_WALK && !firmware.fallback_s()) run.start_walk();
      if (run.walking() && app.state != APP_STATE_WALK && app.state != APP_STATE_STOPPING) run.end_walk();
    }
    run.step();
  }
  firmware.finish();
  return run.finish(table.view().duration_us / kMicrosecondsPerSecond, run.walk_time_s());
}

CheckResult run_check(const robot::Robot& robot, const table::Table& table, const CheckOptions& options) {
  return options.firmware ? run_firmware_check(robot, table, options) : run_open_loop_check(robot, table, options);
}

}  // namespace gait::physics
