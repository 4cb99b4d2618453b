/* GS-12 gyro calibration: the centre (rest output) of each axis as the mean of samples taken while the
 * robot stands still at boot, as the DARwIn-OP motion manager and the ROBOTIS Premium task code do.
 * Two sensor generations rest at different outputs (about 250 and 300 in 10-bit units), so the centre is
 * measured, never assumed. If the ADC gives no samples, if either axis moves too much, or if a centre is
 * implausible for a GS-12, calibration ends without a centre: the robot then walks without balance and
 * the status says why. Integer arithmetic only. */
#ifndef GAIT_FIRMWARE_GYRO_H
#define GAIT_FIRMWARE_GYRO_H

#include <stdbool.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define GYRO_AXES 2u
#define GYRO_SAMPLES_DEFAULT 100u /* the DARwIn-OP's GYRO_WINDOW_SIZE */
/* Calibration gives up on the ADC after this many ticks without a sample (a conversion is due every
 * BOARD_ADC_SAMPLE_TICKS). */
#define GYRO_ABSENT_TICKS 16u
/* Largest standard deviation at rest, 12-bit ADC units: DARwIn-OP's MARGIN_OF_SD of 2 (10-bit) x 4. */
#define GYRO_SD_MAX_RAW 8u
/* Plausible rest output, 12-bit ADC units. ROBOTIS's CM-530 task accepts 230..270 after its >> 2 (old
 * sensor, ~250); the new sensor rests near 300. 200..350 in 10-bit units covers both with margin; the
 * CM-530's divider ratio behind the mux is not confirmed (reference notes §6). */
#define GYRO_CENTRE_MIN_RAW 800u
#define GYRO_CENTRE_MAX_RAW 1400u

/* The values are part of the control table (CT_GYRO_STATUS). */
typedef enum {
  GYRO_NOT_CALIBRATED = 0, /* calibration not started or still running */
  GYRO_OK = 1,             /* centres measured: balance may use the gyro */
  GYRO_SKIPPED = 2,        /* the configuration asked for no calibration (a board without a gyro) */
  GYRO_ABSENT = 3,         /* no ADC samples arrived */
  GYRO_UNSTEADY = 4,       /* an axis moved more than GYRO_SD_MAX_RAW: robot not at rest, or noise */
  GYRO_IMPLAUSIBLE = 5,    /* a centre outside GYRO_CENTRE_MIN_RAW..MAX: unplugged, or not a GS-12 */
} gyro_status_t;

typedef struct {
  gyro_status_t status;
  uint16_t samples_wanted;
  uint16_t samples;
  uint32_t ticks;
  uint32_t ticks_since_sample;
  uint32_t sum[GYRO_AXES];
  uint64_t sum_squares[GYRO_AXES];
  uint16_t centre[GYRO_AXES]; /* 12-bit ADC units; valid when status is GYRO_OK */
  uint16_t sd[GYRO_AXES];     /* standard deviation seen, 12-bit ADC units (rounded down) */
} gyro_t;

/* Starts a calibration of `samples` samples per axis; 0 skips it (status GYRO_SKIPPED at once). */
void gyro_calibration_start(gyro_t *gyro, uint16_t samples);
/* One control tick of calibration: takes a sample when one is due. Returns true once it has ended,
 * with the outcome in gyro->status. */
bool gyro_calibration_tick(gyro_t *gyro);
/* Short upper-case name of a status, for logs. */
const char *gyro_status_name(gyro_status_t status);

#ifdef __cplusplus
}
#endif
#endif
