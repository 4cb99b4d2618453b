// gaitc info: check a table as the firmware does and show what it holds.

#include <cstdio>

#include "arguments.hpp"
#include "commands.hpp"
#include "gait/table/table.hpp"

namespace gaitc {
namespace {

constexpr double kMicrosPerSecond = 1e6;

const char* const kHelp =
    "usage: gaitc info TABLE\n"
    "\n"
    "Checks a gait table with the firmware's own loader (header, CRC-32, key times and positions, loop\n"
    "seam) and prints its header and, per joint, the range of servo positions the firmware plays (one\n"
    "sample per control tick). An invalid table is an error naming the first rule it breaks.\n";

}  // namespace

int run_info(const std::vector<std::string>& args) {
  const Arguments arguments("info", args, {});
  if (arguments.help()) {
    std::fputs(kHelp, stdout);
    return kExitOk;
  }
  const gait::table::Table table = gait::table::Table::read(arguments.single_positional("TABLE"));
  const gt_table_t& view = table.view();
  std::printf("table    %s: valid gait table, format v%u\n", table.source().c_str(), GT_FORMAT_VERSION);
  std::printf("name     '%s'\n", table.name().c_str());
  std::printf("size     %u bytes, crc32 0x%08x\n", view.total_bytes, table.crc32());
  std::printf("keys     %u over %.6f s%s\n", view.key_count, view.duration_us / kMicrosPerSecond,
              (view.flags & GT_FLAG_LOOP) ? ", looping" : ", played once");
  std::printf("tick     %u us (%.1f Hz)\n", view.tick_us, kMicrosPerSecond / view.tick_us);
  std::printf("joints   %u\n\n", view.joint_count);
  std::printf("%5s %3s %10s %10s\n", "joint", "id", "min units", "max units");
  const std::vector<gait::table::PlayedRange> ranges = table.played_ranges();
  for (std::size_t j = 0; j < ranges.size(); ++j)
    std::printf("%5zu %3u %10.4f %10.4f\n", j, view.dxl_id[j], ranges[j].min_q / static_cast<double>(GT_POS_ONE),
                ranges[j].max_q / static_cast<double>(GT_POS_ONE));
  return kExitOk;
}

}  // namespace gaitc
