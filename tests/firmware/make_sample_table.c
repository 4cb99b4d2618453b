/* gait_sample_table: writes a small looping gait table for the firmware, built with the shared writer
 * (gt_image_init / gt_image_set_key / gt_image_seal), so the firmware can be built and tested before
 * gaitc exists and independently of it.
 *
 *   gait_sample_table OUT.gtbl [--tick-us N]
 *
 * The table moves the 18 Bioloid servos (IDs 1..18) through one second of a smooth cycle: each joint
 * follows a sine of its own amplitude and phase around the centre 512, sampled at 9 keys (the last
 * repeats the first, as GT_FLAG_LOOP requires) with the sine's exact derivative as the key velocity. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gait/table.h"

#define JOINTS 18u
#define KEYS 9u
#define PERIOD_US 1000000u
#define CENTRE_UNITS 512.0
#define MAX_AMPLITUDE_UNITS 120.0
#define DEFAULT_TICK_US 8000u
#define PI 3.14159265358979323846

int main(int argc, char **argv) {
  const char *out_path = NULL;
  unsigned long tick_us = DEFAULT_TICK_US;
  for (int i = 1; i < argc; ++i) {
    if (strcmp(argv[i], "--tick-us") == 0 && i + 1 < argc) {
      char *end = NULL;
      tick_us = strtoul(argv[++i], &end, 10);
      if (*end != '\0' || tick_us < GT_TICK_US_MIN || tick_us > GT_TICK_US_MAX) {
        fprintf(stderr, "gait_sample_table: --tick-us must be %u..%u\n", GT_TICK_US_MIN, GT_TICK_US_MAX);
        return 2;
      }
    } else if (out_path == NULL && argv[i][0] != '-') {
      out_path = argv[i];
    } else {
      fprintf(stderr, "usage: gait_sample_table OUT.gtbl [--tick-us N]\n");
      return 2;
    }
  }
  if (out_path == NULL) {
    fprintf(stderr, "usage: gait_sample_table OUT.gtbl [--tick-us N]\n");
    return 2;
  }

  uint8_t ids[JOINTS];
  for (unsigned j = 0; j < JOINTS; ++j) ids[j] = (uint8_t)(j + 1u);
  gt_layout_t layout = {JOINTS, KEYS, (uint16_t)tick_us, GT_FLAG_LOOP, ids, "sample"};
  static uint8_t image[GT_TABLE_BYTES_MAX];
  uint32_t bytes = gt_image_init(image, sizeof image, &layout);
  if (bytes == 0) {
    fprintf(stderr, "gait_sample_table: layout does not fit a table\n");
    return 1;
  }
  for (unsigned k = 0; k < KEYS; ++k) {
    int16_t pos[JOINTS], vel[JOINTS];
    uint32_t t_us = (uint32_t)((uint64_t)PERIOD_US * k / (KEYS - 1u));
    /* The last key is exactly one period on: same phase as the first, so the seam is exact. */
    double phase = 2.0 * PI * (double)(k % (KEYS - 1u)) / (double)(KEYS - 1u);
    for (unsigned j = 0; j < JOINTS; ++j) {
      double amplitude = MAX_AMPLITUDE_UNITS * (double)(j + 1u) / JOINTS;
      double offset = 2.0 * PI * (double)j / JOINTS;
      double units = CENTRE_UNITS + amplitude * sin(phase + offset);
      double units_per_s = amplitude * cos(phase + offset) * 2.0 * PI * 1e6 / PERIOD_US;
      pos[j] = (int16_t)lround(units * GT_POS_ONE);
      vel[j] = (int16_t)lround(units_per_s * (1 << GT_VEL_FRAC_BITS));
    }
    gt_image_set_key(image, (uint16_t)k, t_us, pos, vel);
  }
  gt_image_seal(image);

  gt_table_t check;
  gt_status_t status = gt_table_open(&check, image, bytes);
  if (status != GT_OK) {
    fprintf(stderr, "gait_sample_table: built a table the reader rejects: %s\n", gt_status_text(status));
    return 1;
  }
  /* Write to a temporary file and rename, so a failed run leaves no partial table behind. */
  char tmp_path[4096];
  if (snprintf(tmp_path, sizeof tmp_path, "%s.tmp", out_path) >= (int)sizeof tmp_path) {
    fprintf(stderr, "gait_sample_table: %s: path too long\n", out_path);
    return 1;
  }
  FILE *out = fopen(tmp_path, "wb");
  if (out == NULL) {
    fprintf(stderr, "gait_sample_table: %s: cannot create: %s\n", tmp_path, strerror(errno));
    return 1;
  }
  int failed = fwrite(image, 1, bytes, out) != bytes;
  failed |= fclose(out) != 0;
  if (failed || rename(tmp_path, out_path) != 0) {
    fprintf(stderr, "gait_sample_table: %s: cannot write: %s\n", out_path, strerror(errno));
    remove(tmp_path);
    return 1;
  }
  return 0;
}
