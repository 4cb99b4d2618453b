#pragma once
/// \file
/// The ROBOTIS GS-12 gyro on the CM-530, as the firmware's ADC sees it (reference notes §6, from the
/// e-manual's GS-12 page): two analog axes, 3.33 mV per deg/s, ±300 deg/s, read by the controller as a
/// 10-bit value against 5 V — the old sensor rests near 250 and gives 455 at +300 deg/s, so 0.683 counts
/// per deg/s. The CM-530's 12-bit ADC reads about four times the 10-bit value (ROBOTIS scales it back with
/// >> 2; the divider behind the 74HC4052 is UNCONFIRMED).
/// Assumptions, since no source gives them: the sensor is mounted on the torso with its X axis measuring
/// the rate about the torso's x (forward) axis and its Y axis the rate about the torso's y (left) axis,
/// each output rising with a positive (right-handed) rate; X is on port 3 and Y on port 4, as the Premium
/// manual wires them (BOARD_ADC_GYRO_X / _Y); the noise is white, 1 count (10-bit) standard deviation,
/// as the DARwIn-OP's calibration accepts up to 2.

#include <cstdint>

namespace gait::physics {

struct Gs12 {
  double rest_counts = 250.0;            ///< 10-bit output at rest (old sensor; the new one rests near 300)
  double counts_per_deg_s = 205.0 / 300.0;  ///< (455 - 250) / 300
  double range_deg_s = 300.0;            ///< the output saturates beyond this
  double noise_counts = 1.0;             ///< standard deviation of the white noise, 10-bit counts
  double adc_per_count = 4.0;            ///< 12-bit ADC units per 10-bit count

  /// The 12-bit ADC sample of one axis at an angular rate, with a noise sample (a standard normal value).
  std::uint16_t adc_sample(double rate_deg_s, double standard_normal) const;
};

}  // namespace gait::physics
