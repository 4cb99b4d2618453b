#pragma once
/// \file
/// The simulated bus's servos on the physics world's joints: before each physics step every servo's
/// controller (simbus::Ax12::drive, from its own control table) commands its motor, and the AX-12A motor
/// model (simbus/ax12_drive.hpp) becomes the joint's drive; after the step the servo learns where its
/// horn went (Present Position, Speed, Load and Moving then come from the physics). A servo the bus does
/// not have (unplugged) leaves its joint limp. The servo map turns joint angles into servo units and
/// back, with each servo's mounting direction.

#include <vector>

#include "gait/physics/world.hpp"
#include "gait/robot/robot.hpp"
#include "gait/simbus/ax12_drive.hpp"
#include "gait/simbus/bus.hpp"

namespace gait::physics {

class ServoRig {
 public:
  /// One motor model per servo channel of the robot's servo map (the same for all by default).
  ServoRig(const robot::Robot& robot, const simbus::Ax12Motor& motor);

  /// Sets a per-servo motor (e.g. a perturbed backlash), by servo-map channel.
  void set_motor(std::size_t channel, const simbus::Ax12Motor& motor) { motors_.at(channel) = motor; }
  /// Puts each servo's horn where the world's joint is, with torque off and goal = present, as servos
  /// power up on a robot standing in that pose.
  void power_up(World& world, simbus::Bus& bus);
  /// Before a physics step: each servo's command becomes its joint's drive.
  void command(World& world, simbus::Bus& bus);
  /// After a physics step: each servo's Present Position, Speed, Load and Moving from its joint.
  void sense(const World& world, simbus::Bus& bus);

  /// The joint torque of each channel's servo in the last step (servo-map order).
  double torque_nm(const World& world, std::size_t channel) const;
  std::size_t channel_count() const { return channels_.size(); }

 private:
  struct Channel {
    robot::ServoChannel servo;
    int joint = 0;
    simbus::Ax12Drive drive;
    // Backlash: where the motor side of the gear train is, in joint coordinates.
    double motor_side_rad = 0.0;
  };
  std::vector<Channel> channels_;
  std::vector<simbus::Ax12Motor> motors_;
};

}  // namespace gait::physics
