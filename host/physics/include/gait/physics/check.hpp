#pragma once
/// \file
/// The physics check: does a gait table walk? The robot stands on the floor in the description's zero
/// pose (legs straight, arms hanging) with its servos powered, moves to the table's first key the way the
/// firmware's READY does (all joints on one straight line in joint space, the longest at APP_READY_SPEED,
/// then a pause), plays the table for a number of
/// strides through the shared interpolator (gt_interp_sample, as the firmware plays it: one SYNC_WRITE
/// of Goal Positions per control tick to the simulated servos), then holds the last goals. It falls if
/// the torso tilts beyond a limit or sinks below a share of its standing height; it fails if it falls or a
/// stance foot slips further than a limit. Deterministic: the same inputs give the same figures.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "gait/physics/world.hpp"
#include "gait/robot/robot.hpp"
#include "gait/simbus/ax12_drive.hpp"
#include "gait/table/table.hpp"

namespace gait::physics {

/// A push on the torso's centre of mass.
struct Push {
  double at_s = 0.0;            ///< from the start of the walk
  double duration_s = 0.1;
  Eigen::Vector3d impulse_n_s = Eigen::Vector3d::Zero();  ///< world frame
};

struct CheckOptions {
  int strides = 10;
  double settle_s = 0.5;        ///< standing still at the zero pose before READY moves
  double ready_speed_units_s = 100.0;  ///< READY's speed (firmware APP_READY_SPEED)
  double ready_pause_s = 0.5;   ///< holding the first key before the walk starts
  double hold_after_s = 1.0;    ///< holding the last goals after the last stride
  WorldParameters world;
  simbus::Ax12Motor motor;
  /// Compliance slope written to every servo (CW and CCW) before anything moves; unset: the servos'
  /// factory 32. Per-ID slopes (e.g. a RoboPlus file's levels) override it.
  std::optional<int> compliance_slope;
  std::vector<std::pair<std::uint8_t, std::uint8_t>> compliance_slope_by_id;
  bool torque_on = true;        ///< false: the servos stay limp (a check of the check)
  double initial_roll_rad = 0.0, initial_pitch_rad = 0.0;
  std::optional<Push> push;
  // Verdict thresholds.
  double fall_tilt_rad = 0.785398163397448;  ///< 45 degrees
  double fall_height_share = 0.7;            ///< of the torso's standing height
  double slip_limit_m = 0.015;               ///< a stance foot's largest horizontal slide in one step
  /// Servo channels (servo-map order) whose servo is unplugged.
  std::vector<std::size_t> unplugged_channels;
  double trace_rate_hz = 125.0;  ///< samples kept for plots and animations
};

/// One sample of the run, for plots and animations.
struct TraceSample {
  double t_s = 0.0;               ///< from the start of the walk (negative while standing up)
  dynamics::SE3 base;             ///< the torso in the world
  std::vector<double> q_rad;      ///< joint angles, by coordinate
  std::vector<double> torque_nm;  ///< each servo's torque on its joint, servo-map order
  std::vector<double> goal_units; ///< each servo's Goal Position, servo-map order
  Eigen::Vector3d com_m = Eigen::Vector3d::Zero();
  bool zmp_valid = false;         ///< the feet carry weight
  Eigen::Vector2d zmp_m = Eigen::Vector2d::Zero();  ///< the centre of pressure of the floor contacts
  double normal_force_n = 0.0;
  double tilt_rad = 0.0;
};

struct JointFigures {
  double peak_torque_nm = 0.0;
  double max_tracking_units = 0.0;  ///< |Goal Position - Present Position| while walking
  double rms_tracking_units = 0.0;
};

struct CheckResult {
  bool fell = false;
  double fall_time_s = 0.0;      ///< from the start of the walk
  std::string fall_reason;       ///< e.g. "torso tilted 45 deg forward"
  double strides_completed = 0.0;
  double forward_m = 0.0, lateral_m = 0.0;  ///< torso travel in the start heading's frame
  double heading_drift_rad = 0.0;
  double max_slip_m = 0.0;       ///< largest stance-foot slide in one step
  int steps = 0;                 ///< foot landings counted
  double standing_height_m = 0.0;
  std::vector<JointFigures> joints;  ///< servo-map order
  std::vector<TraceSample> trace;
  double simulated_s = 0.0;
  bool walked() const { return !fell && slip_ok; }
  bool slip_ok = true;
};

/// Plays `table` open loop; servos the table does not drive hold the zero pose. Throws
/// InputError(table.source(), ...) if the table drives a servo the robot lacks.
CheckResult run_open_loop_check(const robot::Robot& robot, const table::Table& table, const CheckOptions& options);

}  // namespace gait::physics
