// A simulated Dynamixel Protocol 1.0 bus: the servos of a Bioloid hanging on one half-duplex line.
//
// The bus is fed the controller's TX bytes in whatever chunks they arrive, frames them with the shared
// codec (gait/dxl.h), offers every frame to every servo as the wire does, and hands back the status
// packets the servos would send, each with its Return Delay Time so that a timing-aware caller (the
// pseudo-terminal server) can hold it back that long. Simulated time only moves through step(); the
// bus records every accepted Goal Position write against it, so tests can ask what the servos were
// told and when.
#ifndef GAIT_SIMBUS_BUS_HPP
#define GAIT_SIMBUS_BUS_HPP

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <utility>
#include <vector>

#include "gait/dxl.h"
#include "gait/simbus/ax12.hpp"

namespace gait::simbus {

// The Bioloid Premium's 18 servos carry IDs 1..18 (odd right, even left).
inline constexpr std::uint8_t kBioloidFirstId = 1;
inline constexpr std::uint8_t kBioloidServoCount = 18;
// A servo that sees a gap longer than this between two bytes of a packet drops the packet and waits
// for a new FF FF (e-manual protocol1; see also dxl_parser_reset in gait/dxl.h).
inline constexpr std::uint64_t kInterByteTimeoutUs = 100'000;

// One accepted Goal Position write, as the servo committed it.
struct GoalPositionWrite {
  std::uint64_t time_us;       // simulated bus time at the end of the instruction packet
  std::uint64_t packet_index;  // 0-based count of checksum-valid instruction packets on the bus
  std::uint8_t id;
  std::uint16_t goal_position;
  std::uint8_t instruction;  // DXL_INST_WRITE, DXL_INST_SYNC_WRITE or DXL_INST_ACTION
};

enum class FrameKind : std::uint8_t {
  kInstruction,  // checksum valid, offered to the servos
  kBadChecksum,  // whole frame with a wrong checksum, offered to the servos as such
  kBadLength,    // LEN below 2: dropped by the framer
  kTimedOut,     // a partial frame abandoned after an inter-byte gap over kInterByteTimeoutUs
};

// A frame as seen on the wire, for logging: its bytes include any noise that preceded the header.
struct BusFrame {
  std::uint64_t time_us;
  FrameKind kind;
  std::vector<std::uint8_t> bytes;
};

class Bus {
 public:
  // The Bioloid: IDs 1..18, all horns at the centre.
  Bus();
  // Servos with the given IDs, in that order (an ID listed twice gives two servos that collide).
  explicit Bus(const std::vector<std::uint8_t>& ids);

  // Consumes controller TX bytes at the present simulated time and returns the status packets they
  // provoke, in order. Each packet's return_delay_us counts from the end of its instruction packet.
  std::vector<StatusPacket> feed(const std::uint8_t* bytes, std::size_t count);
  std::vector<StatusPacket> feed(const std::vector<std::uint8_t>& bytes) { return feed(bytes.data(), bytes.size()); }

  // Advances simulated time and every servo's motion model.
  void step(std::uint32_t dt_us);
  std::uint64_t now_us() const { return now_us_; }

  // The servo that currently answers to id (IDs can change by WRITE or RESET), or nullptr.
  Ax12* servo(std::uint8_t id);
  const Ax12* servo(std::uint8_t id) const;
  std::vector<Ax12>& servos() { return servos_; }

  // Goal Position of servo id in its control table now; empty if no servo has that ID.
  std::optional<std::uint16_t> goal_position(std::uint8_t id) const;
  // The last Goal Position written to id at or before time_us; empty if none was written by then.
  std::optional<std::uint16_t> goal_position_at(std::uint8_t id, std::uint64_t time_us) const;
  const std::vector<GoalPositionWrite>& goal_position_writes() const { return goal_writes_; }

  // Checksum-valid instruction packets seen so far with this instruction byte, whoever they addressed.
  std::size_t instruction_count(std::uint8_t instruction) const { return instruction_counts_[instruction]; }
  std::size_t sync_write_count() const { return instruction_count(DXL_INST_SYNC_WRITE); }
  std::uint64_t packet_count() const { return packet_count_; }
  std::size_t bad_checksum_count() const { return bad_checksum_count_; }

  // Called for every frame the bus closes (valid or not), e.g. to log traffic.
  void set_frame_observer(std::function<void(const BusFrame&)> observer) { observer_ = std::move(observer); }

  // The status packets laid end to end, as they would follow each other on the wire.
  static std::vector<std::uint8_t> wire_bytes(const std::vector<StatusPacket>& packets);

 private:
  void close_frame(FrameKind kind);
  void deliver(const dxl_packet_t& packet, bool checksum_ok, std::vector<StatusPacket>& replies);

  std::vector<Ax12> servos_;
  dxl_parser_t parser_{};
  std::vector<std::uint8_t> frame_bytes_;  // bytes since the last closed frame
  std::uint64_t now_us_ = 0;
  std::optional<std::uint64_t> last_byte_us_;
  std::uint64_t packet_count_ = 0;
  std::size_t bad_checksum_count_ = 0;
  std::array<std::size_t, UINT8_MAX + 1> instruction_counts_{};  // indexed by instruction byte
  std::vector<GoalPositionWrite> goal_writes_;
  std::function<void(const BusFrame&)> observer_;
};

}  // namespace gait::simbus

#endif
