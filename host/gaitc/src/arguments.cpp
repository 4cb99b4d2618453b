#include "arguments.hpp"

#include <algorithm>
#include <cmath>

#include "gait/common/error.hpp"
#include "gait/common/text.hpp"

namespace gaitc {

UsageError::UsageError(const std::string& command, const std::string& problem)
    : std::runtime_error(command.empty() ? problem : command + ": " + problem), command_(command) {}

OptionError::OptionError(const std::string& option, const std::string& problem)
    : std::runtime_error(gait::one_line(option + ": " + problem)) {}

Arguments::Arguments(std::string command, const std::vector<std::string>& args, const std::vector<OptionSpec>& specs)
    : command_(std::move(command)) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (arg == "--help" || arg == "-h") {
      help_ = true;
      continue;
    }
    if (arg.size() < 2 || arg[0] != '-') {
      positional_.push_back(arg);
      continue;
    }
    const std::size_t equals = arg.find('=');
    const std::string name = arg.substr(0, equals);
    const auto spec = std::find_if(specs.begin(), specs.end(), [&](const OptionSpec& s) {
      return s.name == name || (!s.short_name.empty() && s.short_name == name);
    });
    if (spec == specs.end()) throw UsageError(command_, "unknown option " + gait::quoted(name));
    const std::string canonical(spec->name);
    if (std::any_of(given_.begin(), given_.end(), [&](const auto& entry) { return entry.first == canonical; }))
      throw UsageError(command_, canonical + " given twice");
    if (!spec->takes_value) {
      if (equals != std::string::npos) throw UsageError(command_, canonical + " takes no value");
      given_.emplace_back(canonical, std::nullopt);
      continue;
    }
    if (equals != std::string::npos) {
      given_.emplace_back(canonical, arg.substr(equals + 1));
    } else if (i + 1 < args.size()) {
      given_.emplace_back(canonical, args[++i]);
    } else {
      throw UsageError(command_, canonical + " needs a value");
    }
  }
}

bool Arguments::flag(std::string_view name) const {
  return std::any_of(given_.begin(), given_.end(), [&](const auto& entry) { return entry.first == name; });
}

std::optional<std::string> Arguments::value(std::string_view name) const {
  const auto found = std::find_if(given_.begin(), given_.end(), [&](const auto& entry) { return entry.first == name; });
  return found == given_.end() ? std::nullopt : found->second;
}

std::string Arguments::required(std::string_view name) const {
  const std::optional<std::string> given = value(name);
  if (!given) throw UsageError(command_, "missing " + std::string(name));
  return *given;
}

std::string Arguments::single_positional(std::string_view what) const {
  if (positional_.empty()) throw UsageError(command_, "missing " + std::string(what));
  if (positional_.size() > 1) throw UsageError(command_, "unexpected argument " + gait::quoted(positional_[1]));
  return positional_.front();
}

void Arguments::exclusive(std::string_view first, std::string_view second) const {
  if (flag(first) && flag(second))
    throw UsageError(command_, std::string(first) + " and " + std::string(second) + " exclude each other");
}

std::optional<double> Arguments::number_at_least(std::string_view name, double low, bool low_allowed) const {
  const std::optional<std::string> text = value(name);
  if (!text) return std::nullopt;
  const std::optional<double> number = gait::parse_double(*text);
  if (!number || !std::isfinite(*number) || *number < low || (*number == low && !low_allowed))
    throw OptionError(std::string(name), std::string(low_allowed ? "expected a number >= 0" : "expected a positive number") +
                                             ", found " + gait::quoted(*text));
  return number;
}

std::optional<double> Arguments::positive_number(std::string_view name) const {
  return number_at_least(name, 0.0, false);
}

std::optional<double> Arguments::non_negative_number(std::string_view name) const {
  return number_at_least(name, 0.0, true);
}

std::optional<long long> Arguments::integer_in(std::string_view name, long long low, long long high) const {
  const std::optional<std::string> text = value(name);
  if (!text) return std::nullopt;
  const std::optional<long long> number = gait::parse_integer(*text);
  if (!number || *number < low || *number > high)
    throw OptionError(std::string(name), "expected an integer in " + std::to_string(low) + ".." +
                                                   std::to_string(high) + ", found " + gait::quoted(*text));
  return number;
}

}  // namespace gaitc
