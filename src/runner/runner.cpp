#include "runner/runner.hpp"

#include "runner/cell_sim.hpp"
#include "runner/monitor_link.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <stdexcept>
#include <thread>

#include "core/clock.hpp"
#include "model/dynamics.hpp"
#include "model/robot_model.hpp"
#include "safety/ssm.hpp"
#include "sim/body.hpp"
#include "sim/ground_truth.hpp"
#include "sim/plant.hpp"
#include "sim/raycast.hpp"
#include "sim/velocity_plant.hpp"

namespace cobot_guard {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

sim::BodyPose pose_at(const ScenarioHuman& h, double t) {
  sim::BodyPose p;
  p.height_m = h.height_m;
  const auto& k = h.keyframes;
  if (t <= k.front().t_s) {
    p.xy_m = k.front().xy_m;
    p.yaw_rad = k.front().yaw_deg * M_PI / 180.0;
  } else if (t >= k.back().t_s) {
    p.xy_m = k.back().xy_m;
    p.yaw_rad = k.back().yaw_deg * M_PI / 180.0;
  } else {
    std::size_t i = 1;
    while (k[i].t_s < t)
      ++i;
    const double f = (t - k[i - 1].t_s) / (k[i].t_s - k[i - 1].t_s);
    p.xy_m = k[i - 1].xy_m + f * (k[i].xy_m - k[i - 1].xy_m);
    p.yaw_rad = (k[i - 1].yaw_deg + f * (k[i].yaw_deg - k[i - 1].yaw_deg)) * M_PI / 180.0;
  }
  // The hand moves from where it was to the new target in kReachTime (a reach is a motion).
  constexpr double kReachTime = 0.5;
  const auto hand_tip = [](const sim::BodyPose& bp, sim::Hand hand) {
    const sim::Body body = sim::body_capsules(bp);
    const sim::LabeledCapsule& c = body[hand == sim::Hand::kRight ? 11 : 14];
    return Eigen::Vector3d(c.b + (c.b - c.a).normalized() * c.radius_m);
  };
  std::optional<Eigen::Vector3d> previous;
  for (const ScenarioReach& r : h.reach) {
    if (r.t_s > t)
      break;
    const sim::Hand hand = r.right_hand ? sim::Hand::kRight : sim::Hand::kLeft;
    sim::BodyPose from = p;
    from.reach_target_W = previous;
    from.reach_hand = hand;
    const Eigen::Vector3d start = hand_tip(from, hand);
    sim::BodyPose down = p;
    down.reach_target_W.reset();
    const Eigen::Vector3d goal = r.target_m ? *r.target_m : hand_tip(down, hand);
    const double f = std::min(1.0, (t - r.t_s) / kReachTime);
    p.reach_target_W = Eigen::Vector3d(start + f * (goal - start));
    p.reach_hand = hand;
    previous = r.target_m;
  }
  return p;
}

/// Fastest tool speed along a trajectory at nominal speed [m/s] (FK every 1/100 of a segment).
double max_tool_speed(const RobotModel& robot, const std::vector<sim::TrajectoryPoint>& traj) {
  RobotData data;
  double best = 0.0;
  for (std::size_t i = 1; i < traj.size(); ++i) {
    const double dt = (traj[i].t_s - traj[i - 1].t_s) / 100.0;
    std::vector<double> q(traj[i].q.size());
    Eigen::Vector3d prev = Eigen::Vector3d::Zero();
    for (int k = 0; k <= 100; ++k) {
      const double f = k / 100.0;
      for (std::size_t j = 0; j < q.size(); ++j)
        q[j] = traj[i - 1].q[j] + f * (traj[i].q[j] - traj[i - 1].q[j]);
      forward_kinematics(robot, data, q);
      const Eigen::Vector3d p = data.X_BT.translation();
      if (k > 0 && dt > 0.0)
        best = std::max(best, (p - prev).norm() / dt);
      prev = p;
    }
  }
  return best;
}

bool fault_active(const Scenario& s, FaultKind kind, double t) {
  for (const ScenarioFault& f : s.faults) {
    if (f.kind == kind && t >= f.t_s && t < f.t_s + f.duration_s)
      return true;
  }
  return false;
}

bool fault_started(const Scenario& s, FaultKind kind, double t) {
  for (const ScenarioFault& f : s.faults) {
    if (f.kind == kind && t >= f.t_s)
      return true;
  }
  return false;
}

/// The first time at or after `after_s` from which `at_rest` holds at every sample up to
/// `after_s + within_s`, less `after_s`; NaN when it does not hold at the window's end.
template <class AtRest>
double settled_after(const std::vector<RunSample>& timeline, double after_s, double within_s,
                     AtRest&& at_rest) {
  double since = kNaN;
  for (const RunSample& s : timeline) {
    if (s.t_s < after_s)
      continue;
    if (s.t_s > after_s + within_s)
      break;
    if (!at_rest(s))
      since = kNaN;
    else if (!std::isfinite(since))
      since = s.t_s;
  }
  return since - after_s;
}

/// A robot point slower than this is at rest [m/s].
constexpr double kAtRestMPerS = 0.01;

/// ISO/TS 15066 5.5.4 at v_R = 0, from the cell's constants alone, as a lower bound of any
/// S_p a correct monitor uses: v_H (the close speed under ISO 13855; the floor of a measured
/// speed) over T_r and the stopping delay, plus C and Z_r. Without Z_d (the allowance for
/// sensing errors, which the true separation has none of) and without the monitor's own latency.
double standstill_separation_lower_bound(const SafetyParams& p) {
  const SsmParams& s = p.ssm;
  const double v_H = s.human_speed_source == HumanSpeedSource::kIso13855
                         ? s.human_speed_close_m_per_s
                         : s.human_speed_floor_m_per_s;
  const double delay_s =
      s.stopping.kind == StoppingModel::Kind::kConstantDeceleration ? s.stopping.delay_s : 0.0;
  return v_H * (s.reaction_time_s + delay_s) + s.intrusion_distance_m + s.robot_uncertainty_m;
}

/// The longest stretch [s] during which the true separation stayed below `limit_m` while the
/// scale the robot received was above 0.
double longest_moving_while_closer_than(const std::vector<RunSample>& timeline, double limit_m) {
  double longest = 0.0, since = kNaN;
  for (const RunSample& s : timeline) {
    if (s.true_separation_m < limit_m && s.speed_scaling > 0.0) {
      if (!std::isfinite(since))
        since = s.t_s;
      longest = std::max(longest, s.t_s - since);
    } else {
      since = kNaN;
    }
  }
  return longest;
}

void evaluate(const Scenario& sc, RunResult& r) {
  for (const ScenarioExpectation& e : sc.expect) {
    ExpectationResult x;
    x.kind = expectation_kind_name(e.kind);
    x.line = e.line;
    switch (e.kind) {
      case ExpectationKind::kNoContact:
        x.measured = static_cast<double>(r.contacts.size());
        x.passed = r.contacts.empty();
        break;
      case ExpectationKind::kNoMovingContact: {
        // ISO/TS 15066 SSM: the robot has stopped before any contact (a person may walk into
        // a robot at rest). At rest: no capsule end point faster than 1 cm/s.
        x.measured = 0.0;
        std::size_t counted = 0;
        for (const ContactEvent& c : r.contacts) {
          if (e.body_region != 0 && c.body_region != e.body_region)
            continue;
          ++counted;
          x.measured = std::max(x.measured, c.robot_speed_m_per_s);
        }
        x.passed = x.measured < kAtRestMPerS;
        x.detail =
            "fastest robot point at a contact [m/s] (" + std::to_string(counted) + " contact(s)" +
            (e.body_region != 0 ? " with region " + std::to_string(e.body_region) : "") + ")";
        break;
      }
      case ExpectationKind::kContactWith:
        x.measured = static_cast<double>(
            std::count_if(r.contacts.begin(), r.contacts.end(),
                          [&](const ContactEvent& c) { return c.body_region == e.body_region; }));
        x.passed = x.measured > 0.0;
        x.detail = "contacts with region " + std::to_string(e.body_region);
        break;
      case ExpectationKind::kMinSeparationAtLeast:
        x.measured = r.min_true_separation_m;
        x.passed = r.min_true_separation_m >= e.meters;
        break;
      case ExpectationKind::kScaleBetween: {
        double lo = 1.0, hi = 0.0;
        for (const RunSample& s : r.timeline) {
          if (s.t_s >= e.from_s && s.t_s <= e.to_s) {
            lo = std::min(lo, s.speed_scaling);
            hi = std::max(hi, s.speed_scaling);
          }
        }
        x.measured = lo;
        x.passed = lo >= e.min - 1e-12 && hi <= e.max + 1e-12;
        x.detail = "scale in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
        break;
      }
      case ExpectationKind::kScaleDipsBelow:
        x.measured = 1.0;
        for (const RunSample& s : r.timeline) {
          if (s.t_s >= e.from_s && s.t_s <= e.to_s)
            x.measured = std::min(x.measured, s.speed_scaling);
        }
        x.passed = x.measured <= e.max;
        x.detail = "smallest scale in the window";
        break;
      case ExpectationKind::kStoppedWithin:
      case ExpectationKind::kResumesWithin: {
        const bool stop = e.kind == ExpectationKind::kStoppedWithin;
        x.measured = kNaN;
        for (const RunSample& s : r.timeline) {
          if (s.t_s < e.after_s)
            continue;
          if (stop ? s.speed_scaling == 0.0 : s.speed_scaling > 0.0) {
            x.measured = s.t_s - e.after_s;
            break;
          }
        }
        x.passed = std::isfinite(x.measured) && x.measured <= e.within_s;
        x.detail = stop ? "time to the first zero scale received" : "time to the first scale > 0";
        break;
      }
      case ExpectationKind::kRobotStoppedWithin:
        // The robot itself, not the command: every capsule end point under 1 cm/s, from then
        // on to the window's end.
        x.measured = settled_after(r.timeline, e.after_s, e.within_s, [](const RunSample& s) {
          return s.robot_speed_m_per_s < kAtRestMPerS;
        });
        x.passed = std::isfinite(x.measured) && x.measured <= e.within_s;
        x.detail = "time until the robot is at rest and stays so";
        break;
      case ExpectationKind::kModeIs: {
        x.passed = true;
        double bad = 0;
        for (const RunSample& s : r.timeline) {
          if (s.t_s >= e.from_s && s.t_s <= e.to_s && s.mode != e.mode) {
            x.passed = false;
            bad += 1;
          }
        }
        x.measured = bad;
        x.detail = "samples in another mode";
        break;
      }
      case ExpectationKind::kToolMoved: {
        const auto at = [&](double t) {
          const RunSample* best = &r.timeline.front();
          for (const RunSample& s : r.timeline) {
            if (std::abs(s.t_s - t) < std::abs(best->t_s - t))
              best = &s;
          }
          return Eigen::Vector3d(best->tool_W.data());
        };
        const Eigen::Vector3d moved = at(e.to_s) - at(e.from_s);
        x.measured = (moved - e.displacement_m).norm();
        x.passed = x.measured <= e.tolerance_m;
        x.detail = "moved [" + std::to_string(moved.x()) + ", " + std::to_string(moved.y()) + ", " +
                   std::to_string(moved.z()) + "] m";
        break;
      }
      case ExpectationKind::kGuidingStopsWithin:
        x.measured = kNaN;
        for (const RunSample& s : r.timeline) {
          if (s.t_s >= e.after_s && s.command_zero) {
            x.measured = s.t_s - e.after_s;
            break;
          }
        }
        x.passed = std::isfinite(x.measured) && x.measured <= e.within_s;
        x.detail = "time to the first zero joint velocity command";
        break;
      case ExpectationKind::kContactSpeedAtMost:
        x.passed = true;
        x.measured = 0.0;
        for (const ContactEvent& c : r.contacts) {
          if (c.body_region == e.body_region) {
            x.measured = std::max(x.measured, c.relative_speed_m_per_s);
            if (c.relative_speed_m_per_s > e.speed_m_per_s)
              x.passed = false;
          }
        }
        break;
      case ExpectationKind::kStopsWhenTooClose: {
        // Grace: a frame of the slowest camera to see the person, a second for its delivery
        // and processing, one robot step for the scale to arrive.
        double slowest_hz = 0.0;
        for (const SensorConfig& c : sc.cell.sensors)
          slowest_hz = slowest_hz == 0.0 ? c.rate_hz : std::min(slowest_hz, c.rate_hz);
        const double step_s = r.timeline.size() > 1 ? r.timeline[1].t_s - r.timeline[0].t_s : 0.0;
        const double grace_s = 2.0 / slowest_hz + step_s;
        const double limit_m = standstill_separation_lower_bound(sc.cell.safety);
        x.measured = longest_moving_while_closer_than(r.timeline, limit_m);
        x.passed = x.measured <= grace_s + 1e-9;
        x.detail = "longest time [s] with a scale above 0 while the true separation was under " +
                   std::to_string(limit_m) + " m (S_p at standstill; allowed " +
                   std::to_string(grace_s) + " s)";
        break;
      }
      case ExpectationKind::kTaskFinished:
        x.measured = r.task_time_s;
        x.passed = r.task_time_s >= 0.0 && (e.within_s <= 0.0 || r.task_time_s <= e.within_s);
        x.detail = "time the trajectory finished [s] (-1: not finished)";
        break;
    }
    r.expectations.push_back(x);
  }
  r.passed = true;
  for (const ExpectationResult& x : r.expectations)
    r.passed = r.passed && x.passed;
}

/// The enabling device (on every change and at 100 Hz) and the wrist sensor (every step): the
/// sensor reads the push at the tool centre point plus the tool's weight, a constant bias and
/// noise, expressed in S with the torque about S, as a real sensor at the flange does. The
/// wrench goes first.
void write_guiding_inputs(const Scenario& sc, const RobotData& data, double t,
                          std::int64_t stamp_ns, std::mt19937& rng, MonitorLink& link,
                          bool& enable_was, long step) {
  const CellConfig& cell = sc.cell;
  const ScenarioGuiding& g = sc.guiding;
  Eigen::Vector3d f_W = Eigen::Vector3d::Zero(), tau_W = Eigen::Vector3d::Zero();
  for (const ScenarioGuiding::Push& p : g.push) {
    if (p.t_s <= t) {
      f_W = p.force_n;
      tau_W = p.torque_n_m;
    }
  }
  const WrenchParams& wp = cell.hand_guiding.params.wrench;
  const Eigen::Matrix3d R_BW = cell.X_WB.linear().transpose();
  const Eigen::Vector3d f_B = R_BW * f_W, tau_B = R_BW * tau_W;
  const Eigen::Isometry3d X_BS = data.X_BL[cell.robot.dof()] * wp.X_NS;
  const Eigen::Vector3d weight_B = wp.tool_mass_kg * cell.robot.g_B;
  const Eigen::Vector3d p_BS = X_BS.translation();
  const Eigen::Vector3d p_BC = X_BS * wp.p_SC;
  const Eigen::Matrix3d R_SB = X_BS.linear().transpose();
  std::normal_distribution<double> noise(0.0, g.force_noise_n);
  const Eigen::Vector3d bias_f(1.5, -0.8, 2.0), bias_tau(0.05, -0.03, 0.02);
  const Eigen::Vector3d f_S = R_SB * (f_B + weight_B) + bias_f;
  const Eigen::Vector3d tau_S =
      R_SB * ((data.X_BT.translation() - p_BS).cross(f_B) + tau_B + (p_BC - p_BS).cross(weight_B)) +
      bias_tau;
  WrenchSample w;
  w.stamp_ns = stamp_ns;
  w.frame_id = cell.hand_guiding.wrench_frame;
  for (int i = 0; i < 3; ++i) {
    w.force_n[static_cast<std::size_t>(i)] = f_S[i] + noise(rng);
    w.torque_n_m[static_cast<std::size_t>(i)] = tau_S[i] + 0.01 * noise(rng);
  }
  if (fault_active(sc, FaultKind::kNanWrench, t))
    w.force_n[0] = std::numeric_limits<double>::quiet_NaN();
  if (!fault_active(sc, FaultKind::kDropWrench, t))
    link.wrench(w);
  bool pressed = false;
  for (const ScenarioGuiding::Enable& e : g.enable) {
    if (e.t_s <= t)
      pressed = e.pressed;
  }
  if ((pressed != enable_was || step % 5 == 0) && !fault_active(sc, FaultKind::kDropEnable, t))
    link.enable(pressed);
  enable_was = pressed;
}

}  // namespace

RunResult run_scenario(const Scenario& sc, const RunOptions& options) {
  const CellConfig& cell = sc.cell;
  const std::size_t n = cell.robot.dof();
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
  const ScenarioGuiding& guiding = sc.guiding;
  const std::unique_ptr<MonitorLink> link =
      options.direct ? make_direct_link(sc) : make_dds_link(sc, options);
  bool monitor_running = options.start_service;

  std::vector<sim::TrajectoryPoint> traj;
  for (std::size_t i = 0; i < sc.trajectory_t_s.size(); ++i) {
    traj.push_back({sc.trajectory_t_s[i], sc.trajectory_q[i]});
  }
  sim::PlantParams pp;
  // The simulated robot stops at least as well as the cell's stopping model says (the monitor's
  // data are the robot's datasheet, honoured without its delay): its path-consistent stop
  // brakes the fastest tool speed along the trajectory at no less than the model's
  // deceleration (or within the table's stopping time at that speed), and never takes more
  // than 0.5 s from full speed.
  const double v_tool_max = max_tool_speed(cell.robot, traj);
  const StoppingModel& stop_model = cell.safety.ssm.stopping;
  if (!guiding.present && v_tool_max > cell.safety.ssm.max_tool_speed_m_per_s) {
    throw std::invalid_argument("robot.trajectory: the tool reaches " + std::to_string(v_tool_max) +
                                " m/s, over the cell's safety.ssm.max_tool_speed_m_per_s (" +
                                std::to_string(cell.safety.ssm.max_tool_speed_m_per_s) + ")");
  }
  pp.scale_decel_per_s = 2.0;  // at least: a stop from full speed within 0.5 s
  if (v_tool_max > 0.0) {
    if (stop_model.kind == StoppingModel::Kind::kConstantDeceleration) {
      pp.scale_decel_per_s =
          std::max(pp.scale_decel_per_s, stop_model.deceleration_m_per_s2 / v_tool_max);
    } else {
      const Stopping s = stopping_at(stop_model, v_tool_max);
      if (s.known && s.time_s > 0.0)
        pp.scale_decel_per_s = std::max(pp.scale_decel_per_s, 1.0 / s.time_s);
    }
  }
  pp.scale_accel_per_s = 2.0;
  pp.scaling_timeout_s = 0.1;
  pp.loop = sc.loop;
  sim::RobotPlant plant(traj, pp);
  // A hand-guided robot integrates the monitor's joint velocity commands instead.
  sim::VelocityPlantParams vp;
  vp.bandwidth_hz = guiding.position_loop_bandwidth_hz;
  vp.command_timeout_s = 0.05;
  sim::VelocityPlant guided(sc.trajectory_q.front(), vp);
  const std::vector<double>& q_now = guiding.present ? guided.q() : plant.q();
  const std::vector<double>& qd_now = guiding.present ? guided.qd() : plant.qd();
  bool command_zero = true;
  bool enable_was = false;

  const sim::SensorModel sensor = simulated_sensor(cell.sensors.at(0), sc.labels.value_or(false));
  sim::SceneGeometry geometry = simulated_scene(cell);
  std::mt19937 rng(sc.seed);

  RunResult r;
  r.scenario = sc.name;
  r.nominal_task_time_s = sc.trajectory_t_s.back() - sc.trajectory_t_s.front();
  r.min_true_separation_m = std::numeric_limits<double>::infinity();
  r.min_speed_scaling = 1.0;
  const double dt = 1.0 / options.robot_rate_hz;
  const double sensor_dt = 1.0 / cell.sensors.at(0).rate_hz;
  double next_cloud_t = 0.0;
  double received_scale = 0.0;
  double last_scaling_t = -1.0;
  double sum_scale = 0.0;
  bool in_contact = false;
  double prev_sep = kNaN;
  DynamicsData dyn;
  std::vector<LinkParams> link_parameters(n);
  link_params(cell.robot, link_parameters);
  std::vector<double> qd_prev(n, 0.0), qdd_now(n, 0.0);
  bool monitor_was_alive = false;
  std::vector<sim::LabeledCapsule> prev_robot;
  RobotData data;
  PointCloudSample cloud, last_cloud;
  bool have_last_cloud = false;
  SafetyStatusSample st;
  bool have_status = false;

  // Samples carry simulated time in lockstep (as ROS's use_sim_time), the wall clock otherwise.
  const auto stamp = [&](double t) { return options.lockstep ? seconds_to_ns(t) : wall_now_ns(); };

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

    if (monitor_running && fault_started(sc, FaultKind::kKillMonitor, t)) {
      link->kill();  // the monitor goes: its outputs and their liveliness end
      monitor_running = false;
    }
    if (const std::optional<double> scale = link->take_scaling()) {
      received_scale = *scale;
      last_scaling_t = t;
      plant.on_scaling(t, *scale);
    }
    // The monitor's liveliness ends (its 80 ms lease, MANUAL_BY_TOPIC): stop at once, as a
    // controller subscribed with liveliness would, without waiting for the scaling timeout.
    // The status as of the step's start; in lockstep also this step's answers (below).
    if (std::optional<SafetyStatusSample> latest = link->take_status()) {
      st = std::move(*latest);
      have_status = true;
    }
    const bool liveliness_ok = link->alive();
    if (monitor_was_alive && !liveliness_ok)
      plant.on_scaling(t, 0.0);
    monitor_was_alive = liveliness_ok;
    if (guiding.present) {
      if (const std::optional<std::vector<double>> c = link->take_command()) {
        guided.on_command(t, *c);
        command_zero = std::all_of(c->begin(), c->end(), [](double v) { return v == 0.0; });
      }
      guided.step(t + dt, dt);
    } else {
      plant.step(t + dt, dt);
      if (plant.finished() && r.task_time_s < 0)
        r.task_time_s = t + dt;
    }
    forward_kinematics(cell.robot, data, q_now);

    // Joint states, with faults.
    JointStateSample js;
    js.stamp_ns = stamp(t);
    js.name_count = js.position_count = js.velocity_count = js.effort_count = n;
    // Efforts from the model's inverse dynamics, tau = B qdd + C qd + g, with qdd from the
    // plant's velocity change over the step (what a torque-sensing driver would report).
    for (std::size_t i = 0; i < n; ++i)
      qdd_now[i] = (qd_now[i] - qd_prev[i]) / dt;
    qd_prev = qd_now;
    inverse_dynamics(cell.robot, data, dyn, link_parameters, qd_now, qdd_now, cell.robot.g_B);
    for (std::size_t i = 0; i < n; ++i) {
      js.name[i] = cell.robot.joints[i].name;
      js.position[i] = q_now[i];
      js.velocity[i] = qd_now[i];
      js.effort[i] = dyn.tau[static_cast<Eigen::Index>(i)];
    }
    if (fault_active(sc, FaultKind::kNanJointState, t))
      js.position[0] = kNaN;
    if (fault_active(sc, FaultKind::kWrongJointCount, t))
      js.position_count = n - 1;
    if (fault_active(sc, FaultKind::kOutOfOrderStamps, t))
      js.stamp_ns -= 1'000'000'000;
    if (!fault_active(sc, FaultKind::kDropJointStates, t))
      link->joint_state(js);

    const Eigen::Vector3d p_WT = cell.X_WB * data.X_BT.translation();
    if (guiding.present)
      write_guiding_inputs(sc, data, t, stamp(t), rng, *link, enable_was, k);

    // Scene geometry at t: people and the robot, in W. The operator's guiding hand holds the
    // handle (the tool centre point); its forearm and hand touch the tool by intent and are
    // left out of the contact ground truth.
    std::vector<sim::LabeledCapsule> people, robot, touchable;
    for (const ScenarioHuman& h : sc.humans) {
      sim::BodyPose pose = pose_at(h, t);
      const bool guides = guiding.present && h.id == guiding.operator_id;
      if (guides) {
        pose.reach_target_W = p_WT;
        pose.reach_hand = guiding.right_hand ? sim::Hand::kRight : sim::Hand::kLeft;
      }
      const sim::Body body = sim::body_capsules(pose);
      people.insert(people.end(), body.begin(), body.end());
      for (std::size_t c = 0; c < body.size(); ++c) {
        const bool holds =
            guides && (guiding.right_hand ? (c == 10 || c == 11) : (c == 13 || c == 14));
        if (!holds)
          touchable.push_back(body[c]);
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      for (const Capsule& c : cell.robot.links[i].capsules) {
        robot.push_back({cell.X_WB * (data.X_BL[i + 1] * c.p_LA),
                         cell.X_WB * (data.X_BL[i + 1] * c.p_LB), c.radius_m, 0});
      }
    }
    // Ground truth and contacts.
    const sim::TrueSeparation truth = sim::true_separation(touchable, robot);
    r.min_true_separation_m = std::min(r.min_true_separation_m, truth.distance_m);
    double robot_speed = 0.0;
    for (std::size_t c = 0; c < robot.size() && c < prev_robot.size(); ++c) {
      robot_speed = std::max({robot_speed, (robot[c].a - prev_robot[c].a).norm() / dt,
                              (robot[c].b - prev_robot[c].b).norm() / dt});
    }
    prev_robot = robot;
    if (truth.distance_m <= 0.0 && !in_contact) {
      const double speed =
          std::isfinite(prev_sep) ? std::max(0.0, (prev_sep - truth.distance_m) / dt) : 0.0;
      r.contacts.push_back({t, truth.region, speed, robot_speed});
    }
    in_contact = truth.distance_m <= 0.0;
    prev_sep = truth.distance_m;

    if (t + 1e-12 >= next_cloud_t) {
      next_cloud_t += sensor_dt;
      if (fault_active(sc, FaultKind::kFreezePoints, t) && have_last_cloud) {
        last_cloud.stamp_ns = stamp(t);
        link->cloud(last_cloud);
      } else if (!fault_active(sc, FaultKind::kDropPoints, t)) {
        geometry.capsules = people;
        geometry.capsules.insert(geometry.capsules.end(), robot.begin(), robot.end());
        sim::render_depth(sensor, geometry, rng, stamp(t), cloud);
        if (fault_active(sc, FaultKind::kOversizedPoints, t)) {
          cloud.width += 1;  // sizes no longer add up
        }
        link->cloud(cloud);
        last_cloud = cloud;
        have_last_cloud = true;
      }
    }

    // Lockstep: the newest status the monitor published, its answers to this step's inputs
    // included (live, the status read at the step's start goes with the scaling obeyed).
    if (std::optional<SafetyStatusSample> latest =
            options.lockstep ? link->take_status() : std::nullopt) {
      st = std::move(*latest);
      have_status = true;
    }
    RunSample s;
    s.t_s = t;
    s.true_separation_m = truth.distance_m;
    s.robot_speed_m_per_s = robot_speed;
    s.tool_W = {p_WT.x(), p_WT.y(), p_WT.z()};
    s.command_zero = command_zero;
    // The scaling the robot obeys: the last one received while fresh, else 0 (its own
    // timeout, as when the monitor is gone).
    const bool fresh = last_scaling_t >= 0.0 && t - last_scaling_t <= pp.scaling_timeout_s;
    s.speed_scaling = fresh ? received_scale : 0.0;
    s.measured_distance_m = have_status ? st.min_distance_m : kNaN;
    s.protective_distance_m = have_status ? st.protective_distance_m : kNaN;
    s.human_speed_m_per_s = have_status ? st.human_speed_m_per_s : kNaN;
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
  evaluate(sc, r);
  return r;
}

}  // namespace cobot_guard
