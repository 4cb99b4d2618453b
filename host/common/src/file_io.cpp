#include "gait/common/file_io.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "gait/common/error.hpp"

namespace gait {
namespace {

// Mode of a newly created output before the umask, as open(2) and fopen(3) would create it.
constexpr mode_t kNewFileMode = 0666;
// mkstemp(3) replaces these six characters with a unique suffix.
constexpr const char* kTempSuffix = ".tmp-XXXXXX";
// Read buffer; the inputs (motions, URDFs, tables) are tens of kilobytes.
constexpr std::size_t kReadChunkBytes = 64 * 1024;

std::string errno_text(int error_number) { return std::strerror(error_number); }

// POSIX reads rather than iostreams: they report why a read failed (errno), and a directory is refused
// instead of reading as an empty file.
std::string read_whole_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw InputError(path, "cannot read: " + errno_text(errno));
  struct stat status {};
  if (::fstat(fd, &status) != 0) {
    const int stat_errno = errno;
    ::close(fd);
    throw InputError(path, "cannot read: " + errno_text(stat_errno));
  }
  if (!S_ISREG(status.st_mode)) {
    ::close(fd);
    throw InputError(path, S_ISDIR(status.st_mode) ? "cannot read: " + errno_text(EISDIR)
                                                   : std::string("cannot read: not a regular file"));
  }
  std::string content;
  char buffer[kReadChunkBytes];
  for (;;) {
    const ssize_t got = ::read(fd, buffer, sizeof buffer);
    if (got == 0) break;
    if (got < 0) {
      if (errno == EINTR) continue;
      const int read_errno = errno;
      ::close(fd);
      throw InputError(path, "cannot read: " + errno_text(read_errno));
    }
    content.append(buffer, static_cast<std::size_t>(got));
  }
  ::close(fd);
  return content;
}

// mkstemp creates the file with mode 0600; an output should get the mode any new file gets.
mode_t mode_for_new_files() {
  const mode_t mask = ::umask(0);
  ::umask(mask);
  return kNewFileMode & ~mask;
}

bool write_all(int fd, const char* bytes, std::size_t byte_count) {
  while (byte_count > 0) {
    const ssize_t written = ::write(fd, bytes, byte_count);
    if (written < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    bytes += written;
    byte_count -= static_cast<std::size_t>(written);
  }
  return true;
}

}  // namespace

std::string read_text_file(const std::string& path) { return read_whole_file(path); }

std::vector<std::uint8_t> read_binary_file(const std::string& path) {
  const std::string text = read_whole_file(path);
  return std::vector<std::uint8_t>(text.begin(), text.end());
}

void write_file_atomic(const std::string& path, const void* bytes, std::size_t byte_count) {
  // The temporary file sits in the target's directory, so the rename stays within one file system and
  // is atomic.
  std::string temp_path = path + kTempSuffix;
  const int fd = ::mkstemp(temp_path.data());
  if (fd < 0) throw InputError(path, "cannot write: " + errno_text(errno));

  const bool written = ::fchmod(fd, mode_for_new_files()) == 0 &&
                       write_all(fd, static_cast<const char*>(bytes), byte_count) && ::fsync(fd) == 0;
  const int write_errno = errno;
  const bool closed = ::close(fd) == 0;
  const int close_errno = errno;
  if (!written || !closed) {
    ::unlink(temp_path.c_str());
    throw InputError(path, "cannot write: " + errno_text(written ? close_errno : write_errno));
  }
  if (std::rename(temp_path.c_str(), path.c_str()) != 0) {
    const int rename_errno = errno;
    ::unlink(temp_path.c_str());
    throw InputError(path, "cannot write: " + errno_text(rename_errno));
  }
}

}  // namespace gait
