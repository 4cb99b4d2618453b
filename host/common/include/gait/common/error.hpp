#pragma once
/// \file
/// The error type for bad input. Every stage throws InputError when a file is missing, malformed or
/// inconsistent with another input; only the command line catches it, and prints it as one line,
/// `gaitc: error: FILE: PROBLEM`. A stage's setting whose value cannot work is that stage's own error
/// (e.g. gait::table::SettingError), which names the setting, not a command-line option: only the
/// command line knows its options. Programming errors are asserts or std::logic_error, never these.

#include <cstddef>
#include <stdexcept>
#include <string>

namespace gait {

/// Bad input, caused by the content of a file (or by a combination of files), not by a bug.
class InputError : public std::runtime_error {
 public:
  /// \param[in] file the file the problem is in, as the user named it ("builtin" for the embedded walk).
  /// \param[in] problem what is wrong, one sentence without the file name; line breaks become spaces.
  InputError(std::string file, std::string problem);

  /// The same error located at a 1-based line of the file: `FILE: line N: PROBLEM`.
  static InputError at_line(std::string file, std::size_t line, const std::string& problem);

  const std::string& file() const noexcept { return file_; }
  const std::string& problem() const noexcept { return problem_; }

 private:
  std::string file_;
  std::string problem_;
};

/// `text` with its line breaks turned into spaces: an error is printed as one line, and some texts come
/// from libraries (urdfdom, strerror) that may contain line breaks.
std::string one_line(std::string text);

}  // namespace gait
