// gaitc: compiles human motion capture into gait tables for the ROBOTIS Bioloid Premium Type A.
// main() is the only place that turns exceptions into messages and exit codes: bad input (a file) is
// exit 1, a wrong command line exit 2, a bug exit 3, each as one line on stderr.

#include <cstdio>
#include <exception>
#include <string>
#include <string_view>
#include <vector>

#include "arguments.hpp"
#include "commands.hpp"
#include "gait/common/error.hpp"
#include "gait/table/setting_error.hpp"

namespace {

struct Command {
  std::string_view name;
  std::string_view summary;
  int (*run)(const std::vector<std::string>& args);
};

constexpr Command kCommands[] = {
    {"compile", "retarget a walk onto the robot and write one stride as a gait table", gaitc::run_compile},
    {"info", "check a gait table as the firmware does and show its header and joint ranges", gaitc::run_info},
    {"export", "sample a gait table exactly as the firmware plays it, as CSV", gaitc::run_export},
    {"motion", "summarise a motion file (or the built-in walk) and the stride found in it", gaitc::run_motion},
    {"dynamics", "joint torques, foot wrenches, ZMP and friction of a joint trajectory on the ground",
     gaitc::run_dynamics},
    {"import-mtn", "play pages of a stock RoboPlus motion (.mtn) as the stock engine does, as a gait table",
     gaitc::run_import_mtn},
    {"check", "play a gait table on the simulated robot (Bullet, AX-12A servos) and say whether it walks",
     gaitc::run_check},
    {"twin", "run the simulated robot with its firmware in real time, its PC link on a pseudo-terminal",
     gaitc::run_twin},
};

void print_usage(std::FILE* out) {
  std::fprintf(out,
               "usage: gaitc <command> [options]\n\n"
               "Compiles human motion capture into gait tables for the ROBOTIS Bioloid Premium Type A.\n"
               "gaitc --version prints the version.\n\n"
               "commands:\n");
  for (const Command& command : kCommands)
    std::fprintf(out, "  %-10.*s %.*s\n", static_cast<int>(command.name.size()), command.name.data(),
                 static_cast<int>(command.summary.size()), command.summary.data());
  std::fprintf(out, "\nRun 'gaitc <command> --help' for the options of a command.\n");
}

// The option that sets each setting of the table stage.
const char* option_of(gait::table::Setting setting) {
  switch (setting) {
    case gait::table::Setting::kKeyCount: return "--keys";
    case gait::table::Setting::kKeyPeriod: return "--key-period-ms";
    case gait::table::Setting::kStride: return "--stride-s";
    case gait::table::Setting::kExportRate: return "--rate";
  }
  return "?";
}

int dispatch(const std::vector<std::string>& args) {
  if (args.empty()) {
    print_usage(stderr);
    return gaitc::kExitUsage;
  }
  if (args.front() == "--help" || args.front() == "-h" || args.front() == "help") {
    print_usage(stdout);
    return gaitc::kExitOk;
  }
  if (args.front() == "--version") {
    std::printf("gaitc %s\n", GAITC_VERSION);  // the top CMakeLists.txt's project(VERSION), as gaittool's
    return gaitc::kExitOk;
  }
  for (const Command& command : kCommands) {
    if (args.front() == command.name) return command.run(std::vector<std::string>(args.begin() + 1, args.end()));
  }
  throw gaitc::UsageError("", "unknown command '" + args.front() +
                                  "' (commands: compile, info, export, motion, dynamics, import-mtn, check, twin)");
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  try {
    return dispatch(args);
  } catch (const gait::InputError& error) {
    std::fprintf(stderr, "gaitc: error: %s\n", error.what());
    return gaitc::kExitInputError;
  } catch (const gaitc::OptionError& error) {
    std::fprintf(stderr, "gaitc: error: %s\n", error.what());
    return gaitc::kExitUsage;
  } catch (const gait::table::SettingError& error) {
    std::fprintf(stderr, "gaitc: error: %s: %s\n", option_of(error.setting()), error.problem().c_str());
    return gaitc::kExitUsage;
  } catch (const gaitc::UsageError& error) {
    const std::string help = error.command().empty() ? "gaitc --help" : "gaitc " + error.command() + " --help";
    std::fprintf(stderr, "gaitc: error: %s (see '%s')\n", error.what(), help.c_str());
    return gaitc::kExitUsage;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "gaitc: internal error: %s\n", error.what());
    return gaitc::kExitInternal;
  }
}
