/* Gait table format v1: the one contract between the host compiler (gaitc) and the CM-530 firmware.
 * The byte layout is specified in shared/TABLE_FORMAT.md; this header names the same fields.
 *
 * A table is a little-endian byte image: a 64-byte header, then keyframe_count keyframes. Each keyframe
 * holds its time and, per joint, a position and a velocity in fixed point servo units. Between two keys
 * each joint follows the cubic Hermite curve through both positions and velocities, evaluated in
 * integer arithmetic by gt_interp_sample(). The firmware plays exactly that; the host checks and
 * exports exactly that, because both run this code. */
#ifndef GAIT_TABLE_H
#define GAIT_TABLE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define GT_MAGIC 0x4C425447u /* "GTBL" read as a little-endian uint32 */
#define GT_FORMAT_VERSION 1u
#define GT_HEADER_BYTES 64u
#define GT_MAX_JOINTS 24u
#define GT_NAME_BYTES 12u

/* Positions: AX-12A servo units (0..1023 over 300 degrees) with 4 fractional bits. */
#define GT_POS_FRAC_BITS 4u
#define GT_POS_ONE (1 << GT_POS_FRAC_BITS)
#define GT_SERVO_POSITION_MAX 1023
#define GT_POS_MAX_Q ((int32_t)GT_SERVO_POSITION_MAX << GT_POS_FRAC_BITS)
/* Velocities: servo units per second with 2 fractional bits (range +-8191 units/s). */
#define GT_VEL_FRAC_BITS 2u

/* Control tick: 125..500 Hz. */
#define GT_TICK_US_MIN 2000u
#define GT_TICK_US_MAX 8000u
/* Longest segment between two keys; keeps the Hermite tangent scale inside 32 bits. */
#define GT_SEGMENT_US_MAX 1000000u
/* Largest table image a bank can hold (header and keys). */
#define GT_TABLE_BYTES_MAX 16384u

/* Header field offsets (bytes). */
#define GT_OFF_MAGIC 0u          /* u32 GT_MAGIC */
#define GT_OFF_VERSION 4u        /* u16 GT_FORMAT_VERSION */
#define GT_OFF_HEADER_BYTES 6u   /* u16 GT_HEADER_BYTES */
#define GT_OFF_JOINT_COUNT 8u    /* u8  1..GT_MAX_JOINTS */
#define GT_OFF_POS_FRAC 9u       /* u8  GT_POS_FRAC_BITS */
#define GT_OFF_VEL_FRAC 10u      /* u8  GT_VEL_FRAC_BITS */
#define GT_OFF_RESERVED0 11u     /* u8  0 */
#define GT_OFF_KEY_COUNT 12u     /* u16 2.. */
#define GT_OFF_TICK_US 14u       /* u16 control tick period in microseconds */
#define GT_OFF_FLAGS 16u         /* u16 GT_FLAG_* */
#define GT_OFF_RESERVED1 18u     /* u16 0 */
#define GT_OFF_TOTAL_BYTES 20u   /* u32 header + keys */
#define GT_OFF_CRC32 24u         /* u32 CRC-32 of the total_bytes image with this field read as 0 */
#define GT_OFF_DXL_IDS 28u       /* u8[GT_MAX_JOINTS] Dynamixel ID of joint j; unused entries 0 */
#define GT_OFF_NAME 52u          /* char[GT_NAME_BYTES] ASCII, NUL padded */
#define GT_KEY_TIME_BYTES 4u     /* u32 time of the key from the start of the table, microseconds */
#define GT_JOINT_SAMPLE_BYTES 4u /* i16 position (Q4 units), i16 velocity (Q2 units/s) */
#define GT_KEY_BYTES(joints) (GT_KEY_TIME_BYTES + GT_JOINT_SAMPLE_BYTES * (uint32_t)(joints))

/* The table is one period of a cyclic motion: play from the last key straight on to the first.
 * The loader requires the last key to repeat the first key's positions and velocities. */
#define GT_FLAG_LOOP 0x0001u
#define GT_FLAGS_KNOWN (GT_FLAG_LOOP)

typedef enum {
  GT_OK = 0,
  GT_ERR_TRUNCATED,       /* shorter than its header or than total_bytes */
  GT_ERR_MAGIC,           /* not a gait table */
  GT_ERR_VERSION,         /* a format version this code does not read */
  GT_ERR_HEADER,          /* header_bytes, fractional bits or reserved fields are wrong */
  GT_ERR_JOINT_COUNT,     /* 0 or more than GT_MAX_JOINTS */
  GT_ERR_KEY_COUNT,       /* fewer than two keys, or total_bytes disagrees with the key count */
  GT_ERR_TOO_LARGE,       /* more than GT_TABLE_BYTES_MAX */
  GT_ERR_TICK,            /* tick period outside GT_TICK_US_MIN..GT_TICK_US_MAX */
  GT_ERR_FLAGS,           /* an unknown flag bit */
  GT_ERR_DXL_ID,          /* an ID above 253, a repeated ID, or a non-zero unused entry */
  GT_ERR_KEY_TIME,        /* first key not at 0, times not increasing, or a segment too long */
  GT_ERR_POSITION,        /* a position outside 0..1023 servo units */
  GT_ERR_LOOP_SEAM,       /* GT_FLAG_LOOP but the last key differs from the first */
  GT_ERR_CRC,             /* the CRC-32 does not match */
} gt_status_t;

/* A validated view of a table image. The image is not copied: it must outlive the view. */
typedef struct {
  const uint8_t *image;
  uint32_t total_bytes;
  uint32_t duration_us; /* time of the last key */
  uint16_t key_count;
  uint16_t tick_us;
  uint16_t flags;
  uint8_t joint_count;
  uint8_t dxl_id[GT_MAX_JOINTS];
} gt_table_t;

/* Checks every rule of the format (including the CRC) and fills *table. On failure *table is zeroed. */
gt_status_t gt_table_open(gt_table_t *table, const void *image, size_t image_bytes);
/* Short English text for a status, for error messages. */
const char *gt_status_text(gt_status_t status);

/* Reading keys of an open table. */
uint32_t gt_key_time_us(const gt_table_t *table, uint16_t key);
int16_t gt_key_position_q(const gt_table_t *table, uint16_t key, uint8_t joint);
int16_t gt_key_velocity_q(const gt_table_t *table, uint16_t key, uint8_t joint);

/* CRC-32 of a table image of total_bytes bytes, with the CRC field read as zero. */
uint32_t gt_image_crc32(const uint8_t *image, uint32_t total_bytes);

/* Writing a table image: the host compiler and the tests build images with these, so the writer and
 * the reader cannot drift apart. */
typedef struct {
  uint8_t joint_count;
  uint16_t key_count;
  uint16_t tick_us;
  uint16_t flags;
  const uint8_t *dxl_id; /* joint_count IDs */
  const char *name;      /* up to GT_NAME_BYTES characters; longer names are cut */
} gt_layout_t;

/* Size of the image for a layout, or 0 if the counts are out of range. */
uint32_t gt_image_bytes(uint8_t joint_count, uint16_t key_count);
/* Writes the header of an image of gt_image_bytes() bytes into image (capacity image_cap) and zeroes
 * the keys. Returns the image size, or 0 if the layout does not fit. */
uint32_t gt_image_init(uint8_t *image, size_t image_cap, const gt_layout_t *layout);
/* Writes key `key`: its time and joint_count positions (Q4) and velocities (Q2). */
void gt_image_set_key(uint8_t *image, uint16_t key, uint32_t time_us, const int16_t *pos_q, const int16_t *vel_q);
/* Computes and stores the CRC-32; call after the last key is written. */
void gt_image_seal(uint8_t *image);

/* The Hermite coefficients of one segment per joint (Q4 units): p(s) = p0 + s (c1 + s (c2 + s c3)). */
typedef struct {
  uint16_t key;            /* key index at the start of the segment */
  uint32_t start_us;
  uint32_t length_us;
  uint32_t inv_length_q32; /* 2^32 / length_us, so the phase needs a multiply, not a divide */
  int32_t p0[GT_MAX_JOINTS];
  int32_t c1[GT_MAX_JOINTS];
  int32_t c2[GT_MAX_JOINTS];
  int32_t c3[GT_MAX_JOINTS];
} gt_segment_t;

/* Interpolator state: the segment being played, and the one after it as far as gt_interp_prepare got.
 * Scratch data owned by the caller; sampling never allocates. */
typedef struct {
  gt_segment_t segment[2];
  uint8_t current;         /* segment[current] is the cached segment, once valid */
  bool valid;
  uint8_t next_joints;     /* joints of segment[1 - current] prepared (its timing comes with the first) */
  bool next_exists;        /* the cached segment has a successor (the next one, or the first on a loop) */
} gt_interp_t;

void gt_interp_init(gt_interp_t *interp);
/* Positions of every joint at time t_us from the table start, Q4 servo units. A looping table wraps
 * t_us modulo its duration; otherwise t_us is clamped to [0, duration_us]. */
void gt_interp_sample(gt_interp_t *interp, const gt_table_t *table, uint32_t t_us, int32_t *pos_q);
/* Optional: computes the coefficients of up to max_joints more joints of the segment after the cached
 * one, so that the sample entering it finds them ready instead of computing all joints at once. A
 * real-time caller (the firmware tick) calls it after each sample to spread a segment's set-up over
 * the ticks before it. The positions are the same with or without it; a sample that enters any other
 * segment, or this one before it is complete, computes the segment itself as before. */
void gt_interp_prepare(gt_interp_t *interp, const gt_table_t *table, uint8_t max_joints);
/* Rounds a Q4 position to the nearest Goal Position value, clamped to 0..1023. Inline: the firmware
 * runs it for every joint on every tick. */
static inline uint16_t gt_goal_position(int32_t pos_q) {
  int32_t rounded = (pos_q + GT_POS_ONE / 2) >> GT_POS_FRAC_BITS;
  /* One unsigned test for the usual case: a negative value wraps to above the maximum. */
  if ((uint32_t)rounded <= (uint32_t)GT_SERVO_POSITION_MAX) return (uint16_t)rounded;
  return rounded < 0 ? 0 : (uint16_t)GT_SERVO_POSITION_MAX;
}

#ifdef __cplusplus
}
#endif
#endif
