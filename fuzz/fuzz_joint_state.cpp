// libFuzzer target (issue 17): the joint-state validation and the monitor's taking of joint
// states (counts beyond the model's and the wire's, names, non-finite values, limits, stamps
// that repeat, run back or lie ahead, the velocity cross-check), each followed by the law on the
// bundled default cell with a person in view of both cameras, under ASan and UBSan
// (scripts/fuzz.sh). Oracle, checked after every sample the law evaluates:
//  - the scale is finite and in [0, 1];
//  - a sample validate_joint_state refuses (called here apart from the monitor) gives scale 0.
// Input: records of 8 bytes plus values:
//   [0] name count (mod 19: up to 16, the wire's cap, and beyond), [1] position count,
//   [2] velocity count (mod 19 each), [3] names: bit i set = joint i gets a garbage name,
//   [4..5] stamp step (i16 LE, 0.1 ms units, may run back), [6] arrival step (0.1 ms units),
//   [7] value form: bit 0 raw doubles (8 bytes each, any bits), else 2 bytes each mapped to
//   [-4, 4]; bit 1 the stamp lies 1 s ahead; bit 2 the law evaluates after this sample (it
//   always does after a refused one);
//   then the positions' values, then the velocities'.

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "config/config.hpp"
#include "fuzz_input.hpp"
#include "monitor/monitor.hpp"
#include "safety/input_health.hpp"
#include "support/synthetic_cloud.hpp"

namespace cg = cobot_guard;

namespace {

struct Fixture {
  cg::MonitorModel model;
  std::vector<cg::PointCloudSample> clouds;
  explicit Fixture(cg::CellConfig cell) : model(std::move(cell)) {
    for (std::size_t s = 0; s < model.cell.sensors.size(); ++s)
      clouds.push_back(cg::bench::depth_cloud(model.cell, s, {Eigen::Vector3d(1.0, 0.6, 0.0)}));
  }
};

Fixture& fixture() {
  static Fixture f = [] {
    cg::CellConfig cell = cg::load_cell(COBOT_GUARD_SOURCE_DIR "/config/cells/default.yaml");
    // Cameras of 40 x 30 pixels (their backgrounds computed for it) and buffers to match: a
    // small MonitorData per input and a fast map, the law the same.
    for (cg::SensorConfig& sensor : cell.sensors) {
      sensor.width_px = 40;
      sensor.height_px = 30;
    }
    cell.perception.max_points = 2000;
    return Fixture(std::move(cell));
  }();
  return f;
}

[[noreturn]] void fail(const char* what, double scale) {
  std::fprintf(stderr, "fuzz_joint_state: %s (scale %g)\n", what, scale);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* d, std::size_t n) {
  Fixture& f = fixture();
  const cg::RobotModel& robot = f.model.cell.robot;
  const std::size_t dof = robot.dof();
  cg::MonitorData data(f.model);
  std::int64_t now = 1'000'000'000, stamp = now;
  int frame = 0;
  std::int64_t last_frame = now - 1'000'000'000;
  std::array<double, cg::kMaxJoints> q{}, qd{};
  std::size_t at = 0;
  for (int record = 0; record < 32 && at + 8 <= n; ++record) {
    const std::uint8_t* r = d + at;
    at += 8;
    cg::JointStateSample s;
    s.name_count = r[0] % 19;
    s.position_count = r[1] % 19;
    s.velocity_count = r[2] % 19;
    std::int16_t step;
    std::memcpy(&step, r + 4, 2);
    stamp += static_cast<std::int64_t>(step) * 100'000;
    now += static_cast<std::int64_t>(r[6]) * 100'000;
    s.stamp_ns = (r[7] & 2) != 0 ? now + 1'000'000'000 : stamp;
    for (std::size_t i = 0; i < std::min(s.name_count, cg::kMaxJoints); ++i) {
      if (i < dof && (r[3] & (1u << (i % 8))) == 0)
        s.name[i] = robot.joints[i].name;
      else
        s.name[i] = std::string("j") + std::to_string(r[3] ^ i);
    }
    const bool raw = (r[7] & 1) != 0;
    const auto value = [&](double& out) {
      (void)cg::fuzz::take_value(d, n, at, raw, -4.0, 4.0, out);
    };
    for (std::size_t i = 0; i < std::min(s.position_count, cg::kMaxJoints); ++i)
      value(s.position[i]);
    for (std::size_t i = 0; i < std::min(s.velocity_count, cg::kMaxJoints); ++i)
      value(s.velocity[i]);
    // Both cameras' frames, fresh every 33 ms of arrival time, so that the law runs on a person.
    if (now - last_frame >= 33'000'000) {
      last_frame = now;
      ++frame;
      for (std::size_t c = 0; c < f.clouds.size(); ++c) {
        cg::PointCloudSample cloud = cg::bench::fresh_frame(f.clouds[c], frame);
        cloud.stamp_ns = now;
        cg::monitor_take_cloud(f.model, data, c, cloud, now, now);
      }
    }
    const cg::JointStateCheck check =
        cg::validate_joint_state(robot, s, std::span(q.data(), dof), std::span(qd.data(), dof));
    cg::monitor_take_joint_state(f.model, data, s, now, now);
    cg::monitor_refresh(f.model, data, now);
    // The law costs most of an input's time: it runs on every refused sample (the oracle's
    // case) and on the records that ask for it.
    if (check.fault == cg::JointStateFault::kNone && (r[7] & 4) == 0)
      continue;
    const cg::MonitorOutput out = cg::monitor_evaluate(f.model, data, {now, nullptr});
    if (!(out.speed_scaling >= 0.0 && out.speed_scaling <= 1.0))
      fail("scale outside [0, 1] or not finite", out.speed_scaling);
    if (check.fault != cg::JointStateFault::kNone && out.speed_scaling != 0.0)
      fail("a refused joint state left the robot moving", out.speed_scaling);
  }
  return 0;
}
