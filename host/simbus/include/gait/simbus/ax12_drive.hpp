// The AX-12A as an actuator: the one model of what its controller commands and what its motor then
// gives, shared by the simulated bus (which holds the control table the command comes from) and the
// physics (which applies the torque and reports back where the horn went).
//
// Sources (reference notes §7, ROBOTIS e-manual docs/en/dxl/ax/ax-12a.md):
//   * Stall torque 1.5 N·m and no-load speed 59 rev/min, both at 12 V; gear ratio 254:1; 1024 units over
//     300°. A DC motor's torque falls linearly with speed and both scale with the supply voltage, so at
//     duty d (the PWM fraction, signed) and supply V the output torque is
//         torque = stall × (d × V / 12 V − speed / no_load_speed),
//     a velocity source d × (V / 12 V) × no_load_speed behind a damping of stall / no_load_speed
//     (0.243 N·m·s/rad). That form is what the physics solves implicitly, so a stiff servo on a light
//     link stays stable at a 1 ms step.
//   * Compliance (e-manual "Compliance", addresses 26–29 and 48): inside the margin the servo drives
//     nothing; outside it the duty is error / slope (servo units), at least Punch / 1023, at most
//     Torque Limit / 1023 — the "simple and common model" of the reference notes (slope 32 is about
//     9.2 N·m/rad). The controller sees the horn through its 10-bit sensor, so the error is taken from
//     the quantised position.
// Assumptions, each stated because no datasheet gives it:
//   * Inside the margin the H-bridge brakes (the motor is shorted: the damping term acts, with d = 0);
//     with torque off it is open (no drive, no braking). UNCONFIRMED by ROBOTIS.
//   * Moving Speed (address 32) is not modelled under physics: the stock motions and this project's
//     firmware stream goals and leave it at 0 ("no speed control").
//   * Present Load reports the duty (0..1023 with the direction in bit 10), as the servo knows its load
//     only from its own PWM. UNCONFIRMED.
//   * Gear backlash: ROBOTIS does not specify it and no cited measurement exists, so the default is 0;
//     Ax12Motor::backlash_rad lets a study (gaitc check --sweep) set it.
//   * The rotor's reflected inertia and the gears' friction are not modelled (no datasheet figure).
#ifndef GAIT_SIMBUS_AX12_DRIVE_HPP
#define GAIT_SIMBUS_AX12_DRIVE_HPP

#include "gait/common/angles.hpp"

namespace gait::simbus {

// The motor's figures (ROBOTIS e-manual, AX-12A specifications).
struct Ax12Motor {
  static constexpr double kStallTorqueReferenceNm = 1.5;
  static constexpr double kNoLoadSpeedReferenceRpm = 59.0;
  static constexpr double kReferenceVolts = 12.0;

  double stall_torque_nm = kStallTorqueReferenceNm;  // at kReferenceVolts
  double no_load_speed_rad_s = kNoLoadSpeedReferenceRpm * 2.0 * kPi / 60.0;  // at kReferenceVolts
  double backlash_rad = 0.0;  // total play of the gear train at the horn; 0: not specified by ROBOTIS

  // Slope of the torque–speed line: the motor's own damping at the horn, N·m per rad/s.
  double damping_nm_s_per_rad() const { return stall_torque_nm / no_load_speed_rad_s; }
  // The horn speed the motor runs at without load for a duty at a supply voltage: the velocity source.
  double free_speed_rad_s(double duty, double supply_volts) const {
    return duty * supply_volts / kReferenceVolts * no_load_speed_rad_s;
  }
  // The output torque at a duty, supply and horn speed (the DC motor line above).
  double torque_nm(double duty, double supply_volts, double speed_rad_s) const {
    return damping_nm_s_per_rad() * (free_speed_rad_s(duty, supply_volts) - speed_rad_s);
  }
};

// What the servo's controller commands the motor with at one instant.
struct Ax12Drive {
  bool powered = false;  // torque on: the H-bridge drives (or brakes); off: the horn turns freely
  double duty = 0.0;     // PWM fraction, -1..1; positive turns counter-clockwise (position increasing)
  double supply_volts = 0.0;
};

}  // namespace gait::simbus

#endif
