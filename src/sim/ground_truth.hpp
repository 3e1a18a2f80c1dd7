#pragma once
/// Ground truth of the simulated cell: exact capsule-capsule distances between people and robot.

#include <Eigen/Geometry>
#include <span>

#include "sim/body.hpp"

namespace cobot_guard::sim {

/// Closest points of the segments p0-p1 and q0-q1 (Ericson, Real-Time Collision Detection 5.1.9).
struct SegmentPair {
  double distance = 0.0;
  Eigen::Vector3d on_p = Eigen::Vector3d::Zero();
  Eigen::Vector3d on_q = Eigen::Vector3d::Zero();
};
[[nodiscard]] SegmentPair segment_distance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                           const Eigen::Vector3d& q0,
                                           const Eigen::Vector3d& q1) noexcept;

/// Minimum surface distance between two sets of capsules (<= 0: contact, value is the
/// negated penetration depth), with the region of the `people` capsule involved.
struct TrueSeparation {
  double distance_m = 0.0;
  std::uint8_t region = 0;
  std::size_t person_capsule = 0;
  std::size_t robot_capsule = 0;
};
[[nodiscard]] TrueSeparation true_separation(std::span<const LabeledCapsule> people,
                                             std::span<const LabeledCapsule> robot) noexcept;

/// Surface distance from a capsule to an axis-aligned box (0 when they touch or overlap): the
/// distance from a point of the segment to the box is convex along it, minimised by golden-
/// section search to 1e-9 of the segment, less the radius.
[[nodiscard]] double capsule_box_distance(const LabeledCapsule& c,
                                          const Eigen::AlignedBox3d& box) noexcept;

}  // namespace cobot_guard::sim
