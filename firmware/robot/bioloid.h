/* The ROBOTIS Bioloid Premium humanoid as the firmware core is told about it (app_robot_t). Both
 * entry points, core/main.c (the CM-530) and board/posix/main_posix.c (gaitfw-posix), pass this in,
 * so the core itself knows no Dynamixel ID. */
#ifndef GAIT_FIRMWARE_BIOLOID_H
#define GAIT_FIRMWARE_BIOLOID_H

#include "app.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The fallback's crouch (the leg pitch joints bent from the table's first key) and the joints gyro
 * balance moves (hip roll, knee, ankle pitch, ankle roll on both sides). */
extern const app_robot_t bioloid_robot;

#ifdef __cplusplus
}
#endif
#endif
