#include "service/service.hpp"

#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>

#include "core/clock.hpp"
#include "guiding/hand_guiding.hpp"
#include "model/dynamics.hpp"
#include "model/joint_history.hpp"
#include "model/robot_model.hpp"
#include "perception/cloud_decode.hpp"
#include "perception/cloud_layout.hpp"
#include "perception/human_map.hpp"
#include "perception/human_speed.hpp"
#include "safety/input_health.hpp"
#include "safety/modes.hpp"
#include "safety/pfl.hpp"
#include "safety/ssm.hpp"
#include "transport/transport.hpp"

namespace cobot_guard {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// Voxels per frame the human-speed tracker keeps (a person is some 500 to 2000 at 4 cm); a
/// fuller map makes the estimate unknown, so the ISO 13855 constants apply.
constexpr std::size_t kMaxTrackedVoxels = 20000;
/// Fastest rise of the published scale [1/s] (0 to 1 in 0.5 s).
constexpr double kScaleRisePerS = 2.0;
/// Below this previous scale the measured speed says nothing about the nominal speed.
constexpr double kMinScaleForNominal = 0.1;

std::array<double, 3> arr(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

/// 64-bit FNV-1a over 8-byte words (and the tail bytes): cheap enough for a 5 MB cloud.
std::uint64_t fingerprint(const std::vector<std::uint8_t>& data) noexcept {
  std::uint64_t h = 1469598103934665603ull;
  std::size_t i = 0;
  for (; i + 8 <= data.size(); i += 8) {
    std::uint64_t w;
    std::memcpy(&w, data.data() + i, 8);
    h = (h ^ w) * 1099511628211ull;
  }
  for (; i < data.size(); ++i)
    h = (h ^ data[i]) * 1099511628211ull;
  return h ^ data.size();
}
}  // namespace

struct Service::Impl {
  Impl(const CellConfig& c, const ServiceOptions& o)
      : cell(c),
        options(o),
        participant(o.domain, o.dds_config),
        joint_reader(participant, "/joint_states", transport::qos::sensor_input()),
        cloud_reader(participant, "/human/points", transport::qos::sensor_input()),
        reset_reader(participant, "/safety/reset", transport::qos::command_input()),
        wrench_reader(participant, "/ft_sensor/wrench", transport::qos::sensor_input()),
        enable_reader(participant, "/hand_guiding/enable", transport::qos::command_input()),
        command_writer(participant, "/hand_guiding/joint_velocity_cmd",
                       transport::qos::command_input()),
        scaling_writer(participant, "/safety/speed_scaling",
                       transport::qos::safety_output(2 * o.heartbeat_ns, 4 * o.heartbeat_ns)),
        status_writer(participant, "/safety/status",
                      transport::qos::safety_output(2 * o.heartbeat_ns, 4 * o.heartbeat_ns)),
        waitset(participant),
        map(c.perception),
        tracker(
            HumanSpeedParams{c.safety.ssm.tracking.window_frames,
                             c.safety.ssm.tracking.confidence_k, c.safety.ssm.tracking.max_gap_s},
            kMaxTrackedVoxels),
        modes(ModeParams{seconds_to_ns(c.safety.resume.hold_s), c.safety.resume.margin_m}) {
    waitset.attach(joint_reader.handle());
    waitset.attach(cloud_reader.handle());
    waitset.attach(reset_reader.handle());
    waitset.attach(enable_reader.handle());
    if (o.sim_time) {
      clock_reader.emplace(participant, "/clock", transport::qos::sensor_input());
      // Every input is answered in simulated time, so every input wakes the loop. Live, the
      // wrench (often 1 kHz) is read when a joint state comes, without waking it.
      waitset.attach(clock_reader->handle());
      waitset.attach(wrench_reader.handle());
    }
    if (c.hand_guiding.configured) {
      guiding_model = make_hand_guiding(c.hand_guiding.params);
      enable_timeout_ns = seconds_to_ns(c.hand_guiding.enable_timeout_s);
      wrench_timeout_ns = seconds_to_ns(c.hand_guiding.wrench_timeout_s);
    }
    command.data.assign(c.robot.dof(), 0.0);
    wrench_sample.frame_id.reserve(64);
    limits.joint_state_timeout_ns = seconds_to_ns(cell.safety.timeouts.joint_state_s);
    limits.human_points_timeout_ns = seconds_to_ns(cell.safety.timeouts.human_points_s);
    status.fault_reason.reserve(1024);
    status.limiting_link.reserve(64);
    decoded.p_S.reserve(c.perception.max_points);
    decoded.label.reserve(c.perception.max_points);
    cloud.data.reserve(c.perception.max_points * 32);
    scene.floor_z_m = c.floor_z_m;
    for (const BoxConfig& b : c.boxes) {
      scene.boxes.emplace_back(b.center_m - 0.5 * b.size_m, b.center_m + 0.5 * b.size_m);
    }
    std::size_t count = 0;
    for (const LinkModel& l : c.robot.links)
      count += l.capsules.size();
    capsules.reserve(count);
    cloud_capsules.reserve(count);
    // With PFL, every body region is its own constraint at every link: one slot per configured
    // region; slot 0 holds the unknown (unlabelled, or a label the cell does not define: the
    // most restrictive). Pure SSM: one slot for everybody.
    region_slot.fill(0);
    if (c.safety.collaboration != Collaboration::kSsm) {
      for (const BodyRegion& r : c.safety.body_regions) {
        if (r.id != 0 && region_slots < kMaxRegionSlots)
          region_slot[r.id] = static_cast<std::uint8_t>(region_slots++);
      }
    }
    region_pairs.resize(count * region_slots);
    fcl_bounds.resize(count);
    fcl_each.resize(count);
    nearest.resize(count);
  }

  void take_inputs(std::int64_t now, ServiceCounters& counters);
  void process_cloud(std::int64_t now);
  void update_capsules();
  /// The law at one robot-human pair (one link's closest point).
  struct PairJudgement {
    SsmVerdict v;
    SsmInputs in;
    double v_measured = 0.0;  ///< towards the human, measured
    double v_rel_max = 0.0;
    double m_iso = 0.0;
    double m_reflected = 0.0;
    std::uint8_t region = 0;
    std::uint16_t link = 0;
    bool cannot_bind = false;  ///< allows the alpha to beat: no verdict computed
  };
  /// `beat`: the smallest alpha so far (> 1: none); a pair that allows it is only marked
  /// cannot_bind.
  PairJudgement judge_pair(const MapDistance& pair, double D_pair, bool measured_nominal,
                           double v_tool_nominal, std::int64_t start_ns, double beat);
  /// The robot's capsules in B at joint positions q (forward kinematics into `fk`).
  void place_capsules(std::span<const double> q_at, RobotData& fk, std::vector<CapsuleB>& out);
  void evaluate(std::int64_t now);
  [[nodiscard]] bool check_guiding_inputs(std::int64_t now);
  /// Appends a reason to the status's, `; ` between reasons (the buffer is reserved).
  void add_reason(const char* why) {
    if (!status.fault_reason.empty())
      status.fault_reason += "; ";
    status.fault_reason += why;
  }
  /// The latest /ft_sensor/wrench sample as a Wrench in S.
  [[nodiscard]] Wrench raw_wrench() const noexcept {
    return {Eigen::Vector3d(wrench_sample.force_n.data()),
            Eigen::Vector3d(wrench_sample.torque_n_m.data())};
  }
  void guide(bool may_move, bool new_joint_state);
  void publish(std::int64_t start_ns, std::int64_t wall_start_ns, ServiceCounters& counters);
  void cycle(ServiceCounters& counters);

  const CellConfig& cell;
  ServiceOptions options;
  transport::Participant participant;
  transport::Reader<JointStateSample> joint_reader;
  transport::Reader<PointCloudSample> cloud_reader;
  transport::Reader<transport::BoolSample> reset_reader;
  transport::Reader<WrenchSample> wrench_reader;
  transport::Reader<transport::BoolSample> enable_reader;
  transport::Writer<transport::Float64ArraySample> command_writer;
  std::optional<transport::Reader<transport::ClockSample>> clock_reader;  ///< sim_time only
  transport::Writer<transport::Float64Sample> scaling_writer;
  transport::Writer<SafetyStatusSample> status_writer;
  transport::Waitset waitset;

  InputHealthLimits limits;
  InputHealthInputs health;
  JointStateSample joint_state;
  PointCloudSample cloud;
  DecodedCloud decoded;
  HumanMap map;
  HumanSpeedTracker tracker;
  HumanSpeedEstimate human_speed;  ///< of the latest map
  SceneW scene;
  std::vector<CapsuleB> capsules;  ///< at the newest joint state (distance)
  /// Each capsule's closest pair per region slot: [capsule * region_slots + slot].
  std::vector<MapDistance> region_pairs;
  std::array<std::uint8_t, 256> region_slot{};  ///< slot of each region id
  std::size_t region_slots = 1;
  std::vector<double> fcl_bounds;    ///< FCL's search bound per capsule (from channel B)
  std::vector<double> fcl_each;      ///< FCL's distance per capsule
  std::vector<std::size_t> nearest;  ///< each capsule's nearest region slot this cycle
  /// Capsule i's pairs, one per region slot.
  [[nodiscard]] std::span<const MapDistance> row_of(std::size_t i) const noexcept {
    return {region_pairs.data() + i * region_slots, region_slots};
  }
  Eigen::LLT<MatrixXn> B_llt{MatrixXn::Identity(kMaxJoints, kMaxJoints)};  ///< this cycle's B
  JointHistory history;                  ///< recent joint states with their stamps
  std::vector<CapsuleB> cloud_capsules;  ///< at the cloud's stamp (self-filter)
  RobotData cloud_data;
  std::array<double, kMaxJoints> q_cloud{};
  std::int64_t cloud_rx_ns = -1;
  std::uint64_t last_cloud_hash = 0;
  std::int64_t last_joint_stamp_ns = std::numeric_limits<std::int64_t>::min();
  bool reset_requested = false;
  bool new_joint_state = false;  ///< this cycle took a valid-or-not joint state
  bool new_enable = false;       ///< this cycle took an enable sample
  std::int64_t sim_now_ns = 0;   ///< latest /clock (sim_time)
  std::int64_t last_eval_ns = std::numeric_limits<std::int64_t>::min() / 2;
  std::array<double, kMaxJoints> q{};
  std::array<double, kMaxJoints> qd{};
  RobotData data;
  DynamicsData dyn;
  ModeMachine modes;
  double last_scale = 0.0;
  double moving_mass_kg = 0.0;  ///< M of ISO/TS 15066's m_R = M/2 + m_L
  SafetyStatusSample status;
  // Hand guiding (docs/architecture.md, "Hand guiding").
  HandGuidingModel guiding_model;
  HandGuidingData guiding;
  std::int64_t enable_timeout_ns = 0;
  std::int64_t wrench_timeout_ns = 0;
  WrenchSample wrench_sample;
  std::int64_t wrench_rx_ns = -1;
  bool enable_pressed = false;
  std::int64_t enable_rx_ns = -1;
  bool guiding_wanted = false;   ///< enable pressed, fresh, and the cell configures guiding
  bool guiding_active = false;   ///< commanding motion
  bool guiding_blocked = false;  ///< stopped while enabled: release the enable to re-arm
  bool send_zero_command = false;
  transport::Float64ArraySample command;
  std::int64_t last_publish_ns = std::numeric_limits<std::int64_t>::min() / 2;
};

void Service::Impl::place_capsules(std::span<const double> q_at, RobotData& fk,
                                   std::vector<CapsuleB>& out) {
  forward_kinematics(cell.robot, fk, q_at);
  out.clear();
  for (std::size_t i = 0; i < cell.robot.dof(); ++i) {
    for (const Capsule& c : cell.robot.links[i].capsules) {
      CapsuleB b;
      b.a = fk.X_BL[i + 1] * c.p_LA;
      b.b = fk.X_BL[i + 1] * c.p_LB;
      b.radius_m = c.radius_m;
      b.link = static_cast<std::uint16_t>(i + 1);
      out.push_back(b);
    }
  }
}

void Service::Impl::update_capsules() {
  place_capsules(std::span<const double>(q.data(), cell.robot.dof()), data, capsules);
}

void Service::Impl::process_cloud(std::int64_t now) {
  // A frozen sensor re-sends the same image with new stamps: identical bytes do not count as
  // fresh data (a real depth image is never bit-identical to the previous one: range noise).
  const std::uint64_t hash = fingerprint(cloud.data);
  if (hash == last_cloud_hash && !cloud.data.empty())
    return;
  last_cloud_hash = hash;
  cloud_rx_ns = now;
  health.human_points_rx_ns = now;
  const CloudLayoutCheck layout = check_cloud_layout(cloud);
  health.human_points_valid = false;
  human_speed = HumanSpeedEstimate{};
  if (!layout.ok) {
    tracker.clear();
    health.human_points_error = layout.error;
    return;
  }
  const SensorConfig* sensor = nullptr;
  for (const SensorConfig& s : cell.sensors) {
    if (s.name == cloud.frame_id)
      sensor = &s;
  }
  if (sensor == nullptr) {
    tracker.clear();
    health.human_points_error = "frame_id names no sensor of the cell";
    return;
  }
  const CloudDecodeCheck d =
      decode_cloud(cloud, layout.layout, cell.perception.max_non_finite_fraction, decoded);
  if (!d.ok) {
    tracker.clear();
    health.human_points_error = d.error;
    return;
  }
  // The robot's own points are removed where the robot was when the frame was taken: the
  // joint states around the cloud's stamp, interpolated (docs/architecture.md).
  const std::span<double> qc(q_cloud.data(), cell.robot.dof());
  const bool placed = history.at(cloud.stamp_ns, qc);
  if (placed)
    place_capsules(qc, cloud_data, cloud_capsules);
  const std::vector<CapsuleB>& robot_then = placed ? cloud_capsules : capsules;
  // While the enable is held the operator's hands at the handle are not a person to keep
  // away from: points within operator_zone_radius_m of the tool centre point are left out.
  const ZoneB zone{(placed ? cloud_data : data).X_BT.translation(),
                   cell.hand_guiding.operator_zone_radius_m};
  map.build(decoded, sensor->X_WS, cell.X_WB, scene, robot_then, guiding_wanted ? &zone : nullptr);
  if (!cell.safety.unlabelled.bands.empty()) {
    // The cell's rule for unlabelled points: the band of the voxel's whole height range above
    // the floor (a voxel across a band boundary stays unknown, the most restrictive).
    const double extent_per_half = cell.X_WB.linear().row(2).cwiseAbs().sum();
    map.label_unlabelled([&](const Eigen::Vector3d& c_B, double half_m) {
      const double z = (cell.X_WB * c_B).z() - cell.floor_z_m;
      const double e = half_m * extent_per_half;
      return unlabelled_region(cell.safety.unlabelled, z - e, z + e);
    });
  }
  if (cell.safety.ssm.human_speed_source == HumanSpeedSource::kMeasured) {
    // The frame's own stamp (acquisition), not its reception: the fit needs the times the
    // frames were taken; bogus stamps (all equal) make the estimate unknown.
    tracker.add_frame(cloud.stamp_ns, map.voxels());
    human_speed = tracker.estimate(capsules);
  }
  health.human_points_valid = true;
  health.human_points_error = "";
}

Service::Impl::PairJudgement Service::Impl::judge_pair(const MapDistance& pair, double D_pair,
                                                       bool measured_nominal, double v_tool_nominal,
                                                       std::int64_t start_ns, double beat) {
  const std::size_t n = cell.robot.dof();
  PairJudgement j;
  j.link = pair.link;
  // v_R: speed of the pair's robot point towards its human point, from the Jacobian there.
  point_jacobian(cell.robot, data, pair.link, pair.p_robot_B, dyn.J);
  const Eigen::Vector3d gap = pair.p_human_B - pair.p_robot_B;
  const double gap_norm = gap.norm();
  const Eigen::Vector3d u =
      gap_norm > 1e-9 ? Eigen::Vector3d(gap / gap_norm) : Eigen::Vector3d::UnitX();
  double v_bound = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const double along = u.dot(dyn.J.block<3, 1>(0, static_cast<Eigen::Index>(k)));
    j.v_measured += along * qd[k];
    v_bound += std::abs(along) * cell.robot.joints[k].velocity_max;
  }
  if (gap_norm <= 1e-9)
    j.v_measured = std::abs(j.v_measured);  // in contact: any direction
  const double v_nominal = measured_nominal ? std::max(0.0, j.v_measured) / last_scale : v_bound;
  // PFL terms: the body region from the cloud's labels or the cell's rule for unlabelled
  // points (applied to the map); unknown (0, or a label the cell does not define): the most
  // restrictive, no transient contact allowed.
  j.region = pair.region;
  const BodyRegion* region = nullptr;
  for (const BodyRegion& r : cell.safety.body_regions) {
    if (r.id == j.region)
      region = &r;
  }
  // dyn.J is still this pair's Jacobian; B(q) was factored once for the cycle.
  j.m_reflected = reflected_mass(B_llt, dyn.J, u);
  j.m_iso = iso_effective_mass(moving_mass_kg, cell.robot.payload_kg);
  const double m_R =
      cell.safety.pfl_robot_mass == PflRobotMass::kReflected ? j.m_reflected : j.m_iso;
  j.v_rel_max = region != nullptr
                    ? permitted_contact_speed(*region, m_R, cell.safety.tool_contact_area_m2)
                    : 0.0;
  SsmInputs& in = j.in;
  in.distance_m = D_pair;
  in.v_R_nominal_m_per_s = v_nominal;
  in.v_tool_nominal_m_per_s = v_tool_nominal;
  // Measured v_H when the cell asks for it and the tracker knows it (the law keeps it at or
  // above the floor); otherwise the ISO 13855 constants.
  if (human_speed.known)
    in.v_H_m_per_s = std::max(0.0, human_speed.upper_m_per_s);
  // The robot's own share of the permitted contact speed: v_rel,max less the human's measured
  // speed towards it, its upper bound (a faster human leaves the robot less).
  const double v_robot_allowed =
      allowed_robot_speed(j.v_rel_max, human_speed.known ? human_speed.upper_m_per_s : -1.0);
  if (cell.safety.collaboration != Collaboration::kSsm)
    in.v_allowed_m_per_s = v_robot_allowed;
  // Latency: the map is as old as the last cloud; add this cycle's own work. In simulated
  // time the cell waits for the monitor: its own work takes no time there.
  in.monitor_latency_s =
      static_cast<double>(start_ns - cloud_rx_ns) * 1e-9 +
      (options.sim_time ? 0.0 : static_cast<double>(steady_now_ns() - start_ns) * 1e-9);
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

void Service::Impl::take_inputs(std::int64_t now, ServiceCounters& counters) {
  const std::size_t n = cell.robot.dof();
  const int joints = joint_reader.take_latest(joint_state);
  new_joint_state = joints > 0;
  counters.inputs.fetch_add(static_cast<std::uint64_t>(joints), std::memory_order_relaxed);
  if (joints > 0) {
    health.joint_state_rx_ns = now;
    health.joint_state = validate_joint_state(cell.robot, joint_state, std::span(q.data(), n),
                                              std::span(qd.data(), n));
    if (health.joint_state.fault == JointStateFault::kNone &&
        joint_state.stamp_ns < last_joint_stamp_ns) {
      health.joint_state.fault = JointStateFault::kOutOfOrder;
    }
    last_joint_stamp_ns = std::max(last_joint_stamp_ns, joint_state.stamp_ns);
    if (health.joint_state.fault == JointStateFault::kNone) {
      update_capsules();
      history.push(joint_state.stamp_ns, std::span<const double>(q.data(), n));
    }
    counters.joint_states.fetch_add(1, std::memory_order_relaxed);
  }
  const int clouds = cloud_reader.take_latest(cloud);
  counters.inputs.fetch_add(static_cast<std::uint64_t>(clouds), std::memory_order_relaxed);
  if (clouds > 0) {
    process_cloud(now);
    counters.clouds.fetch_add(1, std::memory_order_relaxed);
  }
  transport::BoolSample reset;
  const int resets = reset_reader.take_latest(reset);
  if (resets > 0 && reset.data)
    reset_requested = true;
  const int wrenches = wrench_reader.take_latest(wrench_sample);
  if (wrenches > 0)
    wrench_rx_ns = now;
  transport::BoolSample enable;
  const int enables = enable_reader.take_latest(enable);
  new_enable = enables > 0;
  if (enables > 0) {
    enable_pressed = enable.data;
    enable_rx_ns = now;
  }
  counters.inputs.fetch_add(static_cast<std::uint64_t>(resets + wrenches + enables),
                            std::memory_order_relaxed);
  const bool fresh = enable_rx_ns >= 0 && now - enable_rx_ns <= enable_timeout_ns;
  guiding_wanted = cell.hand_guiding.configured && enable_pressed && fresh;
  if (!guiding_wanted)
    guiding_blocked = false;  // a release (or a stale enable) re-arms
}

void Service::Impl::evaluate(std::int64_t start_ns) {
  const std::size_t n = cell.robot.dof();
  health.now_ns = start_ns;
  status.fault_reason.clear();
  status.limiting_link.clear();
  const bool inputs_ok = inputs_healthy(cell.robot, limits, health, status.fault_reason);
  ModeInputs mi;
  mi.now_ns = start_ns;
  mi.inputs_valid = inputs_ok;
  mi.reset_requested = reset_requested;
  reset_requested = false;
  status.min_distance_m = kNaN;
  status.protective_distance_m = kNaN;
  status.closest_point_robot_m = {kNaN, kNaN, kNaN};
  status.closest_point_human_m = {kNaN, kNaN, kNaN};
  status.human_speed_m_per_s = kNaN;
  status.robot_speed_m_per_s = kNaN;
  status.v_rel_max_m_per_s = kNaN;
  status.effective_mass_kg = kNaN;
  status.reflected_mass_kg = kNaN;
  status.body_region_id = 0;
  status.limiting_rule = "input_health";
  if (inputs_ok) {
    // Channel B per capsule and region slot (the law runs at every link and, with PFL, every
    // body region); its minimum is the channel's result, valid only if every capsule has a pair.
    map.distance_direct_by_region(capsules, region_slot, region_slots, region_pairs);
    MapDistance direct;
    direct.empty = map.voxels().empty();
    direct.distance_m = std::numeric_limits<double>::infinity();
    bool direct_valid = true;
    for (std::size_t i = 0; i < capsules.size(); ++i) {
      nearest[i] = nearest_slot(row_of(i));
      const MapDistance& pair = row_of(i)[nearest[i]];
      direct_valid = direct_valid && pair.valid;
      if (pair.valid && pair.distance_m < direct.distance_m)
        direct = pair;
      // FCL searches each capsule below channel B's distance plus twice the tolerance: a voxel
      // channel B missed is still found, and a channel B too near disagrees by the margin.
      fcl_bounds[i] = pair.valid ? pair.distance_m + 2.0 * cell.perception.channel_tolerance_m
                                 : std::numeric_limits<double>::infinity();
    }
    direct.valid = direct_valid;
    const MapDistance fcl = map.distance_fcl(capsules, fcl_bounds, fcl_each);
    // The law runs at every link on channel B's pair: the channels are compared link by link.
    bool agree = true;
    for (std::size_t i = 0; i < capsules.size(); ++i) {
      const MapDistance& pair = row_of(i)[nearest[i]];
      const double b = pair.valid ? pair.distance_m : kNaN, a = fcl_each[i];
      agree = agree && ((std::isinf(a) && std::isinf(b)) ||
                        std::abs(a - b) <= cell.perception.channel_tolerance_m);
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
    status.limiting_rule = "ssm";
    if (direct.empty) {
      // Nobody in the monitored volume: separation is unbounded.
      mi.alpha = 1.0;
      mi.restored = true;
      status.protective_distance_m = kNaN;
    } else {
      status.closest_point_robot_m = arr(direct.p_robot_B);
      status.closest_point_human_m = arr(direct.p_human_B);
      // The nominal speed while the robot runs scaled: the measured speed divided by the
      // scale it runs at; when that scale is small or velocities are not published, a bound
      // (conservative). docs/architecture.md.
      const bool measured_nominal =
          health.joint_state.has_velocity && last_scale >= kMinScaleForNominal;
      // The tool's speed sets the stopping time (the stopping data are the tool's): measured
      // over the scale, or bounded by sum |J_P,j| qd_max,j and the cell's tool speed limit
      // (the joint-limit bound alone would stop a robot at rest from ever gathering speed);
      // hand guiding caps the tool at its own limit.
      point_jacobian(cell.robot, data, n, data.X_BT.translation(), dyn.J);
      Eigen::Vector3d v_tool = Eigen::Vector3d::Zero();
      double v_tool_bound = 0.0;
      for (std::size_t j = 0; j < n; ++j) {
        const auto col = dyn.J.block<3, 1>(0, static_cast<Eigen::Index>(j));
        v_tool += col * qd[j];
        v_tool_bound += col.norm() * cell.robot.joints[j].velocity_max;
      }
      double v_tool_nominal = measured_nominal
                                  ? v_tool.norm() / last_scale
                                  : std::min(v_tool_bound, cell.safety.ssm.max_tool_speed_m_per_s);
      if (guiding_active || guiding_wanted) {
        v_tool_nominal =
            std::min(v_tool_nominal, cell.hand_guiding.params.max_linear_speed_m_per_s);
      }
      // Every link is its own constraint (a fast link a little farther away can bind before
      // the closest one): the law at each link's closest pair, the smallest alpha wins.
      // With PFL, every body region at every link: a chest (stricter) or a head (no contact)
      // just behind a hand the link is nearer to still binds.
      // B(q) built and factored once for every pair's reflected mass.
      inertia_matrix(cell.robot, data, dyn);
      B_llt.compute(dyn.B);
      PairJudgement limiting;
      double limiting_alpha = 2.0, limiting_D = 0.0;
      bool any_violated = false;
      // `fcl_m`: channel A's distance for this pair's capsule when the pair is the capsule's
      // nearest (+inf for its other regions' pairs, which channel A does not see apart).
      const auto judge = [&](const MapDistance& pair, double fcl_m) {
        if (!pair.valid || !std::isfinite(pair.distance_m))
          return;
        // Each link's nearest pair takes the smaller of both channels, as D does.
        const double D_pair = std::min(pair.distance_m, fcl_m);
        // A pair that allows the smallest alpha so far cannot lower it: its full verdict is not
        // needed (at alpha 1, a nearer pair is still judged: the status names the nearest).
        const double beat = limiting_alpha >= 1.0 && D_pair < limiting_D ? 2.0 : limiting_alpha;
        const PairJudgement j =
            judge_pair(pair, D_pair, measured_nominal, v_tool_nominal, start_ns, beat);
        if (j.cannot_bind)
          return;
        const double alpha = j.v.violated ? 0.0 : j.v.alpha;
        any_violated = any_violated || j.v.violated;
        if (alpha < limiting_alpha || (alpha == limiting_alpha && D_pair < limiting_D)) {
          limiting = j;
          limiting_alpha = alpha;
          limiting_D = D_pair;
        }
      };
      // Each capsule's nearest pair first (the likeliest to bind, so that most of the other
      // regions' pairs are dismissed at the cost of one S_p), then the others.
      for (std::size_t i = 0; i < capsules.size(); ++i) {
        const std::span<const MapDistance> row = row_of(i);
        judge(row[nearest[i]], fcl_each[i]);
        for (std::size_t k = 0; k < row.size(); ++k) {
          if (k != nearest[i])
            judge(row[k], std::numeric_limits<double>::infinity());
        }
      }
      const SsmVerdict& v = limiting.v;
      status.body_region_id = limiting.region;
      if (limiting.link >= 1)
        status.limiting_link = cell.robot.links[limiting.link - 1].name;
      status.v_rel_max_m_per_s = limiting.v_rel_max;
      status.effective_mass_kg = limiting.m_iso;
      status.reflected_mass_kg = limiting.m_reflected;
      status.limiting_rule = v.contact_speed_binding ? "pfl" : "ssm";
      mi.alpha = limiting_alpha <= 1.0 ? limiting_alpha : 0.0;
      mi.violated = any_violated || limiting_alpha > 1.0;
      const double sp0 = protective_separation(cell.safety.ssm, 0.0, limiting.in).S_p();
      mi.restored = D >= sp0 + cell.safety.resume.margin_m;
      status.protective_distance_m = v.at_alpha.S_p();
      status.human_speed_m_per_s = v.at_alpha.v_H;
      status.robot_speed_m_per_s = std::max(0.0, limiting.v_measured);
      if (mi.violated && status.fault_reason.empty()) {
        status.fault_reason = "separation violated: distance below S_p at standstill";
      }
    }
  }
  if (guiding_wanted && !guiding_blocked && !check_guiding_inputs(start_ns)) {
    mi.fault = true;  // a bad wrench while guiding is a fault (latched, reset needed)
    guiding_blocked = true;
  }
  status.mode = modes.update(mi);
  if (modes.latched() && status.fault_reason.empty()) {
    status.fault_reason = "fault latched: send a reset (cobot-guard reset) once inputs are valid";
  }
  if (status.mode == Mode::kProtectiveStop && status.fault_reason.empty()) {
    status.fault_reason = "protective stop: waiting for the separation to be restored";
  }
  const bool moving = status.mode == Mode::kNormal || status.mode == Mode::kReduced;
  // moveit_servo's lesson inverted: the scale is decided here, then written once.
  // The scale falls at once but rises no faster than kScaleRisePerS: a robot follows a rising
  // scale with its own acceleration limit, and a command it cannot follow yet would make the
  // measured speed over the commanded scale underestimate the nominal speed (and the scale
  // overshoot, then fall back: oscillation). Lower is never less safe.
  const double dt_s = std::max(0.0, static_cast<double>(start_ns - last_eval_ns) * 1e-9);
  const double rise_cap = last_scale + kScaleRisePerS * std::min(dt_s, 0.1);
  const double allowed = std::clamp(mi.alpha, 0.0, 1.0);
  status.speed_scaling = moving ? std::min(allowed, rise_cap) : 0.0;
  if (moving && status.speed_scaling < allowed && status.fault_reason.empty())
    status.fault_reason = "scale ramping up (at most 2 per second)";
  if (status.mode == Mode::kReduced && status.fault_reason.empty()) {
    status.fault_reason = status.limiting_rule == "pfl"
                              ? "reduced to the body region's permitted contact speed (PFL)"
                              : "reduced by speed-and-separation monitoring";
  }
  if (enable_pressed && !cell.hand_guiding.configured && status.fault_reason.empty())
    status.fault_reason = "hand guiding enable ignored: the cell has no hand_guiding section";
  guide(moving, new_joint_state);
}

bool Service::Impl::check_guiding_inputs(std::int64_t now) {
  const char* why = nullptr;
  if (wrench_rx_ns < 0 || now - wrench_rx_ns > wrench_timeout_ns) {
    why = "hand guiding: no fresh /ft_sensor/wrench (older than timeouts.wrench_s)";
  } else if (wrench_sample.frame_id != cell.hand_guiding.wrench_frame) {
    why = "hand guiding: /ft_sensor/wrench frame_id is not the cell's wrench_frame";
  } else {
    const WrenchFault f = check_wrench(cell.hand_guiding.params.wrench, raw_wrench());
    if (f == WrenchFault::kNonFinite)
      why = "hand guiding: /ft_sensor/wrench has a non-finite value";
    else if (f == WrenchFault::kImplausible)
      why = "hand guiding: /ft_sensor/wrench beyond plausible.max_force_n or max_torque_n_m";
  }
  if (why == nullptr)
    return true;
  add_reason(why);
  return false;
}

void Service::Impl::guide(bool may_move, bool joint_state_arrived) {
  const std::size_t n = cell.robot.dof();
  const bool guide_now = guiding_wanted && !guiding_blocked && may_move;
  if (!guide_now) {
    if (guiding_active) {
      // Released, stale or stopped: zero at once; the admittance state goes with it, so the
      // next guiding starts from rest (no jump). A stop while the enable is still held needs
      // a release first, so the sensor is never tared while the operator pushes.
      hand_guiding_stop(guiding);
      guiding_active = false;
      send_zero_command = true;
      if (guiding_wanted)
        guiding_blocked = true;
    }
    if (guiding_blocked && guiding_wanted &&
        status.fault_reason.find("hand guiding") == std::string::npos) {
      add_reason("hand guiding stopped: release the enabling device to re-arm");
    }
    return;
  }
  // The admittance steps once per joint state (its control period), and guiding starts on
  // one; an enable or heartbeat cycle in between keeps the last command (the joint-state
  // timeout stops it if they stay away).
  if (!joint_state_arrived) {
    if (guiding_active)
      status.mode = Mode::kHandGuiding;
    return;
  }
  const Wrench raw = raw_wrench();
  if (!guiding_active) {
    hand_guiding_start(guiding_model, guiding, cell.robot, data, raw);
    guiding_active = true;
  }
  const HandGuidingStep step =
      hand_guiding_step(guiding_model, guiding, cell.robot, data, dyn,
                        std::span<const double>(q.data(), n), raw, status.speed_scaling);
  if (!step.ok) {
    hand_guiding_stop(guiding);
    guiding_active = false;
    guiding_blocked = true;
    send_zero_command = true;
    status.speed_scaling = 0.0;
    status.mode = Mode::kFaultStop;
    add_reason("hand guiding: inverse kinematics failed (non-finite)");
    return;
  }
  status.mode = Mode::kHandGuiding;
  for (std::size_t i = 0; i < n; ++i)
    command.data[i] = guiding.qd_cmd[i];
  send_zero_command = false;
}

void Service::Impl::cycle(ServiceCounters& counters) {
  const std::int64_t wall_start_ns = steady_now_ns();
  const std::uint64_t inputs_before = counters.inputs.load(std::memory_order_relaxed);
  if (options.sim_time) {
    transport::ClockSample c;
    const int ticks = clock_reader->take_latest(c);
    if (ticks > 0) {
      sim_now_ns = std::max(sim_now_ns, c.clock_ns);  // simulated time never runs back
      counters.inputs.fetch_add(static_cast<std::uint64_t>(ticks), std::memory_order_relaxed);
    }
  }
  const std::int64_t start_ns = options.sim_time ? sim_now_ns : wall_start_ns;
  take_inputs(start_ns, counters);
  const bool heartbeat_due = start_ns - last_eval_ns >= options.heartbeat_ns;
  // An enable sample is evaluated at once too: a release stops the guided motion in this cycle.
  if (new_joint_state || new_enable || heartbeat_due) {
    evaluate(start_ns);
    last_eval_ns = start_ns;
  } else if (!options.sim_time ||
             counters.inputs.load(std::memory_order_relaxed) == inputs_before) {
    return;
  }
  // Live: published after each evaluation. Simulated time: also after every other input, the
  // last evaluation again with the new input count (the player's answer).
  publish(start_ns, wall_start_ns, counters);
}

void Service::Impl::publish(std::int64_t start_ns, std::int64_t wall_start_ns,
                            ServiceCounters& counters) {
  const transport::Float64Sample scale{status.speed_scaling};
  status.stamp_ns = options.sim_time ? sim_now_ns : wall_now_ns();
  status.cycle_latency_s = static_cast<double>(steady_now_ns() - wall_start_ns) * 1e-9;
  status.inputs_taken = counters.inputs.load(std::memory_order_relaxed);
  const bool ok_scale = scaling_writer.write(scale);
  const bool ok_status = status_writer.write(status);
  bool ok_command = true;
  if (guiding_active) {
    ok_command = command_writer.write(command);
  } else if (send_zero_command) {
    std::fill(command.data.begin(), command.data.end(), 0.0);
    ok_command = command_writer.write(command);
    send_zero_command = false;
  }
  if (!ok_scale || !ok_status || !ok_command)
    counters.publish_failures.fetch_add(1, std::memory_order_relaxed);
  last_scale = status.speed_scaling;
  last_publish_ns = start_ns;
  counters.cycles.fetch_add(1, std::memory_order_relaxed);
}

Service::Service(const CellConfig& cell, const ServiceOptions& options)
    : impl_(std::make_unique<Impl>(cell, options)) {}

Service::~Service() = default;

void Service::run(const std::atomic<bool>& stop) {
  while (!stop.load(std::memory_order_relaxed)) {
    // Simulated time: the heartbeat is counted in it, the waitset only wakes the loop.
    const std::int64_t since =
        impl_->options.sim_time ? 0 : steady_now_ns() - impl_->last_publish_ns;
    const std::int64_t wait_ns = std::clamp<std::int64_t>(impl_->options.heartbeat_ns - since, 0,
                                                          impl_->options.heartbeat_ns);
    (void)impl_->waitset.wait(wait_ns);
    impl_->cycle(counters_);
  }
}

}  // namespace cobot_guard
