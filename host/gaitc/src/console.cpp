#include "console.hpp"

#include <unistd.h>

#include <cstdarg>
#include <cstdio>
#include <memory>

namespace gaitc {
namespace {

constexpr int kPercent = 100;

}  // namespace

std::string format(const char* pattern, ...) {
  va_list args;
  va_start(args, pattern);
  va_list measure;
  va_copy(measure, args);
  const int length = std::vsnprintf(nullptr, 0, pattern, measure);
  va_end(measure);
  std::string text(static_cast<std::size_t>(length > 0 ? length : 0), '\0');
  std::vsnprintf(text.data(), text.size() + 1, pattern, args);
  va_end(args);
  return text;
}

void print_warnings(const std::vector<std::string>& warnings) {
  for (const std::string& warning : warnings) std::fprintf(stderr, "gaitc: warning: %s\n", warning.c_str());
}

gait::ProgressFn terminal_progress() {
  if (!::isatty(STDERR_FILENO)) return {};
  // The last percentage drawn, shared by the copies of the callback.
  auto last_percent = std::make_shared<int>(-1);
  return [last_percent](std::string_view task, std::size_t done, std::size_t total) {
    const int percent = total == 0 ? kPercent : static_cast<int>(done * kPercent / total);
    if (percent == *last_percent) return;
    *last_percent = percent;
    std::fprintf(stderr, "\rgaitc: %.*s %3d%%", static_cast<int>(task.size()), task.data(), percent);
    if (done >= total) {
      // Erase the line: the summary follows, and a finished bar says nothing.
      std::fprintf(stderr, "\r\033[K");
      *last_percent = -1;
    }
    std::fflush(stderr);
  };
}

}  // namespace gaitc
