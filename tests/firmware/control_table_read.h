// The control table as a READ through the controller protocol would see it now: the app's status
// snapshot encoded by the controller. For the tests on the firmware core (gait_firmware_core).
#pragma once

#include <array>
#include <cstdint>

#include "app.h"
#include "control_table.h"
#include "controller.h"

namespace fwtest {

inline std::array<uint8_t, CT_BYTES> control_table(const app_t &app) {
  app_status_t status;
  app_status(&app, &status);
  std::array<uint8_t, CT_BYTES> table{};
  controller_snapshot(&app.controller, &status, table.data());
  return table;
}

} // namespace fwtest
