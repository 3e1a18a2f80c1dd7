#include "model/robot_model.hpp"

#include <cassert>

namespace cobot_guard {

const char* to_string(DhConvention c) noexcept {
  return c == DhConvention::kStandard ? "standard" : "modified";
}

const char* to_string(JointType t) noexcept {
  return t == JointType::kRevolute ? "revolute" : "prismatic";
}

Eigen::Isometry3d dh_transform(DhConvention convention, const JointModel& joint,
                               double q) noexcept {
  const double theta = joint.theta_rad + (joint.type == JointType::kRevolute ? q : 0.0);
  const double d = joint.d_m + (joint.type == JointType::kPrismatic ? q : 0.0);
  const Eigen::AngleAxisd Rz(theta, Eigen::Vector3d::UnitZ());
  const Eigen::AngleAxisd Rx(joint.alpha_rad, Eigen::Vector3d::UnitX());
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  if (convention == DhConvention::kStandard) {
    // A_i = Rz(theta) Tz(d) Tx(a) Rx(alpha)
    X.rotate(Rz);
    X.translate(Eigen::Vector3d(0.0, 0.0, d));
    X.translate(Eigen::Vector3d(joint.a_m, 0.0, 0.0));
    X.rotate(Rx);
  } else {
    // A_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i)
    X.rotate(Rx);
    X.translate(Eigen::Vector3d(joint.a_m, 0.0, 0.0));
    X.rotate(Rz);
    X.translate(Eigen::Vector3d(0.0, 0.0, d));
  }
  return X;
}

void forward_kinematics(const RobotModel& model, RobotData& data,
                        std::span<const double> q) noexcept {
  const std::size_t n = model.dof();
  assert(q.size() == n && n <= kMaxJoints);
  data.X_BL[0].setIdentity();
  for (std::size_t i = 0; i < n; ++i) {
    const JointModel& joint = model.joints[i];
    data.X_BL[i + 1] = data.X_BL[i] * dh_transform(model.convention, joint, q[i]);
    if (model.convention == DhConvention::kStandard) {
      data.X_BJ[i] = data.X_BL[i];  // joint i+1 turns about z_i
    } else {
      data.X_BJ[i] = data.X_BL[i + 1];  // joint i+1 turns about z_{i+1}
    }
  }
  data.X_BT = data.X_BL[n] * model.X_NT;
}

}  // namespace cobot_guard
