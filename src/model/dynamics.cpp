#include "model/dynamics.hpp"

#include <Eigen/Cholesky>
#include <cassert>
#include <cmath>
#include <limits>
#include <string>

namespace cobot_guard {

namespace {

Eigen::Matrix3d skew_square(const Eigen::Vector3d& c) {
  // |c|^2 1 - c c^T: the parallel-axis term per unit mass.
  return c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose();
}

/// Adds the Jacobian-formula contribution of a point mass or body to B and g.
void add_body(const RobotModel& model, const RobotData& data, std::size_t link, double mass,
              const Eigen::Vector3d& p_BC, const Eigen::Matrix3d* I_C_B, DynamicsData& dyn,
              bool want_B, bool want_g) noexcept {
  point_jacobian(model, data, link, p_BC, dyn.J);
  const std::size_t n = model.dof();
  const auto Jp = dyn.J.topRows<3>();
  if (want_B) {
    dyn.B.noalias() += mass * Jp.transpose() * Jp;
    if (I_C_B != nullptr) {
      const auto Jo = dyn.J.bottomRows<3>();
      dyn.B.noalias() += Jo.transpose() * (*I_C_B) * Jo;
    }
  }
  if (want_g) {
    for (std::size_t j = 0; j < n; ++j) {
      dyn.g[static_cast<Eigen::Index>(j)] -=
          mass * model.g_B.dot(Jp.col(static_cast<Eigen::Index>(j)));
    }
  }
}

void jacobian_sum(const RobotModel& model, const RobotData& data, DynamicsData& dyn, bool want_B,
                  bool want_g) noexcept {
  const std::size_t n = model.dof();
  const auto N = static_cast<Eigen::Index>(n);
  if (want_B)
    dyn.B.setZero(N, N);
  if (want_g)
    dyn.g.setZero(N);
  for (std::size_t i = 0; i < n; ++i) {
    const LinkInertia& li = model.links[i].inertia;
    const Eigen::Isometry3d& X_BL = data.X_BL[i + 1];
    const Eigen::Matrix3d I_C_B = X_BL.linear() * li.I_Com_L * X_BL.linear().transpose();
    add_body(model, data, i + 1, li.mass_kg, X_BL * li.p_LCom, &I_C_B, dyn, want_B, want_g);
  }
  if (model.payload_kg > 0.0) {
    add_body(model, data, n, model.payload_kg, data.X_BT.translation(), nullptr, dyn, want_B,
             want_g);
  }
}

}  // namespace

std::string parameter_name(std::size_t link, std::size_t k) {
  static const char* kNames[kParamsPerLink] = {"m",   "mx",  "my",  "mz",  "Ixx",
                                               "Ixy", "Ixz", "Iyy", "Iyz", "Izz"};
  return std::string(kNames[k % kParamsPerLink]) + "_" + std::to_string(link);
}

void link_params(const RobotModel& model, std::span<LinkParams> out) noexcept {
  const std::size_t n = model.dof();
  for (std::size_t i = 0; i < n; ++i) {
    const LinkInertia& li = model.links[i].inertia;
    out[i].m = li.mass_kg;
    out[i].h_L = li.mass_kg * li.p_LCom;
    out[i].I_O_L = li.I_Com_L + li.mass_kg * skew_square(li.p_LCom);
  }
  if (model.payload_kg > 0.0 && n > 0) {
    // A point mass at the tool centre point, expressed in the last link frame N.
    const Eigen::Vector3d p_NT = model.X_NT.translation();
    out[n - 1].m += model.payload_kg;
    out[n - 1].h_L += model.payload_kg * p_NT;
    out[n - 1].I_O_L += model.payload_kg * skew_square(p_NT);
  }
}

void params_from_vector(std::span<const double> Pi, std::span<LinkParams> out) noexcept {
  for (std::size_t i = 0; i < out.size(); ++i) {
    const double* p = Pi.data() + kParamsPerLink * i;
    out[i].m = p[0];
    out[i].h_L = Eigen::Vector3d(p[1], p[2], p[3]);
    out[i].I_O_L << p[4], p[5], p[6], p[5], p[7], p[8], p[6], p[8], p[9];
  }
}

void params_to_vector(std::span<const LinkParams> params, std::span<double> Pi) noexcept {
  for (std::size_t i = 0; i < params.size(); ++i) {
    double* p = Pi.data() + kParamsPerLink * i;
    const LinkParams& l = params[i];
    p[0] = l.m;
    p[1] = l.h_L.x();
    p[2] = l.h_L.y();
    p[3] = l.h_L.z();
    p[4] = l.I_O_L(0, 0);
    p[5] = l.I_O_L(0, 1);
    p[6] = l.I_O_L(0, 2);
    p[7] = l.I_O_L(1, 1);
    p[8] = l.I_O_L(1, 2);
    p[9] = l.I_O_L(2, 2);
  }
}

void point_jacobian(const RobotModel& model, const RobotData& data, std::size_t link,
                    const Eigen::Vector3d& p_BP, Matrix6Xn& J) noexcept {
  const std::size_t n = model.dof();
  assert(link <= n);
  J.setZero(6, static_cast<Eigen::Index>(n));
  for (std::size_t j = 0; j < link; ++j) {
    const Eigen::Vector3d z = data.X_BJ[j].linear().col(2);
    const auto col = static_cast<Eigen::Index>(j);
    if (model.joints[j].type == JointType::kPrismatic) {
      J.block<3, 1>(0, col) = z;
    } else {
      J.block<3, 1>(0, col) = z.cross(p_BP - data.X_BJ[j].translation());
      J.block<3, 1>(3, col) = z;
    }
  }
}

void com_jacobian(const RobotModel& model, const RobotData& data, std::size_t link,
                  Matrix6Xn& J) noexcept {
  point_jacobian(model, data, link, data.X_BL[link] * model.links[link - 1].inertia.p_LCom, J);
}

void inertia_matrix(const RobotModel& model, const RobotData& data, DynamicsData& dyn) noexcept {
  jacobian_sum(model, data, dyn, true, false);
}

void gravity_torques(const RobotModel& model, const RobotData& data, DynamicsData& dyn) noexcept {
  jacobian_sum(model, data, dyn, false, true);
}

// Recursive Newton-Euler, everything in B. Frame i (origin O_i) is fixed to link i; joint i
// turns about (or slides along) the axis z through a_i (data.X_BJ[i-1]).
// Forward: revolute  w_i = w_{i-1} + qd z,  dw_i = dw_{i-1} + qdd z + w_{i-1} x qd z,
//          the axis point a_i moves with link i-1, O_i with link i around it;
//          prismatic w_i = w_{i-1}, O_i moves with link i-1 plus qd z, qdd z + 2 w x qd z.
// Base acceleration -g (gravity as a fictitious upward acceleration).
// Backward, linear parameters (m, h = m c, I_O about O_i):
//   f_i = m a_Oi + dw x h + w x (w x h) + f_{i+1}
//   n_i = I_O dw + w x I_O w + h x a_Oi + n_{i+1} + (O_{i+1} - O_i) x f_{i+1}  (about O_i)
//   tau_i = z . (n_i + (O_i - a_i) x f_i) revolute, z . f_i prismatic.
void inverse_dynamics(const RobotModel& model, const RobotData& data, DynamicsData& dyn,
                      std::span<const LinkParams> params, std::span<const double> qd,
                      std::span<const double> qdd, const Eigen::Vector3d& g_B) noexcept {
  const std::size_t n = model.dof();
  dyn.w[0].setZero();
  dyn.dw[0].setZero();
  dyn.v[0].setZero();
  dyn.a[0] = -g_B;
  for (std::size_t i = 1; i <= n; ++i) {
    const Eigen::Vector3d z = data.X_BJ[i - 1].linear().col(2);
    const Eigen::Vector3d& a_i = data.X_BJ[i - 1].translation();
    const Eigen::Vector3d& O_prev = data.X_BL[i - 1].translation();
    const Eigen::Vector3d& O_i = data.X_BL[i].translation();
    const Eigen::Vector3d& w0 = dyn.w[i - 1];
    const Eigen::Vector3d& dw0 = dyn.dw[i - 1];
    if (model.joints[i - 1].type == JointType::kRevolute) {
      dyn.w[i] = w0 + qd[i - 1] * z;
      dyn.dw[i] = dw0 + qdd[i - 1] * z + w0.cross(qd[i - 1] * z);
      const Eigen::Vector3d r1 = a_i - O_prev;
      const Eigen::Vector3d r2 = O_i - a_i;
      const Eigen::Vector3d v_a = dyn.v[i - 1] + w0.cross(r1);
      const Eigen::Vector3d acc_a = dyn.a[i - 1] + dw0.cross(r1) + w0.cross(w0.cross(r1));
      dyn.v[i] = v_a + dyn.w[i].cross(r2);
      dyn.a[i] = acc_a + dyn.dw[i].cross(r2) + dyn.w[i].cross(dyn.w[i].cross(r2));
    } else {
      dyn.w[i] = w0;
      dyn.dw[i] = dw0;
      const Eigen::Vector3d r = O_i - O_prev;
      dyn.v[i] = dyn.v[i - 1] + w0.cross(r) + qd[i - 1] * z;
      dyn.a[i] = dyn.a[i - 1] + dw0.cross(r) + w0.cross(w0.cross(r)) + qdd[i - 1] * z +
                 2.0 * w0.cross(qd[i - 1] * z);
    }
  }
  dyn.f[n + 1].setZero();
  dyn.n[n + 1].setZero();
  dyn.tau.resize(static_cast<Eigen::Index>(n));
  for (std::size_t i = n; i >= 1; --i) {
    const Eigen::Matrix3d& R = data.X_BL[i].linear();
    const LinkParams& p = params[i - 1];
    const Eigen::Vector3d h = R * p.h_L;
    const Eigen::Matrix3d I = R * p.I_O_L * R.transpose();
    const Eigen::Vector3d& w = dyn.w[i];
    const Eigen::Vector3d& dw = dyn.dw[i];
    const Eigen::Vector3d& O_i = data.X_BL[i].translation();
    const Eigen::Vector3d r_next =
        (i < n ? data.X_BL[i + 1].translation() : O_i) - O_i;  // f[n+1] is zero anyway
    dyn.f[i] = p.m * dyn.a[i] + dw.cross(h) + w.cross(w.cross(h)) + dyn.f[i + 1];
    dyn.n[i] =
        I * dw + w.cross(I * w) + h.cross(dyn.a[i]) + dyn.n[i + 1] + r_next.cross(dyn.f[i + 1]);
    const Eigen::Vector3d z = data.X_BJ[i - 1].linear().col(2);
    const auto row = static_cast<Eigen::Index>(i - 1);
    if (model.joints[i - 1].type == JointType::kRevolute) {
      const Eigen::Vector3d arm = O_i - data.X_BJ[i - 1].translation();
      dyn.tau[row] = z.dot(dyn.n[i] + arm.cross(dyn.f[i]));
    } else {
      dyn.tau[row] = z.dot(dyn.f[i]);
    }
  }
}

void coriolis_torques(const RobotModel& model, const RobotData& data, DynamicsData& dyn,
                      std::span<const double> qd) noexcept {
  const std::size_t n = model.dof();
  link_params(model, std::span(dyn.params.data(), n));
  std::array<double, kMaxJoints> zero{};
  inverse_dynamics(model, data, dyn, std::span<const LinkParams>(dyn.params.data(), n), qd,
                   std::span<const double>(zero.data(), n), Eigen::Vector3d::Zero());
  dyn.c = dyn.tau;
}

double reflected_mass(const RobotModel& model, const RobotData& data, DynamicsData& dyn,
                      std::size_t link, const Eigen::Vector3d& p_BP,
                      const Eigen::Vector3d& u_B) noexcept {
  inertia_matrix(model, data, dyn);
  point_jacobian(model, data, link, p_BP, dyn.J);
  return reflected_mass(Eigen::LLT<MatrixXn>(dyn.B), dyn.J, u_B);
}

double reflected_mass(const Eigen::LLT<MatrixXn>& llt, const Matrix6Xn& J,
                      const Eigen::Vector3d& u_B) noexcept {
  if (llt.info() != Eigen::Success)
    return 0.0;
  const VectorXn Jt_u = J.topRows<3>().transpose() * u_B;
  const double inverse_mass = Jt_u.dot(llt.solve(Jt_u));
  if (!std::isfinite(inverse_mass))
    return 0.0;
  // Below 1e-12 1/kg the point cannot move along u (rounding of an exact zero).
  return inverse_mass > 1e-12 ? 1.0 / inverse_mass : std::numeric_limits<double>::infinity();
}

double kinetic_energy(const RobotModel& model, const RobotData& data, DynamicsData& dyn,
                      std::span<const double> qd) noexcept {
  const std::size_t n = model.dof();
  std::array<double, kMaxJoints> zero{};
  std::array<LinkParams, kMaxJoints> none{};
  // The forward pass of inverse dynamics gives each link's w_i and v_Oi.
  inverse_dynamics(model, data, dyn, std::span<const LinkParams>(none.data(), n), qd,
                   std::span<const double>(zero.data(), n), Eigen::Vector3d::Zero());
  double T = 0.0;
  for (std::size_t i = 1; i <= n; ++i) {
    const LinkInertia& li = model.links[i - 1].inertia;
    const Eigen::Matrix3d& R = data.X_BL[i].linear();
    const Eigen::Vector3d v_C = dyn.v[i] + dyn.w[i].cross(R * li.p_LCom);
    T += 0.5 * li.mass_kg * v_C.squaredNorm() +
         0.5 * dyn.w[i].dot(R * li.I_Com_L * R.transpose() * dyn.w[i]);
  }
  if (model.payload_kg > 0.0) {
    const Eigen::Vector3d r = data.X_BT.translation() - data.X_BL[n].translation();
    T += 0.5 * model.payload_kg * (dyn.v[n] + dyn.w[n].cross(r)).squaredNorm();
  }
  return T;
}

double potential_energy(const RobotModel& model, const RobotData& data) noexcept {
  double U = 0.0;
  for (std::size_t i = 1; i <= model.dof(); ++i) {
    const LinkInertia& li = model.links[i - 1].inertia;
    U -= li.mass_kg * model.g_B.dot(data.X_BL[i] * li.p_LCom);
  }
  U -= model.payload_kg * model.g_B.dot(data.X_BT.translation());
  return U;
}

}  // namespace cobot_guard
