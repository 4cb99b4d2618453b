// gaitc check: does a gait table walk? The open-loop physics check (gait/physics/check.hpp): Bullet,
// the AX-12A servo model, a standing start; a verdict and its figures.

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <sstream>
#include <string>

#include <fcntl.h>

#include "arguments.hpp"
#include "check_report.hpp"
#include "commands.hpp"
#include "console.hpp"
#include "gait/common/angles.hpp"
#include "gait/common/file_io.hpp"
#include "gait/common/json.hpp"
#include "gait/common/text.hpp"
#include "gait/physics/check.hpp"
#include "gait/physics/sweep.hpp"
#include "gait/simbus/pty.hpp"
#include "gait/robot/robot.hpp"
#include "gait/table/table.hpp"

namespace gaitc {
namespace {

const char* const kHelp =
    "usage: gaitc check TABLE [--strides N] [--json] [--friction MU] [--compliance-slope S]\n"
    "                   [--slope ID:S,...] [--push-lateral-n-s P] [--tilt-deg ROLL,PITCH] [--torque-off]\n"
    "                   [--firmware] [--seed S] [--sweep K [--sweep-push-n-s P]] [--trace FILE.csv]\n"
    "                   [--robot URDF] [--servo-map CSV]\n"
    "\n"
    "Plays a gait table on the robot in a physics simulation (Bullet, double precision, 1 kHz) with the\n"
    "AX-12A servo model on every joint (compliance margin, slope and Punch, torque limit, the motor's\n"
    "torque-speed line at 11.1 V) and says whether it walks. The robot starts standing on the floor in\n"
    "the zero pose, moves to the table's first key as the firmware's READY does (100 units/s), pauses\n"
    "0.5 s, plays N strides through the firmware's interpolator (one goal frame per control tick), then\n"
    "holds for 1 s. It falls when the torso tilts beyond 45 deg or sinks below 70 % of its standing\n"
    "height; it fails when it falls or a stance foot slides more than 15 mm in one step.\n"
    "\n"
    "  --strides N             strides (table periods) to play (default 10)\n"
    "  --json                  print the figures as JSON on standard output instead of text\n"
    "  --friction MU           Coulomb friction between soles and floor (default 0.5)\n"
    "  --compliance-slope S    compliance slope of every servo, 1..254 (default: the factory 32)\n"
    "  --slope ID:S,...        compliance slope of single servos (after --compliance-slope)\n"
    "  --push-lateral-n-s P    a push of P N*s to the robot's left on the torso at mid-walk, over 0.1 s\n"
    "  --tilt-deg ROLL,PITCH   start tilted by these angles\n"
    "  --torque-off            leave the servos unpowered (the robot must collapse: a check of the check)\n"
    "  --firmware              firmware in the loop: the firmware core on the POSIX board plays the table\n"
    "                          (BOOT, gyro calibration at rest, its own READY, WALK for N strides, STOP) with\n"
    "                          its gyro balance and fall detection on; a fallback fails the check\n"
    "  --seed S                seed of the gyro noise (default 1)\n"
    "  --sweep K               run K perturbed worlds (seeds S..S+K-1): masses +-10 %, centres of mass +-5 mm,\n"
    "                          friction 0.3-0.8, compliance slopes x2^+-1, backlash 0-0.5 deg, start tilt\n"
    "                          +-2 deg; print each and the share that walks; exit 5 unless all walk\n"
    "  --sweep-push-n-s P      in a sweep, also push each world sideways by P N*s mid-walk\n"
    "  --balance-gains H,K,A,R with --firmware: the gyro balance gains of hip roll, knee, ankle pitch and\n"
    "                          ankle roll, in 1/256 servo unit per ADC count, each within +-1024 (default:\n"
    "                          the firmware's 0,0,29,0; 0,0,0,0 turns balance off)\n"
    "  --trace FILE.csv        write the run: time, torso pose, tilt, centre of mass, floor force, ZMP\n"
    "  --robot URDF            robot model (default: the project's)\n"
    "  --servo-map CSV         servo map (default: the project's servo_map.csv)\n"
    "\n"
    "exit status: 0 it walks; 5 it falls or slips; 1 bad input; 2 bad command line.\n";

const std::vector<OptionSpec> kOptions = {
    {"--strides", "", true},  {"--json", "", false},      {"--friction", "", true},
    {"--compliance-slope", "", true}, {"--slope", "", true}, {"--push-lateral-n-s", "", true},
    {"--tilt-deg", "", true}, {"--torque-off", "", false}, {"--trace", "", true},
    {"--robot", "", true},    {"--servo-map", "", true}, {"--firmware", "", false},
    {"--seed", "", true}, {"--balance-gains", "", true}, {"--sweep", "", true}, {"--sweep-push-n-s", "", true},
};

constexpr int kSlopeMax = 254;
constexpr double kPushDurationS = 0.1;

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::stringstream in(text);
  std::string part;
  while (std::getline(in, part, separator)) parts.push_back(part);
  return parts;
}

double parse_number(const std::string& option, const std::string& text) {
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || !std::isfinite(value)) throw OptionError(option, "'" + text + "' is not a number");
  return value;
}

long parse_integer(const std::string& option, const std::string& text, long low, long high) {
  const double value = parse_number(option, text);
  if (value != std::floor(value) || value < static_cast<double>(low) || value > static_cast<double>(high))
    throw OptionError(option, "'" + text + "' is not a whole number in " + std::to_string(low) + ".." +
                                  std::to_string(high));
  return static_cast<long>(value);
}

std::string trace_csv(const gait::physics::CheckResult& result) {
  using gait::fixed_text;
  std::string csv = "t_s,base_x_m,base_y_m,base_z_m,tilt_deg,com_x_m,com_y_m,com_z_m,normal_force_n,zmp_x_m,zmp_y_m\n";
  for (const auto& s : result.trace) {
    csv += fixed_text(s.t_s, 3) + "," + fixed_text(s.base.translation.x(), 5) + "," +
           fixed_text(s.base.translation.y(), 5) + "," + fixed_text(s.base.translation.z(), 5) + "," +
           fixed_text(gait::deg_from_rad(s.tilt_rad), 3) + "," + fixed_text(s.com_m.x(), 5) + "," +
           fixed_text(s.com_m.y(), 5) + "," + fixed_text(s.com_m.z(), 5) + "," + fixed_text(s.normal_force_n, 3) +
           "," + (s.zmp_valid ? fixed_text(s.zmp_m.x(), 5) : "") + "," + (s.zmp_valid ? fixed_text(s.zmp_m.y(), 5) : "") +
           "\n";
  }
  return csv;
}

// Prints a sweep's worlds and its summary; true if every world walked.
bool print_sweep(const gait::physics::SweepResult& sweep, bool json, const std::string& table_path) {
  const int worst = sweep.worst();
  if (json) {
    gait::JsonWriter out(2, 6);
    out.begin_object();
    out.member("table", table_path).member("worlds", static_cast<int>(sweep.worlds.size()));
    out.member("walked_share", sweep.walked_share()).member("worst", worst);
    out.key("results").begin_array();
    for (const auto& w : sweep.worlds) {
      out.begin_object(gait::JsonWriter::Layout::kInline);
      out.member("seed", static_cast<long long>(w.seed)).member("walked", w.walked).member("verdict", w.verdict);
      out.member("fail_time_s", w.fail_time_s).member("strides_completed", w.strides_completed);
      out.member("forward_m", w.forward_m).member("heading_drift_deg", gait::deg_from_rad(w.heading_drift_rad));
      out.member("friction", w.friction).member("slope_factor", w.slope_factor);
      out.member("mass_scale_min", w.mass_scale_min).member("mass_scale_max", w.mass_scale_max);
      out.member("backlash_deg_max", w.backlash_deg).member("tilt_roll_deg", w.tilt_roll_deg);
      out.member("tilt_pitch_deg", w.tilt_pitch_deg).member("push_n_s", w.push_n_s).member("push_at_s", w.push_at_s);
      out.end_object();
    }
    out.end_array();
    out.end_object();
    std::fputs(out.str().c_str(), stdout);
  } else {
    std::printf("%6s %-6s %8s %6s %6s %7s %7s %6s  %s\n", "seed", "walks", "strides", "mu", "slope", "tilt_r", "tilt_p",
                "push", "verdict");
    for (const auto& w : sweep.worlds)
      std::printf("%6llu %-6s %8.0f %6.2f %6.2f %7.2f %7.2f %6.2f  %s\n", static_cast<unsigned long long>(w.seed),
                  w.walked ? "yes" : "no", w.strides_completed, w.friction, w.slope_factor, w.tilt_roll_deg,
                  w.tilt_pitch_deg, w.push_n_s, w.verdict.c_str());
    std::printf("%.0f %% of %zu worlds walk", 100.0 * sweep.walked_share(), sweep.worlds.size());
    if (worst >= 0) {
      const auto& w = sweep.worlds[static_cast<std::size_t>(worst)];
      std::printf("; worst: seed %llu, %s at %.2f s", static_cast<unsigned long long>(w.seed), w.verdict.c_str(),
                  w.fail_time_s);
    }
    std::printf("\n");
  }
  return worst < 0;
}

// The options `gaitc check` and `gaitc twin` share: the world, the servos, the start and the firmware's
// balance.
gait::physics::CheckOptions world_options(const Arguments& arguments) {
  gait::physics::CheckOptions options;
  if (auto friction = arguments.positive_number("--friction")) options.world.friction = *friction;
  if (auto slope = arguments.integer_in("--compliance-slope", 1, kSlopeMax)) options.compliance_slope = static_cast<int>(*slope);
  if (auto slopes = arguments.value("--slope")) {
    for (const std::string& item : split(*slopes, ',')) {
      const auto pair = split(item, ':');
      if (pair.size() != 2) throw OptionError("--slope", "'" + item + "' is not ID:SLOPE");
      options.compliance_slope_by_id.emplace_back(static_cast<std::uint8_t>(parse_integer("--slope", pair[0], 0, 253)),
                                                 static_cast<std::uint8_t>(parse_integer("--slope", pair[1], 1, kSlopeMax)));
    }
  }
  if (auto tilt = arguments.value("--tilt-deg")) {
    const auto parts = split(*tilt, ',');
    if (parts.size() != 2) throw OptionError("--tilt-deg", "give ROLL,PITCH in degrees");
    options.initial_roll_rad = gait::rad_from_deg(parse_number("--tilt-deg", parts[0]));
    options.initial_pitch_rad = gait::rad_from_deg(parse_number("--tilt-deg", parts[1]));
  }
  if (auto gains = arguments.value("--balance-gains")) {
    const auto parts = split(*gains, ',');
    if (parts.size() != 4) throw OptionError("--balance-gains", "give four gains: hip roll, knee, ankle pitch, ankle roll");
    std::array<std::int16_t, 4> values{};
    for (std::size_t g = 0; g < 4; ++g)
      values[g] = static_cast<std::int16_t>(parse_integer("--balance-gains", parts[g], -1024, 1024));
    options.balance_gains = values;
  }
  if (auto seed = arguments.integer_in("--seed", 0, 1LL << 53)) options.seed = static_cast<std::uint64_t>(*seed);
  return options;
}

}  // namespace

int run_check(const std::vector<std::string>& args) {
  const Arguments arguments("check", args, kOptions);
  if (arguments.help()) {
    std::fputs(kHelp, stdout);
    return kExitOk;
  }
  const std::string table_path = arguments.single_positional("TABLE");
  gait::physics::CheckOptions options = world_options(arguments);
  if (auto strides = arguments.integer_in("--strides", 1, 10000)) options.strides = static_cast<int>(*strides);
  options.torque_on = !arguments.flag("--torque-off");
  options.firmware = arguments.flag("--firmware");
  const bool json = arguments.flag("--json");

  const gait::table::Table table = gait::table::Table::read(table_path);
  const gait::robot::Robot robot = gait::robot::load_robot(arguments.value("--robot").value_or(default_urdf_path()),
                                                           arguments.value("--servo-map").value_or(default_servo_map_path()));
  if (auto push = arguments.value("--push-lateral-n-s")) {
    gait::physics::Push p;
    p.at_s = 0.5 * options.strides * table.view().duration_us * 1e-6;
    p.duration_s = kPushDurationS;
    p.impulse_n_s = Eigen::Vector3d(0.0, parse_number("--push-lateral-n-s", *push), 0.0);
    options.push = p;
  }

  if (auto worlds = arguments.integer_in("--sweep", 1, 100000)) {
    gait::physics::SweepOptions sweep;
    sweep.worlds = static_cast<int>(*worlds);
    sweep.seed = options.seed;
    if (auto push = arguments.value("--sweep-push-n-s")) sweep.push_n_s = parse_number("--sweep-push-n-s", *push);
    const gait::physics::SweepResult result = gait::physics::run_sweep(robot, table, options, sweep, terminal_progress());
    return print_sweep(result, json, table_path) ? kExitOk : kExitFell;
  }
  const gait::physics::CheckResult result = gait::physics::run_check(robot, table, options);
  if (auto trace = arguments.value("--trace")) gait::write_file_atomic(*trace, trace_csv(result));

  const bool walked = result.walked();
  if (json) {
    gait::JsonWriter out(2, 6);
    out.begin_object();
    out.member("table", table_path).member("walked", walked).member("fell", result.fell);
    if (result.fell) out.member("fall_time_s", result.fall_time_s).member("fall_reason", result.fall_reason);
    out.member("strides_planned", options.strides).member("strides_completed", result.strides_completed);
    out.member("forward_m", result.forward_m).member("lateral_m", result.lateral_m);
    out.member("heading_drift_deg", gait::deg_from_rad(result.heading_drift_rad));
    out.member("steps", result.steps).member("max_slip_m", result.max_slip_m);
    out.key("step_slips_mm").begin_array(gait::JsonWriter::Layout::kInline);
    for (double slip : result.step_slips_m) out.value(1e3 * slip);
    out.end_array();
    out.member("peak_roll_rate_deg_s", result.peak_roll_rate_deg_s)
        .member("peak_pitch_rate_deg_s", result.peak_pitch_rate_deg_s);
    out.member("standing_height_m", result.standing_height_m).member("simulated_s", result.simulated_s);
    if (options.firmware) {
      out.member("firmware_fell_back", result.firmware_fell_back).member("fallback_causes", result.fallback_causes);
      if (result.firmware_fell_back)
        out.member("fallback_time_s", result.fallback_time_s)
            .member("fallback_tilt_deg", gait::deg_from_rad(result.fallback_tilt_rad));
      out.member("firmware_gyro", result.firmware_gyro).member("firmware_final_state", result.firmware_final_state).member("torque_off_at_end", result.firmware_torque_off);
      out.key("firmware_states").begin_array(gait::JsonWriter::Layout::kInline);
      for (const auto& state : result.firmware_states) {
        out.begin_object(gait::JsonWriter::Layout::kInline);
        out.member("t_s", state.t_s).member("state", state.state);
        out.end_object();
      }
      out.end_array();
    }
    out.key("joints").begin_array();
    for (std::size_t k = 0; k < result.joints.size(); ++k) {
      const auto& channel = robot.servos.channels[k];
      const auto& figures = result.joints[k];
      out.begin_object(gait::JsonWriter::Layout::kInline);
      out.member("joint", channel.joint).member("dxl_id", static_cast<int>(channel.dxl_id));
      out.member("peak_torque_nm", figures.peak_torque_nm).member("max_tracking_units", figures.max_tracking_units);
      out.member("rms_tracking_units", figures.rms_tracking_units);
      out.end_object();
    }
    out.end_array();
    out.end_object();
    std::fputs(out.str().c_str(), stdout);
  } else {
    std::printf("%s\n", check_verdict_text(result, options).c_str());
    std::printf("travel %.1f mm forward, %.1f mm left, heading drift %.1f deg; %d foot landings, largest slip %.1f mm\n",
                1e3 * result.forward_m, 1e3 * result.lateral_m, gait::deg_from_rad(result.heading_drift_rad), result.steps,
                1e3 * result.max_slip_m);
    if (!result.step_slips_m.empty()) {
      std::vector<double> slips = result.step_slips_m;
      std::sort(slips.begin(), slips.end());
      const auto over = std::count_if(slips.begin(), slips.end(), [&](double s) { return s > options.slip_limit_m; });
      std::printf("slip per stance: %zu stances, median %.1f mm, %ld over the %.0f mm limit\n", slips.size(),
                  1e3 * slips[slips.size() / 2], static_cast<long>(over), 1e3 * options.slip_limit_m);
    }
    if (options.firmware) {
      std::printf("firmware (gyro %s):", result.firmware_gyro.c_str());
      for (const auto& state : result.firmware_states) std::printf(" %s@%.2fs", state.state.c_str(), state.t_s);
      std::printf("\n");
      if (result.firmware_fell_back)
        std::printf("firmware fell back at %.2f s (%s) with the torso at %.0f deg; ends %s, torque %s\n",
                    result.fallback_time_s, result.fallback_causes.c_str(), gait::deg_from_rad(result.fallback_tilt_rad),
                    result.firmware_final_state.c_str(), result.firmware_torque_off ? "off" : "on");
    }
    std::printf("torso rates: roll up to %.0f deg/s, pitch up to %.0f deg/s\n", result.peak_roll_rate_deg_s,
                result.peak_pitch_rate_deg_s);
    std::printf("%-24s %3s %10s %12s %12s\n", "joint", "id", "peak_N*m", "max_err_u", "rms_err_u");
    for (std::size_t k = 0; k < result.joints.size(); ++k) {
      const auto& channel = robot.servos.channels[k];
      const auto& figures = result.joints[k];
      std::printf("%-24s %3u %10.3f %12.1f %12.1f%s\n", channel.joint.c_str(), channel.dxl_id, figures.peak_torque_nm,
                  figures.max_tracking_units, figures.rms_tracking_units,
                  figures.peak_torque_nm > gait::simbus::Ax12Motor::kStallTorqueReferenceNm ? "  over stall" : "");
    }
  }
  return walked ? kExitOk : kExitFell;
}

}  // namespace gaitc

namespace gaitc {
namespace {

const char* const kTwinHelp =
    "usage: gaitc twin TABLE [--seconds N] [--friction MU] [--compliance-slope S] [--slope ID:S,...]\n"
    "                  [--balance-gains H,K,A,R] [--seed S] [--robot URDF] [--servo-map CSV]\n"
    "\n"
    "The digital twin: the robot of `gaitc check --firmware` (Bullet, the AX-12A servos, the GS-12 gyro and\n"
    "the firmware core on the POSIX board with TABLE in its flash), run in real time, with the firmware's\n"
    "PC link on a pseudo-terminal. The first line on standard output is the terminal's path; open it at\n"
    "any baud rate with the Python tools or a DynamixelSDK Protocol 1.0 client and drive the controller at\n"
    "ID 200 (WALK, STOP, status, uploads: firmware/CONTROL_TABLE.md). The robot stands still for 0.5 s,\n"
    "then boots, calibrates its gyro and moves to the first key; it walks only when told to, and falls\n"
    "when the firmware gets it wrong. Runs until SIGINT or SIGTERM, or for N seconds, then prints what\n"
    "happened: the firmware's states and whether the robot fell.\n"
    "\n"
    "  --seconds N             stop after N seconds of real (and simulated) time (default: until a signal)\n"
    "  (the other options as for gaitc check)\n";

const std::vector<OptionSpec> kTwinOptions = {
    {"--seconds", "", true},  {"--friction", "", true}, {"--compliance-slope", "", true}, {"--slope", "", true},
    {"--balance-gains", "", true}, {"--seed", "", true}, {"--robot", "", true}, {"--servo-map", "", true},
    {"--tilt-deg", "", true},
};

volatile std::sig_atomic_t twin_stop = 0;
extern "C" void on_twin_signal(int) { twin_stop = 1; }

}  // namespace

int run_twin(const std::vector<std::string>& args) {
  const Arguments arguments("twin", args, kTwinOptions);
  if (arguments.help()) {
    std::fputs(kTwinHelp, stdout);
    return kExitOk;
  }
  const std::string table_path = arguments.single_positional("TABLE");
  gait::physics::CheckOptions options = world_options(arguments);
  options.firmware = true;
  gait::physics::TwinOptions twin;
  if (auto seconds = arguments.positive_number("--seconds")) twin.seconds = *seconds;
  const gait::table::Table table = gait::table::Table::read(table_path);
  const gait::robot::Robot robot = gait::robot::load_robot(arguments.value("--robot").value_or(default_urdf_path()),
                                                           arguments.value("--servo-map").value_or(default_servo_map_path()));
  gait::simbus::PseudoTerminal terminal;
  const int flags = ::fcntl(terminal.master_fd(), F_GETFL);
  ::fcntl(terminal.master_fd(), F_SETFL, flags | O_NONBLOCK);
  twin.pc_fd = terminal.master_fd();
  std::printf("%s\n", terminal.slave_path().c_str());
  std::fflush(stdout);
  std::signal(SIGINT, on_twin_signal);
  std::signal(SIGTERM, on_twin_signal);
  twin.keep_running = [] { return twin_stop == 0; };

  const gait::physics::CheckResult result = gait::physics::run_twin(robot, table, options, twin);
  std::printf("twin: %.1f s simulated; firmware (gyro %s):", result.simulated_s, result.firmware_gyro.c_str());
  for (const auto& state : result.firmware_states) std::printf(" %s@%.2fs", state.state.c_str(), state.t_s);
  std::printf("\n");
  if (result.fell) std::printf("twin: the robot fell: %s\n", result.fall_reason.c_str());
  if (result.firmware_fell_back) std::printf("twin: the firmware fell back: %s\n", result.fallback_causes.c_str());
  if (!result.fell && !result.firmware_fell_back) std::printf("twin: the robot stayed up\n");
  return kExitOk;
}

}  // namespace gaitc
