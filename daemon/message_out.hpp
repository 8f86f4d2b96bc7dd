// Destinations of encoded messages (MessageOut, daemon/calibration_output.hpp):
// a live LCM, an LCM log file (replay --out-log), or nowhere.
#pragma once

#include "daemon/calibration_output.hpp"

#include <lcm/lcm-cpp.hpp>

#include <mutex>

namespace stewart::daemon {

class LcmOut : public MessageOut {
 public:
  explicit LcmOut(lcm::LCM& lcm) : lcm_(lcm) {}
  void publish(const std::string& channel, const std::vector<std::uint8_t>& bytes, std::int64_t) override {
    lcm_.publish(channel, bytes.data(), static_cast<unsigned>(bytes.size()));
  }

 private:
  lcm::LCM& lcm_;
};

/// Writes events into an LCM log (timestamp = the message's utime, i.e. log time in replay).
class LogOut : public MessageOut {
 public:
  explicit LogOut(lcm::LogFile* log) : log_(log) {}
  void publish(const std::string& channel, const std::vector<std::uint8_t>& bytes, std::int64_t utime) override {
    if (!log_) return;
    std::lock_guard<std::mutex> lock(mutex_);
    lcm::LogEvent ev;
    ev.eventnum = eventnum_++;
    ev.timestamp = utime;
    ev.channel = channel;
    ev.datalen = static_cast<std::int32_t>(bytes.size());
    ev.data = const_cast<std::uint8_t*>(bytes.data());
    if (log_->writeEvent(&ev) != 0) ++failures_;
  }
  std::int64_t failures() const { return failures_; }

 private:
  lcm::LogFile* log_;
  std::mutex mutex_;
  std::int64_t eventnum_ = 0, failures_ = 0;
};

class NullOut : public MessageOut {
 public:
  void publish(const std::string&, const std::vector<std::uint8_t>&, std::int64_t) override {}
};

}  // namespace stewart::daemon
