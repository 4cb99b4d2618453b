// gaitc export: the trajectory exactly as the firmware interpolates it, and the support the filter
// planned (gait/table/support.hpp), as CSV.

#include <cstdio>
#include <iostream>
#include <sstream>

#include "arguments.hpp"
#include "commands.hpp"
#include "console.hpp"
#include "gait/common/error.hpp"
#include "gait/common/file_io.hpp"
#include "gait/dynamics/contact.hpp"
#include "gait/filter/stride_support.hpp"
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
    "for every joint in table order <joint>_rad and <joint>_units, then support. Samples are at\n"
    "round(i * 1e6 / HZ) microseconds up to and including the table's duration. <joint>_units is the\n"
    "interpolator's Q4 position / 16, exact to 4 decimals (the servo is sent it rounded half up);\n"
    "<joint>_rad is its angle through the servo map.\n"
    "\n"
    "support is the stance the dynamics filter planned: double, right or left, or none for a table\n"
    "that is no filter stride. The table format has no field for it; it is derived from the table by\n"
    "the filter's step model (shared/TABLE_FORMAT.md): the filter writes one right-stance step and then\n"
    "its mirror image, so a looping table with an odd key count, its middle key at half the duration D,\n"
    "each key of the second half the mirror of the key D/2 earlier (each r_ joint at its l_ partner's\n"
    "angle, within 1/16 unit), both soles flat on the ground at t = 0 and D/2 and the trailing sole\n"
    "moved within the step, is a filter stride: support(t) = double while (t mod D/2) <= S, the double\n"
    "support the table shows (the last key up to which the trailing sole still stands), else right if\n"
    "(t mod D) < D/2, else left (so t = D, the seam, begins the next step). A --kinematic table (the\n"
    "human stride, which starts at a heel strike) has no planned support: none on every row. The stderr\n"
    "line after -o says which case applies.\n"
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
  if (format_name != kCsvFormat) throw OptionError("--format", "only 'csv' is supported, found '" + format_name + "'");
  const std::optional<double> requested_rate_hz = arguments.positive_number("--rate");

  const gait::table::Table table = gait::table::Table::read(table_path);
  const std::string urdf_path = arguments.value("--robot").value_or(default_urdf_path());
  const gait::robot::Robot robot =
      gait::robot::load_robot(urdf_path, arguments.value("--servo-map").value_or(default_servo_map_path()));
  const double rate_hz = requested_rate_hz.value_or(kMicrosPerSecond / table.view().tick_us);
  // The support the filter planned, derived from the table (its format has no field for it).
  const gait::filter::StrideSupport support(table.image(), robot);
  const gait::table::SupportFn support_at = [&support](std::uint32_t t_us) { return support.at(t_us); };

  const std::optional<std::string> output_path = arguments.value("--output");
  if (!output_path) {
    gait::table::write_trajectory_csv(table, robot.servos, rate_hz, std::cout, terminal_progress(), support_at);
    std::cout.flush();
    if (!std::cout) throw gait::InputError("<stdout>", "cannot write");
    return kExitOk;
  }
  std::ostringstream csv;
  gait::table::write_trajectory_csv(table, robot.servos, rate_hz, csv, terminal_progress(), support_at);
  gait::write_file_atomic(*output_path, csv.str());
  std::fprintf(stderr, "gaitc: wrote %s: %zu samples at %g Hz of %u joints, support %s\n", output_path->c_str(),
               gait::table::export_row_count(table, rate_hz), rate_hz, table.view().joint_count,
               !support.planned()             ? ("none: not a filter stride, " + support.why_unplanned()).c_str()
               : support.double_support_us() == 0 ? "right then left (a filter stride)"
                                                  : format("double for %.3f s, then right; the same, then left "
                                                                 "(a filter stride with double-support phases)",
                                                                 support.double_support_us() * 1e-6).c_str());
  return kExitOk;
}

}  // namespace gaitc
