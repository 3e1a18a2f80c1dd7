// Redundant inverse kinematics on panda (seed Ex.2.4): exact task tracking away from
// singularities, a null-space term that does not disturb the task and lowers the joint-limit
// measure, limits respected, bounded velocities at singularities, no allocation.

#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <random>

#include "config/config.hpp"
#include "model/inverse_kinematics.hpp"
#include "support/allocation_counter.hpp"
#include "support/test_support.hpp"

namespace cg = cobot_guard;

namespace {

class PandaIk : public ::testing::Test {
 protected:
  void SetUp() override {
    model = cg::load_robot_model(cg::test::source_path("config/robots/panda.yaml"));
  }
  /// A random configuration in the middle 80 % of every range, well away from singularities.
  std::vector<double> regular_q() {
    for (;;) {
      std::vector<double> q(7);
      for (std::size_t i = 0; i < 7; ++i) {
        const auto& j = model.joints[i];
        const double mid = 0.5 * (j.position_min + j.position_max);
        const double half = 0.4 * (j.position_max - j.position_min);
        q[i] = std::uniform_real_distribution<double>(mid - half, mid + half)(rng);
      }
      cg::forward_kinematics(model, data, q);
      cg::point_jacobian(model, data, 7, data.X_BT.translation(), dyn.J);
      const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Eigen::MatrixXd(dyn.J));
      if (svd.singularValues()[5] > 0.1)
        return q;
    }
  }
  cg::Vector6 random_twist(double scale) {
    cg::Vector6 x;
    for (int k = 0; k < 6; ++k)
      x[k] = std::uniform_real_distribution<double>(-scale, scale)(rng);
    return x;
  }
  cg::RobotModel model;
  cg::RobotData data;
  cg::DynamicsData dyn;
  std::mt19937 rng{cg::test::test_seed()};
  std::vector<double> qd = std::vector<double>(7);
};

Eigen::VectorXd vec(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

}  // namespace

TEST_F(PandaIk, TracksTheTaskExactlyAwayFromSingularities) {
  for (int k = 0; k < 50; ++k) {
    const std::vector<double> q = regular_q();
    const cg::Vector6 xd = random_twist(0.05);
    cg::forward_kinematics(model, data, q);
    const cg::IkResult r = cg::redundant_ik(model, data, dyn, q, xd, {}, qd);
    ASSERT_TRUE(r.ok);
    EXPECT_EQ(r.lambda, 0.0);
    EXPECT_EQ(r.scale, 1.0);
    const Eigen::MatrixXd J = dyn.J;
    EXPECT_NEAR((J * vec(qd) - xd).norm(), 0.0, 1e-10);
  }
}

TEST_F(PandaIk, NullSpaceTermDoesNotDisturbTheTaskAndLowersTheLimitMeasure) {
  for (int k = 0; k < 50; ++k) {
    const std::vector<double> q = regular_q();
    const cg::Vector6 xd = random_twist(0.05);
    cg::forward_kinematics(model, data, q);
    cg::IkParams with, without;
    without.null_space_gain = 0.0;
    std::vector<double> qd_with(7), qd_without(7);
    ASSERT_TRUE(cg::redundant_ik(model, data, dyn, q, xd, with, qd_with).ok);
    ASSERT_TRUE(cg::redundant_ik(model, data, dyn, q, xd, without, qd_without).ok);
    const Eigen::MatrixXd J = dyn.J;
    const Eigen::VectorXd null_part = vec(qd_with) - vec(qd_without);
    EXPECT_NEAR((J * null_part).norm(), 0.0, 1e-10);
    // d/dt w along the null-space part = grad w . qd_null <= 0 (a projected gradient step).
    const double h = 1e-7;
    std::vector<double> qp = q;
    for (std::size_t i = 0; i < 7; ++i)
      qp[i] += h * null_part[static_cast<Eigen::Index>(i)];
    EXPECT_LE(cg::joint_limit_measure(model, qp) - cg::joint_limit_measure(model, q), 1e-18);
  }
}

TEST_F(PandaIk, VelocityLimitsScaleTheWholeMotionUniformly) {
  const std::vector<double> q = regular_q();
  const cg::Vector6 xd = random_twist(5.0);  // far too fast
  cg::forward_kinematics(model, data, q);
  cg::IkParams p;
  p.null_space_gain = 0.0;
  const cg::IkResult r = cg::redundant_ik(model, data, dyn, q, xd, p, qd);
  ASSERT_TRUE(r.ok);
  EXPECT_LT(r.scale, 1.0);
  double worst = 0.0;
  for (std::size_t i = 0; i < 7; ++i) {
    EXPECT_LE(std::abs(qd[i]), model.joints[i].velocity_max * (1 + 1e-12));
    worst = std::max(worst, std::abs(qd[i]) / model.joints[i].velocity_max);
  }
  EXPECT_NEAR(worst, 1.0, 1e-12);  // the binding joint runs exactly at its limit
  const Eigen::MatrixXd J = dyn.J;
  EXPECT_NEAR((J * vec(qd) - r.scale * xd).norm(), 0.0, 1e-9);  // same direction, slower
}

TEST_F(PandaIk, FollowingALineKeepsEveryJointInsideItsLimits) {
  // Push the tool 0.6 m sideways at 0.1 m/s from a regular start: the arm must stop at its
  // limits (or reach), never cross them.
  std::vector<double> q = {0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8};
  cg::IkParams p;
  const cg::Vector6 xd = (cg::Vector6() << 0.0, 0.1, 0.0, 0.0, 0.0, 0.0).finished();
  for (int step = 0; step < 3000; ++step) {
    cg::forward_kinematics(model, data, q);
    const cg::IkResult r = cg::redundant_ik(model, data, dyn, q, xd, p, qd);
    ASSERT_TRUE(r.ok);
    for (std::size_t i = 0; i < 7; ++i) {
      q[i] += qd[i] * p.dt_s;
      ASSERT_GE(q[i], model.joints[i].position_min - 1e-12) << "joint " << i << " step " << step;
      ASSERT_LE(q[i], model.joints[i].position_max + 1e-12) << "joint " << i << " step " << step;
      ASSERT_LE(std::abs(qd[i]), model.joints[i].velocity_max * (1 + 1e-12));
    }
  }
}

// Damped least squares: each singular direction gets sigma / (sigma^2 + lambda^2) <= 1/(2 lambda),
// so at a singularity |qd_task| <= |xd| / (2 lambda_max) instead of growing without bound.
TEST_F(PandaIk, BoundedAtASingularity) {
  // q2 = q4' = 0 stretched arm: joint 4 at its upper limit -0.0698 is almost straight.
  const std::vector<double> q = {0.0, 0.0, 0.0, -0.0698, 0.0, 1.5, 0.0};
  cg::forward_kinematics(model, data, q);
  cg::IkParams p;
  p.null_space_gain = 0.0;
  const cg::Vector6 xd = (cg::Vector6() << 0.0, 0.0, 0.01, 0.0, 0.0, 0.0).finished();
  const cg::IkResult r = cg::redundant_ik(model, data, dyn, q, xd, p, qd);
  ASSERT_TRUE(r.ok);
  EXPECT_LT(r.sigma_min, p.singular_threshold);
  EXPECT_GT(r.lambda, 0.0);
  EXPECT_LE(vec(qd).norm(), xd.norm() / (2 * r.lambda) * (1 + 1e-9));
}

TEST_F(PandaIk, NonFiniteTwistGivesZeroVelocity) {
  const std::vector<double> q = regular_q();
  cg::forward_kinematics(model, data, q);
  cg::Vector6 xd = cg::Vector6::Zero();
  xd[2] = std::nan("");
  std::fill(qd.begin(), qd.end(), 1.0);
  const cg::IkResult r = cg::redundant_ik(model, data, dyn, q, xd, {}, qd);
  EXPECT_FALSE(r.ok);
  for (double v : qd)
    EXPECT_EQ(v, 0.0);
}

TEST_F(PandaIk, DoesNotAllocate) {
  const std::vector<double> q = regular_q();
  const cg::Vector6 xd = random_twist(0.05);
  cg::forward_kinematics(model, data, q);
  const long before = cg::test::allocation_count();
  const cg::IkResult r = cg::redundant_ik(model, data, dyn, q, xd, {}, qd);
  EXPECT_EQ(cg::test::allocation_count() - before, 0);
  EXPECT_TRUE(r.ok);
}
