#pragma once
/// Explicit impedance control for torque-controlled robots (seed Ex.3.1). Pure, no allocation.
///
/// One degree of freedom, a mass M pushed by the control u and the measured external force f
/// (M a = u + f):
///
///   u = (M / M_d) (-k1 p - k2 v + f) - f      gives      M_d a + k2 v + k1 p = f.
///
/// The same law for an n-joint robot B(q) qdd + C(q, qd) qd + g(q) = tau + tau_ext, in joint
/// space with tau_ext = J^T f the measured external torque (diagonal M_d, K, D):
///
///   tau = B(q) M_d^-1 (-K (q - q_0) - D qd + tau_ext) - tau_ext + C(q, qd) qd + g(q)
///
/// gives M_d qdd + D qd + K (q - q_0) = tau_ext.

#include <span>

#include "model/dynamics.hpp"

namespace cobot_guard {

/// Prescribed 1-DOF impedance.
struct Impedance1Dof {
  double M_d = 0.0;  ///< desired mass [kg]
  double k1 = 0.0;   ///< desired stiffness [N/m]
  double k2 = 0.0;   ///< desired damping [N s/m]
};

/// seed Ex.3.1: the control force u [N] for the plant mass M [kg] at position p [m],
/// velocity v [m/s] and measured external force f [N].
[[nodiscard]] double explicit_impedance_1dof(const Impedance1Dof& law, double M, double p, double v,
                                             double f) noexcept;

/// Prescribed joint-space impedance, diagonal (one entry per joint).
struct JointImpedance {
  std::span<const double> M_d;  ///< [kg m^2] or [kg]
  std::span<const double> D;    ///< [N m s/rad] or [N s/m]
  std::span<const double> K;    ///< [N m/rad] or [N/m]
  std::span<const double> q_0;  ///< rest position
};

/// The joint torques of the law above for the measured external torque tau_ext. Needs
/// forward_kinematics(model, data, q); uses dyn.B, dyn.g, dyn.c and writes dyn.tau.
void explicit_impedance_joint(const RobotModel& model, const RobotData& data, DynamicsData& dyn,
                              const JointImpedance& law, std::span<const double> q,
                              std::span<const double> qd, std::span<const double> tau_ext,
                              std::span<double> tau) noexcept;

}  // namespace cobot_guard
