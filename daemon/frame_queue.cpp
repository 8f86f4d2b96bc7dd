#include "daemon/frame_queue.hpp"

namespace stewart::daemon {

FrameQueue::FrameQueue(int capacity, int consumers, int width, int height, int max_targets)
    : capacity_(capacity), pool_(static_cast<std::size_t>(capacity + consumers + 1)), ring_(static_cast<std::size_t>(capacity)) {
  free_.reserve(pool_.size());
  for (StereoFrame& f : pool_) {
    f.left.create(height, width, CV_8UC1);
    f.right.create(height, width, CV_8UC1);
    f.left.setTo(0);  // touch the pages now, not on the first frame
    f.right.setTo(0);
    for (auto& d : f.detections) d.reserve(static_cast<std::size_t>(max_targets));
    free_.push_back(&f);
  }
}

StereoFrame* FrameQueue::acquire() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (free_.empty()) {
    if (size_ == 0) return nullptr;  // cannot happen with the pool sized capacity + consumers + 1
    StereoFrame* oldest = ring_[static_cast<std::size_t>(head_)];
    head_ = (head_ + 1) % capacity_;
    --size_;
    ++dropped_;
    return oldest;
  }
  StereoFrame* f = free_.back();
  free_.pop_back();
  return f;
}

void FrameQueue::release(StereoFrame* f) {
  std::lock_guard<std::mutex> lock(mutex_);
  free_.push_back(f);
}

bool FrameQueue::push(StereoFrame* f, std::int64_t* dropped_seq) {
  bool dropped = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (size_ == capacity_) {
      if (dropped_seq) *dropped_seq = ring_[static_cast<std::size_t>(head_)]->seq;
      free_.push_back(ring_[static_cast<std::size_t>(head_)]);
      head_ = (head_ + 1) % capacity_;
      --size_;
      ++dropped_;
      dropped = true;
    }
    ring_[static_cast<std::size_t>((head_ + size_) % capacity_)] = f;
    ++size_;
  }
  cv_.notify_one();
  return dropped;
}

StereoFrame* FrameQueue::pop() {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait(lock, [&] { return size_ > 0 || stopped_; });
  if (size_ == 0) return nullptr;
  StereoFrame* f = ring_[static_cast<std::size_t>(head_)];
  head_ = (head_ + 1) % capacity_;
  --size_;
  return f;
}

void FrameQueue::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopped_ = true;
  }
  cv_.notify_all();
}

int FrameQueue::depth() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return size_;
}

std::int64_t FrameQueue::dropped() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return dropped_;
}

}  // namespace stewart::daemon
