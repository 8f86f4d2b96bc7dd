#include "daemon/calibration_feed.hpp"

#include <chrono>

namespace stewart::daemon {

CalibrationFeed::CalibrationFeed(int capacity) : ring_(static_cast<std::size_t>(std::max(capacity, 2))) {
  for (auto& e : ring_) {
    e.frame.reason.reserve(256);
    e.argument.reserve(256);
    e.sender.reserve(64);
  }
}

void CalibrationFeed::pushLocked(FeedEvent&& e) {
  const int cap = static_cast<int>(ring_.size());
  if (size_ == cap) {
    // Overwrite the oldest frame event; keep commands.
    int victim = -1;
    for (int i = 0; i < size_ && victim < 0; ++i)
      if (ring_[static_cast<std::size_t>((head_ + i) % cap)].kind == FeedEvent::Kind::Frame) victim = i;
    if (victim < 0) return;  // a ring full of commands: drop the new event
    for (int i = victim; i > 0; --i)
      std::swap(ring_[static_cast<std::size_t>((head_ + i) % cap)], ring_[static_cast<std::size_t>((head_ + i - 1) % cap)]);
    head_ = (head_ + 1) % cap;
    --size_;
    ++overwritten_;
  }
  FeedEvent& slot = ring_[static_cast<std::size_t>((head_ + size_) % cap)];
  slot.kind = e.kind;
  slot.command = e.command;
  slot.argument.assign(e.argument);
  slot.sender.assign(e.sender);
  slot.frame.utime = e.frame.utime;
  slot.frame.seq = e.frame.seq;
  slot.frame.dropped = e.frame.dropped;
  slot.frame.valid = e.frame.valid;
  slot.frame.pose = e.frame.pose;
  slot.frame.covariance = e.frame.covariance;
  slot.frame.legs_status = e.frame.legs_status;
  slot.frame.q = e.frame.q;
  slot.frame.reason.assign(e.frame.reason);
  ++size_;
}

void CalibrationFeed::pushFrame(const FrameRecord& r) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopped_) return;
    FeedEvent e;  // empty strings: no allocation unless r carries a long reason
    e.kind = FeedEvent::Kind::Frame;
    e.frame = r;
    pushLocked(std::move(e));  // copied into the ring's slot, whose strings keep their capacity
  }
  cv_.notify_one();
}

void CalibrationFeed::pushCommand(std::int8_t command, const std::string& argument, const std::string& sender) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopped_) return;
    FeedEvent e;
    e.kind = FeedEvent::Kind::Command;
    e.command = command;
    e.argument = argument;
    e.sender = sender;
    pushLocked(std::move(e));
  }
  cv_.notify_one();
}

void CalibrationFeed::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopped_ = true;
  }
  cv_.notify_all();
}

bool CalibrationFeed::pop(FeedEvent& out, std::int64_t timeout_us) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (!cv_.wait_for(lock, std::chrono::microseconds(timeout_us), [&] { return size_ > 0 || stopped_; })) return false;
  if (size_ == 0) return false;
  std::swap(out, ring_[static_cast<std::size_t>(head_)]);
  head_ = (head_ + 1) % static_cast<int>(ring_.size());
  --size_;
  return true;
}

bool CalibrationFeed::stopped() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stopped_;
}

std::int64_t CalibrationFeed::overwritten() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return overwritten_;
}

FrameReorder::FrameReorder(int window) : window_(std::max(window, 1)), slots_(static_cast<std::size_t>(window_)) {}

}  // namespace stewart::daemon
