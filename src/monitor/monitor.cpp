#include "monitor/monitor.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "core/clock.hpp"
#include "perception/cloud_layout.hpp"
#include "perception/geometry.hpp"
#include "safety/pfl.hpp"

namespace cobot_guard {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

std::array<double, 3> arr(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

/// A person's v_H in the SsmInputs convention (< 0: the ISO 13855 constants): the upper bound
/// of their fit (the law keeps it at or above the floor); without a fit the constants, or,
/// with a floor the track inherited (a merge, a split, a patch leading its person), the floor
/// or the larger constant, whichever is faster (at the larger constant S_p bounds that of the
/// ISO 13855 rule).
double measured_v_H(const SsmParams& ssm, const HumanSpeedEstimate& h) noexcept {
  if (h.known)
    return std::max(0.0, h.upper_m_per_s);
  return h.upper_m_per_s > 0.0 ? std::max(h.upper_m_per_s, ssm.iso_human_speed_max_m_per_s())
                               : -1.0;
}

/// A v_H no pair's falls short of (same convention), for the pruning and the restore: the
/// fastest person's at any link; with anyone's unknown, at least the larger ISO 13855 constant.
double fastest_human_speed(const SsmParams& ssm, const HumanSpeedTracker& tracker) noexcept {
  const HumanSpeedEstimate& f = tracker.fastest();
  const double fastest =
      f.known ? f.upper_m_per_s : std::max(f.upper_m_per_s, ssm.iso_human_speed_max_m_per_s());
  return std::max(0.0, fastest);
}

/// 64-bit FNV-1a over each point's x, y, z bytes (the depth the map rests on; labels, padding
/// and other fields may change in a frozen depth image), with the cloud's size.
std::uint64_t fingerprint(const PointCloudSample& cloud, const CloudLayout& layout) noexcept {
  std::uint64_t h = 1469598103934665603ull;
  const std::size_t points = std::size_t{cloud.width} * cloud.height;
  for (std::size_t i = 0; i < points; ++i) {
    const std::uint8_t* p = cloud.data.data() + (i / cloud.width) * cloud.row_step +
                            (i % cloud.width) * cloud.point_step;
    std::uint32_t x, y, z;
    std::memcpy(&x, p + layout.x_offset, 4);
    std::memcpy(&y, p + layout.y_offset, 4);
    std::memcpy(&z, p + layout.z_offset, 4);
    h = (h ^ ((std::uint64_t{x} << 32) | y)) * 1099511628211ull;
    h = (h ^ z) * 1099511628211ull;
  }
  return h ^ points;
}

/// Appends a reason to the status's, `; ` between reasons (the buffer is reserved).
void add_reason(SafetyStatusSample& status, const char* why) noexcept {
  if (!status.fault_reason.empty())
    status.fault_reason += "; ";
  status.fault_reason += why;
}

/// The robot's capsules in B at joint positions q (forward kinematics into `fk`).
void place_capsules(const RobotModel& robot, std::span<const double> q_at, RobotData& fk,
                    std::vector<CapsuleB>& out) noexcept {
  forward_kinematics(robot, fk, q_at);
  out.clear();  // capacity reserved for every capsule: no allocation
  for (std::size_t i = 0; i < robot.dof(); ++i) {
    for (const Capsule& c : robot.links[i].capsules) {
      CapsuleB b;
      b.a = fk.X_BL[i + 1] * c.p_LA;
      b.b = fk.X_BL[i + 1] * c.p_LB;
      b.radius_m = c.radius_m;
      b.link = static_cast<std::uint16_t>(i + 1);
      out.push_back(b);
    }
  }
}

/// Capsule i's pairs, one per region slot.
std::span<const MapDistance> row_of(const MonitorModel& model, const MonitorData& data,
                                    std::size_t i) noexcept {
  return {data.region_pairs.data() + i * model.region_slots, model.region_slots};
}

/// Whether the robot's joint speeds are known this cycle (reported, or from the positions'
/// change when the driver sends none): the check at the measured speed needs them.
bool speeds_known(const MonitorData& data) noexcept {
  return data.health.joint_state.has_velocity || data.qd_from_positions;
}

/// A new scale's reaction lag (SsmInputs::lag_s): the cell's reaction time, and the speed the
/// robot keeps until then: the measured one, at least the largest scale in flight times the
/// nominal one (speeds known), else the nominal one.
void set_reaction_lag(SsmInputs& in, const MonitorModel& model, const MonitorData& data,
                      double v_measured_m_per_s, double v_nominal_m_per_s) noexcept {
  in.lag_s = model.cell.safety.ssm.reaction_time_s;
  in.v_lag_m_per_s =
      speeds_known(data)
          ? std::max({0.0, v_measured_m_per_s, data.largest_scale_in_flight * v_nominal_m_per_s})
          : v_nominal_m_per_s;
}

/// Joint speeds below which the robot counts as at rest [rad/s or m/s] (encoder noise of a
/// robot holding still is far below).
constexpr double kAtRestJointSpeed = 0.01;

/// Whether the latest valid joint state reports every joint below kAtRestJointSpeed (false
/// without velocities: rest cannot be shown).
bool robot_at_rest(const RobotModel& robot, const MonitorData& data) noexcept {
  if (!data.health.joint_state.has_velocity ||
      data.health.joint_state.fault != JointStateFault::kNone)
    return false;
  for (std::size_t j = 0; j < robot.dof(); ++j) {
    if (!(std::abs(data.qd[j]) < kAtRestJointSpeed))
      return false;
  }
  return true;
}

/// False when the map could not hold every point seen (it would miss part of a person).
/// When the map was true at the earliest: its oldest sensor's frame (kNeverTaken before every
/// sensor has sent one; the input health stops the robot then).
std::int64_t map_taken_ns(const MonitorModel& model, const MonitorData& data) noexcept {
  std::int64_t taken = std::numeric_limits<std::int64_t>::max();
  const std::size_t n = std::min(model.cell.sensors.size(), kMaxSensors);
  for (std::size_t s = 0; s < n; ++s)
    taken = std::min(taken, data.health.human_points[s].taken_ns);
  return n == 0 ? kNeverTaken : taken;
}

bool build_map(const MonitorModel& model, MonitorData& data, const PointCloudSample& cloud,
               const CloudLayout& layout, std::size_t sensor_index, std::int64_t now_ns) {
  const CellConfig& cell = model.cell;
  const SensorConfig& sensor = cell.sensors[sensor_index];
  // The robot's own points are removed where the robot was when the frame was taken: the
  // joint states around the cloud's stamp, interpolated (docs/architecture.md).
  const std::span<double> qc(data.q_cloud.data(), cell.robot.dof());
  const bool placed = data.history.at(cloud.stamp_ns, qc);
  if (placed)
    place_capsules(cell.robot, qc, data.cloud_robot, data.cloud_capsules);
  const std::vector<CapsuleB>& robot_then = placed ? data.cloud_capsules : data.capsules;
  // While guiding, the operator's hands at the handle are not a person to keep away from:
  // points within operator_zone_radius_m of the tool centre point are left out. Only while
  // guiding is active, or armed with the robot at rest (guiding starts from a stop), never
  // merely because the enable is held: pressed while a program runs, or after a stop that
  // blocked guiding, it would hide hands at a moving tool (issue 13 item 14).
  const ZoneB zone{(placed ? data.cloud_robot : data.robot).X_BT.translation(),
                   cell.hand_guiding.operator_zone_radius_m};
  const bool zone_on = data.guiding_active || (data.guiding_wanted && !data.guiding_blocked &&
                                               robot_at_rest(cell.robot, data));
  const MapStats stats = data.map.build(sensor_index, data.decoded, sensor.X_WS, cell.X_WB,
                                        model.scene, robot_then, zone_on ? &zone : nullptr);
  if (stats.dropped > 0)
    return false;
  if (!cell.safety.unlabelled.bands.empty()) {
    // The cell's rule for unlabelled points: the band of the voxel's whole height range above
    // the floor (a voxel across a band boundary stays unknown, the most restrictive).
    const double extent_per_half = cell.X_WB.linear().row(2).cwiseAbs().sum();
    data.map.label_unlabelled([&](const Eigen::Vector3d& c_B, double half_m) {
      const double z = (cell.X_WB * c_B).z() - cell.floor_z_m;
      const double e = half_m * extent_per_half;
      return unlabelled_region(cell.safety.unlabelled, z - e, z + e);
    });
  }
  // A body part against the floor or a box cannot recoil: no contact there (issue 13 item 7).
  if (cell.safety.clamping.configured)
    (void)data.map.mark_clampable(model.scene, cell.X_WB, cell.safety.clamping.distance_m);
  // Space no camera sees is possibly occupied (issue 15): this frame's evidence (only a view
  // checked against its background shows space free), then the set's surface into the map.
  if (data.unseen) {
    std::span<const float> depth;
    std::vector<float>& z = data.depth_z[sensor_index];
    if (sensor.background_check && depth_image(model.backgrounds[sensor_index], cloud, layout, z))
      depth = z;
    // The robot's body at the frame's stamp only when the joint history placed it there.
    data.unseen_stats = data.unseen->update(
        sensor_index, depth, cloud.stamp_ns, now_ns,
        placed ? std::span<const CapsuleB>(data.cloud_capsules) : std::span<const CapsuleB>{},
        data.map.observed_voxels(), data.capsules, zone_on ? &zone : nullptr);
    bool full = false;
    (void)data.map.add_unseen(data.unseen->surface_keys(), zone_on ? &zone : nullptr, full);
    if (full)
      return false;
  }
  if (cell.safety.ssm.human_speed_source == HumanSpeedSource::kMeasured) {
    // The frame's own stamp (acquisition), not its reception: the fit needs the times the
    // frames were taken; bogus stamps (all equal) make the estimate unknown. A map of several
    // sensors mixes capture times: it is tracked only once every sensor's latest frame was
    // captured at one instant (synchronized cameras, within kSyncToleranceNs), at that instant
    // (review of issue 14: at its oldest frame's stamp, consecutive maps shared stamps and
    // every track was cut). Cameras that are not synchronized leave the speed unknown.
    const std::size_t sensors = std::min<std::size_t>(cell.sensors.size(), kMaxSensors);
    std::int64_t oldest = cloud.stamp_ns, newest = cloud.stamp_ns;
    for (std::size_t s = 0; s < sensors; ++s) {
      oldest = std::min(oldest, data.cloud_stamp_ns[s]);
      newest = std::max(newest, data.cloud_stamp_ns[s]);
    }
    if (sensors <= 1 || (newest - oldest <= kSyncToleranceNs && oldest > data.tracked_stamp_ns)) {
      data.tracker.add_frame(oldest, data.map.observed_voxels());
      (void)data.tracker.estimate(data.capsules);
      data.tracked_stamp_ns = oldest;
    }
    // Between two synchronized instants (a camera's frame in, the other's on its way) the
    // tracked map is a frame behind the newest: still current. More, and the speed is unknown.
    double period_s = 0.0;
    for (std::size_t s = 0; s < sensors; ++s)
      period_s = std::max(period_s, 1.0 / cell.sensors[s].rate_hz);
    data.tracking_current =
        data.tracked_stamp_ns != std::numeric_limits<std::int64_t>::min() &&
        newest - data.tracked_stamp_ns <= seconds_to_ns(period_s) + kSyncToleranceNs;
    // Nobody measures a person no camera sees: with possibly occupied voxels in the map, the
    // ISO 13855 speed bounds them.
    const bool unseen_voxels = data.map.voxels().size() > data.map.observed_voxels().size();
    data.v_H_fastest_m_per_s = data.tracking_current && !unseen_voxels
                                   ? fastest_human_speed(cell.safety.ssm, data.tracker)
                                   : std::max(0.0, cell.safety.ssm.iso_human_speed_max_m_per_s());
  }
  return true;
}

bool check_guiding_inputs(const MonitorModel& model, MonitorData& data, std::int64_t now) noexcept {
  const char* why = nullptr;
  if (data.wrench_rx_ns < 0 || now - data.wrench_rx_ns > model.wrench_timeout_ns) {
    why = "hand guiding: no fresh /ft_sensor/wrench (older than timeouts.wrench_s)";
  } else if (!data.wrench_frame_ok) {
    why = "hand guiding: /ft_sensor/wrench frame_id is not the cell's wrench_frame";
  } else {
    const WrenchFault f = check_wrench(model.cell.hand_guiding.params.wrench, data.wrench_S);
    if (f == WrenchFault::kNonFinite)
      why = "hand guiding: /ft_sensor/wrench has a non-finite value";
    else if (f == WrenchFault::kImplausible)
      why = "hand guiding: /ft_sensor/wrench beyond plausible.max_force_n or max_torque_n_m";
  }
  if (why == nullptr)
    return true;
  add_reason(data.status, why);
  return false;
}

/// The hand-guiding step after the mode is decided. `stop_reason_given`: the status already
/// names a hand-guiding problem.
void guide(const MonitorModel& model, MonitorData& data, bool may_move,
           bool stop_reason_given) noexcept {
  const CellConfig& cell = model.cell;
  const std::size_t n = cell.robot.dof();
  const bool guide_now = data.guiding_wanted && !data.guiding_blocked && may_move;
  if (!guide_now) {
    if (data.guiding_active) {
      // Released, stale or stopped: zero at once; the admittance state goes with it, so the
      // next guiding starts from rest (no jump). A stop while the enable is still held needs
      // a release first, so the sensor is never tared while the operator pushes.
      hand_guiding_stop(data.guiding);
      data.guiding_active = false;
      data.send_zero_command = true;
      if (data.guiding_wanted)
        data.guiding_blocked = true;
    }
    if (data.guiding_blocked && data.guiding_wanted && !stop_reason_given)
      add_reason(data.status, "hand guiding stopped: release the enabling device to re-arm");
    return;
  }
  // The admittance steps once per joint state (its control period), and guiding starts on
  // one; an enable or heartbeat cycle in between keeps the last command (the joint-state
  // timeout stops it if they stay away).
  if (!data.new_joint_state) {
    if (data.guiding_active)
      data.status.mode = Mode::kHandGuiding;
    return;
  }
  if (!data.guiding_active) {
    // Guiding starts from a stop (a program running when the enable is pressed keeps running
    // under SSM until the robot is at rest).
    if (!robot_at_rest(cell.robot, data)) {
      add_reason(data.status, "hand guiding waits for the robot to be at rest");
      return;
    }
    // Tare only on the tool at rest: a reading beyond the sensor's offset is someone already
    // pushing (taring it away would turn their letting go into a push the other way).
    if (!hand_guiding_start(model.guiding, data.guiding, cell.robot, data.robot, data.wrench_S)) {
      data.guiding_blocked = true;
      add_reason(data.status,
                 "hand guiding refused: the wrench at the enable is not the tool at rest "
                 "(beyond plausible.tare_max_force_n or tare_max_torque_n_m); release the "
                 "enabling device, let go of the handle, press again");
      return;
    }
    data.guiding_active = true;
  }
  const HandGuidingStep step = hand_guiding_step(
      model.guiding, data.guiding, cell.robot, data.robot, data.dyn,
      std::span<const double>(data.q.data(), n), data.wrench_S, data.status.speed_scaling);
  if (!step.ok) {
    hand_guiding_stop(data.guiding);
    data.guiding_active = false;
    data.guiding_blocked = true;
    data.send_zero_command = true;
    data.status.speed_scaling = 0.0;
    data.status.mode = Mode::kFaultStop;
    add_reason(data.status, "hand guiding: inverse kinematics failed (non-finite)");
    return;
  }
  data.status.mode = Mode::kHandGuiding;
  for (std::size_t i = 0; i < n; ++i)
    data.command[i] = data.guiding.qd_cmd[i];
  data.send_zero_command = false;
}

}  // namespace

const char* limiting_rule_name(LimitingRule rule) noexcept {
  switch (rule) {
    case LimitingRule::kInputHealth:
      return "input_health";
    case LimitingRule::kSsm:
      return "ssm";
    case LimitingRule::kPfl:
      return "pfl";
  }
  return "input_health";
}

MonitorModel::MonitorModel(CellConfig cell_config) : cell(std::move(cell_config)) {
  limits.joint_state_timeout_ns = seconds_to_ns(cell.safety.timeouts.joint_state_s);
  limits.human_points_timeout_ns = seconds_to_ns(cell.safety.timeouts.human_points_s);
  for (std::size_t s = 0; s < cell.sensors.size() && s < kMaxSensors; ++s) {
    limits.sensors.push_back({cell.sensors[s].name, cell.sensors[s].topic});
    backgrounds.push_back(sensor_background(cell, s));
  }
  clock_offset_max_ns = seconds_to_ns(cell.safety.timeouts.clock_offset_max_s);

  modes = ModeParams{seconds_to_ns(cell.safety.resume.hold_s), cell.safety.resume.margin_m};
  scene.floor_z_m = cell.floor_z_m;
  for (const BoxConfig& b : cell.boxes)
    scene.boxes.emplace_back(b.center_m - 0.5 * b.size_m, b.center_m + 0.5 * b.size_m);
  for (const LinkModel& l : cell.robot.links) {
    capsule_count += l.capsules.size();
    moving_mass_kg += l.inertia.mass_kg;
  }
  region_slot.fill(0);
  if (cell.safety.collaboration != Collaboration::kSsm) {
    for (const BodyRegion& r : cell.safety.body_regions) {
      if (r.id != 0 && region_slots < 256)
        region_slot[r.id] = static_cast<std::uint8_t>(region_slots++);
    }
  }
  region_index.fill(-1);
  for (std::size_t k = 0; k < cell.safety.body_regions.size(); ++k) {
    const BodyRegion& r = cell.safety.body_regions[k];
    region_index[r.id] = static_cast<std::int16_t>(k);
    region_permits_contact[r.id] = r.id != 0 && r.transient_force_n.has_value();
  }
  // Rank 0: unknown and undefined ids (the most restrictive); then by v_rel,max (0 for no
  // transient contact), slowest first, at a very light and a very heavy robot.
  const auto rank_at = [&](double m_R, std::array<std::uint8_t, 256>& rank) {
    std::vector<std::pair<double, std::uint8_t>> by_speed;
    for (const BodyRegion& r : cell.safety.body_regions) {
      if (r.id != 0)
        by_speed.emplace_back(permitted_contact_speed(r, m_R, cell.safety.tool_contact_area_m2),
                              r.id);
    }
    std::sort(by_speed.begin(), by_speed.end());
    rank.fill(0);
    for (std::size_t k = 0; k < by_speed.size(); ++k) {
      // Equal speeds share a rank.
      const bool tie = k > 0 && by_speed[k].first == by_speed[k - 1].first;
      rank[by_speed[k].second] = tie ? rank[by_speed[k - 1].second]
                                     : static_cast<std::uint8_t>(std::min<std::size_t>(k + 1, 255));
    }
  };
  rank_at(1e-3, region_rank_light);
  rank_at(1e4, region_rank_heavy);
  if (cell.hand_guiding.configured) {
    guiding = make_hand_guiding(cell.hand_guiding.params);
    enable_timeout_ns = seconds_to_ns(cell.hand_guiding.enable_timeout_s);
    wrench_timeout_ns = seconds_to_ns(cell.hand_guiding.wrench_timeout_s);
  }
}

MonitorData::MonitorData(const MonitorModel& model)
    : map(model.cell.perception,
          std::clamp<std::size_t>(model.cell.sensors.size(), 1, kMaxSensors)),
      tracker(HumanSpeedParams{model.cell.safety.ssm.tracking.window_frames,
                               model.cell.safety.ssm.tracking.confidence_k,
                               model.cell.safety.ssm.tracking.max_gap_s,
                               model.cell.perception.voxel_size_m},
              kMaxTrackedVoxels, model.cell.robot.links.size() + 1),
      modes(model.modes) {
  map.set_region_ranks(model.region_rank_light, model.region_rank_heavy);
  for (std::size_t s = 0; s < model.backgrounds.size(); ++s)
    background_tiles[s].assign(model.backgrounds[s].tile_expected.size(), 0);
  if (model.cell.perception.unseen_possibly_occupied) {
    unseen.emplace(unseen_params(model.cell), unseen_cameras(model.cell), model.cell.X_WB);
    for (std::size_t s = 0; s < model.cell.sensors.size() && s < kMaxSensors; ++s) {
      const SensorConfig& c = model.cell.sensors[s];
      depth_z[s].resize(static_cast<std::size_t>(c.width_px) * c.height_px);
    }
  }
  const std::size_t count = model.capsule_count;
  capsules.reserve(count);
  cloud_capsules.reserve(count);
  region_pairs.resize(count * model.region_slots);
  fcl_bounds.resize(count);
  fcl_each.resize(count);
  nearest.resize(count);
  decoded.p_S.reserve(model.cell.perception.max_points);
  decoded.label.reserve(model.cell.perception.max_points);
  status.fault_reason.reserve(1024);
  for (const std::string& w : model.cell.warnings)
    status.warnings += (status.warnings.empty() ? "" : "; ") + w;
  status.limiting_link.reserve(64);
  status.limiting_rule.reserve(32);
}

double nominal_speed(double measured_m_per_s, double last_scale, bool measured,
                     double bound_m_per_s, double unmeasured_m_per_s) noexcept {
  // Never above the bound: a robot that lags a falling scale (it brakes within its own
  // limits) moves faster than the scale says, and measured / scale would read a nominal speed
  // it cannot have; the closed loop then swung back up when the scale fell below the threshold
  // (Scale.ClosedLoopApproachDoesNotOscillate).
  return measured && last_scale >= kMinScaleForNominal
             ? std::min(bound_m_per_s, std::max(0.0, measured_m_per_s) / last_scale)
             : unmeasured_m_per_s;
}

double nominal_speed(double measured_m_per_s, double last_scale, bool measured,
                     double bound_m_per_s) noexcept {
  return nominal_speed(measured_m_per_s, last_scale, measured, bound_m_per_s, bound_m_per_s);
}

double limited_scale(double allowed, double last_scale, double dt_s, bool moving) noexcept {
  if (!moving)
    return 0.0;
  const double rise_cap = last_scale + kScaleRisePerS * std::clamp(dt_s, 0.0, 0.1);
  return std::min(std::clamp(allowed, 0.0, 1.0), rise_cap);
}

void monitor_take_joint_state(const MonitorModel& model, MonitorData& data,
                              const JointStateSample& sample, std::int64_t now_ns,
                              std::int64_t stamp_clock_ns) noexcept {
  const std::size_t n = model.cell.robot.dof();
  data.new_joint_state = true;
  // Its age: since reception, or since its stamp (plus the clock-offset bound) when older: a
  // driver running late looks fresh by reception alone (issue 13 item 12).
  data.health.joint_state_taken_ns =
      data_taken_ns(now_ns, sample.stamp_ns, stamp_clock_ns, model.clock_offset_max_ns);
  data.health.joint_state = validate_joint_state(
      model.cell.robot, sample, std::span(data.q.data(), n), std::span(data.qd.data(), n));
  if (data.health.joint_state.fault == JointStateFault::kNone &&
      stamp_ahead_ns(sample.stamp_ns, stamp_clock_ns) > model.clock_offset_max_ns) {
    data.health.joint_state.fault = JointStateFault::kStampAhead;
  }
  if (data.health.joint_state.fault == JointStateFault::kNone &&
      sample.stamp_ns < data.last_joint_stamp_ns) {
    data.health.joint_state.fault = JointStateFault::kOutOfOrder;
  }
  // Only an accepted sample moves the order on: one stamp that lies (far ahead, refused) must
  // not make every later, true sample "out of order".
  if (data.health.joint_state.fault == JointStateFault::kNone)
    data.last_joint_stamp_ns = std::max(data.last_joint_stamp_ns, sample.stamp_ns);
  // Velocities must agree with the positions' change since the previous valid sample: the law
  // takes v_R and the tool's speed from them, so a driver reporting zeros (or commanded
  // values) while the robot moves would read as a robot at rest.
  JointStateCheck& check = data.health.joint_state;
  if (check.fault == JointStateFault::kNone && data.have_q_prev &&
      sample.stamp_ns == data.q_prev_stamp_ns) {
    // The same stamp again: a duplicate is harmless, but positions that moved in no time are
    // a stamp that lies (it would also keep the velocity check below from ever running).
    for (std::size_t i = 0; i < n; ++i) {
      if (data.q[i] != data.q_prev[i]) {
        check.fault = JointStateFault::kVelocityMismatch;
        check.joint = i;
        break;
      }
    }
  }
  if (check.fault == JointStateFault::kNone && check.has_velocity && data.have_q_prev &&
      sample.stamp_ns > data.q_prev_stamp_ns &&
      sample.stamp_ns - data.q_prev_stamp_ns <= kVelocityCheckMaxGapNs) {
    const double dt = static_cast<double>(sample.stamp_ns - data.q_prev_stamp_ns) * 1e-9;
    for (std::size_t i = 0; i < n; ++i) {
      const double fd = (data.q[i] - data.q_prev[i]) / dt;
      const double larger = std::max(std::abs(fd), std::abs(data.qd[i]));
      if (std::abs(fd - data.qd[i]) >
          kVelocityMismatchAbsolute + kVelocityMismatchRelative * larger) {
        check.fault = JointStateFault::kVelocityMismatch;
        check.joint = i;
        break;
      }
    }
  }
  // Without velocities the law's nominal speed is its bound, but the check at the measured
  // speed still needs the robot's speed: the positions' change since the previous valid sample
  // (a robot ignoring the scale whose driver sends no velocities went unchecked).
  data.qd_from_positions = false;
  if (check.fault == JointStateFault::kNone && !check.has_velocity && data.have_q_prev &&
      sample.stamp_ns > data.q_prev_stamp_ns &&
      sample.stamp_ns - data.q_prev_stamp_ns <= kVelocityCheckMaxGapNs) {
    const double dt = static_cast<double>(sample.stamp_ns - data.q_prev_stamp_ns) * 1e-9;
    for (std::size_t i = 0; i < n; ++i)
      data.qd[i] = (data.q[i] - data.q_prev[i]) / dt;
    data.qd_from_positions = true;
  }
  if (data.health.joint_state.fault == JointStateFault::kNone) {
    std::copy_n(data.q.begin(), n, data.q_prev.begin());
    data.q_prev_stamp_ns = sample.stamp_ns;
    data.have_q_prev = true;
    place_capsules(model.cell.robot, std::span<const double>(data.q.data(), n), data.robot,
                   data.capsules);
    data.history.push(sample.stamp_ns, std::span<const double>(data.q.data(), n));
  }
}

void monitor_take_cloud(const MonitorModel& model, MonitorData& data, std::size_t sensor_index,
                        const PointCloudSample& cloud, std::int64_t now_ns,
                        std::int64_t stamp_clock_ns) noexcept {
  if (sensor_index >= model.cell.sensors.size() || sensor_index >= kMaxSensors)
    return;  // no such sensor: nothing of it is trusted (its topic is not read)
  InputHealthInputs::Sensor& health = data.health.human_points[sensor_index];
  const CloudLayoutCheck layout = check_cloud_layout(cloud);
  // A frozen sensor re-sends the same image with new stamps: identical depth does not count as
  // fresh data (a real depth image is never bit-identical to the previous one: range noise),
  // whatever its other bytes. Nor are frames equal to any of the last few (a driver
  // alternating two old buffers).
  if (layout.ok && !cloud.data.empty()) {
    const std::uint64_t hash = fingerprint(cloud, layout.layout);
    auto& recent = data.recent_cloud_hashes[sensor_index];
    if (std::find(recent.begin(), recent.end(), hash) != recent.end())
      return;
    std::rotate(recent.rbegin(), recent.rbegin() + 1, recent.rend());
    recent[0] = hash;
  }
  // Its age: since reception, or since its stamp (plus the clock-offset bound) when older: a
  // pipeline running 300 ms late looked fresh by reception alone (issue 13 item 12).
  health.taken_ns =
      data_taken_ns(now_ns, cloud.stamp_ns, stamp_clock_ns, model.clock_offset_max_ns);
  health.valid = false;
  data.v_H_fastest_m_per_s = -1.0;
  const auto fail = [&](const char* why) {
    data.tracker.clear();
    data.tracked_stamp_ns = std::numeric_limits<std::int64_t>::min();
    data.tracking_current = false;
    data.map.clear_sensor(sensor_index);
    health.error = why;
  };
  if (stamp_ahead_ns(cloud.stamp_ns, stamp_clock_ns) > model.clock_offset_max_ns) {
    fail("stamped ahead of the monitor's clock by more than timeouts.clock_offset_max_s");
    return;
  }
  if (!layout.ok) {
    fail(layout.error);
    return;
  }
  // Each sensor's clouds come on its own topic, in its own frame: another's frame there (a
  // misrouted camera) would be placed at the wrong pose.
  const SensorConfig& sensor = model.cell.sensors[sensor_index];
  if (cloud.frame_id != sensor.name) {
    bool known = false;
    for (const SensorConfig& s : model.cell.sensors)
      known = known || s.name == cloud.frame_id;
    fail(known ? "frame_id names another sensor of the cell than this topic's"
               : "frame_id names no sensor of the cell");
    return;
  }
  // A sensor that sees farther than its static cell, or nothing where it must see it (blind,
  // covered, turned away, knocked), reads as an empty cell otherwise (issue 14).
  const BackgroundCheck bg =
      sensor.background_check ? check_background(model.backgrounds[sensor_index], cloud,
                                                 layout.layout, data.background_tiles[sensor_index])
                              : BackgroundCheck{true, 0, ""};
  if (!bg.ok) {
    fail(bg.error);
    return;
  }
  const CloudDecodeCheck d = decode_cloud(
      cloud, layout.layout, model.cell.perception.max_non_finite_fraction, data.decoded);
  if (!d.ok) {
    fail(d.error);
    return;
  }
  data.cloud_stamp_ns[sensor_index] = cloud.stamp_ns;
  try {
    if (!build_map(model, data, cloud, layout.layout, sensor_index, now_ns)) {
      fail("more points than the map holds (perception.max_points): part of the view left out");
      return;
    }
  } catch (...) {
    // OctoMap allocates its nodes: out of memory (or any error there) is no map, so a stop.
    fail("internal error while building the map");
    return;
  }
  health.valid = true;
  health.error = "";
}

void monitor_take_cloud(const MonitorModel& model, MonitorData& data, const PointCloudSample& cloud,
                        std::int64_t now_ns, std::int64_t stamp_clock_ns) noexcept {
  monitor_take_cloud(model, data, 0, cloud, now_ns, stamp_clock_ns);
}

void monitor_take_reset(MonitorData& data, bool reset) noexcept {
  if (reset)
    data.reset_requested = true;
}

void monitor_take_record_failure(MonitorData& data, const char* why) noexcept {
  if (why != nullptr)
    data.record_failure = why;
}

void monitor_latch_at_start(MonitorData& data, const char* why) noexcept {
  data.modes.latch();
  data.start_latch_reason = why;
}

void monitor_take_wrench(const MonitorModel& model, MonitorData& data, const WrenchSample& sample,
                         std::int64_t now_ns) noexcept {
  data.wrench_S = {Eigen::Vector3d(sample.force_n.data()),
                   Eigen::Vector3d(sample.torque_n_m.data())};
  data.wrench_frame_ok = sample.frame_id == model.cell.hand_guiding.wrench_frame;
  data.wrench_rx_ns = now_ns;
}

void monitor_take_enable(MonitorData& data, bool pressed, std::int64_t now_ns) noexcept {
  data.new_enable = true;
  data.enable_pressed = pressed;
  data.enable_rx_ns = now_ns;
}

void monitor_refresh(const MonitorModel& model, MonitorData& data, std::int64_t now_ns) noexcept {
  const bool fresh =
      data.enable_rx_ns >= 0 && now_ns - data.enable_rx_ns <= model.enable_timeout_ns;
  data.guiding_wanted = model.cell.hand_guiding.configured && data.enable_pressed && fresh;
  if (!data.guiding_wanted)
    data.guiding_blocked = false;  // a release (or a stale enable) re-arms
}

double separation_at_measured_speed(const SsmParams& p, double v_m_per_s, const SsmInputs& in,
                                    double v_tool_m_per_s) noexcept {
  SsmInputs now = in;  // a stop decided now: no scale's reaction lag
  now.lag_s = 0.0;
  const SeparationTerms t = protective_separation(p, v_m_per_s, now, v_tool_m_per_s);
  if (!t.known || !std::isfinite(t.S_p()))
    return std::numeric_limits<double>::infinity();
  return t.S_p();
}

double separation_at_measured_speed_up_to(const SsmParams& p, double v_max_m_per_s,
                                          const SsmInputs& in, double v_tool_m_per_s) noexcept {
  // S_p never falls with v (under the ISO 13855 rule it holds at close_distance_m across the
  // switch from the close to the walking speed): S_p at v_max bounds it.
  return separation_at_measured_speed(p, v_max_m_per_s, in, v_tool_m_per_s);
}

PairJudgement monitor_judge_pair(const MonitorModel& model, MonitorData& data,
                                 const MapDistance& pair, double D_pair, bool measured,
                                 double v_tool_nominal, double monitor_latency_s,
                                 double beat) noexcept {
  const CellConfig& cell = model.cell;
  const std::size_t n = cell.robot.dof();
  PairJudgement j;
  j.link = pair.link;
  // v_R: speed of the pair's robot point towards its human point, from the Jacobian there.
  point_jacobian(cell.robot, data.robot, pair.link, pair.p_robot_B, data.dyn.J);
  const Eigen::Vector3d gap = pair.p_human_B - pair.p_robot_B;
  const double gap_norm = gap.norm();
  const bool touching = gap_norm <= 1e-9;
  Eigen::Vector3d u = touching ? Eigen::Vector3d::UnitX() : Eigen::Vector3d(gap / gap_norm);
  double v_bound = 0.0;
  if (touching) {
    // In contact there is no approach direction: the point's whole speed counts (issue 13 item
    // 6; only its x component did), bounded by sum |J_P,k| qd_max,k; the reflected mass along
    // its motion (at rest: the largest of the three axes').
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    for (std::size_t k = 0; k < n; ++k) {
      const auto col = data.dyn.J.block<3, 1>(0, static_cast<Eigen::Index>(k));
      v += col * data.qd[k];
      v_bound += col.norm() * cell.robot.joints[k].velocity_max;
    }
    j.v_measured = v.norm();
    if (j.v_measured > 1e-9) {
      u = v / j.v_measured;
    } else {
      double heaviest = -1.0;
      for (int axis = 0; axis < 3; ++axis) {
        const double m = reflected_mass(data.B_llt, data.dyn.J, Eigen::Vector3d::Unit(axis));
        if (m > heaviest) {
          heaviest = m;
          u = Eigen::Vector3d::Unit(axis);
        }
      }
    }
  } else {
    for (std::size_t k = 0; k < n; ++k) {
      const double along = u.dot(data.dyn.J.block<3, 1>(0, static_cast<Eigen::Index>(k)));
      j.v_measured += along * data.qd[k];
      v_bound += std::abs(along) * cell.robot.joints[k].velocity_max;
    }
  }
  const double v_nominal = nominal_speed(j.v_measured, data.obeyed_scale, measured, v_bound);
  // PFL terms: the body region from the cloud's labels or the cell's rule for unlabelled
  // points (applied to the map); unknown (0, or a label the cell does not define): the most
  // restrictive, no transient contact allowed.
  // data.dyn.J is still this pair's Jacobian; B(q) was factored once for the cycle.
  j.m_reflected = reflected_mass(data.B_llt, data.dyn.J, u);
  j.m_iso = iso_effective_mass(model.moving_mass_kg, cell.robot.payload_kg);
  const double m_R =
      cell.safety.pfl_robot_mass == PflRobotMass::kReflected ? j.m_reflected : j.m_iso;
  const auto v_rel_of = [&](std::uint8_t id) {
    const std::int16_t k_region = model.region_index[id];
    return k_region >= 0 ? permitted_contact_speed(
                               cell.safety.body_regions[static_cast<std::size_t>(k_region)], m_R,
                               cell.safety.tool_contact_area_m2)
                         : 0.0;
  };
  j.region = pair.region;
  j.v_rel_max = v_rel_of(pair.region);
  // A voxel of two regions whose order turns with the robot's mass: the stricter at this one.
  if (pair.two_regions) {
    const double also = v_rel_of(pair.region_also);
    if (also < j.v_rel_max) {
      j.v_rel_max = also;
      j.region = pair.region_also;
    }
  }
  SsmInputs& in = j.in;
  in.distance_m = D_pair;
  in.v_R_nominal_m_per_s = v_nominal;
  in.v_tool_nominal_m_per_s = v_tool_nominal;
  // Measured v_H when the cell asks for it and the tracker knows it (the law keeps it at or
  // above the floor); otherwise the ISO 13855 constants.
  // The person's own (issue 13 item 8: one global speed read someone walking in fast behind a
  // person standing still as the standing one's).
  const bool measures = cell.safety.ssm.human_speed_source == HumanSpeedSource::kMeasured;
  const HumanSpeedEstimate h = measures && data.tracking_current && !pair.unseen
                                   ? data.tracker.person_at(pair.p_human_B, pair.link)
                                   : HumanSpeedEstimate{};
  in.v_H_m_per_s = measured_v_H(cell.safety.ssm, h);
  // The robot's own share of the permitted contact speed: v_rel,max less the human's speed
  // towards it (issue 13 item 8: the relative contact speed is the sum of both), its upper
  // bound when measured (a faster human leaves the robot less), never below the floor (the
  // floor bounds what a measurement may claim, here as in S_h). Under the ISO 13855 constants,
  // and in a cell that measures while its estimate is unknown (too few frames, a gap, a full
  // map), the ISO speed S_h takes at contact, the larger constant (2.0 m/s): more than most
  // regions' v_rel,max, so such contact is held to S_p.
  const double floor = cell.safety.ssm.human_speed_floor_m_per_s;
  const double iso_v_H = cell.safety.ssm.iso_human_speed_max_m_per_s();
  // Unknown in a cell that measures: the ISO speed, or the floor if that is faster (review:
  // a floor above 2.0 m/s gave a known still person less than an unknown one).
  const double v_H_contact = !measures               ? iso_v_H
                             : in.v_H_m_per_s >= 0.0 ? std::max(in.v_H_m_per_s, floor)
                                                     : std::max(iso_v_H, floor);
  const double v_robot_allowed = allowed_robot_speed(j.v_rel_max, v_H_contact);
  if (cell.safety.collaboration != Collaboration::kSsm)
    in.v_allowed_m_per_s = v_robot_allowed;
  in.monitor_latency_s = monitor_latency_s;
  // The inequality at the measured speed (issue 13 item 4 and the review of item 3): a stop
  // commanded now needs S_p at the speed the robot has now, v_measured, whatever scale it was
  // last sent; below it no scale can help: protective stop. Pure SSM pairs only: a region that
  // permits contact is limited to its contact speed instead.
  const bool speeds = speeds_known(data);
  if (speeds && cell.safety.collaboration != Collaboration::kPfl && in.v_allowed_m_per_s <= 0.0) {
    const double S = separation_at_measured_speed(cell.safety.ssm, std::max(0.0, j.v_measured), in,
                                                  data.v_tool_stop_measured);
    j.stop_margin_m = std::isfinite(S) ? D_pair - S : -std::numeric_limits<double>::infinity();
  }
  // A new scale takes effect only after the robot's reaction to it (reaction_time_s), during
  // which the robot keeps its speed (measured; the nominal when the speeds are unknown) and the
  // person comes on: the law chooses the scale for the separation then, S_p plus that lag's
  // (v_H + v) reaction_time_s, so that the robot, once it has followed, still meets S_p (the
  // slowing to the new speed is not in it: the check above catches what that leaves, see
  // docs/safety-case.md).
  set_reaction_lag(in, model, data, j.v_measured, v_nominal);
  if (cell.safety.collaboration != Collaboration::kPfl && beat <= 1.0 &&
      ssm_permits(cell.safety.ssm, in, beat)) {
    j.cannot_bind = true;
    return j;
  }
  j.v = ssm_scale(cell.safety.ssm, in);
  if (cell.safety.collaboration == Collaboration::kPfl) {
    // PFL alone: no separation is kept; the speed at the pair stays within v_rel,max of its
    // body region.
    j.v.alpha = v_nominal > 0.0 ? std::min(1.0, v_robot_allowed / v_nominal) : 1.0;
    j.v.violated = j.v.alpha <= 0.0 && v_nominal > 0.0;
    j.v.contact_speed_binding = true;
  }
  return j;
}

namespace {

/// Latency added to the pruning's S_p for the time one capsule's pass over the voxels may take
/// (the pairs it judges in full read the clock up to that much later) [s].
constexpr double kPruningLatencyMarginS = 0.01;

/// The scales the robot may still be obeying at now: every scale published within the last
/// `window_s` and the one in force at its start (the last one published before it), their
/// smallest and largest. When the ring does not reach back that far: the largest 1 (the
/// reaction lag at full scale), the smallest 0 if the ring is full (the nominal speed then
/// falls back to its bound), else the smallest recorded (start-up).
struct ScalesInFlight {
  double smallest = 0.0, largest = 1.0;
};
ScalesInFlight scales_in_flight(const MonitorData& data, std::int64_t now_ns,
                                double window_s) noexcept {
  const auto window_ns = static_cast<std::int64_t>(window_s * 1e9);
  ScalesInFlight f{data.last_scale, data.last_scale};
  const std::size_t cap = data.recent_scales.size();
  for (std::size_t k = 0; k < data.recent_count; ++k) {
    const MonitorData::PublishedScale& p =
        data.recent_scales[(data.recent_head + cap - 1 - k) % cap];
    f.smallest = std::min(f.smallest, p.scale);
    f.largest = std::max(f.largest, p.scale);
    if (now_ns - p.t_ns >= window_ns)
      return f;  // the one in force when the window opened
  }
  // The ring does not reach back that far: the smallest as recorded (0 when the ring is full),
  // and any scale may still be in flight (a robot obeying an earlier monitor's, review).
  f.largest = 1.0;
  if (data.recent_count == cap)
    f.smallest = 0.0;
  return f;
}

/// Both distance channels, the law at every pair, the verdict into `mi` and the status.
void evaluate_separation(const MonitorModel& model, MonitorData& data, const MonitorClock& clock,
                         ModeInputs& mi) noexcept {
  const CellConfig& cell = model.cell;
  const std::size_t n = cell.robot.dof();
  SafetyStatusSample& status = data.status;
  const double tol = cell.perception.channel_tolerance_m;
  data.pairs_judged = 0;
  const ScalesInFlight flight =
      scales_in_flight(data, clock.now_ns, cell.safety.ssm.reaction_time_s);
  data.obeyed_scale = flight.smallest;
  data.largest_scale_in_flight = flight.largest;
  // Channel B per capsule and region slot (the law runs at every link and, with PFL, every
  // body region); its minimum is the channel's result, valid only if every capsule has a pair.
  data.map.distance_direct_by_region(data.capsules, model.region_slot, model.region_slots,
                                     data.region_pairs);
  MapDistance direct;
  direct.empty = data.map.voxels().empty();
  direct.distance_m = kInf;
  bool direct_valid = true;
  for (std::size_t i = 0; i < data.capsules.size(); ++i) {
    data.nearest[i] = nearest_slot(row_of(model, data, i));
    const MapDistance& pair = row_of(model, data, i)[data.nearest[i]];
    direct_valid = direct_valid && pair.valid;
    if (pair.valid && pair.distance_m < direct.distance_m)
      direct = pair;
    // FCL searches each capsule below channel B's distance plus twice the tolerance: a voxel
    // channel B missed is still found, and a channel B too near disagrees by the margin.
    data.fcl_bounds[i] = pair.valid ? pair.distance_m + 2.0 * tol : kInf;
  }
  direct.valid = direct_valid;
  const MapDistance fcl = data.map.distance_fcl(data.capsules, data.fcl_bounds, data.fcl_each);
  // The law runs at every link on channel B's pair: the channels are compared link by link.
  bool agree = true;
  for (std::size_t i = 0; i < data.capsules.size(); ++i) {
    const MapDistance& pair = row_of(model, data, i)[data.nearest[i]];
    const double b = pair.valid ? pair.distance_m : kNaN, a = data.fcl_each[i];
    agree = agree && ((std::isinf(a) && std::isinf(b)) || std::abs(a - b) <= tol);
  }
  if (!direct.valid || !fcl.valid) {
    mi.fault = true;
    status.fault_reason =
        !fcl.valid ? "distance channel FCL failed" : "direct distance channel failed";
  } else if (!agree) {
    mi.fault = true;
    status.fault_reason = "distance channels disagree beyond channel_tolerance_m";
  }
  const double D = std::min(direct.distance_m, fcl.distance_m);  // the smaller, always
  status.min_distance_m = D;
  data.rule = LimitingRule::kSsm;
  // A touch ends the permitted impact (issue 13 item 7, and its review): the contact speed of
  // a region (ISO/TS 15066 A.3) is the impact's, not a speed to drive on into the body at, and
  // a body part that cannot recoil is pressed harder every millisecond. At the map's D = 0 a
  // protective stop, and until the map has shown the robot clear (nobody, or D beyond a voxel)
  // for resume.hold_s without a break, any map that is not clear stops again: a voxel
  // flickering at the surface, one empty frame (the hand hidden behind the link) or a failed
  // channel (D not finite) do not end it, and the resume hold runs on clear maps only.
  const auto hold_ns = static_cast<std::int64_t>(cell.safety.resume.hold_s * 1e9);
  // An empty map is clear only if the last map that showed somebody had them clear: a hand
  // hidden behind the link, or removed with the robot's own points, is not a hand gone.
  if (!direct.empty)
    data.last_seen_clear = D > cell.perception.voxel_size_m;
  const bool clear = direct.empty ? data.last_seen_clear : D > cell.perception.voxel_size_m;
  if (!direct.empty && D <= 0.0) {
    data.in_contact = true;
    data.contact_clear_since_ns = kNeverTaken;
  } else if (data.in_contact && clear) {
    if (data.contact_clear_since_ns == kNeverTaken)
      data.contact_clear_since_ns = clock.now_ns;
    if (clock.now_ns - data.contact_clear_since_ns >= hold_ns)
      data.in_contact = false;
  } else {
    data.contact_clear_since_ns = kNeverTaken;
  }
  // While a touch is held, anything but a clear map stops (the hold of the mode machine then
  // runs only on clear maps).
  const bool touch_stop = data.in_contact && !clear;
  if (touch_stop) {
    mi.violated = true;
    add_reason(status, "the robot touches a person: a contact ends the permitted impact");
  }
  if (direct.empty) {
    // Nobody in the monitored volume: separation is unbounded (unless a touch is held).
    mi.alpha = data.law_alpha = 1.0;
    mi.restored = !touch_stop;
    status.protective_distance_m = kNaN;
    return;
  }
  status.closest_point_robot_m = arr(direct.p_robot_B);
  status.closest_point_human_m = arr(direct.p_human_B);
  // The nominal speed while the robot runs scaled: the measured speed divided by the scale it
  // runs at; when that scale is small or velocities are not published, a bound
  // (conservative). docs/architecture.md.
  const bool measured = data.health.joint_state.has_velocity;
  // The tool's speed sets the stopping time (the stopping data are the tool's): measured over
  // the scale, or bounded by sum |J_P,j| qd_max,j and the cell's tool speed limit (the
  // joint-limit bound alone would stop a robot at rest from ever gathering speed); hand
  // guiding caps the tool at its own limit.
  point_jacobian(cell.robot, data.robot, n, data.robot.X_BT.translation(), data.dyn.J);
  Eigen::Vector3d v_tool = Eigen::Vector3d::Zero();
  double v_tool_bound = 0.0;
  for (std::size_t j = 0; j < n; ++j) {
    const auto col = data.dyn.J.block<3, 1>(0, static_cast<Eigen::Index>(j));
    v_tool += col * data.qd[j];
    v_tool_bound += col.norm() * cell.robot.joints[j].velocity_max;
  }
  // Measured, the estimate is capped at the joint-limit bound only (joint states beyond their
  // velocity limits are refused by the input-health law), never at the cell's tool speed
  // limit: a robot moving faster than that is a fault (below), not a robot to believe slower.
  const double v_tool_measured = v_tool.norm();
  double v_tool_nominal =
      nominal_speed(v_tool_measured, data.obeyed_scale, measured, v_tool_bound,
                    std::min(v_tool_bound, cell.safety.ssm.max_tool_speed_m_per_s));
  // Hand guiding caps the tool at its guiding limit, but never below the speed measured now
  // (an enable pressed while a program still runs fast does not shorten T_s).
  if (data.guiding_active || data.guiding_wanted) {
    v_tool_nominal =
        std::min(v_tool_nominal,
                 std::max(cell.hand_guiding.params.max_linear_speed_m_per_s, v_tool_measured));
  }
  // The stop of the whole robot, not of the tool alone (issue 13 item 2): a path-consistent
  // stop lasts at least as long as its slowest joint needs at its acceleration limit,
  // |qd_j| / a_j at the nominal joint speeds (a folded arm turning fast: the tool slow, the
  // elbow and joint 1 fast). The tool speed for the stopping time is at least the one whose
  // stop, by the cell's model, lasts that long.
  {
    const bool from_measured = measured && data.obeyed_scale >= kMinScaleForNominal;
    double joint_braking_s = 0.0;
    for (std::size_t j = 0; j < n; ++j) {
      const JointModel& jm = cell.robot.joints[j];
      const double qd_nominal =
          from_measured ? std::min(jm.velocity_max, std::abs(data.qd[j]) / data.obeyed_scale)
                        : jm.velocity_max;
      joint_braking_s = std::max(joint_braking_s, qd_nominal / jm.acceleration_max);
    }
    v_tool_nominal = std::max(
        v_tool_nominal, tool_speed_for_braking_time(cell.safety.ssm.stopping, joint_braking_s));
    // The same at the measured speeds, for the check at the measured speed.
    double measured_braking_s = 0.0;
    for (std::size_t j = 0; j < n; ++j) {
      measured_braking_s = std::max(measured_braking_s,
                                    std::abs(data.qd[j]) / cell.robot.joints[j].acceleration_max);
    }
    data.v_tool_stop_measured = std::max(
        v_tool_measured, tool_speed_for_braking_time(cell.safety.ssm.stopping, measured_braking_s));
  }
  if (speeds_known(data) &&
      v_tool_measured > cell.safety.ssm.max_tool_speed_m_per_s * (1.0 + kSpeedLimitTolerance)) {
    mi.fault = true;
    add_reason(status, "tool faster than safety.ssm.max_tool_speed_m_per_s");
  }
  // Latency: the map is as old as the oldest cloud it rests on, the robot's placement as the last
  // joint state (each by its stamp or reception, the older); the larger enters T_r for both S_h and
  // S_r. This cycle's own work adds to it (none in simulated time: the cell waits).
  const double data_age_s =
      static_cast<double>(clock.now_ns -
                          std::min(map_taken_ns(model, data), data.health.joint_state_taken_ns)) *
      1e-9;
  // Every link is its own constraint (a fast link a little farther away can bind before the
  // closest one): the law at each link's closest pair, the smallest alpha wins. With PFL,
  // every body region at every link: a chest (stricter) or a head (no contact) just behind a
  // hand the link is nearer to still binds. B(q) built and factored once for every pair's
  // reflected mass.
  inertia_matrix(cell.robot, data.robot, data.dyn);
  data.B_llt.compute(data.dyn.B);
  PairJudgement limiting;
  double limiting_alpha = 2.0, limiting_D = 0.0;
  bool any_violated = false;
  data.stop_margin_m = kInf;
  // `fcl_m`: channel A's distance for this pair's capsule when the pair is the capsule's
  // nearest (+inf for its other regions' pairs, which channel A does not see apart).
  // `strictly_lower`: the pair replaces the limiting one only by a smaller alpha (the pairs
  // beyond each capsule's nearest: the status keeps naming the nearest at equal alpha).
  const auto judge = [&](const MapDistance& pair, double fcl_m, bool strictly_lower = false) {
    if (!pair.valid || !std::isfinite(pair.distance_m))
      return;
    // Each link's nearest pair takes the smaller of both channels, as D does.
    const double D_pair = std::min(pair.distance_m, fcl_m);
    // A pair that allows the smallest alpha so far cannot lower it: its full verdict is not
    // needed (at alpha 1, a nearer pair is still judged: the status names the nearest).
    const double beat = limiting_alpha >= 1.0 && D_pair < limiting_D ? 2.0 : limiting_alpha;
    const std::int64_t work_ns =
        clock.read_ns != nullptr ? std::max<std::int64_t>(0, clock.read_ns() - clock.now_ns) : 0;
    const double latency_s = data_age_s + static_cast<double>(work_ns) * 1e-9;
    const PairJudgement j =
        monitor_judge_pair(model, data, pair, D_pair, measured, v_tool_nominal, latency_s, beat);
    data.stop_margin_m = std::min(data.stop_margin_m, j.stop_margin_m);
    if (j.cannot_bind)
      return;
    const double alpha = j.v.violated ? 0.0 : j.v.alpha;
    any_violated = any_violated || j.v.violated;
    if (alpha < limiting_alpha ||
        (!strictly_lower && alpha == limiting_alpha && D_pair < limiting_D)) {
      limiting = j;
      limiting_alpha = alpha;
      limiting_D = D_pair;
    }
  };
  // Each capsule's nearest pair first (the likeliest to bind, so that most of the other
  // regions' pairs are dismissed at the cost of one S_p), then the others.
  for (std::size_t i = 0; i < data.capsules.size(); ++i) {
    const std::span<const MapDistance> row = row_of(model, data, i);
    judge(row[data.nearest[i]], data.fcl_each[i]);
    for (std::size_t k = 0; k < row.size(); ++k) {
      if (k != data.nearest[i])
        judge(row[k], kInf);
    }
  }
  // Every pair that can bind (ISO/TS 15066 5.5.4 holds pair by pair: v_R is the speed towards
  // that human point). A person a little farther from a capsule that moves straight at them
  // binds before a nearer one it moves away from; each capsule's nearest pairs above do not
  // see them. Each capsule against every voxel, pruned without loss:
  // - a voxel whose distance lower bound (centre to axis, less the half diagonal and the
  //   radius) is at least S_p at the capsule's largest nominal point speed, in any direction,
  //   times the smallest alpha so far, cannot lower that alpha;
  // - then the speed towards the voxel, bounded over the whole voxel (the unit normal turns
  //   by at most 2 h / rho within a voxel of half diagonal h seen from rho, and the axis point
  //   moves by at most h), must be able to lower it (ssm_permits at the distance lower bound);
  // - a voxel that passes both is judged in full on its exact pair (segment to box).
  // PFL alone keeps no separation and is not pruned by distance: left to each capsule's
  // nearest pair per body region (docs/safety-case.md).
  if (cell.safety.collaboration != Collaboration::kPfl && limiting_alpha <= 1.0 &&
      model.pair_search != PairSearch::kNearestOnly) {
    const bool prune = model.pair_search == PairSearch::kEveryPair;
    const double half = 0.5 * cell.perception.voxel_size_m;
    const double half_diag = half * std::sqrt(3.0);
    const bool use_measured = measured && data.obeyed_scale >= kMinScaleForNominal;
    for (const CapsuleB& c : data.capsules) {
      // Alpha 0 is final only with a stop: alpha 0 within a pair's reaction lag is no stop,
      // and a voxel farther on may still fail the check at the measured speed (review).
      if (limiting_alpha <= 0.0 && (any_violated || data.stop_margin_m < 0.0))
        break;
      const double alpha_star = limiting_alpha;
      point_jacobian(cell.robot, data.robot, c.link, c.a, data.J_a);
      point_jacobian(cell.robot, data.robot, c.link, c.b, data.J_b);
      Eigen::Vector3d v_a = Eigen::Vector3d::Zero(), v_b = Eigen::Vector3d::Zero();
      double bound_a = 0.0, bound_b = 0.0, bound_change = 0.0;
      for (std::size_t k = 0; k < n; ++k) {
        const auto ka = static_cast<Eigen::Index>(k);
        const Eigen::Vector3d ja = data.J_a.block<3, 1>(0, ka), jb = data.J_b.block<3, 1>(0, ka);
        const double qd_max = cell.robot.joints[k].velocity_max;
        v_a += ja * data.qd[k];
        v_b += jb * data.qd[k];
        bound_a += ja.norm() * qd_max;
        bound_b += jb.norm() * qd_max;
        bound_change += (jb - ja).norm() * qd_max;
      }
      const double length = (c.b - c.a).norm();
      // The largest nominal speed of any point of the capsule: J is affine along the axis, so
      // its norms are largest at an end; the surface adds only motion across the normal.
      const double scale = data.obeyed_scale;
      const double v_largest = use_measured ? std::min(std::max(bound_a, bound_b),
                                                       std::max(v_a.norm(), v_b.norm()) / scale)
                                            : std::max(bound_a, bound_b);
      // Measured: the point speeds over the scale (their change along the axis likewise), not
      // capped here, so that the turn of the normal is bounded by the speed itself.
      const double v_point_max =
          use_measured ? std::max(v_a.norm(), v_b.norm()) / scale : std::max(bound_a, bound_b);
      const double v_change = use_measured ? (v_b - v_a).norm() / scale : bound_change;
      SsmInputs in = limiting.in;                 // the tool and the latency as the pairs have them
      in.v_H_m_per_s = data.v_H_fastest_m_per_s;  // every person's v_H at most
      in.v_allowed_m_per_s = 0.0;  // plain SSM: the larger S_p, so the pruning stays safe
      // The latency read now (not the limiting pair's, read earlier), plus 10 ms for this
      // capsule's own pass: its pairs judged in full read the clock later still.
      const std::int64_t work_now_ns =
          clock.read_ns != nullptr ? std::max<std::int64_t>(0, clock.read_ns() - clock.now_ns) : 0;
      in.monitor_latency_s =
          std::max(in.monitor_latency_s, data_age_s + static_cast<double>(work_now_ns) * 1e-9) +
          kPruningLatencyMarginS;
      // The reaction lag at the capsule's largest point speed (measured, or nominal when the
      // speeds are unknown): at least the lag of any of its pairs.
      set_reaction_lag(in, model, data, std::max(v_a.norm(), v_b.norm()), v_largest);
      const SeparationTerms at_reach = protective_separation(
          cell.safety.ssm, alpha_star * v_largest, in, alpha_star * v_tool_nominal);
      const double reach = at_reach.S_p();
      // Nor can it fail the check at the measured speed when D_low is at least S_p at the
      // capsule's largest measured point speed, the robot's reaction granted.
      // Once some pair has failed it, the verdict is a protective stop whatever the others give
      // (the status's margin is then the smallest found, not necessarily the smallest).
      const bool check_on = speeds_known(data);
      const double reach_now = check_on ? separation_at_measured_speed_up_to(
                                              cell.safety.ssm, std::max(v_a.norm(), v_b.norm()), in,
                                              data.v_tool_stop_measured)
                                        : 0.0;
      // A stopping model that cannot answer prunes nothing: every voxel judged in full.
      const bool prunable =
          prune && at_reach.known && std::isfinite(reach) && std::isfinite(reach_now);
      // By blocks (HumanMap::voxel_blocks): a block whose ball bounds every voxel's D_low at
      // or beyond the reach is skipped whole, the same test as each of its voxels' below.
      const std::span<const Voxel> voxels = data.map.voxels();
      const std::span<const std::uint32_t> members = data.map.block_members();
      for (const VoxelBlock& blk : data.map.voxel_blocks()) {
        if (prunable) {
          const double rho_b = (blk.c_B - closest_on_segment(c.a, c.b, blk.c_B)).norm();
          if (rho_b - blk.radius_m - half_diag - c.radius_m >=
              (data.stop_margin_m >= 0.0 ? std::max(reach, reach_now) : reach))
            continue;
        }
        for (std::uint32_t m_k = blk.begin; m_k < blk.end; ++m_k) {
          const Voxel& vx = voxels[members[m_k]];
          if (model.region_slot[vx.region] >= model.region_slots)
            continue;
          const Eigen::Vector3d p_c = closest_on_segment(c.a, c.b, vx.c_B);
          const Eigen::Vector3d gap = vx.c_B - p_c;
          const double rho = gap.norm();
          const double D_low = rho - half_diag - c.radius_m;
          if (prunable && D_low >= (data.stop_margin_m >= 0.0 ? std::max(reach, reach_now) : reach))
            continue;
          if (prunable && D_low > 1e-3) {
            const Eigen::Vector3d u = gap / rho;
            const double turn = 2.0 * half_diag / (rho - half_diag);
            const double t = length > 0.0 ? (p_c - c.a).dot(c.b - c.a) / (length * length) : 0.0;
            const double shift = length > 0.0 ? half_diag / length : 0.0;
            double v_towards = 0.0;
            if (use_measured) {
              const Eigen::Vector3d v_p = v_a + t * (v_b - v_a);
              v_towards = std::max(0.0, u.dot(v_p) / scale) + turn * v_point_max + shift * v_change;
            } else {
              for (std::size_t k = 0; k < n; ++k) {
                const auto ka = static_cast<Eigen::Index>(k);
                const Eigen::Vector3d ja = data.J_a.block<3, 1>(0, ka);
                const Eigen::Vector3d jb = data.J_b.block<3, 1>(0, ka);
                v_towards +=
                    std::abs(u.dot(ja + t * (jb - ja))) * cell.robot.joints[k].velocity_max;
              }
              v_towards += turn * v_point_max + shift * v_change;
            }
            in.distance_m = D_low;
            in.v_R_nominal_m_per_s = std::min(v_towards, v_largest);
            // The check at the measured speed, with the measured speed towards the voxel bounded
            // the same way (unscaled).
            bool measured_ok = true;
            if (check_on && data.stop_margin_m >= 0.0 && D_low < reach_now) {
              const Eigen::Vector3d v_p = v_a + t * (v_b - v_a);
              const double v_now = std::max(0.0, u.dot(v_p)) +
                                   turn * std::max(v_a.norm(), v_b.norm()) +
                                   shift * (v_b - v_a).norm();
              measured_ok = D_low >= separation_at_measured_speed_up_to(cell.safety.ssm, v_now, in,
                                                                        data.v_tool_stop_measured);
            }
            if (measured_ok && ssm_permits(cell.safety.ssm, in, alpha_star))
              continue;
          }
          // Its exact pair, judged in full; it replaces the limiting pair only by a smaller alpha.
          const MapDistance pair = capsule_voxel_pair(c, vx, cell.perception.voxel_size_m);
          ++data.pairs_judged;
          judge(pair, kInf, /*strictly_lower=*/true);
        }
      }
    }
  }
  const SsmVerdict& v = limiting.v;
  status.body_region_id = limiting.region;
  if (limiting.link >= 1)
    status.limiting_link = cell.robot.links[limiting.link - 1].name;
  status.v_rel_max_m_per_s = limiting.v_rel_max;
  status.effective_mass_kg = limiting.m_iso;
  status.reflected_mass_kg = limiting.m_reflected;
  data.rule = v.contact_speed_binding ? LimitingRule::kPfl : LimitingRule::kSsm;
  mi.alpha = data.law_alpha = limiting_alpha <= 1.0 ? limiting_alpha : 0.0;
  mi.violated = touch_stop || any_violated || limiting_alpha > 1.0;
  status.measured_speed_margin_m = std::isfinite(data.stop_margin_m) ? data.stop_margin_m : kNaN;
  if (data.stop_margin_m < 0.0 && !mi.violated) {  // the standstill reason first, when both
    mi.violated = true;
    add_reason(status,
               "the robot is faster than the scale allows: distance below S_p at its measured "
               "speed");
  }
  // Restored (to leave a protective stop): every pair of a region that permits no contact (all
  // pairs under pure SSM) at least S_p at standstill plus the margin away; S_p at standstill is
  // the same for every pair. With PFL a hand that may be touched at its contact speed may stay
  // closer (its pairs limit the speed instead): the whole map's D kept a robot stopped for good
  // once a hand rested within the margin.
  double D_restore = D;
  if (cell.safety.collaboration != Collaboration::kSsm) {
    D_restore = kInf;
    for (const MapDistance& p : data.region_pairs) {
      const bool no_contact = !model.region_permits_contact[p.region] ||
                              (p.two_regions && !model.region_permits_contact[p.region_also]);
      if (p.valid && no_contact)
        D_restore = std::min(D_restore, p.distance_m);
    }
  }
  // At the fastest person's v_H: every pair's S_p at standstill at most.
  SsmInputs restore_in = limiting.in;
  restore_in.v_H_m_per_s = data.v_H_fastest_m_per_s;
  const double sp0 = protective_separation(cell.safety.ssm, 0.0, restore_in).S_p();
  mi.restored = !touch_stop && D_restore >= sp0 + cell.safety.resume.margin_m;
  status.protective_distance_m = v.at_alpha.S_p();
  status.human_speed_m_per_s = v.at_alpha.v_H;
  status.robot_speed_m_per_s = std::max(0.0, limiting.v_measured);
  if (mi.violated && status.fault_reason.empty())
    status.fault_reason = "separation violated: distance below S_p at standstill";
}

}  // namespace

bool monitor_due(const MonitorData& data, std::int64_t now_ns, std::int64_t heartbeat_ns) noexcept {
  return data.new_joint_state || data.new_enable || now_ns - data.last_eval_ns >= heartbeat_ns;
}

MonitorOutput monitor_evaluate(const MonitorModel& model, MonitorData& data,
                               const MonitorClock& clock) noexcept {
  const CellConfig& cell = model.cell;
  SafetyStatusSample& status = data.status;
  const std::int64_t now = clock.now_ns;
  data.health.now_ns = now;
  status.fault_reason.clear();
  status.limiting_link.clear();
  bool inputs_ok = inputs_healthy(cell.robot, model.limits, data.health, status.fault_reason);
  if (data.record_failure != nullptr) {  // the safety record is an input too
    add_reason(status, data.record_failure);
    inputs_ok = false;
  }
  ModeInputs mi;
  mi.now_ns = now;
  mi.inputs_valid = inputs_ok;
  mi.reset_requested = data.reset_requested;
  // The restart interlock (perception.unseen.reset_confirms_clear): a reset while the robot is
  // held is the operator's word that nobody is in unseen space, taken only when every input is
  // valid, the robot is in a stop (the last scale published 0), nobody is in view (the cell is
  // seen empty: the set would drop people in view) and every camera has shown its evidence
  // (before that the set has no time to grow from). The map keeps the set's surface until the
  // next frame, and the restore's hold starts again (below). Review (helper-22).
  const char* confirm_note = nullptr;
  bool confirmed = false;
  if (data.reset_requested && data.unseen && cell.perception.unseen_reset_confirms_clear) {
    if (!inputs_ok)
      confirm_note = "reset not taken as the all-clear of unseen space: inputs not valid";
    else if (status.speed_scaling != 0.0 ||
             (status.mode != Mode::kProtectiveStop && status.mode != Mode::kFaultStop))
      confirm_note = "reset not taken as the all-clear of unseen space: the robot is not stopped";
    else if (!data.map.observed_voxels().empty())
      confirm_note = "reset not taken as the all-clear of unseen space: somebody is in view";
    else if (!data.unseen->confirm_clear())
      confirm_note =
          "reset not taken as the all-clear of unseen space: not every camera has "
          "shown a frame yet";
    else {
      confirmed = true;
      ++data.unseen_confirmations;
      confirm_note = "reset taken as the all-clear of unseen space (restart interlock)";
    }
  }
  data.reset_requested = false;
  status.min_distance_m = kNaN;
  status.measured_speed_margin_m = kNaN;
  data.law_alpha = 0.0;
  status.protective_distance_m = kNaN;
  status.closest_point_robot_m = {kNaN, kNaN, kNaN};
  status.closest_point_human_m = {kNaN, kNaN, kNaN};
  status.human_speed_m_per_s = kNaN;
  status.robot_speed_m_per_s = kNaN;
  status.v_rel_max_m_per_s = kNaN;
  status.effective_mass_kg = kNaN;
  status.reflected_mass_kg = kNaN;
  status.body_region_id = 0;
  data.rule = LimitingRule::kInputHealth;
  if (inputs_ok)
    evaluate_separation(model, data, clock, mi);
  if (confirmed)
    mi.restored = false;  // the hold counts from the confirmation's next frames
  bool guiding_reason = false;
  if (data.guiding_wanted && !data.guiding_blocked && !check_guiding_inputs(model, data, now)) {
    mi.fault = true;  // a bad wrench while guiding is a fault (latched, reset needed)
    data.guiding_blocked = true;
    guiding_reason = true;
  }
  status.mode = data.modes.update(mi);
  const bool faulty = !mi.inputs_valid || mi.fault;
  if (faulty && !data.fault_active)
    ++data.fault_onsets;
  data.fault_active = faulty;
  if (data.modes.latched() && status.fault_reason.empty())
    status.fault_reason =
        data.start_latch_reason != nullptr
            ? data.start_latch_reason
            : "fault latched: send a reset (cobot-guard reset) once inputs are valid";
  if (!data.modes.latched())
    data.start_latch_reason = nullptr;
  if (status.mode == Mode::kProtectiveStop && status.fault_reason.empty())
    status.fault_reason = "protective stop: waiting for the separation to be restored";
  const bool moving = status.mode == Mode::kNormal || status.mode == Mode::kReduced;
  // moveit_servo's lesson inverted: the scale is decided here, then written once. The scale
  // falls at once but rises no faster than kScaleRisePerS: a robot follows a rising scale with
  // its own acceleration limit, and a command it cannot follow yet would make the measured
  // speed over the commanded scale underestimate the nominal speed (and the scale overshoot,
  // then fall back: oscillation). Lower is never less safe.
  const double dt_s = static_cast<double>(now - data.last_eval_ns) * 1e-9;
  const double allowed = std::clamp(mi.alpha, 0.0, 1.0);
  status.speed_scaling = limited_scale(mi.alpha, data.last_scale, dt_s, moving);
  if (moving && status.speed_scaling < allowed && status.fault_reason.empty())
    status.fault_reason = "scale ramping up (at most 2 per second)";
  if (status.mode == Mode::kReduced && status.fault_reason.empty()) {
    status.fault_reason = data.rule == LimitingRule::kPfl
                              ? "reduced to the body region's permitted contact speed (PFL)"
                              : "reduced by speed-and-separation monitoring";
  }
  if (data.enable_pressed && !cell.hand_guiding.configured && status.fault_reason.empty())
    status.fault_reason = "hand guiding enable ignored: the cell has no hand_guiding section";
  if (confirm_note != nullptr) {  // an operator's reset, rare: the status says what it did
    if (!status.fault_reason.empty())
      status.fault_reason += "; ";
    status.fault_reason += confirm_note;
  }
  guide(model, data, moving, guiding_reason);
  status.limiting_rule = limiting_rule_name(data.rule);
  data.last_scale = status.speed_scaling;
  data.recent_scales[data.recent_head] = {now, status.speed_scaling};
  data.recent_head = (data.recent_head + 1) % data.recent_scales.size();
  data.recent_count = std::min(data.recent_count + 1, data.recent_scales.size());
  data.last_eval_ns = now;
  data.new_joint_state = false;
  data.new_enable = false;
  return {status.speed_scaling, status.mode};
}

std::span<const double> monitor_command(const MonitorModel& model, MonitorData& data) noexcept {
  const std::size_t n = model.cell.robot.dof();
  if (data.guiding_active)
    return {data.command.data(), n};
  if (data.send_zero_command) {
    std::fill(data.command.begin(), data.command.end(), 0.0);
    data.send_zero_command = false;
    return {data.command.data(), n};
  }
  return {};
}

}  // namespace cobot_guard
