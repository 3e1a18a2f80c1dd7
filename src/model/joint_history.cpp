#include "model/joint_history.hpp"

#include <algorithm>

namespace cobot_guard {

void JointHistory::push(std::int64_t stamp_ns, std::span<const double> q) noexcept {
  if (count_ > 0 && stamp_ns < nth(count_ - 1).stamp_ns)
    return;
  n_ = std::min(q.size(), kMaxJoints);
  Entry& e = ring_[next_];
  e.stamp_ns = stamp_ns;
  std::copy_n(q.begin(), n_, e.q.begin());
  next_ = (next_ + 1) % kCapacity;
  count_ = std::min(count_ + 1, kCapacity);
}

const JointHistory::Entry& JointHistory::nth(std::size_t i) const noexcept {
  return ring_[(next_ + kCapacity - count_ + i) % kCapacity];
}

bool JointHistory::at(std::int64_t stamp_ns, std::span<double> q) const noexcept {
  if (count_ == 0)
    return false;
  const std::size_t n = std::min(n_, q.size());
  const Entry& newest = nth(count_ - 1);
  if (stamp_ns >= newest.stamp_ns) {
    std::copy_n(newest.q.begin(), n, q.begin());
    return true;
  }
  // Binary search for the first entry newer than stamp_ns (entries are in stamp order).
  std::size_t lo = 0, hi = count_ - 1;  // nth(hi) is newer than stamp_ns
  if (stamp_ns < nth(0).stamp_ns) {
    std::copy_n(nth(0).q.begin(), n, q.begin());
    return true;
  }
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    (nth(mid).stamp_ns <= stamp_ns ? lo : hi) = mid;
  }
  const Entry& a = nth(lo);
  const Entry& b = nth(hi);
  const double span = static_cast<double>(b.stamp_ns - a.stamp_ns);
  const double f = span > 0.0 ? static_cast<double>(stamp_ns - a.stamp_ns) / span : 1.0;
  for (std::size_t i = 0; i < n; ++i)
    q[i] = a.q[i] + f * (b.q[i] - a.q[i]);
  return true;
}

}  // namespace cobot_guard
