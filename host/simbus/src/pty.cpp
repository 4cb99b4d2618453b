#include "gait/simbus/pty.hpp"

#include <cerrno>
#include <cstdlib>
#include <fcntl.h>
#include <system_error>
#include <termios.h>
#include <unistd.h>

namespace gait::simbus {
namespace {

[[noreturn]] void throw_errno(const char* what) { throw std::system_error(errno, std::generic_category(), what); }

}  // namespace

PseudoTerminal::PseudoTerminal() {
  master_fd_ = posix_openpt(O_RDWR | O_NOCTTY);
  if (master_fd_ < 0) throw_errno("posix_openpt");
  try {
    if (grantpt(master_fd_) != 0) throw_errno("grantpt");
    if (unlockpt(master_fd_) != 0) throw_errno("unlockpt");
    const char* name = ptsname(master_fd_);
    if (name == nullptr) throw_errno("ptsname");
    slave_path_ = name;
    slave_fd_ = open(slave_path_.c_str(), O_RDWR | O_NOCTTY);
    if (slave_fd_ < 0) throw_errno("open pseudo-terminal slave");
    termios settings{};
    if (tcgetattr(slave_fd_, &settings) != 0) throw_errno("tcgetattr");
    cfmakeraw(&settings);
    if (tcsetattr(slave_fd_, TCSANOW, &settings) != 0) throw_errno("tcsetattr");
  } catch (...) {
    if (slave_fd_ >= 0) close(slave_fd_);
    close(master_fd_);
    throw;
  }
}

PseudoTerminal::~PseudoTerminal() {
  if (slave_fd_ >= 0) close(slave_fd_);
  if (master_fd_ >= 0) close(master_fd_);
}

}  // namespace gait::simbus
