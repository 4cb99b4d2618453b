/* Table player: plays a gait table and turns the positions at each tick into one SYNC_WRITE of Goal
 * Position for every joint of the table, addressed to the Dynamixel IDs in the table header.
 *
 * Pure computation on a table image: it never calls the board, so the app and the tests share it. The
 * positions come from the shared integer interpolator (gt_interp_sample), so the robot plays exactly
 * what the host checked. Nothing here allocates; a frame costs one interpolation and one packet build. */
#ifndef GAIT_FIRMWARE_PLAYER_H
#define GAIT_FIRMWARE_PLAYER_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "gait/dxl.h"
#include "gait/table.h"

#ifdef __cplusplus
extern "C" {
#endif

#define PLAYER_GOAL_BYTES 2u /* Goal Position is one 16-bit register pair (AX_GOAL_POSITION) */
/* SYNC_WRITE parameters: start address, data length, then an ID and its data per joint. */
#define PLAYER_SYNC_HEADER_BYTES 2u
#define PLAYER_PACKET_BYTES_MAX \
  (DXL_OVERHEAD_BYTES + PLAYER_SYNC_HEADER_BYTES + GT_MAX_JOINTS * (1u + PLAYER_GOAL_BYTES))
/* Room after the frame for one short packet the app sends in the same transmission (a servo status
 * READ: DXL_OVERHEAD_BYTES + 2 parameters), so that the bus turns around once per tick. */
#define PLAYER_TAIL_BYTES_MAX 16u
/* Joints of the next segment's Hermite coefficients computed ahead on each frame (gt_interp_prepare),
 * so that no tick pays for a whole segment: 18 joints take 3 frames, GT_MAX_JOINTS 4. A segment shorter
 * than that is computed on the frame that enters it, as without preparation. */
#define PLAYER_PREPARE_JOINTS 6u

typedef struct {
  gt_table_t table;   /* zeroed while no valid table is open */
  gt_interp_t interp; /* segment cache of the interpolator */
  uint32_t play_us;   /* time into the table of the next frame, always < duration for a looping table */
  int32_t pos_q[GT_MAX_JOINTS];
  uint16_t goal[GT_MAX_JOINTS]; /* the goal positions of the last frame encoded */
  /* The SYNC_WRITE is built once per table by the shared codec with zero goals; a frame only patches
   * the goal bytes and the checksum, which is the constant part's sum plus the goal bytes. */
  uint8_t packet[PLAYER_PACKET_BYTES_MAX + PLAYER_TAIL_BYTES_MAX];
  size_t packet_bytes;
  uint8_t template_sum; /* ID + LEN + INST + parameters, with every goal byte 0 */
} player_t;

/* Validates image with gt_table_open and rewinds. On failure the player holds no table, every frame
 * is empty, and the status says why. The image is not copied and must outlive the player. */
gt_status_t player_open(player_t *player, const uint8_t *image, size_t image_bytes);
/* True once a valid table is open. */
bool player_has_table(const player_t *player);
/* Makes the next frame the table's first key. */
void player_rewind(player_t *player);
/* Builds the SYNC_WRITE of the goal positions at the current play time into player->packet and
 * returns its length; 0 if no table is open. The play time does not move. */
size_t player_frame(player_t *player);
/* player_frame in two halves, so that the app can correct the positions (balance, ramps) between them:
 * player_sample interpolates pos_q (Q4) at the current play time and prepares PLAYER_PREPARE_JOINTS
 * joints of the next segment; player_encode turns pos_q into the
 * SYNC_WRITE in player->packet, clamping each to the servo range, and returns its length (0 without a
 * table). player_frame is player_sample then player_encode. */
void player_sample(player_t *player);
size_t player_encode(player_t *player);
/* Moves the play time on by us: a looping table wraps, any other stops at its last key. */
void player_advance(player_t *player, uint32_t us);
/* True when a non-looping table has reached its last key (a looping one never ends). */
bool player_at_end(const player_t *player);
/* The current play time and the table's control tick, for status reports. */
uint32_t player_time_us(const player_t *player);
uint16_t player_tick_us(const player_t *player);

#ifdef __cplusplus
}
#endif
#endif
