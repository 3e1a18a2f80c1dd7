#pragma once
/// Loading and validating the YAML configuration: robot models and cells (docs/formats.md).
/// Everything here runs at configuration time and throws ConfigError; nothing here runs in the
/// cycle.

#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "config/config_error.hpp"
#include "guiding/hand_guiding.hpp"
#include "model/robot_model.hpp"
#include "perception/background.hpp"
#include "perception/human_map.hpp"
#include "perception/unseen_space.hpp"
#include "safety/safety_params.hpp"

namespace cobot_guard {

/// A depth sensor of the cell.
struct SensorConfig {
  std::string name;   ///< also the frame_id its clouds carry
  std::string topic;  ///< the topic its clouds come on (none given: /human/points)
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();  ///< sensor pose in the cell (world)
  int width_px = 0;
  int height_px = 0;
  double fov_horizontal_deg = 0.0;
  double fov_vertical_deg = 0.0;
  double rate_hz = 0.0;
  double range_min_m = 0.0;
  double range_max_m = 0.0;
  double range_noise_m = 0.0;  ///< standard deviation
  double dropout = 0.0;        ///< fraction of pixels with no return, [0, 1)
  /// The reference background check (perception/background.hpp): a return up to this beyond
  /// a pixel's background is it; more than this fraction of the pixels that must see their
  /// background not seeing it makes the sensor unhealthy.
  double background_tolerance_m = 0.0;
  double background_max_mismatch_fraction = 0.0;
  bool background_check = true;  ///< false: `background: none` (warned about)
  /// `background.taught`: the file it was taught to (empty: computed from the cell's floor and
  /// boxes) and its range per pixel (row-major, NaN: nothing to be seen).
  std::filesystem::path background_taught_file;
  std::vector<float> background_taught_range_m;
};

/// A static axis-aligned box of the scene, in the cell (world) frame.
struct BoxConfig {
  std::string name;
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();
};

/// Hand guiding of the cell (key `hand_guiding`, optional: without it the enable is refused).
struct HandGuidingConfig {
  bool configured = false;
  std::string wrench_frame;       ///< frame_id the /ft_sensor/wrench samples must carry
  HandGuidingParams params;       ///< admittance, wrench processing, speed limits, IK
  double enable_timeout_s = 0.0;  ///< an enable older than this counts as released
  double wrench_timeout_s = 0.0;  ///< a wrench older than this while guiding: fault stop
  /// Points within this distance of the tool centre point are the operator's hands at the
  /// handle: SSM leaves them out while guiding (and only then).
  double operator_zone_radius_m = 0.0;
};

/// The cell's `audit` section: where the monitor keeps its safety record (docs/formats.md).
struct AuditConfig {
  std::filesystem::path path;            ///< resolved; empty: no audit log
  std::uint64_t max_bytes = 10'000'000;  ///< rotate before a line would take the file beyond
  int keep = 5;                          ///< rotated files kept (FILE.1 .. FILE.keep), >= 1
};

/// The cell's `security` section: DDS Security with a keystore of the cell's roles
/// (docs/security.md). Without it, DDS Security is off (a warning).
struct SecurityConfig {
  std::filesystem::path keystore;  ///< resolved; empty: DDS Security off
  /// serve, run and replay make the keystore (`security init`) when it does not exist: a
  /// demonstration's choice (the CA keys then live on the cell's machine; a warning).
  bool create_if_missing = false;
};

struct CellConfig {
  std::string name;
  std::filesystem::path file;        ///< where it was read from
  std::filesystem::path robot_file;  ///< resolved robot model path
  RobotModel robot;
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();  ///< robot base in the cell (world)
  std::vector<SensorConfig> sensors;
  double floor_z_m = 0.0;  ///< floor height in the cell frame
  std::vector<BoxConfig> boxes;
  /// Volumes no person can enter (inside a machine, behind a fence): never possibly occupied
  /// (scene.guarded; not seen by the cameras' backgrounds, not solid for the map).
  std::vector<BoxConfig> guarded;
  SafetyParams safety;
  PerceptionParams perception;
  HandGuidingConfig hand_guiding;
  int dds_domain = 0;
  std::filesystem::path dds_config;  ///< Cyclone XML, resolved; empty: the bundled default
  AuditConfig audit;
  SecurityConfig security;
  /// What the cell runs with that is less safe than the standard or the safe choice: its
  /// named deviations and less safe options, one line each. The status carries them
  /// (`warnings`), check-config and serve print them.
  std::vector<std::string> warnings;
};

/// The warning of a monitor run without DDS Security on `domain` (serve, run, check-config).
[[nodiscard]] std::string security_off_warning(int domain);

/// Where `${RUNTIME_DIR}` in a cell's paths points: $XDG_RUNTIME_DIR/cobot-guard, else
/// /tmp/cobot-guard-UID.
[[nodiscard]] std::filesystem::path runtime_dir();

/// What kind of file a YAML configuration is (by its top-level keys).
enum class ConfigKind { kRobot, kCell };

/// Loads a robot model YAML. Throws ConfigError.
[[nodiscard]] RobotModel load_robot_model(const std::filesystem::path& file);

/// Writes a robot model as YAML in the format load_robot_model reads (round trip exact to
/// 17 significant digits); `header` becomes comment lines at the top. Throws ConfigError when
/// the file cannot be written.
void save_robot_model(const RobotModel& model, const std::filesystem::path& file,
                      const std::string& header);

/// Loads a cell YAML and the robot model it names. Throws ConfigError.
[[nodiscard]] CellConfig load_cell(const std::filesystem::path& file);

/// Sensor i's reference background, from its pose and intrinsics and the cell's floor and
/// boxes (perception/background.hpp), or as taught (`background.taught`).
[[nodiscard]] BackgroundModel sensor_background(const CellConfig& cell, std::size_t i);
/// ... from the cell's floor and boxes alone, also where the sensor's background is taught
/// (what a taught one is checked against).
[[nodiscard]] BackgroundModel sensor_background_of_cell(const CellConfig& cell, std::size_t i);

/// The unseen-space model of the cell (perception.occluded_space: possibly_occupied): its
/// parameters (growth at the ISO 13855 largest speed; the boxes and guarded volumes solid) and
/// each sensor's camera over the floor and boxes (perception/unseen_space.hpp).
[[nodiscard]] UnseenParams unseen_params(const CellConfig& cell);
[[nodiscard]] std::vector<UnseenCamera> unseen_cameras(const CellConfig& cell);

/// Tells a robot file (has `joints`) from a cell file (has `robot`). Throws ConfigError.
[[nodiscard]] ConfigKind detect_config_kind(const std::filesystem::path& file);

/// Pose from xyz [m] and roll-pitch-yaw [rad] (R = Rz(yaw) Ry(pitch) Rx(roll)).
[[nodiscard]] Eigen::Isometry3d pose_from_xyz_rpy(const Eigen::Vector3d& xyz_m,
                                                  const Eigen::Vector3d& rpy_rad);

}  // namespace cobot_guard
