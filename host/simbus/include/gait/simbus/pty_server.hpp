// Serves a simulated bus on the master side of a pseudo-terminal, in wall-clock time: simulated time
// follows a steady clock, status packets leave after their Return Delay Time, and every frame can be
// logged as one text line.
//
// Log format (one line per event, fields separated by one space, time in microseconds since start):
//   <time_us> inst <hex bytes...>               checksum-valid instruction packet from the controller
//   <time_us> inst-bad-checksum <hex bytes...>   whole frame with a wrong checksum
//   <time_us> inst-bad-length <hex bytes...>     frame dropped because LEN < 2
//   <time_us> inst-timeout <hex bytes...>        partial frame dropped after a 100 ms gap
//   <time_us> status <hex bytes...>              status packet as written back (after its delay)
//   <time_us> goal <id> <goal_position> <instruction>   Goal Position accepted by servo <id>
// Lines starting with '#' are comments.
#ifndef GAIT_SIMBUS_PTY_SERVER_HPP
#define GAIT_SIMBUS_PTY_SERVER_HPP

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <ostream>
#include <vector>

#include "gait/simbus/bus.hpp"

namespace gait::simbus {

class PtyServer {
 public:
  // log may be null. The server does not own bus, the descriptor or the log.
  PtyServer(Bus& bus, int master_fd, std::ostream* log);
  ~PtyServer();
  PtyServer(const PtyServer&) = delete;
  PtyServer& operator=(const PtyServer&) = delete;

  // Waits up to timeout for bytes from the controller, feeds them to the bus and writes the replies
  // back, each after its return delay. Throws std::system_error if the terminal fails.
  void serve_once(std::chrono::milliseconds timeout);

  // Microseconds of wall-clock time since the server was made (the bus's time base).
  std::uint64_t elapsed_us() const;

 private:
  // Steps the bus up to the wall clock, so that the horns have moved by the time a packet is read.
  void catch_up_bus_clock();
  void write_all(const std::vector<std::uint8_t>& bytes);
  void log_bytes(std::uint64_t time_us, const char* kind, const std::vector<std::uint8_t>& bytes);
  void log_new_goal_writes();

  Bus& bus_;
  int master_fd_;
  std::ostream* log_;
  std::chrono::steady_clock::time_point start_;
  std::size_t logged_goal_writes_ = 0;
};

}  // namespace gait::simbus

#endif
