#include "balance.h"

#include "board.h"
#include "gait/static_assert.h"

/* Correction (Q4 units) = rate (counts) x gain (1/256 unit per count) x 16 / 256. */
#define GAIN_TO_Q4_DIVISOR (BALANCE_GAIN_ONE / GT_POS_ONE)
#define LIMIT_Q4 (BALANCE_LIMIT_UNITS * GT_POS_ONE)
GAIT_STATIC_ASSERT((int64_t)BOARD_ADC_MAX * BALANCE_GAIN_MAX < INT32_MAX, "rate x gain fits 32 bits");

/* The balance joints of the Bioloid Premium by Dynamixel ID (ROBOTIS assembly: odd right, even left):
 * 9/10 hip roll, 13/14 knee, 15/16 ankle pitch, 17/18 ankle roll. `dir` is the joint's sense relative to
 * its mirror, as the DARwIn-OP's per-joint direction table; with the formula's own sign it gives `sign`.
 * The mounting directions are UNCONFIRMED on the robot: a group's gain can be negated from the PC. */
static const struct {
  uint8_t id;
  uint8_t group;
  int8_t sign;
} balance_joints[] = {
    {9, BALANCE_HIP_ROLL, +1},     {10, BALANCE_HIP_ROLL, +1},   /* hip roll += roll rate x gain */
    {13, BALANCE_KNEE, -1},        {14, BALANCE_KNEE, +1},       /* knee -= pitch rate x gain, mirrored */
    {15, BALANCE_ANKLE_PITCH, -1}, {16, BALANCE_ANKLE_PITCH, +1}, /* ankle pitch -= pitch rate x gain */
    {17, BALANCE_ANKLE_ROLL, -1},  {18, BALANCE_ANKLE_ROLL, -1},  /* ankle roll -= roll rate x gain */
};
GAIT_STATIC_ASSERT(sizeof balance_joints / sizeof balance_joints[0] == BALANCE_JOINTS_MAX, "two joints a group");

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

void balance_bind(balance_t *b, const gt_table_t *table) {
  b->count = 0;
  for (uint8_t j = 0; j < table->joint_count; ++j) {
    for (unsigned k = 0; k < sizeof balance_joints / sizeof balance_joints[0]; ++k) {
      if (balance_joints[k].id != table->dxl_id[j]) continue;
      b->joint[b->count] = j;
      b->group[b->count] = balance_joints[k].group;
      b->sign[b->count] = balance_joints[k].sign;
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
