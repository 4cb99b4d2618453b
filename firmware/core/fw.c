#include "fw.h"

#include "board.h"

void fw_run(app_t *app, const app_config_t *config) {
  board_init();
  app_init(app, config);
  /* app_init picked a period inside the board's range (a table's own, or the default). */
  (void)board_tick_start(app->tick_us);
  uint32_t elapsed;
  while ((elapsed = board_tick_wait()) != 0u) {
    app_tick(app, elapsed);
    /* Kicked only after a complete tick, so a hung tick resets the board. */
    board_watchdog_kick();
  }
}
