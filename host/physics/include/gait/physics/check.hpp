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
#include <array>
#include <cstdint>
#include <functional>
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
  /// Per servo-map channel, overriding `motor` (e.g. a sweep's backlash per servo); empty: `motor` for all.
  std::vector<simbus::Ax12Motor> motors;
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
  /// Firmware in the loop: the firmware core on the POSIX board plays the table instead of the open-loop
  /// player (run_firmware_check).
  bool firmware = false;
  std::uint64_t seed = 1;        ///< the gyro noise's (firmware in the loop)
  /// The firmware's gyro balance gains (hip roll, knee, ankle pitch, ankle roll; 1/256 servo unit per
  /// 12-bit count, firmware/core/balance.h); unset: the firmware's defaults. All 0 turns balance off
  /// (fall detection stays on).
  std::optional<std::array<std::int16_t, 4>> balance_gains;
};

/// A state the firmware entered, and when (walk time).
struct FirmwareState {
  double t_s = 0.0;
  std::string state;  ///< app_state_name()
};

/// One sample of the run, for plots and animations.
struct TraceSample {
  double t_s = 0.0;               ///< from the start of the walk (negative while standing up)
  dynamics::SE3 base;             ///< the torso in the world
  std::vector<double> q_rad;      ///< joint angles, by coordinate
  std::vector<double> torque_nm;  ///< each servo's torque on its joint, servo-map order
  std::vector<double> goal_units; ///< each servo's Goal Position, servo-map order
  Eigen::Vector3d com_m = Eigen::Vector3d::Zero();
  // The floor's reaction, averaged over the physics steps since the previous sample:
  bool zmp_valid = false;         ///< the feet carry weight
  Eigen::Vector2d zmp_m = Eigen::Vector2d::Zero();  ///< the centre of pressure of the floor contacts
  double normal_force_n = 0.0;
  Eigen::Vector3d floor_force_n = Eigen::Vector3d::Zero();  ///< the floor's total force on the robot
  double tilt_rad = 0.0;
};

struct JointFigures {
  double peak_torque_nm = 0.0;
  double max_tracking_units = 0.0;  ///< |Goal Position - Present Position| while walking
  double rms_tracking_units = 0.0;
};

struct CheckResult {
  bool fell = false;
  bool fell_before_walk = false; ///< it fell while standing up or moving to the first key
  double fall_time_s = 0.0;      ///< from the start of the walk
  std::string fall_reason;       ///< e.g. "torso tilted 45 deg forward"
  double strides_completed = 0.0;
  double forward_m = 0.0, lateral_m = 0.0;  ///< torso travel in the start heading's frame
  double heading_drift_rad = 0.0;
  double max_slip_m = 0.0;       ///< largest stance-foot slide in one step
  std::vector<double> step_slips_m;  ///< each stance's largest slide, in the order the stances ended
  int steps = 0;                 ///< foot landings counted
  double standing_height_m = 0.0;
  /// The torso's largest roll and pitch rates while walking (what the gyro's two axes see).
  double peak_roll_rate_deg_s = 0.0, peak_pitch_rate_deg_s = 0.0;
  std::vector<JointFigures> joints;  ///< servo-map order
  std::vector<TraceSample> trace;
  double simulated_s = 0.0;
  bool slip_ok = true;
  // Firmware in the loop only.
  std::vector<FirmwareState> firmware_states;  ///< every state change, from BOOT
  bool firmware_fell_back = false;             ///< FALLBACK (or SAFE) came, at any time of the run
  std::string fallback_causes;                 ///< the fault log's causes, in words
  double fallback_time_s = 0.0;                ///< when FALLBACK fired (walk time)
  double fallback_tilt_rad = 0.0;              ///< the torso's tilt then
  bool firmware_never_walked = false;          ///< READY never reached the first key in time
  bool firmware_torque_off = false;            ///< every servo's torque was off at the end
  std::string firmware_final_state;
  std::string firmware_gyro;                   ///< the gyro calibration's outcome (gyro_status_name)
  bool walked() const { return !fell && slip_ok && !firmware_fell_back && !firmware_never_walked; }
};

/// Plays `table` open loop; servos the table does not drive hold the zero pose. Throws
/// InputError(table.source(), ...) if the table drives a servo the robot lacks.
CheckResult run_open_loop_check(const robot::Robot& robot, const table::Table& table, const CheckOptions& options);

/// The same check with the firmware in the loop: the firmware core, unmodified, on the POSIX board in
/// virtual time (one instance per process: not reentrant), its Dynamixel port on the simulated servos and
/// its gyro ports fed by the GS-12 model (gyro.hpp) from the torso's rates. The run goes BOOT ->
/// CALIBRATE (at rest) -> READY (the firmware's own move to the first key) -> WALK, requested once READY
/// is there, for N strides -> STOP -> STOPPING -> READY, with gyro balance and fall detection active. A
/// fallback at any time fails the check (the states and causes are in the result); the run then goes on
/// for 2 s to show how it ends. The servos hold the zero pose, powered, from the start (a user holds a
/// real robot up until its controller moves it), and the robot stands still for settle_s before boot.
CheckResult run_firmware_check(const robot::Robot& robot, const table::Table& table, const CheckOptions& options);

/// The digital twin: the same robot, servos, gyro and firmware as run_firmware_check, in real time (the
/// simulation paced to the wall clock), the firmware's PC link on a file descriptor (the master side of a
/// pseudo-terminal: the Python tools and an unmodified DynamixelSDK client drive it at ID 200), and no
/// operator of its own: WALK and STOP come over the link. Runs until `seconds` of it have passed (0:
/// no limit) or keep_running() says no. The result covers the whole run; the walk's figures count from
/// the first WALK.
struct TwinOptions {
  int pc_fd = -1;
  double seconds = 0.0;
  std::function<bool()> keep_running;
};
CheckResult run_twin(const robot::Robot& robot, const table::Table& table, const CheckOptions& options,
                     const TwinOptions& twin);

/// run_firmware_check if options.firmware, else run_open_loop_check.
CheckResult run_check(const robot::Robot& robot, const table::Table& table, const CheckOptions& options);

}  // namespace gait::physics
