// The per-joint-state cycle allocates nothing: the direct distance channel, FCL's distance over
// the OctoMap (with FCL's own GJK, GST_INDEP: the libccd solver allocates two GJK objects per
// octree leaf it visits) and the SSM law, on a built map.

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "perception/human_map.hpp"
#include "safety/ssm.hpp"
#include "support/allocation_counter.hpp"

namespace cg = cobot_guard;

TEST(Cycle, DirectChannelAndSsmDoNotAllocate) {
  cg::PerceptionParams p;
  p.voxel_size_m = 0.04;
  p.monitored_min_W = Eigen::Vector3d(-3, -3, -3);
  p.monitored_max_W = Eigen::Vector3d(3, 3, 3);
  p.max_non_finite_fraction = 1.0;
  p.max_points = 10000;
  p.channel_tolerance_m = 0.01;
  cg::HumanMap map(p);
  cg::DecodedCloud d;
  d.p_S.reserve(1000);
  d.label.reserve(1000);
  for (int k = 0; k < 500; ++k) {
    d.p_S.emplace_back(1.0f + 0.01f * static_cast<float>(k % 20),
                       0.02f * static_cast<float>(k / 20), 1.0f);
    d.label.push_back(5);
  }
  cg::SceneW scene;
  scene.floor_z_m = -10;
  const std::array<cg::CapsuleB, 2> robot{
      cg::CapsuleB{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 0.5), 0.05, 1},
      cg::CapsuleB{Eigen::Vector3d(0, 0, 0.5), Eigen::Vector3d(0.4, 0, 0.5), 0.04, 2}};
  map.build(d, Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity(), scene, robot);
  cg::SsmParams ssm;
  ssm.human_speed_m_per_s = 1.6;
  ssm.human_speed_close_m_per_s = 2.0;
  ssm.close_distance_m = 0.5;
  ssm.human_speed_floor_m_per_s = 0.8;
  ssm.reaction_time_s = 0.1;
  ssm.stopping.deceleration_m_per_s2 = 2.5;
  const long before = cg::test::allocation_count();
  const cg::MapDistance direct = map.distance_direct(robot);
  cg::SsmInputs in;
  in.distance_m = direct.distance_m;
  in.v_R_nominal_m_per_s = 0.5;
  const cg::SsmVerdict v = cg::ssm_scale(ssm, in);
  EXPECT_EQ(cg::test::allocation_count() - before, 0);
  EXPECT_TRUE(direct.valid);
  EXPECT_GT(v.alpha, 0.0);
  const long before_fcl = cg::test::allocation_count();
  const cg::MapDistance fcl = map.distance_fcl(robot);
  EXPECT_EQ(cg::test::allocation_count() - before_fcl, 0) << "FCL's distance call allocated";
  EXPECT_TRUE(fcl.valid);
  EXPECT_NEAR(fcl.distance_m, direct.distance_m, 1e-4);
}
