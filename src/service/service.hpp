#pragma once
/// The monitor service: reads /joint_states and /human/points, evaluates the safety laws and
/// publishes /safety/speed_scaling and /safety/status. Plumbing only: the laws live in
/// safety/, perception/ and model/.

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <memory>

#include "config/config.hpp"

namespace cobot_guard {

struct ServiceOptions {
  int domain = 0;
  std::filesystem::path dds_config;  ///< Cyclone XML; empty: Cyclone defaults
  /// Longest gap between two publications of the outputs [ns]; also the offered deadline is
  /// twice this, and the liveliness lease four times.
  std::int64_t heartbeat_ns = 20'000'000;
  /// Follow simulated time on /clock (ROS's use_sim_time): every timeout and the heartbeat
  /// count simulated time, stamps are simulated, and every input taken is answered with a
  /// status whose `inputs_taken` counts it, so a player can run in lockstep. Off: every timeout
  /// counts CLOCK_MONOTONIC.
  bool sim_time = false;
};

/// Counters a test or the log can read while the service runs.
struct ServiceCounters {
  std::atomic<std::uint64_t> cycles{0};
  std::atomic<std::uint64_t> joint_states{0};
  std::atomic<std::uint64_t> clouds{0};
  std::atomic<std::uint64_t> publish_failures{0};
  std::atomic<std::uint64_t> inputs{0};  ///< samples taken on every topic
};

class Service {
 public:
  /// Creates every DDS entity; throws transport::DdsError when that fails.
  Service(const CellConfig& cell, const ServiceOptions& options);
  ~Service();
  Service(const Service&) = delete;
  Service& operator=(const Service&) = delete;

  /// Runs cycles until `stop` turns true (checked at least every heartbeat).
  void run(const std::atomic<bool>& stop);

  [[nodiscard]] const ServiceCounters& counters() const noexcept { return counters_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  ServiceCounters counters_;
};

}  // namespace cobot_guard
