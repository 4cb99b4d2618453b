/* libFuzzer target: the table loader. The input is a table image as it could sit in a flash bank or
 * arrive through an upload. gt_table_open must never read past the image; if it accepts the image,
 * every key must be readable and sampling anywhere in (and past) the table must give positions inside
 * the servo range. The same bytes are then put in both flash banks of the POSIX board, with and without
 * a bank header, and bank selection must either choose a bank whose table opens, or none. */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "bank.h"
#include "board_posix.h"
#include "gait/table.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define SAMPLES 8u

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  /* A copy of exactly `size` bytes on the heap, so AddressSanitizer sees any read past the end. */
  uint8_t *image = malloc(size > 0 ? size : 1u);
  if (image == NULL) return 0;
  if (size > 0) memcpy(image, data, size);
  gt_table_t table;
  if (gt_table_open(&table, image, size) == GT_OK) {
    for (uint16_t k = 0; k < table.key_count; ++k)
      for (uint8_t j = 0; j < table.joint_count; ++j) (void)gt_key_velocity_q(&table, k, j);
    gt_interp_t interp;
    gt_interp_init(&interp);
    int32_t pos_q[GT_MAX_JOINTS];
    for (uint32_t i = 0; i <= SAMPLES; ++i) {
      gt_interp_sample(&interp, &table, table.duration_us / SAMPLES * i + i, pos_q);
      for (uint8_t j = 0; j < table.joint_count; ++j) {
        uint16_t goal = gt_goal_position(pos_q[j]);
        if (goal > GT_SERVO_POSITION_MAX) abort();
      }
    }
  }
  /* The bank rules on the same bytes: bank 0 as a compiled-in table, bank 1 with the bytes also
   * spilling into its header page. */
  board_posix_reset();
  for (uint8_t b = 0; b < BOARD_BANK_COUNT; ++b) {
    size_t n = size < BOARD_BANK_BYTES ? size : BOARD_BANK_BYTES;
    uint8_t *bank_bytes = board_posix_flash_bank(b);
    memcpy(bank_bytes + (b == 0 ? 0u : BOARD_BANK_BYTES - n), image, n);
  }
  bank_t bank;
  bank_select(&bank);
  if (bank.active != BANK_NONE) {
    size_t bytes;
    const uint8_t *active = bank_active_image(&bank, &bytes);
    if (gt_table_open(&table, active, bytes) != GT_OK) abort();
  }
  free(image);
  return 0;
}
