#pragma once
/// The simulated cell of a scenario, stepped without DDS: the robot (a path-following plant
/// that obeys the speed scaling, or a velocity plant that obeys hand-guiding commands), the
/// people on their keyframes, the depth camera, the wrist sensor and the enabling device, with
/// the scenario's faults on schedule, and the ground truth (true separation, contacts, robot
/// speed). It sends its inputs to the monitor through a MonitorLink (scenario/monitor_link.hpp)
/// and knows nothing of how they travel; run_scenario (scenario/runner.hpp) plays it.

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "scenario/runner.hpp"
#include "scenario/scenario.hpp"

namespace cobot_guard {

class MonitorLink;

/// What one step of the cell gives the timeline.
struct CellStep {
  double true_separation_m = 0.0;
  /// Fastest robot capsule end point over the step [m/s].
  double robot_speed_m_per_s = 0.0;
  double physical_margin_m = 0.0;          ///< RunSample::physical_margin_m
  std::array<double, 3> tool_W{};          ///< tool centre point in the cell frame [m]
  std::optional<ContactEvent> contact;     ///< a contact that began at this step
  std::vector<FrameSighting> sightings;    ///< one per camera frame captured at this step
  std::vector<double> object_clearance_m;  ///< RunSample::object_clearance_m
  bool finished = false;                   ///< the trajectory has reached its end
};

class SimulatedCell {
 public:
  /// `simulated_stamps`: inputs carry simulated time (lockstep), else the wall clock.
  /// Throws std::invalid_argument when the trajectory's tool speed exceeds the cell's limit.
  SimulatedCell(const Scenario& sc, double robot_rate_hz, bool simulated_stamps);
  ~SimulatedCell();
  SimulatedCell(const SimulatedCell&) = delete;
  SimulatedCell& operator=(const SimulatedCell&) = delete;

  /// The robot obeys a speed scaling received at t (0: a stop, also when the monitor is lost).
  void on_scaling(double t, double scale);
  /// A hand-guided robot obeys a joint velocity command received at t.
  void on_command(double t, const std::vector<double>& qd);
  /// How long the robot keeps a scaling without a new one before it stops on its own [s].
  [[nodiscard]] double scaling_timeout_s() const noexcept;

  /// Advances the world from t by one robot step and sends this step's inputs to the monitor:
  /// the joint state, the wrench and the enable (hand guiding), a cloud when one is due.
  CellStep step(double t, MonitorLink& link);

 private:
  struct World;
  std::unique_ptr<World> w_;
};

}  // namespace cobot_guard
