#include "balance.h"

#include "board.h"
#include "gait/static_assert.h"

/* Correction (Q4 units) = rate (counts) x gain (1/256 unit per count) x 16 / 256. */
#define GAIN_TO_Q4_DIVISOR (BALANCE_GAIN_ONE / GT_POS_ONE)
#define LIMIT_Q4 (BALANCE_LIMIT_UNITS * GT_POS_ONE)
GAIT_STATIC_ASSERT((int64_t)BOARD_ADC_MAX * BALANCE_GAIN_MAX < INT32_MAX, "rate x gain fits 32 bits");

/* The gyro axis each group answers to. */
static const uint8_t group_axis[BALANCE_GROUPS] = {
    [BALANCE_HIP_ROLL] = MONITOR_AXIS_ROLL, [BALANCE_KNEE] = MONITOR_AXIS_PITCH,
    [BALANCE_ANKLE_PITCH] = MONITOR_AXIS_PITCH, [BALANCE_ANKLE_ROLL] = MONITOR_AXIS_ROLL};

void balance_defaults(balance_t *b) {
  b->gain[BALANCE_HIP_ROLL] = BALANCE_GAIN_HIP_ROLL_DEFAULT;
  b->gain[BALANCE_KNEE] = BALANCE_GAIN_KNEE_DEFAULT;
  b->gain[BALANCE_ANKLE_PITCH] = BALANCE_GAIN_ANKLE_PITCH_DEFAULT;
  b->gain[BALANCE_ANKLE_ROLL] = BALANCE_GAIN_ANKLE_ROLL_DEFAULT;
  b->count = 0;
}

void balance_bind(balance_t *b, const gt_table_t *table, const balance_joints_t *joints) {
  b->count = 0;
  for (uint8_t j = 0; j < table->joint_count; ++j) {
    for (uint8_t k = 0; k < joints->count; ++k) {
      const balance_joint_t *joint = &joints->joints[k];
      if (joint->dxl_id != table->dxl_id[j] || joint->group >= BALANCE_GROUPS) continue;
      if (b->count == BALANCE_JOINTS_MAX) return;
      b->joint[b->count] = j;
      b->group[b->count] = joint->group;
      b->sign[b->count] = joint->sign;
      b->count++;
    }
  }
}

void balance_apply(const balance_t *b, const monitor_t *monitor, int32_t *pos_q) {
  if (!monitor->gyro_on) return;
  for (uint8_t i = 0; i < b->count; ++i) {
    const uint8_t group = b->group[i];
    /* Division, not a shift: it is defined for negative values (rounds towards zero). */
    int32_t q4 = monitor->rate[group_axis[group]] * b->gain[group] / GAIN_TO_Q4_DIVISOR;
    q4 = q4 > LIMIT_Q4 ? LIMIT_Q4 : q4 < -LIMIT_Q4 ? -LIMIT_Q4 : q4;
    pos_q[b->joint[i]] += b->sign[i] * q4;
  }
}
