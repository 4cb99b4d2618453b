// gaitc import-mtn: a chain of pages of a stock RoboPlus motion file, played through the model of the
// stock motion engine (gait/roboplus/action_engine.hpp), as a looping gait table whose interpolation
// hits the engine's goal position at every 8 ms tick (gait/table/tick_table.hpp).

#include <cstdio>
#include <stdexcept>

#include "arguments.hpp"
#include "commands.hpp"
#include "console.hpp"
#include "gait/common/error.hpp"
#include "gait/common/file_io.hpp"
#include "gait/common/text.hpp"
#include "gait/robot/robot.hpp"
#include "gait/roboplus/action_engine.hpp"
#include "gait/roboplus/mtn.hpp"
#include "gait/table/table.hpp"
#include "gait/table/tick_table.hpp"

namespace gaitc {
namespace {

constexpr double kMicrosPerSecond = 1e6;
constexpr int kDefaultToleranceUnits = 1;
constexpr int kMaxToleranceUnits = 16;
constexpr int kMaxRepeat = 255;

const char* const kHelp =
    "usage: gaitc import-mtn FILE.mtn --pages N,N,... [--repeat R] -o TABLE [--tolerance-units U]\n"
    "                        [--compliance-csv CSV] [--robot URDF] [--servo-map CSV]\n"
    "\n"
    "Plays pages of a RoboPlus Motion file through a model of the stock motion engine (the DARwIn-OP\n"
    "Action engine's interpolation: 8 ms ticks, each step accelerating, cruising and decelerating, the\n"
    "speed carried into the next step where a joint keeps its direction; README 'gaitc import-mtn' says\n"
    "what is modelled and what is unconfirmed) and writes the goal positions of IDs 1..18 as a looping\n"
    "gait table, tick 8000 us, whose interpolation plays every 8 ms tick within U servo units of the\n"
    "engine.\n"
    "\n"
    "The pages play in the order given. A run of them that loops through the pages' own Next links\n"
    "(ff_r_l -> ff_l_r -> ff_r_l in the stock walk, pages 5,6) plays R times; each page also plays its\n"
    "own repeat count. If the whole list is such a run the table is that loop in its steady state;\n"
    "otherwise (a start page, strides and a stop page, e.g. 3,5,6,7) the table starts at rest in the\n"
    "pose the chain ends in, plays the chain and comes to rest there, so looping it replays the chain.\n"
    "A v1 table has no compliance: --compliance-csv writes each servo's compliance slope (2^level of\n"
    "the pages played) as CSV time_s,dxl_id,level,slope.\n"
    "\n"
    "  --pages LIST            page numbers, comma-separated (the file's pages count from 1)\n"
    "  --repeat R              times the looping run of pages plays, 1..255 (default 1)\n"
    "  -o, --output TABLE      the table to write, whole or not at all\n"
    "  --tolerance-units U     largest error allowed at a tick, 0..16 servo units (default 1)\n"
    "  --compliance-csv CSV    also write the compliance slopes there\n"
    "  --robot URDF            robot model (default: the project's bioloid_typea.urdf)\n"
    "  --servo-map CSV         servo map: which ID drives which joint (default: the project's)\n";

const std::vector<OptionSpec> kOptions = {
    {"--pages", "", true},           {"--repeat", "", true},          {"--output", "-o", true},
    {"--tolerance-units", "", true}, {"--compliance-csv", "", true},  {"--robot", "", true},
    {"--servo-map", "", true},
};

std::vector<int> page_list(const std::string& text) {
  std::vector<int> pages;
  for (std::string_view field : gait::split_fields(text, ',')) {
    const std::optional<long long> number = gait::parse_integer(field);
    if (!number || *number < 1 || *number > static_cast<long long>(gait::roboplus::kMtnMaxPages))
      throw OptionError("--pages", "expected page numbers 1..255 separated by commas, found " + gait::quoted(text));
    pages.push_back(static_cast<int>(*number));
  }
  return pages;
}

std::string page_names(const gait::roboplus::MtnFile& file, const std::vector<int>& pages) {
  std::vector<std::string> names;
  for (int number : pages) names.push_back(std::to_string(number) + " '" + file.page(number).name + "'");
  return gait::join(names, ", ");
}

}  // namespace

int run_import_mtn(const std::vector<std::string>& args) {
  const Arguments arguments("import-mtn", args, kOptions);
  if (arguments.help()) {
    std::fputs(kHelp, stdout);
    return kExitOk;
  }
  const std::string mtn_path = arguments.single_positional("FILE.mtn");
  const std::vector<int> listed = page_list(arguments.required("--pages"));
  const std::string output_path = arguments.required("--output");
  const int repeat = static_cast<int>(arguments.integer_in("--repeat", 1, kMaxRepeat).value_or(1));
  const int tolerance = static_cast<int>(
      arguments.integer_in("--tolerance-units", 0, kMaxToleranceUnits).value_or(kDefaultToleranceUnits));
  const std::optional<std::string> compliance_path = arguments.value("--compliance-csv");

  const gait::robot::Robot robot =
      gait::robot::load_robot(arguments.value("--robot").value_or(default_urdf_path()),
                              arguments.value("--servo-map").value_or(default_servo_map_path()));
  const gait::roboplus::MtnFile file = gait::roboplus::read_mtn(mtn_path);
  const gait::roboplus::PageChain chain = gait::roboplus::make_chain(file, listed, repeat);
  const gait::roboplus::Schedule schedule = gait::roboplus::play(file, chain);

  // The engine's IDs in the table's joint order (the servo map's).
  std::vector<int> ids;
  for (const gait::robot::ServoChannel& channel : robot.servos.channels) ids.push_back(channel.dxl_id);
  gait::roboplus::ServoSchedule servo_schedule = gait::roboplus::for_servos(schedule, ids, robot.servos.source);
  gait::table::TickTrajectory trajectory;
  trajectory.tick_us = gait::roboplus::kEngineTickUs;
  trajectory.units = std::move(servo_schedule.units);
  trajectory.units_per_s = std::move(servo_schedule.units_per_s);
  trajectory.anchor_ticks = std::move(servo_schedule.step_end_ticks);
  std::vector<std::string> numbers;
  for (int number : listed) numbers.push_back(std::to_string(number));
  gait::table::TableHeader header;
  header.tick_us = static_cast<std::uint16_t>(gait::roboplus::kEngineTickUs);
  header.name = "mtn " + gait::join(numbers, ",");

  gait::table::TickTable written;
  try {
    written = gait::table::write_tick_table(trajectory, robot.servos, header, tolerance);
  } catch (const std::length_error& error) {
    throw gait::InputError(mtn_path, "pages " + gait::join(numbers, ",") + " repeated " + std::to_string(repeat) +
                                         " times: " + error.what() + "; import fewer repeats or raise --tolerance-units");
  }
  const std::string compliance =
      compliance_path ? gait::roboplus::compliance_csv(file, schedule, ids) : std::string();
  gait::write_file_atomic(output_path, written.image.data(), written.image.size());
  if (compliance_path) gait::write_file_atomic(*compliance_path, compliance);

  const gait::table::Table table(written.image, output_path);
  std::printf("mtn      %s: pages %s%s\n", mtn_path.c_str(), page_names(file, listed).c_str(),
              chain.loops ? " (a loop, in its steady state)" : " (from rest to rest)");
  std::printf("engine   %zu steps, %zu ticks of 8 ms = %.3f s\n", schedule.steps.size(), schedule.tick_count(),
              static_cast<double>(schedule.tick_count()) * gait::roboplus::kEngineTickUs / kMicrosPerSecond);
  std::printf("fit      %zu ticks x %zu joints: played goal within %d units of the engine's (max %d, rms %.3f)\n",
              schedule.tick_count() + 1, ids.size(), tolerance, written.max_error_units, written.rms_error_units);
  std::printf("table    %s: %u keys, tick %u us, looping, %zu bytes, name '%s', crc32 0x%08x\n", output_path.c_str(),
              table.view().key_count, table.view().tick_us, written.image.size(), table.name().c_str(),
              table.crc32());
  if (compliance_path) std::printf("compliance %s\n", compliance_path->c_str());
  return kExitOk;
}

}  // namespace gaitc
