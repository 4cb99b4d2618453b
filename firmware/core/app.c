#include "app.h"

#include <string.h>

#include "board.h"
#include "gait/static_assert.h"

GAIT_STATIC_ASSERT(BOARD_TICK_US_MIN == GT_TICK_US_MIN && BOARD_TICK_US_MAX == GT_TICK_US_MAX,
                   "every tick a valid table asks for is one the board can run");
GAIT_STATIC_ASSERT(APP_TICK_US_DEFAULT >= BOARD_TICK_US_MIN && APP_TICK_US_DEFAULT <= BOARD_TICK_US_MAX,
                   "the default tick is one the board can run");

/* Rows: current state; columns: event. Every cell is written out, so no transition is implicit. A WALK
 * request during CALIBRATE is not dispatched but kept until READY (app_tick). Short names for the table: */
#define BOOT APP_STATE_BOOT
#define CALIB APP_STATE_CALIBRATE
#define READY APP_STATE_READY
#define WALK APP_STATE_WALK
#define SAFE APP_STATE_SAFE
static const uint8_t transitions[APP_STATE_COUNT][APP_EVENT_COUNT] = {
    /*                      TABLE_OK  TABLE_BAD  WALK   STOP   TABLE_END  CALIBRATED */
    [APP_STATE_BOOT]      = {CALIB,   SAFE,      BOOT,  BOOT,  BOOT,      BOOT},
    [APP_STATE_CALIBRATE] = {CALIB,   SAFE,      CALIB, CALIB, CALIB,     READY},
    [APP_STATE_READY]     = {READY,   SAFE,      WALK,  READY, READY,     READY},
    [APP_STATE_WALK]      = {WALK,    SAFE,      WALK,  READY, READY,     WALK},
    [APP_STATE_SAFE]      = {SAFE,    SAFE,      SAFE,  SAFE,  SAFE,      SAFE},
};
#undef BOOT
#undef CALIB
#undef READY
#undef WALK
#undef SAFE
GAIT_STATIC_ASSERT(sizeof transitions / sizeof transitions[0] == APP_STATE_COUNT, "a row per state");
GAIT_STATIC_ASSERT(sizeof transitions[0] / sizeof transitions[0][0] == APP_EVENT_COUNT, "a column per event");

static const char *const state_names[APP_STATE_COUNT] = {
    [APP_STATE_BOOT] = "BOOT", [APP_STATE_CALIBRATE] = "CALIBRATE", [APP_STATE_READY] = "READY",
    [APP_STATE_WALK] = "WALK", [APP_STATE_SAFE] = "SAFE"};
GAIT_STATIC_ASSERT(sizeof state_names / sizeof state_names[0] == APP_STATE_COUNT, "a name per state");

/* Bytes moved from the bus per board_dxl_receive call; the loop drains until empty. */
#define DXL_RX_CHUNK 32u

app_state_t app_next_state(app_state_t state, app_event_t event) {
  if ((unsigned)state >= APP_STATE_COUNT || (unsigned)event >= APP_EVENT_COUNT) return APP_STATE_SAFE;
  return (app_state_t)transitions[state][event];
}

const char *app_state_name(app_state_t state) {
  return (unsigned)state < APP_STATE_COUNT ? state_names[state] : "?";
}

static void show_state(app_state_t state) {
  board_led_set(BOARD_LED_PLAY, state == APP_STATE_WALK);
  board_led_set(BOARD_LED_MANAGE, state == APP_STATE_SAFE);
}

static void dispatch(app_t *app, app_event_t event) {
  app_state_t next = app_next_state(app->state, event);
  if (event == APP_EVENT_WALK && next != APP_STATE_WALK) app->stats.walks_refused++;
  if (next == app->state) return;
  /* Entry actions. A walk always starts from the table's first key. */
  if (next == APP_STATE_WALK) player_rewind(&app->player);
  app->state = next;
  show_state(next);
}

void app_init(app_t *app, const app_config_t *config) {
  memset(app, 0, sizeof *app);
  app->config = *config;
  app->state = APP_STATE_BOOT;
  dxl_parser_reset(&app->dxl_parser);
  controller_init(&app->controller);

  size_t image_bytes = 0;
  const uint8_t *image = board_table_image(&image_bytes);
  app->table_status = player_open(&app->player, image, image_bytes);
  if (app->table_status != GT_OK) app->faults |= APP_FAULT_TABLE;
  app->tick_us = app->table_status == GT_OK ? player_tick_us(&app->player) : (uint16_t)APP_TICK_US_DEFAULT;

  /* A button held while powering up (or held by a fixture) must be released before it counts. */
  app->buttons = board_buttons();
  app->buttons_masked = app->buttons;
  app->walk_request = config->autostart;
  gyro_calibration_start(&app->gyro, config->gyro_samples);
  board_led_set(BOARD_LED_POWER, true);
  show_state(app->state);
}

void app_request_walk(app_t *app) { app->walk_request = true; }

void app_request_stop(app_t *app) { app->stop_request = true; }

static void poll_buttons(app_t *app) {
  uint8_t held = board_buttons();
  app->buttons_masked &= held;
  uint8_t pressed = (uint8_t)(held & ~app->buttons & ~app->buttons_masked);
  app->buttons = held;
  if (pressed & BOARD_BUTTON_START) {
    if (app->state == APP_STATE_WALK) app_request_stop(app);
    else app_request_walk(app);
  }
}

/* Keeps the receive side empty and counts what the servos say; status packets are not yet acted on. */
static void drain_bus(app_t *app) {
  uint8_t chunk[DXL_RX_CHUNK];
  size_t n;
  while ((n = board_dxl_receive(chunk, sizeof chunk)) > 0) {
    app->stats.dxl_rx_bytes += (uint32_t)n;
    for (size_t i = 0; i < n; ++i) {
      dxl_packet_t packet;
      dxl_parse_result_t result = dxl_parser_feed(&app->dxl_parser, chunk[i], &packet);
      if (result == DXL_PARSE_PACKET) app->stats.dxl_rx_packets++;
      else if (result != DXL_PARSE_PENDING) app->stats.dxl_rx_bad++;
    }
  }
}

static void walk(app_t *app, uint32_t ticks_elapsed, bool just_started) {
  /* Ticks the loop missed still happened: skip the gait forward so it stays on time. */
  if (!just_started && ticks_elapsed > 1u) player_advance(&app->player, (ticks_elapsed - 1u) * app->tick_us);
  if (board_dxl_tx_busy()) {
    app->stats.tx_busy++;
  } else {
    size_t length = player_frame(&app->player);
    if (length > 0 && board_dxl_send(app->player.packet, length)) app->stats.frames++;
  }
  bool ended = player_at_end(&app->player);
  player_advance(&app->player, app->tick_us);
  if (ended) dispatch(app, APP_EVENT_TABLE_END);
}

void app_tick(app_t *app, uint32_t ticks_elapsed) {
  const uint32_t started = board_cycles();
  app->stats.ticks += ticks_elapsed;
  if (ticks_elapsed > 1u) app->stats.missed_ticks += ticks_elapsed - 1u;
  app->board_status = board_status();

  poll_buttons(app);
  drain_bus(app);
  controller_poll(&app->controller, app);

  if (app->state == APP_STATE_BOOT) dispatch(app, app->table_status == GT_OK ? APP_EVENT_TABLE_OK : APP_EVENT_TABLE_BAD);
  if (app->state == APP_STATE_CALIBRATE && gyro_calibration_tick(&app->gyro)) {
    if (app->gyro.status != GYRO_OK && app->gyro.status != GYRO_SKIPPED) app->faults |= APP_FAULT_NO_BALANCE;
    dispatch(app, APP_EVENT_CALIBRATED);
  }
  app_state_t before = app->state;
  if (app->stop_request) {
    dispatch(app, APP_EVENT_STOP);
    app->walk_request = false; /* a stop cancels a walk still waiting for calibration */
  } else if (app->walk_request && app->state != APP_STATE_CALIBRATE) {
    dispatch(app, APP_EVENT_WALK);
    app->walk_request = false;
  }
  app->stop_request = false;

  if (app->state == APP_STATE_WALK) walk(app, ticks_elapsed, before != APP_STATE_WALK);

  /* Measured here, so it covers the core's work (interpolation, packet) but not the interrupts that
   * send the bytes. Wrap-safe by subtraction. */
  uint32_t cost = board_cycles() - started;
  app->stats.tick_cycles_last = cost;
  if (cost > app->stats.tick_cycles_max) app->stats.tick_cycles_max = cost;
}
