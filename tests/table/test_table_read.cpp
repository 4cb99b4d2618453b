#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "gait/common/error.hpp"
#include "gait/common/file_io.hpp"
#include "gait/table/table.hpp"
#include "test_support.hpp"

namespace {

using gait::table::Table;

std::string open_error(std::vector<std::uint8_t> image) {
  try {
    Table table(std::move(image), "walk.gtbl");
  } catch (const gait::InputError& error) {
    return error.what();
  }
  return "";
}

std::vector<std::uint8_t> builtin_image() { return test_support::compile_builtin(test_support::project_robot()).image; }

}  // namespace

// A table file reads back through gt_table_open, with its name and CRC from the header.
TEST(TableRead, ReadsACompiledTableFile) {
  const auto dir = test_support::scratch_dir();
  const std::string path = (dir / "walk.gtbl").string();
  const std::vector<std::uint8_t> image = builtin_image();
  gait::write_file_atomic(path, image.data(), image.size());
  const Table table = Table::read(path);
  EXPECT_EQ(table.image(), image);
  EXPECT_EQ(table.source(), path);
  EXPECT_EQ(table.crc32(), gt_image_crc32(image.data(), static_cast<std::uint32_t>(image.size())));
}

// Damage is reported with the shared loader's own reason: a flipped bit fails the CRC, a cut file is
// truncated, a foreign file has no magic, and bytes after the table are not silently ignored.
TEST(TableRead, ReportsDamageWithTheLoadersReason) {
  std::vector<std::uint8_t> flipped = builtin_image();
  flipped[flipped.size() / 2] ^= 0x01;
  EXPECT_EQ(open_error(flipped), "walk.gtbl: not a valid gait table: CRC-32 mismatch");

  std::vector<std::uint8_t> cut = builtin_image();
  cut.resize(cut.size() - 1);
  EXPECT_EQ(open_error(cut), "walk.gtbl: not a valid gait table: truncated table image");

  EXPECT_EQ(open_error(std::vector<std::uint8_t>(GT_HEADER_BYTES, 'x')), "walk.gtbl: not a valid gait table: not a gait table (bad magic)");

  std::vector<std::uint8_t> padded = builtin_image();
  padded.push_back(0);
  EXPECT_EQ(open_error(padded).rfind("walk.gtbl: not a valid gait table: 1 bytes after the table's end", 0), 0u);
}

// A moved table still reads its own image: the view follows the buffer.
TEST(TableRead, SurvivesAMove) {
  Table original(builtin_image(), "walk.gtbl");
  const std::vector<std::int32_t> before = original.sample_q(123456);
  const Table moved(std::move(original));
  EXPECT_EQ(moved.view().image, moved.image().data());
  EXPECT_EQ(moved.sample_q(123456), before);
}
