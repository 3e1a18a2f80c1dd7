#pragma once
/// Closed-form geometry of the second distance channel, written in the project: capsule to
/// point and capsule to axis-aligned box. Pure, no allocation.

#include <Eigen/Core>

namespace cobot_guard {

/// Closest point to p on the segment a-b.
[[nodiscard]] Eigen::Vector3d closest_on_segment(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                                 const Eigen::Vector3d& p) noexcept;

/// Distance between the segment a-b and the axis-aligned box [lo, hi], with the closest points
/// (on the segment and in the box). Exact: the squared distance to the box is convex along the
/// segment, minimised by golden-section search to 1e-9 of the segment, then polished.
struct SegmentBoxDistance {
  double distance = 0.0;
  Eigen::Vector3d on_segment = Eigen::Vector3d::Zero();
  Eigen::Vector3d on_box = Eigen::Vector3d::Zero();
};
[[nodiscard]] SegmentBoxDistance segment_box_distance(const Eigen::Vector3d& a,
                                                      const Eigen::Vector3d& b,
                                                      const Eigen::Vector3d& lo,
                                                      const Eigen::Vector3d& hi) noexcept;

}  // namespace cobot_guard
