#include "daemon/leg_buffer.hpp"

namespace stewart::daemon {

LegBuffer::LegBuffer(int capacity, std::int64_t clock_jump_us)
    : capacity_(capacity), clock_jump_us_(clock_jump_us), ring_(static_cast<std::size_t>(capacity)) {}

void LegBuffer::startEpoch() {
  head_ = 0;
  size_ = 0;
  have_seq_ = false;
  ++epochs_;
}

std::int64_t LegBuffer::epochs() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return epochs_;
}

LegPushResult LegBuffer::push(const LegSample& s) {
  LegPushResult r;
  if (!s.q.allFinite()) {
    r.reason = Reason::LegNonFinite;
    return r;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  Reason epoch = Reason::None;
  if (size_ > 0) {
    const std::int64_t newest_utime = get(size_ - 1).utime;
    // A late reading is never newer than the newest one: an old seq with a newer utime is a
    // publisher that started counting again.
    if (have_seq_ && s.seq <= newest_seq_ && s.utime > newest_utime) epoch = Reason::LegPublisherRestart;
    else if (s.utime < newest_utime - clock_jump_us_) epoch = Reason::LegClockBackwards;
  }
  if (epoch != Reason::None) startEpoch();
  const bool out_of_order = have_seq_ && s.seq < newest_seq_;
  if (have_seq_ && s.seq == newest_seq_) {
    r.reason = Reason::LegDuplicateSeq;
    return r;
  }
  if (out_of_order) {
    // A late reading: refuse it only when its seq is already stored.
    for (int i = size_ - 1; i >= 0; --i)
      if (get(i).seq == s.seq) {
        r.reason = Reason::LegDuplicateSeq;
        return r;
      }
    r.reason = Reason::LegOutOfOrderSeq;
  } else {
    newest_seq_ = s.seq;
    have_seq_ = true;
  }
  if (size_ == capacity_) {  // overwrite the oldest
    head_ = (head_ + 1) % capacity_;
    --size_;
    r.overwrote_oldest = true;
  }
  // Insert keeping utime order (almost always at the end).
  int pos = size_;
  while (pos > 0 && get(pos - 1).utime > s.utime) {
    get(pos) = get(pos - 1);
    --pos;
  }
  get(pos) = s;
  ++size_;
  r.accepted = true;
  if (epoch != Reason::None) r.reason = epoch;
  return r;
}

LegLookup LegBuffer::at(std::int64_t utime, std::int64_t hold_us) const {
  std::lock_guard<std::mutex> lock(mutex_);
  LegLookup out;
  if (size_ == 0) return out;
  const LegSample& newest = get(size_ - 1);
  if (utime >= newest.utime) {
    if (utime - newest.utime <= hold_us) {
      out.status = utime == newest.utime ? LegLookupStatus::Interpolated : LegLookupStatus::Held;
      out.q = newest.q;
    }
    return out;
  }
  if (utime < get(0).utime) return out;
  // Binary search: first index with utime > target.
  int lo = 0, hi = size_ - 1;
  while (lo < hi) {
    const int mid = (lo + hi) / 2;
    if (get(mid).utime > utime) hi = mid;
    else lo = mid + 1;
  }
  const LegSample& b = get(lo);
  const LegSample& a = get(lo - 1);
  const double span = static_cast<double>(b.utime - a.utime);
  const double w = span > 0 ? static_cast<double>(utime - a.utime) / span : 0.0;
  out.q = (1.0 - w) * a.q + w * b.q;
  out.status = LegLookupStatus::Interpolated;
  return out;
}

int LegBuffer::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return size_;
}

}  // namespace stewart::daemon
