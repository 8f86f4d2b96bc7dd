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

FeedEvent* CalibrationFeed::claimSlotLocked(FeedEvent::Kind kind) {
  const int cap = static_cast<int>(ring_.size());
  if (size_ == cap) {
    // Overwrite the oldest frame event; keep commands and wake-ups.
    int victim = -1;
    for (int i = 0; i < size_ && victim < 0; ++i)
      if (ring_[static_cast<std::size_t>((head_ + i) % cap)].kind == FeedEvent::Kind::Frame) victim = i;
    if (victim < 0) return nullptr;  // a ring without frames: drop the new event
    for (int i = victim; i > 0; --i)
      std::swap(ring_[static_cast<std::size_t>((head_ + i) % cap)], ring_[static_cast<std::size_t>((head_ + i - 1) % cap)]);
    head_ = (head_ + 1) % cap;
    --size_;
    ++overwritten_;
  }
  FeedEvent* slot = &ring_[static_cast<std::size_t>((head_ + size_) % cap)];
  slot->kind = kind;
  ++size_;
  return slot;
}

void CalibrationFeed::pushFrame(const FrameRecord& r) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopped_) return;
    // Copy-assigned into the slot: its strings keep their reserved capacity (no allocation).
    if (FeedEvent* slot = claimSlotLocked(FeedEvent::Kind::Frame)) slot->frame = r;
  }
  cv_.notify_one();
}

void CalibrationFeed::pushCommand(std::int8_t command, const std::string& argument, const std::string& sender) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopped_) return;
    if (FeedEvent* slot = claimSlotLocked(FeedEvent::Kind::Command)) {
      slot->command = command;
      slot->argument = argument;
      slot->sender = sender;
    }
  }
  cv_.notify_one();
}

void CalibrationFeed::pushWake() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopped_) return;
    claimSlotLocked(FeedEvent::Kind::Wake);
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
