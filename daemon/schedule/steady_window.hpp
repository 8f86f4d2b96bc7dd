// A fixed-capacity ring of timed 6-vectors (leg readings or measured poses)
// with the statistics the dwell logic needs: per-component standard deviation
// over the last T µs. No allocation after construction.
#pragma once

#include "kinematics/types.hpp"

#include <cstdint>
#include <vector>

namespace stewart::daemon {

class SteadyWindow {
 public:
  explicit SteadyWindow(std::size_t capacity) : buf_(capacity) {}
  void push(std::int64_t t, const Vec6& v);
  void clear() { n_ = 0; }
  /// Standard deviation per component over the samples with t ≥ since; returns their count.
  int spread(std::int64_t since, Vec6& out) const;
  /// True when the oldest kept sample is at or before `since` (the window is full).
  bool coversSince(std::int64_t since) const;
  /// Mean of the samples with t ≥ since (zero when none).
  Vec6 mean(std::int64_t since) const;

 private:
  struct Timed {
    std::int64_t t;
    Vec6 v;
  };
  const Timed& newest(std::size_t k) const { return buf_[(head_ + buf_.size() - 1 - k) % buf_.size()]; }
  std::vector<Timed> buf_;
  std::size_t head_ = 0, n_ = 0;
};

}  // namespace stewart::daemon
