#pragma once
/// The monitor law: everything `serve` decides, as a Model/Data pair (Pinocchio's split) and
/// noexcept steps. No DDS, no threads, no clock of its own: the caller passes every input and
/// the time. The service (src/service) only takes samples off DDS, calls these steps and
/// publishes what they return; tests and benchmarks call the very same functions.
///
/// One cycle, as the service runs it:
///   monitor_take_joint_state / monitor_take_cloud / monitor_take_reset / monitor_take_wrench /
///   monitor_take_enable for each sample that arrived, then monitor_refresh, then (on a joint
///   state, an enable sample or the heartbeat) monitor_evaluate, then monitor_command for the
///   hand-guiding output.

#include <Eigen/Cholesky>
#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <vector>

#include "config/config.hpp"
#include "core/types.hpp"
#include "guiding/hand_guiding.hpp"
#include "model/dynamics.hpp"
#include "model/joint_history.hpp"
#include "model/robot_model.hpp"
#include "perception/cloud_decode.hpp"
#include "perception/human_map.hpp"
#include "perception/human_speed.hpp"
#include "perception/unseen_space.hpp"
#include "safety/input_health.hpp"
#include "safety/modes.hpp"
#include "safety/ssm.hpp"

namespace cobot_guard {

/// Fastest rise of the published scale [1/s] (0 to 1 in 0.5 s).
inline constexpr double kScaleRisePerS = 2.0;
/// Below this previous scale the measured speed says nothing about the nominal speed.
inline constexpr double kMinScaleForNominal = 0.02;
/// Relative tolerance on a speed limit before a measured speed counts as beyond it (encoder
/// and differentiation noise).
inline constexpr double kSpeedLimitTolerance = 0.05;
/// Voxels per frame the human-speed tracker keeps (a person is some 500 to 2000 at 4 cm); a
/// fuller map makes the estimate unknown, so the ISO 13855 constants apply.
inline constexpr std::size_t kMaxTrackedVoxels = 20000;

/// What bounds the scale this cycle (the status's `limiting_rule`).
enum class LimitingRule : std::uint8_t {
  kInputHealth,  ///< nothing computed: an input is missing, stale or invalid
  kSsm,          ///< speed and separation
  kPfl,          ///< the body region's permitted contact speed
};

/// The name written in the status: "input_health", "ssm", "pfl".
[[nodiscard]] const char* limiting_rule_name(LimitingRule rule) noexcept;

/// Constant description of the monitor, built once from the cell (it owns its copy).
/// Which robot-human pairs the law judges. Production: every pair that can bind, pruned
/// without loss. The other two are for tests and benchmarks only (no configuration selects
/// them): the same pairs unpruned (the reference the pruning is checked against), and each
/// capsule's nearest pair per region slot alone (the law before issue 13: it misses a farther
/// person the robot moves at).
enum class PairSearch : std::uint8_t { kEveryPair, kEveryPairUnpruned, kNearestOnly };

/// Several sensors with a measured human speed: the fused map is tracked only at instants every
/// sensor captured, their frames' stamps within this of each other (hardware-synchronized
/// cameras); a person moves 1 cm at 2 m/s in that time, a quarter of a 4 cm voxel.
inline constexpr std::int64_t kSyncToleranceNs = 5'000'000;

struct MonitorModel {
  /// Throws std::invalid_argument when the hand-guiding parameters are rejected.
  explicit MonitorModel(CellConfig cell_config);

  CellConfig cell;
  InputHealthLimits limits;
  ModeParams modes;
  SceneW scene;  ///< floor and boxes as the map's filters take them
  std::size_t capsule_count = 0;
  /// With PFL every body region is its own constraint at every link: one slot per configured
  /// region, slot 0 for the unknown (unlabelled, or a label the cell does not define: the most
  /// restrictive). Pure SSM: one slot for everybody.
  std::array<std::uint8_t, 256> region_slot{};
  std::size_t region_slots = 1;
  /// Index into cell.safety.body_regions of each region id, -1 undefined.
  std::array<std::int16_t, 256> region_index{};
  /// How restrictive each region id is (0 first), twice: by the permitted contact speed at a
  /// very light robot (1 g) and at a very heavy one (10 t), slowest first; unknown ids and
  /// regions without transient contact rank first. The ratio of two regions' speeds is
  /// monotonic in the robot's mass, so a region first in both is the stricter at every mass; a
  /// voxel of two regions whose order turns becomes unknown (HumanMap::set_region_ranks).
  std::array<std::uint8_t, 256> region_rank_light{}, region_rank_heavy{};
  /// Whether a region id permits transient contact (false for the head and unknown ids).
  std::array<bool, 256> region_permits_contact{};
  /// M of ISO/TS 15066 A.3's m_R = M/2 + m_L: the total mass of the robot's moving links [kg].
  double moving_mass_kg = 0.0;
  HandGuidingModel guiding;
  std::int64_t enable_timeout_ns = 0;
  std::int64_t wrench_timeout_ns = 0;
  std::int64_t clock_offset_max_ns = 0;  ///< timeouts.clock_offset_max_s
  /// Each sensor's reference background (cell.sensors order).
  std::vector<BackgroundModel> backgrounds;

  PairSearch pair_search = PairSearch::kEveryPair;
};

/// The limiting robot-human pair of one cycle (the law at one link's closest point of a region).
struct PairJudgement {
  SsmVerdict v;
  SsmInputs in;
  double v_measured = 0.0;   ///< towards the human, measured [m/s]
  double v_rel_max = 0.0;    ///< permitted relative contact speed of the region [m/s]
  double m_iso = 0.0;        ///< ISO/TS 15066 M/2 + m_L [kg]
  double m_reflected = 0.0;  ///< 1 / (u^T J_P B^-1 J_P^T u) [kg]
  std::uint8_t region = 0;
  std::uint16_t link = 0;
  bool cannot_bind = false;  ///< allows the alpha to beat: no verdict computed
  /// D less separation_at_measured_speed at the robot's measured speed towards the pair: below
  /// 0 the robot is faster than any scale it obeys allows. +inf where not judged (no
  /// velocities, a region that permits contact, PFL alone).
  double stop_margin_m = std::numeric_limits<double>::infinity();
};

/// Every buffer and every state the law keeps between cycles, sized from the model.
struct MonitorData {
  explicit MonitorData(const MonitorModel& model);

  // Inputs as last taken.
  InputHealthInputs health;
  std::array<double, kMaxJoints> q{};
  std::array<double, kMaxJoints> qd{};
  std::int64_t last_joint_stamp_ns = std::numeric_limits<std::int64_t>::min();
  std::array<double, kMaxJoints> q_prev{};  ///< positions of the last valid joint state
  std::int64_t q_prev_stamp_ns = 0;
  bool have_q_prev = false;
  /// The joint state carried no velocities: qd holds the positions' change since the previous
  /// valid sample (for the check at the measured speed only; the nominal speed stays its bound).
  bool qd_from_positions = false;
  JointHistory history;  ///< recent joint states with their stamps
  DecodedCloud decoded;
  /// Each sensor's last cloud's stamp.
  std::array<std::int64_t, kMaxSensors> cloud_stamp_ns{};
  /// Each sensor's scratch of its background check (mismatches per tile), sized once.
  std::array<std::vector<std::uint16_t>, kMaxSensors> background_tiles;
  /// Each sensor's last kFrameHistory fingerprints: a frame equal to any of them is no fresh
  /// data (a stalled double-buffered driver alternating two old frames; review).
  static constexpr std::size_t kFrameHistory = 64;  // 2 s at 30 Hz
  std::array<std::array<std::uint64_t, kFrameHistory>, kMaxSensors> recent_cloud_hashes{};
  bool reset_requested = false;
  /// Why the service's safety record cannot be kept (its audit log failed): an invalid input
  /// for good, so the robot stops and no reset clears it. Null: the record is kept (or none).
  const char* record_failure = nullptr;
  /// Evaluations that found a fault where the one before found none (an input invalid, the
  /// channels disagreeing, an internal error): the start of each fault, latched or not, for
  /// the service's record (a fault while another is latched changes no mode).
  std::uint64_t fault_onsets = 0;
  /// Why the mode machine was latched at start (monitor_latch_at_start), while it stays so.
  const char* start_latch_reason = nullptr;
  bool fault_active = false;  ///< the last evaluation found a fault
  /// Resets taken as the operator's word that unseen space is empty (restart interlock).
  std::uint64_t unseen_confirmations = 0;
  bool new_joint_state = false;  ///< since the last evaluation

  // Kinematics, dynamics, the map and the distance channels.
  RobotData robot;  ///< at the newest valid joint state
  DynamicsData dyn;
  Eigen::LLT<MatrixXn> B_llt{MatrixXn::Identity(kMaxJoints, kMaxJoints)};  ///< this cycle's B
  std::vector<CapsuleB> capsules;        ///< at the newest joint state (distance)
  std::vector<CapsuleB> cloud_capsules;  ///< at the cloud's stamp (self-filter)
  RobotData cloud_robot;
  std::array<double, kMaxJoints> q_cloud{};
  HumanMap map;
  /// Space no camera sees, possibly occupied (perception.occluded_space: possibly_occupied;
  /// empty otherwise), each sensor's depth image for it, and the last update's figures.
  std::optional<UnseenSpace> unseen;
  std::array<std::vector<float>, kMaxSensors> depth_z;
  UnseenStats unseen_stats;
  HumanSpeedTracker tracker;  ///< each person's speed in the latest map (measured v_H)
  /// The capture time of the fused map the tracker last took (several sensors: only maps whose
  /// frames were all captured within kSyncToleranceNs of each other), and whether that map is
  /// recent enough to judge the latest one by (within a frame of the slowest sensor of its
  /// newest frame): otherwise every person's speed is unknown (the ISO 13855 constants).
  std::int64_t tracked_stamp_ns = std::numeric_limits<std::int64_t>::min();
  bool tracking_current = false;
  /// v_H bounding every person of the latest map, for the pruning and the restore (SsmInputs
  /// convention: < 0 the ISO 13855 constants; see fastest_human_speed in monitor.cpp).
  double v_H_fastest_m_per_s = -1.0;
  /// Each capsule's closest pair per region slot: [capsule * region_slots + slot].
  std::vector<MapDistance> region_pairs;
  std::vector<double> fcl_bounds;    ///< FCL's search bound per capsule (from channel B)
  std::vector<double> fcl_each;      ///< FCL's distance per capsule
  std::vector<std::size_t> nearest;  ///< each capsule's nearest region slot this cycle
  Matrix6Xn J_a, J_b;                ///< Jacobians at a capsule's axis end points (every pair)
  std::size_t pairs_judged = 0;      ///< pairs judged in full by the last evaluation
  /// The tool speed for the stopping time at the measured speeds (the tool's, at least the one
  /// whose stop lasts as long as the slowest joint's braking): this cycle's, for stop_margin_m.
  double v_tool_stop_measured = 0.0;
  double stop_margin_m = 0.0;  ///< the smallest PairJudgement::stop_margin_m of the evaluation
  /// The law's alpha of the last evaluation: the smallest over the pairs, before the modes and
  /// the scale's rise limit (0 when nothing was computed).
  double law_alpha = 0.0;
  /// The robot has touched the map (D = 0): until the map has shown it clear (nobody, or D
  /// beyond a voxel) for resume.hold_s (since contact_clear_since_ns), a map not clear stops.
  bool in_contact = false;
  std::int64_t contact_clear_since_ns = kNeverTaken;
  bool last_seen_clear = true;  ///< the last non-empty map had nobody within a voxel

  // Modes and the output.
  ModeMachine modes;
  double last_scale = 0.0;  ///< the scale of the last evaluation (the one published)
  /// The scales published recently, with their times (a ring): the robot may still obey any of
  /// those of the last T_r (its controller takes a new scale with a delay, and follows it within
  /// its own acceleration limits), so the nominal speed divides by the smallest of them.
  struct PublishedScale {
    std::int64_t t_ns = 0;
    double scale = 0.0;
  };
  std::array<PublishedScale, 512> recent_scales{};
  std::size_t recent_count = 0, recent_head = 0;
  double obeyed_scale = 0.0;  ///< the smallest scale published within T_r (this cycle's)
  /// The largest of them: during a new scale's reaction lag the robot may still take it up, so
  /// the lag's speed is at least it times the nominal speed (review).
  double largest_scale_in_flight = 1.0;
  std::int64_t last_eval_ns = std::numeric_limits<std::int64_t>::min() / 2;
  LimitingRule rule = LimitingRule::kInputHealth;
  /// Everything but stamp_ns, cycle_latency_s and inputs_taken (the service's).
  SafetyStatusSample status;

  // Hand guiding (docs/architecture.md, "Hand guiding").
  HandGuidingData guiding;
  Wrench wrench_S;               ///< the latest /ft_sensor/wrench sample
  bool wrench_frame_ok = false;  ///< its frame_id is the cell's wrench_frame
  std::int64_t wrench_rx_ns = -1;
  bool enable_pressed = false;
  std::int64_t enable_rx_ns = -1;
  bool new_enable = false;       ///< since the last evaluation
  bool guiding_wanted = false;   ///< enable pressed, fresh, and the cell configures guiding
  bool guiding_active = false;   ///< commanding motion
  bool guiding_blocked = false;  ///< stopped while enabled: release the enable to re-arm
  bool send_zero_command = false;
  std::array<double, kMaxJoints> command{};
};

/// The time of a step. `now_ns` is on the caller's clock (CLOCK_MONOTONIC live, /clock in
/// simulated time). `read_ns`, when given, reads that clock again: the law then adds its own
/// work since `now_ns` to the reaction time. Null in simulated time (the cell waits for the
/// monitor: its work takes no simulated time).
struct MonitorClock {
  std::int64_t now_ns = 0;
  std::int64_t (*read_ns)() noexcept = nullptr;
};

/// What an evaluation decided.
struct MonitorOutput {
  double speed_scaling = 0.0;  ///< [0, 1]
  Mode mode = Mode::kFaultStop;
};

/// Takes a /joint_states sample received at `now_ns`: validates it (size, names, finiteness,
/// limits, order, a stamp not ahead of `stamp_clock_ns` beyond the clock-offset bound) and, if
/// valid, places the capsules and records it for the self-filter. `stamp_clock_ns`: the clock
/// the header stamps are on, read at reception (CLOCK_REALTIME live, /clock in simulated time);
/// the sample's age is the larger of its stamp's (plus the bound) and zero at reception.
void monitor_take_joint_state(const MonitorModel& model, MonitorData& data,
                              const JointStateSample& sample, std::int64_t now_ns,
                              std::int64_t stamp_clock_ns) noexcept;

/// Takes a cloud of sensor `sensor` (cell.sensors[sensor], from its topic) received at `now_ns`
/// (`stamp_clock_ns` as for joint states): a frozen (bit-identical) frame is ignored; otherwise
/// the stamp, layout, frame (that sensor's name), decoding, filters, and that sensor's part of
/// the map, which fuses every sensor's latest frame. Any failure makes that sensor's human
/// data invalid with its reason (an internal error included: the map is OctoMap's, which
/// allocates and may throw). A sensor index beyond the cell's is ignored.
void monitor_take_cloud(const MonitorModel& model, MonitorData& data, std::size_t sensor,
                        const PointCloudSample& sample, std::int64_t now_ns,
                        std::int64_t stamp_clock_ns) noexcept;
/// The same for the cell's first sensor.
void monitor_take_cloud(const MonitorModel& model, MonitorData& data,
                        const PointCloudSample& sample, std::int64_t now_ns,
                        std::int64_t stamp_clock_ns) noexcept;

/// A /safety/reset sample: a true asks to clear a latched fault at the next evaluation.
void monitor_take_reset(MonitorData& data, bool reset) noexcept;

/// The service's safety record (the audit log) can no longer be kept: `why` (it must outlive
/// `data`) is an input fault from the next evaluation on, for good (a reset does not clear it);
/// a later call replaces the text (a more precise one), never the fault.
void monitor_take_record_failure(MonitorData& data, const char* why) noexcept;

/// Before the first evaluation: the monitor starts latched (fault_stop until a reset taken
/// while the inputs are valid), `why` (it must outlive `data`) its reason until then. The
/// service's choice when the monitor before it ended without a stop (its audit log says so).
void monitor_latch_at_start(MonitorData& data, const char* why) noexcept;

/// A /ft_sensor/wrench sample received at `now_ns`.
void monitor_take_wrench(const MonitorModel& model, MonitorData& data, const WrenchSample& sample,
                         std::int64_t now_ns) noexcept;

/// A /hand_guiding/enable sample received at `now_ns`.
void monitor_take_enable(MonitorData& data, bool pressed, std::int64_t now_ns) noexcept;

/// After the samples of a cycle are taken: ages the enabling device (stale counts as
/// released; a release re-arms guiding after a stop).
void monitor_refresh(const MonitorModel& model, MonitorData& data, std::int64_t now_ns) noexcept;

/// Whether a cycle evaluates: on a joint state (the robot's control period), on an enable sample
/// (a release stops the guided motion at once) and when `heartbeat_ns` has passed since the last
/// evaluation (so stale inputs stop the robot although nothing arrives). The service's rule, live
/// and in simulated time.
[[nodiscard]] bool monitor_due(const MonitorData& data, std::int64_t now_ns,
                               std::int64_t heartbeat_ns) noexcept;

/// Evaluates the law: input health, both distance channels compared link by link, the SSM
/// (and PFL) law at every link and body region, the mode, the scale's rise limit, and the
/// hand-guiding step. Writes data.status; allocates nothing.
[[nodiscard]] MonitorOutput monitor_evaluate(const MonitorModel& model, MonitorData& data,
                                             const MonitorClock& clock) noexcept;

/// The hand-guiding command to publish after an evaluation: the guided joint velocities while
/// guiding, one zero command after guiding ends (taken once), else empty.
[[nodiscard]] std::span<const double> monitor_command(const MonitorModel& model,
                                                      MonitorData& data) noexcept;

/// The law at one pair (one link's closest point of one region): v_R from the Jacobian at the
/// robot point, the nominal speed, the region's masses and v_rel,max, and the SSM (or PFL)
/// verdict. `beat`: the smallest alpha so far (> 1: none); a pair that allows it is only marked
/// cannot_bind. Needs forward kinematics and data.B_llt of this cycle.
[[nodiscard]] PairJudgement monitor_judge_pair(const MonitorModel& model, MonitorData& data,
                                               const MapDistance& pair, double D_pair,
                                               bool measured, double v_tool_nominal,
                                               double monitor_latency_s, double beat) noexcept;

/// The separation the check at the measured speed asks for (issue 13 item 4): S_p at the
/// robot's measured speed v towards the pair (its tool at `v_tool` for the stopping time), for
/// a stop decided now: no grace, and no reaction lag of a new scale (`in.lag_s` is ignored).
/// +inf when the stopping model cannot answer.
[[nodiscard]] double separation_at_measured_speed(const SsmParams& p, double v_m_per_s,
                                                  const SsmInputs& in,
                                                  double v_tool_m_per_s) noexcept;

/// An upper bound of separation_at_measured_speed over every speed in [0, v_max], for the
/// pruning: S_p never falls with v (across the ISO 13855 switch it holds at 0.5 m), so its
/// value at v_max.
[[nodiscard]] double separation_at_measured_speed_up_to(const SsmParams& p, double v_max_m_per_s,
                                                        const SsmInputs& in,
                                                        double v_tool_m_per_s) noexcept;

/// The nominal speed while the robot runs scaled (docs/architecture.md): the measured speed
/// over the last published scale, at most `bound`, when that scale is at least
/// kMinScaleForNominal and the measurement exists; else `bound` (an upper bound of any speed
/// the robot can have there: the joint-limit bound, the tool's speed limit).
[[nodiscard]] double nominal_speed(double measured_m_per_s, double last_scale, bool measured,
                                   double bound_m_per_s) noexcept;

/// The same with a separate `unmeasured_m_per_s` for when the speed cannot be measured (the
/// tool: the smaller of the joint-limit bound and the cell's tool speed limit); measured, the
/// estimate is still capped at `bound_m_per_s` only.
[[nodiscard]] double nominal_speed(double measured_m_per_s, double last_scale, bool measured,
                                   double bound_m_per_s, double unmeasured_m_per_s) noexcept;

/// The published scale: falls at once, rises by at most kScaleRisePerS per second of `dt_s`
/// (clamped to 0.1 s) above the last one; 0 when not moving.
[[nodiscard]] double limited_scale(double allowed, double last_scale, double dt_s,
                                   bool moving) noexcept;

}  // namespace cobot_guard
