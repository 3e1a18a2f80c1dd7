#pragma once
/// Runs a scenario end to end: the real monitor (Service) and the simulated cell (src/sim) on a
/// private DDS domain in one process, at the robot rate (500 Hz) in simulated time, with
/// ground truth, faults on schedule and the scenario's expectations evaluated at the end.
///
/// Lockstep (default): the cell publishes simulated time on /clock, the monitor follows it
/// (ServiceOptions::sim_time), and every input waits for the monitor's answer (a status whose
/// inputs_taken counts it) before the next is sent, so a run gives the same result on a fast or
/// a slow machine and takes as long as the work. Real time: paced on CLOCK_MONOTONIC, the
/// monitor on its own clock, as with a real cell.

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "scenario/scenario.hpp"

namespace cobot_guard {

struct RunOptions {
  int domain = 0;
  std::filesystem::path dds_config;  ///< empty: the cell's, else Cyclone defaults
  /// DDS Security keystore (docs/security.md) made for `domain`: the simulated cell runs as
  /// role simulated_cell, the monitor run here as role monitor; empty: security off.
  std::filesystem::path keystore;
  double robot_rate_hz = 500.0;
  /// false: `replay` against a monitor already running on the domain (`cobot-guard serve`);
  /// a kill_monitor fault cannot be applied then and is refused.
  bool start_service = true;
  bool lockstep = true;  ///< false: real time (`--realtime`)
  /// The monitor law called in this process without DDS (runner/monitor_link.hpp): the same
  /// timeline as the DDS lockstep run, faster; needs lockstep and start_service.
  bool direct = false;
  /// Called now and then with the fraction of the scenario done (progress bars); may be empty.
  std::function<void(double)> progress;
};

struct ContactEvent {
  double t_s = 0.0;
  int body_region = 0;
  double relative_speed_m_per_s = 0.0;
  /// Fastest robot capsule end point at that step: 0 when the person touched a robot at rest.
  double robot_speed_m_per_s = 0.0;
};

/// What one camera frame showed of each person (the simulator's ground truth): per human of
/// the scenario, the pixels whose return lies on their body.
struct FrameSighting {
  double t_s = 0.0;  ///< capture time
  std::size_t sensor = 0;
  std::vector<int> pixels_per_human;
};

struct ExpectationResult {
  std::string kind;
  int line = 0;
  bool passed = false;
  double measured = 0.0;
  std::string detail;
};

/// One timeline sample per robot step.
struct RunSample {
  double t_s = 0.0;
  double true_separation_m = 0.0;
  double measured_distance_m = 0.0;  ///< NaN when not reported
  double protective_distance_m = 0.0;
  double measured_speed_margin_m = 0.0;  ///< the status's (NaN when not reported)
  double speed_scaling = 0.0;            ///< the last one the robot received (0 before any)
  double human_speed_m_per_s = 0.0;      ///< v_H the monitor used (NaN when not reported)
  std::string mode;
  /// Fastest robot capsule end point over the step (the plant's, ground truth) [m/s].
  double robot_speed_m_per_s = 0.0;
  /// ISO/TS 15066 5.5.4 for the simulated robot's true stop (physics, not the monitor's
  /// model), at every robot-human capsule pair: the smallest D - S_p over the pairs, with S_p =
  /// v_H (a frame + the camera's latency + the controller's delay + the braking time) + v_R (a
  /// frame + latency + delay) + v_R times half the braking time + C + Z_r, v_H by ISO 13855 (or
  /// the person's true approach speed when the cell measures it), v_R the robot point's true
  /// approach speed [m]. NaN while the robot is at rest or hand guided.
  double physical_margin_m = 0.0;
  std::array<double, 3> tool_W{};  ///< tool centre point in the cell frame [m]
  /// Per object of the scenario, the true distance from the robot's capsules to it [m].
  std::vector<double> object_clearance_m;
  bool command_zero = true;  ///< hand guiding: the last velocity command received was zero
  /// The status's closest pair (robot base frame B; NaN when not reported) and limiting link.
  std::array<double, 3> closest_robot_B{}, closest_human_B{};
  std::string limiting_link;
};

struct RunResult {
  std::string scenario;
  bool passed = false;
  double min_true_separation_m = 0.0;
  double min_speed_scaling = 0.0;
  double mean_speed_scaling = 0.0;
  double time_stopped_s = 0.0;
  double task_time_s = -1.0;  ///< -1: the trajectory did not finish
  double nominal_task_time_s = 0.0;
  std::vector<ContactEvent> contacts;
  std::vector<FrameSighting> sightings;
  std::vector<ExpectationResult> expectations;
  double max_cycle_latency_ms = 0.0;
  std::vector<RunSample> timeline;
};

/// Throws transport::DdsError when DDS cannot be set up, std::invalid_argument when the
/// scenario cannot be run this way (kill_monitor in replay) or no monitor answers in replay.
[[nodiscard]] RunResult run_scenario(const Scenario& scenario, const RunOptions& options);

}  // namespace cobot_guard
