#include "gyro.h"

#include <string.h>

#include "board.h"
#include "gait/static_assert.h"

static const board_adc_t axis_channel[GYRO_AXES] = {BOARD_ADC_GYRO_X, BOARD_ADC_GYRO_Y};

/* Sum of squares of the most samples a calibration takes fits the 64-bit accumulator many times over;
 * the 32-bit sum must fit too. */
GAIT_STATIC_ASSERT((uint64_t)UINT16_MAX * BOARD_ADC_MAX <= UINT32_MAX, "the sample sum fits 32 bits");
GAIT_STATIC_ASSERT(GYRO_ABSENT_TICKS > BOARD_ADC_SAMPLE_TICKS, "a missing sample is only declared after one was due");

void gyro_calibration_start(gyro_t *gyro, uint16_t samples) {
  memset(gyro, 0, sizeof *gyro);
  gyro->samples_wanted = samples;
  gyro->status = samples == 0 ? GYRO_SKIPPED : GYRO_NOT_CALIBRATED;
}

/* floor(sqrt(v)) by the bitwise method: no division, no floating point. */
static uint32_t isqrt64(uint64_t v) {
  uint64_t root = 0, bit = (uint64_t)1 << 62;
  while (bit > v) bit >>= 2;
  while (bit != 0) {
    if (v >= root + bit) {
      v -= root + bit;
      root = (root >> 1) + bit;
    } else {
      root >>= 1;
    }
    bit >>= 2;
  }
  return (uint32_t)root;
}

static gyro_status_t finish(gyro_t *gyro) {
  const uint32_t n = gyro->samples;
  gyro_status_t status = GYRO_OK;
  for (uint32_t a = 0; a < GYRO_AXES; ++a) {
    /* n^2 * variance = n * sum(x^2) - sum(x)^2, exact in integers. */
    uint64_t n2_variance = (uint64_t)n * gyro->sum_squares[a] - (uint64_t)gyro->sum[a] * gyro->sum[a];
    uint32_t sd = isqrt64(n2_variance) / n; /* sqrt(n^2 var) / n, 32-bit divides only */
    uint32_t centre = (gyro->sum[a] + n / 2u) / n;
    gyro->sd[a] = (uint16_t)(sd > UINT16_MAX ? UINT16_MAX : sd);
    gyro->centre[a] = (uint16_t)centre;
    if (n2_variance > (uint64_t)GYRO_SD_MAX_RAW * GYRO_SD_MAX_RAW * n * n) status = GYRO_UNSTEADY;
    else if (status == GYRO_OK && (centre < GYRO_CENTRE_MIN_RAW || centre > GYRO_CENTRE_MAX_RAW))
      status = GYRO_IMPLAUSIBLE;
  }
  return status;
}

bool gyro_calibration_tick(gyro_t *gyro) {
  if (gyro->status != GYRO_NOT_CALIBRATED) return true;
  gyro->ticks++;
  gyro->ticks_since_sample++;
  /* The board converts each axis at least every BOARD_ADC_SAMPLE_TICKS; reading more often would count
   * one conversion twice. */
  if (gyro->ticks % BOARD_ADC_SAMPLE_TICKS != 0u) return false;
  uint16_t raw[GYRO_AXES];
  bool fresh = true;
  for (uint32_t a = 0; a < GYRO_AXES; ++a) fresh = board_adc_read(axis_channel[a], &raw[a]) && fresh;
  if (!fresh) {
    if (gyro->ticks_since_sample < GYRO_ABSENT_TICKS) return false;
    gyro->status = GYRO_ABSENT;
    return true;
  }
  gyro->ticks_since_sample = 0;
  for (uint32_t a = 0; a < GYRO_AXES; ++a) {
    gyro->sum[a] += raw[a];
    gyro->sum_squares[a] += (uint64_t)raw[a] * raw[a];
  }
  if (++gyro->samples < gyro->samples_wanted) return false;
  gyro->status = finish(gyro);
  return true;
}

const char *gyro_status_name(gyro_status_t status) {
  switch (status) {
    case GYRO_NOT_CALIBRATED: return "NOT_CALIBRATED";
    case GYRO_OK: return "OK";
    case GYRO_SKIPPED: return "SKIPPED";
    case GYRO_ABSENT: return "ABSENT";
    case GYRO_UNSTEADY: return "UNSTEADY";
    case GYRO_IMPLAUSIBLE: return "IMPLAUSIBLE";
  }
  return "?";
}
