#include "player.h"

#include <string.h>

#include "gait/static_assert.h"

GAIT_STATIC_ASSERT(PLAYER_PACKET_BYTES_MAX <= DXL_PACKET_BYTES_MAX, "a frame for the widest table is one packet");
GAIT_STATIC_ASSERT(AX_GOAL_POSITION + PLAYER_GOAL_BYTES == AX_MOVING_SPEED, "Goal Position is 2 bytes");
GAIT_STATIC_ASSERT(PLAYER_GOAL_BYTES == 2u, "player_encode patches a low and a high byte per joint");
/* The longest table (a full bank of one-joint keys, 1 s apart) lasts about 2048 s; twice that still
 * fits 32 bits, so play time + a reduced advance never wraps and needs no 64-bit arithmetic. */
GAIT_STATIC_ASSERT(2u * (uint64_t)(GT_TABLE_BYTES_MAX / GT_KEY_BYTES(1)) * GT_SEGMENT_US_MAX <= UINT32_MAX,
                   "play time arithmetic fits 32 bits");

/* Offset of joint j's goal bytes in the SYNC_WRITE: after the header, start address and data length,
 * each joint takes its ID and then its goal. */
#define PLAYER_GOAL_OFFSET(j) (DXL_PREFIX_BYTES + PLAYER_SYNC_HEADER_BYTES + (size_t)(j) * (1u + PLAYER_GOAL_BYTES) + 1u)

gt_status_t player_open(player_t *player, const uint8_t *image, size_t image_bytes) {
  memset(player, 0, sizeof *player);
  gt_status_t status = image == NULL ? GT_ERR_TRUNCATED : gt_table_open(&player->table, image, image_bytes);
  if (status == GT_OK) {
    const gt_table_t *table = &player->table;
    uint8_t zero_goals[GT_MAX_JOINTS * PLAYER_GOAL_BYTES] = {0};
    player->packet_bytes = dxl_encode_sync_write(player->packet, PLAYER_PACKET_BYTES_MAX, AX_GOAL_POSITION,
                                                 PLAYER_GOAL_BYTES, table->dxl_id, zero_goals, table->joint_count);
    /* The codec's checksum is ~sum, so the constant part's sum is its complement. */
    player->template_sum = (uint8_t)~player->packet[player->packet_bytes - 1u];
  }
  player_rewind(player);
  return status;
}

bool player_has_table(const player_t *player) { return player->table.image != NULL; }

void player_rewind(player_t *player) {
  player->play_us = 0;
  gt_interp_init(&player->interp);
}

void player_sample(player_t *player) {
  if (!player_has_table(player)) return;
  gt_interp_sample(&player->interp, &player->table, player->play_us, player->pos_q);
  gt_interp_prepare(&player->interp, &player->table, PLAYER_PREPARE_JOINTS);
}

size_t player_encode(player_t *player) {
  if (!player_has_table(player)) return 0;
  /* Locals and a running pointer: the byte stores could alias any field, so reading the count or the
   * checksum through player inside the loop would reload them for every joint. */
  const uint8_t joints = player->table.joint_count;
  const int32_t *pos_q = player->pos_q;
  uint16_t *goals = player->goal;
  uint8_t *at = &player->packet[PLAYER_GOAL_OFFSET(0)];
  uint32_t sum = player->template_sum; /* only the low byte counts, as in the codec */
  for (uint8_t j = 0; j < joints; ++j, at += 1u + PLAYER_GOAL_BYTES) {
    /* Held in 32 bits: the stores keep the bytes they need, so no narrowing is spent on them. */
    const uint32_t goal = gt_goal_position(pos_q[j]);
    goals[j] = (uint16_t)goal;
    at[0] = (uint8_t)goal;        /* low byte first, as dxl_lo/dxl_hi */
    at[1] = (uint8_t)(goal >> 8u);
    /* goal + (goal >> 8) is lo + 256 hi + hi, which is lo + hi in the low byte the checksum keeps. */
    sum += goal + (goal >> 8u);
  }
  player->packet[player->packet_bytes - 1u] = (uint8_t)~sum;
  return player->packet_bytes;
}

size_t player_frame(player_t *player) {
  player_sample(player);
  return player_encode(player);
}

void player_advance(player_t *player, uint32_t us) {
  uint32_t duration = player->table.duration_us;
  if (!player_has_table(player)) return;
  if (player->table.flags & GT_FLAG_LOOP) {
    /* Both terms are below the duration, so the sum cannot wrap; one UDIV per tick on the Cortex-M3. */
    if (us >= duration) us %= duration;
    player->play_us = (player->play_us + us) % duration;
  } else {
    uint32_t left = duration - player->play_us;
    player->play_us = us < left ? player->play_us + us : duration;
  }
}

bool player_at_end(const player_t *player) {
  return player_has_table(player) && !(player->table.flags & GT_FLAG_LOOP) &&
         player->play_us >= player->table.duration_us;
}

uint32_t player_time_us(const player_t *player) { return player->play_us; }

uint16_t player_tick_us(const player_t *player) { return player->table.tick_us; }
