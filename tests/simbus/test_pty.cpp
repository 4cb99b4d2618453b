// The bus served on a real pseudo-terminal, as gait-simbus serves it: a client opens the slave path
// like a serial port, writes instruction packets and reads status packets back.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <fcntl.h>
#include <poll.h>
#include <sstream>
#include <string>
#include <unistd.h>

#include "gait/dxl.h"
#include "gait/simbus/bus.hpp"
#include "gait/simbus/pty.hpp"
#include "gait/simbus/pty_server.hpp"
#include "simbus_test_support.hpp"

namespace gait::simbus {
namespace {

using test::Bytes;
using test::write_word;

// Generous bounds for a loaded CI machine; the exchange itself takes about a millisecond.
constexpr std::chrono::milliseconds kServeTimeout{500};
constexpr int kClientReadTimeoutMs = 1000;

// The client side: the slave path opened as a serial device would be.
class Client {
 public:
  explicit Client(const std::string& path) : fd_(open(path.c_str(), O_RDWR | O_NOCTTY)) {}
  ~Client() {
    if (fd_ >= 0) close(fd_);
  }
  bool is_open() const { return fd_ >= 0; }
  void send(const Bytes& bytes) { ASSERT_EQ(write(fd_, bytes.data(), bytes.size()), static_cast<ssize_t>(bytes.size())); }
  // Reads exactly count bytes, or fewer if none arrive within the timeout.
  Bytes receive(std::size_t count) {
    Bytes bytes;
    while (bytes.size() < count) {
      pollfd request{fd_, POLLIN, 0};
      if (poll(&request, 1, kClientReadTimeoutMs) <= 0) break;
      std::uint8_t chunk[DXL_PACKET_BYTES_MAX];
      const ssize_t n = read(fd_, chunk, std::min(sizeof chunk, count - bytes.size()));
      if (n <= 0) break;
      bytes.insert(bytes.end(), chunk, chunk + n);
    }
    return bytes;
  }

 private:
  int fd_;
};

// The pseudo-terminal hands out a /dev/pts path that a client can open.
TEST(PseudoTerminal, SlavePathOpens) {
  PseudoTerminal terminal;
  EXPECT_EQ(terminal.slave_path().rfind("/dev/pts/", 0), 0u) << terminal.slave_path();
  Client client(terminal.slave_path());
  EXPECT_TRUE(client.is_open());
}

// A PING written by the client comes back as the servo's status packet, no earlier than its 500 us
// return delay.
TEST(PtyServer, AnswersPingAfterTheReturnDelay) {
  Bus bus;
  PseudoTerminal terminal;
  PtyServer server(bus, terminal.master_fd(), nullptr);
  Client client(terminal.slave_path());
  ASSERT_TRUE(client.is_open());

  client.send({0xFF, 0xFF, 0x01, 0x02, 0x01, 0xFB});
  const auto start = std::chrono::steady_clock::now();
  server.serve_once(kServeTimeout);
  const auto served_in = std::chrono::steady_clock::now() - start;
  EXPECT_EQ(client.receive(DXL_OVERHEAD_BYTES), (Bytes{0xFF, 0xFF, 0x01, 0x02, 0x00, 0xFC}));
  EXPECT_GE(served_in, std::chrono::microseconds(500));
}

// Bus time follows the wall clock, so a commanded horn has moved by the time it is read back.
TEST(PtyServer, BusTimeFollowsTheWallClock) {
  Bus bus;
  PseudoTerminal terminal;
  PtyServer server(bus, terminal.master_fd(), nullptr);
  Client client(terminal.slave_path());
  client.send(write_word(1, AX_GOAL_POSITION, 800));
  server.serve_once(kServeTimeout);
  client.receive(DXL_OVERHEAD_BYTES);
  constexpr std::chrono::milliseconds kWait{50};
  const auto sent_at = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - sent_at < kWait) server.serve_once(kWait);
  EXPECT_GE(bus.now_us(), 50'000u);
  EXPECT_GT(bus.servo(1)->present_position(), AX12A_POSITION_CENTER);
}

// The log has one line per instruction, status packet and accepted goal, in the documented format.
TEST(PtyServer, LogsPacketsAndGoals) {
  Bus bus;
  PseudoTerminal terminal;
  std::ostringstream log;
  PtyServer server(bus, terminal.master_fd(), &log);
  Client client(terminal.slave_path());
  client.send({0xFF, 0xFF, 0x01, 0x05, 0x03, 0x1E, 0xF4, 0x01, 0xE3});
  server.serve_once(kServeTimeout);
  client.receive(DXL_OVERHEAD_BYTES);
  const std::string text = log.str();
  EXPECT_NE(text.find(" inst FF FF 01 05 03 1E F4 01 E3\n"), std::string::npos) << text;
  EXPECT_NE(text.find(" status FF FF 01 02 00 FC\n"), std::string::npos) << text;
  EXPECT_NE(text.find(" goal 1 500 3\n"), std::string::npos) << text;
}

}  // namespace
}  // namespace gait::simbus
