#pragma once
/// Jacobians, inertia matrix, gravity torques, inverse dynamics and energies of a serial robot
/// (seed Ex.1). Every function writes into preallocated RobotData / fixed-capacity Eigen types
/// and allocates nothing. Call forward_kinematics(model, data, q) first where noted.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <span>

#include "model/robot_model.hpp"

namespace cobot_guard {

/// Fixed-capacity dynamic-size Eigen types: no heap, size set per robot.
using VectorXn = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxJoints, 1>;
using MatrixXn = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxJoints, kMaxJoints>;
using Matrix6Xn = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxJoints>;

/// Inertial parameters of one link, linear form (about the link frame origin, in the link
/// frame): mass, first moment h = m p_LCom, inertia I_O = I_Com + m (|c|^2 1 - c c^T).
struct LinkParams {
  double m = 0.0;                                   ///< [kg]
  Eigen::Vector3d h_L = Eigen::Vector3d::Zero();    ///< [kg m]
  Eigen::Matrix3d I_O_L = Eigen::Matrix3d::Zero();  ///< [kg m^2]
};

/// Number of standard dynamic parameters per link.
inline constexpr std::size_t kParamsPerLink = 10;

/// Names of the 10 standard parameters of link i (1-based), in Pi order:
/// m, mx, my, mz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz (first moments and inertia about the frame
/// origin). Writes e.g. "m_2", "mx_2", "Izz_2".
std::string parameter_name(std::size_t link, std::size_t k);

/// Linear-form parameters of every link from the model (payload added to the last link at the
/// tool centre point).
void link_params(const RobotModel& model, std::span<LinkParams> out) noexcept;

/// Parameters from the stacked standard vector Pi (10 per link) and back.
void params_from_vector(std::span<const double> Pi, std::span<LinkParams> out) noexcept;
void params_to_vector(std::span<const LinkParams> params, std::span<double> Pi) noexcept;

/// Workspace of the dynamics algorithms (kept apart from RobotData so kinematics-only users
/// carry none of it).
struct DynamicsData {
  Matrix6Xn J;   ///< scratch Jacobian
  MatrixXn B;    ///< inertia matrix [kg m^2 / kg]
  VectorXn g;    ///< gravity torques [N m / N]
  VectorXn c;    ///< Coriolis and centrifugal torques C(q, qd) qd
  VectorXn tau;  ///< inverse dynamics result
  std::array<LinkParams, kMaxJoints> params{};
  // Recursive Newton-Euler state per DH frame (0 = base), in B.
  std::array<Eigen::Vector3d, kMaxJoints + 1> w{};   ///< angular velocity
  std::array<Eigen::Vector3d, kMaxJoints + 1> dw{};  ///< angular acceleration
  std::array<Eigen::Vector3d, kMaxJoints + 1> v{};   ///< velocity of the frame origin
  std::array<Eigen::Vector3d, kMaxJoints + 1> a{};   ///< acceleration of the frame origin
  std::array<Eigen::Vector3d, kMaxJoints + 2> f{};   ///< force on link i from link i-1
  std::array<Eigen::Vector3d, kMaxJoints + 2> n{};   ///< moment about O_i, same
};

/// Geometric Jacobian (6 x n, linear rows first, in B) of the point p_BP fixed on link
/// `link` (1..n; 0 is the base: all zero). seed Ex.1: column j is [z_{j-1}; 0] for a
/// prismatic joint and [z_{j-1} x (p - p_{j-1}); z_{j-1}] for a revolute one, zero for j > link.
/// Needs forward_kinematics.
void point_jacobian(const RobotModel& model, const RobotData& data, std::size_t link,
                    const Eigen::Vector3d& p_BP, Matrix6Xn& J) noexcept;

/// Jacobian at the centre of mass of link `link` (1..n). Needs forward_kinematics.
void com_jacobian(const RobotModel& model, const RobotData& data, std::size_t link,
                  Matrix6Xn& J) noexcept;

/// seed Ex.1.1: B(q) = sum_i m_i J_P^(li)T J_P^(li) + J_O^(li)T R_i I_i R_i^T J_O^(li).
/// Writes dyn.B. Needs forward_kinematics.
void inertia_matrix(const RobotModel& model, const RobotData& data, DynamicsData& dyn) noexcept;

/// seed Ex.1.2: g(q) = -sum_i m_i J_P^(li)T g0, with g0 = model.g_B. Writes dyn.g.
/// Needs forward_kinematics.
void gravity_torques(const RobotModel& model, const RobotData& data, DynamicsData& dyn) noexcept;

/// Recursive Newton-Euler inverse dynamics in the base frame with the given link parameters:
/// tau = B(q) qdd + C(q, qd) qd + g(q) for gravity g_B (pass zero to drop gravity).
/// Writes dyn.tau. Needs forward_kinematics.
void inverse_dynamics(const RobotModel& model, const RobotData& data, DynamicsData& dyn,
                      std::span<const LinkParams> params, std::span<const double> qd,
                      std::span<const double> qdd, const Eigen::Vector3d& g_B) noexcept;

/// C(q, qd) qd by inverse dynamics with qdd = 0 and no gravity, model parameters.
/// Writes dyn.c. Needs forward_kinematics.
void coriolis_torques(const RobotModel& model, const RobotData& data, DynamicsData& dyn,
                      std::span<const double> qd) noexcept;

/// Reflected mass of the robot at the point p_BP on `link` along the unit direction u_B
/// (ISO/TS 15066 reference: m_u = 1 / (u^T J_P B^-1 J_P^T u)) [kg]; the payload is in B when
/// the model has one. Needs forward_kinematics; computes dyn.B and dyn.J. Returns +inf when
/// the point cannot move along u (u^T J_P B^-1 J_P^T u = 0) and 0 for a non-finite result.
[[nodiscard]] double reflected_mass(const RobotModel& model, const RobotData& data,
                                    DynamicsData& dyn, std::size_t link,
                                    const Eigen::Vector3d& p_BP,
                                    const Eigen::Vector3d& u_B) noexcept;

/// The same from B(q) already factored (`B_llt`) and the Jacobian J of the point already
/// computed: for several points at one configuration, B is built and factored once.
[[nodiscard]] double reflected_mass(const Eigen::LLT<MatrixXn>& B_llt, const Matrix6Xn& J,
                                    const Eigen::Vector3d& u_B) noexcept;

/// Kinetic energy sum_i 1/2 m_i |v_Ci|^2 + 1/2 w_i^T I_i w_i from the link velocities
/// (not from B) [J]. Needs forward_kinematics.
[[nodiscard]] double kinetic_energy(const RobotModel& model, const RobotData& data,
                                    DynamicsData& dyn, std::span<const double> qd) noexcept;

/// Potential energy -sum_i m_i g0^T p_Ci from the link heights (not from g) [J], zero at the
/// base origin. Needs forward_kinematics.
[[nodiscard]] double potential_energy(const RobotModel& model, const RobotData& data) noexcept;

}  // namespace cobot_guard
