#include "perception/geometry.hpp"

#include <algorithm>
#include <cmath>

namespace cobot_guard {

Eigen::Vector3d closest_on_segment(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                   const Eigen::Vector3d& p) noexcept {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return a + t * ab;
}

namespace {

double box_d2(const Eigen::Vector3d& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
              Eigen::Vector3d& q) noexcept {
  q = p.cwiseMax(lo).cwiseMin(hi);
  return (p - q).squaredNorm();
}

}  // namespace

SegmentBoxDistance segment_box_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                        const Eigen::Vector3d& lo,
                                        const Eigen::Vector3d& hi) noexcept {
  // f(t) = dist^2(a + t (b - a), box) is convex (squared distance to a convex set composed
  // with an affine map): golden-section search finds its minimum.
  const Eigen::Vector3d ab = b - a;
  Eigen::Vector3d q;
  const auto f = [&](double t) { return box_d2(a + t * ab, lo, hi, q); };
  double l = 0.0, r = 1.0;
  constexpr double kPhi = 0.6180339887498949;
  double x1 = r - kPhi * (r - l), x2 = l + kPhi * (r - l);
  double f1 = f(x1), f2 = f(x2);
  for (int i = 0; i < 48 && r - l > 1e-10; ++i) {
    if (f1 <= f2) {
      r = x2;
      x2 = x1;
      f2 = f1;
      x1 = r - kPhi * (r - l);
      f1 = f(x1);
    } else {
      l = x1;
      x1 = x2;
      f1 = f2;
      x2 = l + kPhi * (r - l);
      f2 = f(x2);
    }
  }
  // The ends too (the minimum of a convex function may sit at an end).
  double best_t = 0.5 * (l + r);
  double best = f(best_t);
  for (const double t : {0.0, 1.0}) {
    const double v = f(t);
    if (v < best) {
      best = v;
      best_t = t;
    }
  }
  SegmentBoxDistance d;
  d.on_segment = a + best_t * ab;
  box_d2(d.on_segment, lo, hi, d.on_box);
  d.distance = std::sqrt(best);
  return d;
}

}  // namespace cobot_guard
