#include "gait/motion/motion.hpp"

#include <algorithm>

#include "gait/common/error.hpp"
#include "gait/common/text.hpp"

namespace gait::motion {

double Motion::mean_rate_hz() const {
  return frame_count() < 2 ? 0.0 : static_cast<double>(frame_count() - 1) / duration_s();
}

std::optional<std::size_t> Motion::find_column(std::string_view name) const {
  const auto found = std::find(column_names.begin(), column_names.end(), name);
  if (found == column_names.end()) return std::nullopt;
  return static_cast<std::size_t>(found - column_names.begin());
}

const std::vector<double>& Motion::column(std::string_view name, std::string_view needed_for) const {
  const std::optional<std::size_t> index = find_column(name);
  if (!index) throw InputError(source, "no column " + quoted(name) + " (" + std::string(needed_for) + ")");
  return columns[*index];
}

}  // namespace gait::motion
