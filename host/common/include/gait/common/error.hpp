#pragma once
/// \file
/// The error types for bad input. Every stage throws InputError when a file is missing, malformed or
/// inconsistent with another input, and OptionError when a command-line value cannot work; only the
/// command line catches them, and prints each as one line, `gaitc: error: FILE: PROBLEM` or
/// `gaitc: error: --OPTION: PROBLEM`. Programming errors are asserts or std::logic_error, never these.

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

/// A command-line option whose value is malformed or cannot work with the inputs.
class OptionError : public std::runtime_error {
 public:
  /// \param[in] option the option as typed, e.g. "--keys".
  /// \param[in] problem what is wrong with its value.
  OptionError(const std::string& option, const std::string& problem);
};

}  // namespace gait
