// `cobot-guard serve` as a real process over real DDS: the fail-safe stops.
// Domain 42 (each test file has its own).

#include <gtest/gtest.h>

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <thread>

#include "config/config.hpp"
#include "core/clock.hpp"
#include "model/dynamics.hpp"
#include "model/robot_model.hpp"
#include "perception/geometry.hpp"
#include "support/feeder.hpp"
#include "support/kdl_chain.hpp"
#include "support/test_support.hpp"
#include "transport/topics.hpp"
#include "transport/transport.hpp"

namespace cg = cobot_guard;
namespace t = cobot_guard::transport;
using namespace std::chrono_literals;

namespace {

constexpr int kDomain = 42;
using cg::test::Feeder;
using cg::test::loose_timeouts;

class Serve : public ::testing::Test {
 protected:
  /// The cell serve runs with: the bundled default with input timeouts of 0.5 s and 1 s (unless
  /// a fixture says otherwise), so that a feeder stalled for a moment on a loaded machine does
  /// not latch a fault. The timeouts themselves are tested exactly, in simulated time, against
  /// the monitor law (test_monitor) and end to end in the scenarios (joint_dropout,
  /// sensor_dropout, nan_joint, frozen_points, out_of_order_stamps).
  virtual std::filesystem::path cell_path() {
    return cg::test::edited_cell("single_camera.yaml", "serve_default", loose_timeouts());
  }
  virtual std::vector<std::string> serve_argv() {
    return {cg::test::binary_path().string(),
            "serve",
            "--config",
            cell_file.string(),
            "--domain",
            std::to_string(kDomain),
            "--no-audit-log"};
  }
  void SetUp() override {
    cell_file = cell_path();
    cell = cg::load_cell(cell_file);
    participant =
        std::make_unique<t::Participant>(kDomain, cg::test::source_path("config/cyclonedds.xml"));
    status = std::make_unique<t::Reader<cg::SafetyStatusSample>>(
        *participant, cg::topics::kStatus.name, cg::topics::kStatus.reader_qos());
    scaling = std::make_unique<t::Reader<t::Float64Sample>>(
        *participant, cg::topics::kSpeedScaling.name, cg::topics::kSpeedScaling.reader_qos());
    feeder = std::make_unique<Feeder>(*participant, cell);
    service =
        std::make_unique<cg::test::ChildProcess>(serve_argv(), ::testing::TempDir() + "serve.log");
    ASSERT_TRUE(cg::test::wait_for([&] { return status->publishers().matched > 0; }, 15s))
        << "serve never matched; log: " << cg::test::read_text(::testing::TempDir() + "serve.log");
  }
  void TearDown() override {
    feeder.reset();
    if (service) {
      EXPECT_EQ(service->terminate(), 0) << "serve must exit 0 on SIGTERM";
    }
  }

  /// Waits for a status whose reason satisfies `match`; returns it.
  std::optional<cg::SafetyStatusSample> wait_status(
      const std::function<bool(const cg::SafetyStatusSample&)>& match,
      std::chrono::milliseconds timeout = 10s) {
    return cg::test::wait_status(*status, match, timeout);
  }

  std::filesystem::path cell_file;
  cg::CellConfig cell;
  std::unique_ptr<t::Participant> participant;
  std::unique_ptr<t::Reader<cg::SafetyStatusSample>> status;
  std::unique_ptr<t::Reader<t::Float64Sample>> scaling;
  std::unique_ptr<Feeder> feeder;
  std::unique_ptr<cg::test::ChildProcess> service;
};

bool reason_is(const cg::SafetyStatusSample& s, const std::string& r) {
  return s.fault_reason == r;
}

}  // namespace

TEST_F(Serve, NoInputsAtAllStopsWithBothReasons) {
  const auto s = wait_status([](const auto& st) {
    return reason_is(st,
                     "joint states missing (none received on /joint_states); human data missing "
                     "(none received on /human/points)");
  });
  ASSERT_TRUE(s);
  EXPECT_EQ(s->speed_scaling, 0.0);
  EXPECT_EQ(s->mode, cg::Mode::kFaultStop);
  EXPECT_TRUE(std::isnan(s->min_distance_m));
}

TEST_F(Serve, NoHumanDataGivesScaleZero) {
  feeder->send_joints = true;
  const auto s = wait_status([](const auto& st) {
    return reason_is(st, "human data missing (none received on /human/points)");
  });
  ASSERT_TRUE(s);
  EXPECT_EQ(s->speed_scaling, 0.0);
  EXPECT_EQ(s->mode, cg::Mode::kFaultStop);
  EXPECT_EQ(s->limiting_rule, "input_health");
  // The scaling topic says the same, and keeps saying it (heartbeat).
  t::Float64Sample scale{1.0};
  for (int i = 0; i < 3; ++i) {
    scale.data = 1.0;
    ASSERT_TRUE(cg::test::wait_for([&] { return scaling->take_latest(scale) > 0; }, 2s));
    EXPECT_EQ(scale.data, 0.0);
  }
}

// The live service's own heartbeat ends motion when joint states stop (nothing else wakes it):
// the stop comes after the fixture's 0.5 s timeout, reported with the age, and well within
// 2 s of the last joint state sent (timeout, one 20 ms heartbeat, delivery; generous for a
// loaded machine, yet a heartbeat seconds late fails it). The exact timeout is test_monitor's.
TEST_F(Serve, StaleJointStatesStopOnTheLiveHeartbeat) {
  feeder->send_joints = true;
  feeder->send_points = true;
  ASSERT_TRUE(wait_status([](const auto& st) { return st.mode == cg::Mode::kNormal; }));
  feeder->send_joints = false;
  const auto stopped = std::chrono::steady_clock::now();
  const auto s = wait_status(
      [](const auto& st) { return st.fault_reason.rfind("joint states stale (", 0) == 0; });
  ASSERT_TRUE(s);
  const auto detected = std::chrono::steady_clock::now() - stopped;
  EXPECT_EQ(s->speed_scaling, 0.0);
  EXPECT_EQ(s->mode, cg::Mode::kFaultStop);
  const int age_ms = std::stoi(s->fault_reason.substr(std::strlen("joint states stale (")));
  EXPECT_GT(age_ms, 500);
  EXPECT_LT(detected, 2s);
}

TEST_F(Serve, PersonCloseStopsAndLeavingResumes) {
  feeder->send_joints = true;
  feeder->send_points = true;
  auto s = wait_status([](const auto& st) {
    // Normal, and the scale ramped up to full (it rises at 2 per second).
    return st.mode == cg::Mode::kNormal && st.speed_scaling == 1.0;
  });
  ASSERT_TRUE(s);
  EXPECT_EQ(s->speed_scaling, 1.0);
  EXPECT_EQ(s->fault_reason, "");
  EXPECT_TRUE(std::isinf(s->min_distance_m) || std::isnan(s->min_distance_m) ||
              s->min_distance_m > 1.0);
  // A column of points 5 cm from the UR5e's base link, in the cell frame (base at z = 0.8).
  std::vector<Eigen::Vector3d> person;
  for (double z = 0.85; z < 1.1; z += 0.02)
    person.emplace_back(0.0, 0.13, z);
  feeder->set_person(person);
  s = wait_status([](const auto& st) { return st.mode == cg::Mode::kProtectiveStop; });
  ASSERT_TRUE(s);
  EXPECT_EQ(s->speed_scaling, 0.0);
  EXPECT_LT(s->min_distance_m, 0.1);
  EXPECT_EQ(s->limiting_rule, "ssm");
  EXPECT_EQ(s->fault_reason, "separation violated: distance below S_p at standstill");
  feeder->set_person({});
  s = wait_status([](const auto& st) {
    // Normal, and the scale ramped up to full (it rises at 2 per second).
    return st.mode == cg::Mode::kNormal && st.speed_scaling == 1.0;
  });
  ASSERT_TRUE(s);
  EXPECT_EQ(s->speed_scaling, 1.0);
}

// The height-band rule for unlabelled points, through serve: a cell whose bands say lower leg
// (12) below 0.5 m and pelvis (7) below 1.0 m above the floor, most restrictive (0) above.

class ServeHeightBands : public Serve {
 protected:
  std::filesystem::path cell_path() override {
    return cg::test::edited_cell(
        "single_camera.yaml", "height_bands",
        loose_timeouts({{"unlabelled_region: most_restrictive",
                         "unlabelled_region: {height_bands: [{below_m: 0.5, region: 12}, "
                         "{below_m: 1.0, region: 7}]}"}}));
  }
};

TEST_F(ServeHeightBands, UnlabelledPointsTakeTheirBandsRegion) {
  feeder->send_joints = true;
  feeder->send_points = true;
  // A small cluster beside the table (its edge is at x = -0.6), at three heights.
  const auto cluster_at = [&](double z) {
    std::vector<Eigen::Vector3d> p;
    for (double dy = -0.04; dy <= 0.04; dy += 0.02)
      p.emplace_back(-0.9, dy, z);
    feeder->set_person(p);
  };
  cluster_at(0.3);
  auto s = wait_status([](const auto& st) { return st.body_region_id == 12; });
  ASSERT_TRUE(s);
  EXPECT_TRUE(std::isfinite(s->min_distance_m));
  cluster_at(0.8);
  s = wait_status([](const auto& st) { return st.body_region_id == 7; });
  ASSERT_TRUE(s);
  cluster_at(1.5);
  s = wait_status(
      [](const auto& st) { return st.body_region_id == 0 && std::isfinite(st.min_distance_m); });
  ASSERT_TRUE(s);
  EXPECT_EQ(s->v_rel_max_m_per_s, 0.0);  // unknown: the most restrictive, no contact allowed
}

// Power-and-force limiting at every body region (issue 6): the collaborative cell, the robot
// at rest at q = 0.1 (no velocities published: the law takes every joint at its limit), small
// labelled clusters straight out beyond its farthest point, horizontally from the base towards
// the tool, at the tool's height. The cell measures the human speed: under the ISO 13855
// constants the human's 2.0 m/s at contact leaves the robot no contact speed at these regions
// (issue 13 item 8); a cluster that stands still (its frames' voxels identical) is read at
// 0 m/s, so at the floor, human_speed_floor_m_per_s, the speed the robot's share is short of.
class ServePfl : public Serve {
 protected:
  std::filesystem::path cell_path() override {
    std::vector<std::pair<std::string, std::string>> e = edits();
    e.emplace_back("window_frames: 6", "window_frames: 16");  // see still_human_speed()
    return cg::test::one_camera_cell("collaborative_tracking.yaml", "pfl_regions",
                                     loose_timeouts(e));
  }
  virtual std::vector<std::pair<std::string, std::string>> edits() { return {}; }
  void SetUp() override {
    Serve::SetUp();
    feeder->set([](cg::JointStateSample& js) { js.velocity_count = 0; });
    cg::RobotData data;
    const std::vector<double> q(cell.robot.dof(), 0.1);
    cg::forward_kinematics(cell.robot, data, q);
    const Eigen::Vector3d p_tool_W = cell.X_WB * data.X_BT.translation();
    out_W = p_tool_W - cell.X_WB.translation();
    out_W.z() = 0.0;
    out_W.normalize();
    for (std::size_t i = 0; i < cell.robot.links.size(); ++i) {
      for (const cg::Capsule& c : cell.robot.links[i].capsules) {
        for (const Eigen::Vector3d& p_L : {c.p_LA, c.p_LB}) {
          const Eigen::Vector3d p_W = cell.X_WB * (data.X_BL[i + 1] * p_L);
          front_m = std::max(front_m, out_W.dot(p_W - p_tool_W) + c.radius_m);
        }
      }
    }
    front_W = p_tool_W + front_m * out_W;
  }
  /// A 9 x 9 x 3 cluster, 2 cm apart, across the line out of the robot, its face `ahead_m`
  /// beyond its front: 16 cm wide and 4 cm deep, at least 32 voxels, a person to the tracker
  /// (a patch near nobody has no known speed).
  virtual std::vector<Eigen::Vector3d> cluster(double ahead_m) const {
    const Eigen::Vector3d side = Eigen::Vector3d::UnitZ().cross(out_W);
    std::vector<Eigen::Vector3d> p;
    for (int d = 0; d <= 2; ++d) {
      for (int i = -4; i <= 4; ++i) {
        for (int k = -4; k <= 4; ++k)
          p.push_back(front_W + (ahead_m + 0.02 * d) * out_W + 0.02 * i * side +
                      0.02 * k * Eigen::Vector3d::UnitZ());
      }
    }
    return p;
  }
  /// The human speed the law subtracts for a cluster standing still: the cell's floor. A still
  /// track's fitted slope is 0 and its bound k se, se = s / sqrt(sum (t_j - mean t)^2) with s
  /// at least half a voxel (quantization); its frames at least 5 ms apart (the feeder's sleep),
  /// sum (t_j - mean t)^2 >= (5 ms)^2 n (n^2 - 1) / 12 over the window's n frames. The window
  /// is chosen so that this bound stays below the floor.
  double still_human_speed() const {
    const cg::SsmParams& ssm = cell.safety.ssm;
    const double n = static_cast<double>(ssm.tracking.window_frames);
    const double stt = 25e-6 * n * (n * n - 1.0) / 12.0;
    const double bound =
        ssm.tracking.confidence_k * 0.5 * cell.perception.voxel_size_m / std::sqrt(stt);
    EXPECT_LT(bound, ssm.human_speed_floor_m_per_s) << "a still cluster must read at the floor";
    return ssm.human_speed_floor_m_per_s;
  }
  /// Both inputs flowing and the monitor in normal operation (one that starts with someone
  /// close stays stopped until the separation is restored).
  void start_normal() {
    feeder->send_joints = true;
    feeder->send_points = true;
    ASSERT_TRUE(wait_status([](const auto& st) { return st.mode == cg::Mode::kNormal; }));
  }
  /// Shows one labelled cluster `ahead_m` beyond the robot's front. For its first frames its
  /// speed is unknown and the law takes the ISO 13855 speed (no contact at these regions): a
  /// protective stop, left once it is seen standing still.
  void show(double ahead_m, std::uint8_t region) {
    const std::vector<Eigen::Vector3d> p = cluster(ahead_m);
    feeder->set_person(p, std::vector<std::uint8_t>(p.size(), region));
  }
  /// Steady at the contact speed of `region` (the scale no longer ramping up), computed from a
  /// cloud whose nearest point is about `ahead_m` away (not the cloud before).
  static std::function<bool(const cg::SafetyStatusSample&)> pfl_steady(std::uint8_t region,
                                                                       double ahead_m) {
    return [region, ahead_m](const cg::SafetyStatusSample& st) {
      return st.body_region_id == region && std::abs(st.min_distance_m - ahead_m) < 0.05 &&
             st.fault_reason == "reduced to the body region's permitted contact speed (PFL)";
    };
  }
  /// The map's voxel centres in B for these points: the cloud's points voxelized as the map
  /// does (4 cm grid in B); the points travel as float in the sensor frame, as the Feeder sends.
  std::vector<Eigen::Vector3d> voxel_centres_B(const std::vector<Eigen::Vector3d>& points_W) const {
    const double voxel = cell.perception.voxel_size_m;
    const Eigen::Isometry3d X_WS = cell.sensors.at(0).X_WS;
    const Eigen::Isometry3d X_BS = cell.X_WB.inverse() * X_WS;
    std::vector<Eigen::Vector3d> centres_B;
    for (const Eigen::Vector3d& p_W : points_W) {
      const Eigen::Vector3d p_B = X_BS * (X_WS.inverse() * p_W).cast<float>().cast<double>();
      const Eigen::Vector3d c = ((p_B / voxel).array().floor() + 0.5).matrix() * voxel;
      if (std::none_of(centres_B.begin(), centres_B.end(),
                       [&](const Eigen::Vector3d& o) { return (o - c).norm() < 1e-9; }))
        centres_B.push_back(c);
    }
    return centres_B;
  }
  /// Capsule `cap` of link i (1-based) at the feeder's q: its exact pair (segment to box) with
  /// each voxel box, robot point on the capsule's surface.
  struct Pair {
    Eigen::Vector3d p_R, p_H;
    double distance_m = std::numeric_limits<double>::infinity();
  };
  std::vector<Pair> pairs(const cg::RobotData& data, std::size_t i, const cg::Capsule& cap,
                          const std::vector<Eigen::Vector3d>& centres_B) const {
    const Eigen::Vector3d h = Eigen::Vector3d::Constant(cell.perception.voxel_size_m / 2);
    const Eigen::Vector3d a = data.X_BL[i] * cap.p_LA, b = data.X_BL[i] * cap.p_LB;
    std::vector<Pair> out;
    for (const Eigen::Vector3d& c : centres_B) {
      const cg::SegmentBoxDistance sb = cg::segment_box_distance(a, b, c - h, c + h);
      const Eigen::Vector3d n = (sb.on_box - sb.on_segment).normalized();
      out.push_back({sb.on_segment + n * cap.radius_m, sb.on_box, sb.distance - cap.radius_m});
    }
    return out;
  }
  /// The reflected mass at every pair of the link named `link` with the voxels of these points
  /// (the law judges every pair: any of them can bind), computed by Orocos KDL alone (its
  /// Jacobian and joint-space inertia matrix).
  std::vector<double> kdl_masses(const std::string& link,
                                 const std::vector<Eigen::Vector3d>& points_W) const {
    EXPECT_EQ(cell.robot.payload_kg, 0.0) << "kdl_reflected_mass leaves the payload out";
    const std::vector<Eigen::Vector3d> centres = voxel_centres_B(points_W);
    const std::vector<double> q(cell.robot.dof(), 0.1);
    cg::RobotData data;
    cg::forward_kinematics(cell.robot, data, q);
    std::vector<double> masses;
    for (std::size_t i = 0; i < cell.robot.dof(); ++i) {
      if (cell.robot.links[i].name != link)
        continue;
      for (const cg::Capsule& cap : cell.robot.links[i].capsules) {
        for (const Pair& p : pairs(data, i + 1, cap, centres)) {
          masses.push_back(cg::test::kdl_reflected_mass(cell.robot, q, i + 1, p.p_R,
                                                        (p.p_H - p.p_R).normalized()));
        }
      }
    }
    return masses;
  }
  /// The reported reflected mass is KDL's at one of the limiting link's pairs with the region's
  /// voxels (to 1e-6 relative), and the reported v_rel,max is F / sqrt(mu k) with that
  /// independent mass.
  void expect_independent_mass(const cg::SafetyStatusSample& s,
                               const std::vector<Eigen::Vector3d>& region_points_W,
                               std::uint8_t region, double force_n) const {
    const std::vector<double> masses = kdl_masses(s.limiting_link, region_points_W);
    ASSERT_FALSE(masses.empty()) << "no link named " << s.limiting_link;
    double m_kdl = masses.front();
    for (const double m : masses) {
      if (std::abs(m - s.reflected_mass_kg) < std::abs(m_kdl - s.reflected_mass_kg))
        m_kdl = m;
    }
    EXPECT_NEAR(s.reflected_mass_kg, m_kdl, 1e-6 * m_kdl) << s.limiting_link;
    EXPECT_NEAR(s.v_rel_max_m_per_s, v_rel_max(region, force_n, m_kdl), 1e-6 * s.v_rel_max_m_per_s);
  }
  /// v_rel,max = F / sqrt(mu k) of a region of the cell for a robot mass m_R (closed form).
  double v_rel_max(std::uint8_t id, double force_n, double m_R) const {
    for (const cg::BodyRegion& r : cell.safety.body_regions) {
      if (r.id == id) {
        const double mu = 1.0 / (1.0 / r.effective_mass_kg + 1.0 / m_R);
        return force_n / std::sqrt(mu * r.spring_constant_n_per_m);
      }
    }
    ADD_FAILURE() << "no region " << int{id};
    return 0.0;
  }
  Eigen::Vector3d out_W = Eigen::Vector3d::UnitX();   ///< horizontal, base towards tool
  double front_m = 0.0;                               ///< farthest robot point, from the tool
  Eigen::Vector3d front_W = Eigen::Vector3d::Zero();  ///< that front, on the tool's line
};

// A hand (10: 280 N, 75 N/mm, 0.6 kg) 8 cm ahead of the robot and a chest (5: 280 N, 25 N/mm,
// 40 kg) 10 cm behind it on the same line: every robot point is nearer the hand, both are
// inside S_p at standstill (about 0.19 m here), so only contact at a permitted speed is left.
// The chest allows a lower contact speed, here none (its v_rel,max is below the floor of the
// human's speed): it is its own constraint at every link and binds (a law judging each link at
// its closest point only would keep the hand's limit and scale).
TEST_F(ServePfl, AStricterRegionBehindTheHandBinds) {
  start_normal();
  show(0.08, 10);
  auto alone = wait_status(pfl_steady(10, 0.08));
  ASSERT_TRUE(alone);
  expect_independent_mass(*alone, cluster(0.08), 10, 280.0);
  std::vector<Eigen::Vector3d> both = cluster(0.08);
  std::vector<std::uint8_t> labels(both.size(), 10);
  for (const Eigen::Vector3d& p : cluster(0.18)) {
    both.push_back(p);
    labels.push_back(5);
  }
  feeder->set_person(both, labels);
  // The chest binds, at its contact speed or (a chest voxel just beyond S_p at standstill) by
  // slowing to it before contact: either way its region, its mass, its limit; once its speed is
  // known (seen standing still: the floor; unknown, the ISO speed leaves it no contact).
  auto with_chest = wait_status([v_H = still_human_speed()](const cg::SafetyStatusSample& st) {
    return st.body_region_id == 5 && std::abs(st.min_distance_m - 0.08) < 0.05 &&
           st.human_speed_m_per_s == v_H;
  });
  ASSERT_TRUE(with_chest);
  expect_independent_mass(*with_chest, cluster(0.18), 5, 280.0);
  EXPECT_LT(with_chest->v_rel_max_m_per_s, alone->v_rel_max_m_per_s);
  EXPECT_LE(with_chest->min_distance_m, 0.08);  // the hand is still the closest point
  EXPECT_LT(with_chest->speed_scaling, alone->speed_scaling);
  // The chest's v_rel,max at that mass is below the floor the human's speed is taken at: it
  // leaves the robot no contact speed, so the robot keeps its separation from the chest.
  ASSERT_LT(v_rel_max(5, 280.0, with_chest->reflected_mass_kg), still_human_speed());
  EXPECT_EQ(with_chest->speed_scaling, 0.0);
}

// The pressure form (test values, not the standard's: the reference gives no pressure limits):
// the hand with p_T = 100 N/cm^2 and a tool contact area of 2.5 cm^2 allows 250 N at contact,
// less than its 280 N force limit: v_rel,max = p_T A / sqrt(mu k).
class ServePflPressure : public ServePfl {
 protected:
  std::vector<std::pair<std::string, std::string>> edits() override {
    return {{"effective_mass_kg: 0.6, spring_constant_n_per_mm: 75}",
             "effective_mass_kg: 0.6, spring_constant_n_per_mm: 75, "
             "transient_pressure_n_per_cm2: 100}"},
            {"  pfl_robot_mass: reflected",
             "  tool_contact_area_cm2: 2.5\n  pfl_robot_mass: reflected"}};
  }
};

TEST_F(ServePflPressure, TheSmallerOfForceAndPressureBinds) {
  start_normal();
  show(0.08, 10);
  auto s = wait_status(pfl_steady(10, 0.08));
  ASSERT_TRUE(s);
  expect_independent_mass(*s, cluster(0.08), 10, 100e4 * 2.5e-4);
  EXPECT_LT(s->v_rel_max_m_per_s, v_rel_max(10, 280.0, s->reflected_mass_kg));
}

// PFL alone (`collaboration: pfl`): no separation is kept; the speed at each link's nearest
// pair per body region stays within that region's v_rel,max less the human's speed towards
// it (standing still: the floor). Computed here independently of the service's code path: the
// cloud's points voxelized as the map does (4 cm grid in B), each capsule's exact pair with
// every voxel box, and at each pair's robot point the speed bound sum_j |u^T J_P,j| qd_max,j
// (no velocities published) and v_rel,max = F / sqrt(mu k) with the reflected mass there. The
// scale lies between the smallest (v_rel,max - floor) / bound over every pair and the smallest
// v_rel,max / bound (the robot's share of the contact speed is less than all of it: the
// human's speed is subtracted). Not at the first: PFL alone judges each link's nearest pair
// only, and here a farther pair of the forearm, which it moves at faster, allows less (0.176
// against 0.218 at 0.08 m): the hole the cell's warning and docs/safety-case.md name. The
// exact law at a pair is tested in test_monitor. A head allows no contact.
class ServePflAlone : public ServePfl {
 protected:
  std::vector<std::pair<std::string, std::string>> edits() override {
    return {{"collaboration: ssm_pfl", "collaboration: pfl"}};
  }
  /// The smallest contact scale over every pair of these points (all of region `region`,
  /// force `force_n`) with the human's speed `v_H` subtracted from v_rel,max.
  double contact_scale(const std::vector<Eigen::Vector3d>& points_W, std::uint8_t region,
                       double force_n, double v_H) const {
    const std::vector<Eigen::Vector3d> centres_B = voxel_centres_B(points_W);
    cg::RobotData data;
    cg::DynamicsData dyn;
    const std::vector<double> q(cell.robot.dof(), 0.1);
    cg::forward_kinematics(cell.robot, data, q);
    double scale = 1.0;
    for (std::size_t i = 0; i < cell.robot.dof(); ++i) {
      for (const cg::Capsule& cap : cell.robot.links[i].capsules) {
        for (const Pair& pair : pairs(data, i + 1, cap, centres_B)) {
          const Eigen::Vector3d &p_R = pair.p_R, &p_H = pair.p_H;
          const Eigen::Vector3d u = (p_H - p_R).normalized();
          cg::point_jacobian(cell.robot, data, i + 1, p_R, dyn.J);
          double bound = 0.0;
          for (std::size_t j = 0; j < cell.robot.dof(); ++j) {
            bound += std::abs(u.dot(dyn.J.block<3, 1>(0, static_cast<Eigen::Index>(j)))) *
                     cell.robot.joints[j].velocity_max;
          }
          const double m_R = cg::test::kdl_reflected_mass(cell.robot, q, i + 1, p_R, u);
          scale = std::min(scale, std::max(0.0, v_rel_max(region, force_n, m_R) - v_H) / bound);
        }
      }
    }
    return scale;
  }
};

TEST_F(ServePflAlone, ScaleIsTheContactSpeedAtEveryLinkAndTheHeadStops) {
  start_normal();
  for (const double ahead : {0.08, 0.6}) {
    show(ahead, 10);
    const auto s = wait_status(pfl_steady(10, ahead));
    ASSERT_TRUE(s) << ahead;
    EXPECT_EQ(s->limiting_rule, "pfl");
    EXPECT_EQ(s->human_speed_m_per_s, still_human_speed());
    expect_independent_mass(*s, cluster(ahead), 10, 280.0);
    const double at_contact = contact_scale(cluster(ahead), 10, 280.0, still_human_speed());
    const double all_of_it = contact_scale(cluster(ahead), 10, 280.0, 0.0);
    EXPECT_GE(s->speed_scaling, at_contact - 1e-9) << ahead;
    EXPECT_LT(s->speed_scaling, all_of_it) << ahead;
    EXPECT_LT(s->speed_scaling, 1.0);
  }
  show(0.6, 1);
  const auto s = wait_status([](const auto& st) { return st.mode == cg::Mode::kProtectiveStop; });
  ASSERT_TRUE(s);
  EXPECT_EQ(s->speed_scaling, 0.0);
  EXPECT_EQ(s->body_region_id, 1);
  EXPECT_EQ(s->v_rel_max_m_per_s, 0.0);
}

// A fault latches: after stale joint states come back, the stop stays until a reset.
TEST_F(Serve, FaultLatchesUntilReset) {
  feeder->send_joints = true;
  feeder->send_points = true;
  ASSERT_TRUE(wait_status([](const auto& st) { return st.mode == cg::Mode::kNormal; }));
  feeder->send_joints = false;
  ASSERT_TRUE(wait_status([](const auto& st) { return st.mode == cg::Mode::kFaultStop; }));
  feeder->send_joints = true;
  auto s = wait_status([](const auto& st) {
    return st.fault_reason ==
           "fault latched: send a reset (cobot-guard reset) once inputs are valid";
  });
  ASSERT_TRUE(s);
  EXPECT_EQ(s->speed_scaling, 0.0);
  const auto r = cg::test::run_command({cg::test::binary_path().string(), "reset", "--domain",
                                        std::to_string(kDomain), "--timeout", "10"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  s = wait_status([](const auto& st) {
    // Normal, and the scale ramped up to full (it rises at 2 per second).
    return st.mode == cg::Mode::kNormal && st.speed_scaling == 1.0;
  });
  ASSERT_TRUE(s);
  EXPECT_EQ(s->speed_scaling, 1.0);
}

TEST_F(Serve, CloudFromAnUnknownSensorIsMalformed) {
  feeder->send_joints = true;
  feeder->send_points = true;
  ASSERT_TRUE(wait_status([](const auto& st) { return st.mode == cg::Mode::kNormal; }));
  feeder->set_cloud_frame("somewhere_else");
  const auto s = wait_status([](const auto& st) {
    return st.fault_reason == "human data malformed: frame_id names no sensor of the cell";
  });
  ASSERT_TRUE(s);
  EXPECT_EQ(s->speed_scaling, 0.0);
}

TEST_F(Serve, MalformedCloudGivesScaleZeroWithTheReason) {
  feeder->send_joints = true;
  feeder->send_points = true;
  ASSERT_TRUE(wait_status([](const auto& st) { return st.mode == cg::Mode::kNormal; }));
  feeder->truncate_cloud();
  const auto s = wait_status([](const auto& st) {
    return st.fault_reason == "human data malformed: data size differs from row_step * height";
  });
  ASSERT_TRUE(s);
  EXPECT_EQ(s->speed_scaling, 0.0);
  EXPECT_EQ(s->mode, cg::Mode::kFaultStop);
  EXPECT_TRUE(service->running());  // no crash
}

/// serve keeping its safety record (issue 17, "An audit log").
class ServeAudit : public Serve {
 protected:
  std::vector<std::string> serve_argv() override {
    audit_file = std::filesystem::path(::testing::TempDir()) / "serve_audit" / "audit.jsonl";
    std::filesystem::remove_all(audit_file.parent_path());
    std::filesystem::create_directories(audit_file.parent_path());
    std::vector<std::string> argv = Serve::serve_argv();
    std::erase(argv, std::string("--no-audit-log"));
    argv.insert(argv.end(), {"--audit-log", audit_file.string()});
    return argv;
  }
  /// Every complete line of the log, parsed (a line that is not JSON fails the test);
  /// `cut` is set when the file does not end with a newline (its last line is left out).
  std::vector<nlohmann::json> events(bool* cut = nullptr) {
    const std::string text = cg::test::read_text(audit_file);
    std::vector<nlohmann::json> out;
    std::size_t at = 0;
    for (std::size_t nl; (nl = text.find('\n', at)) != std::string::npos; at = nl + 1) {
      try {
        out.push_back(nlohmann::json::parse(text.substr(at, nl - at)));
      } catch (const std::exception& e) {
        ADD_FAILURE() << "line " << out.size() + 1 << " is not JSON: " << e.what();
      }
    }
    if (cut != nullptr)
      *cut = at != text.size();
    else
      EXPECT_EQ(at, text.size()) << "the log ends in a cut line";
    return out;
  }
  /// The first event from `from` on satisfying `match`; events.size() when none.
  static std::size_t find(const std::vector<nlohmann::json>& ev, std::size_t from,
                          const std::function<bool(const nlohmann::json&)>& match) {
    for (std::size_t i = from; i < ev.size(); ++i)
      if (match(ev[i]))
        return i;
    return ev.size();
  }
  /// Every input, then the operator's reset of the start interlock (a new log holds no record
  /// of how a monitor before ended), then normal.
  void start_moving() {
    feeder->send_joints = true;
    feeder->send_points = true;
    ASSERT_TRUE(wait_status([](const auto& st) {
      return st.fault_reason.find("start interlock") != std::string::npos;
    }));
    send_reset();
    ASSERT_TRUE(wait_status([](const auto& st) { return st.mode == cg::Mode::kNormal; }));
  }
  void send_reset() {
    const auto r = cg::test::run_command({cg::test::binary_path().string(), "reset", "--domain",
                                          std::to_string(kDomain), "--timeout", "10"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  /// A fault of the joint states (stopped), then the reset that clears it.
  void fault_and_reset() {
    feeder->send_joints = false;
    ASSERT_TRUE(wait_status([](const auto& st) { return st.mode == cg::Mode::kFaultStop; }));
    feeder->send_joints = true;
    ASSERT_TRUE(wait_status([](const auto& st) {
      return st.fault_reason.find("fault latched") != std::string::npos ||
             st.fault_reason.find("audit log") != std::string::npos;
    }));
    send_reset();
  }
  /// Every status for a second is a fault stop at scale 0, and there are some (the monitor
  /// publishes at least every 20 ms heartbeat).
  void expect_held_for_a_second() {
    const std::int64_t until = cg::steady_now_ns() + 1'000'000'000;
    cg::SafetyStatusSample st;
    int seen = 0;
    while (cg::steady_now_ns() < until) {
      if (status->take_latest(st) > 0) {
        ASSERT_EQ(st.mode, cg::Mode::kFaultStop) << st.fault_reason;
        ASSERT_EQ(st.speed_scaling, 0.0);
        ++seen;
      }
      std::this_thread::sleep_for(5ms);
    }
    EXPECT_GE(seen, 20);
  }
  /// A reset, with every input valid: the record's fault stays, the robot stopped.
  void expect_a_reset_leaves_it_stopped() {
    ASSERT_NO_FATAL_FAILURE(send_reset());
    std::this_thread::sleep_for(500ms);
    const auto after = wait_status([](const auto&) { return true; });
    ASSERT_TRUE(after);
    EXPECT_EQ(after->mode, cg::Mode::kFaultStop);
    EXPECT_EQ(after->speed_scaling, 0.0);
    EXPECT_NE(after->fault_reason.find("audit log"), std::string::npos) << after->fault_reason;
  }
  std::filesystem::path audit_file;
};

std::string sha256sum(const std::filesystem::path& file) {  // coreutils: an independent digest
  const auto r = cg::test::run_command({"/usr/bin/sha256sum", file.string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return r.out.substr(0, 64);
}

TEST_F(ServeAudit, EveryEventIsInTheLogBeforeItsStatusAndSurvivesSigkill) {
  ASSERT_NO_FATAL_FAILURE(start_moving());
  ASSERT_NO_FATAL_FAILURE(fault_and_reset());
  ASSERT_TRUE(wait_status([](const auto& st) { return st.mode == cg::Mode::kNormal; }));
  // At once after the status that shows the reset taken: the process gets no chance to write
  // anything more. The event must be in the file already, whole.
  service->kill_hard();
  service.reset();
  const std::vector<nlohmann::json> ev = events();
  ASSERT_GE(ev.size(), 5u);

  const nlohmann::json& start = ev.front();
  EXPECT_EQ(start["event"], "start");
  EXPECT_EQ(start["program"], "cobot-guard 0.1.0");
  EXPECT_EQ(start["cell_sha256"], sha256sum(cell_file));
  EXPECT_EQ(start["robot_sha256"], sha256sum(cell.robot_file));
  EXPECT_EQ(start["cell"], cell.name);
  EXPECT_EQ(start["sim_time"], false);
  EXPECT_EQ(start["previous_end"], "none");

  for (std::size_t i = 1; i < ev.size(); ++i) {
    EXPECT_LE(ev[i - 1]["t_mono_ns"].get<std::int64_t>(), ev[i]["t_mono_ns"].get<std::int64_t>());
    EXPECT_NE(ev[i]["event"], "stop") << "SIGKILL runs no stop";
  }
  // The modes chain: each change starts from the one before (none before the first).
  std::string mode = "none";
  for (const auto& j : ev) {
    if (j["event"] == "mode" || j["event"] == "fault") {
      EXPECT_EQ(j["from"], mode);
      if (j["event"] == "mode") {
        EXPECT_NE(j["to"], mode);  // a fault may come while another is latched
      }
      mode = j["to"];
    }
  }
  // Start-up (no inputs: a fault stop, not latched), normal, the stale joint states, the
  // operator's reset, the restore's hold (a protective stop) and normal again.
  const std::size_t first_normal =
      find(ev, 1, [](const auto& j) { return j["event"] == "mode" && j["to"] == "normal"; });
  ASSERT_LT(first_normal, ev.size());
  const std::size_t fault = find(ev, first_normal, [](const auto& j) {
    return j["event"] == "fault" && j["from"] == "normal";
  });
  ASSERT_LT(fault, ev.size());
  EXPECT_EQ(ev[fault]["to"], "fault_stop");
  EXPECT_NE(ev[fault]["reason"].get<std::string>().find("joint states stale"), std::string::npos)
      << ev[fault]["reason"];
  EXPECT_EQ(ev[fault]["speed_scaling"], 0.0);
  const std::size_t reset = find(ev, fault, [](const auto& j) { return j["event"] == "reset"; });
  ASSERT_LT(reset, ev.size());
  EXPECT_EQ(ev[reset]["mode_before"], "fault_stop");
  EXPECT_NE(ev[reset]["mode_after"], "fault_stop") << "the reset was taken";
  EXPECT_EQ(ev[reset]["writer_guid"].get<std::string>().size(), 32u);
  EXPECT_EQ(ev[reset]["writer_user_data"].get<std::string>().rfind("cobot-guard reset: ", 0), 0u)
      << ev[reset]["writer_user_data"];
  ASSERT_LT(reset + 1, ev.size());
  EXPECT_EQ(ev[reset + 1]["from"], "fault_stop");
  EXPECT_EQ(ev[reset + 1]["to"], ev[reset]["mode_after"]);
  // The kill came right after the status showed normal: that change is the last line.
  EXPECT_EQ(ev.back()["event"], "mode");
  EXPECT_EQ(ev.back()["to"], "normal");
  EXPECT_GT(ev.size(), reset + 1);

  // `log` prints it, filtered.
  const std::string bin = cg::test::binary_path().string();
  auto r = cg::test::run_command({bin, "log", audit_file.string(), "--kind", "reset"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 2) << "the start interlock's and "
                                                                "the fault's: "
                                                             << r.out;
  EXPECT_NE(r.out.find("cobot-guard reset: "), std::string::npos) << r.out;
  r = cg::test::run_command({bin, "log", audit_file.string(), "--json", "--kind", "fault"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::vector<nlohmann::json> faults;
  for (const auto& j : ev)
    if (j["event"] == "fault")
      faults.push_back(j);
  std::vector<nlohmann::json> printed;
  std::istringstream lines(r.out);
  for (std::string l; std::getline(lines, l);)
    printed.push_back(nlohmann::json::parse(l));
  EXPECT_EQ(printed, faults);
  // --since the reset's own time: the reset and every event after it; --until it: those
  // before it.
  r = cg::test::run_command({bin, "log", audit_file.string(), "--json", "--since",
                             ev[reset]["t_wall"].get<std::string>()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'),
            static_cast<std::ptrdiff_t>(ev.size() - reset))
      << r.out;
  r = cg::test::run_command({bin, "log", audit_file.string(), "--json", "--until",
                             ev[reset]["t_wall"].get<std::string>()});
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), static_cast<std::ptrdiff_t>(reset))
      << r.out;
}

// Issue 17: "Killing and restarting serve: the robot stays stopped until the new monitor is
// healthy and reset." The record tells how the last monitor ended.
TEST_F(ServeAudit, AMonitorRestartedAfterAKillHoldsTheRobotUntilAReset) {
  ASSERT_NO_FATAL_FAILURE(start_moving());
  service->kill_hard();
  const std::vector<std::string> argv = {cg::test::binary_path().string(),
                                         "serve",
                                         "--config",
                                         cell_file.string(),
                                         "--domain",
                                         std::to_string(kDomain),
                                         "--audit-log",
                                         audit_file.string()};
  const std::string err = ::testing::TempDir() + "serve_restarted.log";
  service = std::make_unique<cg::test::ChildProcess>(argv, err);
  const auto held = wait_status([](const auto& st) {
    return st.fault_reason.find("did not stop cleanly") != std::string::npos;
  });
  ASSERT_TRUE(held) << cg::test::read_text(err);
  // Every input valid (the feeder never stopped), and still held for a second: no status of
  // the new monitor lets the robot move.
  ASSERT_NO_FATAL_FAILURE(expect_held_for_a_second());
  ASSERT_NO_FATAL_FAILURE(send_reset());
  ASSERT_TRUE(wait_status([](const auto& s) { return s.mode == cg::Mode::kNormal; }));
  // A clean stop (SIGTERM): the next monitor starts as any does, without a reset.
  EXPECT_EQ(service->terminate(), 0);
  service = std::make_unique<cg::test::ChildProcess>(argv, err);
  // Normal with no reset sent, as its record shows (the status reader may still hold the last
  // process's).
  std::vector<nlohmann::json> starts;
  const bool third_normal = cg::test::wait_for(
      [&] {
        starts.clear();
        bool normal = false;
        for (const auto& j : events()) {
          if (j["event"] == "start")
            starts.push_back(j);
          else if (starts.size() == 3)
            normal = normal || (j["event"] == "mode" && j["to"] == "normal");
          EXPECT_FALSE(starts.size() == 3 && j["event"] == "reset");
        }
        return normal;
      },
      15s);
  EXPECT_TRUE(third_normal) << cg::test::read_text(audit_file);
  // Stopped cleanly but holding a latched fault (review helper-26: a `systemctl restart` of a
  // monitor that refused a reset forgot the fault): the next start is held.
  feeder->send_joints = false;
  ASSERT_TRUE(cg::test::wait_for(
      [&] {
        const auto ev = events();
        return !ev.empty() && ev.back()["event"] == "fault" && ev.back()["from"] == "normal";
      },
      10s));
  feeder->send_joints = true;
  EXPECT_EQ(service->terminate(), 0);
  service = std::make_unique<cg::test::ChildProcess>(argv, err);
  ASSERT_TRUE(wait_status([](const auto& s) {
    return s.fault_reason.find("did not stop cleanly") != std::string::npos;
  }));
  // Reset, a clean stop, and the next start with another configuration (the cell file
  // changed): held, as the stop spoke for another (review helper-27).
  ASSERT_NO_FATAL_FAILURE(send_reset());
  ASSERT_TRUE(wait_status([](const auto& s) { return s.mode == cg::Mode::kNormal; }));
  EXPECT_EQ(service->terminate(), 0);
  const std::filesystem::path edited = cell_file.parent_path() / "cell_edited.yaml";
  std::filesystem::copy_file(cell_file, edited, std::filesystem::copy_options::overwrite_existing);
  std::ofstream(edited, std::ios::app) << "# edited\n";
  std::vector<std::string> argv_edited = argv;
  argv_edited[3] = edited.string();
  service = std::make_unique<cg::test::ChildProcess>(argv_edited, err);
  ASSERT_TRUE(wait_status([](const auto& s) {
    return s.fault_reason.find("another configuration") != std::string::npos;
  }));
  EXPECT_EQ(service->terminate(), 0);
  service.reset();
  starts.clear();
  for (const auto& j : events())
    if (j["event"] == "start")
      starts.push_back(j);
  ASSERT_EQ(starts.size(), 5u);
  EXPECT_EQ(starts[4]["previous_end"], "stopped");
  EXPECT_EQ(starts[0]["previous_end"], "none");
  EXPECT_EQ(starts[1]["previous_end"], "unclean");
  EXPECT_EQ(starts[1]["previous_last_event"], "mode");
  EXPECT_EQ(starts[2]["previous_end"], "stopped");
  EXPECT_EQ(starts[3]["previous_end"], "unclean");
  EXPECT_EQ(starts[3]["previous_last_event"], "stop");
}

TEST_F(ServeAudit, ASecondMonitorOnTheSameLogIsRefused) {
  ASSERT_TRUE(cg::test::wait_for([&] { return std::filesystem::exists(audit_file); }, 10s));
  const auto r = cg::test::run_command({cg::test::binary_path().string(), "serve", "--config",
                                        cell_file.string(), "--domain", "149", "--audit-log",
                                        audit_file.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("in use by another monitor"), std::string::npos) << r.err;
}

TEST_F(ServeAudit, AFaultWhileAnotherIsLatchedIsRecorded) {
  ASSERT_NO_FATAL_FAILURE(start_moving());
  feeder->send_joints = false;
  ASSERT_TRUE(wait_status([](const auto& st) { return st.mode == cg::Mode::kFaultStop; }));
  feeder->send_joints = true;
  ASSERT_TRUE(wait_status(
      [](const auto& st) { return st.fault_reason.find("fault latched") != std::string::npos; }));
  // The camera stops while the joint states' fault is latched: no mode changes, but it is a
  // fault of its own and the record must hold it (it may be over before anyone resets).
  feeder->send_points = false;
  ASSERT_TRUE(wait_status([](const auto& st) {
    return st.fault_reason.find("human data stale") != std::string::npos;
  }));
  const auto ev = events();
  const std::size_t second = find(ev, 0, [](const auto& j) {
    return j["event"] == "fault" && j["from"] == "fault_stop" && j["to"] == "fault_stop";
  });
  ASSERT_LT(second, ev.size()) << cg::test::read_text(audit_file);
  EXPECT_NE(ev[second]["reason"].get<std::string>().find("human data stale"), std::string::npos)
      << ev[second]["reason"];
}

TEST_F(ServeAudit, AResetIsCreditedToWhoAskedForIt) {
  ASSERT_NO_FATAL_FAILURE(start_moving());
  // A asks for a reset; B, a moment later, publishes false (no reset): the record names A.
  t::Qos qa = cg::topics::kReset.writer_qos(), qb = qa;
  qa.user_data = "tool A";
  qb.user_data = "tool B";
  t::Writer<t::BoolSample> a(*participant, cg::topics::kReset.name, qa);
  t::Writer<t::BoolSample> b(*participant, cg::topics::kReset.name, qb);
  ASSERT_TRUE(cg::test::wait_for(
      [&] { return a.matched_subscribers() > 0 && b.matched_subscribers() > 0; }, 10s));
  ASSERT_TRUE(a.write(t::BoolSample{true}));
  std::this_thread::sleep_for(3ms);
  ASSERT_TRUE(b.write(t::BoolSample{false}));
  std::vector<nlohmann::json> ev;
  std::size_t reset = 0;
  ASSERT_TRUE(cg::test::wait_for(
      [&] {
        ev = events();
        // After the start interlock's reset and the normal it gave.
        const std::size_t normal =
            find(ev, 0, [](const auto& j) { return j["event"] == "mode" && j["to"] == "normal"; });
        reset = find(ev, normal, [](const auto& j) { return j["event"] == "reset"; });
        return reset < ev.size();
      },
      10s));
  EXPECT_EQ(ev[reset]["writer_user_data"], "tool A");
  EXPECT_EQ(ev[reset]["resets"], 1);
  EXPECT_EQ(find(ev, reset + 1, [](const auto& j) { return j["event"] == "reset"; }), ev.size());
}

/// serve with the audit log's file made slow or failing on demand (tests/support/
/// audit_fault_shim.cpp, preloaded): armed while `trigger` exists.
class ServeAuditFaults : public ServeAudit {
 protected:
  virtual const char* shim_mode() = 0;
  std::vector<std::string> serve_argv() override {
    trigger = std::filesystem::path(::testing::TempDir()) / "audit_shim.trigger";
    std::filesystem::remove(trigger);
    const char* asan = std::getenv("ASAN_OPTIONS");
    std::vector<std::string> argv = {
        "/usr/bin/env", std::string("LD_PRELOAD=") + COBOT_GUARD_AUDIT_SHIM,
        std::string("COBOT_SHIM_MODE=") + shim_mode(), "COBOT_SHIM_SUFFIX=audit.jsonl",
        "COBOT_SHIM_TRIGGER=" + trigger.string(),
        // The shim comes before a sanitized binary's runtime in the library list.
        std::string("ASAN_OPTIONS=") + (asan != nullptr ? std::string(asan) + ":" : "") +
            "verify_asan_link_order=0"};
    for (std::string& a : ServeAudit::serve_argv())
      argv.push_back(std::move(a));
    return argv;
  }
  /// Runs to normal, arms the shim, and stops the joint states: the fault's line meets it.
  void arm_and_fault() {
    ASSERT_NO_FATAL_FAILURE(start_moving());
    std::ofstream(trigger) << "armed\n";
    feeder->send_joints = false;
  }
  void TearDown() override {
    ServeAudit::TearDown();
    std::filesystem::remove(trigger);
  }
  std::filesystem::path trigger;
};

class ServeAuditSlowDisk : public ServeAuditFaults {
  const char* shim_mode() override { return "slow_write"; }
};

// Each write of the log takes 300 ms: were the status published before the line is written,
// the kill at the status would find no line. (Fails with the record written after publish().)
TEST_F(ServeAuditSlowDisk, TheEventIsWrittenBeforeTheStatusThatShowsIt) {
  ASSERT_NO_FATAL_FAILURE(arm_and_fault());
  ASSERT_TRUE(wait_status([](const auto& st) { return st.mode == cg::Mode::kFaultStop; }));
  service->kill_hard();
  service.reset();
  bool cut = false;
  const auto ev = events(&cut);
  EXPECT_FALSE(cut);
  EXPECT_LT(find(ev, 0,
                 [](const nlohmann::json& j) {
                   return j["event"] == "fault" && j["from"] != "none" &&
                          j["reason"].get<std::string>().find("joint states stale") !=
                              std::string::npos;
                 }),
            ev.size())
      << cg::test::read_text(audit_file);
}

/// The log's first write (the start line, made after every DDS entity exists and before the
/// first publication) takes 4 s: a window in which the monitor is on the domain but has
/// published nothing.
class ServeAuditSlowStart : public ServeAuditFaults {
 protected:
  const char* shim_mode() override { return "slow_write"; }
  std::vector<std::string> serve_argv() override {
    std::vector<std::string> argv = ServeAuditFaults::serve_argv();
    argv.insert(argv.begin() + 1, "COBOT_SHIM_SLEEP_MS=4000");
    std::ofstream(trigger) << "armed\n";  // from the start
    return argv;
  }
};

// Review helper-27: a reset sent while no monitor ran (typed while it was down) was taken by
// the one that starts next, releasing its start latch before anyone saw its state. Every
// input is valid from the first cycle on, so such a reset would be taken at once.
// (Fails with the service taking resets before its first publication.)
TEST_F(ServeAuditSlowStart, AResetBeforeTheMonitorsFirstStatusIsIgnored) {
  feeder->send_joints = true;
  feeder->send_points = true;
  t::Writer<t::BoolSample> early(*participant, cg::topics::kReset.name,
                                 cg::topics::kReset.writer_qos());
  ASSERT_TRUE(cg::test::wait_for([&] { return early.matched_subscribers() > 0; }, 3s));
  cg::SafetyStatusSample st;
  ASSERT_EQ(status->take_latest(st), 0) << "premise: the monitor has published nothing yet";
  ASSERT_TRUE(early.write(t::BoolSample{true}));
  ASSERT_TRUE(early.wait_for_acks(2'000'000'000));
  ASSERT_EQ(status->take_latest(st), 0) << "premise: the reset came before the first status";
  std::filesystem::remove(trigger);
  ASSERT_TRUE(wait_status(
      [](const auto& s) { return s.fault_reason.find("start interlock") != std::string::npos; },
      15s));
  ASSERT_NO_FATAL_FAILURE(expect_held_for_a_second());
  // A reset sent now, with the state seen, is taken.
  ASSERT_NO_FATAL_FAILURE(send_reset());
  ASSERT_TRUE(wait_status([](const auto& s) { return s.mode == cg::Mode::kNormal; }));
}

class ServeAuditSyncFails : public ServeAuditFaults {
  const char* shim_mode() override { return "eio_sync"; }
};

// The disk refuses to sync (EIO): the record is not kept, so the robot stops for good.
TEST_F(ServeAuditSyncFails, AFailedSyncStopsTheRobotForGood) {
  // The next line (a fault of the joint states) is written, and its sync fails.
  ASSERT_NO_FATAL_FAILURE(arm_and_fault());
  const auto failed = wait_status([](const auto& st) {
    return st.fault_reason.find("fdatasync: Input/output error") != std::string::npos;
  });
  ASSERT_TRUE(failed);
  EXPECT_EQ(failed->mode, cg::Mode::kFaultStop);
  EXPECT_EQ(failed->speed_scaling, 0.0);
  std::filesystem::remove(trigger);  // the disk is well again: the record has a hole anyway
  feeder->send_joints = true;
  ASSERT_NO_FATAL_FAILURE(expect_a_reset_leaves_it_stopped());
}

/// A file system that fills up: serve may write 4096 bytes (ulimit -f 8, in 512-byte blocks;
/// SIGXFSZ ignored, so a write beyond the limit fails with EFBIG as on a full disk).
class ServeAuditFull : public ServeAudit {
 protected:
  std::vector<std::string> serve_argv() override {
    std::vector<std::string> argv = {"/bin/sh", "-c", "trap '' XFSZ; ulimit -f 8; exec \"$@\"",
                                     "sh"};
    for (std::string& a : ServeAudit::serve_argv())
      argv.push_back(std::move(a));
    return argv;
  }
};

TEST_F(ServeAuditFull, ALogThatCannotBeWrittenStopsTheRobotForGood) {
  ASSERT_NO_FATAL_FAILURE(start_moving());
  // Each fault and reset writes three lines of some 400 bytes: the 4096 bytes run out within a
  // few.
  std::optional<cg::SafetyStatusSample> failed;
  for (int round = 0; round < 12 && !failed; ++round) {
    fault_and_reset();
    failed = wait_status(
        [](const auto& st) {
          return st.mode == cg::Mode::kNormal ||
                 st.fault_reason.find("audit log") != std::string::npos;
        },
        10s);
    if (failed && failed->fault_reason.find("audit log") == std::string::npos)
      failed.reset();
  }
  ASSERT_TRUE(failed) << "the log never failed";
  EXPECT_EQ(failed->mode, cg::Mode::kFaultStop);
  EXPECT_EQ(failed->speed_scaling, 0.0);
  EXPECT_NE(failed->fault_reason.find(audit_file.string()), std::string::npos)
      << failed->fault_reason;
  EXPECT_NE(failed->fault_reason.find("File too large"), std::string::npos) << failed->fault_reason;
  // A reset does not clear it, with every other input valid.
  ASSERT_NO_FATAL_FAILURE(expect_a_reset_leaves_it_stopped());
  EXPECT_TRUE(service->running());
  EXPECT_LE(std::filesystem::file_size(audit_file), 4096u);
  // What was written whole parses; `log` says so of a cut last line (exit 1).
  bool cut = false;
  const auto ev = events(&cut);
  ASSERT_FALSE(ev.empty());
  EXPECT_EQ(ev.front()["event"], "start");
  const auto printed =
      cg::test::run_command({cg::test::binary_path().string(), "log", audit_file.string()});
  EXPECT_EQ(printed.exit_code, cut ? 1 : 0) << printed.err;
}

TEST(ServeAuditStart, AMonitorWithoutItsRecordDoesNotStart) {
  const std::filesystem::path cell =
      cg::test::edited_cell("single_camera.yaml", "serve_audit_start", {});
  // Neither a log nor the explicit choice to run without one; both.
  const std::string bin = cg::test::binary_path().string();
  auto r = cg::test::run_command(
      {bin, "serve", "--config", cell.string(), "--domain", std::to_string(kDomain)});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no audit log"), std::string::npos) << r.err;
  r = cg::test::run_command({bin, "serve", "--config", cell.string(), "--domain",
                             std::to_string(kDomain), "--no-audit-log", "--audit-log", "/tmp/x"});
  EXPECT_EQ(r.exit_code, 2);
  for (const char* path : {"/nonexistent-dir-cobot-guard/audit.jsonl", "/dev/full"}) {
    const auto bad =
        cg::test::run_command({cg::test::binary_path().string(), "serve", "--config", cell.string(),
                               "--domain", std::to_string(kDomain), "--audit-log", path});
    EXPECT_EQ(bad.exit_code, 2) << path;
    EXPECT_NE(bad.err.find(std::string("audit log ") + path), std::string::npos) << bad.err;
  }
}

/// serve under a stand-in for systemd: NOTIFY_SOCKET names a datagram socket this test reads,
/// WATCHDOG_USEC asks for the watchdog (1 s, as the bundled unit's WatchdogSec). With the audit
/// log's shim: armed, each write of the log takes 1.5 s, which hangs the safety cycle (it
/// writes the line) while every other thread runs.
class ServeSystemd : public ServeAuditFaults {
 protected:
  static constexpr std::int64_t kWatchdogUs = 1'000'000;
  const char* shim_mode() override { return "slow_write"; }
  std::vector<std::string> serve_argv() override {
    const std::string path = ::testing::TempDir() + "notify.sock";
    ::unlink(path.c_str());
    sock = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, path.c_str(), sizeof addr.sun_path - 1);
    EXPECT_EQ(::bind(sock, reinterpret_cast<const sockaddr*>(&addr), sizeof addr), 0);
    std::vector<std::string> argv = ServeAuditFaults::serve_argv();  // "/usr/bin/env", ...
    argv.insert(argv.begin() + 1,
                {"NOTIFY_SOCKET=" + path, "WATCHDOG_USEC=" + std::to_string(kWatchdogUs),
                 "COBOT_SHIM_SLEEP_MS=1500"});
    return argv;
  }
  void TearDown() override {
    ServeAuditFaults::TearDown();
    if (sock >= 0)
      ::close(sock);
  }
  struct Note {
    std::string text;
    std::int64_t at_ns = 0;  ///< CLOCK_MONOTONIC at reception
  };
  /// The next notification within `timeout`.
  std::optional<Note> next(std::chrono::milliseconds timeout) {
    pollfd p{sock, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(timeout.count())) != 1)
      return std::nullopt;
    char buf[4096];
    const ssize_t n = ::recv(sock, buf, sizeof buf, 0);
    if (n < 0)
      return std::nullopt;
    return Note{std::string(buf, static_cast<std::size_t>(n)), cg::steady_now_ns()};
  }
  /// Every notification for `span`.
  std::vector<Note> notes_for(std::chrono::milliseconds span) {
    std::vector<Note> out;
    const std::int64_t end = cg::steady_now_ns() + span.count() * 1'000'000;
    while (cg::steady_now_ns() < end) {
      const auto left = std::chrono::milliseconds((end - cg::steady_now_ns()) / 1'000'000 + 1);
      if (auto n = next(left))
        out.push_back(*n);
    }
    return out;
  }
  static std::vector<std::int64_t> feeds(const std::vector<Note>& notes) {
    std::vector<std::int64_t> out;
    for (const Note& n : notes)
      if (n.text == "WATCHDOG=1")
        out.push_back(n.at_ns);
    return out;
  }
  int sock = -1;
};

TEST_F(ServeSystemd, ReadyThenTheWatchdogIsFedByTheCycleUntilItStops) {
  // SetUp waited for serve's status: READY=1 came first, with the status line.
  const auto ready = next(5s);
  ASSERT_TRUE(ready);
  EXPECT_EQ(ready->text, "READY=1\nSTATUS=monitoring");
  ASSERT_NO_FATAL_FAILURE(start_moving());
  bool told_normal = false;  // queued while start_moving ran
  for (auto n = next(0ms); n; n = next(0ms))
    told_normal = told_normal || n->text == "STATUS=mode normal";
  EXPECT_TRUE(told_normal) << "the mode goes to systemd's status";
  // Fed at half the period: in 3 s some six feeds, never 1 s (the period) apart.
  const std::vector<Note> notes = notes_for(3s);
  const std::vector<std::int64_t> fed = feeds(notes);
  ASSERT_GE(fed.size(), 4u);
  EXPECT_LE(fed.size(), 8u);
  for (std::size_t i = 1; i < fed.size(); ++i)
    EXPECT_LT(fed[i] - fed[i - 1], kWatchdogUs * 1000) << "feed " << i;
  // The cycle hangs for 1.5 s (it writes the fault's line to a log that takes that long) while
  // DDS's threads and the log's own run on: no feed for longer than the period, so systemd
  // would abort and restart it. A feed from any other thread would go on.
  std::ofstream(trigger) << "armed\n";
  feeder->send_joints = false;
  const std::vector<std::int64_t> hung = feeds(notes_for(3s));
  std::filesystem::remove(trigger);
  ASSERT_FALSE(hung.empty()) << "fed again after the hang";
  std::int64_t gap = hung.front() - fed.back();
  for (std::size_t i = 1; i < hung.size(); ++i)
    gap = std::max(gap, hung[i] - hung[i - 1]);
  EXPECT_GT(gap, kWatchdogUs * 1000) << "the watchdog was fed while the cycle hung";
  // SIGTERM: STOPPING=1 before it exits.
  feeder.reset();
  EXPECT_EQ(service->terminate(), 0);
  service.reset();
  bool stopping = false;
  for (auto n = next(1s); n && !stopping; n = next(1s))
    stopping = n->text == "STOPPING=1";
  EXPECT_TRUE(stopping);
}
