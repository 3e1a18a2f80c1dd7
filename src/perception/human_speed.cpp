#include "perception/human_speed.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "perception/geometry.hpp"

namespace cobot_guard {

HumanSpeedTracker::HumanSpeedTracker(const HumanSpeedParams& params, std::size_t max_voxels)
    : params_(params), ring_(std::max<std::size_t>(params.window_frames, 3)) {
  for (Frame& f : ring_)
    f.c_B.reserve(max_voxels);
}

void HumanSpeedTracker::add_frame(std::int64_t t_ns, std::span<const Voxel> voxels) noexcept {
  Frame& f = ring_[next_];
  f.t_ns = t_ns;
  f.c_B.clear();
  f.overflow = voxels.size() > f.c_B.capacity();
  for (std::size_t i = 0; i < voxels.size() && i < f.c_B.capacity(); ++i)
    f.c_B.push_back(voxels[i].c_B);
  next_ = (next_ + 1) % ring_.size();
  count_ = std::min(count_ + 1, ring_.size());
}

void HumanSpeedTracker::clear() noexcept {
  count_ = 0;
}

HumanSpeedEstimate HumanSpeedTracker::estimate(std::span<const CapsuleB> robot) const noexcept {
  HumanSpeedEstimate e;
  const std::size_t n = count_;
  if (n < 3 || robot.empty())
    return e;
  // Oldest to newest: t relative to the newest [s], d the frame's distance to the robot now.
  std::array<double, 64> t{}, d{};
  const std::size_t m = std::min<std::size_t>(n, t.size());
  const std::size_t newest = (next_ + ring_.size() - 1) % ring_.size();
  for (std::size_t j = 0; j < m; ++j) {
    const Frame& f = ring_[(next_ + ring_.size() - m + j) % ring_.size()];
    if (f.c_B.empty() || f.overflow)
      return e;
    t[j] = static_cast<double>(f.t_ns - ring_[newest].t_ns) * 1e-9;
    if (j > 0 && t[j] - t[j - 1] > params_.max_gap_s)
      return e;
    double best = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& c : f.c_B) {
      for (const CapsuleB& cap : robot) {
        const double dist = (c - closest_on_segment(cap.a, cap.b, c)).norm() - cap.radius_m;
        best = std::min(best, dist);
      }
    }
    d[j] = best;
  }
  double tm = 0.0, dm = 0.0;
  for (std::size_t j = 0; j < m; ++j) {
    tm += t[j];
    dm += d[j];
  }
  tm /= static_cast<double>(m);
  dm /= static_cast<double>(m);
  double stt = 0.0, std_ = 0.0;
  for (std::size_t j = 0; j < m; ++j) {
    stt += (t[j] - tm) * (t[j] - tm);
    std_ += (t[j] - tm) * (d[j] - dm);
  }
  if (!(stt > 0.0))
    return e;
  const double b = std_ / stt;
  double rss = 0.0;
  for (std::size_t j = 0; j < m; ++j) {
    const double r = d[j] - (dm + b * (t[j] - tm));
    rss += r * r;
  }
  const double se = std::sqrt(rss / static_cast<double>(m - 2) / stt);
  e.approach_m_per_s = -b;
  e.upper_m_per_s = -b + params_.confidence_k * se;
  e.frames = m;
  e.known = std::isfinite(e.upper_m_per_s);
  return e;
}

}  // namespace cobot_guard
