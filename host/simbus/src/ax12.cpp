#include "gait/simbus/ax12.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>
#include <string>

namespace gait::simbus {
namespace {

enum class Access : std::uint8_t { kReadOnly, kReadWrite };

// One named register of the control table; addresses not covered by a spec are reserved.
struct RegisterSpec {
  std::uint8_t address;
  std::uint8_t size_bytes;
  Access access;
  std::uint16_t min_value;  // for writable registers: the documented range of values
  std::uint16_t max_value;
};

constexpr std::uint8_t kByte = 1;
constexpr std::uint8_t kWord = 2;
// Documented value ranges (e-manual control-table includes).
constexpr std::uint16_t kByteMax = 0xFF;
constexpr std::uint16_t kTenBitMax = AX12A_POSITION_MAX;  // positions, torques, speeds, punch
constexpr std::uint16_t kSettingByteMax = 254;            // Baud Rate, Return Delay Time: 0..254
constexpr std::uint16_t kTemperatureLimitMaxCelsius = 100;
constexpr std::uint16_t kVoltageLimitMinDecivolts = 50;
constexpr std::uint16_t kVoltageLimitMaxDecivolts = 160;
constexpr std::uint16_t kStatusReturnLevelMax = static_cast<std::uint16_t>(StatusReturnLevel::kAll);
constexpr std::uint16_t kFlagMax = 1;  // Torque Enable, LED, Lock
constexpr std::uint16_t kPunchMin = 0x20;  // "Can choose values from 0x20 to 0x3FF"
constexpr std::uint16_t kWheelModeSpeedMax = 2047;  // bit 10 is the direction in wheel mode
constexpr std::size_t kLengthByte = 3;  // FF FF ID LEN ...

// Every error bit the protocol defines; bit 7 is always 0 on the wire.
constexpr std::uint8_t kAllErrorBits = DXL_ERR_INPUT_VOLTAGE | DXL_ERR_ANGLE_LIMIT | DXL_ERR_OVERHEATING |
                                       DXL_ERR_RANGE | DXL_ERR_CHECKSUM | DXL_ERR_OVERLOAD |
                                       DXL_ERR_INSTRUCTION;
constexpr std::uint16_t kAlarmMaskMax = kAllErrorBits;

constexpr RegisterSpec kRegisters[] = {
    {AX_MODEL_NUMBER, kWord, Access::kReadOnly, 0, 0},
    {AX_FIRMWARE_VERSION, kByte, Access::kReadOnly, 0, 0},
    {AX_ID, kByte, Access::kReadWrite, 0, DXL_ID_MAX},
    {AX_BAUD_RATE, kByte, Access::kReadWrite, 0, kSettingByteMax},
    {AX_RETURN_DELAY_TIME, kByte, Access::kReadWrite, 0, kSettingByteMax},
    {AX_CW_ANGLE_LIMIT, kWord, Access::kReadWrite, 0, kTenBitMax},
    {AX_CCW_ANGLE_LIMIT, kWord, Access::kReadWrite, 0, kTenBitMax},
    {AX_TEMPERATURE_LIMIT, kByte, Access::kReadWrite, 0, kTemperatureLimitMaxCelsius},
    {AX_MIN_VOLTAGE_LIMIT, kByte, Access::kReadWrite, kVoltageLimitMinDecivolts, kVoltageLimitMaxDecivolts},
    {AX_MAX_VOLTAGE_LIMIT, kByte, Access::kReadWrite, kVoltageLimitMinDecivolts, kVoltageLimitMaxDecivolts},
    {AX_MAX_TORQUE, kWord, Access::kReadWrite, 0, kTenBitMax},
    {AX_STATUS_RETURN_LEVEL, kByte, Access::kReadWrite, 0, kStatusReturnLevelMax},
    {AX_ALARM_LED, kByte, Access::kReadWrite, 0, kAlarmMaskMax},
    {AX_ALARM_SHUTDOWN, kByte, Access::kReadWrite, 0, kAlarmMaskMax},
    {AX_TORQUE_ENABLE, kByte, Access::kReadWrite, 0, kFlagMax},
    {AX_LED, kByte, Access::kReadWrite, 0, kFlagMax},
    {AX_CW_COMPLIANCE_MARGIN, kByte, Access::kReadWrite, 0, kByteMax},
    {AX_CCW_COMPLIANCE_MARGIN, kByte, Access::kReadWrite, 0, kByteMax},
    {AX_CW_COMPLIANCE_SLOPE, kByte, Access::kReadWrite, 0, kByteMax},
    {AX_CCW_COMPLIANCE_SLOPE, kByte, Access::kReadWrite, 0, kByteMax},
    {AX_GOAL_POSITION, kWord, Access::kReadWrite, 0, kTenBitMax},
    {AX_MOVING_SPEED, kWord, Access::kReadWrite, 0, kTenBitMax},  // wheel mode: see check_write
    {AX_TORQUE_LIMIT, kWord, Access::kReadWrite, 0, kTenBitMax},
    {AX_PRESENT_POSITION, kWord, Access::kReadOnly, 0, 0},
    {AX_PRESENT_SPEED, kWord, Access::kReadOnly, 0, 0},
    {AX_PRESENT_LOAD, kWord, Access::kReadOnly, 0, 0},
    {AX_PRESENT_VOLTAGE, kByte, Access::kReadOnly, 0, 0},
    {AX_PRESENT_TEMPERATURE, kByte, Access::kReadOnly, 0, 0},
    {AX_REGISTERED, kByte, Access::kReadOnly, 0, 0},
    {AX_MOVING, kByte, Access::kReadOnly, 0, 0},
    {AX_LOCK, kByte, Access::kReadWrite, 0, kFlagMax},
    {AX_PUNCH, kWord, Access::kReadWrite, kPunchMin, kTenBitMax},
};

// The spec table must be sorted, non-overlapping and inside the 50-byte table, or lookups go wrong.
constexpr bool register_specs_are_consistent() {
  unsigned next_free = 0;
  for (const RegisterSpec& spec : kRegisters) {
    if (spec.address < next_free) return false;
    next_free = spec.address + spec.size_bytes;
  }
  return next_free == AX_CONTROL_TABLE_BYTES;
}
static_assert(register_specs_are_consistent(), "AX-12A register specs must tile addresses 0..49 in order");
static_assert(ax12_default::kAlarm == 36, "e-manual default of Alarm LED / Alarm Shutdown");

const RegisterSpec* register_containing(unsigned address) {
  for (const RegisterSpec& spec : kRegisters) {
    if (address >= spec.address && address < unsigned{spec.address} + spec.size_bytes) return &spec;
  }
  return nullptr;
}

std::uint16_t word_at(const std::array<std::uint8_t, AX_CONTROL_TABLE_BYTES>& table, unsigned address) {
  return dxl_word(table[address], table[address + 1]);
}

std::uint16_t value_of(const std::array<std::uint8_t, AX_CONTROL_TABLE_BYTES>& table, const RegisterSpec& spec) {
  return spec.size_bytes == kWord ? word_at(table, spec.address) : table[spec.address];
}

bool is_wheel_mode(const std::array<std::uint8_t, AX_CONTROL_TABLE_BYTES>& table) {
  return word_at(table, AX_CW_ANGLE_LIMIT) == 0 && word_at(table, AX_CCW_ANGLE_LIMIT) == 0;
}

bool overlaps(unsigned start, std::size_t count, unsigned address, unsigned size_bytes) {
  return start < address + size_bytes && address < start + count;
}

// Status Return Level rule (e-manual control_table_status_return_lv.md); PING is always answered.
bool answers(StatusReturnLevel level, std::uint8_t instruction) {
  if (instruction == DXL_INST_PING) return true;
  switch (level) {
    case StatusReturnLevel::kPingOnly:
      return false;
    case StatusReturnLevel::kPingAndRead:
      return instruction == DXL_INST_READ;
    case StatusReturnLevel::kAll:
      return true;
  }
  return true;
}

constexpr double kMicrosecondsPerSecond = 1e6;
constexpr double kPositionUnitsPerDegree = AX12A_POSITION_MAX / AX12A_RANGE_DEG;
constexpr double kDecivoltsPerVolt = 10.0;

}  // namespace

Ax12::Ax12(std::uint8_t id, std::uint16_t present_position) {
  if (id > DXL_ID_MAX) throw std::invalid_argument("AX-12A ID " + std::to_string(id) + " is above 253");
  position_units_ = std::min<std::uint16_t>(present_position, AX12A_POSITION_MAX);
  load_factory_eeprom(id);
  load_power_up_ram();
}

void Ax12::load_factory_eeprom(std::uint8_t id) {
  std::fill(table_.begin(), table_.begin() + AX_TORQUE_ENABLE, std::uint8_t{0});
  write_word(AX_MODEL_NUMBER, AX12A_MODEL_NUMBER);
  table_[AX_FIRMWARE_VERSION] = ax12_default::kFirmwareVersion;
  table_[AX_ID] = id;
  table_[AX_BAUD_RATE] = ax12_default::kBaudRate;
  table_[AX_RETURN_DELAY_TIME] = ax12_default::kReturnDelay;
  write_word(AX_CW_ANGLE_LIMIT, ax12_default::kCwAngleLimit);
  write_word(AX_CCW_ANGLE_LIMIT, ax12_default::kCcwAngleLimit);
  table_[AX_TEMPERATURE_LIMIT] = ax12_default::kTemperatureLimitCelsius;
  table_[AX_MIN_VOLTAGE_LIMIT] = ax12_default::kMinVoltageLimitDecivolts;
  table_[AX_MAX_VOLTAGE_LIMIT] = ax12_default::kMaxVoltageLimitDecivolts;
  write_word(AX_MAX_TORQUE, ax12_default::kMaxTorque);
  table_[AX_STATUS_RETURN_LEVEL] = ax12_default::kStatusReturnLevel;
  table_[AX_ALARM_LED] = ax12_default::kAlarm;
  table_[AX_ALARM_SHUTDOWN] = ax12_default::kAlarm;
}

void Ax12::load_power_up_ram() {
  std::fill(table_.begin() + AX_TORQUE_ENABLE, table_.end(), std::uint8_t{0});
  const auto position = static_cast<std::uint16_t>(std::lround(position_units_));
  table_[AX_CW_COMPLIANCE_MARGIN] = ax12_default::kComplianceMargin;
  table_[AX_CCW_COMPLIANCE_MARGIN] = ax12_default::kComplianceMargin;
  table_[AX_CW_COMPLIANCE_SLOPE] = ax12_default::kComplianceSlope;
  table_[AX_CCW_COMPLIANCE_SLOPE] = ax12_default::kComplianceSlope;
  // Goal = present, so that enabling torque holds the horn where it is instead of jumping.
  write_word(AX_GOAL_POSITION, position);
  write_word(AX_TORQUE_LIMIT, read_word(AX_MAX_TORQUE));
  write_word(AX_PRESENT_POSITION, position);
  // Sensor readings survive: they describe the world, not the servo's memory.
  table_[AX_PRESENT_VOLTAGE] = supply_voltage_dv_;
  table_[AX_PRESENT_TEMPERATURE] = temperature_c_;
  write_word(AX_PUNCH, ax12_default::kPunch);
  registered_write_.clear();
  last_instruction_errors_ = 0;
  alarm_led_blinking_ = false;
}

void Ax12::power_cycle() { load_power_up_ram(); }

std::uint8_t Ax12::read_byte(std::uint8_t address) const {
  if (address >= AX_CONTROL_TABLE_BYTES) throw std::out_of_range("AX-12A address " + std::to_string(address));
  return table_[address];
}

std::uint16_t Ax12::read_word(std::uint8_t address) const {
  if (address + 1u >= AX_CONTROL_TABLE_BYTES) throw std::out_of_range("AX-12A address " + std::to_string(address));
  return word_at(table_, address);
}

void Ax12::write_word(std::uint8_t address, std::uint16_t value) {
  table_[address] = dxl_lo(value);
  table_[address + 1u] = dxl_hi(value);
}

std::uint32_t Ax12::return_delay_us() const {
  return std::uint32_t{table_[AX_RETURN_DELAY_TIME]} * ax12_physics::kReturnDelayMicrosecondsPerUnit;
}

StatusReturnLevel Ax12::status_return_level() const {
  return static_cast<StatusReturnLevel>(table_[AX_STATUS_RETURN_LEVEL]);
}

bool Ax12::joint_mode() const { return !is_wheel_mode(table_); }

std::uint8_t Ax12::standing_errors() const {
  std::uint8_t bits = fault_.error_bits & kAllErrorBits;
  const std::uint8_t voltage_dv = table_[AX_PRESENT_VOLTAGE];
  if (voltage_dv < table_[AX_MIN_VOLTAGE_LIMIT] || voltage_dv > table_[AX_MAX_VOLTAGE_LIMIT]) {
    bits |= DXL_ERR_INPUT_VOLTAGE;
  }
  if (table_[AX_PRESENT_TEMPERATURE] > table_[AX_TEMPERATURE_LIMIT]) bits |= DXL_ERR_OVERHEATING;
  return bits;
}

void Ax12::raise_alarms(std::uint8_t error_bits) {
  alarm_led_blinking_ = (error_bits & table_[AX_ALARM_LED]) != 0;
  // Alarm Shutdown cuts the output by zeroing Torque Limit; the controller must write a non-zero
  // Torque Limit once the cause is gone (e-manual control_table_torque_limit.md).
  if ((error_bits & table_[AX_ALARM_SHUTDOWN]) != 0) write_word(AX_TORQUE_LIMIT, 0);
}

void Ax12::set_present_voltage_decivolts(std::uint8_t voltage_dv) {
  supply_voltage_dv_ = voltage_dv;
  table_[AX_PRESENT_VOLTAGE] = voltage_dv;
}

void Ax12::set_present_temperature_celsius(std::uint8_t temperature_c) {
  temperature_c_ = temperature_c;
  table_[AX_PRESENT_TEMPERATURE] = temperature_c;
}

void Ax12::set_present_position(std::uint16_t position) {
  position = std::min<std::uint16_t>(position, AX12A_POSITION_MAX);
  position_units_ = position;
  write_word(AX_PRESENT_POSITION, position);
  if (!torque_enabled()) write_word(AX_GOAL_POSITION, position);
}

std::uint8_t Ax12::check_write(std::uint8_t start, const std::uint8_t* data, std::size_t count,
                               std::array<std::uint8_t, AX_CONTROL_TABLE_BYTES>& candidate) const {
  if (std::size_t{start} + count > AX_CONTROL_TABLE_BYTES) return DXL_ERR_RANGE;
  candidate = table_;
  for (std::size_t i = 0; i < count; ++i) {
    const unsigned address = start + static_cast<unsigned>(i);
    const RegisterSpec* spec = register_containing(address);
    if (spec == nullptr || spec->access == Access::kReadOnly) return DXL_ERR_RANGE;
    candidate[address] = data[i];
  }
  const bool locked = table_[AX_LOCK] != 0;
  if (locked && start < AX_TORQUE_ENABLE) return DXL_ERR_RANGE;
  if (locked && candidate[AX_LOCK] == 0) return DXL_ERR_RANGE;

  // A register half-covered by the write is checked with its other byte as it stands.
  for (const RegisterSpec& spec : kRegisters) {
    if (spec.access == Access::kReadOnly || !overlaps(start, count, spec.address, spec.size_bytes)) continue;
    std::uint16_t max_value = spec.max_value;
    if (spec.address == AX_MOVING_SPEED && is_wheel_mode(candidate)) max_value = kWheelModeSpeedMax;
    const std::uint16_t value = value_of(candidate, spec);
    if (value < spec.min_value || value > max_value) return DXL_ERR_RANGE;
  }

  if (overlaps(start, count, AX_GOAL_POSITION, kWord) && !is_wheel_mode(candidate)) {
    const std::uint16_t goal = word_at(candidate, AX_GOAL_POSITION);
    if (goal < word_at(candidate, AX_CW_ANGLE_LIMIT) || goal > word_at(candidate, AX_CCW_ANGLE_LIMIT)) {
      return DXL_ERR_ANGLE_LIMIT;
    }
  }
  return 0;
}

Ax12::WriteOutcome Ax12::apply_write(std::uint8_t start, const std::uint8_t* data, std::size_t count) {
  std::array<std::uint8_t, AX_CONTROL_TABLE_BYTES> candidate{};
  WriteOutcome outcome;
  outcome.error_bits = check_write(start, data, count, candidate);
  if (outcome.error_bits != 0) return outcome;
  if (fault_.ignore_torque_limit_writes) {
    candidate[AX_TORQUE_LIMIT] = table_[AX_TORQUE_LIMIT];
    candidate[AX_TORQUE_LIMIT + 1] = table_[AX_TORQUE_LIMIT + 1];
  }
  table_ = candidate;
  if (overlaps(start, count, AX_GOAL_POSITION, kWord)) {
    outcome.goal_position_written = true;
    table_[AX_TORQUE_ENABLE] = 1;  // see the header: a goal write switches the torque on
  }
  return outcome;
}

Ax12::Execution Ax12::execute(const dxl_packet_t& packet) {
  Execution result;
  const std::uint8_t* params = packet.params;
  const std::size_t param_count = packet.param_count;
  switch (packet.inst_or_error) {
    case DXL_INST_PING:
      break;
    case DXL_INST_READ: {
      if (param_count != 2) {
        result.error_bits = DXL_ERR_INSTRUCTION;
        break;
      }
      const std::size_t start = params[0];
      const std::size_t length = params[1];
      if (length == 0 || start + length > AX_CONTROL_TABLE_BYTES) {
        result.error_bits = DXL_ERR_RANGE;
        break;
      }
      result.reply_params.assign(table_.begin() + static_cast<std::ptrdiff_t>(start),
                                 table_.begin() + static_cast<std::ptrdiff_t>(start + length));
      break;
    }
    case DXL_INST_WRITE: {
      if (param_count < 2) {
        result.error_bits = DXL_ERR_INSTRUCTION;
        break;
      }
      const WriteOutcome outcome = apply_write(params[0], params + 1, param_count - 1);
      result.error_bits = outcome.error_bits;
      result.goal_position_written = outcome.goal_position_written;
      break;
    }
    case DXL_INST_REG_WRITE: {
      if (param_count < 2) {
        result.error_bits = DXL_ERR_INSTRUCTION;
        break;
      }
      // Checked now so that the REG_WRITE's own status packet reports a bad write; checked again at
      // ACTION, since the table may have changed in between.
      std::array<std::uint8_t, AX_CONTROL_TABLE_BYTES> candidate{};
      result.error_bits = check_write(params[0], params + 1, param_count - 1, candidate);
      if (result.error_bits == 0) {
        registered_write_.assign(params, params + param_count);
        table_[AX_REGISTERED] = 1;
      }
      break;
    }
    case DXL_INST_ACTION: {
      if (table_[AX_REGISTERED] == 0) {
        result.error_bits = DXL_ERR_INSTRUCTION;
        break;
      }
      const WriteOutcome outcome =
          apply_write(registered_write_[0], registered_write_.data() + 1, registered_write_.size() - 1);
      registered_write_.clear();
      table_[AX_REGISTERED] = 0;
      result.error_bits = outcome.error_bits;
      result.goal_position_written = outcome.goal_position_written;
      break;
    }
    case DXL_INST_RESET:
      // Factory reset also restores ID 1: a Bioloid with two servos reset ends up with an ID clash.
      load_factory_eeprom(ax12_default::kId);
      load_power_up_ram();
      break;
    case DXL_INST_SYNC_WRITE: {
      if (packet.id != DXL_BROADCAST_ID) {
        result.error_bits = DXL_ERR_INSTRUCTION;
        break;
      }
      // Parameters: start address, data length L, then {id, d1..dL} per servo. A frame whose size does
      // not fit that layout is dropped by every servo; nobody answers a broadcast to say so.
      result.involved = false;
      if (param_count < 2) break;
      const std::size_t data_length = params[1];
      const std::size_t block_bytes = data_length + 1;
      if (data_length == 0 || (param_count - 2) % block_bytes != 0) break;
      for (std::size_t block = 2; block < param_count; block += block_bytes) {
        if (params[block] != id()) continue;
        const WriteOutcome outcome = apply_write(params[0], params + block + 1, data_length);
        result.involved = true;
        result.error_bits = outcome.error_bits;
        result.goal_position_written = outcome.goal_position_written;
        break;  // only the first block with this servo's ID counts
      }
      break;
    }
    default:
      result.error_bits = DXL_ERR_INSTRUCTION;
      break;
  }
  return result;
}

std::vector<std::uint8_t> Ax12::encode_status(std::uint8_t id, std::uint8_t error_bits,
                                              const std::vector<std::uint8_t>& params) const {
  std::vector<std::uint8_t> bytes(DXL_OVERHEAD_BYTES + params.size());
  const std::size_t written = dxl_encode(bytes.data(), bytes.size(), id, error_bits, params.data(), params.size());
  assert(written == bytes.size() && "a status packet of at most 50 data bytes always fits");
  (void)written;
  // The complement of a byte never equals the byte, so the checksum is guaranteed wrong.
  if (fault_.corrupt_reply_checksum) bytes.back() = static_cast<std::uint8_t>(~bytes.back());
  if (fault_.corrupt_reply_length != 0) bytes[kLengthByte] = fault_.corrupt_reply_length;
  return bytes;
}

Reception Ax12::receive(const dxl_packet_t& packet, bool checksum_ok) {
  Reception reception;
  if (fault_.absent) return reception;
  const bool broadcast = packet.id == DXL_BROADCAST_ID;
  if (!broadcast && packet.id != id()) return reception;

  // The reply follows the settings in force when the packet arrived (see the header).
  const std::uint8_t reply_id = packet.id;
  const StatusReturnLevel level = status_return_level();
  const std::uint32_t delay_us = return_delay_us();

  Execution execution;
  if (checksum_ok) {
    execution = execute(packet);
  } else {
    execution.error_bits = DXL_ERR_CHECKSUM;
  }
  if (execution.involved) last_instruction_errors_ = execution.error_bits;
  const std::uint8_t error_bits = static_cast<std::uint8_t>(execution.error_bits | standing_errors());
  raise_alarms(error_bits);

  reception.goal_position_written = execution.goal_position_written;
  if (!broadcast && answers(level, packet.inst_or_error)) {
    reception.status = StatusPacket{reply_id, delay_us, encode_status(reply_id, error_bits, execution.reply_params)};
  }
  return reception;
}

Ax12Drive Ax12::drive(double horn_units) const {
  Ax12Drive command;
  command.supply_volts = supply_voltage_dv_ / kDecivoltsPerVolt;
  const double torque_limit = read_word(AX_TORQUE_LIMIT) / static_cast<double>(kTenBitMax);
  command.powered = torque_enabled() && torque_limit > 0.0 && joint_mode();
  if (!command.powered) return command;
  // The controller sees its 10-bit sensor, not the horn itself.
  const double sensed = std::clamp(std::round(horn_units), 0.0, static_cast<double>(AX12A_POSITION_MAX));
  const double error_units = goal_position() - sensed;
  // Counter-clockwise (position increasing) errors use the CCW margin and slope, clockwise the CW ones.
  const bool ccw = error_units > 0;
  const double margin = table_[ccw ? AX_CCW_COMPLIANCE_MARGIN : AX_CW_COMPLIANCE_MARGIN];
  const double slope = std::max<double>(1.0, table_[ccw ? AX_CCW_COMPLIANCE_SLOPE : AX_CW_COMPLIANCE_SLOPE]);
  if (std::abs(error_units) <= margin) return command;  // brake: duty 0
  const double punch = read_word(AX_PUNCH) / static_cast<double>(kTenBitMax);
  const double magnitude = std::min(torque_limit, std::max(punch, std::abs(error_units) / slope));
  command.duty = std::copysign(magnitude, error_units);
  return command;
}

void Ax12::set_horn(double horn_units, double speed_units_per_s, const Ax12Drive& drive) {
  horn_under_physics_ = true;
  position_units_ = std::clamp(horn_units, 0.0, static_cast<double>(AX12A_POSITION_MAX));
  const auto position = static_cast<std::uint16_t>(std::lround(position_units_));
  write_word(AX_PRESENT_POSITION, position);
  if (!torque_enabled()) write_word(AX_GOAL_POSITION, position);
  // Present Speed: 0.111 rpm per unit, bit 10 set for clockwise.
  const double rpm = std::abs(speed_units_per_s) / kPositionUnitsPerDegree / ax12_physics::kDegreesPerRevolution *
                     ax12_physics::kSecondsPerMinute;
  auto speed = static_cast<std::uint16_t>(
      std::min<long>(std::lround(rpm / ax12_physics::kMovingSpeedRpmPerUnit), kTenBitMax));
  if (speed_units_per_s < 0 && speed != 0) speed = static_cast<std::uint16_t>(speed | ax12_physics::kDirectionBitCw);
  write_word(AX_PRESENT_SPEED, speed);
  auto load = static_cast<std::uint16_t>(std::min<long>(std::lround(std::abs(drive.duty) * kTenBitMax), kTenBitMax));
  if (drive.duty < 0 && load != 0) load = static_cast<std::uint16_t>(load | ax12_physics::kDirectionBitCw);
  write_word(AX_PRESENT_LOAD, load);
  // Moving: the servo is still working toward its goal (outside its margin) or the horn still turns.
  const double margin = std::max(table_[AX_CW_COMPLIANCE_MARGIN], table_[AX_CCW_COMPLIANCE_MARGIN]);
  table_[AX_MOVING] = drive.powered && (std::abs(goal_position() - position) > margin || speed != 0) ? 1 : 0;
}

void Ax12::step(std::uint32_t dt_us) {
  raise_alarms(static_cast<std::uint8_t>(standing_errors() | last_instruction_errors_));
  if (horn_under_physics_) return;

  std::uint16_t present_speed = 0;
  const bool driven = torque_enabled() && read_word(AX_TORQUE_LIMIT) > 0 && joint_mode();
  if (driven) {
    // No-load speed of a DC motor scales with its supply voltage; 59 rpm is the 12 V figure.
    const double max_rpm =
        ax12_physics::kNoLoadSpeedRpm * table_[AX_PRESENT_VOLTAGE] / ax12_physics::kNoLoadSpeedReferenceDecivolts;
    const std::uint16_t moving_speed = read_word(AX_MOVING_SPEED);
    // Moving Speed 0 means "no speed control": as fast as the motor goes.
    const double rpm =
        moving_speed == 0 ? max_rpm : std::min(moving_speed * ax12_physics::kMovingSpeedRpmPerUnit, max_rpm);
    const double units_per_second = rpm * ax12_physics::kDegreesPerRevolution / ax12_physics::kSecondsPerMinute *
                                    kPositionUnitsPerDegree;
    const double max_step_units = units_per_second * dt_us / kMicrosecondsPerSecond;
    const double error_units = goal_position() - position_units_;
    if (std::abs(error_units) <= max_step_units) {
      position_units_ = goal_position();
    } else {
      position_units_ += std::copysign(max_step_units, error_units);
      const auto speed_units = static_cast<std::uint16_t>(
          std::min<long>(std::lround(rpm / ax12_physics::kMovingSpeedRpmPerUnit), kTenBitMax));
      // Position counts up counter-clockwise; Present Speed flags clockwise motion with bit 10.
      present_speed = error_units < 0 ? static_cast<std::uint16_t>(speed_units | ax12_physics::kDirectionBitCw)
                                      : speed_units;
    }
  }
  const auto position = static_cast<std::uint16_t>(std::lround(position_units_));
  write_word(AX_PRESENT_POSITION, position);
  write_word(AX_PRESENT_SPEED, present_speed);
  table_[AX_MOVING] = driven && position_units_ != goal_position() ? 1 : 0;
}

}  // namespace gait::simbus
