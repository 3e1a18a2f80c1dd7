// Forward kinematics against the seed's closed form (seed_pr), against Orocos KDL as an
// independent oracle (ur5e, panda) and against published zero poses.

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/frames.hpp>
#include <new>
#include <random>

#include "config/config.hpp"
#include "model/robot_model.hpp"
#include "support/allocation_counter.hpp"
#include "support/kdl_chain.hpp"
#include "support/test_support.hpp"

namespace cg = cobot_guard;

namespace {

cg::RobotModel robot(const std::string& name) {
  return cg::load_robot_model(cg::test::source_path("config/robots/" + name + ".yaml"));
}

Eigen::Matrix4d to_eigen(const KDL::Frame& f) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c)
      m(r, c) = f.M(r, c);
    m(r, 3) = f.p(r);
  }
  return m;
}

}  // namespace

// seed Ex.1: p_1 = [a1, 0, d1], p_l2 = [a1 + l2 c2, 0, d1 - l2 s2], z1 = [0, 1, 0], with the
// numbers of config/robots/seed_pr.yaml: a1 = 0.30 m, l2 = 0.35 m, link 2 length 0.60 m.
TEST(SeedPr, MatchesTheSeedClosedForm) {
  const cg::RobotModel m = robot("seed_pr");
  ASSERT_EQ(m.dof(), 2u);
  const double a1 = 0.30, l2 = 0.35, length2 = 0.60;
  cg::RobotData data;
  for (const double d1 : {0.2, 0.5, 1.3}) {
    for (const double th2 : {-2.5, -0.7, 0.0, 0.4, 1.57, 3.0}) {
      const std::array<double, 2> q{d1, th2};
      cg::forward_kinematics(m, data, q);
      const Eigen::Vector3d p1 = data.X_BL[1].translation();
      EXPECT_NEAR((p1 - Eigen::Vector3d(a1, 0.0, d1)).norm(), 0.0, 1e-12);
      const Eigen::Vector3d z1 = data.X_BL[1].linear().col(2);
      EXPECT_NEAR((z1 - Eigen::Vector3d(0.0, 1.0, 0.0)).norm(), 0.0, 1e-12);
      const Eigen::Vector3d p_l2 = data.X_BL[2] * m.links[1].inertia.p_LCom;
      const Eigen::Vector3d expected(a1 + l2 * std::cos(th2), 0.0, d1 - l2 * std::sin(th2));
      EXPECT_NEAR((p_l2 - expected).norm(), 0.0, 1e-12) << "d1=" << d1 << " th2=" << th2;
      const Eigen::Vector3d p2 = data.X_BL[2].translation();
      const Eigen::Vector3d p2_expected(a1 + length2 * std::cos(th2), 0.0,
                                        d1 - length2 * std::sin(th2));
      EXPECT_NEAR((p2 - p2_expected).norm(), 0.0, 1e-12);
      // Joint axes: joint 1 slides along z0, joint 2 turns about z1 through p_1.
      EXPECT_NEAR((data.X_BJ[0].linear().col(2) - Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-12);
      EXPECT_NEAR((data.X_BJ[1].translation() - p1).norm(), 0.0, 1e-12);
    }
  }
}

class AgainstKdl : public ::testing::TestWithParam<const char*> {};

TEST_P(AgainstKdl, RandomConfigurationsWithinLimits) {
  const cg::RobotModel m = robot(GetParam());
  const KDL::Chain chain = cg::test::kdl_chain(m);
  KDL::ChainFkSolverPos_recursive solver(chain);
  std::mt19937 rng(cg::test::test_seed());
  cg::RobotData data;
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<double> q(m.dof());
    KDL::JntArray qk(static_cast<unsigned>(chain.getNrOfJoints()));
    for (std::size_t i = 0; i < m.dof(); ++i) {
      std::uniform_real_distribution<double> u(m.joints[i].position_min, m.joints[i].position_max);
      q[i] = u(rng);
      qk(static_cast<unsigned>(i)) = q[i];
    }
    cg::forward_kinematics(m, data, q);
    KDL::Frame f;
    ASSERT_GE(solver.JntToCart(qk, f), 0);
    const Eigen::Matrix4d diff = data.X_BL[m.dof()].matrix() - to_eigen(f);
    EXPECT_LT(diff.cwiseAbs().maxCoeff(), 1e-12) << GetParam() << " trial " << trial;
    // Every intermediate frame too (KDL counts segments: 2 per joint for modified DH).
    for (std::size_t i = 1; i <= m.dof(); ++i) {
      const int segment = cg::test::kdl_segment_of_frame(m, i);
      ASSERT_GE(solver.JntToCart(qk, f, segment), 0);
      EXPECT_LT((data.X_BL[i].matrix() - to_eigen(f)).cwiseAbs().maxCoeff(), 1e-12)
          << GetParam() << " frame " << i;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(BundledRobots, AgainstKdl, ::testing::Values("ur5e", "panda"));

// Published zero poses. UR5e (standard DH, UR's article): flange at
// [a2 + a3, -(d4 + d6), d1 - d5] = [-0.8172, -0.2329, 0.0628].
TEST(PublishedPoses, Ur5eZero) {
  const cg::RobotModel m = robot("ur5e");
  cg::RobotData data;
  const std::vector<double> q(6, 0.0);
  cg::forward_kinematics(m, data, q);
  const Eigen::Vector3d p = data.X_BL[6].translation();
  EXPECT_NEAR(p.x(), -0.8172, 1e-9);
  EXPECT_NEAR(p.y(), -0.2329, 1e-9);
  EXPECT_NEAR(p.z(), 0.0628, 1e-9);
}

// Panda (Franka FCI): at q = 0 the flange is at [0.088, 0, 0.333 + 0.316 + 0.384 - 0.107] with
// its z axis pointing down.
TEST(PublishedPoses, PandaZero) {
  const cg::RobotModel m = robot("panda");
  cg::RobotData data;
  const std::vector<double> q(7, 0.0);
  cg::forward_kinematics(m, data, q);
  const Eigen::Vector3d p = data.X_BT.translation();
  EXPECT_NEAR((p - Eigen::Vector3d(0.088, 0.0, 0.926)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((data.X_BT.linear().col(2) - Eigen::Vector3d(0, 0, -1)).norm(), 0.0, 1e-9);
}

// The kinematics run in the cycle: no heap allocation (Pinocchio's CHECK_RUNTIME_MALLOC idea,
// done here by counting every operator new of the process).
TEST(ForwardKinematics, DoesNotAllocate) {
  const cg::RobotModel m = robot("panda");
  cg::RobotData data;
  const std::array<double, 7> q{0.1, -0.3, 0.2, -1.5, 0.1, 1.2, 0.3};
  const long before = cg::test::allocation_count();
  cg::forward_kinematics(m, data, q);
  const long after = cg::test::allocation_count();
  EXPECT_EQ(after - before, 0);
  EXPECT_TRUE(data.X_BT.matrix().allFinite());
  // The counter works: a vector of doubles allocates.
  std::vector<double>* v = new std::vector<double>(100);
  EXPECT_GT(cg::test::allocation_count(), after);
  delete v;
}
