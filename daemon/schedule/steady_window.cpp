#include "daemon/schedule/steady_window.hpp"

#include <algorithm>

namespace stewart::daemon {

void SteadyWindow::push(std::int64_t t, const Vec6& v) {
  buf_[head_] = {t, v};
  head_ = (head_ + 1) % buf_.size();
  n_ = std::min(n_ + 1, buf_.size());
}

int SteadyWindow::spread(std::int64_t since, Vec6& out) const {
  Vec6 sum = Vec6::Zero(), sq = Vec6::Zero();
  int count = 0;
  const Vec6 ref = n_ ? newest(0).v : Vec6::Zero();
  for (std::size_t k = 0; k < n_; ++k) {
    const Timed& s = newest(k);
    if (s.t < since) break;
    const Vec6 d = s.v - ref;  // about the newest sample, for precision
    sum += d;
    sq += d.cwiseAbs2();
    ++count;
  }
  if (count < 2) {
    out.setZero();
    return count;
  }
  const Vec6 mean = sum / count;
  out = ((sq / count - mean.cwiseAbs2()).cwiseMax(0.0) * (double(count) / (count - 1))).cwiseSqrt();
  return count;
}

bool SteadyWindow::coversSince(std::int64_t since) const {
  if (n_ == 0) return false;
  return newest(n_ - 1).t <= since;
}

Vec6 SteadyWindow::mean(std::int64_t since) const {
  Vec6 sum = Vec6::Zero();
  int count = 0;
  for (std::size_t k = 0; k < n_; ++k) {
    const Timed& s = newest(k);
    if (s.t < since) break;
    sum += s.v;
    ++count;
  }
  return count ? Vec6(sum / count) : Vec6::Zero();
}

}  // namespace stewart::daemon
