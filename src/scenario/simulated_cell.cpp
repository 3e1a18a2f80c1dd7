#include "scenario/simulated_cell.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <deque>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "core/clock.hpp"
#include "model/dynamics.hpp"
#include "model/robot_model.hpp"
#include "safety/ssm.hpp"
#include "scenario/cell_sim.hpp"
#include "scenario/monitor_link.hpp"
#include "sim/body.hpp"
#include "sim/ground_truth.hpp"
#include "sim/plant.hpp"
#include "sim/raycast.hpp"
#include "sim/velocity_plant.hpp"

namespace cobot_guard {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Floor position and heading [deg] at t, linear between keyframes, held before and after.
std::pair<Eigen::Vector2d, double> keyframe_at(const std::vector<ScenarioKeyframe>& k, double t) {
  if (t <= k.front().t_s)
    return {k.front().xy_m, k.front().yaw_deg};
  if (t >= k.back().t_s)
    return {k.back().xy_m, k.back().yaw_deg};
  std::size_t i = 1;
  while (k[i].t_s < t)
    ++i;
  const double f = (t - k[i - 1].t_s) / (k[i].t_s - k[i - 1].t_s);
  return {k[i - 1].xy_m + f * (k[i].xy_m - k[i - 1].xy_m),
          k[i - 1].yaw_deg + f * (k[i].yaw_deg - k[i - 1].yaw_deg)};
}

sim::BodyPose pose_at(const ScenarioHuman& h, double t) {
  sim::BodyPose p;
  p.height_m = h.height_m;
  const auto [xy, yaw_deg] = keyframe_at(h.keyframes, t);
  p.xy_m = xy;
  p.yaw_rad = yaw_deg * M_PI / 180.0;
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

/// Every pixel of an organized cloud of `sensor` at `range_m` along its ray, with the sensor's
/// range noise (the covered lens, the blind camera: still a live camera, no two frames alike).
void every_pixel_at(PointCloudSample& cloud, const sim::SensorModel& sensor, double range_m,
                    std::mt19937& rng) {
  std::normal_distribution<double> noise(0.0, std::max(sensor.range_noise_m, 1e-4));
  const sim::PixelRays rays(sensor);
  for (std::uint32_t v = 0; v < cloud.height; ++v) {
    for (std::uint32_t u = 0; u < cloud.width; ++u) {
      const Eigen::Vector3f p =
          (rays.ray_S(static_cast<int>(u), static_cast<int>(v)) * (range_m + noise(rng)))
              .cast<float>();
      std::memcpy(
          cloud.data.data() + std::size_t{v} * cloud.row_step + std::size_t{u} * cloud.point_step,
          p.data(), 12);
    }
  }
}

/// Whether a fault of `kind` is on at t (for a cloud fault, at `sensor`: one naming it or
/// every sensor).
bool fault_active(const Scenario& s, FaultKind kind, double t, int sensor = -1) {
  for (const ScenarioFault& f : s.faults) {
    if (f.kind == kind && t >= f.t_s && t < f.t_s + f.duration_s &&
        (f.sensor < 0 || f.sensor == sensor))
      return true;
  }
  return false;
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

std::vector<sim::TrajectoryPoint> trajectory_of(const Scenario& sc) {
  std::vector<sim::TrajectoryPoint> traj;
  for (std::size_t i = 0; i < sc.trajectory_t_s.size(); ++i)
    traj.push_back({sc.trajectory_t_s[i], sc.trajectory_q[i]});
  return traj;
}

/// The simulated robot brakes as a robot does: its path-consistent stop slows no faster than
/// every joint's acceleration limit allows (the robot model's, physics), whatever the cell's
/// stopping model claims, after the controller's own delay. The monitor's stopping model is a
/// claim about this robot, which the scenarios test, not a property given to the plant.
sim::PlantParams plant_params(const Scenario& sc, const std::vector<sim::TrajectoryPoint>& traj) {
  const CellConfig& cell = sc.cell;
  sim::PlantParams pp;
  const double v_tool_max = max_tool_speed(cell.robot, traj);
  if (!sc.guiding.present && v_tool_max > cell.safety.ssm.max_tool_speed_m_per_s) {
    throw std::invalid_argument("robot.trajectory: the tool reaches " + std::to_string(v_tool_max) +
                                " m/s, over the cell's safety.ssm.max_tool_speed_m_per_s (" +
                                std::to_string(cell.safety.ssm.max_tool_speed_m_per_s) + ")");
  }
  pp.scale_decel_per_s = 0.0;  // the joints alone limit braking
  for (const JointModel& j : cell.robot.joints)
    pp.joint_accel_max.push_back(j.acceleration_max);
  pp.command_delay_s = sc.robot_command_delay_s;
  pp.scale_accel_per_s = 2.0;
  pp.scaling_timeout_s = 0.1;
  pp.loop = sc.loop;
  return pp;
}

sim::VelocityPlantParams guided_params(const Scenario& sc) {
  sim::VelocityPlantParams vp;
  vp.bandwidth_hz = sc.guiding.position_loop_bandwidth_hz;
  vp.command_timeout_s = 0.05;
  return vp;
}

}  // namespace

struct SimulatedCell::World {
  World(const Scenario& s, double robot_rate_hz, bool simulated)
      : sc(s),
        n(s.cell.robot.dof()),
        dt(1.0 / robot_rate_hz),
        simulated_stamps(simulated),
        pp(plant_params(s, trajectory_of(s))),
        plant(trajectory_of(s), pp),
        guided(s.trajectory_q.front(), guided_params(s)),
        geometry(simulated_scene(s.cell)),
        static_boxes(geometry.boxes.size()),
        rng(s.seed),
        link_parameters(n),
        qd_prev(n, 0.0),
        qdd_now(n, 0.0) {
    link_params(s.cell.robot, link_parameters);
    for (const SensorConfig& c : s.cell.sensors)
      cameras.emplace_back(c, s.labels.value_or(false));
  }

  [[nodiscard]] std::int64_t stamp(double t) const {
    return simulated_stamps ? seconds_to_ns(t) : wall_now_ns();
  }

  const Scenario& sc;
  const std::size_t n;
  const double dt;
  const bool simulated_stamps;
  const sim::PlantParams pp;
  sim::RobotPlant plant;
  // A hand-guided robot integrates the monitor's joint velocity commands instead.
  sim::VelocityPlant guided;
  sim::SceneGeometry geometry;
  const std::size_t static_boxes;  ///< the cell's scene; the scenario's objects follow
  std::vector<int> hit_capsule;    ///< per pixel of the last frame rendered
  std::mt19937 rng;
  long steps = 0;
  bool in_contact = false;
  double prev_sep = kNaN;
  bool enable_was = false;
  DynamicsData dyn;
  std::vector<LinkParams> link_parameters;
  std::vector<double> qd_prev, qdd_now;
  std::vector<sim::LabeledCapsule> prev_robot, prev_touchable;
  RobotData data;
  /// Every sensor of the cell, each at its own rate (all start at t = 0).
  struct Camera {
    Camera(const SensorConfig& c, bool labels)
        : model(simulated_sensor(c, labels)), dt(1.0 / c.rate_hz) {}
    sim::SensorModel model;
    double dt = 0.0;
    double next_t = 0.0;
    PointCloudSample cloud, last_cloud;
    bool have_last_cloud = false;
  };
  std::vector<Camera> cameras;
  struct InFlight {
    double deliver_s = 0.0;
    std::size_t sensor = 0;
    PointCloudSample cloud;
  };
  std::deque<InFlight> in_flight;  ///< captured, not yet delivered (sensor_latency_s), in order
};

SimulatedCell::SimulatedCell(const Scenario& sc, double robot_rate_hz, bool simulated_stamps)
    : w_(std::make_unique<World>(sc, robot_rate_hz, simulated_stamps)) {}

SimulatedCell::~SimulatedCell() = default;

void SimulatedCell::on_scaling(double t, double scale) {
  w_->plant.on_scaling(t, scale);
}

void SimulatedCell::on_command(double t, const std::vector<double>& qd) {
  w_->guided.on_command(t, qd);
}

double SimulatedCell::scaling_timeout_s() const noexcept {
  return w_->pp.scaling_timeout_s;
}

CellStep SimulatedCell::step(double t, MonitorLink& link) {
  World& w = *w_;
  const Scenario& sc = w.sc;
  const CellConfig& cell = sc.cell;
  const ScenarioGuiding& guiding = sc.guiding;
  const std::size_t n = w.n;
  const double dt = w.dt;
  const long k = w.steps++;
  CellStep out;
  if (guiding.present) {
    w.guided.step(t + dt, dt);
  } else {
    w.plant.step(t + dt, dt);
    out.finished = w.plant.finished();
  }
  const std::vector<double>& q_now = guiding.present ? w.guided.q() : w.plant.q();
  const std::vector<double>& qd_now = guiding.present ? w.guided.qd() : w.plant.qd();
  forward_kinematics(cell.robot, w.data, q_now);

  // Joint states, with faults.
  JointStateSample js;
  js.stamp_ns = w.stamp(t);
  js.name_count = js.position_count = js.velocity_count = js.effort_count = n;
  // Efforts from the model's inverse dynamics, tau = B qdd + C qd + g, with qdd from the
  // plant's velocity change over the step (what a torque-sensing driver would report).
  for (std::size_t i = 0; i < n; ++i)
    w.qdd_now[i] = (qd_now[i] - w.qd_prev[i]) / dt;
  w.qd_prev = qd_now;
  inverse_dynamics(cell.robot, w.data, w.dyn, w.link_parameters, qd_now, w.qdd_now, cell.robot.g_B);
  for (std::size_t i = 0; i < n; ++i) {
    js.name[i] = cell.robot.joints[i].name;
    js.position[i] = q_now[i];
    js.velocity[i] = qd_now[i];
    js.effort[i] = w.dyn.tau[static_cast<Eigen::Index>(i)];
  }
  if (fault_active(sc, FaultKind::kNanJointState, t))
    js.position[0] = kNaN;
  if (fault_active(sc, FaultKind::kWrongJointCount, t))
    js.position_count = n - 1;
  if (fault_active(sc, FaultKind::kOutOfOrderStamps, t))
    js.stamp_ns -= 1'000'000'000;
  if (!fault_active(sc, FaultKind::kDropJointStates, t))
    link.joint_state(js);

  const Eigen::Vector3d p_WT = cell.X_WB * w.data.X_BT.translation();
  out.tool_W = {p_WT.x(), p_WT.y(), p_WT.z()};
  if (guiding.present)
    write_guiding_inputs(sc, w.data, t, w.stamp(t), w.rng, link, w.enable_was, k);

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
      robot.push_back({cell.X_WB * (w.data.X_BL[i + 1] * c.p_LA),
                       cell.X_WB * (w.data.X_BL[i + 1] * c.p_LB), c.radius_m, 0});
    }
  }
  // The scenario's objects at t, boxes on the floor, and the robot's true distance to each.
  std::vector<Eigen::AlignedBox3d> objects;
  for (const ScenarioObject& o : sc.objects) {
    const Eigen::Vector2d xy = keyframe_at(o.keyframes, t).first;
    const Eigen::Vector3d lo(xy.x() - 0.5 * o.size_m.x(), xy.y() - 0.5 * o.size_m.y(),
                             cell.floor_z_m);
    objects.emplace_back(lo, lo + o.size_m);
    double clearance = std::numeric_limits<double>::infinity();
    for (const sim::LabeledCapsule& r : robot)
      clearance = std::min(clearance, sim::capsule_box_distance(r, objects.back()));
    out.object_clearance_m.push_back(clearance);
  }
  // Ground truth and contacts.
  const sim::TrueSeparation truth = sim::true_separation(touchable, robot);
  out.true_separation_m = truth.distance_m;
  double robot_speed = 0.0;
  for (std::size_t c = 0; c < robot.size() && c < w.prev_robot.size(); ++c) {
    robot_speed = std::max({robot_speed, (robot[c].a - w.prev_robot[c].a).norm() / dt,
                            (robot[c].b - w.prev_robot[c].b).norm() / dt});
  }
  out.robot_speed_m_per_s = robot_speed;
  out.physical_margin_m = kNaN;
  if (!guiding.present && robot_speed > 0.01 && w.prev_robot.size() == robot.size() &&
      w.prev_touchable.size() == touchable.size()) {
    // Every pair of a robot capsule and a human capsule (the binding one need not be the
    // nearest): its true approach speeds, its S_p for the robot's true stop, its margin.
    const SsmParams& ssm = cell.safety.ssm;
    // A person may be seen by one camera alone: the slowest camera's frame period.
    double frame_s = 0.0;
    for (const World::Camera& cam : w.cameras)
      frame_s = std::max(frame_s, cam.dt);
    const double detect_s = frame_s + sc.sensor_latency_s + sc.robot_command_delay_s;
    // Until the stop takes hold the robot may still gather speed (out of a corner, or under a
    // rising scale), as fast as it physically can: its rate r rises at the plant's limit, up to
    // 1, for detect_s. Every point moves at r times its nominal speed (path-consistent), so
    // over detect_s a point of nominal speed v covers v (r t1 + acc t1^2 / 2 + r_top (detect_s
    // - t1)), t1 the time to reach r_top, and it brakes from r_top.
    // The rate of the step that moved the robot (the landing step on a turn moves, though the
    // plant's rate is 0 after it: a nominal speed of 0 there granted the robot no term).
    const double rate = std::max(w.plant.rate(), w.plant.step_rate());
    const double acc = w.plant.rate_rise_limit_per_s();
    const double r_top = std::min(1.0, rate + acc * detect_s);
    const double t1 = acc > 0.0 ? std::min(detect_s, (r_top - rate) / acc) : 0.0;
    const double detect_path = rate * t1 + 0.5 * acc * t1 * t1 + r_top * (detect_s - t1);
    // Braking from r_top at the stop's rate of fall (a braking time taken from the plant's
    // present rate was 0 on the landing step of a turn).
    const double fall = w.plant.rate_fall_limit_per_s();
    const double brake_s = fall > 0.0 && std::isfinite(fall) ? r_top / fall : 0.0;
    const auto at = [](const sim::LabeledCapsule& c, double f) {
      return Eigen::Vector3d(c.a + f * (c.b - c.a));
    };
    const auto param = [](const sim::LabeledCapsule& c, const Eigen::Vector3d& p) {
      const double l2 = (c.b - c.a).squaredNorm();
      return l2 > 0.0 ? std::clamp((p - c.a).dot(c.b - c.a) / l2, 0.0, 1.0) : 0.0;
    };
    double margin = std::numeric_limits<double>::infinity();
    for (std::size_t ri = 0; ri < robot.size(); ++ri) {
      const sim::LabeledCapsule& r_now = robot[ri];
      for (std::size_t hi = 0; hi < touchable.size(); ++hi) {
        const sim::LabeledCapsule& h = touchable[hi];
        const sim::SegmentPair sp = sim::segment_distance(h.a, h.b, r_now.a, r_now.b);
        const double D = sp.distance - h.radius_m - r_now.radius_m;
        if (D - margin > 3.0)
          continue;  // this far, no S_p of a cell robot reaches
        const double f = param(r_now, sp.on_q), g = param(h, sp.on_p);
        const Eigen::Vector3d v_r = (at(r_now, f) - at(w.prev_robot[ri], f)) / dt;
        const Eigen::Vector3d v_h = (at(h, g) - at(w.prev_touchable[hi], g)) / dt;
        const Eigen::Vector3d gap = sp.on_p - sp.on_q;
        const bool apart = gap.norm() > 1e-9;
        const double v_R = apart ? std::max(0.0, v_r.dot(gap.normalized())) : v_r.norm();
        // A cell that measures the human speed assumes the person's own: that point's true
        // speed towards the robot (at least the cell's floor).
        const double v_H_true = apart ? std::max(0.0, -v_h.dot(gap.normalized())) : v_h.norm();
        const double v_R_nominal = rate > 0.0 ? v_R / rate : 0.0;
        const auto separation = [&](double v_H) {
          return v_H * (detect_s + brake_s) + v_R_nominal * detect_path +
                 0.5 * v_R_nominal * r_top * brake_s + ssm.intrusion_distance_m +
                 ssm.robot_uncertainty_m;
        };
        double S = 0.0;
        if (ssm.human_speed_source == HumanSpeedSource::kMeasured) {
          S = separation(std::max(ssm.human_speed_floor_m_per_s, v_H_true));
        } else {
          const double close = separation(ssm.human_speed_close_m_per_s);
          S = close <= ssm.close_distance_m
                  ? close
                  : std::max(ssm.close_distance_m, separation(ssm.human_speed_m_per_s));
        }
        margin = std::min(margin, D - S);
      }
    }
    if (std::isfinite(margin))
      out.physical_margin_m = margin;
  }
  w.prev_robot = robot;
  w.prev_touchable = touchable;
  if (truth.distance_m <= 0.0 && !w.in_contact) {
    const double speed =
        std::isfinite(w.prev_sep) ? std::max(0.0, (w.prev_sep - truth.distance_m) / dt) : 0.0;
    out.contact = ContactEvent{t, truth.region, speed, robot_speed};
  }
  w.in_contact = truth.distance_m <= 0.0;
  w.prev_sep = truth.distance_m;

  // Each camera captures at its rate; each frame reaches the monitor sensor_latency_s later,
  // stamped with its capture time, as a real depth camera's does.
  for (std::size_t c = 0; c < w.cameras.size(); ++c) {
    World::Camera& cam = w.cameras[c];
    const int id = static_cast<int>(c);
    if (t + 1e-12 < cam.next_t)
      continue;
    cam.next_t += cam.dt;
    if (fault_active(sc, FaultKind::kFreezePoints, t, id) && cam.have_last_cloud) {
      cam.last_cloud.stamp_ns = w.stamp(t);
      w.in_flight.push_back({t + sc.sensor_latency_s, c, cam.last_cloud});
    } else if (!fault_active(sc, FaultKind::kDropPoints, t, id)) {
      w.geometry.capsules = people;
      w.geometry.capsules.insert(w.geometry.capsules.end(), robot.begin(), robot.end());
      w.geometry.boxes.resize(w.static_boxes);
      w.geometry.boxes.insert(w.geometry.boxes.end(), objects.begin(), objects.end());
      // A knocked camera stays turned from the knock on (the latest knock of it counts).
      sim::SensorModel model = cam.model;
      for (const ScenarioFault& f : sc.faults) {
        if (f.kind == FaultKind::kKnockSensor && t >= f.t_s && (f.sensor < 0 || f.sensor == id))
          model.X_WS.linear() =
              cam.model.X_WS.linear() *
              Eigen::AngleAxisd(f.angle_deg * M_PI / 180.0, Eigen::Vector3d::UnitX()).matrix();
      }
      sim::render_depth(model, w.geometry, w.rng, w.stamp(t), cam.cloud, &w.hit_capsule);
      // Ground truth of what this frame shows of each person (none under a cloud fault).
      FrameSighting seen{t, c, std::vector<int>(sc.humans.size(), 0)};
      const bool replaced = fault_active(sc, FaultKind::kCoverSensor, t, id) ||
                            fault_active(sc, FaultKind::kBlindSensor, t, id) ||
                            fault_active(sc, FaultKind::kEmptyPoints, t, id);
      for (const int hit : w.hit_capsule) {
        if (!replaced && hit >= 0 && static_cast<std::size_t>(hit) < people.size())
          ++seen.pixels_per_human[static_cast<std::size_t>(hit) / sim::kBodyCapsules];
      }
      out.sightings.push_back(std::move(seen));
      if (fault_active(sc, FaultKind::kOversizedPoints, t, id)) {
        cam.cloud.width += 1;  // sizes no longer add up
      }
      for (const ScenarioFault& f : sc.faults) {
        if (f.kind == FaultKind::kCoverSensor && t >= f.t_s && t < f.t_s + f.duration_s &&
            (f.sensor < 0 || f.sensor == id))
          every_pixel_at(cam.cloud, model, f.range_m, w.rng);
      }
      if (fault_active(sc, FaultKind::kBlindSensor, t, id))
        every_pixel_at(cam.cloud, model, model.range_max_m + 34.0, w.rng);
      if (fault_active(sc, FaultKind::kEmptyPoints, t, id)) {
        cam.cloud.width = cam.cloud.height = 0;
        cam.cloud.row_step = 0;
        cam.cloud.data.clear();
      }
      w.in_flight.push_back({t + sc.sensor_latency_s, c, cam.cloud});
      cam.last_cloud = cam.cloud;
      cam.have_last_cloud = true;
    }
  }
  while (!w.in_flight.empty() && w.in_flight.front().deliver_s <= t + 1e-12) {
    link.cloud(w.in_flight.front().sensor, w.in_flight.front().cloud);
    w.in_flight.pop_front();
  }
  return out;
}

}  // namespace cobot_guard
