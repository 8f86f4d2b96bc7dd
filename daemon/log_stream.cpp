#include "daemon/log_stream.hpp"

#include "daemon/log_map.hpp"

#include <lcm/eventlog.h>

#include <cstdio>
#include <sys/stat.h>
#include <utility>
#include <vector>

namespace stewart::daemon {

namespace {

/// Offset of the next LCM event sync word (0xEDA1DA01) at or after `from`, or -1: the mapped reader's
/// search (findSyncWord) over the file read in 1 MiB blocks that overlap by 3 bytes.
long findSync(std::FILE* f, long from) {
  std::vector<unsigned char> buf(1 << 20);
  long base = from;
  while (std::fseek(f, base, SEEK_SET) == 0) {
    const long n = static_cast<long>(std::fread(buf.data(), 1, buf.size(), f));
    if (n < 4) return -1;
    const long at = findSyncWord(buf.data(), n, 0);
    if (at >= 0) return base + at;
    base += n - 3;
  }
  return -1;
}

}  // namespace

LcmStreamReader::LcmStreamReader(const std::string& path, std::size_t depth, long from, const LogDamageState& state,
                                 bool resync_first)
    : depth_(depth < 1 ? 1 : depth), position_(from), state_(state), resync_first_(resync_first) {
  log_ = lcm_eventlog_create(path.c_str(), "r");
  if (!log_) return;
  if (from > 0 && std::fseek(log_->f, from, SEEK_SET) != 0) {
    lcm_eventlog_destroy(log_);
    log_ = nullptr;
    return;
  }
  struct stat st {};
  size_ = ::fstat(fileno(log_->f), &st) == 0 ? static_cast<long>(st.st_size) : 0;
  thread_ = std::thread([this] { readLoop(); });
}

LcmStreamReader::~LcmStreamReader() {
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

_lcm_eventlog_event_t* LcmStreamReader::readOne() {
  std::FILE* f = log_->f;
  for (;;) {
    lcm_eventlog_event_t* e = resync_first_ ? nullptr : lcm_eventlog_read_next_event(log_);
    resync_first_ = false;
    if (e) {
      const long at = std::ftell(f);
      std::lock_guard<std::mutex> lock(mutex_);
      state_.onEvent(e->eventnum, at);
      position_.store(at, std::memory_order_relaxed);
      return e;
    }
    // End of file, or a bad header: the next sync word after the last whole event.
    std::lock_guard<std::mutex> lock(mutex_);
    const long from = state_.resyncSearchFrom(size_);
    const long next = from < 0 ? -1 : findSync(f, from);
    if (next < 0) return nullptr;
    state_.onResync(next);
    if (std::fseek(f, next, SEEK_SET) != 0) return nullptr;
  }
}

void LcmStreamReader::readLoop() {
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

const lcm::LogEvent* LcmStreamReader::next() {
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

std::shared_ptr<const void> LcmStreamReader::take() {
  std::lock_guard<std::mutex> lock(mutex_);
  _lcm_eventlog_event_t* e = std::exchange(current_, nullptr);
  if (!e) return nullptr;
  return std::shared_ptr<const void>(e, [](const void* p) {
    lcm_eventlog_free_event(static_cast<lcm_eventlog_event_t*>(const_cast<void*>(p)));
  });
}

LogDamageState LcmStreamReader::state() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return state_;
}

}  // namespace stewart::daemon
