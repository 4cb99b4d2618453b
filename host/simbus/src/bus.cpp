#include "gait/simbus/bus.hpp"

namespace gait::simbus {
namespace {

std::vector<std::uint8_t> bioloid_ids() {
  std::vector<std::uint8_t> ids;
  for (std::uint8_t i = 0; i < kBioloidServoCount; ++i) ids.push_back(static_cast<std::uint8_t>(kBioloidFirstId + i));
  return ids;
}

}  // namespace

Bus::Bus() : Bus(bioloid_ids()) {}

Bus::Bus(const std::vector<std::uint8_t>& ids) {
  servos_.reserve(ids.size());
  for (std::uint8_t id : ids) servos_.emplace_back(id);
  dxl_parser_reset(&parser_);
}

Ax12* Bus::servo(std::uint8_t id) {
  for (Ax12& s : servos_) {
    if (s.id() == id) return &s;
  }
  return nullptr;
}

const Ax12* Bus::servo(std::uint8_t id) const {
  for (const Ax12& s : servos_) {
    if (s.id() == id) return &s;
  }
  return nullptr;
}

std::optional<std::uint16_t> Bus::goal_position(std::uint8_t id) const {
  const Ax12* s = servo(id);
  if (s == nullptr) return std::nullopt;
  return s->goal_position();
}

std::optional<std::uint16_t> Bus::goal_position_at(std::uint8_t id, std::uint64_t time_us) const {
  std::optional<std::uint16_t> goal;
  for (const GoalPositionWrite& write : goal_writes_) {
    if (write.time_us > time_us) break;  // recorded in time order
    if (write.id == id) goal = write.goal_position;
  }
  return goal;
}

void Bus::step(std::uint32_t dt_us) {
  now_us_ += dt_us;
  for (Ax12& s : servos_) s.step(dt_us);
}

void Bus::close_frame(FrameKind kind) {
  if (observer_) observer_(BusFrame{now_us_, kind, frame_bytes_});
  frame_bytes_.clear();
}

void Bus::deliver(const dxl_packet_t& packet, bool checksum_ok, std::vector<StatusPacket>& replies) {
  for (Ax12& s : servos_) {
    Reception reception = s.receive(packet, checksum_ok);
    if (reception.goal_position_written) {
      goal_writes_.push_back(
          GoalPositionWrite{now_us_, packet_count_, s.id(), s.goal_position(), packet.inst_or_error});
    }
    if (reception.status) replies.push_back(std::move(*reception.status));
  }
}

std::vector<StatusPacket> Bus::feed(const std::uint8_t* bytes, std::size_t count) {
  std::vector<StatusPacket> replies;
  for (std::size_t i = 0; i < count; ++i) {
    if (last_byte_us_ && now_us_ - *last_byte_us_ > kInterByteTimeoutUs) {
      if (!frame_bytes_.empty()) close_frame(FrameKind::kTimedOut);
      dxl_parser_reset(&parser_);
    }
    last_byte_us_ = now_us_;
    frame_bytes_.push_back(bytes[i]);
    // No frame is longer than DXL_PACKET_BYTES_MAX, so older bytes can only be line noise.
    if (frame_bytes_.size() > DXL_PACKET_BYTES_MAX) frame_bytes_.erase(frame_bytes_.begin());

    dxl_packet_t packet{};
    switch (dxl_parser_feed(&parser_, bytes[i], &packet)) {
      case DXL_PARSE_PENDING:
        break;
      case DXL_PARSE_PACKET:
        close_frame(FrameKind::kInstruction);
        ++instruction_counts_[packet.inst_or_error];
        deliver(packet, true, replies);
        ++packet_count_;
        break;
      case DXL_PARSE_BAD_CHECKSUM:
        close_frame(FrameKind::kBadChecksum);
        ++bad_checksum_count_;
        deliver(packet, false, replies);
        break;
      case DXL_PARSE_BAD_LENGTH:
        close_frame(FrameKind::kBadLength);
        break;
    }
  }
  return replies;
}

std::vector<std::uint8_t> Bus::wire_bytes(const std::vector<StatusPacket>& packets) {
  std::vector<std::uint8_t> bytes;
  for (const StatusPacket& packet : packets) bytes.insert(bytes.end(), packet.bytes.begin(), packet.bytes.end());
  return bytes;
}

}  // namespace gait::simbus
