#include "gait/physics/gyro.hpp"

#include <algorithm>
#include <cmath>

extern "C" {
#include "board.h"
}

namespace gait::physics {

std::uint16_t Gs12::adc_sample(double rate_deg_s, double standard_normal) const {
  const double rate = std::clamp(rate_deg_s, -range_deg_s, range_deg_s);
  const double counts = rest_counts + counts_per_deg_s * rate + noise_counts * standard_normal;
  return static_cast<std::uint16_t>(std::clamp(std::lround(counts * adc_per_count), 0L, long{BOARD_ADC_MAX}));
}

}  // namespace gait::physics
