#include "bioloid.h"

#include "gait/static_assert.h"

/* The crouch, as offsets (servo units) from the table's first key for the leg pitch joints, by
 * Dynamixel ID as in the ROBOTIS assembly: 11/12 hip pitch, 13/14 knee, 15/16 ankle pitch, odd IDs on
 * the right, even on the left. The sides are mirror images, so their signs are opposite; the knee bends
 * twice as far as hip and ankle, which keeps the trunk over the feet. The signs follow the mirror
 * convention and are UNCONFIRMED on the robot (the simulated bus has no geometry). */
#define CROUCH_KNEE_UNITS 120
#define CROUCH_HIP_UNITS (CROUCH_KNEE_UNITS / 2)
static const app_joint_offset_t crouch_joints[] = {
    {11, -CROUCH_HIP_UNITS}, {12, CROUCH_HIP_UNITS},  {13, CROUCH_KNEE_UNITS},
    {14, -CROUCH_KNEE_UNITS}, {15, CROUCH_HIP_UNITS}, {16, -CROUCH_HIP_UNITS},
};

/* The balance joints by Dynamixel ID (ROBOTIS assembly: odd right, even left): 9/10 hip roll, 13/14
 * knee, 15/16 ankle pitch, 17/18 ankle roll. `dir` is the joint's sense relative to its mirror, as the
 * DARwIn-OP's per-joint direction table; with the formula's own sign (balance.h) it gives `sign`. The
 * mounting directions are UNCONFIRMED on the robot: a group's gain can be negated from the PC. */
static const balance_joint_t balance_joints[] = {
    {9, BALANCE_HIP_ROLL, +1},     {10, BALANCE_HIP_ROLL, +1},   /* hip roll += roll rate x gain */
    {13, BALANCE_KNEE, -1},        {14, BALANCE_KNEE, +1},       /* knee -= pitch rate x gain, mirrored */
    {15, BALANCE_ANKLE_PITCH, -1}, {16, BALANCE_ANKLE_PITCH, +1}, /* ankle pitch -= pitch rate x gain */
    {17, BALANCE_ANKLE_ROLL, -1},  {18, BALANCE_ANKLE_ROLL, -1},  /* ankle roll -= roll rate x gain */
};
GAIT_STATIC_ASSERT(sizeof balance_joints / sizeof balance_joints[0] == BALANCE_JOINTS_MAX, "two joints a group");

const app_robot_t bioloid_robot = {
    .crouch = {crouch_joints, sizeof crouch_joints / sizeof crouch_joints[0]},
    .balance_joints = {balance_joints, sizeof balance_joints / sizeof balance_joints[0]},
};
