#pragma once
/// The simulated people: a parametric body of capsules, one or more per ISO/TS 15066 body
/// region, scaled by height, standing at a floor position with a heading, optionally reaching
/// a point with one hand. Proportions from Drillis and Contini's segment-length ratios.

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>

namespace cobot_guard::sim {

/// A capsule in the cell frame W with the ISO/TS 15066 body-region id of its surface.
struct LabeledCapsule {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double radius_m = 0.0;
  std::uint8_t region = 0;
};

enum class Hand { kLeft, kRight };

/// Pose of a person at one instant.
struct BodyPose {
  double height_m = 1.75;
  Eigen::Vector2d xy_m = Eigen::Vector2d::Zero();  ///< floor position in W
  double yaw_rad = 0.0;                            ///< heading, about W's z
  std::optional<Eigen::Vector3d> reach_target_W;   ///< the reaching hand points there
  Hand reach_hand = Hand::kRight;
};

inline constexpr std::size_t kBodyCapsules = 15;
using Body = std::array<LabeledCapsule, kBodyCapsules>;

/// Capsules of the body at `pose`: lower legs and thighs (12, 11), pelvis (7), belly (6),
/// chest (5), neck (3), head (1), upper arms (8), lower arms (9), hands (10). The reaching arm
/// is straight from the shoulder towards the target, its hand tip at the target when the arm is
/// long enough, else at full reach.
[[nodiscard]] Body body_capsules(const BodyPose& pose) noexcept;

/// Length shoulder to fingertip [m] for a body of this height.
[[nodiscard]] double arm_reach_m(double height_m) noexcept;

}  // namespace cobot_guard::sim
