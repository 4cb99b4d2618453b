/* libFuzzer target: what comes back on the Dynamixel bus. The input is the receive stream, cut into
 * per-tick slices by its first byte; the core parses it with the shared status-packet parser and the
 * monitor judges every packet (error bits, positions, voltages), while polls go out one per tick. The
 * robot walks the sample table, so the fallback can be reached from any state. Protects the status
 * parser and the monitor against any byte sequence, and checks that whatever the servos say, the app
 * stays in a known state and a fault, once raised, is in the log. */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include "app.h"
#include "bioloid.h"
#include "board_posix.h"
#include "fuzz_support.h"


#define TICKS_AFTER 4u

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  static app_t app;
  if (size == 0) return 0;
  const size_t per_tick = (size_t)data[0] + 1u;
  fuzz_stream_t stream = {data + 1, size - 1, 0};
  board_posix_reset();
  fuzz_install_sample_table();
  board_posix_set_dxl_hooks(fuzz_drop, fuzz_stream_rx, &stream);
  board_init();
  const app_config_t config = {.autostart = true, .gyro_samples = 0, .servo_poll = true, .robot = bioloid_robot};
  app_init(&app, &config);
  (void)board_tick_start(app.tick_us);
  for (size_t after = 0; after < TICKS_AFTER;) {
    stream.slice = per_tick;
    if (stream.size == 0) ++after;
    app_tick(&app, board_tick_wait());
    if ((unsigned)app.state >= APP_STATE_COUNT) abort();
    if (app.stats.fallbacks > 0 && app.fault_log.causes == 0) abort(); /* a fallback without a cause */
  }
  return 0;
}
