#pragma once
/// Orocos KDL chain of a robot model: the independent oracle of the kinematics and dynamics
/// tests and the baseline of the benchmarks (header-only; link orocos-kdl).

#include <kdl/chain.hpp>
#include <kdl/frames.hpp>

#include "model/robot_model.hpp"

namespace cobot_guard::test {

/// Standard DH: one segment per joint, the joint about z_{i-1} then Frame::DH(a, alpha, d,
/// theta0). Modified (Craig): a fixed segment Rx(alpha_{i-1}) Tx(a_{i-1}), then the joint about
/// z_i with Rz(theta0) Tz(d_i). Link inertias (about the centre of mass, in frame i) ride on
/// the segment whose tip is frame i, built with KDL's own frame algebra.
inline KDL::Chain kdl_chain(const RobotModel& m) {
  KDL::Chain chain;
  for (std::size_t i = 0; i < m.dof(); ++i) {
    const JointModel& j = m.joints[i];
    const LinkInertia& li = m.links[i].inertia;
    const Eigen::Matrix3d& I = li.I_Com_L;
    const KDL::RigidBodyInertia inertia(
        li.mass_kg, KDL::Vector(li.p_LCom.x(), li.p_LCom.y(), li.p_LCom.z()),
        KDL::RotationalInertia(I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2)));
    const KDL::Joint joint(j.type == JointType::kRevolute ? KDL::Joint::RotZ : KDL::Joint::TransZ);
    if (m.convention == DhConvention::kStandard) {
      chain.addSegment(
          KDL::Segment(joint, KDL::Frame::DH(j.a_m, j.alpha_rad, j.d_m, j.theta_rad), inertia));
    } else {
      chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None),
                                    KDL::Frame::DH_Craig1989(j.a_m, j.alpha_rad, 0.0, 0.0)));
      chain.addSegment(
          KDL::Segment(joint, KDL::Frame::DH_Craig1989(0.0, 0.0, j.d_m, j.theta_rad), inertia));
    }
  }
  return chain;
}

/// KDL segment count whose tip is DH frame i (1-based).
inline int kdl_segment_of_frame(const RobotModel& m, std::size_t i) {
  return m.convention == DhConvention::kStandard ? static_cast<int>(i) : static_cast<int>(2 * i);
}

}  // namespace cobot_guard::test
