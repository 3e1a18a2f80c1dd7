// Dynamics of the seed's Exercise 1 and of general robots: closed forms, finite differences,
// an independent formulation (recursive Newton-Euler vs the Jacobian sum), Orocos KDL as an
// oracle, energy consistency and the skew symmetry of Bdot - 2C.

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <new>
#include <random>

#include "config/config.hpp"
#include "model/dynamics.hpp"
#include "support/allocation_counter.hpp"
#include "support/kdl_chain.hpp"
#include "support/robot_helpers.hpp"
#include "support/test_support.hpp"

namespace cg = cobot_guard;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

namespace {

cg::RobotModel robot(const std::string& name) {
  return cg::load_robot_model(cg::test::source_path("config/robots/" + name + ".yaml"));
}

std::vector<double> random_vec(std::size_t n, double scale, std::mt19937& rng) {
  std::vector<double> v(n);
  for (double& x : v)
    x = std::uniform_real_distribution<double>(-scale, scale)(rng);
  return v;
}

VectorXd as_vec(const std::vector<double>& v) {
  return Eigen::Map<const VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

struct Computed {
  MatrixXd B;
  VectorXd g;
};

Computed jacobian_path(const cg::RobotModel& m, const std::vector<double>& q) {
  cg::RobotData data;
  cg::DynamicsData dyn;
  cg::forward_kinematics(m, data, q);
  cg::inertia_matrix(m, data, dyn);
  cg::gravity_torques(m, data, dyn);
  return {dyn.B, dyn.g};
}

VectorXd rnea(const cg::RobotModel& m, const std::vector<double>& q, const std::vector<double>& qd,
              const std::vector<double>& qdd, const Vector3d& g_B) {
  cg::RobotData data;
  cg::DynamicsData dyn;
  cg::forward_kinematics(m, data, q);
  std::array<cg::LinkParams, cg::kMaxJoints> p{};
  cg::link_params(m, std::span(p.data(), m.dof()));
  cg::inverse_dynamics(m, data, dyn, std::span<const cg::LinkParams>(p.data(), m.dof()), qd, qdd,
                       g_B);
  return dyn.tau;
}

double potential(const cg::RobotModel& m, const std::vector<double>& q) {
  cg::RobotData data;
  cg::forward_kinematics(m, data, q);
  return cg::potential_energy(m, data);
}

class General : public ::testing::TestWithParam<const char*> {
 protected:
  void SetUp() override {
    model = robot(GetParam());
    // A payload exercises the tool point mass on every path.
    model.payload_kg = 1.5;
    model.X_NT.translation() += Vector3d(0.01, -0.02, 0.05);
  }
  cg::RobotModel model;
  std::mt19937 rng{cg::test::test_seed()};
};

}  // namespace

// ---------------------------------------------------------------- seed Exercise 1, symbol by
// symbol Numbers of config/robots/seed_pr.yaml: m1 = 8, m2 = 3, l2 = 0.35, I2 = 0.12, g = 9.81.
TEST(SeedPr, InertiaGravityAndRegressorMatchTheSeed) {
  const cg::RobotModel m = robot("seed_pr");
  const double m1 = 8.0, m2 = 3.0, l2 = 0.35, I2 = 0.12, g = 9.81;
  std::mt19937 rng(cg::test::test_seed());
  for (int trial = 0; trial < 100; ++trial) {
    const std::vector<double> q = cg::test::random_q(m, rng);
    const double c2 = std::cos(q[1]);
    const Computed c = jacobian_path(m, q);
    // seed Ex.1.1
    EXPECT_NEAR(c.B(0, 0), m1 + m2, 1e-12);
    EXPECT_NEAR(c.B(0, 1), -m2 * l2 * c2, 1e-12);
    EXPECT_NEAR(c.B(1, 0), -m2 * l2 * c2, 1e-12);
    EXPECT_NEAR(c.B(1, 1), I2 + m2 * l2 * l2, 1e-12);
    // seed Ex.1.2
    EXPECT_NEAR(c.g[0], (m1 + m2) * g, 1e-12);
    EXPECT_NEAR(c.g[1], -m2 * g * l2 * c2, 1e-12);
    // seed Ex.1.3: Y Pi = tau with qd = 0 (the seed ignores Coriolis terms),
    // Y = [[dd1 + g, -c2 ddth2, 0], [0, -c2 dd1 - g c2, ddth2]], Pi = [m1+m2, m2 l2, m2 l2^2+I2].
    const std::vector<double> qdd = random_vec(2, 3.0, rng);
    Eigen::Matrix<double, 2, 3> Y;
    Y << qdd[0] + g, -c2 * qdd[1], 0.0, 0.0, -c2 * qdd[0] - g * c2, qdd[1];
    const Eigen::Vector3d Pi(m1 + m2, m2 * l2, m2 * l2 * l2 + I2);
    const VectorXd tau = rnea(m, q, {0.0, 0.0}, qdd, m.g_B);
    EXPECT_NEAR((Y * Pi - tau).norm(), 0.0, 1e-10) << "trial " << trial;
  }
}

// ---------------------------------------------------------------- general robots
TEST_P(General, JacobianMatchesFiniteDifferencesOfKinematics) {
  const std::size_t n = model.dof();
  cg::RobotData data, dp, dm;
  cg::DynamicsData dyn;
  for (int trial = 0; trial < 20; ++trial) {
    const std::vector<double> q = cg::test::random_q(model, rng);
    cg::forward_kinematics(model, data, q);
    for (std::size_t link = 1; link <= n; ++link) {
      const Vector3d p_L(0.05, -0.03, 0.1);  // a point fixed on the link
      cg::point_jacobian(model, data, link, data.X_BL[link] * p_L, dyn.J);
      const double h = 1e-6;
      for (std::size_t j = 0; j < n; ++j) {
        std::vector<double> qp = q, qm = q;
        qp[j] += h;
        qm[j] -= h;
        cg::forward_kinematics(model, dp, qp);
        cg::forward_kinematics(model, dm, qm);
        const Vector3d v = (dp.X_BL[link] * p_L - dm.X_BL[link] * p_L) / (2 * h);
        const Eigen::AngleAxisd aa(dp.X_BL[link].linear() * dm.X_BL[link].linear().transpose());
        const Vector3d w = aa.angle() * aa.axis() / (2 * h);
        const auto col = static_cast<Eigen::Index>(j);
        EXPECT_NEAR((dyn.J.block<3, 1>(0, col) - v).norm(), 0.0, 1e-7)
            << GetParam() << " link " << link << " joint " << j;
        EXPECT_NEAR((dyn.J.block<3, 1>(3, col) - w).norm(), 0.0, 1e-7)
            << GetParam() << " link " << link << " joint " << j;
      }
    }
  }
}

TEST_P(General, InertiaMatrixEqualsNewtonEulerWithUnitAccelerations) {
  const std::size_t n = model.dof();
  for (int trial = 0; trial < 20; ++trial) {
    const std::vector<double> q = cg::test::random_q(model, rng);
    const Computed c = jacobian_path(model, q);
    for (std::size_t j = 0; j < n; ++j) {
      std::vector<double> e(n, 0.0);
      e[j] = 1.0;
      const VectorXd col = rnea(model, q, std::vector<double>(n, 0.0), e, Vector3d::Zero());
      EXPECT_NEAR((c.B.col(static_cast<Eigen::Index>(j)) - col).norm(), 0.0, 1e-10)
          << GetParam() << " column " << j;
    }
    // Symmetric positive definite.
    EXPECT_NEAR((c.B - c.B.transpose()).norm(), 0.0, 1e-12);
    EXPECT_EQ(Eigen::LLT<MatrixXd>(c.B).info(), Eigen::Success);
  }
}

TEST_P(General, GravityIsTheGradientOfPotentialEnergyAndNewtonEulerAtRest) {
  const std::size_t n = model.dof();
  for (int trial = 0; trial < 20; ++trial) {
    const std::vector<double> q = cg::test::random_q(model, rng);
    const Computed c = jacobian_path(model, q);
    const double h = 1e-6;
    for (std::size_t j = 0; j < n; ++j) {
      std::vector<double> qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      const double dU = (potential(model, qp) - potential(model, qm)) / (2 * h);
      EXPECT_NEAR(c.g[static_cast<Eigen::Index>(j)], dU, 1e-6) << GetParam() << " joint " << j;
    }
    const std::vector<double> zero(n, 0.0);
    EXPECT_NEAR((rnea(model, q, zero, zero, model.g_B) - c.g).norm(), 0.0, 1e-10);
  }
}

TEST_P(General, KineticEnergyIsHalfQdBQd) {
  const std::size_t n = model.dof();
  cg::RobotData data;
  cg::DynamicsData dyn;
  for (int trial = 0; trial < 20; ++trial) {
    const std::vector<double> q = cg::test::random_q(model, rng);
    const std::vector<double> qd = random_vec(n, 2.0, rng);
    cg::forward_kinematics(model, data, q);
    const double T = cg::kinetic_energy(model, data, dyn, qd);
    const Computed c = jacobian_path(model, q);
    EXPECT_NEAR(T, 0.5 * as_vec(qd).dot(c.B * as_vec(qd)), 1e-10 * std::max(1.0, T));
  }
}

// Christoffel symbols from central differences of B: C_ij = sum_k c_ijk qd_k,
// c_ijk = 1/2 (dB_ij/dq_k + dB_ik/dq_j - dB_jk/dq_i). Then C qd equals Newton-Euler's
// velocity terms, and Bdot - 2C is skew-symmetric.
TEST_P(General, CoriolisMatchesChristoffelAndBdotMinus2CIsSkew) {
  const std::size_t n = model.dof();
  const auto N = static_cast<Eigen::Index>(n);
  cg::RobotData data;
  cg::DynamicsData dyn;
  for (int trial = 0; trial < 10; ++trial) {
    const std::vector<double> q = cg::test::random_q(model, rng);
    const std::vector<double> qd = random_vec(n, 1.5, rng);
    std::vector<MatrixXd> dB(n);
    const double h = 1e-6;
    for (std::size_t k = 0; k < n; ++k) {
      std::vector<double> qp = q, qm = q;
      qp[k] += h;
      qm[k] -= h;
      dB[k] = (jacobian_path(model, qp).B - jacobian_path(model, qm).B) / (2 * h);
    }
    MatrixXd C = MatrixXd::Zero(N, N), Bdot = MatrixXd::Zero(N, N);
    for (Eigen::Index i = 0; i < N; ++i) {
      for (Eigen::Index j = 0; j < N; ++j) {
        for (std::size_t k = 0; k < n; ++k) {
          const auto K = static_cast<Eigen::Index>(k);
          C(i, j) += 0.5 *
                     (dB[k](i, j) + dB[static_cast<std::size_t>(j)](i, K) -
                      dB[static_cast<std::size_t>(i)](j, K)) *
                     qd[k];
          Bdot(i, j) += dB[k](i, j) * qd[k];
        }
      }
    }
    cg::forward_kinematics(model, data, q);
    cg::coriolis_torques(model, data, dyn, qd);
    EXPECT_NEAR((C * as_vec(qd) - dyn.c).norm(), 0.0, 1e-6 * std::max(1.0, dyn.c.norm()))
        << GetParam();
    const MatrixXd Nm = Bdot - 2 * C;
    EXPECT_NEAR((Nm + Nm.transpose()).norm(), 0.0, 1e-6) << GetParam();
  }
}

TEST_P(General, FullModelIsTheSumOfItsTerms) {
  const std::size_t n = model.dof();
  cg::RobotData data;
  cg::DynamicsData dyn;
  for (int trial = 0; trial < 20; ++trial) {
    const std::vector<double> q = cg::test::random_q(model, rng);
    const std::vector<double> qd = random_vec(n, 1.5, rng);
    const std::vector<double> qdd = random_vec(n, 4.0, rng);
    const Computed c = jacobian_path(model, q);
    cg::forward_kinematics(model, data, q);
    cg::coriolis_torques(model, data, dyn, qd);
    const VectorXd tau = rnea(model, q, qd, qdd, model.g_B);
    EXPECT_NEAR((tau - (c.B * as_vec(qdd) + dyn.c + c.g)).norm(), 0.0, 1e-9) << GetParam();
  }
}

TEST_P(General, NothingAllocates) {
  const std::size_t n = model.dof();
  cg::RobotData data;
  cg::DynamicsData dyn;
  std::array<double, cg::kMaxJoints> q{}, qd{}, qdd{};
  for (std::size_t i = 0; i < n; ++i) {
    q[i] = 0.5 * (model.joints[i].position_min + model.joints[i].position_max);
    qd[i] = 0.3;
    qdd[i] = -0.2;
  }
  std::array<cg::LinkParams, cg::kMaxJoints> p{};
  const long before = cg::test::allocation_count();
  cg::forward_kinematics(model, data, std::span(q.data(), n));
  cg::point_jacobian(model, data, n, data.X_BT.translation(), dyn.J);
  cg::inertia_matrix(model, data, dyn);
  cg::gravity_torques(model, data, dyn);
  cg::coriolis_torques(model, data, dyn, std::span(qd.data(), n));
  cg::link_params(model, std::span(p.data(), n));
  cg::inverse_dynamics(model, data, dyn, std::span<const cg::LinkParams>(p.data(), n),
                       std::span(qd.data(), n), std::span(qdd.data(), n), model.g_B);
  (void)cg::kinetic_energy(model, data, dyn, std::span(qd.data(), n));
  EXPECT_EQ(cg::test::allocation_count() - before, 0);
}

INSTANTIATE_TEST_SUITE_P(Robots, General, ::testing::Values("seed_pr", "ur5e", "panda"));

// ---------------------------------------------------------------- Orocos KDL as an oracle
namespace {}  // namespace

class AgainstKdl : public ::testing::TestWithParam<const char*> {};

TEST_P(AgainstKdl, InertiaCoriolisGravity) {
  const cg::RobotModel m = robot(GetParam());  // no payload: KDL's chain carries links only
  const KDL::Chain chain = cg::test::kdl_chain(m);
  KDL::ChainDynParam kdl(chain, KDL::Vector(m.g_B.x(), m.g_B.y(), m.g_B.z()));
  std::mt19937 rng(cg::test::test_seed());
  const unsigned n = chain.getNrOfJoints();
  cg::RobotData data;
  cg::DynamicsData dyn;
  for (int trial = 0; trial < 50; ++trial) {
    const std::vector<double> q = cg::test::random_q(m, rng);
    const std::vector<double> qd = random_vec(m.dof(), 1.5, rng);
    KDL::JntArray kq(n), kqd(n), kc(n), kg(n);
    for (unsigned i = 0; i < n; ++i) {
      kq(i) = q[i];
      kqd(i) = qd[i];
    }
    KDL::JntSpaceInertiaMatrix kB(n);
    ASSERT_GE(kdl.JntToMass(kq, kB), 0);
    ASSERT_GE(kdl.JntToCoriolis(kq, kqd, kc), 0);
    ASSERT_GE(kdl.JntToGravity(kq, kg), 0);
    const Computed c = jacobian_path(m, q);
    cg::forward_kinematics(m, data, q);
    cg::coriolis_torques(m, data, dyn, qd);
    EXPECT_NEAR((c.B - kB.data).norm(), 0.0, 1e-10) << GetParam();
    EXPECT_NEAR((dyn.c - kc.data).norm(), 0.0, 1e-10) << GetParam();
    // KDL's gravity vector is the acceleration of gravity; its sign convention matches g(q).
    EXPECT_NEAR((c.g - kg.data).norm(), 0.0, 1e-10) << GetParam();
  }
}

INSTANTIATE_TEST_SUITE_P(BundledRobots, AgainstKdl, ::testing::Values("ur5e", "panda"));
