/* The firmware's main loop, the same on every board: bring the board up, start the control tick at the
 * table's period, then run one app tick per board tick and kick the watchdog. */
#ifndef GAIT_FIRMWARE_FW_H
#define GAIT_FIRMWARE_FW_H

#include "app.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Runs the firmware in app until the board ends the run (board_tick_wait() returns 0): on the CM-530
 * that never happens; the POSIX board ends it after its tick limit or on a signal. */
void fw_run(app_t *app, const app_config_t *config);

#ifdef __cplusplus
}
#endif
#endif
