/* Gyro balance: each tick, the gyro rates (monitor.h) nudge the hip roll, knee, ankle pitch and ankle
 * roll joints against the motion, as the DARwIn-OP walking module does:
 *   hip roll += dir * roll rate * HIP_ROLL,   knee -= dir * pitch rate * KNEE,
 *   ankle pitch -= dir * pitch rate * ANKLE_PITCH,   ankle roll -= dir * roll rate * ANKLE_ROLL.
 * Gains are in the control table, in 1/256 servo unit per 12-bit gyro count. The DARwIn-OP's gains (0.5,
 * 0.3, 0.9, 1.0, applied x4 to 4096-unit MX-28s against a 10-bit gyro), x1/4 for the AX-12A's 1024 units
 * and x1/4 again for the 12-bit ADC, are 0.125, 0.075, 0.225, 0.25 units per count (32, 19, 58, 64). The
 * defaults are tuned from them in the firmware-in-the-loop twin (tools/tune_balance.py, firmware/README.md):
 * ankle pitch at half DARwIn's, the other groups off. They rest on the GS-12's assumed mounting (host/physics
 * gyro.hpp).
 * Integer arithmetic only; skipped entirely when calibration found no gyro centre. */
#ifndef GAIT_FIRMWARE_BALANCE_H
#define GAIT_FIRMWARE_BALANCE_H

#include <stdbool.h>
#include <stdint.h>

#include "gait/table.h"
#include "monitor.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
  BALANCE_HIP_ROLL = 0,
  BALANCE_KNEE = 1,
  BALANCE_ANKLE_PITCH = 2,
  BALANCE_ANKLE_ROLL = 3,
  BALANCE_GROUPS = 4,
} balance_group_t;

#define BALANCE_GAIN_ONE 256 /* a gain of 1 servo unit per gyro count */
#define BALANCE_GAIN_HIP_ROLL_DEFAULT 0     /* off: DARwIn's 32 (0.125) made both gaits tuned on fall more often */
#define BALANCE_GAIN_KNEE_DEFAULT 0         /* off: DARwIn's 19 (0.075) helped neither beyond the noise */
#define BALANCE_GAIN_ANKLE_PITCH_DEFAULT 29 /* 0.5 x DARwIn's 58 (0.113 units per count) */
#define BALANCE_GAIN_ANKLE_ROLL_DEFAULT 0   /* off: DARwIn's 64 helped one gait and not the other */
#define BALANCE_GAIN_MAX (4 * BALANCE_GAIN_ONE) /* |gain| accepted by the control table */
/* Largest correction of one joint, servo units (about 9 degrees): a gyro glitch cannot throw a leg. */
#define BALANCE_LIMIT_UNITS 32
/* Joints the balance moves: at most two of each group. */
#define BALANCE_JOINTS_MAX (2u * BALANCE_GROUPS)

/* A joint the balance moves, found by Dynamixel ID: its group, and the formula's sign times the joint's
 * mounting direction. Which joints these are is the robot's to know: the firmware's entry point passes
 * them in (app_config_t). */
typedef struct {
  uint8_t dxl_id;
  uint8_t group; /* balance_group_t */
  int8_t sign;
} balance_joint_t;

typedef struct {
  const balance_joint_t *joints;
  uint8_t count;
} balance_joints_t;

typedef struct {
  int16_t gain[BALANCE_GROUPS]; /* 1/256 servo unit per 12-bit count; the sign flips a whole group */
  uint8_t count;
  uint8_t joint[BALANCE_JOINTS_MAX]; /* table joint index */
  uint8_t group[BALANCE_JOINTS_MAX];
  int8_t sign[BALANCE_JOINTS_MAX];   /* the formula's sign times the joint's mounting direction */
} balance_t;

/* Default gains (once, at boot: the control table may change them afterwards). */
void balance_defaults(balance_t *balance);
/* Finds the robot's balance joints in a table by Dynamixel ID (at most BALANCE_JOINTS_MAX). */
void balance_bind(balance_t *balance, const gt_table_t *table, const balance_joints_t *joints);
/* Adds the corrections to pos_q (Q4 servo units), if the monitor has a calibrated gyro. */
void balance_apply(const balance_t *balance, const monitor_t *monitor, int32_t *pos_q);

#ifdef __cplusplus
}
#endif
#endif
