#pragma once
/// \file
/// A gait table image as the host reads it: checked by the shared gt_table_open(), the same check the
/// firmware runs before it plays a bank, and sampled with the shared gt_interp_sample(), the firmware's own
/// interpolator. The host never re-implements either.

#include <cstdint>
#include <string>
#include <vector>

#include "gait/table.h"

namespace gait::table {

/// Positions of one joint over a played table, Q4 servo units.
struct PlayedRange {
  std::int32_t min_q = 0;
  std::int32_t max_q = 0;
};

class Table {
 public:
  /// Checks `image` with gt_table_open(); throws InputError(source, "not a valid gait table: <reason>").
  Table(std::vector<std::uint8_t> image, std::string source);
  /// Reads and checks a table file.
  static Table read(const std::string& path);

  // The view points into the image, so a copy would point into the original; moves keep the buffer.
  Table(const Table&) = delete;
  Table& operator=(const Table&) = delete;
  Table(Table&& other) noexcept;
  Table& operator=(Table&&) = delete;

  const gt_table_t& view() const { return view_; }
  const std::vector<std::uint8_t>& image() const { return image_; }
  const std::string& source() const { return source_; }
  /// The header's name field, NUL padding removed.
  std::string name() const;
  std::uint32_t crc32() const;

  /// Every joint's Q4 position at t_us, from gt_interp_sample().
  std::vector<std::int32_t> sample_q(std::uint32_t t_us) const;
  /// The range of every joint over the positions the firmware plays: one sample per control tick of the
  /// table's duration, and the end.
  std::vector<PlayedRange> played_ranges() const;

 private:
  std::vector<std::uint8_t> image_;
  std::string source_;
  gt_table_t view_{};
  mutable gt_interp_t interp_{};  // the interpolator's segment cache; sampling does not change the table
};

}  // namespace gait::table
