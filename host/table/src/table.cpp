#include "gait/table/table.hpp"

#include <algorithm>
#include <cstring>
#include <limits>

#include "gait/common/error.hpp"
#include "gait/common/file_io.hpp"

namespace gait::table {

Table::Table(std::vector<std::uint8_t> image, std::string source) : image_(std::move(image)), source_(std::move(source)) {
  const gt_status_t status = gt_table_open(&view_, image_.data(), image_.size());
  if (status != GT_OK) throw InputError(source_, std::string("not a valid gait table: ") + gt_status_text(status));
  if (view_.total_bytes != image_.size())
    throw InputError(source_, "not a valid gait table: " + std::to_string(image_.size() - view_.total_bytes) +
                                  " bytes after the table's end (total_bytes " + std::to_string(view_.total_bytes) + ")");
  gt_interp_init(&interp_);
}

Table Table::read(const std::string& path) { return Table(read_binary_file(path), path); }

Table::Table(Table&& other) noexcept
    : image_(std::move(other.image_)), source_(std::move(other.source_)), view_(other.view_), interp_(other.interp_) {
  // The view must point into this object's image; re-point it instead of relying on the moved buffer.
  view_.image = image_.data();
}

std::string Table::name() const {
  const char* field = reinterpret_cast<const char*>(image_.data() + GT_OFF_NAME);
  return std::string(field, strnlen(field, GT_NAME_BYTES));
}

std::uint32_t Table::crc32() const {
  const std::uint8_t* p = image_.data() + GT_OFF_CRC32;
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}

std::vector<std::int32_t> Table::sample_q(std::uint32_t t_us) const {
  std::vector<std::int32_t> pos_q(GT_MAX_JOINTS);
  gt_interp_sample(&interp_, &view_, t_us, pos_q.data());
  pos_q.resize(view_.joint_count);
  return pos_q;
}

std::vector<PlayedRange> Table::played_ranges() const {
  std::vector<PlayedRange> ranges(view_.joint_count,
                                  {std::numeric_limits<std::int32_t>::max(), std::numeric_limits<std::int32_t>::min()});
  const auto include = [&](std::uint32_t t_us) {
    const std::vector<std::int32_t> pos_q = sample_q(t_us);
    for (std::size_t j = 0; j < pos_q.size(); ++j) {
      ranges[j].min_q = std::min(ranges[j].min_q, pos_q[j]);
      ranges[j].max_q = std::max(ranges[j].max_q, pos_q[j]);
    }
  };
  for (std::uint32_t t_us = 0; t_us < view_.duration_us; t_us += view_.tick_us) include(t_us);
  include(view_.duration_us);
  return ranges;
}

}  // namespace gait::table
