// gait-simbus: a simulated Bioloid Dynamixel bus (AX-12A servos, Protocol 1.0) on a pseudo-terminal.
// Prints the terminal's path on the first line of stdout, then serves the bus until SIGINT/SIGTERM or
// until --seconds have passed. Clients open that path like a USB2Dynamixel.
#include <algorithm>
#include <chrono>
#include <csignal>
#include <signal.h>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "gait/simbus/bus.hpp"
#include "gait/simbus/pty.hpp"
#include "gait/simbus/pty_server.hpp"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;
// How long one wait for controller bytes may last, i.e. how late a stop request or deadline is seen.
constexpr std::chrono::milliseconds kStopCheckPeriod{50};

const char* const kUsage =
    "usage: gait-simbus [--ids LIST] [--seconds N] [--log FILE]\n"
    "Simulates AX-12A servos on a Dynamixel Protocol 1.0 bus behind a pseudo-terminal.\n"
    "Prints the terminal path (e.g. /dev/pts/3) on the first line of stdout, then serves until killed.\n"
    "  --ids LIST    servo IDs, ranges and commas, e.g. 1-18 (default) or 1,2,7-18\n"
    "  --seconds N   exit after N seconds (may be fractional)\n"
    "  --log FILE    write one line per packet and per accepted Goal Position to FILE\n"
    "  --voltage-dv N      present voltage of every servo, decivolts (e.g. 118 = 11.8 V)\n"
    "  --temperature-c N   present temperature of every servo, degrees Celsius\n"
    "  --error-bits ID=B   servo ID reports error bits B (e.g. 7=0x20, overload) in every status; repeatable\n"
    "  --absent ID         servo ID is unplugged: it neither executes nor answers; repeatable\n"
    "  --help        show this text\n";

volatile std::sig_atomic_t g_stop_requested = 0;

void request_stop(int /*signal*/) { g_stop_requested = 1; }

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

unsigned long parse_id(const std::string& text) {
  std::size_t used = 0;
  unsigned long value = 0;
  try {
    value = std::stoul(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || value > DXL_ID_MAX) {
    throw UsageError("--ids: '" + text + "' is not a servo ID (0.." + std::to_string(DXL_ID_MAX) + ")");
  }
  return value;
}

std::vector<std::uint8_t> parse_ids(const std::string& list) {
  std::vector<std::uint8_t> ids;
  std::size_t begin = 0;
  while (begin <= list.size()) {
    const std::size_t comma = std::min(list.find(',', begin), list.size());
    const std::string item = list.substr(begin, comma - begin);
    const std::size_t dash = item.find('-');
    const unsigned long first = parse_id(item.substr(0, dash));
    const unsigned long last = dash == std::string::npos ? first : parse_id(item.substr(dash + 1));
    if (last < first) throw UsageError("--ids: range '" + item + "' runs backwards");
    for (unsigned long id = first; id <= last; ++id) ids.push_back(static_cast<std::uint8_t>(id));
    begin = comma + 1;
  }
  return ids;
}

// An unsigned number in decimal or 0x-hex that must not exceed max; `what` names the option in errors.
unsigned long parse_number(const std::string& text, unsigned long max, const std::string& what) {
  std::size_t used = 0;
  unsigned long value = 0;
  try {
    value = std::stoul(text, &used, 0);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || value > max) {
    throw UsageError(what + ": '" + text + "' is not a number in 0.." + std::to_string(max));
  }
  return value;
}

struct Options {
  std::vector<std::uint8_t> ids;
  std::optional<std::uint8_t> voltage_dv;
  std::optional<std::uint8_t> temperature_c;
  std::vector<std::pair<std::uint8_t, gait::simbus::Ax12Fault>> faults;
  std::optional<double> seconds;
  std::string log_path;
  bool show_help = false;
};

Options parse_options(int argc, char** argv) {
  Options options;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      options.show_help = true;
      return options;
    }
    if (i + 1 >= argc) throw UsageError("unknown option or missing value: " + arg);
    const std::string value = argv[++i];
    if (arg == "--ids") {
      options.ids = parse_ids(value);
    } else if (arg == "--seconds") {
      char* end = nullptr;
      const double seconds = std::strtod(value.c_str(), &end);
      if (end == value.c_str() || *end != '\0' || !(seconds > 0.0)) {
        throw UsageError("--seconds: '" + value + "' is not a positive number");
      }
      options.seconds = seconds;
    } else if (arg == "--log") {
      options.log_path = value;
    } else if (arg == "--voltage-dv") {
      options.voltage_dv = static_cast<std::uint8_t>(parse_number(value, UINT8_MAX, arg));
    } else if (arg == "--temperature-c") {
      options.temperature_c = static_cast<std::uint8_t>(parse_number(value, UINT8_MAX, arg));
    } else if (arg == "--error-bits") {
      const std::size_t equals = value.find('=');
      if (equals == std::string::npos) throw UsageError("--error-bits: expected ID=BITS, got '" + value + "'");
      gait::simbus::Ax12Fault fault;
      fault.error_bits = static_cast<std::uint8_t>(parse_number(value.substr(equals + 1), UINT8_MAX, arg));
      options.faults.emplace_back(static_cast<std::uint8_t>(parse_id(value.substr(0, equals))), fault);
    } else if (arg == "--absent") {
      gait::simbus::Ax12Fault fault;
      fault.absent = true;
      options.faults.emplace_back(static_cast<std::uint8_t>(parse_id(value)), fault);
    } else {
      throw UsageError("unknown option: " + arg);
    }
  }
  return options;
}

int run(const Options& options) {
  if (options.show_help) {
    std::fputs(kUsage, stdout);
    return kExitOk;
  }
  std::ofstream log_file;
  if (!options.log_path.empty()) {
    log_file.open(options.log_path, std::ios::out | std::ios::trunc);
    if (!log_file) throw std::runtime_error("cannot open log file " + options.log_path);
  }

  gait::simbus::Bus bus = options.ids.empty() ? gait::simbus::Bus() : gait::simbus::Bus(options.ids);
  for (gait::simbus::Ax12& servo : bus.servos()) {
    if (options.voltage_dv) servo.set_present_voltage_decivolts(*options.voltage_dv);
    if (options.temperature_c) servo.set_present_temperature_celsius(*options.temperature_c);
  }
  for (const auto& [id, fault] : options.faults) {
    gait::simbus::Ax12* servo = bus.servo(id);
    if (servo == nullptr) throw UsageError("no servo with ID " + std::to_string(id) + " on this bus");
    servo->set_fault(fault);
  }
  gait::simbus::PseudoTerminal terminal;
  gait::simbus::PtyServer server(bus, terminal.master_fd(), log_file.is_open() ? &log_file : nullptr);

  // The path is the whole interface to the caller: one line, flushed before anything can block.
  std::cout << terminal.slave_path() << std::endl;

  const auto deadline = options.seconds
                            ? std::optional(std::chrono::steady_clock::now() +
                                            std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                std::chrono::duration<double>(*options.seconds)))
                            : std::nullopt;
  while (g_stop_requested == 0 && (!deadline || std::chrono::steady_clock::now() < *deadline)) {
    server.serve_once(kStopCheckPeriod);
  }
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  struct sigaction action {};
  action.sa_handler = request_stop;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;  // no SA_RESTART: poll() must return so that the loop sees the request
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);

  try {
    return run(parse_options(argc, argv));
  } catch (const UsageError& e) {
    std::cerr << "gait-simbus: " << e.what() << "\n" << kUsage;
    return kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "gait-simbus: " << e.what() << "\n";
    return kExitFailure;
  }
}
