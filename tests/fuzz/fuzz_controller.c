/* libFuzzer target: the controller protocol as the PC link delivers it. The input describes a byte
 * stream arriving on USART3: its first byte sets how many bytes arrive per tick, then come records, each
 * either raw bytes (noise, broken frames) or a request the harness frames with a correct checksum (so
 * the fuzzer reaches the request handling, not just the checksum test). The firmware core (parser,
 * request handling, control-table writes, table upload into the POSIX board's flash, commands) runs on
 * it tick by tick. Protects against any request sequence crashing, overrunning a buffer or hitting
 * undefined behaviour, and checks two invariants after every tick: the state is a known one, and the
 * active bank, if any, still holds a table that opens. */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include "app.h"
#include "bioloid.h"
#include "control_table.h"
#include "board_posix.h"
#include "fuzz_support.h"


#define SLICE_UNIT 4u  /* the first byte times this many bytes arrive per tick (0: one byte) */
#define TICKS_AFTER 4u /* ticks run after the input is used up, so the last request is handled */

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* Record kinds, from a record's first byte. */
#define RECORD_RAW 0x80u          /* bit 7: the next (byte & 0x3F) input bytes go out as they are */
#define RECORD_TO_BROADCAST 0x01u /* else bit 0: to ID 254, bit 1: to another ID, neither: to ID 200 */
#define RECORD_TO_OTHER 0x02u
#define RECORD_LENGTH_MASK 0x3Fu
#define STREAM_BYTES_MAX 65536u

/* Builds the byte stream the PC sends from the records. */
static size_t build_stream(const uint8_t *in, size_t size, uint8_t *out, size_t capacity) {
  size_t used = 0, at = 0;
  while (at < size) {
    const uint8_t kind = in[at++];
    size_t n = kind & RECORD_LENGTH_MASK;
    if (kind & RECORD_RAW) {
      if (n > size - at) n = size - at;
      if (n > capacity - used) return used;
      for (size_t i = 0; i < n; ++i) out[used++] = in[at + i];
      at += n;
      continue;
    }
    if (size - at < 1u) break;
    const uint8_t id = (kind & RECORD_TO_BROADCAST) ? DXL_BROADCAST_ID : (kind & RECORD_TO_OTHER) ? in[at] : CT_CONTROLLER_ID;
    const uint8_t instruction = in[at++];
    if (n > size - at) n = size - at;
    size_t length = dxl_encode(out + used, capacity - used, id, instruction, in + at, n);
    if (length == 0) return used;
    used += length;
    at += n;
  }
  return used;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  static app_t app;
  static uint8_t bytes[STREAM_BYTES_MAX];
  if (size == 0) return 0;
  const size_t per_tick = data[0] == 0 ? 1u : (size_t)data[0] * SLICE_UNIT;
  fuzz_stream_t stream = {bytes, build_stream(data + 1, size - 1, bytes, sizeof bytes), 0};
  board_posix_reset();
  fuzz_install_sample_table();
  board_posix_set_dxl_hooks(fuzz_drop, NULL, NULL);
  board_posix_set_pc_hooks(fuzz_drop, fuzz_stream_rx, &stream);
  board_init();
  const app_config_t config = {.autostart = false, .gyro_samples = 0, .servo_poll = false, .robot = bioloid_robot};
  app_init(&app, &config);
  (void)board_tick_start(app.tick_us);
  for (size_t after = 0; after < TICKS_AFTER;) {
    stream.slice = per_tick;
    if (stream.size == 0) ++after;
    app_tick(&app, board_tick_wait());
    if ((unsigned)app.state >= APP_STATE_COUNT) abort();
    size_t image_bytes;
    const uint8_t *image = bank_active_image(&app.bank, &image_bytes);
    gt_table_t table;
    if (image != NULL && gt_table_open(&table, image, image_bytes) != GT_OK) abort(); /* a valid table was lost */
  }
  return 0;
}
