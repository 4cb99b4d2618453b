/* Shared by the fuzz targets: a small valid table in flash bank 0, as the compiled-in one, and a port
 * receive hook that hands the fuzz input out a slice per tick. */
#ifndef GAIT_FUZZ_SUPPORT_H
#define GAIT_FUZZ_SUPPORT_H

#include <stddef.h>
#include <stdint.h>

#include "board_posix.h"
#include "gait/table.h"

#define FUZZ_JOINTS 18u
#define FUZZ_KEYS 3u
#define FUZZ_TICK_US 8000u
#define FUZZ_PERIOD_US 96000u
#define FUZZ_CENTRE_Q (512 * GT_POS_ONE)
#define FUZZ_SWING_Q (40 * GT_POS_ONE)

/* Writes a 3-key looping table over IDs 1..18 into bank 0 (static: one per target). */
static inline void fuzz_install_sample_table(void) {
  static uint8_t image[GT_HEADER_BYTES + FUZZ_KEYS * (GT_KEY_TIME_BYTES + GT_JOINT_SAMPLE_BYTES * FUZZ_JOINTS)];
  static int built;
  if (!built) {
    uint8_t ids[FUZZ_JOINTS];
    for (uint8_t j = 0; j < FUZZ_JOINTS; ++j) ids[j] = (uint8_t)(j + 1u);
    const gt_layout_t layout = {FUZZ_JOINTS, FUZZ_KEYS, FUZZ_TICK_US, GT_FLAG_LOOP, ids, "fuzz"};
    gt_image_init(image, sizeof image, &layout);
    int16_t pos[FUZZ_JOINTS], vel[FUZZ_JOINTS] = {0};
    for (uint16_t k = 0; k < FUZZ_KEYS; ++k) {
      for (uint8_t j = 0; j < FUZZ_JOINTS; ++j) pos[j] = (int16_t)(FUZZ_CENTRE_Q + (k == 1u ? FUZZ_SWING_Q : 0));
      gt_image_set_key(image, k, FUZZ_PERIOD_US / (FUZZ_KEYS - 1u) * k, pos, vel);
    }
    gt_image_seal(image);
    built = 1;
  }
  (void)board_posix_set_table(image, sizeof image);
}

/* The fuzz input as a byte stream for a port's receive hook; the target sets slice before each tick. */
typedef struct {
  const uint8_t *data;
  size_t size;
  size_t slice; /* bytes handed out per tick */
} fuzz_stream_t;

static inline size_t fuzz_stream_rx(void *ctx, uint8_t *out, size_t capacity) {
  fuzz_stream_t *s = ctx;
  size_t n = s->size < s->slice ? s->size : s->slice;
  if (n > capacity) n = capacity;
  for (size_t i = 0; i < n; ++i) out[i] = s->data[i];
  s->data += n;
  s->size -= n;
  s->slice -= n;
  return n;
}

/* A transmit hook that discards what the firmware sends. */
static inline void fuzz_drop(void *ctx, const uint8_t *bytes, size_t length) {
  (void)ctx;
  (void)bytes;
  (void)length;
}

#endif
