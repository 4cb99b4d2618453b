// One simulated ROBOTIS AX-12A servo: the 50-byte Protocol 1.0 control table with the e-manual's
// defaults, the instruction set a real servo executes, status packets with error bits, and a simple
// motion model of the horn.
//
// Behaviour follows the ROBOTIS e-manual (docs/en/dxl/ax/ax-12a.md, docs/en/dxl/protocol1.md and the
// control-table includes). Where the manual is silent the simulator makes a choice, listed here so
// that callers know which behaviours are documented and which are ours:
//   * Writes are all-or-nothing. A WRITE, REG_WRITE or SYNC_WRITE slice that touches a read-only or
//     reserved address, runs past address 49, puts a register outside its documented range, or touches
//     EEPROM (addresses 0..23) while Lock is 1 changes nothing and sets DXL_ERR_RANGE. A Goal Position
//     outside [CW Angle Limit, CCW Angle Limit] in joint mode changes nothing and sets
//     DXL_ERR_ANGLE_LIMIT (the manual names the bit, not whether the goal is kept; we keep the old one).
//   * Malformed parameter counts (READ without exactly 2 parameters, WRITE without data, a unicast
//     SYNC_WRITE, an ACTION with nothing registered, any undefined instruction including BULK_READ,
//     which the AX-12A manual does not list) set DXL_ERR_INSTRUCTION. A READ of 0 bytes or past address
//     49 is a Range error and returns no data.
//   * A SYNC_WRITE whose size is not a whole number of {ID, L data bytes} blocks is ignored by every
//     servo; a servo listed twice takes its first block.
//   * A packet with a bad checksum is not executed; the addressed servo answers with DXL_ERR_CHECKSUM
//     (subject to the Status Return Level of the instruction byte it received).
//   * The status packet carries the ID the instruction was addressed to, and the Status Return Level
//     and Return Delay Time in force when the packet arrived, so a WRITE that changes ID, level or
//     delay is still answered the old way (the 2006 AX-12 User's Manual, Example 14, shows exactly this
//     for level 0).
//   * Writing Goal Position turns Torque Enable on. This is how AX-12 servos behave in practice but
//     the e-manual does not state it (UNCONFIRMED by the manual).
//   * Lock can only be cleared by power_cycle(); writing 0 to a set Lock is a Range error.
//   * Moving Speed above 1023 is a Range error in joint mode; 0..2047 is accepted in wheel mode
//     (CW and CCW limits both 0), where the horn is not simulated at all.
//   * On its own (no physics), the horn slews at constant speed and stops exactly on the goal; Present
//     Load stays 0 and compliance margins, slopes and Punch are stored but do not shape the motion.
//     Overload can only be injected (Ax12Fault).
//   * Under a physics simulation (host/physics), the simulation calls drive() for the motor command and
//     set_horn() with where the horn is: Present Position, Speed, Load and Moving then come from the
//     physics, and step() leaves the horn alone. The controller law is in drive(); see ax12_drive.hpp.
//   * RESET restores the factory EEPROM including ID 1 (two servos reset on one bus then collide).
//   * Baud Rate is stored only; the simulator talks at whatever rate the byte stream arrives.
#ifndef GAIT_SIMBUS_AX12_HPP
#define GAIT_SIMBUS_AX12_HPP

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "gait/dxl.h"
#include "gait/simbus/ax12_drive.hpp"

namespace gait::simbus {

// Factory values of the AX-12A control table (e-manual ax-12a.md, "Initial Value" columns).
namespace ax12_default {
inline constexpr std::uint8_t kId = 1;
inline constexpr std::uint8_t kBaudRate = 1;  // 1 = 1 Mbps; bps = 2'000'000 / (value + 1)
inline constexpr std::uint8_t kReturnDelay = 250;  // 2 us units: 500 us
inline constexpr std::uint16_t kCwAngleLimit = 0;
inline constexpr std::uint16_t kCcwAngleLimit = AX12A_POSITION_MAX;
inline constexpr std::uint8_t kTemperatureLimitCelsius = 70;
inline constexpr std::uint8_t kMinVoltageLimitDecivolts = 60;
inline constexpr std::uint8_t kMaxVoltageLimitDecivolts = 140;
inline constexpr std::uint16_t kMaxTorque = 1023;  // 0.1 % units of the stall torque
inline constexpr std::uint8_t kStatusReturnLevel = 2;
// 36 in the manual: overheating and overload raise the alarm LED and shut the torque off.
inline constexpr std::uint8_t kAlarm = DXL_ERR_OVERHEATING | DXL_ERR_OVERLOAD;
inline constexpr std::uint8_t kComplianceMargin = 1;
inline constexpr std::uint8_t kComplianceSlope = 32;
inline constexpr std::uint16_t kPunch = 32;
// The e-manual leaves the firmware version blank; this is what the simulated servos report. Tools must
// not depend on it.
inline constexpr std::uint8_t kFirmwareVersion = 24;
}  // namespace ax12_default

// Physical constants of the AX-12A used by the motion model (e-manual ax-12a.md, Specifications).
namespace ax12_physics {
inline constexpr double kNoLoadSpeedRpm = 59.0;             // at the reference voltage below
inline constexpr double kNoLoadSpeedReferenceDecivolts = 120.0;  // 12 V
inline constexpr double kMovingSpeedRpmPerUnit = 0.111;     // Moving Speed / Present Speed, joint mode
inline constexpr double kDegreesPerRevolution = 360.0;
inline constexpr double kSecondsPerMinute = 60.0;
inline constexpr std::uint32_t kReturnDelayMicrosecondsPerUnit = 2;
// Bit 10 of Present Speed / Present Load: set = clockwise (position decreasing).
inline constexpr std::uint16_t kDirectionBitCw = 1u << 10;
// The recommended supply (e-manual: 11.1 V), which is also the Bioloid Premium's 3-cell LiPo.
inline constexpr std::uint8_t kSupplyDecivolts = 111;
// The model has no thermal dynamics; a fresh servo sits at room temperature.
inline constexpr std::uint8_t kAmbientTemperatureCelsius = 25;
}  // namespace ax12_physics

// Status Return Level (address 16): which instructions are answered.
enum class StatusReturnLevel : std::uint8_t {
  kPingOnly = 0,
  kPingAndRead = 1,
  kAll = 2,
};

// Faults a test can inject into one servo.
struct Ax12Fault {
  // OR-ed into the error byte of every status packet and treated like a standing hardware condition,
  // so Alarm LED / Alarm Shutdown react to them (e.g. DXL_ERR_OVERLOAD, which the model cannot produce).
  std::uint8_t error_bits = 0;
  // Unplugged: the servo neither executes instructions nor answers.
  bool absent = false;
  // Every status packet goes out with a wrong checksum byte (the controller must detect it).
  bool corrupt_reply_checksum = false;
  // Non-zero: every status packet goes out with this value in place of its LEN byte (the rest, checksum
  // included, as for the true length), e.g. a bit flipped on the wire.
  std::uint8_t corrupt_reply_length = 0;
  // A write that covers Torque Limit is carried out and answered as usual, but leaves Torque Limit as it
  // was (e.g. a servo that missed the write): the controller sees it only by reading the limit back.
  bool ignore_torque_limit_writes = false;
};

// A status packet as it leaves the servo.
struct StatusPacket {
  std::uint8_t id = 0;
  // Return Delay Time: how long after the end of the instruction packet the servo starts to send.
  std::uint32_t return_delay_us = 0;
  std::vector<std::uint8_t> bytes;
};

// What one instruction packet did to a servo.
struct Reception {
  std::optional<StatusPacket> status;  // empty: the servo stays silent
  bool goal_position_written = false;  // Goal Position was (re)written, even with the same value
};

class Ax12 {
 public:
  // A servo as it powers up with factory EEPROM, except for its ID. present_position is where the horn
  // happens to be (the simulator cannot know; centre by default).
  explicit Ax12(std::uint8_t id, std::uint16_t present_position = AX12A_POSITION_CENTER);

  // Offers one framed packet from the bus; every servo sees every packet, as on the wire. The servo
  // acts only if the packet is addressed to it or broadcast. checksum_ok = false means the frame
  // arrived whole but with a bad checksum: it is not executed, and the addressed servo reports it.
  Reception receive(const dxl_packet_t& packet, bool checksum_ok);

  // The motor command the servo's controller gives for a horn at horn_units (fractional servo units, as
  // the physics has it): what its control table (Torque Enable, Torque Limit, compliance, Punch, Goal
  // Position) makes of the position its sensor reads. See ax12_drive.hpp.
  Ax12Drive drive(double horn_units) const;
  // Where the physics has put the horn (servo units, units per second) and the drive it ran on: sets
  // Present Position (quantised), Present Speed, Present Load (the drive's duty) and Moving, and hands the
  // horn to the physics for good: step() no longer moves it.
  void set_horn(double horn_units, double speed_units_per_s, const Ax12Drive& drive);
  bool horn_under_physics() const { return horn_under_physics_; }

  // Advances the horn by dt_us of simulated time: it moves toward Goal Position at Moving Speed (0 = as
  // fast as it can), capped by the no-load speed at the present voltage, while torque is on.
  void step(std::uint32_t dt_us);

  // Power off and on: EEPROM keeps its values, RAM returns to its power-up state (Torque Limit from Max
  // Torque, Goal Position = Present Position, Lock cleared).
  void power_cycle();

  // --- control table, as the controller would read it ---
  std::uint8_t id() const { return table_[AX_ID]; }
  std::uint8_t read_byte(std::uint8_t address) const;
  std::uint16_t read_word(std::uint8_t address) const;  // little-endian pair at address, address + 1
  const std::array<std::uint8_t, AX_CONTROL_TABLE_BYTES>& control_table() const { return table_; }
  std::uint16_t goal_position() const { return read_word(AX_GOAL_POSITION); }
  std::uint16_t present_position() const { return read_word(AX_PRESENT_POSITION); }
  bool torque_enabled() const { return table_[AX_TORQUE_ENABLE] != 0; }
  bool moving() const { return table_[AX_MOVING] != 0; }
  std::uint32_t return_delay_us() const;
  StatusReturnLevel status_return_level() const;

  // Error bits that hold regardless of the instruction: input voltage, overheating, injected faults.
  std::uint8_t standing_errors() const;
  // Alarm LED blinks while an error listed in Alarm LED (17) is present.
  bool alarm_led_blinking() const { return alarm_led_blinking_; }

  // --- the servo's environment, set by tests ---
  void set_present_voltage_decivolts(std::uint8_t voltage_dv);
  void set_present_temperature_celsius(std::uint8_t temperature_c);
  // Back-drives the horn (by hand, or by an external force). With torque off the goal follows, as
  // ROBOTIS support observed on an RX-28, so that enabling torque does not make the horn jump.
  void set_present_position(std::uint16_t position);
  void set_fault(const Ax12Fault& fault) { fault_ = fault; }
  const Ax12Fault& fault() const { return fault_; }

 private:
  struct WriteOutcome {
    std::uint8_t error_bits = 0;
    bool goal_position_written = false;
  };
  // What executing one checksum-valid instruction did.
  struct Execution {
    std::uint8_t error_bits = 0;
    // False for a SYNC_WRITE that does not list this servo: it leaves the servo's error state alone.
    bool involved = true;
    bool goal_position_written = false;
    std::vector<std::uint8_t> reply_params;
  };

  void load_factory_eeprom(std::uint8_t id);
  void load_power_up_ram();
  // Checks a write of data[0..count) at start; on success, also returns the table it would produce.
  std::uint8_t check_write(std::uint8_t start, const std::uint8_t* data, std::size_t count,
                           std::array<std::uint8_t, AX_CONTROL_TABLE_BYTES>& candidate) const;
  WriteOutcome apply_write(std::uint8_t start, const std::uint8_t* data, std::size_t count);
  Execution execute(const dxl_packet_t& packet);
  // Alarm LED / Alarm Shutdown reaction to the errors of the moment.
  void raise_alarms(std::uint8_t error_bits);
  bool joint_mode() const;
  void write_word(std::uint8_t address, std::uint16_t value);
  std::vector<std::uint8_t> encode_status(std::uint8_t id, std::uint8_t error_bits,
                                          const std::vector<std::uint8_t>& params) const;

  std::array<std::uint8_t, AX_CONTROL_TABLE_BYTES> table_{};
  // The servo's surroundings, which the control table only reports (Present Voltage / Temperature).
  std::uint8_t supply_voltage_dv_ = ax12_physics::kSupplyDecivolts;
  std::uint8_t temperature_c_ = ax12_physics::kAmbientTemperatureCelsius;
  // The horn position with sub-unit resolution, so that slow speeds and short steps still move it.
  double position_units_ = AX12A_POSITION_CENTER;
  // REG_WRITE holds one pending write (start address + data) until ACTION.
  std::vector<std::uint8_t> registered_write_;
  // Errors of the last instruction that concerned this servo: they keep the alarms raised (and Torque
  // Limit at 0 under Alarm Shutdown) until the next such instruction, e.g. a fresh Torque Limit write.
  std::uint8_t last_instruction_errors_ = 0;
  bool alarm_led_blinking_ = false;
  bool horn_under_physics_ = false;
  Ax12Fault fault_;
};

}  // namespace gait::simbus

#endif
