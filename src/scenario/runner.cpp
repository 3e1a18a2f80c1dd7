#include "scenario/runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <thread>

#include "core/clock.hpp"
#include "scenario/expectations.hpp"
#include "scenario/monitor_link.hpp"
#include "scenario/simulated_cell.hpp"

namespace cobot_guard {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool fault_started(const Scenario& s, FaultKind kind, double t) {
  for (const ScenarioFault& f : s.faults) {
    if (f.kind == kind && t >= f.t_s)
      return true;
  }
  return false;
}

}  // namespace

// The player: the simulated cell (scenario/simulated_cell.hpp) stepped at the robot rate, its
// inputs sent through the link, the monitor's answers fed back to the robot, one timeline
// sample per step, the expectations judged at the end (scenario/expectations.hpp).
RunResult run_scenario(const Scenario& sc, const RunOptions& options) {
  if (!options.start_service) {
    for (const ScenarioFault& f : sc.faults) {
      if (f.kind == FaultKind::kKillMonitor) {
        throw std::invalid_argument(
            "kill_monitor needs `cobot-guard run` (replay cannot stop "
            "a monitor it did not start)");
      }
    }
  }
  if (options.direct && !(options.lockstep && options.start_service))
    throw std::invalid_argument("the direct link runs the monitor in lockstep, in this process");
  SimulatedCell cell(sc, options.robot_rate_hz, options.lockstep);
  const std::unique_ptr<MonitorLink> link =
      options.direct ? make_direct_link(sc) : make_dds_link(sc, options);
  // The monitor runs, in this process (run) or in another (replay, against serve): the
  // operator's resets go to it either way (replay never sent them, review of the soak). Only a
  // monitor of this process can be killed.
  bool monitor_running = true;
  bool command_zero = true;

  RunResult r;
  r.scenario = sc.name;
  r.nominal_task_time_s = sc.trajectory_t_s.back() - sc.trajectory_t_s.front();
  r.min_true_separation_m = std::numeric_limits<double>::infinity();
  r.min_speed_scaling = 1.0;
  const double dt = 1.0 / options.robot_rate_hz;
  double received_scale = 0.0;
  double last_scaling_t = -1.0;
  double sum_scale = 0.0;
  bool monitor_was_alive = false;
  SafetyStatusSample st;
  bool have_status = false;
  std::size_t next_reset = 0;

  const std::int64_t start = steady_now_ns();
  const auto steps = static_cast<long>(std::llround(sc.duration_s / dt));
  for (long k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    if (options.progress && k % 50 == 0)
      options.progress(static_cast<double>(k) / static_cast<double>(steps));
    if (options.lockstep) {
      link->clock(seconds_to_ns(t));
    } else {
      // Pace on the monotonic clock.
      const std::int64_t due = start + seconds_to_ns(t);
      while (steady_now_ns() < due)
        std::this_thread::sleep_for(std::chrono::microseconds(100));
    }

    // The operator's resets, each at the first step at or after its time.
    while (next_reset < sc.resets_s.size() && sc.resets_s[next_reset] <= t + 1e-9) {
      if (monitor_running)
        link->reset();
      ++next_reset;
    }
    if (monitor_running && options.start_service && fault_started(sc, FaultKind::kKillMonitor, t)) {
      link->kill();  // the monitor goes: its outputs and their liveliness end
      monitor_running = false;
    }
    if (const std::optional<double> scale = link->take_scaling()) {
      received_scale = *scale;
      last_scaling_t = t;
      cell.on_scaling(t, *scale);
    }
    // The status as of the step's start; in lockstep also this step's answers (below).
    if (std::optional<SafetyStatusSample> latest = link->take_status()) {
      st = std::move(*latest);
      have_status = true;
    }
    // The monitor's liveliness ends (its 80 ms lease, MANUAL_BY_TOPIC): stop at once, as a
    // controller subscribed with liveliness would, without waiting for the scaling timeout.
    const bool liveliness_ok = link->alive();
    if (monitor_was_alive && !liveliness_ok)
      cell.on_scaling(t, 0.0);
    monitor_was_alive = liveliness_ok;
    if (sc.guiding.present) {
      if (const std::optional<std::vector<double>> c = link->take_command()) {
        cell.on_command(t, *c);
        command_zero = std::all_of(c->begin(), c->end(), [](double v) { return v == 0.0; });
      }
    }

    const CellStep world = cell.step(t, *link);
    if (world.finished && r.task_time_s < 0)
      r.task_time_s = t + dt;
    r.min_true_separation_m = std::min(r.min_true_separation_m, world.true_separation_m);
    if (world.contact)
      r.contacts.push_back(*world.contact);
    r.sightings.insert(r.sightings.end(), world.sightings.begin(), world.sightings.end());

    // Lockstep: the newest status the monitor published, its answers to this step's inputs
    // included (live, the status read at the step's start goes with the scaling obeyed).
    if (std::optional<SafetyStatusSample> latest =
            options.lockstep ? link->take_status() : std::nullopt) {
      st = std::move(*latest);
      have_status = true;
    }
    RunSample s;
    s.t_s = t;
    s.true_separation_m = world.true_separation_m;
    s.robot_speed_m_per_s = world.robot_speed_m_per_s;
    s.physical_margin_m = world.physical_margin_m;
    s.tool_W = world.tool_W;
    s.object_clearance_m = world.object_clearance_m;
    s.command_zero = command_zero;
    // The scaling the robot obeys: the last one received while fresh, else 0 (its own
    // timeout, as when the monitor is gone).
    const bool fresh = last_scaling_t >= 0.0 && t - last_scaling_t <= cell.scaling_timeout_s();
    s.speed_scaling = fresh ? received_scale : 0.0;
    s.measured_distance_m = have_status ? st.min_distance_m : kNaN;
    s.protective_distance_m = have_status ? st.protective_distance_m : kNaN;
    s.measured_speed_margin_m = have_status ? st.measured_speed_margin_m : kNaN;
    s.human_speed_m_per_s = have_status ? st.human_speed_m_per_s : kNaN;
    for (std::size_t a = 0; a < 3; ++a) {
      s.closest_robot_B[a] = have_status ? st.closest_point_robot_m[a] : kNaN;
      s.closest_human_B[a] = have_status ? st.closest_point_human_m[a] : kNaN;
    }
    if (have_status)
      s.limiting_link = st.limiting_link;
    const bool monitor_alive = options.start_service ? monitor_running : fresh;
    s.mode = have_status && monitor_alive ? mode_name(st.mode) : "none";
    if (have_status)
      r.max_cycle_latency_ms = std::max(r.max_cycle_latency_ms, st.cycle_latency_s * 1e3);
    r.min_speed_scaling = std::min(r.min_speed_scaling, s.speed_scaling);
    sum_scale += s.speed_scaling;
    if (s.speed_scaling == 0.0)
      r.time_stopped_s += dt;
    r.timeline.push_back(s);
  }
  r.mean_speed_scaling = steps > 0 ? sum_scale / static_cast<double>(steps) : 0.0;
  evaluate_expectations(sc, r);
  return r;
}

}  // namespace cobot_guard
