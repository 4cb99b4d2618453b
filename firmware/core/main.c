/* Entry point of the CM-530 firmware (the POSIX board has its own main with a command line). */
#include "bioloid.h"
#include "fw.h"

/* The robot walks on START or on a WALK command over the PC link. A build for a test rig may make it
 * walk right after boot instead (CMake option GAIT_FW_AUTOSTART). */
#ifndef GAIT_FW_AUTOSTART
#define GAIT_FW_AUTOSTART 0
#endif

/* Static, not on the stack: the app (player, interpolator cache, parser) is most of the RAM budget. */
static app_t app;

int main(void) {
  /* The robot always watches its servos: servo_poll is off only for host runs without a bus. */
  const app_config_t config = {.autostart = GAIT_FW_AUTOSTART != 0,
                               .gyro_samples = GYRO_SAMPLES_DEFAULT,
                               .servo_poll = true,
                               .robot = bioloid_robot};
  fw_run(&app, &config);
  /* Not reached on the CM-530: its tick never ends the run. */
  for (;;) {
  }
}
