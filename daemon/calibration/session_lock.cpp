#include "daemon/calibration/session_lock.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <string>
#include <sys/file.h>
#include <unistd.h>

namespace stewart::daemon {

SessionLock::~SessionLock() { release(); }

void SessionLock::release() {
  if (fd_ < 0) return;
  ::close(fd_);  // closing the descriptor releases the flock
  fd_ = -1;
}

std::string SessionLock::acquire(const std::string& session_dir) {
  release();
  const std::string path = session_dir + "/.lock";
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return "cannot open " + path + ": " + std::strerror(errno);
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int e = errno;
    char holder[64] = {0};
    const ssize_t n = ::pread(fd, holder, sizeof holder - 1, 0);
    ::close(fd);
    std::string who = n > 0 ? std::string(holder, static_cast<std::size_t>(n)) : std::string();
    while (!who.empty() && (who.back() == '\n' || who.back() == ' ')) who.pop_back();
    if (e != EWOULDBLOCK) return "cannot lock " + path + ": " + std::strerror(e);
    return "session " + session_dir + " is in use by another stewart-calibd" + (who.empty() ? "" : " (" + who + ")") +
           " — stop it first, or give this one another session directory";
  }
  // Who holds it, for the message of the next one that tries.
  const std::string me = "pid " + std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd, 0) == 0 && ::pwrite(fd, me.data(), me.size(), 0) < 0) {
    // The lock is what matters; the pid is only for the message.
  }
  fd_ = fd;
  return {};
}

}  // namespace stewart::daemon
