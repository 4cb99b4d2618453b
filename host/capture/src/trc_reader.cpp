#include "gait/capture/trc_reader.hpp"

#include <cmath>
#include <limits>

#include "gait/common/error.hpp"
#include "gait/common/file_io.hpp"
#include "gait/common/text.hpp"

namespace gait::capture {
namespace {

// Line numbers (1-based) of the fixed header of a .trc file.
constexpr std::size_t kKeysLine = 2;
constexpr std::size_t kValuesLine = 3;
constexpr std::size_t kNamesLine = 4;
constexpr std::size_t kAxesLine = 5;
constexpr std::size_t kHeaderLines = kAxesLine;
// Frame# and Time precede the marker columns.
constexpr std::size_t kLeadingColumns = 2;
constexpr std::size_t kAxes = 3;

struct Header {
  double rate_hz = 0.0;
  long long frame_count = 0;
  long long marker_count = 0;
  double metres_per_unit = 0.0;
};

std::string_view header_value(const std::vector<std::string_view>& keys, const std::vector<std::string_view>& values,
                              std::string_view key, const std::string& source) {
  for (std::size_t i = 0; i < keys.size(); ++i)
    if (keys[i] == key) {
      if (i >= values.size()) throw InputError::at_line(source, kValuesLine, "no value under " + quoted(key));
      return values[i];
    }
  throw InputError::at_line(source, kKeysLine, "no " + quoted(key) + " in the header");
}

Header parse_header(const std::vector<std::string_view>& lines, const std::string& source) {
  const std::vector<std::string_view> keys = split_whitespace(lines[kKeysLine - 1]);
  const std::vector<std::string_view> values = split_whitespace(lines[kValuesLine - 1]);
  Header header;
  const std::string_view rate = header_value(keys, values, "DataRate", source);
  const std::optional<double> rate_hz = parse_double(rate);
  if (!rate_hz || !std::isfinite(*rate_hz) || *rate_hz <= 0.0)
    throw InputError::at_line(source, kValuesLine, "DataRate " + quoted(rate) + " is not a positive number");
  header.rate_hz = *rate_hz;
  const auto count = [&](std::string_view key) {
    const std::string_view token = header_value(keys, values, key, source);
    const std::optional<long long> n = parse_integer(token);
    if (!n || *n < 0) throw InputError::at_line(source, kValuesLine, std::string(key) + " " + quoted(token) + " is not a count");
    return *n;
  };
  header.frame_count = count("NumFrames");
  header.marker_count = count("NumMarkers");
  const std::string_view units = header_value(keys, values, "Units", source);
  header.metres_per_unit = metres_per_unit(units);
  if (header.metres_per_unit == 0.0)
    throw InputError::at_line(source, kValuesLine, "unknown units " + quoted(units) + " (expected mm, cm or m)");
  return header;
}

// The names line has one name per marker followed by two empty cells (the Y and Z columns); some writers
// drop the trailing empties, so names are collected from the non-empty cells after Frame# and Time.
std::vector<std::string> parse_names(std::string_view line, const std::string& source) {
  const std::vector<std::string_view> cells = split_fields(line, '\t');
  if (cells.size() < kLeadingColumns || cells[0] != "Frame#" || cells[1] != "Time")
    throw InputError::at_line(source, kNamesLine, "expected the column names 'Frame#', 'Time', then the markers");
  std::vector<std::string> names;
  for (std::size_t i = kLeadingColumns; i < cells.size(); ++i)
    if (!cells[i].empty()) names.emplace_back(cells[i]);
  return names;
}

}  // namespace

MarkerSet parse_trc(std::string_view text, const std::string& source) {
  const std::vector<std::string_view> lines = split_lines(text);
  if (lines.size() < kHeaderLines) throw InputError(source, "truncated: the header needs 5 lines, the file has " + std::to_string(lines.size()));
  if (split_whitespace(lines[0]).empty() || split_whitespace(lines[0])[0] != "PathFileType")
    throw InputError::at_line(source, 1, "not a .trc file (the first word is not 'PathFileType')");
  const Header header = parse_header(lines, source);

  MarkerSet markers;
  markers.source = source;
  markers.rate_hz = header.rate_hz;
  markers.marker_names = parse_names(lines[kNamesLine - 1], source);
  if (static_cast<long long>(markers.marker_count()) != header.marker_count)
    throw InputError::at_line(source, kNamesLine, "NumMarkers is " + std::to_string(header.marker_count) + " but " +
                                                      std::to_string(markers.marker_count()) + " marker names follow");
  markers.positions_m.assign(markers.marker_count(), {});
  const std::size_t columns = kLeadingColumns + kAxes * markers.marker_count();
  constexpr double kGap = std::numeric_limits<double>::quiet_NaN();

  for (std::size_t i = kHeaderLines; i < lines.size(); ++i) {
    const std::size_t line_number = i + 1;
    if (trim(lines[i]).empty()) continue;  // the blank line after the axes, or trailing ones
    std::vector<std::string_view> cells = split_fields(lines[i], '\t');
    // A trailing tab (as OpenSim writes) leaves one empty cell past the last Z.
    while (cells.size() > columns && cells.back().empty()) cells.pop_back();
    if (cells.size() < columns)
      throw InputError::at_line(source, line_number, "has " + std::to_string(cells.size()) + " columns, expected " +
                                                          std::to_string(columns) + " (Frame#, Time and X/Y/Z of " +
                                                          std::to_string(markers.marker_count()) + " markers)");
    if (cells.size() > columns)
      throw InputError::at_line(source, line_number, "has " + std::to_string(cells.size()) + " columns, expected " + std::to_string(columns));
    const std::optional<double> time_s = parse_double(cells[1]);
    if (!time_s || !std::isfinite(*time_s)) throw InputError::at_line(source, line_number, "time " + quoted(cells[1]) + " is not a number");
    if (!markers.time_s.empty() && !(*time_s > markers.time_s.back()))
      throw InputError::at_line(source, line_number, "time " + std::string(cells[1]) + " s does not increase");
    markers.time_s.push_back(*time_s);
    for (std::size_t m = 0; m < markers.marker_count(); ++m) {
      Point3_m point_m{};
      std::size_t empty_cells = 0;
      for (std::size_t axis = 0; axis < kAxes; ++axis) {
        const std::string_view cell = cells[kLeadingColumns + kAxes * m + axis];
        if (cell.empty()) {
          ++empty_cells;
          continue;
        }
        const std::optional<double> value = parse_double(cell);
        if (!value) throw InputError::at_line(source, line_number, "marker " + quoted(markers.marker_names[m]) + ": " + quoted(cell) + " is not a number");
        point_m[axis] = *value * header.metres_per_unit;
      }
      // A marker is seen in all three coordinates or in none; a partial sample is a broken file.
      if (empty_cells == kAxes || !is_visible(point_m)) point_m = {kGap, kGap, kGap};
      else if (empty_cells != 0)
        throw InputError::at_line(source, line_number, "marker " + quoted(markers.marker_names[m]) + " has only some of X, Y, Z");
      markers.positions_m[m].push_back(point_m);
    }
  }
  if (static_cast<long long>(markers.frame_count()) != header.frame_count)
    throw InputError(source, (markers.frame_count() < static_cast<std::size_t>(header.frame_count) ? "truncated: " : "") +
                                 std::string("NumFrames is ") + std::to_string(header.frame_count) + " but " +
                                 std::to_string(markers.frame_count()) + " data rows follow");
  validate(markers);
  return markers;
}

MarkerSet read_trc(const std::string& path) { return parse_trc(read_text_file(path), path); }

}  // namespace gait::capture
