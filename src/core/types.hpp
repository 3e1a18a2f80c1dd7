#pragma once
/// Plain data types shared by every library: samples as the service sees them, independent of
/// the wire (transport converts) and of any file format (config parses).

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace cobot_guard {

/// Compile-time maximum joint count; buffers are sized with it so the cycle never allocates.
inline constexpr std::size_t kMaxJoints = 16;
/// Most depth sensors a cell may have (each its own topic, freshness and health).
inline constexpr std::size_t kMaxSensors = 8;

/// A joint-state sample as received on /joint_states.
/// Counts are the received sequence lengths, even when they exceed kMaxJoints (then only the
/// first kMaxJoints entries are copied), so a validator can reject a wrong size.
struct JointStateSample {
  std::int64_t stamp_ns = 0;  ///< header stamp [ns since epoch of the publisher's clock]
  std::size_t name_count = 0;
  std::size_t position_count = 0;
  std::size_t velocity_count = 0;
  std::size_t effort_count = 0;
  std::array<std::string, kMaxJoints> name{};
  std::array<double, kMaxJoints> position{};  ///< [rad] or [m]
  std::array<double, kMaxJoints> velocity{};  ///< [rad/s] or [m/s]
  std::array<double, kMaxJoints> effort{};    ///< [N m] or [N]
};

/// One field of a point cloud (mirrors sensor_msgs/PointField).
struct CloudField {
  std::string name;
  std::uint32_t offset = 0;   ///< [bytes] from the start of a point
  std::uint8_t datatype = 0;  ///< sensor_msgs/PointField constants (7 = FLOAT32)
  std::uint32_t count = 0;
};

/// A point cloud as received on /human/points (mirrors sensor_msgs/PointCloud2).
struct PointCloudSample {
  std::int64_t stamp_ns = 0;
  std::string frame_id;
  std::uint32_t height = 0;
  std::uint32_t width = 0;
  std::vector<CloudField> fields;
  bool is_bigendian = false;
  std::uint32_t point_step = 0;  ///< [bytes]
  std::uint32_t row_step = 0;    ///< [bytes]
  std::vector<std::uint8_t> data;
  bool is_dense = false;
};

/// sensor_msgs/PointField datatype ids.
enum class CloudType : std::uint8_t {
  kInt8 = 1,
  kUint8 = 2,
  kInt16 = 3,
  kUint16 = 4,
  kInt32 = 5,
  kUint32 = 6,
  kFloat32 = 7,
  kFloat64 = 8,
};

/// A force/torque sample (mirrors geometry_msgs/WrenchStamped).
struct WrenchSample {
  std::int64_t stamp_ns = 0;
  std::string frame_id;
  std::array<double, 3> force_n{};
  std::array<double, 3> torque_n_m{};
};

/// Monitor modes, numbered as cobot_guard/msg/SafetyStatus MODE_* constants.
enum class Mode : std::uint8_t {
  kNormal = 0,
  kReduced = 1,
  kProtectiveStop = 2,
  kFaultStop = 3,
  kHandGuiding = 4,
};

/// Name of a mode as written in the status and in scenario files.
const char* mode_name(Mode mode) noexcept;

/// Everything the monitor reports each cycle (mirrors cobot_guard/msg/SafetyStatus).
/// Values that were not computed are NaN. Positions are in the robot base frame.
struct SafetyStatusSample {
  std::int64_t stamp_ns = 0;
  Mode mode = Mode::kFaultStop;
  double speed_scaling = 0.0;          ///< [0, 1]
  double min_distance_m = 0.0;         ///< [m]
  double protective_distance_m = 0.0;  ///< S_p [m]
  /// The smallest D less S_p at the robot's measured speed, its reaction to a new scale
  /// granted, over every pure-SSM pair [m]: below 0 a protective stop (NaN: not computed).
  double measured_speed_margin_m = 0.0;
  std::array<double, 3> closest_point_robot_m{};
  std::array<double, 3> closest_point_human_m{};
  std::string limiting_link;
  std::string limiting_rule;
  std::uint8_t body_region_id = 0;  ///< ISO/TS 15066 region id, 0 = unknown
  double human_speed_m_per_s = 0.0;
  double robot_speed_m_per_s = 0.0;
  double v_rel_max_m_per_s = 0.0;
  double effective_mass_kg = 0.0;
  double reflected_mass_kg = 0.0;
  double cycle_latency_s = 0.0;
  /// Input samples the monitor has taken so far (every topic): with simulated time a player
  /// waits for this to count its last input before it sends the next (lockstep).
  std::uint64_t inputs_taken = 0;
  std::string fault_reason;
  /// The cell's deviations from the standard and less safe options, "; "-separated (constant
  /// for a run); empty: none.
  std::string warnings;
  /// DDS Security of the monitor's participant: "off", or "dds_security role ROLE".
  std::string security;
};

}  // namespace cobot_guard
