#include "gait/motion/builtin_walk.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <optional>
#include <set>

#include "gait/common/angles.hpp"
#include "gait/common/error.hpp"
#include "gait/common/text.hpp"

namespace gait::motion {
namespace {

constexpr char kSeparator = ',';
constexpr char kCommentMark = '#';
constexpr std::string_view kTableHeaderKey = "coordinate";
// Fields of a coordinate row before its Fourier coefficients.
constexpr std::size_t kLeadingFields = 3;
// More harmonics than this would resolve features shorter than 1/40 of a stride: noise, not gait.
constexpr long long kMaxHarmonics = 20;
constexpr std::array<std::string_view, 6> kRequiredKeys = {"source",         "period_s",             "harmonics",
                                                           "source_rate_hz", "phase0_source_time_s", "phase0_event"};

std::string expected_table_header(std::size_t harmonics) {
  std::string header = std::string(kTableHeaderKey) + ",fit,rms_residual_deg,a0_deg";
  for (std::size_t k = 1; k <= harmonics; ++k)
    header += ",a" + std::to_string(k) + "_deg,b" + std::to_string(k) + "_deg";
  return header;
}

double positive_number(const std::map<std::string, std::pair<std::string, std::size_t>, std::less<>>& keys,
                       std::string_view key, const std::string& source) {
  const auto& [value, line_number] = keys.find(key)->second;
  const std::optional<double> number = parse_double(value);
  if (!number || !std::isfinite(*number) || *number <= 0.0)
    throw InputError::at_line(source, line_number, std::string(key) + " must be a positive number, found " + quoted(value));
  return *number;
}

double finite_number(std::string_view token, std::string_view what, const std::string& source, std::size_t line_number) {
  const std::optional<double> number = parse_double(token);
  if (!number || !std::isfinite(*number))
    throw InputError::at_line(source, line_number, std::string(what) + " " + quoted(token) + " is not a finite number");
  return *number;
}

}  // namespace

GaitCycle parse_cycle_csv(std::string_view text, const std::string& source) {
  GaitCycle cycle;
  cycle.source = source;
  // key -> (value, line) of the key-value lines before the coordinate table
  std::map<std::string, std::pair<std::string, std::size_t>, std::less<>> keys;
  std::optional<std::size_t> harmonics;
  std::set<std::string> seen_coordinates;

  const std::vector<std::string_view> lines = split_lines(text);
  for (std::size_t index = 0; index < lines.size(); ++index) {
    const std::size_t line_number = index + 1;
    const std::string_view line = trim(lines[index]);
    if (line.empty() || line.front() == kCommentMark) continue;
    const std::size_t comma = line.find(kSeparator);
    const std::string_view first = trim(line.substr(0, comma));

    if (!harmonics && first != kTableHeaderKey) {
      // A key-value line; the value is the rest of the line, so free text may hold commas.
      if (comma == std::string_view::npos)
        throw InputError::at_line(source, line_number, "expected key,value, found " + quoted(line));
      if (std::find(kRequiredKeys.begin(), kRequiredKeys.end(), first) == kRequiredKeys.end())
        throw InputError::at_line(source, line_number, "unknown key " + quoted(first));
      if (!keys.emplace(std::string(first), std::make_pair(std::string(trim(line.substr(comma + 1))), line_number)).second)
        throw InputError::at_line(source, line_number, "key " + quoted(first) + " appears twice");
      continue;
    }

    if (!harmonics) {
      for (std::string_view key : kRequiredKeys)
        if (keys.count(key) == 0) throw InputError(source, "no " + std::string(key) + " line before the coordinate table");
      const auto& [harmonics_text, harmonics_line] = keys.find("harmonics")->second;
      const std::optional<long long> count = parse_integer(harmonics_text);
      if (!count || *count < 1 || *count > kMaxHarmonics)
        throw InputError::at_line(source, harmonics_line,
                                  "harmonics must be an integer in 1.." + std::to_string(kMaxHarmonics) + ", found " +
                                      quoted(harmonics_text));
      harmonics = static_cast<std::size_t>(*count);
      cycle.provenance = keys.find("source")->second.first;
      cycle.phase0_event = keys.find("phase0_event")->second.first;
      cycle.period_s = positive_number(keys, "period_s", source);
      cycle.source_rate_hz = positive_number(keys, "source_rate_hz", source);
      const auto& [phase_text, phase_line] = keys.find("phase0_source_time_s")->second;
      cycle.phase0_source_time_s = finite_number(phase_text, "phase0_source_time_s", source, phase_line);
      const std::string expected = expected_table_header(*harmonics);
      if (line != expected)
        throw InputError::at_line(source, line_number, "expected the header '" + expected + "'");
      continue;
    }

    const std::vector<std::string_view> fields = split_fields(line, kSeparator);
    const std::size_t expected_fields = kLeadingFields + 1 + 2 * *harmonics;
    if (fields.size() != expected_fields)
      throw InputError::at_line(source, line_number,
                                "expected " + std::to_string(expected_fields) + " fields, found " +
                                    std::to_string(fields.size()));
    CycleCoordinate coordinate;
    coordinate.name = std::string(fields[0]);
    if (!seen_coordinates.insert(coordinate.name).second)
      throw InputError::at_line(source, line_number, "coordinate " + coordinate.name + " appears twice");
    if (fields[1] == fit_name(CoordinateFit::kFitted)) {
      coordinate.fit = CoordinateFit::kFitted;
    } else if (fields[1] == fit_name(CoordinateFit::kLocked)) {
      coordinate.fit = CoordinateFit::kLocked;
    } else {
      throw InputError::at_line(source, line_number, "fit must be fitted or locked, found " + quoted(fields[1]));
    }
    coordinate.rms_residual_rad = rad_from_deg(finite_number(fields[2], "rms_residual_deg", source, line_number));
    std::vector<double> coefficients_rad;
    for (std::size_t f = kLeadingFields; f < fields.size(); ++f)
      coefficients_rad.push_back(rad_from_deg(finite_number(fields[f], "coefficient", source, line_number)));
    if (coordinate.fit == CoordinateFit::kLocked &&
        std::any_of(coefficients_rad.begin(), coefficients_rad.end(), [](double c) { return c != 0.0; }))
      throw InputError::at_line(source, line_number, "a locked coordinate must have all coefficients 0");
    coordinate.series.mean_rad = coefficients_rad[0];
    for (std::size_t k = 1; k <= *harmonics; ++k) {
      coordinate.series.cos_rad.push_back(coefficients_rad[2 * k - 1]);
      coordinate.series.sin_rad.push_back(coefficients_rad[2 * k]);
    }
    cycle.coordinates.push_back(std::move(coordinate));
  }
  if (!harmonics) throw InputError(source, "no coordinate table (header '" + std::string(kTableHeaderKey) + ",fit,...')");
  if (cycle.coordinates.empty()) throw InputError(source, "the coordinate table has no rows");
  return cycle;
}

GaitCycle builtin_walk() { return parse_cycle_csv(builtin_walk_text(), std::string(kBuiltinMotionName)); }

}  // namespace gait::motion
