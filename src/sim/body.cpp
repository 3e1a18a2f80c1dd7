#include "sim/body.hpp"

#include <cmath>

namespace cobot_guard::sim {

namespace {

// Segment-length ratios of height (Drillis and Contini).
constexpr double kKnee = 0.285, kHip = 0.530, kShoulder = 0.818, kChin = 0.870;
constexpr double kUpperArm = 0.186, kForearm = 0.146, kHand = 0.108;
constexpr double kShoulderHalfWidth = 0.129, kHipHalfWidth = 0.055;

}  // namespace

double arm_reach_m(double height_m) noexcept {
  return (kUpperArm + kForearm + kHand) * height_m;
}

Body body_capsules(const BodyPose& pose) noexcept {
  const double H = pose.height_m;
  Eigen::Isometry3d X_WH = Eigen::Isometry3d::Identity();  // body frame: x forward, z up
  X_WH.translation() = Eigen::Vector3d(pose.xy_m.x(), pose.xy_m.y(), 0.0);
  X_WH.rotate(Eigen::AngleAxisd(pose.yaw_rad, Eigen::Vector3d::UnitZ()));
  Body body{};
  std::size_t k = 0;
  const auto add = [&](const Eigen::Vector3d& a_H, const Eigen::Vector3d& b_H, double r,
                       std::uint8_t region) {
    body[k++] = LabeledCapsule{X_WH * a_H, X_WH * b_H, r * H, region};
  };
  for (const double side : {-1.0, 1.0}) {
    const double y = side * kHipHalfWidth * H;
    add({0, y, 0.04 * H}, {0, y, kKnee * H}, 0.03, 12);           // lower leg
    add({0, y, kKnee * H}, {0, y, (kHip - 0.03) * H}, 0.04, 11);  // thigh
  }
  add({0, -0.06 * H, kHip * H}, {0, 0.06 * H, kHip * H}, 0.06, 7);  // pelvis
  add({0, 0, 0.58 * H}, {0, 0, 0.64 * H}, 0.085, 6);                // belly
  add({0, 0, 0.67 * H}, {0, 0, 0.76 * H}, 0.09, 5);                 // chest
  add({0, 0, 0.82 * H}, {0, 0, 0.86 * H}, 0.025, 3);                // neck
  add({0, 0, 0.895 * H}, {0, 0, 0.945 * H}, 0.055, 1);              // head
  for (const double side : {-1.0, 1.0}) {
    const Hand hand = side > 0 ? Hand::kLeft : Hand::kRight;  // +y is the body's left
    const Eigen::Vector3d shoulder_H(0, side * kShoulderHalfWidth * H, kShoulder * H);
    Eigen::Vector3d dir_H(0, 0, -1);  // hanging
    double reach = arm_reach_m(H);
    if (pose.reach_target_W && pose.reach_hand == hand) {
      const Eigen::Vector3d to = X_WH.inverse() * *pose.reach_target_W - shoulder_H;
      if (to.norm() > 1e-6) {
        dir_H = to.normalized();
        reach = std::min(reach, to.norm());
      }
    }
    // Straight arm, segments in proportion to their lengths.
    const double total = kUpperArm + kForearm + kHand;
    const Eigen::Vector3d elbow = shoulder_H + dir_H * reach * kUpperArm / total;
    const Eigen::Vector3d wrist = elbow + dir_H * reach * kForearm / total;
    const double hand_r = 0.02;
    // The hand capsule ends one radius short of the fingertip, so the surface reaches it.
    const Eigen::Vector3d tip = wrist + dir_H * (reach * kHand / total - hand_r * H);
    add(shoulder_H, elbow, 0.025, 8);
    add(elbow, wrist, 0.02, 9);
    add(wrist, tip, hand_r, 10);
  }
  return body;
}

}  // namespace cobot_guard::sim
