#include "gait/physics/servos.hpp"

#include <cmath>

namespace gait::physics {

ServoRig::ServoRig(const robot::Robot& robot, const simbus::Ax12Motor& motor) {
  for (const robot::ServoChannel& servo : robot.servos.channels)
    channels_.push_back({servo, robot.coordinate_of(servo), {}, 0.0});
  motors_.assign(channels_.size(), motor);
}

void ServoRig::power_up(World& world, simbus::Bus& bus) {
  for (Channel& channel : channels_) {
    const double q = world.joint_angle_rad(channel.joint);
    channel.motor_side_rad = q;
    channel.drive = {};
    simbus::Ax12* servo = bus.servo(channel.servo.dxl_id);
    if (servo == nullptr) continue;
    servo->set_horn(channel.servo.units_from_rad(q), 0.0, channel.drive);
  }
}

void ServoRig::command(World& world, simbus::Bus& bus) {
  const double step_s = world.step_s();
  for (std::size_t k = 0; k < channels_.size(); ++k) {
    Channel& channel = channels_[k];
    const simbus::Ax12Motor& motor = motors_[k];
    const simbus::Ax12* servo = bus.servo(channel.servo.dxl_id);
    const bool answers = servo != nullptr && !servo->fault().absent;
    const double q = world.joint_angle_rad(channel.joint);
    channel.drive = answers ? servo->drive(channel.servo.units_from_rad(q)) : simbus::Ax12Drive{};
    JointDrive drive;
    if (channel.drive.powered) {
      // The servo turns counter-clockwise (units increasing) as the joint turns by `direction`.
      drive.engaged = true;
      drive.damping_nm_s_per_rad = motor.damping_nm_s_per_rad();
      drive.target_velocity_rad_s = channel.servo.direction * motor.free_speed_rad_s(channel.drive.duty, channel.drive.supply_volts);
      if (motor.backlash_rad > 0.0) {
        // The motor side runs free at its no-load speed until the gear closes on one flank; then the
        // gear can only push that way.
        const double half_gap = motor.backlash_rad / 2.0;
        const double free_motor = channel.motor_side_rad + drive.target_velocity_rad_s * step_s;
        const double gap = q - free_motor;
        if (gap <= -half_gap) {
          drive.min_torque_nm = 0.0;  // pushing the joint forward
          channel.motor_side_rad = q + half_gap;
        } else if (gap >= half_gap) {
          drive.max_torque_nm = 0.0;  // pushing it back
          channel.motor_side_rad = q - half_gap;
        } else {
          drive.engaged = false;
          channel.motor_side_rad = free_motor;
        }
      }
    } else {
      channel.motor_side_rad = q;
    }
    world.set_drive(channel.joint, drive);
  }
}

void ServoRig::sense(const World& world, simbus::Bus& bus) {
  for (Channel& channel : channels_) {
    simbus::Ax12* servo = bus.servo(channel.servo.dxl_id);
    if (servo == nullptr) continue;
    const double q = world.joint_angle_rad(channel.joint);
    const double qd = world.joint_rate_rad_s(channel.joint);
    servo->set_horn(channel.servo.units_from_rad(q), channel.servo.units_per_s_from_rad_per_s(qd), channel.drive);
  }
}

double ServoRig::torque_nm(const World& world, std::size_t channel) const {
  return world.drive_torque_nm(channels_.at(channel).joint);
}

}  // namespace gait::physics
