#pragma once
/// How the simulated cell reaches the monitor: the cell's side of every topic. Two links:
/// - over real DDS (`make_dds_link`): the real Service on its own participant and thread (or a
///   `serve` already running, for replay), the cell's writers and readers from the topic
///   catalogue, lockstep answers awaited after every input;
/// - direct (`make_direct_link`): the monitor law (src/monitor) called in this process, with the
///   service's own simulated-time cycle rule (monitor_due), no DDS at all. A run gives the same
///   timeline sample for sample as the DDS lockstep run (Scenario.DirectEqualsLockstep), in a
///   fraction of the time: deterministic physics checks run against the pure law.

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "core/types.hpp"
#include "scenario/runner.hpp"
#include "scenario/scenario.hpp"

namespace cobot_guard {

class MonitorLink {
 public:
  virtual ~MonitorLink() = default;
  /// Simulated time now (lockstep: every input that follows carries it).
  virtual void clock(std::int64_t t_ns) = 0;
  virtual void joint_state(const JointStateSample& s) = 0;
  /// A cloud of the cell's sensor `sensor` (on that sensor's topic).
  virtual void cloud(std::size_t sensor, const PointCloudSample& s) = 0;
  virtual void wrench(const WrenchSample& s) = 0;
  virtual void enable(bool pressed) = 0;
  /// The operator's reset (/safety/reset, true).
  virtual void reset() = 0;
  /// The newest speed scaling published since the last call, if any.
  virtual std::optional<double> take_scaling() = 0;
  /// The newest status published since the last call, if any.
  virtual std::optional<SafetyStatusSample> take_status() = 0;
  /// The newest hand-guiding command published since the last call, if any.
  virtual std::optional<std::vector<double>> take_command() = 0;
  /// The monitor's liveliness as a subscriber of its outputs sees it.
  virtual bool alive() = 0;
  /// The monitor dies (the kill_monitor fault): its outputs end, its liveliness with them.
  virtual void kill() = 0;
};

/// Throws transport::DdsError when DDS cannot be set up, std::invalid_argument when no monitor
/// answers (replay) or it does not follow /clock in lockstep.
[[nodiscard]] std::unique_ptr<MonitorLink> make_dds_link(const Scenario& sc,
                                                         const RunOptions& options);

/// The monitor law in this process, on simulated time (lockstep by construction).
[[nodiscard]] std::unique_ptr<MonitorLink> make_direct_link(const Scenario& sc);

}  // namespace cobot_guard
