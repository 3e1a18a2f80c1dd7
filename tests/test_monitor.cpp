// The monitor law without DDS (monitor/monitor.hpp): the steps the service calls, on the bundled
// cells, with the time passed in. Expected numbers from closed forms and the cell's own
// parameters, never from the law's output.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "core/clock.hpp"
#include "model/dynamics.hpp"
#include "monitor/monitor.hpp"
#include "safety/pfl.hpp"
#include "sim/ground_truth.hpp"
#include "support/monitor_helpers.hpp"
#include "support/robot_helpers.hpp"
#include "support/synthetic_cloud.hpp"
#include "support/test_support.hpp"

namespace cg = cobot_guard;

namespace {

constexpr std::int64_t kPeriod = 2'000'000;

/// A joint state at rest.
cg::JointStateSample joint_state(const cg::RobotModel& robot, const std::vector<double>& q,
                                 std::int64_t stamp_ns) {
  return cg::test::joint_state(robot, q, 0.0, stamp_ns);
}

using cg::bench::fresh_frame;

/// Runs the monitor at rest with a person standing at x `person_x_m` for `seconds`, a joint
/// state every 2 ms and a cloud every 34 ms. Returns the last output.
cg::MonitorOutput run_at_rest(const cg::MonitorModel& model, cg::MonitorData& data,
                              const std::vector<double>& q, double person_x_m, double seconds) {
  cg::MonitorOutput out;
  std::int64_t t = 1'000'000'000;
  const cg::PointCloudSample cloud =
      cg::bench::depth_cloud(model.cell, 0, Eigen::Vector3d(person_x_m, 0.0, 0.0));
  for (int k = 0; k * kPeriod <= static_cast<std::int64_t>(seconds * 1e9); ++k, t += kPeriod) {
    cg::test::take_joint_state(model, data, joint_state(model.cell.robot, q, t), t);
    if (k % 17 == 0)
      cg::test::take_cloud(model, data, fresh_frame(cloud, k / 17), t);
    cg::monitor_refresh(model, data, t);
    out = cg::monitor_evaluate(model, data, {t, nullptr});
  }
  return out;
}

const std::vector<double> kUr5eQ{0.0, -1.2, 1.5, -1.9, -1.57, 0.0};

}  // namespace

TEST(MonitorRules, PublishedScaleFallsAtOnceAndRisesTwoPerSecond) {
  EXPECT_DOUBLE_EQ(cg::limited_scale(1.0, 0.0, 0.002, true), 0.004);
  EXPECT_DOUBLE_EQ(cg::limited_scale(0.2, 0.9, 0.002, true), 0.2);  // falls at once
  EXPECT_DOUBLE_EQ(cg::limited_scale(1.0, 0.5, 5.0, true), 0.7);    // a gap counts as 0.1 s
  EXPECT_DOUBLE_EQ(cg::limited_scale(1.0, 0.5, -1.0, true), 0.5);   // time running back: none
  EXPECT_DOUBLE_EQ(cg::limited_scale(1.0, 1.0, 0.002, false), 0.0);
  EXPECT_DOUBLE_EQ(cg::limited_scale(1.7, 1.0, 0.002, true), 1.0);
}

TEST(MonitorRules, NominalSpeedIsTheMeasuredOverTheScaleOrTheBound) {
  EXPECT_DOUBLE_EQ(cg::nominal_speed(0.3, 0.5, true, 2.0), 0.6);
  EXPECT_DOUBLE_EQ(cg::nominal_speed(-0.3, 0.5, true, 2.0), 0.0);  // moving away
  // Trusted down to a scale of 0.02 (kMinScaleForNominal; 0.1 kept a robot at rest next to a
  // person at the bound for ever once the law took the reaction lag), the bound below it.
  EXPECT_DOUBLE_EQ(cg::nominal_speed(0.003, 0.03, true, 2.0), 0.1);
  EXPECT_DOUBLE_EQ(cg::nominal_speed(0.003, 0.019, true, 2.0), 2.0);  // too small to tell
  EXPECT_DOUBLE_EQ(cg::nominal_speed(0.3, 0.5, false, 2.0), 2.0);     // no velocities published
  // A robot lagging a falling scale: 0.3 m/s at scale 0.1 reads 3 m/s, more than it can have.
  EXPECT_DOUBLE_EQ(cg::nominal_speed(0.3, 0.1, true, 2.0), 2.0);
}

// ISO/TS 15066 A.3: m_R = M/2 + m_L with M the mass of the robot's moving parts. The law used
// M = 0 (its moving mass was never set): a cell choosing `pfl_robot_mass: iso` got m_R = m_L,
// here 0 kg, so mu = 0 and v_rel,max = 0 for every region.
TEST(Monitor, IsoEffectiveMassIsHalfTheMovingMassPlusThePayload) {
  const cg::MonitorModel model(cg::load_cell(cg::test::one_camera_cell(
      "collaborative.yaml", "iso_mass", {{"pfl_robot_mass: reflected", "pfl_robot_mass: iso"}})));
  double M = 0.0;
  for (const cg::LinkModel& l : model.cell.robot.links)
    M += l.inertia.mass_kg;
  ASSERT_GT(M, 10.0);  // the UR5e's links: some 18 kg
  cg::MonitorData data(model);
  (void)run_at_rest(model, data, kUr5eQ, 0.85, 0.8);
  const cg::SafetyStatusSample& s = data.status;
  ASSERT_TRUE(std::isfinite(s.min_distance_m)) << s.fault_reason;
  const double m_R = 0.5 * M + model.cell.robot.payload_kg;
  EXPECT_NEAR(s.effective_mass_kg, m_R, 1e-12);
  // The limiting region's v_rel,max from that mass (280 N / sqrt(mu k), chest 40 kg, 25 N/mm).
  const cg::BodyRegion* region = nullptr;
  for (const cg::BodyRegion& r : model.cell.safety.body_regions) {
    if (r.id == s.body_region_id)
      region = &r;
  }
  ASSERT_NE(region, nullptr) << int{s.body_region_id};
  ASSERT_TRUE(region->transient_force_n.has_value());
  const double mu = 1.0 / (1.0 / region->effective_mass_kg + 1.0 / m_R);
  EXPECT_NEAR(s.v_rel_max_m_per_s,
              *region->transient_force_n / std::sqrt(mu * region->spring_constant_n_per_m), 1e-9);
}

// The regions' ranking follows the standard's limits (issue 13 item 9): v_rel,max =
// F_transient / sqrt(mu k) with mu = 1 / (1/m_H + 1/m_R), ranked at a very light (1 g) and a
// very heavy (10 t) robot. The lower leg (260 N, 75 kg, 60 N/mm) permits less than the thigh
// (440 N, 75 kg, 50 N/mm) at both, so it ranks first in both though its id is larger; regions
// without transient contact (skull, face) and unknown ids rank before any other; the hand
// (280 N, 0.6 kg, 75 N/mm) and the pelvis (360 N, 40 kg, 25 N/mm) change order with the mass.
TEST(Monitor, RegionsRankByTheirPermittedContactSpeed) {
  const cg::MonitorModel model(
      cg::load_cell(cg::test::one_camera_cell("collaborative.yaml", "collaborative_one")));
  const auto v_rel = [](double F, double m_H, double k_n_per_mm, double m_R) {
    const double mu = 1.0 / (1.0 / m_H + 1.0 / m_R);
    return F / std::sqrt(mu * k_n_per_mm * 1000.0);
  };
  for (const auto* rank : {&model.region_rank_light, &model.region_rank_heavy}) {
    EXPECT_LT((*rank)[12], (*rank)[11]);
    EXPECT_LT((*rank)[1], (*rank)[10]);
    EXPECT_LT((*rank)[2], (*rank)[5]);
    EXPECT_EQ((*rank)[0], 0);
    EXPECT_EQ((*rank)[200], 0);  // not in the table: unknown
    EXPECT_GT((*rank)[12], 0);
  }
  ASSERT_LT(v_rel(260, 75, 60, 1e-3), v_rel(440, 75, 50, 1e-3));
  ASSERT_LT(v_rel(260, 75, 60, 1e4), v_rel(440, 75, 50, 1e4));
  // Hand and pelvis: the order turns between a light and a heavy robot.
  const bool hand_first_light = v_rel(280, 0.6, 75, 1e-3) < v_rel(360, 40, 25, 1e-3);
  const bool hand_first_heavy = v_rel(280, 0.6, 75, 1e4) < v_rel(360, 40, 25, 1e4);
  ASSERT_NE(hand_first_light, hand_first_heavy);
  EXPECT_EQ(model.region_rank_light[10] < model.region_rank_light[7], hand_first_light);
  EXPECT_EQ(model.region_rank_heavy[10] < model.region_rank_heavy[7], hand_first_heavy);
}

namespace {
/// A pair at the tool's point with a voxel of `region` 0.3 m away along y (the arm as placed in
/// `data`), for monitor_judge_pair.
cg::MapDistance tool_pair(const cg::MonitorModel& model, const cg::MonitorData& data,
                          std::uint8_t region) {
  const Eigen::Vector3d p_B = data.robot.X_BT.translation();
  cg::MapDistance pair;
  pair.valid = true;
  pair.empty = false;
  pair.distance_m = 0.3;
  pair.p_robot_B = p_B;
  pair.p_human_B = p_B + Eigen::Vector3d(0.0, 0.3, 0.0);
  pair.link = static_cast<std::uint16_t>(model.cell.robot.dof());
  pair.region = region;
  return pair;
}

/// Six frames of a person (a block of 5 x 5 x 5 voxels) coming at p_B along -y at speed_m_per_s,
/// the last one holding p_B, into the tracker, fitted against the arm as placed in `data`: the
/// person's own speed, as the tracker estimates it.
cg::HumanSpeedEstimate track_person_at(const cg::MonitorModel& model, cg::MonitorData& data,
                                       const Eigen::Vector3d& p_B, std::uint16_t link,
                                       double speed_m_per_s) {
  const double v = model.cell.perception.voxel_size_m;
  const Eigen::Vector3d centre = ((p_B / v).array().floor() + 0.5).matrix() * v;
  const double dt_s = v / speed_m_per_s;  // one voxel per frame
  data.tracker.clear();
  for (int k = 0; k < 6; ++k) {
    std::vector<cg::Voxel> block;
    for (int x = -2; x <= 2; ++x) {
      for (int y = -2; y <= 2; ++y) {
        for (int z = -2; z <= 2; ++z) {
          cg::Voxel vx;
          vx.c_B = centre + v * Eigen::Vector3d(x, y + 5 - k, z);
          block.push_back(vx);
        }
      }
    }
    data.tracker.add_frame(static_cast<std::int64_t>(k * dt_s * 1e9), block);
  }
  (void)data.tracker.estimate(data.capsules);
  return data.tracker.person_at(p_B, link);
}

/// The bundled collaborative cell that measures the human speed: under the ISO 13855 constants
/// the human's 2.0 m/s at contact leaves the robot no contact speed at most regions (issue 13
/// item 8), so a test of contact at a permitted speed measures it.
/// The bundled cells' reference background (edited to `background: none` where a test sends
/// unorganized clouds, which cannot be checked against it).
constexpr const char* kBackground = "background: {tolerance_m: 0.03, max_mismatch_fraction: 0.05}";

/// (Its clouds unorganized: no reference background.)
cg::CellConfig measuring_collaborative_cell() {
  return cg::load_cell(cg::test::one_camera_cell("collaborative_tracking.yaml", "pfl_measuring",
                                                 {{kBackground, "background: none"}}));
}
}  // namespace

// A voxel of two regions whose order turns with the robot's mass (hand 10 and pelvis 7) is
// judged at the pair's own reflected mass: v_rel,max is the smaller of the two regions'
// F / sqrt(mu k) at that mass (a ranking at one fixed mass let the pelvis's 38 % more through
// at 1 kg).
TEST(Monitor, AVoxelOfTwoRegionsIsJudgedAtThePairsOwnMass) {
  const cg::MonitorModel model(
      cg::load_cell(cg::test::one_camera_cell("collaborative.yaml", "collaborative_one")));
  cg::MonitorData data(model);
  (void)run_at_rest(model, data, kUr5eQ, 0.85, 0.8);  // B(q) factored, the arm placed
  cg::MapDistance pair = tool_pair(model, data, 7);
  pair.region_also = 10;
  pair.two_regions = true;
  const cg::PairJudgement j = cg::monitor_judge_pair(model, data, pair, 0.3, true, 0.5, 0.0, 2.0);
  ASSERT_GT(j.m_reflected, 0.0);
  const auto v_rel = [&](double F, double m_H, double k_n_per_mm) {
    const double mu = 1.0 / (1.0 / m_H + 1.0 / j.m_reflected);
    return F / std::sqrt(mu * k_n_per_mm * 1000.0);
  };
  const double hand = v_rel(280, 0.6, 75), pelvis = v_rel(360, 40, 25);
  EXPECT_NEAR(j.v_rel_max, std::min(hand, pelvis), 1e-9);
  EXPECT_EQ(j.region, hand < pelvis ? 10 : 7);
}

// Issue 13 item 8: PFL subtracts the human's speed from the permitted relative contact speed
// (Lucci et al.) only as the law uses it: at or above the cell's floor. A tracked speed of
// 0.3 m/s (a person nearly still, or the tracker's noise) left the robot v_rel,max - 0.3; the
// floor (0.8 m/s in the cell) bounds what a measurement may claim, so v_rel,max - 0.8. A speed
// above the floor is subtracted as measured.
TEST(Monitor, PflSubtractsTheFlooredHumanSpeed) {
  const cg::MonitorModel measuring(measuring_collaborative_cell());
  cg::MonitorData md(measuring);
  (void)run_at_rest(measuring, md, kUr5eQ, 0.85, 0.8);        // B(q) factored, the arm placed
  const cg::MapDistance pair = tool_pair(measuring, md, 10);  // the hand: contact permitted
  const double floor = measuring.cell.safety.ssm.human_speed_floor_m_per_s;
  ASSERT_DOUBLE_EQ(floor, 0.8);
  // The hand's permitted relative speed, computed here apart from the law (review: the test
  // reused the law's own v_rel,max): ISO/TS 15066 A.3, v = F / sqrt(mu k) with the hand's
  // transient 280 N, 0.6 kg and 75 N/mm, mu the reduced mass of the hand and the robot's mass
  // reflected at the tool along the pair, 1 / (u^T J_P B^-1 J_P^T u), B and J_P from the model,
  // solved by full-pivot LU (the law factors B by Cholesky).
  cg::DynamicsData dyn;
  cg::inertia_matrix(measuring.cell.robot, md.robot, dyn);
  cg::Matrix6Xn J;
  cg::point_jacobian(measuring.cell.robot, md.robot, pair.link, pair.p_robot_B, J);
  const Eigen::Index n = static_cast<Eigen::Index>(measuring.cell.robot.dof());
  const Eigen::MatrixXd B = dyn.B.topLeftCorner(n, n);
  const Eigen::MatrixXd J_P = J.topLeftCorner(3, n);
  const Eigen::Vector3d u = (pair.p_human_B - pair.p_robot_B).normalized();
  const Eigen::VectorXd Jt_u = J_P.transpose() * u;
  const double m_R = 1.0 / Jt_u.dot(B.fullPivLu().solve(Jt_u));
  const double mu = 1.0 / (1.0 / 0.6 + 1.0 / m_R);
  const double v_rel_hand = 280.0 / std::sqrt(mu * 75.0 * 1000.0);
  // The pair's own person's speed (issue 13 item 8), one below the floor and one above.
  for (const double speed : {0.3, 1.5}) {
    const cg::HumanSpeedEstimate h =
        track_person_at(measuring, md, pair.p_human_B, pair.link, speed);
    ASSERT_TRUE(h.known);
    // The block comes one voxel a frame straight at the tool: the fit is the block's speed.
    ASSERT_NEAR(h.approach_m_per_s, speed, 0.1 * speed);
    ASSERT_EQ(h.upper_m_per_s > floor, speed > floor) << h.upper_m_per_s;
    const cg::PairJudgement j =
        cg::monitor_judge_pair(measuring, md, pair, 0.3, true, 0.5, 0.0, 2.0);
    ASSERT_NEAR(j.v_rel_max, v_rel_hand, 1e-9);
    ASSERT_GT(v_rel_hand, 1.0);
    EXPECT_NEAR(j.in.v_allowed_m_per_s,
                std::max(0.0, v_rel_hand - std::max(floor, h.upper_m_per_s)), 1e-9)
        << "speed " << speed;
  }
  // The second review: a cell that measures, while its estimate is unknown (too few frames, a
  // gap, a full map), left the robot the whole v_rel,max, more than when it knew a slow person:
  // it subtracts the ISO 13855 speed S_h then takes (2.0 m/s, the larger; none left for the
  // hand).
  md.tracker.clear();
  const cg::PairJudgement unknown =
      cg::monitor_judge_pair(measuring, md, pair, 0.3, true, 0.5, 0.0, 2.0);
  const double iso = std::max(measuring.cell.safety.ssm.human_speed_m_per_s,
                              measuring.cell.safety.ssm.human_speed_close_m_per_s);
  ASSERT_DOUBLE_EQ(iso, 2.0);
  EXPECT_NEAR(unknown.in.v_allowed_m_per_s, std::max(0.0, v_rel_hand - iso), 1e-9);
  // Under the ISO constants the relative contact speed includes the human's too (item 8's
  // last sentence): the ISO 13855 speed at contact, 2.0 m/s, is subtracted. Nothing was: the
  // robot alone was allowed the whole v_rel,max, as if the person stood still.
  const cg::MonitorModel iso_cell(
      cg::load_cell(cg::test::one_camera_cell("collaborative.yaml", "collaborative_one")));
  ASSERT_EQ(iso_cell.cell.safety.ssm.human_speed_source, cg::HumanSpeedSource::kIso13855);
  cg::MonitorData id(iso_cell);
  (void)run_at_rest(iso_cell, id, kUr5eQ, 0.85, 0.8);
  const cg::MapDistance iso_pair = tool_pair(iso_cell, id, 10);
  const cg::PairJudgement at_iso =
      cg::monitor_judge_pair(iso_cell, id, iso_pair, 0.3, true, 0.5, 0.0, 2.0);
  ASSERT_GT(at_iso.v_rel_max, 1.0);
  EXPECT_NEAR(at_iso.in.v_allowed_m_per_s, std::max(0.0, at_iso.v_rel_max - iso), 1e-12);
}

// The law's own time is an input: with a reader of the clock the cycle's work is added to T_r
// (a later reading means a longer S_p), without one (simulated time) nothing is.
TEST(Monitor, OwnWorkEntersTheReactionTime) {
  const cg::MonitorModel model(
      cg::load_cell(cg::test::source_path("config/cells/single_camera.yaml")));
  cg::MonitorData data(model);
  (void)run_at_rest(model, data, kUr5eQ, 0.85, 0.8);
  const std::int64_t t = data.last_eval_ns + kPeriod;
  cg::test::take_joint_state(model, data, joint_state(model.cell.robot, kUr5eQ, t), t);
  (void)cg::monitor_evaluate(model, data, {t, nullptr});
  const double sp_sim = data.status.protective_distance_m;
  static std::int64_t s_now = 0;
  s_now = t + 50'000'000;  // the cycle took 50 ms
  const std::int64_t t2 = t + kPeriod;
  s_now = t2 + 50'000'000;
  cg::test::take_joint_state(model, data, joint_state(model.cell.robot, kUr5eQ, t2), t2);
  (void)cg::monitor_evaluate(model, data, {t2, []() noexcept { return s_now; }});
  const double sp_live = data.status.protective_distance_m;
  // At rest: S_p = v_H (T_r + T_s) + C + Z_d + Z_r; 50 ms more T_r (and the 2 ms older map)
  // adds v_H * 0.052 with v_H = 1.6 or 2.0 m/s.
  const double added = sp_live - sp_sim;
  EXPECT_GE(added, 1.6 * 0.052 - 1e-9) << sp_sim << " " << sp_live;
  EXPECT_LE(added, 2.0 * 0.052 + 1e-9) << sp_sim << " " << sp_live;
}

namespace {
/// The single-camera cell with a second camera at the side, 2 m from the base along -y at 1.5 m,
/// looking along +y and 30 degrees down (each camera on its own topic).
cg::CellConfig two_camera_cell() {
  return cg::load_cell(cg::test::edited_cell(
      "single_camera.yaml", "two_cameras",
      {{"  - name: overhead\n", "  - name: overhead\n    topic: /cameras/overhead/points\n"},
       {"scene:\n",
        "  - name: side\n    topic: /cameras/side/points\n"
        "    pose: {xyz_m: [0.0, -2.0, 1.5], rpy_deg: [-120, 0, 0]}\n"
        "    resolution_px: [160, 120]\n    fov_deg: [87, 58]\n    rate_hz: 30\n"
        "    range_min_m: 0.3\n    range_max_m: 6.0\n    range_noise_m: 0.005\n"
        "    dropout: 0.01\n"
        "    background: {tolerance_m: 0.03, max_mismatch_fraction: 0.05}\nscene:\n"}}));
}

/// Two cameras of two_camera_cell at rest, a joint state every 2 ms: the overhead camera (0)
/// sees nobody, the side camera (1) a person standing at x `person_x_m`; each sends a frame
/// every 34 ms, the side camera 17 ms after the overhead one, until `side_until_s`. `each`
/// runs after every evaluation that follows a cloud (with the sensor that sent it).
void run_two_cameras(const cg::MonitorModel& model, cg::MonitorData& data, double person_x_m,
                     double seconds, double side_until_s,
                     const std::function<void(std::size_t, std::int64_t)>& each = {}) {
  const cg::PointCloudSample nobody =
      cg::bench::depth_cloud(model.cell, 0, std::vector<Eigen::Vector3d>{});
  const cg::PointCloudSample person =
      cg::bench::depth_cloud(model.cell, 1, Eigen::Vector3d(person_x_m, 0.0, 0.0));
  const std::int64_t t0 = 1'000'000'000;
  std::int64_t t = t0;
  int frames[2] = {0, 0};  // each camera's own, so that no two of its frames are identical
  for (int k = 0; k * kPeriod <= static_cast<std::int64_t>(seconds * 1e9); ++k, t += kPeriod) {
    cg::test::take_joint_state(model, data, joint_state(model.cell.robot, kUr5eQ, t), t);
    int sensor = -1;
    if (k % 17 == 0 && (k / 17) % 2 == 0) {
      cg::PointCloudSample f = fresh_frame(nobody, frames[0]++);
      f.stamp_ns = t;
      cg::monitor_take_cloud(model, data, 0, f, t, t);
      sensor = 0;
    } else if (k % 17 == 0 && static_cast<double>(t - t0) * 1e-9 < side_until_s) {
      cg::PointCloudSample f = fresh_frame(person, frames[1]++);
      f.stamp_ns = t;
      cg::monitor_take_cloud(model, data, 1, f, t, t);
      sensor = 1;
    }
    cg::monitor_refresh(model, data, t);
    (void)cg::monitor_evaluate(model, data, {t, nullptr});
    if (sensor >= 0 && each)
      each(static_cast<std::size_t>(sensor), t);
  }
}
}  // namespace

// Issue 14: the map fuses every camera's latest frame. On the code before, each cloud rebuilt
// the whole map alone: a person only the side camera sees vanished with every frame of the
// overhead camera (and a cell of two cameras was refused).
TEST(Monitor, APersonOnlyOneCameraSeesStaysInTheMap) {
  const cg::MonitorModel model(two_camera_cell());
  cg::MonitorData data(model);
  int overhead_frames = 0;
  double after_side = std::numeric_limits<double>::infinity();
  run_two_cameras(model, data, 0.85, 1.0, 10.0, [&](std::size_t sensor, std::int64_t t) {
    const double D = data.status.min_distance_m;
    if (sensor == 1) {
      after_side = D;
      return;
    }
    if (t < 1'200'000'000)
      return;  // both cameras heard from
    ++overhead_frames;
    // The overhead camera sees nobody: the person stays as the side camera last saw them.
    EXPECT_EQ(D, after_side) << "at t " << t;
  });
  EXPECT_GT(overhead_frames, 10);
  // The person, a 0.2 m cylinder at x 0.85 with the base at the origin: the robot is within
  // its reach, not beyond the cell (an empty map reads +inf).
  EXPECT_LT(after_side, 1.0) << data.status.fault_reason;
}

// Issue 14: each camera has its own freshness. On the code before, one shared clock made a
// dead camera unnoticed while another published.
TEST(Monitor, ADeadCameraIsNoticedWhileTheOtherSends) {
  const cg::MonitorModel model(two_camera_cell());
  const std::int64_t timeout_ns = cg::seconds_to_ns(model.cell.safety.timeouts.human_points_s);
  cg::MonitorData data(model);
  std::int64_t side_last = 0, stopped_at = 0;
  run_two_cameras(model, data, 3.0, 1.5, 0.8, [&](std::size_t sensor, std::int64_t t) {
    if (sensor == 1)
      side_last = t;
    if (stopped_at == 0 && data.status.mode == cg::Mode::kFaultStop && side_last > 0 &&
        t > 1'300'000'000)
      stopped_at = t;
  });
  ASSERT_GT(side_last, 0);
  ASSERT_GT(stopped_at, 0) << data.status.fault_reason;
  // Stopped once its last frame is older than the timeout, at the next cloud of the other.
  EXPECT_GT(stopped_at - side_last, timeout_ns);
  EXPECT_LE(stopped_at - side_last, timeout_ns + 34'000'000);
  EXPECT_NE(data.status.fault_reason.find("sensor 'side': human data stale"), std::string::npos)
      << data.status.fault_reason;
  EXPECT_EQ(data.status.fault_reason.find("sensor 'overhead'"), std::string::npos)
      << data.status.fault_reason;
}

// Issue 14: the map is as old as the oldest frame it rests on. A side frame 40 ms old with a
// fresh overhead one: at rest S_p = v_H (T_r + T_s) + C + Z_d + Z_r, and 40 ms more T_r adds
// v_H * 0.04 with the ISO 13855 close speed 2.0 m/s (S_p below the 0.5 m close distance).
TEST(Monitor, AMapOfTwoCamerasIsAsOldAsItsOldestFrame) {
  const double kAtReach = 0.5;  // within S_p at standstill: the scale 0, S_p at it
  const cg::MonitorModel model(two_camera_cell());
  const auto after = [&](cg::MonitorData& data, std::int64_t side_age_ns,
                         std::int64_t overhead_age_ns) {
    run_two_cameras(model, data, kAtReach, 0.5, 10.0);
    const std::int64_t t = data.last_eval_ns + kPeriod;
    cg::PointCloudSample side =
        cg::bench::depth_cloud(model.cell, 1, Eigen::Vector3d(kAtReach, 0.0, 0.0));
    side = fresh_frame(fresh_frame(fresh_frame(side, 0), 0), 0);  // unlike every earlier one
    side.stamp_ns = t - side_age_ns;
    cg::monitor_take_cloud(model, data, 1, side, t, t);
    cg::PointCloudSample overhead = fresh_frame(
        fresh_frame(
            fresh_frame(cg::bench::depth_cloud(model.cell, 0, std::vector<Eigen::Vector3d>{}), 0),
            0),
        0);
    overhead.stamp_ns = t - overhead_age_ns;
    cg::monitor_take_cloud(model, data, 0, overhead, t, t);
    cg::test::take_joint_state(model, data, joint_state(model.cell.robot, kUr5eQ, t), t);
    cg::monitor_refresh(model, data, t);
    (void)cg::monitor_evaluate(model, data, {t, nullptr});
    return data.status.protective_distance_m;
  };
  cg::MonitorData fresh(model), late(model), late_overhead(model);
  const double sp_fresh = after(fresh, 0, 0);
  const double sp_late = after(late, 40'000'000, 0);
  ASSERT_NE(late.status.mode, cg::Mode::kFaultStop) << late.status.fault_reason;
  ASSERT_LT(sp_late, model.cell.safety.ssm.close_distance_m);
  EXPECT_NEAR(sp_late - sp_fresh, 2.0 * 0.040, 1e-9) << sp_fresh << " " << sp_late;
  // The other way round (the camera that sees nobody is the older): the same.
  EXPECT_NEAR(after(late_overhead, 0, 40'000'000) - sp_fresh, 2.0 * 0.040, 1e-9);
}

// Issue 14: a camera's topic carries its own frame; another camera's frame there is placed at
// the wrong pose, so it is malformed data of that camera.
TEST(Monitor, ACloudInAnotherCamerasFrameIsRefused) {
  const cg::MonitorModel model(two_camera_cell());
  cg::MonitorData data(model);
  run_two_cameras(model, data, 0.85, 0.3, 10.0);
  const std::int64_t t = data.last_eval_ns + kPeriod;
  cg::PointCloudSample f = cg::bench::depth_cloud(model.cell, 1, std::vector<Eigen::Vector3d>{});
  f.stamp_ns = t;
  cg::monitor_take_cloud(model, data, 0, f, t, t);  // the side camera's frame on the overhead's
  cg::test::take_joint_state(model, data, joint_state(model.cell.robot, kUr5eQ, t), t);
  cg::monitor_refresh(model, data, t);
  EXPECT_EQ(cg::monitor_evaluate(model, data, {t, nullptr}).mode, cg::Mode::kFaultStop);
  EXPECT_NE(data.status.fault_reason.find("sensor 'overhead': human data malformed: frame_id "
                                          "names another sensor of the cell than this topic's"),
            std::string::npos)
      << data.status.fault_reason;
}

// Issue 13 item 12: an input's age is the larger of its time since reception and its header
// stamp's age plus the cell's clock-offset bound. On the code before, a pipeline running late
// looked fresh (age from reception only) and a stamp from the future went unnoticed.
TEST(Monitor, DataAgeComesFromTheStampsToo) {
  const cg::MonitorModel model(
      cg::load_cell(cg::test::source_path("config/cells/single_camera.yaml")));
  const std::int64_t offset_ns = cg::seconds_to_ns(model.cell.safety.timeouts.clock_offset_max_s);
  ASSERT_EQ(offset_ns, 2'000'000);  // the bundled cell's bound
  const cg::PointCloudSample person =
      cg::bench::depth_cloud(model.cell, 0, Eigen::Vector3d(0.85, 0.0, 0.0));
  // Two monitors in the same state; the last cloud arrives at t, stamped at t in one and 40 ms
  // earlier in the other (the camera pipeline 40 ms late).
  const auto after_cloud = [&](cg::MonitorData& data, std::int64_t late_ns) {
    (void)run_at_rest(model, data, kUr5eQ, 0.85, 0.8);
    const std::int64_t t = data.last_eval_ns + kPeriod;
    // A frame unlike every earlier one (fresh_frame alternates two): its first point 0.3 mm off.
    cg::PointCloudSample frame = fresh_frame(fresh_frame(fresh_frame(person, 0), 0), 0);
    frame.stamp_ns = t - late_ns;
    cg::monitor_take_cloud(model, data, frame, t, t);
    cg::test::take_joint_state(model, data, joint_state(model.cell.robot, kUr5eQ, t), t);
    cg::monitor_refresh(model, data, t);
    return cg::monitor_evaluate(model, data, {t, nullptr});
  };
  cg::MonitorData on_time(model), late(model);
  (void)after_cloud(on_time, 0);
  const cg::MonitorOutput late_out = after_cloud(late, 40'000'000);
  ASSERT_NE(late_out.mode, cg::Mode::kFaultStop) << late.status.fault_reason;
  // At rest S_p = v_H (T_r + T_s) + C + Z_d + Z_r: 40 ms more T_r adds v_H * 0.040, v_H the
  // ISO 13855 close speed 2.0 m/s (S_p stays below the 0.5 m close distance here).
  ASSERT_LT(late.status.protective_distance_m, model.cell.safety.ssm.close_distance_m);
  EXPECT_NEAR(late.status.protective_distance_m - on_time.status.protective_distance_m, 2.0 * 0.040,
              1e-9);

  // 300 ms late: stale at once, its age the lateness plus the offset bound.
  cg::MonitorData very_late(model);
  EXPECT_EQ(after_cloud(very_late, 300'000'000).mode, cg::Mode::kFaultStop);
  EXPECT_NE(very_late.status.fault_reason.find("human data stale (302 ms old)"), std::string::npos)
      << very_late.status.fault_reason;

  // Stamped ahead of the monitor's clock: within the bound it is taken (as at its reception),
  // beyond it the stamp lies.
  cg::MonitorData ahead_ok(model), ahead(model);
  EXPECT_NE(after_cloud(ahead_ok, -1'000'000).mode, cg::Mode::kFaultStop)
      << ahead_ok.status.fault_reason;
  EXPECT_EQ(after_cloud(ahead, -3'000'000).mode, cg::Mode::kFaultStop);
  EXPECT_NE(ahead.status.fault_reason.find("human data malformed: stamped ahead of the monitor's "
                                           "clock by more than timeouts.clock_offset_max_s"),
            std::string::npos)
      << ahead.status.fault_reason;

  // Joint states the same: 100 ms late is stale (the timeout is 50 ms), 3 ms ahead a fault.
  const auto joint_state_stamped = [&](std::int64_t late_ns) {
    cg::MonitorData data(model);
    (void)run_at_rest(model, data, kUr5eQ, 0.85, 0.8);
    const std::int64_t t = data.last_eval_ns + kPeriod;
    cg::monitor_take_joint_state(model, data, joint_state(model.cell.robot, kUr5eQ, t - late_ns), t,
                                 t);
    cg::monitor_refresh(model, data, t);
    (void)cg::monitor_evaluate(model, data, {t, nullptr});
    return data.status.fault_reason;
  };
  EXPECT_NE(joint_state_stamped(100'000'000).find("joint states stale (102 ms old)"),
            std::string::npos);
  // A stamp older than the clock itself (simulated time starts at 0) is very old, not as old as
  // the clock: stale. One stamp far ahead (refused) does not make every later true sample out of
  // order.
  {
    cg::MonitorData data(model);
    const std::int64_t t = 20'000'000;
    cg::monitor_take_joint_state(
        model, data,
        joint_state(model.cell.robot, kUr5eQ, std::numeric_limits<std::int64_t>::min()), t, t);
    cg::monitor_refresh(model, data, t);
    (void)cg::monitor_evaluate(model, data, {t, nullptr});
    EXPECT_NE(data.status.fault_reason.find("joint states stale"), std::string::npos)
        << data.status.fault_reason;
  }
  {
    cg::MonitorData data(model);
    (void)run_at_rest(model, data, kUr5eQ, 0.85, 0.2);
    std::int64_t t = data.last_eval_ns + kPeriod;
    cg::monitor_take_joint_state(
        model, data,
        joint_state(model.cell.robot, kUr5eQ, std::numeric_limits<std::int64_t>::max()), t, t);
    EXPECT_EQ(data.health.joint_state.fault, cg::JointStateFault::kStampAhead);
    t += kPeriod;
    cg::monitor_take_joint_state(model, data, joint_state(model.cell.robot, kUr5eQ, t), t, t);
    EXPECT_EQ(data.health.joint_state.fault, cg::JointStateFault::kNone);
  }
  EXPECT_NE(joint_state_stamped(-3'000'000)
                .find("joint state stamped ahead of the monitor's clock by more than "
                      "timeouts.clock_offset_max_s"),
            std::string::npos);
}

// Issue 13 item 4: the law keeps D >= S_p at the speed the robot will have once it follows the
// scale; a robot that ignores the scale never has it. Joint 1 turns at 1.5 rad/s whatever the
// scale says, sweeping the arm towards a person standing still; the law lowers the scale (its
// nominal speed rises to the joint-limit bound as measured / the obeyed scale), and on the code
// before the robot was stopped only once D fell below S_p at standstill. Now it stops as soon as
// D falls below S_p at its measured speed (a stop decided now): earlier, at a
// D where S_p at standstill, v_H (T_r + the stopping delay) + Z_d + Z_r, is still far below it.
// A driver that sends no velocities is checked on the positions' change (it went unchecked).
TEST(Monitor, ARobotThatIgnoresTheScaleStopsAtItsMeasuredSpeed) {
  for (const bool with_velocities : {true, false}) {
    SCOPED_TRACE(with_velocities ? "velocities sent" : "no velocities");
    const cg::MonitorModel model(
        cg::load_cell(cg::test::source_path("config/cells/single_camera.yaml")));
    cg::MonitorData data(model);
    const cg::SsmParams& p = model.cell.safety.ssm;
    std::vector<double> q = kUr5eQ;
    q[0] = -1.2;  // the person stands at q1 = 0, in front of the table
    (void)run_at_rest(model, data, q, 0.85, 0.8);
    ASSERT_EQ(data.status.mode, cg::Mode::kNormal) << data.status.fault_reason;
    const cg::PointCloudSample person =
        cg::bench::depth_cloud(model.cell, 0, Eigen::Vector3d(0.85, 0.0, 0.0));
    constexpr double kQd1 = 1.5;  // rad/s, under the UR5e's pi
    std::int64_t t = data.last_eval_ns;
    int frame = 0;
    bool stopped = false;
    double D_at_stop = 0.0, sp0_at_stop = 0.0;
    std::string reason;
    for (int k = 0; k < 1000 && !stopped; ++k) {
      t += kPeriod;
      q[0] += kQd1 * 2e-3;  // the robot ignores the scale
      cg::JointStateSample js = cg::test::joint_state(model.cell.robot, q, kQd1, t);
      if (!with_velocities)
        js.velocity_count = 0;
      cg::test::take_joint_state(model, data, js, t);
      if (k % 17 == 0)
        cg::test::take_cloud(model, data, fresh_frame(person, frame++), t);
      cg::monitor_refresh(model, data, t);
      const cg::MonitorOutput out = cg::monitor_evaluate(model, data, {t, nullptr});
      if (out.mode == cg::Mode::kProtectiveStop) {
        stopped = true;
        D_at_stop = data.status.min_distance_m;
        reason = data.status.fault_reason;
        // S_p at standstill: T_r = reaction time + the data's age (clouds taken as stamped, with
        // the 2 ms clock-offset bound), T_s = the stopping delay; v_H by ISO 13855.
        const double age_s = static_cast<double>(t - data.health.human_points[0].taken_ns) * 1e-9;
        const double T = p.reaction_time_s + age_s + p.stopping.delay_s;
        const double Z = p.intrusion_distance_m + p.human_uncertainty_m + p.robot_uncertainty_m;
        sp0_at_stop = p.human_speed_close_m_per_s * T + Z;
        if (sp0_at_stop > p.close_distance_m)
          sp0_at_stop = std::max(p.close_distance_m, p.human_speed_m_per_s * T + Z);
      }
    }
    ASSERT_TRUE(stopped) << "the sweep never stopped";
    EXPECT_NE(reason.find("the robot is faster than the scale allows"), std::string::npos)
        << reason;
    EXPECT_GT(D_at_stop, sp0_at_stop + 0.1) << "D " << D_at_stop << ", S_p(0) " << sp0_at_stop;
    EXPECT_LT(data.status.measured_speed_margin_m, 0.0);
  }
}

// The check's separation in closed form (constant deceleration, ISO/TS 15066 5.5.4): a pair the
// tool moves straight at, at its measured speed v: S_p = v_H (T_r + T_s) + v T_r + v delay
// + v (T_s - delay) / 2 + C + Z_d + Z_r with T_s = delay + v_T / a, v_H by ISO 13855 (2.0 m/s
// when the whole S_p is at most 0.5 m): a stop decided now, with no grace (the reaction lag a
// new scale needs is the law's, not the check's: a lag given in the inputs is ignored).
TEST(Monitor, TheSeparationAtTheMeasuredSpeedInClosedForm) {
  const cg::MonitorModel model(
      cg::load_cell(cg::test::source_path("config/cells/single_camera.yaml")));
  const cg::SsmParams& p = model.cell.safety.ssm;
  const double a = p.stopping.deceleration_m_per_s2, delay = p.stopping.delay_s;
  const double Z = p.intrusion_distance_m + p.human_uncertainty_m + p.robot_uncertainty_m;
  for (const double v : {0.0, 0.1, 0.4, 1.2}) {
    for (const double latency : {0.0, 0.04}) {
      cg::SsmInputs in;
      in.monitor_latency_s = latency;
      in.lag_s = p.reaction_time_s;
      in.v_lag_m_per_s = v;
      const double v_T = std::max(v, 0.25);
      const double T_r = p.reaction_time_s + latency, T_s = delay + v_T / a;
      const auto S = [&](double v_H) {
        return v_H * (T_r + T_s) + v * T_r + v * delay + v * (T_s - delay) / 2.0 + Z;
      };
      double v_H = p.human_speed_close_m_per_s, S_p = S(v_H);
      if (S_p > p.close_distance_m) {
        v_H = p.human_speed_m_per_s;
        S_p = std::max(p.close_distance_m, S(v_H));
      }
      EXPECT_NEAR(cg::separation_at_measured_speed(p, v, in, v_T), S_p, 1e-12)
          << "v " << v << ", latency " << latency;
    }
  }
}

// Every status says what the cell runs with below the standard or the safe choice (issue 13
// item 15): here a named deviation and hidden space counted as free, in the cell's order.
TEST(Monitor, TheStatusCarriesTheCellsWarnings) {
  const auto file =
      cg::test::edited_cell("single_camera.yaml", "warned",
                            {{"human_speed_m_per_s: 1.6 ", "human_speed_m_per_s: 1.4 "},
                             {"  body_regions:\n",
                              "  deviations:\n    - {parameter: ssm.human_speed_m_per_s, reason: "
                              "'fenced aisle'}\n  body_regions:\n"}});
  const cg::MonitorModel model(cg::load_cell(file));
  cg::MonitorData data(model);
  (void)run_at_rest(model, data, kUr5eQ, 0.85, 0.2);
  EXPECT_EQ(data.status.warnings.rfind("deviation from the standard: ssm.human_speed_m_per_s: "
                                       "1.4 m/s is below ISO 13855's 1.6 m/s (deviation: fenced "
                                       "aisle); perception.occluded_space: free: ",
                                       0),
            0u)
      << data.status.warnings;
}

namespace {

/// Runs the single-camera cell at rest past its human-data timeout (or `seconds`) with one
/// frame of a person at 0.85 m sent every 17 cycles, `touch(frame, k)` changing it before each
/// send; the mode and reason at the end.
template <class Touch>
std::pair<cg::Mode, std::string> frozen_run(Touch&& touch, double seconds = 0.0) {
  const cg::MonitorModel model(
      cg::load_cell(cg::test::source_path("config/cells/single_camera.yaml")));
  cg::MonitorData data(model);
  cg::PointCloudSample frame = cg::bench::depth_cloud(model.cell, 0, Eigen::Vector3d(0.85, 0, 0));
  const auto timeout_ns =
      static_cast<std::int64_t>(model.cell.safety.timeouts.human_points_s * 1e9);
  std::int64_t t = 1'000'000'000;
  cg::MonitorOutput out;
  const std::int64_t run_ns =
      std::max(timeout_ns + 10 * kPeriod, static_cast<std::int64_t>(seconds * 1e9));
  for (int k = 0; k * kPeriod <= run_ns; ++k, t += kPeriod) {
    cg::test::take_joint_state(model, data, joint_state(model.cell.robot, kUr5eQ, t), t);
    if (k % 17 == 0) {
      touch(frame, k);
      cg::test::take_cloud(model, data, frame, t);
    }
    cg::monitor_refresh(model, data, t);
    out = cg::monitor_evaluate(model, data, {t, nullptr});
  }
  return {out.mode, data.status.fault_reason};
}

}  // namespace

// A camera that resends its last frame bit for bit (frozen) is no fresh data: the human data go
// stale after the cell's timeout and the monitor stops, though frames keep arriving.
TEST(Monitor, AFrozenCameraGoesStale) {
  const auto [mode, reason] = frozen_run([](cg::PointCloudSample&, int) {});
  EXPECT_EQ(mode, cg::Mode::kFaultStop);
  EXPECT_NE(reason.find("human data stale"), std::string::npos) << reason;
}

// A stalled driver replaying its ring of old frames: nine distinct frames in turn (second
// review: with a history of 8 fingerprints, cycling 9 kept the scale at 1 for 3 s). The history
// holds each camera's last 64 (2 s at 30 Hz): a ring of 9, or of up to 64, is no fresh data.
TEST(Monitor, AReplayedRingOfOldFramesGoesStale) {
  std::vector<cg::PointCloudSample> ring;
  const auto [mode, reason] = frozen_run(
      [&ring](cg::PointCloudSample& frame, int k) {
        if (ring.empty()) {
          for (int i = 0; i < 9; ++i)
            ring.push_back(fresh_frame(frame, i));
        }
        frame = ring[static_cast<std::size_t>(k / 17) % ring.size()];
      },
      1.0);
  EXPECT_EQ(mode, cg::Mode::kFaultStop);
  EXPECT_NE(reason.find("human data stale"), std::string::npos) << reason;
}

// The same with a depth image frozen while other bytes of the cloud stay live (labels from a
// labeller on a live colour stream, padding, intensity): the depth is what the map rests on, so
// a frame whose x, y, z repeat is no fresh data whatever its other bytes (review of issue 14:
// hashed whole, it stayed at scale 1 for 3 s).
TEST(Monitor, AFrozenDepthWithLiveOtherBytesGoesStale) {
  const auto [mode, reason] = frozen_run([](cg::PointCloudSample& frame, int k) {
    ASSERT_EQ(frame.point_step, 16u);               // x, y, z, a label at 12 and 3 bytes of padding
    frame.data[15] = static_cast<std::uint8_t>(k);  // padding
    frame.data[16 * 100 + 12] = static_cast<std::uint8_t>(k % 13);  // a label
  });
  EXPECT_EQ(mode, cg::Mode::kFaultStop);
  EXPECT_NE(reason.find("human data stale"), std::string::npos) << reason;
}

namespace {

/// A monitor on the default cell in normal operation at rest, nobody in view, at time `t`.
struct Running {
  Running()
      : model(cg::load_cell(cg::test::source_path("config/cells/single_camera.yaml"))),
        data(model) {
    // Nobody in view (the person far outside the monitored volume): the scale may be 1.
    (void)run_at_rest(model, data, kUr5eQ, 40.0, 0.8);
    t = data.last_eval_ns;
    EXPECT_EQ(data.status.mode, cg::Mode::kNormal) << data.status.fault_reason;
  }
  cg::MonitorOutput evaluate_at(std::int64_t when) {
    cg::monitor_refresh(model, data, when);
    return cg::monitor_evaluate(model, data, {when, nullptr});
  }
  cg::MonitorModel model;
  cg::MonitorData data;
  std::int64_t t = 0;
};

}  // namespace

// Input timeouts to the nanosecond: at the timeout the input still counts, one heartbeat past it
// (the next evaluation) the monitor stops, saying how old the input is.
TEST(Monitor, StaleJointStatesStopRightAfterTheirTimeout) {
  Running m;
  const auto timeout = static_cast<std::int64_t>(m.model.cell.safety.timeouts.joint_state_s * 1e9);
  ASSERT_EQ(timeout, 50'000'000);
  const std::int64_t last = m.data.health.joint_state_taken_ns;
  EXPECT_NE(m.evaluate_at(last + timeout).mode, cg::Mode::kFaultStop) << m.data.status.fault_reason;
  const cg::MonitorOutput out = m.evaluate_at(last + timeout + 20'000'000);
  EXPECT_EQ(out.mode, cg::Mode::kFaultStop);
  EXPECT_EQ(out.speed_scaling, 0.0);
  EXPECT_EQ(m.data.status.fault_reason, "joint states stale (70 ms old)");
}

TEST(Monitor, StaleHumanDataStopRightAfterTheirTimeout) {
  Running m;
  const auto timeout = static_cast<std::int64_t>(m.model.cell.safety.timeouts.human_points_s * 1e9);
  const std::int64_t last = m.data.health.human_points[0].taken_ns;
  // Joint states keep coming.
  std::int64_t t = m.t;
  for (; t + kPeriod <= last + timeout; t += kPeriod) {
    cg::test::take_joint_state(m.model, m.data,
                               joint_state(m.model.cell.robot, kUr5eQ, t + kPeriod), t + kPeriod);
  }
  EXPECT_NE(m.evaluate_at(last + timeout).mode, cg::Mode::kFaultStop) << m.data.status.fault_reason;
  cg::test::take_joint_state(m.model, m.data,
                             joint_state(m.model.cell.robot, kUr5eQ, last + timeout + kPeriod),
                             last + timeout + kPeriod);
  const cg::MonitorOutput out = m.evaluate_at(last + timeout + kPeriod);
  EXPECT_EQ(out.mode, cg::Mode::kFaultStop);
  EXPECT_NE(m.data.status.fault_reason.find("human data stale (15"), std::string::npos)
      << m.data.status.fault_reason;
}

// Joint states the monitor cannot trust stop it at once, each with its reason; the fault then
// latches (a reset is needed once they are valid again).
TEST(Monitor, BadJointStatesStopAtOnceWithTheirReason) {
  struct Case {
    const char* name;
    std::function<void(cg::JointStateSample&)> edit;
    const char* reason;
  };
  const Case cases[] = {
      {"wrong size", [](cg::JointStateSample& js) { js.position_count = 5; },
       "joint state has the wrong size for the robot model"},
      {"NaN", [](cg::JointStateSample& js) { js.position[4] = std::nan(""); },
       "joint state not finite at wrist_2_joint"},
      {"infinite velocity",
       [](cg::JointStateSample& js) { js.velocity[0] = std::numeric_limits<double>::infinity(); },
       "joint state not finite at shoulder_pan_joint"},
      {"beyond a limit", [](cg::JointStateSample& js) { js.position[2] = 3.5; },
       "joint state outside position limits at elbow_joint"},
      {"unknown name", [](cg::JointStateSample& js) { js.name[1] = "shoulder"; },
       "joint state lacks model joint shoulder_lift_joint"},
      {"beyond a velocity limit",
       [](cg::JointStateSample& js) { js.velocity[1] = 1.06 * 3.1415926535897931; },
       "joint state faster than its velocity limit at shoulder_lift_joint"},
      {"stamp running back", [](cg::JointStateSample& js) { js.stamp_ns -= 1'000'000'000; },
       "joint state stamp older than the previous one (out of order)"},
  };
  for (const Case& c : cases) {
    Running m;
    const std::int64_t t = m.t + kPeriod;
    cg::JointStateSample js = joint_state(m.model.cell.robot, kUr5eQ, t);
    c.edit(js);
    cg::test::take_joint_state(m.model, m.data, js, t);
    const cg::MonitorOutput out = m.evaluate_at(t);
    EXPECT_EQ(out.mode, cg::Mode::kFaultStop) << c.name;
    EXPECT_EQ(out.speed_scaling, 0.0) << c.name;
    EXPECT_EQ(m.data.status.fault_reason, c.reason) << c.name;
    // Valid again: still stopped, latched.
    const std::int64_t t2 = t + kPeriod;
    cg::test::take_joint_state(m.model, m.data, joint_state(m.model.cell.robot, kUr5eQ, t2), t2);
    EXPECT_EQ(m.evaluate_at(t2).mode, cg::Mode::kFaultStop) << c.name;
    EXPECT_EQ(m.data.status.fault_reason,
              "fault latched: send a reset (cobot-guard reset) once inputs are valid")
        << c.name;
  }
}

// The cell's tool speed limit is the robot's safety-rated one: the law takes stopping times at
// it when the speed cannot be measured, so a robot measured faster than it is a fault, not a
// robot believed slower. Stretched UR5e turning joint 1 at 3 rad/s (within its 3.14 rad/s
// limit, positions and velocities consistent): the tool moves at 3 rad/s times its distance
// from the joint's axis, beyond 2.0 m/s + 5 %.
TEST(Monitor, ToolFasterThanItsSafetyRatedLimitIsAFault) {
  const cg::MonitorModel model(
      cg::load_cell(cg::test::source_path("config/cells/single_camera.yaml")));
  cg::MonitorData data(model);
  std::vector<double> q{3.0, -0.3, 0.0, -1.57, 1.57, 0.0};  // reaching away from the person
  cg::RobotData fk;
  cg::forward_kinematics(model.cell.robot, fk, q);
  const Eigen::Vector3d p_BT = fk.X_BT.translation();
  const double v_tool = 3.0 * std::hypot(p_BT.x(), p_BT.y());
  ASSERT_GT(v_tool, 1.05 * model.cell.safety.ssm.max_tool_speed_m_per_s);
  (void)run_at_rest(model, data, q, 0.85, 0.8);  // a person in view: the law runs
  ASSERT_TRUE(std::isfinite(data.status.min_distance_m)) << data.status.fault_reason;
  std::int64_t t = data.last_eval_ns;
  cg::MonitorOutput out;
  for (int k = 0; k < 3; ++k) {
    t += kPeriod;
    q[0] -= 3.0 * 0.002;
    cg::test::take_joint_state(model, data, cg::test::joint_state(model.cell.robot, q, -3.0, t), t);
    cg::monitor_refresh(model, data, t);
    out = cg::monitor_evaluate(model, data, {t, nullptr});
  }
  EXPECT_EQ(out.mode, cg::Mode::kFaultStop);
  EXPECT_EQ(out.speed_scaling, 0.0);
  EXPECT_NE(data.status.fault_reason.find("tool faster than safety.ssm.max_tool_speed_m_per_s"),
            std::string::npos)
      << data.status.fault_reason;
}

// A driver repeating one stamp would keep the velocity check from ever comparing: positions
// that moved under the same stamp stop the robot; an identical duplicate does not.
TEST(Monitor, PositionsThatMoveUnderARepeatedStampStop) {
  for (const double step_rad : {0.0, 0.002}) {
    Running m;
    std::vector<double> q = kUr5eQ;
    const std::int64_t stamp = m.t;  // Running's last joint state carried this stamp
    q[0] += step_rad;
    const std::int64_t now = m.t + kPeriod;
    cg::test::take_joint_state(m.model, m.data,
                               cg::test::joint_state(m.model.cell.robot, q, 0.0, stamp), now);
    const cg::MonitorOutput out = m.evaluate_at(now);
    if (step_rad > 0.0) {
      EXPECT_EQ(out.mode, cg::Mode::kFaultStop);
      EXPECT_EQ(m.data.status.fault_reason,
                "joint state velocity disagrees with its position change at shoulder_pan_joint");
    } else {
      EXPECT_NE(out.mode, cg::Mode::kFaultStop) << m.data.status.fault_reason;
    }
  }
}

// The law takes v_R and the tool's speed from the reported velocities: a driver reporting zeros
// while the robot moves would read as a robot at rest. Positions advancing at 1 rad/s with
// velocities 0: a fault at once; with velocities 1 rad/s: none.
TEST(Monitor, VelocitiesThatDisagreeWithThePositionsStop) {
  for (const double reported : {0.0, 1.0}) {
    Running m;
    std::vector<double> q = kUr5eQ;
    std::int64_t t = m.t;
    cg::MonitorOutput out;
    for (int k = 0; k < 3; ++k) {
      t += kPeriod;
      q[0] += 1.0 * 0.002;
      cg::test::take_joint_state(m.model, m.data,
                                 cg::test::joint_state(m.model.cell.robot, q, reported, t), t);
      out = m.evaluate_at(t);
    }
    if (reported == 0.0) {
      EXPECT_EQ(out.mode, cg::Mode::kFaultStop);
      EXPECT_EQ(m.data.status.fault_reason.rfind(
                    "joint state velocity disagrees with its position change at "
                    "shoulder_pan_joint",
                    0),
                0u)
          << m.data.status.fault_reason;
    } else {
      EXPECT_NE(out.mode, cg::Mode::kFaultStop) << m.data.status.fault_reason;
    }
  }
}

namespace {

/// A person's cylinder as depth_cloud draws it (radius 0.2 m, 1.75 m tall).
constexpr double kPersonRadius = 0.2;

struct MotionOutcome {
  double published = 0.0;
  double first = 0.0;  ///< published by the first cycle that saw the people (robot at full scale)
  double law_first = 0.0;  ///< the law's alpha of that cycle (MonitorData::law_alpha)
  double law = 0.0;        ///< the law's alpha of the last cycle
  std::size_t pairs_judged = 0;
  cg::Mode mode = cg::Mode::kFaultStop;
  double D = 0.0;  ///< the status's min_distance_m of the last cycle
};

/// The room empty and the arm at rest at q until the monitor runs at full scale; then the arm
/// moves at qd (positions and velocities consistent) while `people` come into view; the
/// published scale of the first cycle that sees them and after 8 cycles (16 ms; the arm does
/// not obey the scale, so its measured speed over the scale grows).
MotionOutcome published_after_motion(const cg::MonitorModel& model, std::vector<double> q,
                                     const std::vector<double>& qd,
                                     const std::vector<Eigen::Vector3d>& people) {
  cg::MonitorData data(model);
  const cg::RobotModel& robot = model.cell.robot;
  const cg::PointCloudSample empty =
      cg::bench::depth_cloud(model.cell, 0, std::vector<Eigen::Vector3d>{});
  const cg::PointCloudSample seen = cg::bench::depth_cloud(model.cell, 0, people);
  std::int64_t t = 1'000'000'000;
  int frame = 0;
  for (int k = 0; k < 700; ++k, t += kPeriod) {
    cg::test::take_joint_state(model, data, joint_state(robot, q, t), t);
    if (k % 17 == 0)
      cg::test::take_cloud(model, data, fresh_frame(empty, frame++), t);
    cg::monitor_refresh(model, data, t);
    (void)cg::monitor_evaluate(model, data, {t, nullptr});
  }
  EXPECT_EQ(data.status.speed_scaling, 1.0) << data.status.fault_reason;
  MotionOutcome out;
  for (int k = 0; k < 8; ++k, t += kPeriod) {
    cg::JointStateSample js = joint_state(robot, q, t);
    for (std::size_t j = 0; j < robot.dof(); ++j) {
      q[j] += qd[j] * 2e-3;
      js.position[j] = q[j];
      js.velocity[j] = qd[j];
    }
    cg::test::take_joint_state(model, data, js, t);
    if (k == 0)
      cg::test::take_cloud(model, data, fresh_frame(seen, frame++), t);
    cg::monitor_refresh(model, data, t);
    out.published = cg::monitor_evaluate(model, data, {t, nullptr}).speed_scaling;
    if (k == 0) {
      out.first = out.published;
      out.law_first = data.law_alpha;
    }
    out.law = data.law_alpha;
    out.pairs_judged = data.pairs_judged;
    out.mode = data.status.mode;
    out.D = data.status.min_distance_m;
  }
  return out;
}

/// The UR5e stretched out (q = (0, 0, 0, -pi/2, pi/2, 0)) turning joint 1 at 1.6 rad/s, its
/// tool at about 1.5 m/s: the tool's place and direction of motion in the cell, people placed
/// along it, and the closed form of ISO/TS 15066 at the pair (tool, person) once the arm has
/// turned for some 2 ms cycles: S_p = v_H (T_r + T_s) + v_R T_r + S_s + Z for a stop decided
/// then, at the tool's speed, T_s = delay + v_T / a, S_s = v_R (delay + (T_s - delay) / 2), D
/// 0.05 m longer than the cylinder's true distance (the map sees the near side through 4 cm
/// voxels), in the monitor's favour.
struct TurningTool {
  const cg::CellConfig& cell;
  std::vector<double> q0, qd;
  Eigen::Vector3d p_T, w;  ///< the tool in the cell; its horizontal direction of motion
  double v_T = 0.0, r_tool = 0.0;

  explicit TurningTool(const cg::CellConfig& c)
      : cell(c), q0{0.0, 0.0, 0.0, -M_PI / 2, M_PI / 2, 0.0}, qd(c.robot.dof(), 0.0) {
    qd[0] = 1.6;
    const Eigen::Vector3d v = tool_velocity(q0, p_T);
    v_T = v.norm();
    w = v;
    w.z() = 0.0;
    w.normalize();
    r_tool = c.robot.links[c.robot.dof() - 1].capsules.front().radius_m;
  }
  /// The tool's velocity at q (and its place, into p).
  Eigen::Vector3d tool_velocity(const std::vector<double>& q, Eigen::Vector3d& p) const {
    cg::RobotData rd;
    cg::DynamicsData dyn;
    const std::size_t n = cell.robot.dof();
    cg::forward_kinematics(cell.robot, rd, q);
    cg::point_jacobian(cell.robot, rd, n, rd.X_BT.translation(), dyn.J);
    p = cell.X_WB * rd.X_BT.translation();
    return cell.X_WB.linear() * dyn.J.block<3, 1>(0, 0) * qd[0];
  }
  /// A person's place on the floor, surface_m ahead of the tool's surface (behind: negative,
  /// less twice the radii).
  [[nodiscard]] Eigen::Vector3d at(double surface_m) const {
    Eigen::Vector3d c = p_T + w * (surface_m + kPersonRadius + r_tool);
    c.z() = 0.0;
    return c;
  }
  struct Pair {
    double D = 0.0, v_R = 0.0, v_T = 0.0;
  };
  /// The pair (tool, person) after `cycles` cycles of 2 ms.
  [[nodiscard]] Pair pair_after(int cycles, const Eigen::Vector3d& person) const {
    std::vector<double> q = q0;
    q[0] += cycles * qd[0] * 2e-3;
    Eigen::Vector3d p;
    const Eigen::Vector3d v = tool_velocity(q, p);
    Eigen::Vector3d to = person - p;
    to.z() = 0.0;
    return {to.norm() - kPersonRadius - r_tool + 0.05, v.dot(to.normalized()), v.norm()};
  }
  [[nodiscard]] double S_p(const Pair& pair, double v_H, double T_r) const {
    const cg::SsmParams& s = cell.safety.ssm;
    const double a = s.stopping.deceleration_m_per_s2, d = s.stopping.delay_s;
    const double Z = s.human_uncertainty_m + s.robot_uncertainty_m + s.intrusion_distance_m;
    const double T_s = d + pair.v_T / a;
    return v_H * (T_r + T_s) + pair.v_R * T_r + pair.v_R * (d + (T_s - d) / 2.0) + Z;
  }
};

}  // namespace

// Issue 13 item 1: every pair, not each capsule's nearest voxel. The UR5e stretched out
// (q = (0, 0, 0, -pi/2, pi/2, 0)) turns joint 1 at 1.6 rad/s, its tool at about 1.5 m/s.
// Person A stands behind the tool (the arm moves away from them), 1.30 m from it and nearer
// than B to every capsule; person B stands ahead, 1.45 m from the tool, in its path. A monitor
// judging only each capsule's nearest voxel judges only A, towards whom no point moves, and
// does not stop (the review measured alpha 0.952 where 0.744 was needed). ISO/TS 15066 at the
// pair (tool, B) for a stop decided now, at the tool's speed: S_p = v_H (T_r + T_s) + v_R T_r
// + S_s + Z, with T_s = delay + v_T / a and S_s = v_R (delay + (T_s - delay) / 2), taken with
// T_r 0.05 s (the monitor adds its latency) and D 0.05 m longer than the cylinder's true
// distance (the map sees B's near side through 4 cm voxels), both in the monitor's favour: D
// is below it, so the robot must stop (and no scale it is given now helps: the law's S_l comes
// on top).
TEST(Monitor, AFartherPersonInThePathBindsBeforeANearerOneBehind) {
  // The default cell's camera sees only B's feet there (review: the map was 0.17 m long, more
  // than the 0.05 m granted below); one straight above the arm sees both people whole.
  cg::MonitorModel model(cg::load_cell(
      cg::test::edited_cell("single_camera.yaml", "overhead_ab",
                            {{"pose: {xyz_m: [1.2, 0.0, 2.6], rpy_deg: [180, 30, 0]}",
                              "pose: {xyz_m: [-0.9, -0.4, 3.2], rpy_deg: [180, 0, 90]}"}})));
  const TurningTool tool(model.cell);
  const std::vector<double>& q0 = tool.q0;
  const std::vector<double>& qd = tool.qd;
  ASSERT_NEAR(tool.v_T, 1.5, 0.1);
  const Eigen::Vector3d A = tool.at(-1.30 - 2 * (kPersonRadius + tool.r_tool));  // 1.30 m gap
  const Eigen::Vector3d B = tool.at(1.45);
  // Both in view: each alone is in the map, B no farther than its true distance plus 0.05 m.
  const MotionOutcome b_alone = published_after_motion(model, q0, qd, {B});
  ASSERT_LT(b_alone.D, 1.45 + 0.05);
  ASSERT_TRUE(std::isfinite(published_after_motion(model, q0, qd, {A}).D));
  const MotionOutcome every = published_after_motion(model, q0, qd, {A, B});
  // The closed form at the pair (tool, B), at the last pose (the arm turned 0.026 rad), with
  // T_r 0.05 s (the monitor adds its latency) and v_H 1.6 m/s (S_p > close_distance_m here).
  const TurningTool::Pair pair = tool.pair_after(8, B);
  const double D = pair.D, v_R = pair.v_R;
  const double S_p_now = tool.S_p(pair, model.cell.safety.ssm.human_speed_m_per_s, 0.05);
  ASSERT_GT(v_R, 1.3);
  ASSERT_LT(D, S_p_now);
  EXPECT_EQ(every.mode, cg::Mode::kProtectiveStop) << "D " << D << ", S_p " << S_p_now;
  EXPECT_EQ(every.published, 0.0);
  // Each capsule's nearest pair alone (the law before) sees only A, towards whom nothing moves:
  // it does not stop.
  model.pair_search = cg::PairSearch::kNearestOnly;
  const MotionOutcome nearest_only = published_after_motion(model, q0, qd, {A, B});
  EXPECT_NE(nearest_only.mode, cg::Mode::kProtectiveStop);
  EXPECT_GT(nearest_only.published, 0.5);
}

// The measured speed with two cameras (cells/tracking.yaml): the fused map mixes capture
// times, so it is tracked only at instants both cameras captured (synchronized, stamps within
// 5 ms). A person walks at 1.0 m/s towards the robot from 2.6 m to 1.9 m from its base, both
// cameras at 30 Hz. Synchronized: a measured v_H is in use, at or above the 0.8 m/s floor and
// below ISO 13855's 1.6 m/s (a slow walker costs less speed). One camera half a frame late
// (16 ms): no instant of both, the speed is unknown, the ISO 13855 constants (1.6 m/s, or
// 2.0 within 0.5 m) apply.
TEST(Monitor, TwoCamerasSpeedIsTrackedAtTheirCommonInstantsOnly) {
  const cg::MonitorModel model(cg::load_cell(cg::test::source_path("config/cells/tracking.yaml")));
  const cg::CellConfig& cell = model.cell;
  ASSERT_EQ(cell.sensors.size(), 2u);
  ASSERT_EQ(cell.safety.ssm.human_speed_source, cg::HumanSpeedSource::kMeasured);
  const auto v_H_after_walk = [&](std::int64_t lag_ns) {
    cg::MonitorData data(model);
    std::int64_t t = 1'000'000'000;
    int frame = 0;
    double v_H = -1.0;
    for (int k = 0; k < 17 * 24; ++k, t += kPeriod) {
      cg::test::take_joint_state(model, data, joint_state(cell.robot, kUr5eQ, t), t);
      if (k % 17 == 0) {
        const double x = -2.6 + 1.0 * 1e-9 * static_cast<double>(t - 1'000'000'000);
        for (std::size_t s = 0; s < 2; ++s) {
          cg::PointCloudSample c = cg::bench::fresh_frame(
              cg::bench::depth_cloud(cell, s, std::vector<Eigen::Vector3d>{{x, 0.0, 0.0}}),
              frame++);
          c.stamp_ns = t - (s == 1 ? lag_ns : 0);
          cg::monitor_take_cloud(model, data, s, c, t, t);
        }
      }
      cg::monitor_refresh(model, data, t);
      (void)cg::monitor_evaluate(model, data, {t, nullptr});
      v_H = data.status.human_speed_m_per_s;
    }
    EXPECT_NE(data.status.mode, cg::Mode::kFaultStop) << data.status.fault_reason;
    return v_H;
  };
  const double synced = v_H_after_walk(0);
  EXPECT_GE(synced, cell.safety.ssm.human_speed_floor_m_per_s);
  EXPECT_LT(synced, cell.safety.ssm.human_speed_m_per_s);
  const double late = v_H_after_walk(16'000'000);
  EXPECT_GE(late, cell.safety.ssm.human_speed_m_per_s);
}

// Issue 13 item 8 at the monitor, in the cell that measures the human speed: someone walks in
// at 1.6 m/s (B, towards the tool, which turns at them at 1.5 m/s) while another person stands
// still nearer to the robot (A, behind the sweep). One global speed, the slope of the map's
// nearest distance, read A (about 0, so the 0.8 m/s floor) for B's pairs too: S_p at B fell
// short by 0.8 m/s x (T_r + T_s). B's own speed puts B within S_p: protective stop.
TEST(Monitor, AWalkerBehindAStandingPersonIsJudgedAtTheirOwnSpeed) {
  // One camera, moved to look straight down at both people (the cell's second camera left out).
  const std::string text = cg::test::read_text(cg::test::source_path("config/cells/tracking.yaml"));
  const std::size_t second = text.find("  - name: opposite");
  ASSERT_NE(second, std::string::npos);
  const std::string second_camera = text.substr(second, text.find("scene:") - second);
  cg::MonitorModel model(cg::load_cell(
      cg::test::edited_cell("tracking.yaml", "overhead_walker",
                            {{"pose: {xyz_m: [1.2, 0.0, 2.6], rpy_deg: [180, 30, 0]}",
                              "pose: {xyz_m: [-0.9, -0.4, 3.2], rpy_deg: [180, 0, 90]}"},
                             {second_camera, ""}})));
  const cg::CellConfig& cell = model.cell;
  ASSERT_EQ(cell.safety.ssm.human_speed_source, cg::HumanSpeedSource::kMeasured);
  const cg::RobotModel& robot = cell.robot;
  const std::size_t n = robot.dof();
  const TurningTool tool(cell);
  std::vector<double> q = tool.q0;
  const std::vector<double>& qd = tool.qd;
  const auto at = [&](double surface_m) { return tool.at(surface_m); };
  const double r_tool = tool.r_tool;
  const Eigen::Vector3d A = at(-1.30 - 2 * (kPersonRadius + r_tool));
  const double gap_end = 1.35, v_walker = 1.6;
  cg::MonitorData data(model);
  const cg::PointCloudSample empty =
      cg::bench::depth_cloud(cell, 0, std::vector<Eigen::Vector3d>{});
  std::int64_t t = 1'000'000'000;
  int frame = 0;
  const auto cloud_at = [&](const std::vector<Eigen::Vector3d>& people) {
    cg::PointCloudSample c = fresh_frame(cg::bench::depth_cloud(cell, 0, people), frame++);
    c.stamp_ns = t;
    return c;
  };
  for (int k = 0; k < 700; ++k, t += kPeriod) {  // the room empty, the arm at rest: full scale
    cg::test::take_joint_state(model, data, joint_state(robot, q, t), t);
    if (k % 17 == 0) {
      cg::PointCloudSample c = fresh_frame(empty, frame++);
      c.stamp_ns = t;
      cg::test::take_cloud(model, data, c, t);
    }
    cg::monitor_refresh(model, data, t);
    (void)cg::monitor_evaluate(model, data, {t, nullptr});
  }
  ASSERT_EQ(data.status.speed_scaling, 1.0) << data.status.fault_reason;
  // Eight frames at 30 Hz (every 17 cycles of 2 ms) of A standing and B walking in, the arm
  // still at rest; the last one with B at gap_end from the tool's surface.
  const int frames = 8;
  double D_A = 0.0, D_B_alone = 0.0;
  for (int f = 0; f < frames; ++f) {
    const double gap = gap_end + v_walker * 34e-3 * (frames - 1 - f);
    for (int k = 0; k < 17; ++k, t += kPeriod) {
      cg::test::take_joint_state(model, data, joint_state(robot, q, t), t);
      if (k == 0)
        cg::test::take_cloud(model, data, cloud_at({A, at(gap)}), t);
      cg::monitor_refresh(model, data, t);
      (void)cg::monitor_evaluate(model, data, {t, nullptr});
    }
  }
  ASSERT_EQ(data.status.speed_scaling, 1.0) << "at rest nobody is within S_p";
  {
    // A is the map's nearest: each alone (the same arm), A nearer than B.
    cg::MonitorData only(model);
    cg::test::take_joint_state(model, only, joint_state(robot, q, t), t);
    cg::test::take_cloud(model, only, cloud_at({A}), t);
    cg::monitor_refresh(model, only, t);
    (void)cg::monitor_evaluate(model, only, {t, nullptr});
    D_A = only.status.min_distance_m;
    cg::MonitorData only_b(model);
    cg::test::take_joint_state(model, only_b, joint_state(robot, q, t), t);
    cg::test::take_cloud(model, only_b, cloud_at({at(gap_end)}), t);
    cg::monitor_refresh(model, only_b, t);
    (void)cg::monitor_evaluate(model, only_b, {t, nullptr});
    D_B_alone = only_b.status.min_distance_m;
  }
  ASSERT_LT(D_A + 0.1, D_B_alone) << "A is nearer than B by more than a voxel";
  ASSERT_LT(D_B_alone, gap_end + 0.05);
  // The arm turns at B (unphysically at once, as a driver that does not obey would) for 8
  // cycles, on the last frame's map.
  cg::Mode mode = cg::Mode::kNormal;
  for (int k = 0; k < 8; ++k, t += kPeriod) {
    cg::JointStateSample js = joint_state(robot, q, t);
    for (std::size_t j = 0; j < n; ++j) {
      q[j] += qd[j] * 2e-3;
      js.position[j] = q[j];
      js.velocity[j] = qd[j];
    }
    cg::test::take_joint_state(model, data, js, t);
    cg::monitor_refresh(model, data, t);
    (void)cg::monitor_evaluate(model, data, {t, nullptr});
    mode = data.status.mode;
  }
  // The closed form at the pair (tool, B), at the last pose, with B's true 1.6 m/s, and with
  // the floor the one global speed gave.
  const TurningTool::Pair pair = tool.pair_after(8, at(gap_end));
  const double D = pair.D, v_R = pair.v_R, v_Tn = pair.v_T;
  const cg::SsmParams& s = cell.safety.ssm;
  const double T_r = s.reaction_time_s;
  const auto S_p = [&](double v_H) { return tool.S_p(pair, v_H, T_r); };
  ASSERT_GT(v_R, 1.3);
  ASSERT_LT(D, S_p(v_walker)) << "B within S_p at their own speed";
  // At the floor B would be outside it, even with the reaction lag (v_H + v_R) T_r on top:
  // the one global speed did not stop.
  const double floor = s.human_speed_floor_m_per_s;
  ASSERT_GT(D - 0.05, S_p(floor) + (floor + v_Tn) * T_r);
  EXPECT_EQ(mode, cg::Mode::kProtectiveStop)
      << "D " << D << ", S_p " << S_p(v_walker) << ", v_H used " << data.status.human_speed_m_per_s;
  // And by B's own measured speed, not by the ISO 13855 constants (which would stop too): every
  // voxel of B's (within its cylinder) has a known speed towards the tool of 1.6 m/s (less the
  // fit's spread) or more.
  const Eigen::Vector3d B_B = cell.X_WB.inverse() * at(gap_end);
  std::size_t in_B = 0;
  for (const cg::Voxel& vx : data.map.voxels()) {
    const Eigen::Vector3d c_W = cell.X_WB * vx.c_B;
    const Eigen::Vector3d B_W = cell.X_WB * B_B;
    if (std::hypot(c_W.x() - B_W.x(), c_W.y() - B_W.y()) > kPersonRadius + 0.05)
      continue;
    ++in_B;
    const cg::HumanSpeedEstimate h =
        data.tracker.person_at(vx.c_B, static_cast<std::uint16_t>(robot.links.size()));
    ASSERT_TRUE(h.known) << "a voxel of B's with no known speed";
    EXPECT_GE(h.upper_m_per_s, 1.2);
  }
  EXPECT_GT(in_B, 50u);
}

namespace {

/// Counts of a run of pruned-against-unpruned cases.
struct PruningCases {
  std::size_t pruned_pairs = 0, all_pairs = 0;
  int slowed = 0;  ///< cases where the law's alpha lies in (0, 1)
  int held = 0;    ///< cases where it is 0 without a protective stop (inside a reaction lag)
};

/// `count` random arm poses (the upper arm above the table) turning joints 1 to 3 at up to
/// `speed_share` of their limits, with two people `r_min` to `r_min + r_span` from the base:
/// the pruned law and the one judging every pair in full (PairSearch::kEveryPairUnpruned, the
/// reference) must publish the same scale, mode and alpha.
PruningCases compare_pruning(cg::MonitorModel& model, std::uint32_t seed, int count,
                             double speed_share, double r_min, double r_span) {
  const cg::RobotModel& robot = model.cell.robot;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  PruningCases out;
  for (int c = 0; c < count; ++c) {
    std::vector<double> q(robot.dof()), qd(robot.dof(), 0.0);
    for (std::size_t j = 0; j < robot.dof(); ++j)
      q[j] = (2.0 * unit(rng) - 1.0) * std::min(2.5, robot.joints[j].position_max);
    q[1] = -0.3 - unit(rng);  // the upper arm above the table
    for (std::size_t j = 0; j < 3; ++j)
      qd[j] = (2.0 * unit(rng) - 1.0) * speed_share * robot.joints[j].velocity_max;
    std::vector<Eigen::Vector3d> people;
    for (int p = 0; p < 2; ++p) {
      const double r = r_min + r_span * unit(rng), phi = 2.0 * M_PI * unit(rng);
      people.emplace_back(r * std::cos(phi), r * std::sin(phi), 0.0);
    }
    model.pair_search = cg::PairSearch::kEveryPair;
    const MotionOutcome pruned = published_after_motion(model, q, qd, people);
    model.pair_search = cg::PairSearch::kEveryPairUnpruned;
    const MotionOutcome all = published_after_motion(model, q, qd, people);
    EXPECT_EQ(pruned.published, all.published) << "case " << c;
    EXPECT_EQ(pruned.mode, all.mode) << "case " << c;
    EXPECT_EQ(pruned.law, all.law) << "case " << c;
    out.pruned_pairs += pruned.pairs_judged;
    out.all_pairs += all.pairs_judged;
    out.slowed += all.law > 0.0 && all.law < 1.0 ? 1 : 0;
    out.held += all.law == 0.0 && all.mode != cg::Mode::kProtectiveStop ? 1 : 0;
  }
  return out;
}

}  // namespace

// The pruning of the pairs loses nothing: on 16 random arm poses and velocities with two
// people at random places, the law judging every pair in full (PairSearch::kEveryPairUnpruned,
// the reference) and the pruned law publish the same scale, the pruned one judging far fewer
// pairs.
TEST(Monitor, PruningThePairsLosesNothing) {
  cg::MonitorModel model(cg::load_cell(cg::test::source_path("config/cells/single_camera.yaml")));
  const PruningCases r = compare_pruning(model, 20261215, 16, 0.4, 0.8, 1.0);
  // The cases exercise the law, not only full speed or a stop (the arm at full speed at once
  // near someone is often stopped by the check at the measured speed: the law's alpha counts).
  EXPECT_GE(r.slowed, 3);
  EXPECT_LT(r.pruned_pairs * 10, r.all_pairs) << r.pruned_pairs << " of " << r.all_pairs;
}

// The same near the robot (review of the reaction lag): people 0.5 to 1.3 m from the base and
// the arm slower, so that pairs lie where alpha is 0 within a new scale's reaction lag without
// a stop, and near the ISO 13855 switch from 2.0 to 1.6 m/s.
TEST(Monitor, PruningThePairsLosesNothingNearTheRobot) {
  cg::MonitorModel model(cg::load_cell(cg::test::source_path("config/cells/single_camera.yaml")));
  const PruningCases r = compare_pruning(model, 20261217, 32, 0.1, 0.5, 0.8);
  EXPECT_GE(r.slowed, 3);
  EXPECT_GE(r.held, 2);  // alpha 0 inside a reaction lag, no stop
}

// Issue 13 item 2: the stopping time of the whole robot, not of the tool. The UR5e folded
// (q = (0, -0.5, 2.9, 0, pi/2, 0)) turns joint 1 at pi rad/s: its tool moves at about 0.5 m/s,
// so the cell's model (2.5 m/s^2 at the tool) gives a braking time of 0.2 s; but stopping joint
// 1 from pi rad/s at its 10 rad/s^2 takes 0.31 s (a path-consistent stop lasts as long as its
// slowest joint needs). A person 0.55 m behind the fastest capsule end point (the arm turns away
// from them, v_R <= 0 at every pair nearby): S_p(alpha) = v_H (T_r + T_s(alpha)) + alpha v_R
// T_r + S_s + Z at every capsule end point, with T_s = delay + alpha max(v_R / a, braking) and
// S_s = alpha v_R (delay + (T_s - delay) / 2), T_r 0.05 s and D 0.05 m longer than the
// cylinder's (both in the monitor's favour). With the tool's braking time the bound is far
// higher (asserted: the case tells the two apart; checked by hand, the law without the joint
// floor published 0.61 here, above the bound 0.50; with it 0.35).
TEST(Monitor, TheStopTakesAsLongAsTheSlowestJointNeeds) {
  const cg::MonitorModel model(
      cg::load_cell(cg::test::source_path("config/cells/single_camera.yaml")));
  const cg::CellConfig& cell = model.cell;
  const cg::RobotModel& robot = cell.robot;
  const std::size_t n = robot.dof();
  const std::vector<double> q0{0.0, -0.5, 2.9, 0.0, M_PI / 2, 0.0};
  std::vector<double> qd(n, 0.0);
  qd[0] = M_PI;
  // The fastest capsule end point, its velocity, the tool's speed.
  cg::RobotData rd;
  cg::DynamicsData dyn;
  cg::forward_kinematics(robot, rd, q0);
  Eigen::Vector3d p_F = Eigen::Vector3d::Zero(), v_F = Eigen::Vector3d::Zero();
  double r_F = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    for (const cg::Capsule& c : robot.links[i].capsules) {
      for (const Eigen::Vector3d& p_L : {c.p_LA, c.p_LB}) {
        const Eigen::Vector3d p_B = rd.X_BL[i + 1] * p_L;
        cg::point_jacobian(robot, rd, i + 1, p_B, dyn.J);
        const Eigen::Vector3d v = dyn.J.block<3, 1>(0, 0) * qd[0];
        if (v.norm() > v_F.norm()) {
          v_F = v;
          p_F = p_B;
          r_F = c.radius_m;
        }
      }
    }
  }
  cg::point_jacobian(robot, rd, n, rd.X_BT.translation(), dyn.J);
  const double v_T = (dyn.J.block<3, 1>(0, 0) * qd[0]).norm();
  ASSERT_GT(v_F.norm(), 2.0 * v_T);  // a point far faster than the tool
  const cg::SsmParams& s = cell.safety.ssm;
  const double a = s.stopping.deceleration_m_per_s2, d = s.stopping.delay_s, T_r = 0.05;
  const double joint_braking = qd[0] / robot.joints[0].acceleration_max;
  ASSERT_GT(joint_braking, 1.5 * v_T / a);
  // The person behind that point, 0.55 m from its capsule's surface.
  Eigen::Vector3d w = cell.X_WB.linear() * v_F;
  w.z() = 0.0;
  w.normalize();
  Eigen::Vector3d B = cell.X_WB * p_F - w * (0.55 + kPersonRadius + r_F);
  B.z() = 0.0;
  const MotionOutcome out = published_after_motion(model, q0, qd, {B});
  ASSERT_NE(out.mode, cg::Mode::kFaultStop);
  // The closed form at points along every capsule and B, at the pose of the first cycle that saw
  // B (joint 1 turned 6 mrad, the robot still at full scale), the law's v_T >= v_R rule
  // included.
  std::vector<double> q = q0;
  q[0] += qd[0] * 2e-3;
  cg::forward_kinematics(robot, rd, q);
  // ISO 13855's close speed: S_p at the binding alpha is D, under 0.5 m here (asserted below).
  const double v_H = s.human_speed_close_m_per_s;
  double D_nearest = 1e9;
  const double Z = s.human_uncertainty_m + s.robot_uncertainty_m + s.intrusion_distance_m;
  double alpha_joint = 1.0, alpha_tool = 1.0;
  for (std::size_t i = 0; i < n; ++i) {
    for (const cg::Capsule& c : robot.links[i].capsules) {
      for (int k = 0; k <= 40; ++k) {  // points along the axis, 1/40 of it apart
        const Eigen::Vector3d p_B = rd.X_BL[i + 1] * (c.p_LA + (k / 40.0) * (c.p_LB - c.p_LA));
        cg::point_jacobian(robot, rd, i + 1, p_B, dyn.J);
        Eigen::Vector3d to_B = B - cell.X_WB * p_B;
        to_B.z() = 0.0;
        const double D = to_B.norm() - kPersonRadius - c.radius_m + 0.05;
        D_nearest = std::min(D_nearest, D);
        const double v_R = std::max(
            0.0, (cell.X_WB.linear() * dyn.J.block<3, 1>(0, 0) * qd[0]).dot(to_B.normalized()));
        // S_p(alpha) = c2 alpha^2 + c1 alpha + c0 + D; the largest alpha in [0, 1] with S_p <= D.
        const auto alpha_for = [&](double braking_at_full) {
          const double b = std::max(v_R / a, braking_at_full);
          const double c2 = v_R * b / 2;
          const double c1 = v_H * b + v_R * T_r + v_R * d;
          const double c0 = v_H * (T_r + d) + Z - D;
          if (c0 > 0.0)
            return 0.0;
          const double root =
              c2 > 1e-12 ? (-c1 + std::sqrt(c1 * c1 - 4 * c2 * c0)) / (2 * c2) : -c0 / c1;
          return std::min(1.0, root);
        };
        alpha_joint = std::min(alpha_joint, alpha_for(joint_braking));
        alpha_tool = std::min(alpha_tool, alpha_for(v_T / a));
      }
    }
  }
  ASSERT_LT(D_nearest - 0.05, s.close_distance_m);  // the true distance, without the allowance
  ASSERT_LT(alpha_joint, 0.9);
  ASSERT_GT(alpha_joint, 0.2);
  ASSERT_GT(alpha_tool, alpha_joint + 0.15);
  EXPECT_LE(out.law_first, alpha_joint);
  EXPECT_GT(out.law_first, 0.0);
  // The arm at full speed at once: it could not stop in time even if it braked now (its
  // measured speed with the slowest joint's braking), so the monitor stops it (issue 13 item 4).
  EXPECT_EQ(out.first, 0.0);
}

namespace {

/// The bundled hand-guiding cell (Panda) at the guiding scenarios' start pose, and what its
/// wrench sensor reads for the tool at rest plus a push (in B).
struct GuidingCell {
  GuidingCell()
      : model(cg::load_cell(cg::test::one_camera_cell("hand_guiding.yaml", "hand_guiding_one"))),
        robot(model.cell.robot) {
    cg::forward_kinematics(robot, rd, q0);
    X_BS = cg::sensor_pose_B(model.guiding, robot, rd);
    weight_S = cg::tool_gravity_S(model.cell.hand_guiding.params.wrench, X_BS.linear(), robot.g_B);
  }
  [[nodiscard]] cg::WrenchSample wrench(const Eigen::Vector3d& push_B) const {
    cg::WrenchSample w;
    w.frame_id = model.cell.hand_guiding.wrench_frame;
    const Eigen::Vector3d f = weight_S.force + X_BS.linear().transpose() * push_B;
    for (int i = 0; i < 3; ++i) {
      w.force_n[i] = f[i];
      w.torque_n_m[i] = weight_S.torque[i];
    }
    return w;
  }
  const cg::MonitorModel model;
  const cg::RobotModel& robot;
  const std::vector<double> q0{0.0, 0.1, 0.0, -2.0, 0.0, 2.1, 0.785};
  cg::RobotData rd;
  Eigen::Isometry3d X_BS = Eigen::Isometry3d::Identity();
  cg::Wrench weight_S;
};

}  // namespace

// Issue 13 item 14: the operator zone (points within operator_zone_radius_m of the tool, left
// out of the map while guiding) exists only while guiding is active or armed with the robot at
// rest, not whenever the enable is held. A person 0.15 m beside the Panda's tool (a 0.2 m
// cylinder 0.35 m from it): with the enable pressed while the arm moves (joint 1 at 0.3 rad/s,
// a program running), the monitor must see them as without the enable; on the code before the
// zone hid them. At rest with the enable pressed it leaves them out, as designed.
TEST(MonitorGuiding, TheOperatorZoneNeedsGuidingOrTheRobotAtRest) {
  const GuidingCell cell;
  const cg::MonitorModel& model = cell.model;
  const cg::RobotModel& robot = cell.robot;
  const std::vector<double>& q0 = cell.q0;
  const cg::RobotData& rd = cell.rd;
  const Eigen::Vector3d tool_W = model.cell.X_WB * rd.X_BT.translation();
  // Beside the tool (+y), in the overhead camera's view.
  const Eigen::Vector3d person = Eigen::Vector3d(tool_W.x(), tool_W.y() + 0.35, 0.0);
  ASSERT_GT(tool_W.z(), 0.3);
  ASSERT_LT(tool_W.z(), 1.75);  // the cylinder reaches the tool's height
  const cg::PointCloudSample seen = cg::bench::depth_cloud(model.cell, 0, person);
  const cg::WrenchSample at_rest = cell.wrench(Eigen::Vector3d::Zero());
  // The map after one cloud taken with the arm at rest or moving, the enable pressed or not:
  // its voxel count (the zone removes the person's points within 0.6 m of the tool) and D.
  struct Seen {
    std::size_t voxels = 0;
    double D = 0.0;
  };
  const auto seen_with = [&](bool moving, bool enable) {
    cg::MonitorData data(model);
    std::vector<double> q = q0;
    std::int64_t t = 1'000'000'000;
    const double qd1 = moving ? 0.3 : 0.0;
    for (int k = 0; k < 5; ++k, t += kPeriod) {
      q[0] += qd1 * 2e-3;
      cg::test::take_joint_state(model, data, cg::test::joint_state(robot, q, qd1, t), t);
      if (enable)
        cg::monitor_take_enable(data, true, t);
      cg::monitor_take_wrench(model, data, at_rest, t);
      cg::monitor_refresh(model, data, t);
      if (k == 3)
        cg::test::take_cloud(model, data, fresh_frame(seen, k), t);
      (void)cg::monitor_evaluate(model, data, {t, nullptr});
    }
    return Seen{data.map.voxels().size(), data.status.min_distance_m};
  };
  const Seen plain = seen_with(true, false);
  ASSERT_GT(plain.voxels, 100u);
  ASSERT_TRUE(std::isfinite(plain.D));
  const Seen moving_enabled = seen_with(true, true);
  EXPECT_EQ(moving_enabled.voxels, plain.voxels);  // the zone hid part of them before
  EXPECT_EQ(moving_enabled.D, plain.D);
  const Seen rest = seen_with(false, false), rest_enabled = seen_with(false, true);
  EXPECT_EQ(rest.voxels, plain.voxels);
  EXPECT_LT(rest_enabled.voxels + 20, rest.voxels);  // at rest, armed: the zone
}

// Issue 13 item 14, the monitor's side: with the enable held at rest and the wrench reading the
// tool's weight plus a 30 N push (beyond the cell's 10 N tare_max_force_n), guiding is refused
// with its reason once the start-up stop is over; with the tool's weight alone it starts.
TEST(MonitorGuiding, GuidingIsRefusedWhenTheTareIsNotTheToolAtRest) {
  const GuidingCell cell;
  const cg::MonitorModel& model = cell.model;
  const cg::RobotModel& robot = cell.robot;
  const std::vector<double>& q0 = cell.q0;
  const cg::PointCloudSample empty =
      cg::bench::depth_cloud(model.cell, 0, std::vector<Eigen::Vector3d>{});
  const auto run = [&](double push_n) {
    const cg::WrenchSample w = cell.wrench(Eigen::Vector3d(0.0, push_n, 0.0));
    cg::MonitorData data(model);
    std::int64_t t = 1'000'000'000;
    int frame = 0;
    bool refused = false;
    for (int k = 0; k < 500; ++k, t += kPeriod) {  // 1 s: past the 0.5 s resume hold
      cg::test::take_joint_state(model, data, cg::test::joint_state(robot, q0, 0.0, t), t);
      cg::monitor_take_enable(data, true, t);
      cg::monitor_take_wrench(model, data, w, t);
      cg::monitor_refresh(model, data, t);
      if (k % 17 == 0)
        cg::test::take_cloud(model, data, fresh_frame(empty, frame++), t);
      (void)cg::monitor_evaluate(model, data, {t, nullptr});
      refused = refused || data.status.fault_reason.find(
                               "hand guiding refused: the wrench at the "
                               "enable is not the tool at rest") != std::string::npos;
    }
    return std::make_pair(refused, data.status);
  };
  const auto [pushed_refused, pushed] = run(30.0);
  EXPECT_TRUE(pushed_refused);
  EXPECT_NE(pushed.mode, cg::Mode::kHandGuiding);
  // Afterwards the status asks for a release.
  EXPECT_NE(pushed.fault_reason.find("release the enabling device"), std::string::npos)
      << pushed.fault_reason;
  const auto [still_refused, still] = run(0.0);
  EXPECT_FALSE(still_refused);
  EXPECT_EQ(still.mode, cg::Mode::kHandGuiding) << still.fault_reason;
}

// Issue 13 item 13: no silent loss. In the occlusion mode every human point adds up to
// occlusion_depth / (voxel / 2) = 0.4 / 0.02 = 20 shadow samples, and the map's key buffer
// holds at most 8 Mi (8388608) entries. 430000 human points, each with at least 19 samples
// behind it inside the volume, need at least 430000 x 20 = 8.6 M entries: beyond the buffer.
// The points are dropped, and the cloud must be invalid human data with its reason, so the
// next evaluation stops; the same cloud without the occlusion mode fits (430000 entries).
// A regression test: the fault existed before it (no test drove the buffer full); with the
// check disabled by hand it fails.
TEST(Monitor, AFullMapBufferIsAFaultNotASilentLoss) {
  constexpr std::uint32_t kPoints = 430000;
  for (const bool occlusion : {true, false}) {
    const cg::MonitorModel model(cg::load_cell(cg::test::edited_cell(
        "single_camera.yaml", occlusion ? "full_buffer" : "full_buffer_free",
        {{"max_points: 400000 ", "max_points: 430000 "},
         {kBackground, "background: none"},  // an unorganized cloud
         {"occluded_space: free",
          occlusion ? "occluded_space: occupied_behind_people\n  occlusion_depth_m: 0.4"
                    : "occluded_space: free"}})));
    ASSERT_EQ(model.cell.perception.max_points, kPoints);
    ASSERT_EQ(model.cell.perception.occluded_behind_people_occupied, occlusion);
    // Human points (label 5) on a 0.6 m square 1.0 m in front of the sensor: in the cell some
    // 1.7 m above the floor, 1.1 m or more from the robot's base, their shadows above 1.3 m.
    cg::PointCloudSample cloud = cg::bench::xyzl_cloud(model.cell.sensors.at(0).name, kPoints, 1);
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> side(-0.3f, 0.3f);
    for (std::uint32_t i = 0; i < kPoints; ++i)
      cg::bench::set_point(cloud, i, Eigen::Vector3f(side(rng), side(rng), 1.0f), 5);
    cg::MonitorData data(model);
    const std::int64_t t = 1'000'000'000;
    cloud.stamp_ns = t;
    cg::test::take_joint_state(model, data, joint_state(model.cell.robot, kUr5eQ, t), t);
    cg::test::take_cloud(model, data, cloud, t);
    if (occlusion) {
      EXPECT_FALSE(data.health.human_points[0].valid);
      EXPECT_NE(
          std::string(data.health.human_points[0].error).find("more points than the map holds"),
          std::string::npos)
          << data.health.human_points[0].error;
      cg::monitor_refresh(model, data, t);
      const cg::MonitorOutput out = cg::monitor_evaluate(model, data, {t, nullptr});
      EXPECT_EQ(out.speed_scaling, 0.0);
      EXPECT_NE(data.status.fault_reason.find("more points than the map holds"), std::string::npos)
          << data.status.fault_reason;
    } else {
      EXPECT_TRUE(data.health.human_points[0].valid) << data.health.human_points[0].error;
    }
  }
}

/// A 0.2 m square patch of 121 points labelled `label`, 5 mm above `c_B` (in B), in the cell's
/// first sensor's frame.
cg::PointCloudSample label_patch(const cg::MonitorModel& model, const Eigen::Vector3d& c_B,
                                 std::uint8_t label) {
  cg::PointCloudSample cloud = cg::bench::xyzl_cloud(model.cell.sensors.at(0).name, 121, 1);
  const Eigen::Isometry3d X_SB = model.cell.sensors.at(0).X_WS.inverse() * model.cell.X_WB;
  std::size_t i = 0;
  for (int u = -5; u <= 5; ++u) {
    for (int v = -5; v <= 5; ++v, ++i) {
      const Eigen::Vector3f p_S =
          (X_SB * (c_B + Eigen::Vector3d(0.02 * u, 0.02 * v, 0.005))).cast<float>();
      cg::bench::set_point(cloud, i, p_S, label);
    }
  }
  return cloud;
}

// Issue 13 item 7 and its review: a touch ends the permitted impact. In the collaborative cell
// (SSM with PFL) a chest (label 5) comes to rest on the resting arm's highest capsule, 0.3 m and
// more above the table: D = 0. The chest's transient contact is permitted at its contact speed
// (ISO/TS 15066 A.3), which at rest allowed the full scale for ever before, so the robot could
// drive on into the body at that speed. The speed is the impact's: at the first evaluation at
// D = 0 the scale is 0 (a protective stop, with its reason), held while the chest stays, and
// the robot resumes only once it has left (by more than a voxel) for the hold time.
TEST(Monitor, ATouchStopsTheRobot) {
  const cg::MonitorModel model(cg::load_cell(cg::test::one_camera_cell(
      "collaborative.yaml", "touch", {{kBackground, "background: none"}})));  // unorganized
  cg::MonitorData data(model);
  std::int64_t t = 1'000'000'000;
  cg::test::take_joint_state(model, data, joint_state(model.cell.robot, kUr5eQ, t), t);
  // The highest capsule (in B) and a 0.2 m patch of chest points 5 mm above its middle.
  const cg::CapsuleB* top = &data.capsules.front();
  for (const cg::CapsuleB& c : data.capsules) {
    if (c.a.z() + c.b.z() > top->a.z() + top->b.z())
      top = &c;
  }
  const Eigen::Vector3d mid_B = 0.5 * (top->a + top->b) + Eigen::Vector3d(0, 0, top->radius_m);
  ASSERT_GT((model.cell.X_WB * mid_B).z(), 0.8 + 0.3);  // well clear of the table top
  const cg::PointCloudSample away = label_patch(model, mid_B + Eigen::Vector3d(1.5, 0, 0.3), 5);
  const cg::PointCloudSample touching = label_patch(model, mid_B, 5);
  const cg::PointCloudSample hovering = label_patch(model, mid_B + Eigen::Vector3d(0, 0, 0.045), 5);
  // A frame in which the map is empty: unlabelled floor points, all removed by the scene filter
  // (an all-NaN frame would be a blind camera, a fault).
  const double floor_B = model.cell.floor_z_m - model.cell.X_WB.translation().z();
  const cg::PointCloudSample empty = label_patch(model, Eigen::Vector3d(1.0, 0.0, floor_B), 0);
  // 0 to 0.7 s away (the start-up hold passes, the scale rises); 0.7 to 1.0 s touching; 1.0 to
  // 1.2 s hovering within a voxel; 1.2 to 1.8 s an empty map, longer than the resume hold (the
  // hand hidden by the link: not a hand gone); from 1.8 s away.
  constexpr int kLeave = 900;
  const auto frame = [&](int k) -> const cg::PointCloudSample& {
    if (k < 350 || k >= kLeave)
      return away;
    if (k < 500)
      return touching;
    return k >= 600 ? empty : hovering;
  };
  std::int64_t first_contact = -1, first_stop = -1, resumed = -1, left = -1;
  double scale_before = 0.0, scale_while = 0.0, d_hover_min = 1.0, d_hover_max = 0.0;
  for (int k = 0; k < 1900; ++k, t += kPeriod) {
    cg::test::take_joint_state(model, data, joint_state(model.cell.robot, kUr5eQ, t), t);
    if (k % 17 == 0 || k == 350 || k == 500 || k == 600 || k == kLeave)
      cg::test::take_cloud(model, data, fresh_frame(frame(k), k), t);
    cg::monitor_refresh(model, data, t);
    const cg::MonitorOutput out = cg::monitor_evaluate(model, data, {t, nullptr});
    if (k < 350)
      scale_before = out.speed_scaling;
    if (first_contact < 0 && data.status.min_distance_m == 0.0)
      first_contact = t;
    if (first_contact >= 0 && first_stop < 0 && out.speed_scaling == 0.0)
      first_stop = t;
    if (first_stop >= 0 && k < kLeave)
      scale_while = std::max(scale_while, out.speed_scaling);
    if (k >= 520 && k < 600) {
      d_hover_min = std::min(d_hover_min, data.status.min_distance_m);
      d_hover_max = std::max(d_hover_max, data.status.min_distance_m);
    }
    if (k == kLeave)
      left = t;
    if (left >= 0 && resumed < 0 && out.speed_scaling > 0.0)
      resumed = t;
    if (first_stop >= 0 && k == 599) {
      EXPECT_NE(data.status.fault_reason.find("touches a person"), std::string::npos)
          << data.status.fault_reason;
    }
  }
  EXPECT_GT(scale_before, 0.0);  // risen after the start-up hold (2 /s from 0.5 s: 0.4)
  ASSERT_GE(first_contact, 0) << "the chest must touch the arm";
  EXPECT_EQ(first_stop, first_contact);  // at once, not after a transient duration
  // Hovering within a voxel, not touching: the stop must hold there, and through the empty
  // frame.
  EXPECT_GT(d_hover_min, 0.0);
  EXPECT_LE(d_hover_max, model.cell.perception.voxel_size_m);
  EXPECT_EQ(scale_while, 0.0);
  ASSERT_GE(resumed, 0);
  EXPECT_GE(static_cast<double>(resumed - left) * 1e-9, model.cell.safety.resume.hold_s);
}

// Issue 13 item 7: a hand against the table cannot recoil. A hand (label 10, transient contact
// permitted at its contact speed) lying on the table top, 5 mm above it, with the resting
// arm's lowest capsule within reach: with the hand free in the air the law allows contact at
// its speed (alpha well above 0); within safety.clamping.distance_m (0.1 m) of the
// table it may be clamped, so it permits no contact: the pair is held to S_p, and a hand
// closer than S_p at standstill is a protective stop at once.
TEST(Monitor, AHandOnTheTablePermitsNoContact) {
  // Measuring the hand's speed (still: the floor): under the ISO constants no contact speed
  // is left for the hand anywhere (issue 13 item 8).
  const cg::MonitorModel model(measuring_collaborative_cell());
  const std::int64_t t = 1'000'000'000;
  const double table_top_B = 0.8 - model.cell.X_WB.translation().z();
  // The hand on the table 0.25 m beside the base (the shoulder's capsule is 0.075 m wide), and
  // the same hand lifted 0.3 m above the table top (beyond the clamping distance).
  const Eigen::Vector3d on_table_B(0.0, 0.25, table_top_B), lifted_B(0.0, 0.25, table_top_B + 0.3);
  for (const bool lifted : {false, true}) {
    cg::MonitorData d(model);
    std::int64_t tk = t;
    const cg::PointCloudSample hand = label_patch(model, lifted ? lifted_B : on_table_B, 10);
    double alpha = -1.0;
    for (int k = 0; k < 60; ++k, tk += kPeriod) {
      cg::test::take_joint_state(model, d, joint_state(model.cell.robot, kUr5eQ, tk), tk);
      if (k % 5 == 0) {  // 12 frames, each stamped when taken: the tracker's window is full
        cg::PointCloudSample frame = fresh_frame(hand, k / 5);
        frame.stamp_ns = tk;
        cg::test::take_cloud(model, d, frame, tk);
      }
      cg::monitor_refresh(model, d, tk);
      (void)cg::monitor_evaluate(model, d, {tk, nullptr});
      alpha = d.law_alpha;
    }
    ASSERT_TRUE(std::isfinite(d.status.min_distance_m)) << d.status.fault_reason;
    const double D = d.status.min_distance_m;
    const double sp0 = cg::protective_separation(model.cell.safety.ssm, 0.0, cg::SsmInputs{}).S_p();
    ASSERT_LT(D, sp0) << "the hand must be within S_p at standstill";
    if (lifted) {
      EXPECT_EQ(d.status.body_region_id, 10);
      // Contact permitted at the hand's speed (1.32 m/s and more) less its measured speed's
      // upper bound (the hand is still: at least the 0.8 m/s floor) over the arm's joint-limit
      // bound (its speed is not yet known at a scale of 0): well above 0.
      EXPECT_GT(alpha, 0.2) << d.status.fault_reason;
    } else {
      EXPECT_EQ(d.status.body_region_id, 0);  // clamped: no contact, the most restrictive
      EXPECT_EQ(alpha, 0.0);
      EXPECT_EQ(d.status.mode, cg::Mode::kProtectiveStop);
    }
  }
}

// Issue 15: with perception.occluded_space: possibly_occupied, space no camera sees enters the
// map as possibly occupied voxels (region 0, no measured speed), in both distance channels (a
// voxel in one but not the other would make them disagree: a fault). The distance the status
// reports is the closest of those voxels by the simulator's own capsule-to-box distance.
// The restart interlock (perception.unseen.reset_confirms_clear): at start-up everything
// unseen is possibly occupied, so the single camera's cell holds the UR5e by its own shadow. A
// reset while it is held is the operator's word that nobody is in unseen space: the set starts
// again from the open faces, and after t seconds it can reach no nearer the robot than the
// faces less v_H t (2.0 m/s, ISO 13855) and two voxels (the map's budget cell and rounding to
// whole voxels), computed here from the faces' planes and the capsules. Without the option, or
// while the robot moves, a reset confirms nothing.
TEST(Monitor, AResetWhileHeldConfirmsUnseenSpaceEmptyOnlyWhenTheCellSaysSo) {
  const auto make = [](bool confirms) {
    const std::string unseen = std::string(
                                   "  occluded_space: possibly_occupied\n"
                                   "  unseen: {open_faces: [x_min, x_max, y_min, y_max, z_max], "
                                   "min_person_volume_m3: 0.03, depth_margin_m: 0.03") +
                               (confirms ? ", reset_confirms_clear: true}\n" : "}\n");
    return cg::load_cell(cg::test::edited_cell("single_camera.yaml",
                                               confirms ? "unseen_confirm" : "unseen_no_confirm",
                                               {{"  occluded_space: free\n", unseen}}));
  };
  for (const bool confirms : {true, false}) {
    const cg::MonitorModel model(make(confirms));
    ASSERT_EQ(model.cell.perception.unseen_reset_confirms_clear, confirms);
    cg::MonitorData data(model);
    std::int64_t t = 1'000'000'000;
    int k = 0;
    const cg::PointCloudSample cloud =
        cg::bench::depth_cloud(model.cell, 0, Eigen::Vector3d(40.0, 0.0, 0.0));  // nobody
    const auto run = [&](double seconds) {
      const std::int64_t end = t + static_cast<std::int64_t>(seconds * 1e9);
      for (; t < end; ++k, t += kPeriod) {
        cg::test::take_joint_state(model, data, joint_state(model.cell.robot, kUr5eQ, t), t);
        if (k % 17 == 0)
          cg::test::take_cloud(model, data, fresh_frame(cloud, k / 17), t);
        cg::monitor_refresh(model, data, t);
        (void)cg::monitor_evaluate(model, data, {t, nullptr});
      }
    };
    // A reset before any frame is no all-clear (no evidence; the inputs are not valid yet).
    cg::monitor_take_reset(data, true);
    (void)cg::monitor_evaluate(model, data, {t, nullptr});
    EXPECT_EQ(data.unseen_confirmations, 0u);
    run(0.05);
    ASSERT_EQ(data.status.speed_scaling, 0.0);
    EXPECT_LT(data.status.min_distance_m, 0.1) << "not held by its shadow: a weak premise";
    cg::monitor_take_reset(data, true);
    const std::int64_t t_reset = t;
    (void)cg::monitor_evaluate(model, data, {t, nullptr});
    EXPECT_EQ(data.status.fault_reason.find("reset taken as the all-clear") != std::string::npos,
              confirms)
        << data.status.fault_reason;
    run(0.1);
    if (!confirms) {
      EXPECT_EQ(data.unseen_confirmations, 0u);
      EXPECT_LT(data.status.min_distance_m, 0.1);
      continue;
    }
    EXPECT_EQ(data.unseen_confirmations, 1u);
    // The open faces in B (the base 0.8 m up), and each capsule's distance to their planes.
    const Eigen::Vector3d lo = model.cell.X_WB.inverse() * model.cell.perception.monitored_min_W;
    const Eigen::Vector3d hi = model.cell.X_WB.inverse() * model.cell.perception.monitored_max_W;
    double to_faces = std::numeric_limits<double>::infinity();
    for (const cg::CapsuleB& c : data.capsules) {
      for (int a = 0; a < 2; ++a) {  // x, y: both faces open
        to_faces = std::min({to_faces, std::min(c.a[a], c.b[a]) - lo[a] - c.radius_m,
                             hi[a] - std::max(c.a[a], c.b[a]) - c.radius_m});
      }
      to_faces = std::min(to_faces, hi.z() - std::max(c.a.z(), c.b.z()) - c.radius_m);
    }
    const double e = model.cell.perception.voxel_size_m;
    // The set stands for its time before the reset (t_R: the last frame), so its growth
    // counts from there: one frame period (17 cycles) more than since the reset.
    const double grown = 2.0 * (1e-9 * static_cast<double>(t - t_reset) + 17 * 0.002);
    EXPECT_GE(data.status.min_distance_m, to_faces - grown - 2.0 * e);
    EXPECT_GT(data.status.min_distance_m, 0.5);  // the faces 0.8 m from the arm and more
    // While the robot may move (the last scale published above 0), a reset confirms nothing.
    // (This cell's one camera leaves most of the volume unseen: the set grows back from the
    // faces at v_H and holds the robot again before its hold and ramp would let it move.)
    data.status.speed_scaling = 0.5;
    cg::monitor_take_reset(data, true);
    (void)cg::monitor_evaluate(model, data, {t, nullptr});
    EXPECT_EQ(data.unseen_confirmations, 1u);
    EXPECT_NE(data.status.fault_reason.find("the robot is not stopped"), std::string::npos);
  }
  // Somebody in view: the cell is not seen empty, and the set would drop them (review).
  const cg::MonitorModel model(make(true));
  cg::MonitorData data(model);
  (void)run_at_rest(model, data, kUr5eQ, 0.85, 0.2);
  ASSERT_FALSE(data.map.observed_voxels().empty());
  ASSERT_EQ(data.status.speed_scaling, 0.0);
  cg::monitor_take_reset(data, true);
  (void)cg::monitor_evaluate(model, data, {1'200'000'000, nullptr});
  EXPECT_EQ(data.unseen_confirmations, 0u);
  EXPECT_NE(data.status.fault_reason.find("somebody is in view"), std::string::npos)
      << data.status.fault_reason;
}

// After a reset taken as the all-clear of unseen space the robot resumes as after any
// protective stop: only once the separation has been restored for resume.hold_s, counted from
// the frames after the reset, and then within a frame. A cell whose faces are all closed
// (nobody enters, nobody in view) keeps the set empty after the all-clear, so the hold is the
// only wait.
TEST(Monitor, AfterTheAllClearTheRobotWaitsTheHoldAndThenResumes) {
  const std::string unseen =
      "  occluded_space: possibly_occupied\n"
      "  unseen: {open_faces: [], min_person_volume_m3: 0.03, depth_margin_m: 0.03, "
      "reset_confirms_clear: true}\n";
  const cg::MonitorModel model(cg::load_cell(cg::test::edited_cell(
      "single_camera.yaml", "unseen_closed", {{"  occluded_space: free\n", unseen}})));
  ASSERT_TRUE(model.cell.perception.unseen_reset_confirms_clear);
  cg::MonitorData data(model);
  std::int64_t t = 1'000'000'000;
  int k = 0;
  const cg::PointCloudSample cloud =
      cg::bench::depth_cloud(model.cell, 0, Eigen::Vector3d(40.0, 0.0, 0.0));  // nobody
  const double frame_s = 17 * 1e-9 * static_cast<double>(kPeriod);
  double first_moving_s = -1.0;
  std::int64_t t_reset = -1;
  const auto run = [&](double seconds) {
    const std::int64_t end = t + static_cast<std::int64_t>(seconds * 1e9);
    for (; t < end; ++k, t += kPeriod) {
      cg::test::take_joint_state(model, data, joint_state(model.cell.robot, kUr5eQ, t), t);
      if (k % 17 == 0)
        cg::test::take_cloud(model, data, fresh_frame(cloud, k / 17), t);
      cg::monitor_refresh(model, data, t);
      (void)cg::monitor_evaluate(model, data, {t, nullptr});
      if (t_reset >= 0 && first_moving_s < 0.0 && data.status.speed_scaling > 0.0)
        first_moving_s = 1e-9 * static_cast<double>(t - t_reset);
    }
  };
  run(0.3);
  ASSERT_EQ(data.status.speed_scaling, 0.0) << "start-up: everything unseen is possibly occupied";
  ASSERT_LT(data.status.min_distance_m, 0.1) << "not held by its shadow: a weak premise";
  cg::monitor_take_reset(data, true);
  t_reset = t;
  (void)cg::monitor_evaluate(model, data, {t, nullptr});
  ASSERT_NE(data.status.fault_reason.find("reset taken as the all-clear"), std::string::npos)
      << data.status.fault_reason;
  run(1.2);
  EXPECT_EQ(data.unseen_confirmations, 1u);
  EXPECT_FALSE(std::isfinite(data.status.min_distance_m)) << "the set grew back, no face open";
  const double hold_s = model.cell.safety.resume.hold_s;
  ASSERT_GT(first_moving_s, 0.0) << "never resumed";
  std::printf("[ info     ] moving %.4f s after the reset (hold %.2f s)\n", first_moving_s, hold_s);
  EXPECT_GE(first_moving_s, hold_s);
  // The next frame shows the robot clear, the hold runs from it, and the scale rises in the
  // cycle after the hold ends.
  EXPECT_LE(first_moving_s, hold_s + frame_s + 2e-9 * static_cast<double>(kPeriod));
}

TEST(Monitor, UnseenSpaceEntersBothDistanceChannels) {
  const std::string unseen =
      "  occluded_space: possibly_occupied\n"
      "  unseen: {open_faces: [x_min, x_max, y_min, y_max, z_max], min_person_volume_m3: 0.03, "
      "depth_margin_m: 0.03}\n";
  const cg::MonitorModel model(cg::load_cell(cg::test::edited_cell(
      "single_camera.yaml", "unseen_single", {{"  occluded_space: free\n", unseen}})));
  ASSERT_TRUE(model.cell.perception.unseen_possibly_occupied);
  cg::MonitorData data(model);
  (void)run_at_rest(model, data, kUr5eQ, 40.0, 0.5);  // nobody in view
  EXPECT_EQ(data.status.fault_reason.find("channel"), std::string::npos)
      << data.status.fault_reason;
  const std::span<const cg::Voxel> all = data.map.voxels();
  ASSERT_GT(all.size(), data.map.observed_voxels().size());
  const double half = 0.5 * model.cell.perception.voxel_size_m;
  double nearest = std::numeric_limits<double>::infinity();
  for (const cg::Voxel& v : all) {
    EXPECT_TRUE(v.unseen);  // nobody in view: every voxel is unseen space
    EXPECT_EQ(v.region, 0);
    const Eigen::AlignedBox3d box(v.c_B.array() - half, v.c_B.array() + half);
    for (const cg::CapsuleB& c : data.capsules)
      nearest = std::min(nearest, cg::sim::capsule_box_distance({c.a, c.b, c.radius_m, 0}, box));
  }
  EXPECT_NEAR(data.status.min_distance_m, nearest, model.cell.perception.channel_tolerance_m);
  // The same cell counting unseen space free sees nobody.
  const cg::MonitorModel free_model(
      cg::load_cell(cg::test::source_path("config/cells/single_camera.yaml")));
  cg::MonitorData free_data(free_model);
  (void)run_at_rest(free_model, free_data, kUr5eQ, 40.0, 0.5);
  EXPECT_TRUE(free_data.map.voxels().empty());
  EXPECT_FALSE(std::isfinite(free_data.status.min_distance_m));
}
