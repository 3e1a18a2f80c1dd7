// The per-joint-state cycle allocates nothing: exactly what `serve` runs for each joint state
// (monitor_take_joint_state, monitor_refresh, monitor_evaluate with both distance channels,
// FCL with its own GJK, the law at every link and body region, the modes, the hand-guiding
// step, monitor_command), on the bundled cells, counted at operator new and malloc (Eigen
// allocates through malloc). In the sanitizer build (EIGEN_RUNTIME_NO_MALLOC, assertions on),
// the same cycles also run under Eigen::internal::set_is_malloc_allowed(false).

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "monitor/monitor.hpp"
#include "support/allocation_counter.hpp"
#include "support/monitor_helpers.hpp"
#include "support/robot_helpers.hpp"
#include "support/synthetic_cloud.hpp"
#include "support/test_support.hpp"

namespace cg = cobot_guard;

namespace {

constexpr std::int64_t kT0 = 5'000'000'000;
constexpr std::int64_t kPeriod = 2'000'000;  // 500 Hz driver

/// The monitor's own clock in these cycles: the cycle's start plus 0.1 ms of work.
std::int64_t g_cycle_start_ns = 0;
std::int64_t test_clock_ns() noexcept {
  return g_cycle_start_ns + 100'000;
}

using cg::test::joint_state;

struct Fixture {
  explicit Fixture(const std::string& cell_file)
      : model(cg::load_cell(cg::test::source_path(cell_file))), data(model) {}
  cg::MonitorModel model;
  cg::MonitorData data;
};

/// Runs `cycles` joint-state cycles after a warm-up and returns the allocations they made;
/// every one of them must take the law's whole path (a person in view, distances computed).
long count_cycles(Fixture& f, const std::vector<double>& q0, int cycles, bool guiding,
                  double person_x_m = 0.85, double qd1 = 0.2) {
  const cg::CellConfig& cell = f.model.cell;
  cg::WrenchSample wrench;
  wrench.frame_id = cell.hand_guiding.wrench_frame;
  std::int64_t t = kT0;
  std::vector<double> q = q0;
  // Warm-up: 0.7 s of joint states at 500 Hz and clouds at 30 Hz, long enough for the start-up
  // protective stop to end (resume hold 0.5 s). A person (1.75 m cylinder) stands beyond the
  // table's edge (x 0.6 m) in the camera's view, moving 1 mm per frame (a frame identical to
  // the previous is a frozen camera).
  int frame = 0;
  for (std::int64_t k = 0; k <= 350; ++k, t += kPeriod) {
    cg::test::take_joint_state(f.model, f.data, joint_state(cell.robot, q, 0.0, t), t);
    if (k % 17 == 0) {  // every camera of the cell
      const Eigen::Vector3d person(person_x_m + 0.001 * frame++, 0.0, 0.0);
      for (std::size_t s = 0; s < cell.sensors.size(); ++s) {
        const cg::PointCloudSample c = cg::bench::depth_cloud(cell, s, person);
        cg::monitor_take_cloud(f.model, f.data, s, c, t, c.stamp_ns);
      }
    }
    if (guiding) {
      cg::monitor_take_enable(f.data, true, t);
      cg::monitor_take_wrench(f.model, f.data, wrench, t);
    }
    cg::monitor_refresh(f.model, f.data, t);
    (void)cg::monitor_evaluate(f.model, f.data, {t, nullptr});
    (void)cg::monitor_command(f.model, f.data);
  }
  EXPECT_TRUE(std::isfinite(f.data.status.min_distance_m)) << f.data.status.fault_reason;
  // The samples of the counted cycles, made beforehand (the driver's, not the monitor's).
  std::vector<cg::JointStateSample> samples;
  for (int k = 1; k <= cycles; ++k) {
    q[0] += qd1 * 0.002;
    samples.push_back(joint_state(cell.robot, q, qd1, t + (k - 1) * kPeriod));
  }
  int law_cycles = 0;
  const long before = cg::test::allocation_count();
  for (const cg::JointStateSample& s : samples) {
    t = s.stamp_ns;
    cg::test::take_joint_state(f.model, f.data, s, t);
    if (guiding)
      cg::monitor_take_wrench(f.model, f.data, wrench, t);
    cg::monitor_refresh(f.model, f.data, t);
    g_cycle_start_ns = t;
    const cg::MonitorOutput out = cg::monitor_evaluate(f.model, f.data, {t, &test_clock_ns});
    (void)cg::monitor_command(f.model, f.data);
    law_cycles += std::isfinite(f.data.status.min_distance_m) && out.mode != cg::Mode::kFaultStop;
  }
  const long allocations = cg::test::allocation_count() - before;
  EXPECT_EQ(law_cycles, cycles) << "a cycle left the law's path: " << f.data.status.fault_reason;
  return allocations;
}

const std::vector<double> kUr5eQ{0.0, -1.2, 1.5, -1.9, -1.57, 0.0};

}  // namespace

TEST(Cycle, CountsMallocOutsideAsan) {
  // The counter itself: a malloc is counted wherever it claims to count them.
  const long before = cg::test::allocation_count();
  void* volatile p = std::malloc(64);
  std::free(p);
  const long seen = cg::test::allocation_count() - before;
  EXPECT_EQ(seen, cg::test::counts_malloc() ? 1 : 0);
  const long before_new = cg::test::allocation_count();
  int* volatile p_int = new int(3);
  delete p_int;
  EXPECT_EQ(cg::test::allocation_count() - before_new, 1);
}

TEST(Cycle, SsmCellJointStateCycleDoesNotAllocate) {
  Fixture f("config/cells/default.yaml");  // its two cameras
  EXPECT_EQ(count_cycles(f, kUr5eQ, 40, false), 0);
  EXPECT_EQ(f.data.status.limiting_rule, "ssm");
}

TEST(Cycle, SsmPflCellJointStateCycleDoesNotAllocate) {
  // Every body region a slot of its own at every link: the per-region pass and reflected masses.
  Fixture f("config/cells/collaborative.yaml");
  ASSERT_GT(f.model.region_slots, 1u);
  EXPECT_EQ(count_cycles(f, kUr5eQ, 40, false), 0);
}

TEST(Cycle, SsmPflTrackingCellCycleDoesNotAllocate) {
  // The same with the human speed measured: the tracker's frames and fits, person by person.
  Fixture f("config/cells/collaborative_tracking.yaml");
  ASSERT_EQ(f.model.cell.safety.ssm.human_speed_source, cg::HumanSpeedSource::kMeasured);
  EXPECT_EQ(count_cycles(f, kUr5eQ, 40, false), 0);
}

TEST(Cycle, HandGuidingCycleDoesNotAllocate) {
  Fixture f("config/cells/hand_guiding.yaml");
  ASSERT_TRUE(f.model.cell.hand_guiding.configured);
  const std::vector<double> panda_q{0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8};
  // The person farther off and the robot at rest (nobody pushes): the guided motion is allowed
  // (a stop would skip the guiding step).
  EXPECT_EQ(count_cycles(f, panda_q, 40, true, 1.6, 0.0), 0);
  EXPECT_EQ(f.data.status.mode, cg::Mode::kHandGuiding)
      << f.data.status.fault_reason << " D " << f.data.status.min_distance_m << " S_p "
      << f.data.status.protective_distance_m;
}

#ifdef EIGEN_RUNTIME_NO_MALLOC
TEST(Cycle, EigenMallocForbiddenInTheCycle) {
  // Eigen asserts (aborts) on any heap allocation while forbidden.
  Fixture ssm("config/cells/collaborative.yaml");
  Fixture hg("config/cells/hand_guiding.yaml");
  const std::vector<double> panda_q{0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8};
  // Warm-ups run inside count_cycles before the counted cycles; forbid from the first
  // counted cycle on by running a first batch allowed, then a second batch forbidden.
  (void)count_cycles(ssm, kUr5eQ, 2, false);
  (void)count_cycles(hg, panda_q, 2, true, 1.6, 0.0);
  // The next joint states continue the motion (positions, velocities and stamps consistent).
  const std::int64_t t = ssm.data.last_eval_ns + kPeriod;
  std::vector<double> q_ssm(ssm.data.q.begin(),
                            ssm.data.q.begin() + static_cast<long>(ssm.model.cell.robot.dof()));
  q_ssm[0] += 0.2 * 0.002;
  const cg::JointStateSample js_ssm = joint_state(ssm.model.cell.robot, q_ssm, 0.2, t);
  const std::int64_t th = hg.data.last_eval_ns + kPeriod;
  const cg::JointStateSample js_hg = joint_state(hg.model.cell.robot, panda_q, 0.0, th);
  Eigen::internal::set_is_malloc_allowed(false);
  cg::test::take_joint_state(ssm.model, ssm.data, js_ssm, t);
  (void)cg::monitor_evaluate(ssm.model, ssm.data, {t, nullptr});
  cg::test::take_joint_state(hg.model, hg.data, js_hg, th);
  (void)cg::monitor_evaluate(hg.model, hg.data, {th, nullptr});
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_TRUE(std::isfinite(ssm.data.status.min_distance_m)) << ssm.data.status.fault_reason;
  EXPECT_EQ(hg.data.status.mode, cg::Mode::kHandGuiding) << hg.data.status.fault_reason;
}
#endif
