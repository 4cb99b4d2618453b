#include "gait/simbus/pty_server.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <limits>
#include <poll.h>
#include <system_error>
#include <thread>
#include <unistd.h>

namespace gait::simbus {
namespace {

// Larger than any Protocol 1.0 frame, so one read usually takes a whole packet.
constexpr std::size_t kReadChunkBytes = 512;

const char* frame_kind_name(FrameKind kind) {
  switch (kind) {
    case FrameKind::kInstruction:
      return "inst";
    case FrameKind::kBadChecksum:
      return "inst-bad-checksum";
    case FrameKind::kBadLength:
      return "inst-bad-length";
    case FrameKind::kTimedOut:
      return "inst-timeout";
  }
  return "inst-unknown";
}

}  // namespace

PtyServer::PtyServer(Bus& bus, int master_fd, std::ostream* log)
    : bus_(bus), master_fd_(master_fd), log_(log), start_(std::chrono::steady_clock::now()) {
  if (log_ != nullptr) {
    *log_ << "# gait-simbus log: <time_us> inst|inst-bad-checksum|inst-bad-length|inst-timeout|status <hex...>"
             " or <time_us> goal <id> <goal_position> <instruction>\n";
    bus_.set_frame_observer([this](const BusFrame& frame) { log_bytes(frame.time_us, frame_kind_name(frame.kind), frame.bytes); });
  }
}

// The bus outlives the server in general; it must not keep calling into a destroyed one.
PtyServer::~PtyServer() {
  if (log_ != nullptr) bus_.set_frame_observer(nullptr);
}

std::uint64_t PtyServer::elapsed_us() const {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - start_).count());
}

void PtyServer::catch_up_bus_clock() {
  const std::uint64_t target_us = elapsed_us();
  while (bus_.now_us() < target_us) {
    const std::uint64_t behind_us = target_us - bus_.now_us();
    bus_.step(static_cast<std::uint32_t>(std::min<std::uint64_t>(behind_us, std::numeric_limits<std::uint32_t>::max())));
  }
}

void PtyServer::write_all(const std::vector<std::uint8_t>& bytes) {
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n = write(master_fd_, bytes.data() + sent, bytes.size() - sent);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw std::system_error(errno, std::generic_category(), "write to pseudo-terminal");
    }
    sent += static_cast<std::size_t>(n);
  }
}

void PtyServer::log_bytes(std::uint64_t time_us, const char* kind, const std::vector<std::uint8_t>& bytes) {
  if (log_ == nullptr) return;
  *log_ << time_us << ' ' << kind;
  char hex[sizeof " FF"];
  for (std::uint8_t b : bytes) {
    std::snprintf(hex, sizeof hex, " %02X", b);
    *log_ << hex;
  }
  *log_ << '\n';
}

void PtyServer::log_new_goal_writes() {
  const std::vector<GoalPositionWrite>& writes = bus_.goal_position_writes();
  if (log_ != nullptr) {
    for (std::size_t i = logged_goal_writes_; i < writes.size(); ++i) {
      const GoalPositionWrite& w = writes[i];
      *log_ << w.time_us << " goal " << unsigned{w.id} << ' ' << w.goal_position << ' ' << unsigned{w.instruction}
            << '\n';
    }
  }
  logged_goal_writes_ = writes.size();
}

void PtyServer::serve_once(std::chrono::milliseconds timeout) {
  pollfd request{master_fd_, POLLIN, 0};
  const int ready = poll(&request, 1, static_cast<int>(timeout.count()));
  if (ready < 0) {
    if (errno == EINTR) return;  // a signal: let the caller look at its stop flag
    throw std::system_error(errno, std::generic_category(), "poll on pseudo-terminal");
  }
  catch_up_bus_clock();
  if (ready == 0) return;

  std::uint8_t chunk[kReadChunkBytes];
  const ssize_t n = read(master_fd_, chunk, sizeof chunk);
  if (n < 0) {
    if (errno == EINTR || errno == EAGAIN) return;
    throw std::system_error(errno, std::generic_category(), "read from pseudo-terminal");
  }
  const std::vector<StatusPacket> replies = bus_.feed(chunk, static_cast<std::size_t>(n));
  log_new_goal_writes();
  for (const StatusPacket& reply : replies) {
    // The servo stays silent for its Return Delay Time before it drives the line.
    std::this_thread::sleep_for(std::chrono::microseconds(reply.return_delay_us));
    write_all(reply.bytes);
    log_bytes(elapsed_us(), "status", reply.bytes);
  }
  if (log_ != nullptr) log_->flush();
}

}  // namespace gait::simbus
