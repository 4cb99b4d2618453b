#pragma once
/// \file
/// Strict, locale-independent text parsing shared by the .mot reader, the CSV readers (servo map, built-in
/// walk) and the command line. Parsers return std::nullopt instead of throwing, so that each caller can say
/// which file, line and field was wrong.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace gait {

/// `text` without leading and trailing spaces, tabs, CR and LF.
std::string_view trim(std::string_view text);

/// The lines of `text`, split at LF; a CR before the LF (Windows files) is dropped. A final line break
/// does not start another line.
std::vector<std::string_view> split_lines(std::string_view text);

/// The fields of `line` separated by runs of spaces or tabs (the .mot layout); no empty fields.
std::vector<std::string_view> split_whitespace(std::string_view line);

/// The fields of `line` separated by `separator`, each trimmed; "a,,b" has an empty middle field. No
/// quoting: the project's CSV files hold names and numbers only.
std::vector<std::string_view> split_fields(std::string_view line, char separator);

/// The number a whole token spells (decimal or exponent notation, an optional sign), or nullopt if any
/// character is left over. "nan" and "inf" parse; callers that need finite values check std::isfinite.
std::optional<double> parse_double(std::string_view token);
/// The integer a whole token spells, or nullopt.
std::optional<long long> parse_integer(std::string_view token);

/// A token quoted for an error message, cut to a readable length: `'abc'`.
std::string quoted(std::string_view token);

/// `value` with `decimals` digits after the point, for messages and summaries: fixed_text(1.5, 2) is "1.50".
std::string fixed_text(double value, int decimals);

/// `a, b, c`.
std::string join(const std::vector<std::string>& items, std::string_view separator);

}  // namespace gait
