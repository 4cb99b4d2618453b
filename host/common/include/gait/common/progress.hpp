#pragma once
/// \file
/// Progress of long loops. The stage libraries report through this callback and never draw anything;
/// the command line decides whether and how to show it (esptool's progress_fn split).

#include <cstddef>
#include <functional>
#include <string_view>

namespace gait {

/// Called with `done` of `total` steps of `task` (a few words, e.g. "stride search"); `done == total`
/// marks the end of the task. An empty function reports nothing.
using ProgressFn = std::function<void(std::string_view task, std::size_t done, std::size_t total)>;

/// Calls `progress` if it is set.
inline void report(const ProgressFn& progress, std::string_view task, std::size_t done, std::size_t total) {
  if (progress) progress(task, done, total);
}

}  // namespace gait
