#include "bioloid.h"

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

const app_crouch_t bioloid_crouch = {crouch_joints, sizeof crouch_joints / sizeof crouch_joints[0]};
