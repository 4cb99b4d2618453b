#include "gait/common/error.hpp"

#include <algorithm>
#include <utility>

namespace gait {

std::string one_line(std::string text) {
  std::replace_if(text.begin(), text.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
  return text;
}

InputError::InputError(std::string file, std::string problem)
    : std::runtime_error(one_line(file + ": " + problem)),
      file_(std::move(file)),
      problem_(one_line(std::move(problem))) {}

InputError InputError::at_line(std::string file, std::size_t line, const std::string& problem) {
  return InputError(std::move(file), "line " + std::to_string(line) + ": " + problem);
}

}  // namespace gait
