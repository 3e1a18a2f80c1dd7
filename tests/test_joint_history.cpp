// JointHistory: the robot's joint positions at a sensor frame's stamp, for the self-filter.
// Linear interpolation between the joint states around the stamp, clamped at both ends.

#include <gtest/gtest.h>

#include <vector>

#include "model/joint_history.hpp"
#include "support/allocation_counter.hpp"

namespace cg = cobot_guard;

namespace {

/// q(t) = [t, -2 t] for t in seconds: linear, so interpolation is exact.
std::vector<double> q_of(double t) {
  return {t, -2.0 * t};
}

TEST(JointHistory, InterpolatesBetweenTheStatesAroundTheStamp) {
  cg::JointHistory h;
  std::vector<double> q(2);
  EXPECT_FALSE(h.at(0, q));
  for (int k = 0; k < 100; ++k)  // 500 Hz for 0.2 s
    h.push(k * 2'000'000, q_of(k * 0.002));
  for (const std::int64_t t : {0ll, 1'000'000ll, 33'333'333ll, 150'500'000ll, 198'000'000ll}) {
    ASSERT_TRUE(h.at(t, q));
    EXPECT_NEAR(q[0], q_of(static_cast<double>(t) * 1e-9)[0], 1e-12) << t;
    EXPECT_NEAR(q[1], q_of(static_cast<double>(t) * 1e-9)[1], 1e-12) << t;
  }
  // After the newest state: the newest (no extrapolation); before the oldest: the oldest.
  ASSERT_TRUE(h.at(500'000'000, q));
  EXPECT_DOUBLE_EQ(q[0], 0.198);
  ASSERT_TRUE(h.at(-5, q));
  EXPECT_DOUBLE_EQ(q[0], 0.0);
}

TEST(JointHistory, KeepsTheLastCapacityStatesAndIgnoresOlderStamps) {
  cg::JointHistory h;
  std::vector<double> q(2);
  const int n = static_cast<int>(cg::JointHistory::kCapacity) + 50;
  for (int k = 0; k < n; ++k)
    h.push(k * 2'000'000, q_of(k * 0.002));
  EXPECT_EQ(h.size(), cg::JointHistory::kCapacity);
  ASSERT_TRUE(h.at(0, q));  // older than what is kept: the oldest kept, state 50
  EXPECT_NEAR(q[0], 50 * 0.002, 1e-12);
  h.push(1, q_of(5.0));  // out of order: ignored
  ASSERT_TRUE(h.at(1'000'000'000'000, q));
  EXPECT_NEAR(q[0], (n - 1) * 0.002, 1e-12);
  const std::vector<double> rest = q_of(0.0);
  const long before = cg::test::allocation_count();
  for (int k = 0; k < 1000; ++k) {
    h.push((n + k) * 2'000'000ll, rest);
    (void)h.at((n + k) * 2'000'000ll - 1'000'000, q);
  }
  EXPECT_EQ(cg::test::allocation_count(), before);
}

}  // namespace
