#pragma once
// What gaitc shows people: printf-style formatting, warnings on stderr, and the progress of long loops
// (drawn only when stderr is a terminal, so pipes and logs get only the summary and the errors).

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "gait/common/progress.hpp"

namespace gaitc {

/// printf into a std::string.
std::string format(const char* pattern, ...) __attribute__((format(printf, 1, 2)));

/// `gaitc: warning: TEXT` on stderr, one per line.
void print_warnings(const std::vector<std::string>& warnings);

/// A progress callback that redraws `gaitc: TASK NN%` on stderr when it is a terminal, and does nothing
/// otherwise.
gait::ProgressFn terminal_progress();

}  // namespace gaitc
