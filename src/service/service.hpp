#pragma once
/// The monitor service: takes /joint_states, /human/points, /safety/reset, /ft_sensor/wrench
/// and /hand_guiding/enable off DDS, runs the monitor law (src/monitor) and publishes
/// /safety/speed_scaling, /safety/status and /hand_guiding/joint_velocity_cmd. Plumbing only:
/// DDS, the waitset and the clock.

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include "config/config.hpp"

namespace cobot_guard {

struct ServiceOptions {
  int domain = 0;
  std::filesystem::path dds_config;  ///< Cyclone XML; empty: Cyclone defaults
  /// Longest gap between two publications of the outputs [ns]; also the offered deadline is
  /// twice this, and the liveliness lease four times.
  std::int64_t heartbeat_ns = 20'000'000;  // topics::kDefaultHeartbeatNs
  /// Follow simulated time on /clock (ROS's use_sim_time): every timeout and the heartbeat
  /// count simulated time, stamps are simulated, and every input taken is answered with a
  /// status whose `inputs_taken` counts it, so a player can run in lockstep. Off: every timeout
  /// counts CLOCK_MONOTONIC.
  bool sim_time = false;
  /// The safety record (the cell's `audit`, or serve's --audit-log); empty path: none.
  AuditConfig audit;
  /// DDS Security: the enclave of the monitor's role (transport/security.hpp); empty: off (the
  /// status says so in `security`).
  std::filesystem::path enclave;
  /// The program and its version, for the record's start line.
  std::string program = "cobot-guard";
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
  /// Takes its own copy of the cell and creates every DDS entity; throws transport::DdsError
  /// when that fails, AuditError when the audit log cannot be opened or its start line
  /// written.
  Service(CellConfig cell, const ServiceOptions& options);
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
