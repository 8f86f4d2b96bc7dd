// One daemon per session directory: an advisory lock (flock) on DIR/.lock, held
// for as long as the session is open. Two daemons on one session would write every
// pose into the journal twice, and --resume would then count each pose double.
#pragma once

#include <string>

namespace stewart::daemon {

class SessionLock {
 public:
  SessionLock() = default;
  ~SessionLock();
  SessionLock(const SessionLock&) = delete;
  SessionLock& operator=(const SessionLock&) = delete;

  /// Takes the lock of `session_dir` (which must exist). Empty on success; else
  /// what holds it and what to do. Released by the destructor or release().
  std::string acquire(const std::string& session_dir);
  void release();
  bool held() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

}  // namespace stewart::daemon
