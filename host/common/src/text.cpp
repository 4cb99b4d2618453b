#include "gait/common/text.hpp"

#include <charconv>
#include <sstream>
#include <system_error>

namespace gait {
namespace {

constexpr std::string_view kBlank = " \t\r\n";
constexpr std::string_view kFieldGap = " \t";
// Longest token an error message repeats before cutting it.
constexpr std::size_t kQuotedTokenMax = 40;

// std::from_chars does not take the '+' that other tools write before exponents' mantissas.
std::string_view without_plus(std::string_view token) {
  return token.size() > 1 && token.front() == '+' ? token.substr(1) : token;
}

}  // namespace

std::string_view trim(std::string_view text) {
  const std::size_t first = text.find_first_not_of(kBlank);
  if (first == std::string_view::npos) return {};
  const std::size_t last = text.find_last_not_of(kBlank);
  return text.substr(first, last - first + 1);
}

std::vector<std::string_view> split_lines(std::string_view text) {
  std::vector<std::string_view> lines;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    start = end + 1;
  }
  return lines;
}

std::vector<std::string_view> split_whitespace(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = line.find_first_not_of(kFieldGap);
  while (start != std::string_view::npos) {
    std::size_t end = line.find_first_of(kFieldGap, start);
    if (end == std::string_view::npos) end = line.size();
    fields.push_back(line.substr(start, end - start));
    start = line.find_first_not_of(kFieldGap, end);
  }
  return fields;
}

std::vector<std::string_view> split_fields(std::string_view line, char separator) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  for (;;) {
    const std::size_t end = line.find(separator, start);
    fields.push_back(trim(line.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start)));
    if (end == std::string_view::npos) return fields;
    start = end + 1;
  }
}

std::optional<double> parse_double(std::string_view token) {
  token = without_plus(token);
  double value = 0.0;
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (token.empty() || error != std::errc() || end != token.data() + token.size()) return std::nullopt;
  return value;
}

std::optional<long long> parse_integer(std::string_view token) {
  token = without_plus(token);
  long long value = 0;
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (token.empty() || error != std::errc() || end != token.data() + token.size()) return std::nullopt;
  return value;
}

std::string fixed_text(double value, int decimals) {
  std::ostringstream text;
  text.precision(decimals);
  text << std::fixed << value;
  return text.str();
}

std::string quoted(std::string_view token) {
  if (token.size() <= kQuotedTokenMax) return "'" + std::string(token) + "'";
  return "'" + std::string(token.substr(0, kQuotedTokenMax)) + "...'";
}

std::string join(const std::vector<std::string>& items, std::string_view separator) {
  std::string joined;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) joined += separator;
    joined += items[i];
  }
  return joined;
}

}  // namespace gait
