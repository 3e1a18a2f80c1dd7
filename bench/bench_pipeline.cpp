// Perception and distance pipeline benchmarks: panda (its capsules) and one person in an
// organized depth cloud (320 x 240 and 640 x 480) seen by an overhead sensor.
// Per cloud: decode + filters + voxel grid + OctoMap (the service's path) against the way a
// first attempt would do it (octomap insertPointCloud with ray casting). Per joint state:
// both distance channels + SSM against the lower bound (capsule to voxel centres, brute force).
// Counters median_ns / p99_ns are per call (CLOCK_MONOTONIC around each call).

#include <benchmark/benchmark.h>

#include "call_timer.hpp"

#include <octomap/OcTree.h>
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>

#include "config/config.hpp"
#include "core/clock.hpp"
#include "model/dynamics.hpp"
#include "monitor/monitor.hpp"
#include "perception/background.hpp"
#include "perception/cloud_decode.hpp"
#include "perception/geometry.hpp"
#include "perception/human_map.hpp"
#include "perception/human_speed.hpp"
#include "safety/pfl.hpp"
#include "safety/ssm.hpp"
#include "scenario/cell_sim.hpp"
#include "sim/body.hpp"
#include "sim/raycast.hpp"
#include "support/synthetic_cloud.hpp"

namespace cg = cobot_guard;
using Eigen::Vector3d;

namespace {

using cobot_guard::bench::CallTimer;

struct Scene {
  cg::CellConfig cell;
  std::vector<cg::CapsuleB> capsules;
  cg::RobotData data;
};

const Scene& scene() {
  static const Scene s = [] {
    Scene x;
    x.cell =
        cg::load_cell(std::string(COBOT_GUARD_SOURCE_DIR) + "/config/cells/single_camera.yaml");
    x.cell.robot =
        cg::load_robot_model(std::string(COBOT_GUARD_SOURCE_DIR) + "/config/robots/panda.yaml");
    // COBOT_GUARD_BENCH_OCCLUSION=1: the conservative occlusion mode (hidden space behind each
    // human point, 0.4 m deep, counts as occupied).
    if (const char* o = std::getenv("COBOT_GUARD_BENCH_OCCLUSION"); o != nullptr && o[0] == '1') {
      x.cell.perception.occluded_behind_people_occupied = true;
      x.cell.perception.occlusion_depth_m = 0.4;
    }
    const std::vector<double> q = {0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8};
    cg::forward_kinematics(x.cell.robot, x.data, q);
    for (std::size_t i = 0; i < 7; ++i) {
      for (const cg::Capsule& c : x.cell.robot.links[i].capsules) {
        x.capsules.push_back({x.data.X_BL[i + 1] * c.p_LA, x.data.X_BL[i + 1] * c.p_LB, c.radius_m,
                              static_cast<std::uint16_t>(i + 1)});
      }
    }
    return x;
  }();
  return s;
}

void BM_CloudToMap(benchmark::State& state) {
  const cg::PointCloudSample cloud =
      cg::bench::depth_cloud(scene().cell.sensors.at(0), static_cast<int>(state.range(0)),
                             static_cast<int>(state.range(1)), Vector3d(0.7, 0.0, 0.0));
  const Scene& s = scene();
  cg::HumanMap map(s.cell.perception);
  cg::DecodedCloud decoded;
  decoded.p_S.reserve(s.cell.perception.max_points);
  decoded.label.reserve(s.cell.perception.max_points);
  cg::SceneW sw;
  sw.floor_z_m = s.cell.floor_z_m;
  for (const auto& b : s.cell.boxes)
    sw.boxes.emplace_back(b.center_m - b.size_m / 2, b.center_m + b.size_m / 2);
  CallTimer timer;
  cg::MapStats stats;
  for (auto _ : state) {
    timer.time([&] {
      const auto layout = cg::check_cloud_layout(cloud);
      (void)cg::decode_cloud(cloud, layout.layout, 1.0, decoded);
      stats = map.build(decoded, s.cell.sensors[0].X_WS, s.cell.X_WB, sw, s.capsules);
    });
  }
  timer.report(state);
  state.counters["voxels"] = static_cast<double>(stats.voxels);
  state.counters["human_points"] = static_cast<double>(stats.kept);
}

/// The first attempt: octomap's insertPointCloud (ray casting from the sensor) at the same
/// resolution, no filtering at all.
void BM_Baseline_InsertPointCloud(benchmark::State& state) {
  const cg::PointCloudSample cloud =
      cg::bench::depth_cloud(scene().cell.sensors.at(0), static_cast<int>(state.range(0)),
                             static_cast<int>(state.range(1)), Vector3d(0.7, 0.0, 0.0));
  const Scene& s = scene();
  cg::DecodedCloud decoded;
  decoded.p_S.reserve(s.cell.perception.max_points);
  decoded.label.reserve(s.cell.perception.max_points);
  (void)cg::decode_cloud(cloud, cg::check_cloud_layout(cloud).layout, 1.0, decoded);
  const Eigen::Isometry3d X_BS = s.cell.X_WB.inverse() * s.cell.sensors[0].X_WS;
  octomap::Pointcloud pc;
  for (const auto& p : decoded.p_S) {
    const Vector3d b = X_BS * p.cast<double>();
    pc.push_back(static_cast<float>(b.x()), static_cast<float>(b.y()), static_cast<float>(b.z()));
  }
  const Vector3d o = X_BS.translation();
  CallTimer timer;
  for (auto _ : state) {
    octomap::OcTree tree(s.cell.perception.voxel_size_m);
    timer.time([&] {
      tree.insertPointCloud(pc,
                            octomap::point3d(static_cast<float>(o.x()), static_cast<float>(o.y()),
                                             static_cast<float>(o.z())));
    });
    benchmark::DoNotOptimize(tree.size());
  }
  timer.report(state);
}

struct BuiltMap {
  std::unique_ptr<cg::HumanMap> map;
  /// `round_robin_labels`: the person's points labelled 0, 1, ..., 12, 0, ... in turn, so every
  /// body region (and the unknown) is present near every link.
  BuiltMap(int w, int h, bool round_robin_labels = false) {
    const Scene& s = scene();
    map = std::make_unique<cg::HumanMap>(s.cell.perception);
    const cg::PointCloudSample cloud =
        cg::bench::depth_cloud(scene().cell.sensors.at(0), w, h, Vector3d(0.7, 0.0, 0.0));
    cg::DecodedCloud decoded;
    decoded.p_S.reserve(s.cell.perception.max_points);
    decoded.label.reserve(s.cell.perception.max_points);
    (void)cg::decode_cloud(cloud, cg::check_cloud_layout(cloud).layout, 1.0, decoded);
    if (round_robin_labels) {
      for (std::size_t i = 0; i < decoded.label.size(); ++i)
        decoded.label[i] = static_cast<std::uint8_t>(i % 13);
    }
    cg::SceneW sw;
    sw.floor_z_m = s.cell.floor_z_m;
    map->build(decoded, s.cell.sensors[0].X_WS, s.cell.X_WB, sw, s.capsules);
  }
};

void BM_JointStateCycle(benchmark::State& state) {
  BuiltMap built(320, 240);
  const Scene& s = scene();
  CallTimer timer;
  for (auto _ : state) {
    timer.time([&] {
      const cg::MapDistance a = built.map->distance_direct(s.capsules);
      const cg::MapDistance b = built.map->distance_fcl(s.capsules);
      cg::SsmInputs in;
      in.distance_m = std::min(a.distance_m, b.distance_m);
      in.v_R_nominal_m_per_s = 0.5;
      const cg::SsmVerdict v = cg::ssm_scale(s.cell.safety.ssm, in);
      benchmark::DoNotOptimize(v);
    });
  }
  timer.report(state);
  state.counters["voxels"] = static_cast<double>(built.map->voxels().size());
}

/// The per-joint-state cycle exactly as `serve` runs it: monitor_take_joint_state and
/// monitor_evaluate (both channels compared link by link, channel B per capsule and region
/// slot, B(q) factored once, at every pair the point Jacobian, v_R and its bound, the reflected
/// mass, v_rel,max and the law; every other pair that can bind (issue 13); the modes and the
/// scale's rise limit), on the map of one 320 x 240 cloud taken with monitor_take_cloud.
/// Arg 0: the default cell (pure SSM: one slot) or 1: SSM+PFL with every region present near
/// every link (points labelled round robin over the 12 regions and the unknown: 13 pairs per
/// capsule, the worst case). Arg 1: the pairs judged, 0 every pair that can bind (production),
/// 2 each capsule's nearest per slot only (the law before issue 13, side by side). Arg 2: one
/// person (0.85 m ahead) or two (the second 0.9 m to the side). The arm turns joint 1 at 1 rad/s
/// back and forth (stamps 2 ms apart, positions consistent), so forward kinematics, the
/// capsules and the speed towards every voxel are part of the cycle.
/// Runs the closed loop `cycle(CallTimer*)` untimed for 1.2 s on the same clock (the start-up
/// stop's 0.5 s hold, then the scale's rise at 2 per second to where the law holds it), then
/// once per benchmark iteration timed; reports the per-call median and p99.
template <class Cycle>
void warm_up_and_time(benchmark::State& state, Cycle&& cycle) {
  const std::int64_t warm_until = cg::steady_now_ns() + 1'200'000'000;
  while (cg::steady_now_ns() < warm_until)
    cycle(nullptr);
  CallTimer timer;
  for (auto _ : state)
    cycle(&timer);
  timer.report(state);
}

void BM_MonitorCycle(benchmark::State& state) {
  const bool pfl = state.range(0) >= 1;
  cg::CellConfig cell = scene().cell;
  cell.sensors.at(0).width_px = 320;  // the camera of the figures (its reference background too)
  cell.sensors.at(0).height_px = 240;
  if (pfl)
    cell.safety.collaboration = cg::Collaboration::kSsmPfl;
  cg::MonitorModel model(std::move(cell));
  model.pair_search = static_cast<cg::PairSearch>(state.range(1));
  cg::MonitorData data(model);
  std::vector<Vector3d> people{Vector3d(0.85, 0.0, 0.0)};
  if (state.range(2) >= 2)
    people.emplace_back(0.1, -0.9, 0.0);
  cg::PointCloudSample cloud = cg::bench::depth_cloud(model.cell, 0, people);
  if (pfl) {
    for (std::size_t i = 0; i * cloud.point_step < cloud.data.size(); ++i)
      cloud.data[i * cloud.point_step + 12] = static_cast<std::uint8_t>(i % 13);
  }
  const std::size_t n = model.cell.robot.dof();
  cg::JointStateSample js;
  js.name_count = js.position_count = js.velocity_count = n;
  const std::vector<double> q0 = {0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8};
  constexpr double kQd1 = 1.0;               // rad/s
  constexpr std::int64_t kStep = 2'000'000;  // ns between joint-state stamps
  for (std::size_t i = 0; i < n; ++i) {
    js.name[i] = model.cell.robot.joints[i].name;
    js.position[i] = q0[i];
    js.velocity[i] = i == 0 ? kQd1 : 0.0;
  }
  std::int64_t stamp = 1'000'000'000;
  js.stamp_ns = stamp;
  const std::int64_t t = cg::steady_now_ns();
  cg::monitor_take_joint_state(model, data, js, t, js.stamp_ns);  // arrived as stamped
  cg::monitor_take_cloud(model, data, cloud, t, cloud.stamp_ns);
  cg::monitor_refresh(model, data, t);
  (void)cg::monitor_evaluate(model, data, {t, nullptr});
  if (!data.health.human_points[0].valid) {
    state.SkipWithError(data.health.human_points[0].error);
    return;
  }
  // The arm obeys the scale (no lag): it turns joint 1 at the last published scale times
  // 1 rad/s, back and forth by 100 steps, stamps 2 ms apart and positions consistent. The map is
  // kept fresh, 10 ms old as at 30 Hz on average (its reception moved along outside the timed
  // call); the clock is the service's own, read at the cycle's start as the service does.
  double sign = 1.0;
  std::size_t k = 0, pairs_judged = 0, stopped = 0, cycles = 0;
  double scale_sum = 0.0;
  const auto cycle = [&](CallTimer* timer) {
    if (++k % 100 == 0)
      sign = -sign;
    const double qd1 = sign * kQd1 * data.status.speed_scaling;
    js.position[0] += qd1 * 2e-3;
    js.velocity[0] = qd1;
    stamp += kStep;
    js.stamp_ns = stamp;
    data.health.human_points[0].taken_ns = cg::steady_now_ns() - 10'000'000;
    const auto run = [&] {
      const std::int64_t now = cg::steady_now_ns();
      cg::monitor_take_joint_state(model, data, js, now, js.stamp_ns);
      benchmark::DoNotOptimize(cg::monitor_evaluate(model, data, {now, &cg::steady_now_ns}));
    };
    if (timer == nullptr) {
      run();
      return;
    }
    timer->time(run);
    ++cycles;
    pairs_judged += data.pairs_judged;
    scale_sum += data.status.speed_scaling;
    stopped +=
        data.status.mode == cg::Mode::kProtectiveStop || data.status.mode == cg::Mode::kFaultStop;
  };
  warm_up_and_time(state, cycle);
  if (!std::isfinite(data.status.min_distance_m))
    state.SkipWithError(("the cycle did not reach the law: " + data.status.fault_reason).c_str());
  state.counters["voxels"] = static_cast<double>(data.map.voxels().size());
  state.counters["nearest_pairs"] =
      static_cast<double>(std::count_if(data.region_pairs.begin(), data.region_pairs.end(),
                                        [](const cg::MapDistance& p) { return p.valid; }));
  const double c = cycles > 0 ? static_cast<double>(cycles) : 1.0;
  state.counters["farther_pairs_judged"] = static_cast<double>(pairs_judged) / c;
  state.counters["stopped"] = static_cast<double>(stopped) / c;
  state.counters["mean_scale"] = scale_sum / c;
}

void BM_DirectChannelOnly(benchmark::State& state) {
  BuiltMap built(320, 240);
  CallTimer timer;
  for (auto _ : state) {
    timer.time([&] { benchmark::DoNotOptimize(built.map->distance_direct(scene().capsules)); });
  }
  timer.report(state);
}

void BM_FclChannelOnly(benchmark::State& state) {
  BuiltMap built(320, 240);
  CallTimer timer;
  for (auto _ : state) {
    timer.time([&] { benchmark::DoNotOptimize(built.map->distance_fcl(scene().capsules)); });
  }
  timer.report(state);
}

/// What PFL adds to the joint-state cycle: the reflected mass at the closest point (B(q), the
/// point Jacobian, a Cholesky solve), v_rel,max of the region and the combined SSM+PFL law
/// instead of the plain one.
void BM_PflTerms(benchmark::State& state) {
  const Scene& s = scene();
  cg::DynamicsData dyn;
  const cg::BodyRegion& hand = s.cell.safety.body_regions.at(9);
  const Vector3d p_B = s.data.X_BL[7].translation();
  const Vector3d u = Vector3d(1, 1, 0).normalized();
  CallTimer timer;
  for (auto _ : state) {
    timer.time([&] {
      const double m_R = cg::reflected_mass(s.cell.robot, s.data, dyn, 7, p_B, u);
      cg::SsmInputs in;
      in.distance_m = 0.4;
      in.v_R_nominal_m_per_s = 0.5;
      in.v_allowed_m_per_s = cg::max_relative_speed(hand, m_R);
      benchmark::DoNotOptimize(cg::ssm_scale(s.cell.safety.ssm, in));
    });
  }
  timer.report(state);
}

/// Lower bound: capsule axis to voxel centres, brute force, nothing else.
void BM_LowerBound_CentreDistance(benchmark::State& state) {
  BuiltMap built(320, 240);
  CallTimer timer;
  for (auto _ : state) {
    timer.time([&] {
      double best = 1e9;
      for (const cg::CapsuleB& c : scene().capsules) {
        for (const cg::Voxel& v : built.map->voxels()) {
          best = std::min(best, (v.c_B - cg::closest_on_segment(c.a, c.b, v.c_B)).norm());
        }
      }
      benchmark::DoNotOptimize(best);
    });
  }
  timer.report(state);
}

/// Measured human speed (cells with human_speed_source: measured), once per cloud: a frame
/// added and the fit over 6 frames of the 320 x 240 person's map against panda's capsules.
void BM_HumanSpeedPerCloud(benchmark::State& state) {
  BuiltMap built(320, 240);
  cg::HumanSpeedTracker tracker({6, 2.0, 0.2, scene().cell.perception.voxel_size_m}, 20000);
  std::int64_t t = 0;
  for (int k = 0; k < 6; ++k)
    tracker.add_frame(t += 33'333'333, built.map->voxels());
  CallTimer timer;
  for (auto _ : state) {
    timer.time([&] {
      tracker.add_frame(t += 33'333'333, built.map->voxels());
      benchmark::DoNotOptimize(tracker.estimate(scene().capsules));
    });
  }
  timer.report(state);
}

/// Issue 14: the bundled two-camera cell (config/cells/default.yaml, its UR5e) with both
/// cameras at 320 x 240, a person seen by both, every frame distinct (a frame equal to one of
/// the camera's last 64 is ignored as frozen: each is the camera's base frame wobbled anew,
/// untimed); `background`: false is `background: none`; `unseen`: unseen space possibly
/// occupied (issue 15; every face open but the floor, 30 litres, 0.03 m) instead of free.
/// `cell_file` (from the source tree) instead of the default cell: that cell's own unseen space.
struct TwoCameraCell {
  TwoCameraCell(bool background, const Vector3d& person, bool unseen = false,
                const char* cell_file = "config/cells/default.yaml")
      : model([&] {
          cg::CellConfig cell =
              cg::load_cell(std::string(COBOT_GUARD_SOURCE_DIR) + "/" + cell_file);
          for (cg::SensorConfig& c : cell.sensors) {
            c.width_px = 320;
            c.height_px = 240;
            c.background_check = background;
          }
          if (unseen && !cell.perception.unseen_possibly_occupied) {
            cg::PerceptionParams& p = cell.perception;
            p.unseen_possibly_occupied = true;
            p.open_face = {true, true, true, true, false, true};
            p.min_person_volume_m3 = 0.03;
            p.unseen_depth_margin_m = 0.03;
          }
          return cell;
        }()),
        data(model) {
    for (std::size_t c = 0; c < 2; ++c) {
      base[c] = cg::bench::depth_cloud(model.cell, c, std::vector<Vector3d>{person});
    }
    const std::vector<double> q0 = {0.0, -1.2, 1.5, -1.9, -1.57, 0.0};
    js.name_count = js.position_count = js.velocity_count = q0.size();
    for (std::size_t i = 0; i < q0.size(); ++i) {
      js.name[i] = model.cell.robot.joints[i].name;
      js.position[i] = q0[i];
    }
  }
  /// The next frame's joint state taken, both stamped `now` (the monitor's clock, as arrived
  /// when stamped); the cloud, of camera `camera()`, for the caller to take. The cameras take
  /// turns.
  cg::PointCloudSample& next(std::int64_t now) {
    const std::size_t k = count++;
    stamp = now;
    take_joint_state(now);
    frame = cg::bench::fresh_frame(base[k % 2], static_cast<int>(k / 2));
    frame.stamp_ns = stamp;
    return frame;
  }
  /// The joint state stamped `now`, joint 1 moved on at its velocity since the last stamp (its
  /// position and velocity agree, as the monitor checks), taken.
  void take_joint_state(std::int64_t now) {
    if (js.stamp_ns > 0)
      js.position[0] += js.velocity[0] * 1e-9 * static_cast<double>(now - js.stamp_ns);
    js.stamp_ns = now;
    cg::monitor_take_joint_state(model, data, js, now, now);
  }
  const cg::MonitorModel model;
  cg::MonitorData data;
  std::array<cg::PointCloudSample, 2> base;
  cg::PointCloudSample frame;  ///< the latest handed out
  cg::JointStateSample js;
  std::int64_t stamp = 0;
  std::size_t count = 0;  ///< frames handed out
  [[nodiscard]] std::size_t camera() const noexcept { return count % 2; }
};

/// Per frame as the service takes one (monitor_take_cloud: stamp, frozen-frame fingerprint,
/// layout, the reference background, decoding, filters, that camera's part of the fused map),
/// frames alternating between the cameras, each at 30 Hz on a simulated clock (the unseen set
/// grows by the time between frames, not by how long the benchmark takes). range(0) = 0:
/// without the background check; 2: with it and unseen space possibly occupied (the set's
/// update and its voxels into the map); 3: the same in bench/cells/two_corners.yaml, whose two
/// cameras see 91 % of the volume, the set emptied by the operator's reset after 1 s and
/// grown back for 3 s before the timing (into the person's, the table's and the arm's shadows
/// and the walls' bands): the realistic scene of issue 15's numbers.
void BM_TwoCamerasPerFrame(benchmark::State& state) {
  const bool corners = state.range(0) == 3;
  TwoCameraCell cell(state.range(0) != 0, Vector3d(0.85, 0.0, 0.0), state.range(0) >= 2,
                     corners ? "bench/cells/two_corners.yaml" : "config/cells/default.yaml");
  CallTimer timer;
  std::size_t k = 0;
  std::int64_t now = 1'000'000'000;
  if (corners) {
    const auto frames = [&](int n) {
      for (int i = 0; i < n; ++i) {
        now += 16'666'667;
        const std::size_t c = cell.camera();
        cg::monitor_take_cloud(cell.model, cell.data, c, cell.next(now), now, now);
      }
    };
    frames(60);
    if (!cell.data.unseen->confirm_clear()) {
      state.SkipWithError("the reset was not taken as the all-clear");
      return;
    }
    frames(180);
  }
  for (auto _ : state) {
    state.PauseTiming();
    const std::size_t c = cell.camera();
    now += 16'666'667;  // two cameras at 30 Hz, in turn
    const cg::PointCloudSample& cloud = cell.next(now);
    state.ResumeTiming();
    timer.time([&] { cg::monitor_take_cloud(cell.model, cell.data, c, cloud, now, now); });
    if (!cell.data.health.human_points[c].valid) {
      state.SkipWithError(cell.data.health.human_points[c].error);
      return;
    }
  }
  timer.report(state);
  state.counters["voxels"] = static_cast<double>(cell.data.map.voxels().size());
  state.counters["unseen_voxels"] =
      static_cast<double>(cell.data.map.voxels().size() - cell.data.map.observed_voxels().size());
  state.counters["possibly_occupied"] = static_cast<double>(cell.data.unseen_stats.possible);
}

/// The unseen-space update alone (perception/unseen_space.hpp), per frame of the default
/// cell's two cameras at 320 x 240 taking turns, the person of BM_TwoCamerasPerFrame in view,
/// the robot at rest: growth, evidence, the robot's body, pockets, the set's surface.
void BM_UnseenUpdate(benchmark::State& state) {
  TwoCameraCell cell(true, Vector3d(0.85, 0.0, 0.0), true);
  std::array<std::vector<float>, 2> depth;
  std::array<cg::PointCloudSample, 2> frames;
  for (std::size_t c = 0; c < 2; ++c) {
    frames[c] = cell.next(cg::steady_now_ns());
    const auto layout = cg::check_cloud_layout(frames[c]);
    depth[c].resize(static_cast<std::size_t>(320 * 240));
    (void)cg::depth_image(cell.model.backgrounds.at(c), frames[c], layout.layout, depth[c]);
  }
  cg::UnseenSpace& u = *cell.data.unseen;
  std::int64_t t = 1'000'000'000;
  std::size_t k = 0;
  const auto step = [&](CallTimer* timer) {
    const std::size_t c = k++ % 2;
    t += 16'666'667;  // two cameras at 30 Hz, in turn
    const auto run = [&] {
      cell.data.unseen_stats =
          u.update(c, depth[c], t, t, cell.data.capsules, cell.data.map.observed_voxels());
    };
    if (timer)
      timer->time(run);
    else
      run();
  };
  warm_up_and_time(state, step);
  state.counters["possibly_occupied"] = static_cast<double>(cell.data.unseen_stats.possible);
  state.counters["surface"] = static_cast<double>(cell.data.unseen_stats.surface);
  state.counters["tested"] = static_cast<double>(cell.data.unseen_stats.tested);
}

/// The per-joint-state cycle with unseen space possibly occupied, on a simulated clock (a
/// joint state every 2 ms, a frame of one camera or the other every 17 cycles, untimed): the
/// default cell's robot at rest and held (the unseen space reaches it), the law over every
/// voxel of the map, seen and possibly occupied.
void BM_UnseenJointStateCycle(benchmark::State& state) {
  TwoCameraCell cell(true, Vector3d(0.0, 0.9, 0.0), true);
  std::int64_t t = 1'000'000'000;
  std::size_t k = 0;
  const auto take_frame = [&] {
    const std::size_t c = cell.camera();
    const cg::PointCloudSample& cloud = cell.next(t);
    cg::monitor_take_cloud(cell.model, cell.data, c, cloud, t, t);
  };
  take_frame();
  take_frame();
  const auto cycle = [&](CallTimer* timer) {
    t += 2'000'000;
    if (++k % 17 == 0)
      take_frame();
    const auto run = [&] {
      cell.take_joint_state(t);
      cg::monitor_refresh(cell.model, cell.data, t);
      benchmark::DoNotOptimize(cg::monitor_evaluate(cell.model, cell.data, {t, nullptr}));
    };
    if (timer)
      timer->time(run);
    else
      run();
  };
  warm_up_and_time(state, cycle);
  if (!std::isfinite(cell.data.status.min_distance_m))
    state.SkipWithError(("no distance: " + cell.data.status.fault_reason).c_str());
  state.counters["voxels"] = static_cast<double>(cell.data.map.voxels().size());
  state.counters["distance_m"] = cell.data.status.min_distance_m;
  state.counters["scale"] = cell.data.status.speed_scaling;
}

/// The per-joint-state cycle on the fused map of both cameras, a person at (0, 1.3) seen by
/// both, joint 1 turning at 1 rad/s times the published scale, a frame of one camera or the
/// other taken (untimed) every 8 cycles, each stamped when taken.
void BM_TwoCamerasJointStateCycle(benchmark::State& state) {
  TwoCameraCell cell(true, Vector3d(0.0, 0.9, 0.0));
  const auto take_frame = [&cell] {
    const std::int64_t now = cg::steady_now_ns();
    const std::size_t c = cell.camera();
    const cg::PointCloudSample& cloud = cell.next(now);
    cg::monitor_take_cloud(cell.model, cell.data, c, cloud, now, now);
  };
  take_frame();
  take_frame();
  cg::monitor_refresh(cell.model, cell.data, cg::steady_now_ns());
  cg::JointStateSample& js = cell.js;
  double sign = 1.0;
  std::size_t k = 0;
  const auto cycle = [&](CallTimer* timer) {
    if (++k % 100 == 0)
      sign = -sign;
    const double qd1 = sign * cell.data.status.speed_scaling;
    if (k % 8 == 0)  // a camera's frame every 8 cycles, untimed, the cameras in turn
      take_frame();
    const auto run = [&] {
      const std::int64_t now = cg::steady_now_ns();
      cell.take_joint_state(now);
      benchmark::DoNotOptimize(
          cg::monitor_evaluate(cell.model, cell.data, {now, &cg::steady_now_ns}));
    };
    if (timer)
      timer->time(run);
    else
      run();
    js.velocity[0] = qd1;  // from this stamp on the arm turns at the scale just published
  };
  warm_up_and_time(state, cycle);
  if (!std::isfinite(cell.data.status.min_distance_m) ||
      cell.data.status.mode == cg::Mode::kFaultStop)
    state.SkipWithError(
        ("the cycle did not reach the law: " + cell.data.status.fault_reason).c_str());
  state.counters["voxels"] = static_cast<double>(cell.data.map.voxels().size());
  state.counters["scale"] = cell.data.status.speed_scaling;
  state.counters["distance_m"] = cell.data.status.min_distance_m;
  state.counters["mode"] = static_cast<double>(cell.data.status.mode);
  state.counters["v_H"] = cell.data.status.human_speed_m_per_s;
  state.counters["protective_m"] = cell.data.status.protective_distance_m;
}

/// The reference background check alone, per 320 x 240 frame of the default cell's overhead
/// camera (layout checked outside), the person of BM_TwoCamerasPerFrame in view.
void BM_BackgroundCheck(benchmark::State& state) {
  cg::CellConfig cell =
      cg::load_cell(std::string(COBOT_GUARD_SOURCE_DIR) + "/config/cells/default.yaml");
  cell.sensors.at(0).width_px = 320;
  cell.sensors.at(0).height_px = 240;
  const cg::MonitorModel model(std::move(cell));
  const cg::BackgroundModel& bg = model.backgrounds.at(0);
  const cg::PointCloudSample cloud =
      cg::bench::depth_cloud(model.cell, 0, std::vector<Vector3d>{Vector3d(0.85, 0.0, 0.0)});
  const auto layout = cg::check_cloud_layout(cloud);
  std::vector<std::uint16_t> scratch(bg.tile_expected.size());
  CallTimer timer;
  cg::BackgroundCheck result;
  for (auto _ : state)
    timer.time([&] { result = cg::check_background(bg, cloud, layout.layout, scratch); });
  if (!result.ok)
    state.SkipWithError(result.error);
  timer.report(state);
  state.counters["mismatched"] = static_cast<double>(result.mismatched);
}

/// The cell simulator's depth sensor: two people, the robot's capsules, the table, the floor.
void BM_SimRenderDepth(benchmark::State& state) {
  const Scene& s = scene();
  cg::sim::SensorModel sensor = cg::simulated_sensor(s.cell.sensors.at(0), true);
  sensor.width_px = static_cast<int>(state.range(0));
  sensor.height_px = static_cast<int>(state.range(1));
  cg::sim::SceneGeometry geometry = cg::simulated_scene(s.cell);
  for (const Vector3d xy : {Vector3d(0.9, 0.3, 0), Vector3d(-0.8, -0.9, 0)}) {
    cg::sim::BodyPose pose;
    pose.xy_m = xy.head<2>();
    const cg::sim::Body body = cg::sim::body_capsules(pose);
    geometry.capsules.insert(geometry.capsules.end(), body.begin(), body.end());
  }
  for (const cg::CapsuleB& cap : s.capsules) {
    geometry.capsules.push_back({s.cell.X_WB * cap.a, s.cell.X_WB * cap.b, cap.radius_m, 0});
  }
  std::mt19937 rng(3);
  cg::PointCloudSample cloud;
  CallTimer timer;
  for (auto _ : state) {
    timer.time([&] { cg::sim::render_depth(sensor, geometry, rng, 0, cloud); });
    benchmark::DoNotOptimize(cloud.data.data());
  }
  timer.report(state);
}

}  // namespace

BENCHMARK(BM_SimRenderDepth)->Args({320, 240})->Args({640, 480})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CloudToMap)->Args({320, 240})->Args({640, 480})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Baseline_InsertPointCloud)
    ->Args({320, 240})
    ->Args({640, 480})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_JointStateCycle)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MonitorCycle)
    ->Args({0, 0, 1})
    ->Args({0, 2, 1})
    ->Args({0, 0, 2})
    ->Args({0, 2, 2})
    ->Args({1, 0, 2})
    ->Args({1, 2, 2})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DirectChannelOnly)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FclChannelOnly)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PflTerms)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_HumanSpeedPerCloud)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_LowerBound_CentreDistance)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TwoCamerasPerFrame)->Arg(1)->Arg(0)->Arg(2)->Arg(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_UnseenUpdate)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_UnseenJointStateCycle)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BackgroundCheck)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TwoCamerasJointStateCycle)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
