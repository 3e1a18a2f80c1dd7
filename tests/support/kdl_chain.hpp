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

#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/jntspaceinertiamatrix.hpp>

#include <Eigen/Cholesky>
#include <vector>

namespace cobot_guard::test {

/// The robot's mass reflected at point p_B of DH frame `link` (1-based) along the unit vector
/// u_B, from KDL alone: 1 / (u^T J_P B^-1 J_P^T u), J_P the point's linear Jacobian
/// (ChainJntToJacSolver, reference point moved to p) and B KDL's joint-space inertia matrix
/// (ChainDynParam::JntToMass). Payload and tool are not in the chain (add them to the last
/// link's inertia before building it if a model has any).
inline double kdl_reflected_mass(const RobotModel& m, const std::vector<double>& q,
                                 std::size_t link, const Eigen::Vector3d& p_B,
                                 const Eigen::Vector3d& u_B) {
  const KDL::Chain chain = kdl_chain(m);
  KDL::JntArray jq(static_cast<unsigned>(m.dof()));
  for (std::size_t i = 0; i < m.dof(); ++i)
    jq(static_cast<unsigned>(i)) = q[i];
  KDL::ChainJntToJacSolver jac_solver(chain);
  KDL::Jacobian J(static_cast<unsigned>(m.dof()));
  jac_solver.JntToJac(jq, J, kdl_segment_of_frame(m, link));
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::Frame tip;
  fk.JntToCart(jq, tip, kdl_segment_of_frame(m, link));
  J.changeRefPoint(KDL::Vector(p_B.x(), p_B.y(), p_B.z()) - tip.p);
  KDL::ChainDynParam dyn(chain, KDL::Vector(m.g_B.x(), m.g_B.y(), m.g_B.z()));
  KDL::JntSpaceInertiaMatrix B(static_cast<unsigned>(m.dof()));
  dyn.JntToMass(jq, B);
  const Eigen::MatrixXd JP = J.data.topRows(3);
  const Eigen::MatrixXd Bm = B.data;
  const double inv = u_B.dot(JP * Bm.llt().solve(JP.transpose() * u_B));
  return 1.0 / inv;
}

}  // namespace cobot_guard::test
