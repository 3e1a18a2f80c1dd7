#include "sim/ground_truth.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cobot_guard::sim {

SegmentPair segment_distance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                             const Eigen::Vector3d& q0, const Eigen::Vector3d& q1) noexcept {
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.dot(d1), e = d2.dot(d2), f = d2.dot(r);
  constexpr double kEps = 1e-15;
  double s = 0.0, t = 0.0;
  if (a <= kEps && e <= kEps) {
    s = t = 0.0;
  } else if (a <= kEps) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kEps) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > kEps ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  SegmentPair out;
  out.on_p = p0 + s * d1;
  out.on_q = q0 + t * d2;
  out.distance = (out.on_p - out.on_q).norm();
  return out;
}

TrueSeparation true_separation(std::span<const LabeledCapsule> people,
                               std::span<const LabeledCapsule> robot) noexcept {
  TrueSeparation best;
  best.distance_m = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < people.size(); ++i) {
    for (std::size_t j = 0; j < robot.size(); ++j) {
      const SegmentPair s = segment_distance(people[i].a, people[i].b, robot[j].a, robot[j].b);
      const double d = s.distance - people[i].radius_m - robot[j].radius_m;
      if (d < best.distance_m) {
        best = {d, people[i].region, i, j};
      }
    }
  }
  return best;
}

double capsule_box_distance(const LabeledCapsule& c, const Eigen::AlignedBox3d& box) noexcept {
  const auto at = [&](double t) {
    return box.exteriorDistance(Eigen::Vector3d(c.a + t * (c.b - c.a)));
  };
  const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
  double lo = 0.0, hi = 1.0;
  while (hi - lo > 1e-9) {
    const double m1 = hi - phi * (hi - lo), m2 = lo + phi * (hi - lo);
    if (at(m1) <= at(m2))
      hi = m2;
    else
      lo = m1;
  }
  const double d = std::min({at(0.0), at(1.0), at(0.5 * (lo + hi))});
  return std::max(0.0, d - c.radius_m);
}

}  // namespace cobot_guard::sim
