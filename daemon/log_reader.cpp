#include "daemon/log_reader.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace stewart::daemon {

namespace {
/// Mapped pages this far behind the event being read are released (the replay holds at most a
/// few pairs, ≈ 6.3 MB each, behind it).
constexpr long kKeepBehind = 64L << 20;
}  // namespace

LogReader::LogReader(const std::string& path, std::size_t depth, Source source) : depth_(depth) {
  if (source == Source::Auto) {
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    struct stat st {};
    if (fd_ >= 0 && ::fstat(fd_, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0)
      map_ = LogMapping::map(fd_, static_cast<long>(st.st_size));
    if (map_) return;
  }
  stream_ = std::make_unique<LcmStreamReader>(path, depth_);
}

LogReader::~LogReader() {
  stream_.reset();
  if (fd_ >= 0) ::close(fd_);
}

bool LogReader::grewSinceMapped() const {
  struct stat st {};
  return map_->shrunkFrom() < 0 && ::fstat(fd_, &st) == 0 && static_cast<long>(st.st_size) > map_->size();
}

// The rest of the file, written after it was mapped: LCM's reader on the same open file, at the
// position the mapped reader stands at, with its bookkeeping.
const lcm::LogEvent* LogReader::handOver(bool resync_first) {
  map_done_ = true;
  stream_ = std::make_unique<LcmStreamReader>("/proc/self/fd/" + std::to_string(fd_), depth_, pos_, state_,
                                              resync_first);
  return stream_->good() ? stream_->next() : nullptr;
}

void LogReader::checkShrunk() {
  struct stat st {};
  const long now = ::fstat(fd_, &st) == 0 ? static_cast<long>(st.st_size) : -1;
  if (map_->shrunkFrom() >= 0 || (now >= 0 && now < map_->size()))
    state_.damage.shrank_to = now >= 0 ? now : map_->shrunkFrom();
}

const lcm::LogEvent* LogReader::nextMapped() {
  const unsigned char* bytes = map_->bytes();
  const long size = map_->size();
  for (;;) {
    MappedEvent e;
    const Parse r = parseEventAt(bytes, size, pos_, e);
    // The mapping ends here but the file goes on: it was written since.
    if ((r == Parse::End || r == Parse::EventAtEnd) && grewSinceMapped()) return handOver(false);
    if (r == Parse::Event || r == Parse::EventAtEnd) {
      state_.onEvent(e.eventnum, e.end);
      pos_ = e.end;
      if (e.begin - released_to_ > 2 * kKeepBehind) {
        map_->release(released_to_, e.begin - kKeepBehind);
        released_to_ = e.begin - kKeepBehind;
      }
      out_.eventnum = e.eventnum;
      out_.timestamp = e.timestamp;
      out_.channel.assign(e.channel, static_cast<std::size_t>(e.channellen));
      out_.datalen = e.datalen;
      out_.data = const_cast<unsigned char*>(e.data);
      return &out_;
    }
    // A bad header or the end: the next sync word after the last whole event (as with LCM's reader).
    const long from = state_.resyncSearchFrom(size);
    const long next = from < 0 ? -1 : findSyncWord(bytes, size, from);
    if (next < 0) {
      if (from >= 0 && grewSinceMapped()) return handOver(true);  // the search goes on in what was written since
      checkShrunk();
      map_done_ = true;
      return nullptr;
    }
    state_.onResync(next);
    pos_ = next;
  }
}

const lcm::LogEvent* LogReader::next() {
  if (map_ && !map_done_) return nextMapped();
  return stream_ ? stream_->next() : nullptr;
}

std::shared_ptr<const void> LogReader::take() {
  if (stream_) return stream_->take();
  return map_;
}

long LogReader::position() const { return stream_ ? stream_->position() : pos_; }

LogDamage LogReader::damage() const {
  LogDamage d = stream_ ? stream_->state().damage : state_.damage;
  if (map_) d.shrank_to = state_.damage.shrank_to;
  return d;
}

}  // namespace stewart::daemon
