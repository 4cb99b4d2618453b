#include "gait/capture/ik_result.hpp"

namespace gait::capture {

motion::Motion MarkerIkResult::to_motion() const {
  motion::Motion m;
  m.source = source;
  m.time_s = time_s;
  m.period_s = period_s;
  m.column_names = joint_names;
  m.column_units.assign(joint_names.size(), motion::CoordinateUnit::kRadian);
  m.columns.assign(joint_names.size(), std::vector<double>(time_s.size()));
  for (std::size_t k = 0; k < time_s.size(); ++k)
    for (std::size_t j = 0; j < joint_names.size(); ++j) m.columns[j][k] = q_rad[k][j];
  return m;
}

}  // namespace gait::capture
