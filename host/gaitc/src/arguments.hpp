#pragma once
// Command-line parsing for gaitc's subcommands: `--name VALUE`, `--name=VALUE`, short aliases (`-o FILE`),
// flags, and positional arguments. Problems are UsageError (unknown or repeated option, missing value)
// or OptionError (a value that does not parse or cannot work), both reported as one line with exit code 2.

#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace gaitc {

/// The command line itself is wrong: an unknown command or option, a missing argument.
class UsageError : public std::runtime_error {
 public:
  UsageError(const std::string& command, const std::string& problem);
  const std::string& command() const { return command_; }

 private:
  std::string command_;
};

/// A command-line option whose value is malformed or cannot work with the inputs: `--OPTION: PROBLEM`.
class OptionError : public std::runtime_error {
 public:
  /// \param[in] option the option as typed, e.g. "--keys".
  /// \param[in] problem what is wrong with its value; line breaks become spaces.
  OptionError(const std::string& option, const std::string& problem);
};

struct OptionSpec {
  std::string_view name;        ///< "--output"
  std::string_view short_name;  ///< "-o", or empty
  bool takes_value;
};

class Arguments {
 public:
  /// Parses `args` (after the command name) against `specs`; `--help`/`-h` is always known.
  Arguments(std::string command, const std::vector<std::string>& args, const std::vector<OptionSpec>& specs);

  bool help() const { return help_; }
  bool flag(std::string_view name) const;
  std::optional<std::string> value(std::string_view name) const;
  /// The value of a required option; UsageError if it is absent.
  std::string required(std::string_view name) const;
  const std::vector<std::string>& positional() const { return positional_; }
  /// The single positional argument named `what`; UsageError if there are none or several.
  std::string single_positional(std::string_view what) const;
  /// UsageError if both options are given.
  void exclusive(std::string_view first, std::string_view second) const;

  /// Option values as numbers; OptionError if the text is not a number in range.
  std::optional<double> positive_number(std::string_view name) const;
  /// As positive_number, with 0 allowed (a weight or a phase that 0 turns off).
  std::optional<double> non_negative_number(std::string_view name) const;
  std::optional<long long> integer_in(std::string_view name, long long low, long long high) const;

 private:
  std::optional<double> number_at_least(std::string_view name, double low, bool low_allowed) const;

  std::string command_;
  bool help_ = false;
  std::vector<std::pair<std::string, std::optional<std::string>>> given_;
  std::vector<std::string> positional_;
};

}  // namespace gaitc
