#include "daemon/log_reader.hpp"

#include <lcm/eventlog.h>

#include <cstdio>
#include <cstring>
#include <sys/stat.h>
#include <utility>
#include <vector>

namespace stewart::daemon {

namespace {

/// Offset of the next LCM event sync word (0xEDA1DA01) at or after `from`, or -1.
long findSync(std::FILE* f, long from) {
  std::vector<unsigned char> buf(1 << 20);
  long base = from;
  static const unsigned char sync[4] = {0xED, 0xA1, 0xDA, 0x01};
  while (std::fseek(f, base, SEEK_SET) == 0) {
    const std::size_t n = std::fread(buf.data(), 1, buf.size(), f);
    if (n < 4) return -1;
    for (std::size_t i = 0; i + 4 <= n; ++i)
      if (std::memcmp(&buf[i], sync, 4) == 0) return base + static_cast<long>(i);
    base += static_cast<long>(n) - 3;
  }
  return -1;
}

}  // namespace

LogReader::LogReader(const std::string& path, std::size_t depth) : path_(path), depth_(depth < 1 ? 1 : depth) {
  log_ = lcm_eventlog_create(path.c_str(), "r");
  if (!log_) return;
  struct stat st {};
  size_ = ::stat(path.c_str(), &st) == 0 ? static_cast<long>(st.st_size) : 0;
  thread_ = std::thread([this] { readLoop(); });
}

LogReader::~LogReader() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
  for (_lcm_eventlog_event_t* e : queue_) lcm_eventlog_free_event(e);
  if (current_) lcm_eventlog_free_event(current_);
  if (log_) lcm_eventlog_destroy(log_);
}

_lcm_eventlog_event_t* LogReader::readOne() {
  std::FILE* f = log_->f;
  for (;;) {
    lcm_eventlog_event_t* e = lcm_eventlog_read_next_event(log_);
    if (e) {
      const long at = std::ftell(f);
      std::lock_guard<std::mutex> lock(mutex_);
      // LCM skips a damaged stretch by searching for the next sync word itself; the event numbers jump.
      if (last_eventnum_ >= 0 && e->eventnum > last_eventnum_ + 1) {
        damage_.lost_events += e->eventnum - last_eventnum_ - 1;
        if (damage_.first_gap_at < 0) damage_.first_gap_at = damage_.good_end;
      }
      last_eventnum_ = e->eventnum;
      damage_.good_end = at;
      position_.store(at, std::memory_order_relaxed);
      return e;
    }
    // End of file, or a bad header: the next sync word after the last whole event.
    std::lock_guard<std::mutex> lock(mutex_);
    if (size_ <= 0 || damage_.good_end >= size_ || damage_.resyncs >= 1000) return nullptr;
    const long next = findSync(f, damage_.good_end + 1);
    if (next < 0) return nullptr;
    if (damage_.first_gap_at < 0) damage_.first_gap_at = damage_.good_end;
    damage_.skipped_bytes += next - damage_.good_end;
    ++damage_.resyncs;
    damage_.good_end = next;
    if (std::fseek(f, next, SEEK_SET) != 0) return nullptr;
  }
}

void LogReader::readLoop() {
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait(lock, [&] { return stop_ || queue_.size() < depth_; });
      if (stop_) return;
    }
    _lcm_eventlog_event_t* e = readOne();
    std::lock_guard<std::mutex> lock(mutex_);
    if (!e) {
      eof_ = true;
      cv_.notify_all();
      return;
    }
    queue_.push_back(e);
    cv_.notify_all();
  }
}

const lcm::LogEvent* LogReader::next() {
  if (!log_) return nullptr;
  std::unique_lock<std::mutex> lock(mutex_);
  if (current_) {
    lcm_eventlog_free_event(current_);
    current_ = nullptr;
  }
  cv_.wait(lock, [&] { return !queue_.empty() || eof_; });
  if (queue_.empty()) return nullptr;
  current_ = queue_.front();
  queue_.pop_front();
  cv_.notify_all();
  out_.eventnum = current_->eventnum;
  out_.timestamp = current_->timestamp;
  out_.channel.assign(current_->channel, static_cast<std::size_t>(current_->channellen));
  out_.datalen = current_->datalen;
  out_.data = current_->data;
  return &out_;
}

std::shared_ptr<const void> LogReader::take() {
  std::lock_guard<std::mutex> lock(mutex_);
  _lcm_eventlog_event_t* e = std::exchange(current_, nullptr);
  if (!e) return nullptr;
  return std::shared_ptr<const void>(e, [](const void* p) {
    lcm_eventlog_free_event(static_cast<lcm_eventlog_event_t*>(const_cast<void*>(p)));
  });
}

LogDamage LogReader::damage() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return damage_;
}

}  // namespace stewart::daemon
