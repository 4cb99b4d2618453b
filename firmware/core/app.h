/* The application: a state machine over the table player, driven one control tick at a time.
 *
 *   BOOT --table ok--> CALIBRATE --calibrated--> READY --walk--> WALK --stop / table end--> READY
 *     `--table bad--> SAFE (holds: no table to play; later issues add fallbacks that lead here too)
 *
 * CALIBRATE measures the gyro centre while the robot stands still (gyro.h); a walk requested meanwhile
 * waits for it. A calibration without a usable centre is flagged and the robot walks without balance.
 *
 * Walk and stop come from the START button (a button already held at boot is not a press), from the
 * controller protocol on the PC link (controller.h), or from autostart. app_tick() is the whole per-tick job; tests call it
 * directly, the firmware calls it from fw_run(). It calls the board only through board.h. */
#ifndef GAIT_FIRMWARE_APP_H
#define GAIT_FIRMWARE_APP_H

#include <stdbool.h>
#include <stdint.h>

#include "controller.h"
#include "gait/dxl.h"
#include "gyro.h"
#include "gait/table.h"
#include "player.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The values are part of the control table (CT_STATE), so they are spelled out. */
typedef enum {
  APP_STATE_BOOT = 0,      /* table opened by app_init; the first tick decides CALIBRATE or SAFE */
  APP_STATE_CALIBRATE = 1, /* measuring the gyro centre at rest */
  APP_STATE_READY = 2,     /* a valid table, not walking */
  APP_STATE_WALK = 3,      /* playing the table, one SYNC_WRITE per tick */
  APP_STATE_SAFE = 4,      /* refusing to move; faults says why */
  APP_STATE_COUNT = 5,
} app_state_t;

typedef enum {
  APP_EVENT_TABLE_OK,  /* the table in flash opened */
  APP_EVENT_TABLE_BAD, /* it did not (table_status says why) */
  APP_EVENT_WALK,      /* a request to start walking */
  APP_EVENT_STOP,      /* a request to stop */
  APP_EVENT_TABLE_END, /* a non-looping table played its last key */
  APP_EVENT_CALIBRATED, /* gyro calibration ended, with or without a centre */
  APP_EVENT_COUNT,
} app_event_t;

/* Fault causes, kept as bits so that several can be on record at once. */
enum app_fault_bit {
  APP_FAULT_TABLE = 1u << 0,     /* the table in flash failed gt_table_open: the player never walks */
  APP_FAULT_NO_BALANCE = 1u << 1, /* gyro calibration found no usable centre (gyro.status says why) */
};

/* Used when no valid table supplies its own tick: 125 Hz, the DARwIn-OP motion manager's rate. */
#define APP_TICK_US_DEFAULT 8000u

typedef struct {
  bool autostart;       /* request WALK right after boot, without waiting for START */
  uint16_t gyro_samples; /* gyro calibration samples per axis (GYRO_SAMPLES_DEFAULT); 0 skips it */
} app_config_t;

typedef struct {
  uint32_t ticks;         /* control ticks since boot, missed ones included */
  uint32_t missed_ticks;  /* ticks that passed while the previous tick was still running */
  uint32_t frames;        /* SYNC_WRITE frames handed to the bus */
  uint32_t tx_busy;       /* frames dropped because the bus was still sending the previous one */
  uint32_t walks_refused; /* walk requests turned down */
  uint32_t dxl_rx_bytes;  /* bytes that came back on the bus */
  uint32_t dxl_rx_packets;
  uint32_t dxl_rx_bad; /* packets with a bad checksum or length */
  uint32_t tick_cycles_last; /* cost of the last app_tick in board_cycles() units */
  uint32_t tick_cycles_max;  /* the most expensive one since boot */
} app_stats_t;

typedef struct app {
  app_state_t state;
  uint32_t faults;       /* APP_FAULT_* */
  uint32_t board_status; /* BOARD_STATUS_* as last read */
  gt_status_t table_status;
  uint16_t tick_us; /* control tick period the board must run */
  uint8_t buttons;  /* buttons held at the last tick */
  uint8_t buttons_masked; /* held since boot and not yet released: not presses */
  bool walk_request;
  bool stop_request;
  app_config_t config;
  app_stats_t stats;
  player_t player;
  gyro_t gyro;
  dxl_parser_t dxl_parser; /* replies on the Dynamixel bus */
  controller_t controller; /* the PC link */
} app_t;

/* Enters BOOT: opens the board's table (a full CRC check, so before the tick starts) and samples the
 * buttons held at boot. Needs board_init. Afterwards app->tick_us is the period for board_tick_start. */
void app_init(app_t *app, const app_config_t *config);
/* Runs one control tick; ticks_elapsed is board_tick_wait()'s count (1, or more after an overrun),
 * which keeps the gait on time. Sends at most one packet and returns without waiting for the bus. */
void app_tick(app_t *app, uint32_t ticks_elapsed);
/* Requests walking or stopping; acted on at the next tick. */
void app_request_walk(app_t *app);
void app_request_stop(app_t *app);
/* The state an event leads to from a state: the transition table, exposed for tests. */
app_state_t app_next_state(app_state_t state, app_event_t event);
/* Short upper-case name of a state, for logs. */
const char *app_state_name(app_state_t state);

#ifdef __cplusplus
}
#endif
#endif
