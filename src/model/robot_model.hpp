#pragma once
/// Robot description (Model) and the workspace of its algorithms (Data), Pinocchio style.
/// Frames: B robot base, Li link i (DH frame i, 1-based), N the last DH frame (the flange),
/// T the tool centre point. Joint i moves link i.

#include <Eigen/Geometry>
#include <array>
#include <span>
#include <string>
#include <vector>

#include "core/types.hpp"

namespace cobot_guard {

enum class DhConvention {
  kStandard,  ///< A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i); joint i turns about z_{i-1}
  kModified,  ///< Craig: A_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i); joint about z_i
};

enum class JointType { kRevolute, kPrismatic };

const char* to_string(DhConvention c) noexcept;
const char* to_string(JointType t) noexcept;

/// One DH row and the limits of its joint. For the modified convention a_m and alpha_rad are
/// a_{i-1} and alpha_{i-1}, as in Craig's table.
struct JointModel {
  std::string name;
  JointType type = JointType::kRevolute;
  double a_m = 0.0;
  double alpha_rad = 0.0;
  double d_m = 0.0;               ///< constant part of d [m]; a prismatic joint adds q
  double theta_rad = 0.0;         ///< constant part of theta [rad]; a revolute joint adds q
  double position_min = 0.0;      ///< [rad] or [m]
  double position_max = 0.0;      ///< [rad] or [m]
  double velocity_max = 0.0;      ///< [rad/s] or [m/s]
  double acceleration_max = 0.0;  ///< [rad/s^2] or [m/s^2]
};

/// A collision capsule: the segment p_LA to p_LB in the link frame, swept by a sphere.
struct Capsule {
  Eigen::Vector3d p_LA = Eigen::Vector3d::Zero();  ///< [m]
  Eigen::Vector3d p_LB = Eigen::Vector3d::Zero();  ///< [m]
  double radius_m = 0.0;
};

/// Inertial data of a link, in its own DH frame.
struct LinkInertia {
  double mass_kg = 0.0;
  Eigen::Vector3d p_LCom = Eigen::Vector3d::Zero();   ///< centre of mass [m]
  Eigen::Matrix3d I_Com_L = Eigen::Matrix3d::Zero();  ///< about the centre of mass [kg m^2]
};

struct LinkModel {
  std::string name;
  std::vector<Capsule> capsules;
  LinkInertia inertia;
};

/// Constant description of a serial robot. Built once by config, read by every algorithm.
struct RobotModel {
  std::string name;
  DhConvention convention = DhConvention::kStandard;
  std::vector<JointModel> joints;                          ///< one per DH row, base to tip
  std::vector<LinkModel> links;                            ///< links[i] is moved by joints[i]
  Eigen::Isometry3d X_NT = Eigen::Isometry3d::Identity();  ///< tool centre point in N
  double payload_kg = 0.0;
  Eigen::Vector3d g_B = Eigen::Vector3d(0.0, 0.0, -9.81);  ///< gravity in B [m/s^2]

  [[nodiscard]] std::size_t dof() const noexcept { return joints.size(); }
};

/// Workspace of the kinematic algorithms: sized once, reused every cycle.
struct RobotData {
  /// X_BL[i]: pose of DH frame i in B; X_BL[0] is the base (identity), X_BL[n] is N.
  std::array<Eigen::Isometry3d, kMaxJoints + 1> X_BL{};
  /// Axis of joint i+1 as a frame in B: its origin lies on the axis and its z is the axis
  /// (z_{i} at p_{i} for standard DH, z_{i+1} at p_{i+1} for modified DH).
  std::array<Eigen::Isometry3d, kMaxJoints> X_BJ{};
  Eigen::Isometry3d X_BT = Eigen::Isometry3d::Identity();  ///< tool centre point in B
};

/// Transform of one DH row at joint value q (adds q to theta or d by joint type).
[[nodiscard]] Eigen::Isometry3d dh_transform(DhConvention convention, const JointModel& joint,
                                             double q) noexcept;

/// Forward kinematics: fills data.X_BL, data.X_BJ and data.X_BT for joint positions q
/// (q.size() == model.dof(), at most kMaxJoints). Allocates nothing.
void forward_kinematics(const RobotModel& model, RobotData& data,
                        std::span<const double> q) noexcept;

}  // namespace cobot_guard
