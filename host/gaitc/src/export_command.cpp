// gaitc export: the trajectory exactly as the firmware interpolates it, as CSV.

#include <cstdio>
#include <iostream>
#include <sstream>

#include "arguments.hpp"
#include "commands.hpp"
#include "console.hpp"
#include "gait/common/error.hpp"
#include "gait/common/file_io.hpp"
#include "gait/robot/robot.hpp"
#include "gait/table/export.hpp"
#include "gait/table/table.hpp"

namespace gaitc {
namespace {

constexpr double kMicrosPerSecond = 1e6;
constexpr const char* kCsvFormat = "csv";

const char* const kHelp =
    "usage: gaitc export TABLE [--format csv] [--rate HZ] [-o FILE] [--robot URDF] [--servo-map CSV]\n"
    "\n"
    "Samples a gait table with the firmware's own interpolator and writes it as CSV: a column t_s, then\n"
    "for every joint in table order <joint>_rad and <joint>_units. Samples are at round(i * 1e6 / HZ)\n"
    "microseconds up to and including the table's duration. <joint>_units is the interpolator's Q4\n"
    "position / 16, exact to 4 decimals (the servo is sent it rounded half up); <joint>_rad is its\n"
    "angle through the servo map.\n"
    "\n"
    "  --format csv       the output format (csv is the only one)\n"
    "  --rate HZ          samples per second, up to 1000000 (default: the table's control tick rate)\n"
    "  -o, --output FILE  write to FILE, whole or not at all (default: standard output)\n"
    "  --robot URDF       robot model the servo map is checked against (default: the project's)\n"
    "  --servo-map CSV    servo map naming the joints (default: the project's servo_map.csv)\n";

const std::vector<OptionSpec> kOptions = {
    {"--format", "", true}, {"--rate", "", true}, {"--output", "-o", true}, {"--robot", "", true},
    {"--servo-map", "", true},
};

}  // namespace

int run_export(const std::vector<std::string>& args) {
  const Arguments arguments("export", args, kOptions);
  if (arguments.help()) {
    std::fputs(kHelp, stdout);
    return kExitOk;
  }
  const std::string table_path = arguments.single_positional("TABLE");
  const std::string format_name = arguments.value("--format").value_or(kCsvFormat);
  if (format_name != kCsvFormat) throw gait::OptionError("--format", "only 'csv' is supported, found '" + format_name + "'");
  const std::optional<double> requested_rate_hz = arguments.positive_number("--rate");

  const gait::table::Table table = gait::table::Table::read(table_path);
  const gait::robot::Robot robot = gait::robot::load_robot(arguments.value("--robot").value_or(default_urdf_path()),
                                                           arguments.value("--servo-map").value_or(default_servo_map_path()));
  const double rate_hz = requested_rate_hz.value_or(kMicrosPerSecond / table.view().tick_us);

  const std::optional<std::string> output_path = arguments.value("--output");
  if (!output_path) {
    gait::table::write_trajectory_csv(table, robot.servos, rate_hz, std::cout, terminal_progress());
    std::cout.flush();
    if (!std::cout) throw gait::InputError("<stdout>", "cannot write");
    return kExitOk;
  }
  std::ostringstream csv;
  gait::table::write_trajectory_csv(table, robot.servos, rate_hz, csv, terminal_progress());
  gait::write_file_atomic(*output_path, csv.str());
  std::fprintf(stderr, "gaitc: wrote %s: %zu samples at %g Hz of %u joints\n", output_path->c_str(),
               gait::table::export_row_count(table, rate_hz), rate_hz, table.view().joint_count);
  return kExitOk;
}

}  // namespace gaitc
