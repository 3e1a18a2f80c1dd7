#pragma once
/// Input health law: decides from the age and validity of the inputs whether the monitor may
/// compute anything at all. Pure: no DDS, no YAML, no allocation.

#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "core/types.hpp"
#include "model/robot_model.hpp"

namespace cobot_guard {

/// Why a joint-state sample was rejected.
enum class JointStateFault : std::uint8_t {
  kNone,
  kWrongSize,         ///< position count (or names, velocities) != model dof
  kUnknownNames,      ///< names do not match the model's joint names
  kNonFinite,         ///< NaN or infinite position or velocity
  kOutOfLimits,       ///< a position beyond the model's limits (+ kLimitTolerance)
  kOutOfOrder,        ///< its stamp is older than the previous sample's (replayed or reordered)
  kOverspeed,         ///< a velocity beyond the model's limit (+ kVelocityTolerance): the law's
                      ///< speed bounds come from these limits, so a robot beyond them is a fault
  kVelocityMismatch,  ///< velocities that disagree with the positions' change since the
                      ///< previous sample (a driver reporting zeros while the robot moves)
  kStampAhead,        ///< stamped further ahead of the monitor's clock than the clock-offset
                      ///< bound: a stamp that lies cannot give the sample's age
};

/// Tolerance on position limits before a sample counts as out of limits [rad or m]:
/// encoders may read slightly past a limit the controller holds.
inline constexpr double kLimitTolerance = 1e-3;

/// Relative tolerance on velocity limits before a sample counts as too fast (encoder and
/// differentiation noise).
inline constexpr double kVelocityTolerance = 0.05;

/// Reported velocity against the positions' finite difference over the previous sample's
/// interval: they may differ by this [rad/s or m/s] plus kVelocityMismatchRelative of the larger.
/// A robot accelerating at a [rad/s^2] makes them differ by about a dt / 2 (10 rad/s^2 at 500 Hz:
/// 0.01 rad/s), encoder quantisation q_res / dt (a 20-bit encoder at 500 Hz: 0.003 rad/s).
inline constexpr double kVelocityMismatchAbsolute = 0.1;
inline constexpr double kVelocityMismatchRelative = 0.2;
/// Only samples closer than this [ns] are compared (farther apart the difference averages over
/// too much motion; the joint-state timeout stops the robot long before).
inline constexpr std::int64_t kVelocityCheckMaxGapNs = 50'000'000;

/// Result of validate_joint_state: q and qd in the model's joint order.
struct JointStateCheck {
  JointStateFault fault = JointStateFault::kNone;
  std::size_t joint = 0;      ///< offending model joint index, where one applies
  bool has_velocity = false;  ///< the sample carried velocities
};

/// Validates a sample against the model and maps it into model order (by name when names are
/// given, else by position). Writes q and qd (size model.dof()); allocates nothing.
[[nodiscard]] JointStateCheck validate_joint_state(const RobotModel& model,
                                                   const JointStateSample& sample,
                                                   std::span<double> q,
                                                   std::span<double> qd) noexcept;

/// No sample taken yet.
inline constexpr std::int64_t kNeverTaken = std::numeric_limits<std::int64_t>::min();

/// How far a stamp is ahead of `clock_ns` (the clock the stamps are on, read at reception)
/// [ns]: negative for a stamp in the past. Saturates instead of overflowing.
[[nodiscard]] std::int64_t stamp_ahead_ns(std::int64_t stamp_ns, std::int64_t clock_ns) noexcept;

/// When a sample received at `now_ns` (the monitor's clock) was true at the earliest: its
/// stamp's age on `stamp_clock_ns` plus `clock_offset_max_ns` before reception, never after
/// it (a stamp may be ahead by up to the offset), and possibly before the clock's epoch (a
/// stamp older than the clock itself is very old, not as old as the clock). Inputs whose stamp
/// is further ahead are a fault (their callers check stamp_ahead_ns first).
[[nodiscard]] std::int64_t data_taken_ns(std::int64_t now_ns, std::int64_t stamp_ns,
                                         std::int64_t stamp_clock_ns,
                                         std::int64_t clock_offset_max_ns) noexcept;

/// Freshness and validity of every input at one instant.
struct InputHealthInputs {
  std::int64_t now_ns = 0;  ///< CLOCK_MONOTONIC
  /// When the last joint state was true at the earliest (kNeverTaken: none yet): its
  /// reception, or earlier by its stamp's age plus the clock-offset bound (data_taken_ns; it may
  /// lie before the clock's epoch).
  std::int64_t joint_state_taken_ns = kNeverTaken;
  JointStateCheck joint_state;  ///< check of that sample
  /// The same for each sensor's last cloud (kNeverTaken: none yet), sensors 0 .. sensors - 1.
  struct Sensor {
    std::int64_t taken_ns = kNeverTaken;
    bool valid = false;      ///< the last cloud passed every check and made its part of the map
    const char* error = "";  ///< why not, when invalid
  };
  std::array<Sensor, kMaxSensors> human_points{};
};

struct InputHealthLimits {
  std::int64_t joint_state_timeout_ns = 0;
  std::int64_t human_points_timeout_ns = 0;
  /// The cell's sensors (in.human_points[i] is sensors[i]'s, at most kMaxSensors), for the
  /// reasons: with one sensor they name its topic, with several they start "sensor 'NAME': ".
  struct Sensor {
    std::string name, topic;
  };
  std::vector<Sensor> sensors;
};

/// Appends every reason the inputs forbid motion to `reason` (separated by "; ") and returns
/// true when there is none. `reason` should have capacity reserved: then nothing allocates.
[[nodiscard]] bool inputs_healthy(const RobotModel& model, const InputHealthLimits& limits,
                                  const InputHealthInputs& in, std::string& reason) noexcept;

}  // namespace cobot_guard
