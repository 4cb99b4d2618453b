#include "gait/table.h"

#include <string.h>

#include "gait/crc32.h"
#include "gait/static_assert.h"

GAIT_STATIC_ASSERT(GT_OFF_DXL_IDS + GT_MAX_JOINTS == GT_OFF_NAME, "IDs end where the name starts");
GAIT_STATIC_ASSERT(GT_OFF_NAME + GT_NAME_BYTES == GT_HEADER_BYTES, "the name ends the header");
GAIT_STATIC_ASSERT(GT_OFF_CRC32 % 4u == 0u && GT_OFF_TOTAL_BYTES % 4u == 0u, "32-bit fields are aligned");
GAIT_STATIC_ASSERT(GT_HEADER_BYTES + 2u * GT_KEY_BYTES(GT_MAX_JOINTS) <= GT_TABLE_BYTES_MAX,
                   "a bank holds at least two keys of the widest table");
/* The tangent scale (segment length in seconds, Q12) must fit 32 bits before the divide. */
GAIT_STATIC_ASSERT(GT_SEGMENT_US_MAX <= (0xFFFFFFFFu >> 12), "segment length times 2^12 fits 32 bits");
/* A velocity (|v| < 2^15) times the tangent scale (at most 2^12 + 1 for a 1 s segment) fits 31 bits. */
GAIT_STATIC_ASSERT(GT_SEGMENT_US_MAX <= 1000000u, "tangent scale stays below 2^13");

#define DXL_ID_MAX 253u
#define MICROS_PER_SECOND 1000000u
/* Tangent scale: segment length in seconds with this many fractional bits. */
#define TANGENT_SCALE_BITS 12u
/* Phase within a segment, 0..1 with this many fractional bits. */
#define PHASE_BITS 16u

/* Little-endian reads at any alignment. On a little-endian machine memcpy is one load (the Cortex-M3
 * and x86 both allow unaligned LDRH/LDR), which matters on the firmware tick that enters a segment. */
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
static uint16_t rd_u16(const uint8_t *p) {
  uint16_t v;
  memcpy(&v, p, sizeof v);
  return v;
}
static uint32_t rd_u32(const uint8_t *p) {
  uint32_t v;
  memcpy(&v, p, sizeof v);
  return v;
}
#else
static uint16_t rd_u16(const uint8_t *p) { return (uint16_t)(p[0] | (p[1] << 8)); }
static uint32_t rd_u32(const uint8_t *p) {
  return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}
#endif

static const uint8_t *key_ptr(const gt_table_t *t, uint16_t key) {
  return t->image + GT_HEADER_BYTES + (uint32_t)key * GT_KEY_BYTES(t->joint_count);
}

uint32_t gt_key_time_us(const gt_table_t *t, uint16_t key) { return rd_u32(key_ptr(t, key)); }

int16_t gt_key_position_q(const gt_table_t *t, uint16_t key, uint8_t joint) {
  return (int16_t)rd_u16(key_ptr(t, key) + GT_KEY_TIME_BYTES + GT_JOINT_SAMPLE_BYTES * joint);
}

int16_t gt_key_velocity_q(const gt_table_t *t, uint16_t key, uint8_t joint) {
  return (int16_t)rd_u16(key_ptr(t, key) + GT_KEY_TIME_BYTES + GT_JOINT_SAMPLE_BYTES * joint + 2u);
}

uint32_t gt_image_crc32(const uint8_t *image, uint32_t total_bytes) {
  static const uint8_t zero_crc[4] = {0, 0, 0, 0};
  uint32_t crc = gait_crc32_update(GAIT_CRC32_INIT, image, GT_OFF_CRC32);
  crc = gait_crc32_update(crc, zero_crc, sizeof zero_crc);
  crc = gait_crc32_update(crc, image + GT_OFF_CRC32 + 4u, total_bytes - (GT_OFF_CRC32 + 4u));
  return gait_crc32_final(crc);
}

static void wr_u16(uint8_t *p, uint16_t v) {
  p[0] = (uint8_t)(v & 0xFFu);
  p[1] = (uint8_t)(v >> 8);
}
static void wr_u32(uint8_t *p, uint32_t v) {
  wr_u16(p, (uint16_t)(v & 0xFFFFu));
  wr_u16(p + 2, (uint16_t)(v >> 16));
}

uint32_t gt_image_bytes(uint8_t joint_count, uint16_t key_count) {
  if (joint_count == 0 || joint_count > GT_MAX_JOINTS || key_count < 2u) return 0;
  uint32_t total = GT_HEADER_BYTES + (uint32_t)key_count * GT_KEY_BYTES(joint_count);
  return total <= GT_TABLE_BYTES_MAX ? total : 0;
}

uint32_t gt_image_init(uint8_t *image, size_t image_cap, const gt_layout_t *layout) {
  uint32_t total = gt_image_bytes(layout->joint_count, layout->key_count);
  if (total == 0 || total > image_cap) return 0;
  memset(image, 0, total);
  wr_u32(image + GT_OFF_MAGIC, GT_MAGIC);
  wr_u16(image + GT_OFF_VERSION, GT_FORMAT_VERSION);
  wr_u16(image + GT_OFF_HEADER_BYTES, GT_HEADER_BYTES);
  image[GT_OFF_JOINT_COUNT] = layout->joint_count;
  image[GT_OFF_POS_FRAC] = GT_POS_FRAC_BITS;
  image[GT_OFF_VEL_FRAC] = GT_VEL_FRAC_BITS;
  wr_u16(image + GT_OFF_KEY_COUNT, layout->key_count);
  wr_u16(image + GT_OFF_TICK_US, layout->tick_us);
  wr_u16(image + GT_OFF_FLAGS, layout->flags);
  wr_u32(image + GT_OFF_TOTAL_BYTES, total);
  memcpy(image + GT_OFF_DXL_IDS, layout->dxl_id, layout->joint_count);
  for (uint32_t i = 0; layout->name != NULL && i < GT_NAME_BYTES && layout->name[i] != '\0'; ++i)
    image[GT_OFF_NAME + i] = (uint8_t)layout->name[i];
  return total;
}

void gt_image_set_key(uint8_t *image, uint16_t key, uint32_t time_us, const int16_t *pos_q, const int16_t *vel_q) {
  uint8_t joints = image[GT_OFF_JOINT_COUNT];
  uint8_t *k = image + GT_HEADER_BYTES + (uint32_t)key * GT_KEY_BYTES(joints);
  wr_u32(k, time_us);
  for (uint8_t j = 0; j < joints; ++j) {
    wr_u16(k + GT_KEY_TIME_BYTES + GT_JOINT_SAMPLE_BYTES * j, (uint16_t)pos_q[j]);
    wr_u16(k + GT_KEY_TIME_BYTES + GT_JOINT_SAMPLE_BYTES * j + 2u, (uint16_t)vel_q[j]);
  }
}

void gt_image_seal(uint8_t *image) {
  uint32_t total = rd_u32(image + GT_OFF_TOTAL_BYTES);
  wr_u32(image + GT_OFF_CRC32, gt_image_crc32(image, total));
}

static gt_status_t check_header(const uint8_t *h, size_t image_bytes) {
  if (image_bytes < GT_HEADER_BYTES) return GT_ERR_TRUNCATED;
  if (rd_u32(h + GT_OFF_MAGIC) != GT_MAGIC) return GT_ERR_MAGIC;
  if (rd_u16(h + GT_OFF_VERSION) != GT_FORMAT_VERSION) return GT_ERR_VERSION;
  if (rd_u16(h + GT_OFF_HEADER_BYTES) != GT_HEADER_BYTES || h[GT_OFF_POS_FRAC] != GT_POS_FRAC_BITS ||
      h[GT_OFF_VEL_FRAC] != GT_VEL_FRAC_BITS || h[GT_OFF_RESERVED0] != 0 ||
      rd_u16(h + GT_OFF_RESERVED1) != 0)
    return GT_ERR_HEADER;
  uint8_t joints = h[GT_OFF_JOINT_COUNT];
  if (joints == 0 || joints > GT_MAX_JOINTS) return GT_ERR_JOINT_COUNT;
  uint32_t keys = rd_u16(h + GT_OFF_KEY_COUNT);
  uint32_t total = rd_u32(h + GT_OFF_TOTAL_BYTES);
  if (keys < 2u) return GT_ERR_KEY_COUNT;
  if (total > GT_TABLE_BYTES_MAX) return GT_ERR_TOO_LARGE;
  if (total != GT_HEADER_BYTES + keys * GT_KEY_BYTES(joints)) return GT_ERR_KEY_COUNT;
  if (total > image_bytes) return GT_ERR_TRUNCATED;
  uint16_t tick = rd_u16(h + GT_OFF_TICK_US);
  if (tick < GT_TICK_US_MIN || tick > GT_TICK_US_MAX) return GT_ERR_TICK;
  if ((rd_u16(h + GT_OFF_FLAGS) & ~GT_FLAGS_KNOWN) != 0) return GT_ERR_FLAGS;
  for (uint32_t j = 0; j < GT_MAX_JOINTS; ++j) {
    uint8_t id = h[GT_OFF_DXL_IDS + j];
    if (j >= joints) {
      if (id != 0) return GT_ERR_DXL_ID;
      continue;
    }
    if (id > DXL_ID_MAX) return GT_ERR_DXL_ID;
    for (uint32_t k = 0; k < j; ++k)
      if (h[GT_OFF_DXL_IDS + k] == id) return GT_ERR_DXL_ID;
  }
  return GT_OK;
}

static gt_status_t check_keys(const gt_table_t *t) {
  uint32_t previous_us = 0;
  for (uint16_t k = 0; k < t->key_count; ++k) {
    uint32_t time_us = gt_key_time_us(t, k);
    if (k == 0 ? time_us != 0
               : (time_us <= previous_us || time_us - previous_us > GT_SEGMENT_US_MAX))
      return GT_ERR_KEY_TIME;
    previous_us = time_us;
    for (uint8_t j = 0; j < t->joint_count; ++j) {
      int16_t pos = gt_key_position_q(t, k, j);
      if (pos < 0 || pos > GT_POS_MAX_Q) return GT_ERR_POSITION;
    }
  }
  if (t->flags & GT_FLAG_LOOP) {
    uint16_t last = (uint16_t)(t->key_count - 1u);
    for (uint8_t j = 0; j < t->joint_count; ++j)
      if (gt_key_position_q(t, last, j) != gt_key_position_q(t, 0, j) ||
          gt_key_velocity_q(t, last, j) != gt_key_velocity_q(t, 0, j))
        return GT_ERR_LOOP_SEAM;
  }
  return GT_OK;
}

gt_status_t gt_table_open(gt_table_t *table, const void *image, size_t image_bytes) {
  const uint8_t *h = (const uint8_t *)image;
  memset(table, 0, sizeof *table);
  gt_status_t status = check_header(h, image_bytes);
  if (status != GT_OK) return status;

  gt_table_t t;
  memset(&t, 0, sizeof t);
  t.image = h;
  t.total_bytes = rd_u32(h + GT_OFF_TOTAL_BYTES);
  t.key_count = rd_u16(h + GT_OFF_KEY_COUNT);
  t.tick_us = rd_u16(h + GT_OFF_TICK_US);
  t.flags = rd_u16(h + GT_OFF_FLAGS);
  t.joint_count = h[GT_OFF_JOINT_COUNT];
  memcpy(t.dxl_id, h + GT_OFF_DXL_IDS, GT_MAX_JOINTS);
  /* The CRC comes before the key checks so that a corrupted image reports as corrupted. */
  if (gt_image_crc32(h, t.total_bytes) != rd_u32(h + GT_OFF_CRC32)) return GT_ERR_CRC;
  status = check_keys(&t);
  if (status != GT_OK) return status;
  t.duration_us = gt_key_time_us(&t, (uint16_t)(t.key_count - 1u));
  *table = t;
  return GT_OK;
}

const char *gt_status_text(gt_status_t status) {
  switch (status) {
    case GT_OK: return "ok";
    case GT_ERR_TRUNCATED: return "truncated table image";
    case GT_ERR_MAGIC: return "not a gait table (bad magic)";
    case GT_ERR_VERSION: return "unsupported table format version";
    case GT_ERR_HEADER: return "malformed header";
    case GT_ERR_JOINT_COUNT: return "joint count out of range";
    case GT_ERR_KEY_COUNT: return "key count disagrees with the table size";
    case GT_ERR_TOO_LARGE: return "table larger than a bank";
    case GT_ERR_TICK: return "control tick period out of range";
    case GT_ERR_FLAGS: return "unknown flag bits";
    case GT_ERR_DXL_ID: return "invalid or repeated Dynamixel ID";
    case GT_ERR_KEY_TIME: return "key times not increasing from zero";
    case GT_ERR_POSITION: return "position outside the servo range";
    case GT_ERR_LOOP_SEAM: return "looping table whose last key differs from its first";
    case GT_ERR_CRC: return "CRC-32 mismatch";
  }
  return "unknown status";
}

void gt_interp_init(gt_interp_t *interp) { memset(interp, 0, sizeof *interp); }

/* The key after `key` that starts a segment: the next one, or on a loop the first. False at the end of
 * a one-shot table, and for a loop of one segment, which follows itself. */
static bool successor_segment(const gt_table_t *t, uint16_t key, uint16_t *next) {
  const uint16_t last_segment = (uint16_t)(t->key_count - 2u);
  if (key < last_segment) {
    *next = (uint16_t)(key + 1u);
    return true;
  }
  *next = 0;
  return (t->flags & GT_FLAG_LOOP) && key != 0u;
}

/* Timing of segment [key, key+1]. */
static void load_timing(gt_segment_t *seg, const gt_table_t *t, uint16_t key) {
  const uint8_t *k0 = key_ptr(t, key);
  seg->key = key;
  seg->start_us = rd_u32(k0);
  seg->length_us = rd_u32(k0 + GT_KEY_BYTES(t->joint_count)) - seg->start_us;
  seg->inv_length_q32 = 0xFFFFFFFFu / seg->length_us;
}

/* Hermite coefficients of joints [from, to) of the segment whose timing is loaded, in the form
 * p(s) = p0 + s (c1 + s (c2 + s c3)), s in [0, 1), with tangents m = v * segment length. Both keys are
 * walked with running pointers: this runs on firmware ticks. */
static void load_joints(gt_segment_t *seg, const gt_table_t *t, uint8_t from, uint8_t to) {
  const uint8_t *k0 = key_ptr(t, seg->key);
  const uint8_t *k1 = k0 + GT_KEY_BYTES(t->joint_count);
  /* Segment length in seconds, Q12, rounded. */
  int32_t scale_q12 =
      (int32_t)(((seg->length_us << TANGENT_SCALE_BITS) + MICROS_PER_SECOND / 2u) / MICROS_PER_SECOND);
  const uint32_t tangent_shift = TANGENT_SCALE_BITS + GT_VEL_FRAC_BITS - GT_POS_FRAC_BITS;
  const uint8_t *s0 = k0 + GT_KEY_TIME_BYTES + (uint32_t)from * GT_JOINT_SAMPLE_BYTES;
  const uint8_t *s1 = k1 + GT_KEY_TIME_BYTES + (uint32_t)from * GT_JOINT_SAMPLE_BYTES;
  for (uint8_t j = from; j < to; ++j, s0 += GT_JOINT_SAMPLE_BYTES, s1 += GT_JOINT_SAMPLE_BYTES) {
    int32_t p0 = (int16_t)rd_u16(s0);
    int32_t p1 = (int16_t)rd_u16(s1);
    /* |v| < 2^15 and scale < 2^13 (segments up to 1 s), so the product fits 32 bits. */
    int32_t m0 = ((int32_t)(int16_t)rd_u16(s0 + 2) * scale_q12) >> tangent_shift;
    int32_t m1 = ((int32_t)(int16_t)rd_u16(s1 + 2) * scale_q12) >> tangent_shift;
    int32_t d = p1 - p0;
    seg->p0[j] = p0;
    seg->c1[j] = m0;
    seg->c2[j] = 3 * d - 2 * m0 - m1;
    seg->c3[j] = -2 * d + m0 + m1;
  }
}

/* Last key index whose time is <= t_us, for t_us < duration. */
static uint16_t find_segment(const gt_interp_t *in, const gt_table_t *t, uint32_t t_us) {
  uint16_t last_segment = (uint16_t)(t->key_count - 2u);
  /* Playback moves forward: try the cached segment, the one being prepared after it (the first one
   * again when a loop wraps) and the cached one's successor before searching. */
  if (in->valid) {
    const gt_segment_t *cur = &in->segment[in->current];
    const gt_segment_t *next = &in->segment[in->current ^ 1u];
    if (t_us - cur->start_us < cur->length_us) return cur->key;
    if (in->next_joints > 0u && t_us - next->start_us < next->length_us) return next->key;
    uint16_t k = cur->key;
    if (t_us >= cur->start_us && k < last_segment && t_us < gt_key_time_us(t, (uint16_t)(k + 2u)))
      return (uint16_t)(k + 1u);
  }
  uint16_t lo = 0, hi = last_segment;
  while (lo < hi) {
    uint16_t mid = (uint16_t)((lo + hi + 1u) / 2u);
    if (gt_key_time_us(t, mid) <= t_us) lo = mid;
    else hi = (uint16_t)(mid - 1u);
  }
  return lo;
}

/* (a * s) >> PHASE_BITS with s in Q16 (0 <= s < 2^16, so a signed 32-bit operand: one SMULL on the
 * Cortex-M3). Relies on arithmetic right shift of negative values, which GCC and Clang guarantee. */
static int32_t mul_phase(int32_t a, int32_t s_q16) { return (int32_t)(((int64_t)a * s_q16) >> PHASE_BITS); }

void gt_interp_sample(gt_interp_t *in, const gt_table_t *t, uint32_t t_us, int32_t *pos_q) {
  uint32_t duration = t->duration_us;
  if (t->flags & GT_FLAG_LOOP) t_us %= duration;
  if (t_us >= duration) {
    uint16_t last = (uint16_t)(t->key_count - 1u);
    for (uint8_t j = 0; j < t->joint_count; ++j) pos_q[j] = gt_key_position_q(t, last, j);
    return;
  }
  uint16_t segment = find_segment(in, t, t_us);
  gt_segment_t *cur = &in->segment[in->current];
  if (!in->valid || segment != cur->key) {
    gt_segment_t *next = &in->segment[in->current ^ 1u];
    if (in->valid && in->next_joints == t->joint_count && next->key == segment) {
      in->current ^= 1u; /* gt_interp_prepare computed it ahead */
      cur = next;
    } else {
      load_timing(cur, t, segment);
      load_joints(cur, t, 0, t->joint_count);
    }
    in->valid = true;
    in->next_joints = 0; /* the other buffer now waits for the new segment's successor */
  }
  uint32_t into_us = t_us - cur->start_us;
  /* into_us < length_us, so s < 2^16 and fits a signed 32-bit value. */
  int32_t s_q16 = (int32_t)(((uint64_t)into_us * cur->inv_length_q32) >> (32u - PHASE_BITS));
  for (uint8_t j = 0; j < t->joint_count; ++j) {
    int32_t acc = cur->c3[j];
    acc = cur->c2[j] + mul_phase(acc, s_q16);
    acc = cur->c1[j] + mul_phase(acc, s_q16);
    pos_q[j] = cur->p0[j] + mul_phase(acc, s_q16);
  }
}

void gt_interp_prepare(gt_interp_t *in, const gt_table_t *t, uint8_t max_joints) {
  const uint8_t joints = t->joint_count;
  if (!in->valid || in->next_joints >= joints || max_joints == 0u) return;
  gt_segment_t *next = &in->segment[in->current ^ 1u];
  if (in->next_joints == 0u) {
    uint16_t key;
    if (!successor_segment(t, in->segment[in->current].key, &key)) return;
    load_timing(next, t, key);
  }
  uint8_t to = (uint8_t)(joints - in->next_joints > max_joints ? in->next_joints + max_joints : joints);
  load_joints(next, t, in->next_joints, to);
  in->next_joints = to;
}
