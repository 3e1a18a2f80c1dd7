// End-to-end latency over real DDS: from publishing a /human/points cloud to the first
// /safety/speed_scaling-carrying /safety/status computed from it, with the monitor (Service)
// running in a child process (forked before any DDS entity exists), joint states at 500 Hz
// from this one. panda, one person in a 320 x 240 cloud (1.2 MB) that alternates between two
// positions so each status can be matched to its cloud by its distance.
//
// Usage: e2e_latency [samples=200] [width=320] [height=240] [KEYSTORE]
//
// With KEYSTORE (`cobot-guard security init KEYSTORE --config config/cells/single_camera.yaml
// --domain 91`), DDS Security is on: the monitor runs as role monitor, this process as the
// simulated cell, every cloud encrypted on the wire. The monitor is in another process so
// that the samples cross the network stack (within one process Cyclone hands them over
// directly, neither serialized nor encrypted).

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "config/config.hpp"
#include "core/clock.hpp"
#include "service/service.hpp"
#include "support/synthetic_cloud.hpp"
#include "transport/security.hpp"
#include "transport/topics.hpp"
#include "transport/transport.hpp"

namespace cg = cobot_guard;
namespace t = cobot_guard::transport;

int main(int argc, char** argv) {
  const int samples = argc > 1 ? std::atoi(argv[1]) : 200;
  const int w = argc > 2 ? std::atoi(argv[2]) : 320;
  const int h = argc > 3 ? std::atoi(argv[3]) : 240;
  const std::string src = COBOT_GUARD_SOURCE_DIR;
  cg::CellConfig cell = cg::load_cell(src + "/config/cells/single_camera.yaml");
  cell.robot = cg::load_robot_model(src + "/config/robots/panda.yaml");
  cell.sensors.at(0).width_px = w;  // its reference background at that resolution too
  cell.sensors.at(0).height_px = h;
  const std::string keystore = argc > 4 ? argv[4] : "";
  cg::ServiceOptions options;
  options.domain = 91;
  options.dds_config = src + "/config/cyclonedds.xml";
  if (!keystore.empty())
    options.enclave = t::enclave_of(keystore, "monitor");
  const pid_t child = ::fork();
  if (child < 0) {
    std::perror("e2e_latency: fork");
    return 1;
  }
  if (child == 0) {  // the monitor, until SIGTERM
    static std::atomic<bool> stop{false};
    struct sigaction sa {};
    sa.sa_handler = [](int) { stop = true; };
    sigaction(SIGTERM, &sa, nullptr);
    try {
      cg::Service service(cell, options);
      service.run(stop);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "e2e_latency: monitor: %s\n", e.what());
      ::_exit(1);
    }
    ::_exit(0);
  }
  // The monitor's CPU time (user + system) once it ended: the per-cloud cost of decoding (and,
  // with security, decrypting and checking) besides the monitor's own work.
  double monitor_cpu_s = 0.0;
  const auto end_monitor = [child, &monitor_cpu_s] {
    ::kill(child, SIGTERM);
    int st = 0;
    rusage use{};
    ::wait4(child, &st, 0, &use);
    monitor_cpu_s = static_cast<double>(use.ru_utime.tv_sec + use.ru_stime.tv_sec) +
                    1e-6 * static_cast<double>(use.ru_utime.tv_usec + use.ru_stime.tv_usec);
  };

  t::Participant p(
      options.domain, options.dds_config,
      keystore.empty() ? std::filesystem::path{} : t::enclave_of(keystore, "simulated_cell"));
  namespace topics = cg::topics;
  t::Writer<cg::JointStateSample> joints(p, topics::kJointStates.name,
                                         topics::kJointStates.writer_qos());
  t::Writer<cg::PointCloudSample> points(p, topics::kHumanPoints.name,
                                         topics::kHumanPoints.writer_qos());
  t::Reader<cg::SafetyStatusSample> status(p, topics::kStatus.name, topics::kStatus.reader_qos());
  std::atomic<bool> feeding{true};
  std::thread feeder([&] {
    cg::JointStateSample js;
    js.name_count = js.position_count = js.velocity_count = 7;
    const double q[7] = {0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8};
    for (std::size_t i = 0; i < 7; ++i) {
      js.name[i] = cell.robot.joints[i].name;
      js.position[i] = q[i];
    }
    while (feeding) {
      js.stamp_ns = cg::wall_now_ns();
      (void)joints.write(js);
      std::this_thread::sleep_for(std::chrono::microseconds(2000));
    }
  });
  const cg::PointCloudSample near = cg::bench::depth_cloud(cell, 0, Eigen::Vector3d(0.7, 0.0, 0.0));
  const cg::PointCloudSample far = cg::bench::depth_cloud(cell, 0, Eigen::Vector3d(1.7, 0.0, 0.0));
  // Like a real camera's, no frame is bit-identical to any of the last few (the monitor takes
  // repeated frames for a frozen camera): the first finite point moves by n um.
  int sent = 0;
  // Stamped when sent (the monitor ages a cloud by its stamp too).
  const auto fresh = [&sent](cg::PointCloudSample c) {
    c.stamp_ns = cg::wall_now_ns();
    for (std::size_t i = 0; i + 4 <= c.data.size(); i += c.point_step) {
      float x;
      std::memcpy(&x, c.data.data() + i, 4);
      if (std::isfinite(x)) {
        x += 1e-6f * static_cast<float>(++sent % 4093);
        std::memcpy(c.data.data() + i, &x, 4);
        break;
      }
    }
    return c;
  };
  // Wait for matches and a first healthy status.
  cg::SafetyStatusSample s;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < deadline) {
    (void)points.write(fresh(far));
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (status.take_latest(s) > 0 && std::isfinite(s.min_distance_m))
      break;
  }
  if (!std::isfinite(s.min_distance_m)) {
    std::fprintf(stderr, "e2e_latency: the monitor never reported a distance (mode %s: %s)\n",
                 cg::mode_name(s.mode), s.fault_reason.c_str());
    feeding = false;
    feeder.join();
    end_monitor();
    return 1;
  }
  const double d_far = s.min_distance_m;
  std::vector<double> lat_ms;
  for (int k = 0; k < samples; ++k) {
    const bool use_near = k % 2 == 0;
    cg::PointCloudSample frame = fresh(use_near ? near : far);
    while (status.take_latest(s) > 0) {
    }
    const std::int64_t t0 = cg::steady_now_ns();
    frame.stamp_ns = cg::wall_now_ns();
    (void)points.write(frame);
    bool got = false;
    while (cg::steady_now_ns() - t0 < 2'000'000'000) {
      if (status.take_latest(s) > 0 && std::isfinite(s.min_distance_m) &&
          (use_near ? s.min_distance_m < d_far - 0.2 : std::abs(s.min_distance_m - d_far) < 0.05)) {
        got = true;
        break;
      }
      std::this_thread::yield();
    }
    if (got)
      lat_ms.push_back(static_cast<double>(cg::steady_now_ns() - t0) * 1e-6);
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
  }
  feeding = false;
  feeder.join();
  end_monitor();
  if (lat_ms.empty()) {
    std::fprintf(stderr, "e2e_latency: no status matched a cloud\n");
    return 1;
  }
  std::sort(lat_ms.begin(), lat_ms.end());
  rusage self{};
  ::getrusage(RUSAGE_SELF, &self);
  const double self_cpu_s =
      static_cast<double>(self.ru_utime.tv_sec + self.ru_stime.tv_sec) +
      1e-6 * static_cast<double>(self.ru_utime.tv_usec + self.ru_stime.tv_usec);
  std::printf(
      "e2e_latency %dx%d cloud (%zu bytes), DDS Security %s: %zu/%d matched, median %.3f ms, "
      "p99 %.3f ms, max %.3f ms; CPU per cloud sent (%d): monitor %.2f ms, publisher %.2f ms "
      "(both with the 500 Hz joint states)\n",
      w, h, near.data.size(), keystore.empty() ? "off" : "on", lat_ms.size(), samples,
      lat_ms[lat_ms.size() / 2], lat_ms[std::min(lat_ms.size() - 1, lat_ms.size() * 99 / 100)],
      lat_ms.back(), sent, 1e3 * monitor_cpu_s / std::max(sent, 1),
      1e3 * self_cpu_s / std::max(sent, 1));
  return 0;
}
