// Input files with the system's reason on failure (POSIX open/fstat/read: std::ifstream opens
// a directory without complaint, and std::filesystem throws on a symbolic-link loop).
#include "apps/input_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace app {
namespace {

std::string errnoText(int err) { return std::strerror(err); }

// Opens `path` for reading; -1 with `reason` set when it is not a readable regular file.
int openRegularFile(const std::string& path, std::string& reason) {
  if (path.empty()) {
    reason = "no file name given";
    return -1;
  }
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    reason = errnoText(errno);
    return -1;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    reason = errnoText(errno);
    ::close(fd);
    return -1;
  }
  if (S_ISDIR(st.st_mode)) {
    reason = errnoText(EISDIR);
    ::close(fd);
    return -1;
  }
  if (!S_ISREG(st.st_mode)) {
    reason = "not a regular file (a FIFO, a device or a socket)";
    ::close(fd);
    return -1;
  }
  return fd;
}

}  // namespace

std::string unreadableFileReason(const std::string& path) {
  std::string reason;
  const int fd = openRegularFile(path, reason);
  if (fd >= 0) ::close(fd);
  return reason;
}

bool readInputFile(const std::string& path, std::string& text, std::string& reason) {
  text.clear();
  const int fd = openRegularFile(path, reason);
  if (fd < 0) return false;
  char buffer[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof(buffer));
    if (n > 0) {
      text.append(buffer, static_cast<size_t>(n));
      continue;
    }
    if (n == 0) break;
    if (errno == EINTR) continue;
    reason = errnoText(errno);
    ::close(fd);
    text.clear();
    return false;
  }
  ::close(fd);
  return true;
}

}  // namespace app
