// A POSIX pseudo-terminal in raw mode, for serving the simulated bus to programs that open a serial
// device path (the POSIX firmware's --dxl PATH, pyserial, DynamixelSDK's PortHandler).
#ifndef GAIT_SIMBUS_PTY_HPP
#define GAIT_SIMBUS_PTY_HPP

#include <string>

namespace gait::simbus {

class PseudoTerminal {
 public:
  // Opens a master/slave pair and puts the line in raw mode (8 data bits, no echo, no line editing,
  // no CR/LF translation), which is what a Dynamixel byte stream needs. Throws std::system_error.
  PseudoTerminal();
  ~PseudoTerminal();
  PseudoTerminal(const PseudoTerminal&) = delete;
  PseudoTerminal& operator=(const PseudoTerminal&) = delete;

  // The simulator's end: reads what the client writes, writes what the client reads.
  int master_fd() const { return master_fd_; }
  // The path a client opens, e.g. /dev/pts/3.
  const std::string& slave_path() const { return slave_path_; }

 private:
  int master_fd_ = -1;
  // Held open by us so that the master never reads a hang-up (EIO) while no client has the path open,
  // e.g. between two DynamixelSDK sessions, and so that the raw settings stick.
  int slave_fd_ = -1;
  std::string slave_path_;
};

}  // namespace gait::simbus

#endif
