#pragma once
/// Scenario files (docs/formats.md): a cell, a robot trajectory, people, sensor settings,
/// faults on schedule and the expectations a run must meet. Loading throws ConfigError naming
/// file, line and key.

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "config/config.hpp"

namespace cobot_guard {

struct ScenarioKeyframe {
  double t_s = 0.0;
  Eigen::Vector2d xy_m = Eigen::Vector2d::Zero();
  double yaw_deg = 0.0;
};

struct ScenarioReach {
  double t_s = 0.0;
  std::optional<Eigen::Vector3d> target_m;  ///< empty: arm down again
  bool right_hand = true;
};

struct ScenarioHuman {
  std::string id;
  double height_m = 1.75;
  std::vector<ScenarioKeyframe> keyframes;  ///< increasing t_s
  std::vector<ScenarioReach> reach;         ///< increasing t_s
};

/// An object that is not part of the cell's static scene (a cart, a box set down): an
/// axis-aligned box standing on the floor, moved along its keyframes (yaw_deg unused). The
/// cameras see it; the monitor knows nothing of it.
struct ScenarioObject {
  std::string id;
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();
  std::vector<ScenarioKeyframe> keyframes;  ///< increasing t_s
};

/// What a scheduled fault does (docs/formats.md, "faults").
enum class FaultKind : std::uint8_t {
  kDropJointStates,   ///< no /joint_states
  kDropPoints,        ///< no clouds (of its sensor, or every sensor)
  kFreezePoints,      ///< the last cloud again, bit for bit, with fresh stamps
  kNanJointState,     ///< a NaN joint position
  kWrongJointCount,   ///< one joint too few
  kOutOfOrderStamps,  ///< joint-state stamps running back
  kOversizedPoints,   ///< a cloud whose layout claims more bytes than it has
  kKillMonitor,       ///< the monitor's process ends (run only)
  kNanWrench,         ///< a NaN force on /ft_sensor/wrench
  kDropWrench,        ///< no /ft_sensor/wrench
  kDropEnable,        ///< no /hand_guiding/enable
  kEmptyPoints,       ///< clouds with no points at all (width and height 0)
  kCoverSensor,       ///< every pixel a few cm from the lens (a hand or a cloth over it)
  kBlindSensor,       ///< every pixel beyond the range (a hole, a camera turned to the ceiling)
  kKnockSensor,       ///< the camera's pose turns by angle_deg about its x axis and stays
};

/// The name in scenario files ("drop_points").
[[nodiscard]] const char* fault_kind_name(FaultKind kind) noexcept;

struct ScenarioFault {
  double t_s = 0.0;
  FaultKind kind = FaultKind::kDropPoints;
  double duration_s = 0.0;
  /// The cell's sensor a cloud fault hits (index into cell.sensors); -1: every sensor.
  int sensor = -1;
  double angle_deg = 0.0;  ///< knock_sensor: the turn, from t_s on (its duration is ignored)
  double range_m = 0.05;   ///< cover_sensor: how far in front of the lens the cover is
};

/// The hand-guiding operator of a scenario (key `hand_guiding`; the cell must configure it).
struct ScenarioGuiding {
  struct Enable {
    double t_s = 0.0;
    bool pressed = false;
  };
  /// A push on the handle, held until the next entry: force and torque about the tool centre
  /// point, in the cell frame W.
  struct Push {
    double t_s = 0.0;
    Eigen::Vector3d force_n = Eigen::Vector3d::Zero();
    Eigen::Vector3d torque_n_m = Eigen::Vector3d::Zero();
  };
  bool present = false;
  std::string operator_id;  ///< human whose hand holds the handle; empty: nobody drawn
  bool right_hand = true;
  double position_loop_bandwidth_hz = 0.0;
  double force_noise_n = 0.0;  ///< standard deviation of the simulated sensor, per axis
  std::vector<Enable> enable;  ///< increasing t_s; released before the first entry
  std::vector<Push> push;      ///< increasing t_s; no push before the first entry
};

/// What an expectation checks (docs/formats.md, "expect").
enum class ExpectationKind : std::uint8_t {
  kNoContact,             ///< no contact at all
  kNoMovingContact,       ///< the robot at rest at every contact (with `body_region`: its only)
  kContactWith,           ///< at least one contact with `body_region`
  kMinSeparationAtLeast,  ///< true separation never below `meters`
  kScaleBetween,          ///< the scale in [min, max] over the window
  kScaleDipsBelow,        ///< the scale at or below `max` somewhere in the window
  kStoppedWithin,         ///< the received scale reaches 0 within `within_s` after `after_s`
  kRobotStoppedWithin,    ///< the robot is at rest (every capsule end < 1 cm/s) by then
  kResumesWithin,         ///< the received scale rises above 0 within `within_s`
  kModeIs,                ///< the monitor's mode over the window
  kToolMoved,             ///< the tool's displacement over the window
  kGuidingStopsWithin,    ///< a zero joint velocity command within `within_s`
  kContactSpeedAtMost,    ///< every contact with `body_region` at most `speed_m_per_s`
  kTaskFinished,          ///< the trajectory finished (by `within_s` when given)
  /// ISO/TS 15066 SSM at standstill: while the true separation stays below the protective
  /// separation at standstill (from the cell's constants), the scale is 0 after two frames.
  kStopsWhenTooClose,
  /// ISO/TS 15066 5.5.4 for the simulated robot's true stop: while the robot moves, at every
  /// robot-human pair D - S_p (RunSample::physical_margin_m) stays at or above -Z_d.
  kSeparationKept,
  /// The scenario's premise, from the simulator's ground truth: in every frame `sensor`
  /// captured in the window, no pixel's return lies on `human`.
  kHiddenFrom,
  /// ... and in every such frame at least `pixels` pixels' returns lie on `human`.
  kSeenBy,
  kModeNever,  ///< the monitor's mode is never `mode` over the window
  /// An object the monitor does not know is held off as a person is: while the robot moves,
  /// its true distance to `object` stays at or above S_p at standstill (the lower bound of
  /// stops_when_too_close).
  kObjectKeptClear,
};

/// The name in scenario files ("no_contact").
[[nodiscard]] const char* expectation_kind_name(ExpectationKind kind) noexcept;

struct ScenarioExpectation {
  ExpectationKind kind = ExpectationKind::kNoContact;
  double meters = 0.0;
  double from_s = 0.0, to_s = 0.0;
  double min = 0.0, max = 0.0;
  double after_s = 0.0, within_s = 0.0;  ///< task_finished: within_s 0 means any time
  std::string mode;
  int body_region = 0;  ///< no_moving_contact: 0 for every region
  double speed_m_per_s = 0.0;
  Eigen::Vector3d displacement_m = Eigen::Vector3d::Zero();  ///< tool_moved, in W
  double tolerance_m = 0.0;                                  ///< tool_moved
  int sensor = -1;  ///< hidden_from, seen_by: index into the cell's sensors
  int human = -1;   ///< ... and into the scenario's humans
  int pixels = 0;   ///< seen_by
  int object = -1;  ///< object_kept_clear: index into the scenario's objects
  int line = 0;     ///< where it was written, for reports
};

struct Scenario {
  std::string name;
  std::string description;
  std::filesystem::path file;
  CellConfig cell;
  double duration_s = 0.0;
  std::uint32_t seed = 0;
  std::vector<double> trajectory_t_s;
  std::vector<std::vector<double>> trajectory_q;
  bool loop = false;
  std::vector<ScenarioHuman> humans;
  std::vector<ScenarioObject> objects;
  /// Times at which the operator sends a reset on /safety/reset [s], increasing.
  std::vector<double> resets_s;
  std::optional<bool> labels;  ///< sensor override
  /// The simulated hardware's own delays (physics of the cell, not the monitor's parameters):
  /// a frame reaches the monitor this long after its capture (exposure, transfer, driver) [s]
  double sensor_latency_s = 0.03;
  /// ... and the robot controller applies a received scaling this long after it arrived [s].
  double robot_command_delay_s = 0.01;
  std::vector<ScenarioFault> faults;
  ScenarioGuiding guiding;
  std::vector<ScenarioExpectation> expect;
};

/// Loads and checks a scenario and the cell it names. Throws ConfigError.
[[nodiscard]] Scenario load_scenario(const std::filesystem::path& file);

}  // namespace cobot_guard
