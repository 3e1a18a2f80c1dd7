#pragma once
/// The catalogue of the monitor's topics: ROS name, ROS type and the QoS each side uses
/// (docs/topics.md gives the reasons). Service, runner, app, benchmarks and tests take names
/// and profiles from here, never from literals.

#include <array>
#include <cstdint>
#include <string_view>

#include "transport/transport.hpp"

namespace cobot_guard::topics {

/// Default longest gap between two publications of the safety outputs [ns] (20 ms).
inline constexpr std::int64_t kDefaultHeartbeatNs = 20'000'000;

/// The QoS profiles of transport::qos.
enum class Profile : std::uint8_t {
  kSensorInput,   ///< best effort, newest only: matches any publisher
  kCommandInput,  ///< reliable, newest only
  kSafetyOutput,  ///< reliable, offered deadline 2 heartbeats, liveliness lease 4 heartbeats
  kSafetyWatch,   ///< a subscriber of the safety outputs (no deadline or lease requested)
};

/// QoS of a profile; `heartbeat_ns` sets the safety output's deadline and lease.
[[nodiscard]] inline transport::Qos qos_of(Profile p,
                                           std::int64_t heartbeat_ns = kDefaultHeartbeatNs) {
  switch (p) {
    case Profile::kSensorInput:
      return transport::qos::sensor_input();
    case Profile::kCommandInput:
      return transport::qos::command_input();
    case Profile::kSafetyOutput:
      return transport::qos::safety_output(2 * heartbeat_ns, 4 * heartbeat_ns);
    case Profile::kSafetyWatch:
      break;
  }
  return transport::qos::safety_watch(0, 0);
}

/// One topic: the monitor subscribes with `reader` (its inputs) or publishes with `writer`
/// (its outputs); the project's other programs (the simulated cell, feed, reset, echo) take
/// the other side's profile.
struct Topic {
  std::string_view name;      ///< ROS name; on the wire "rt/" + name without the slash
  std::string_view ros_type;  ///< ROS interface
  Profile writer;             ///< how it is published
  Profile reader;             ///< how it is subscribed
  bool monitor_input;         ///< the monitor subscribes to it (else publishes it)
  [[nodiscard]] transport::Qos writer_qos(std::int64_t heartbeat_ns = kDefaultHeartbeatNs) const {
    return qos_of(writer, heartbeat_ns);
  }
  [[nodiscard]] transport::Qos reader_qos() const { return qos_of(reader); }
};

inline constexpr Topic kJointStates{"/joint_states", "sensor_msgs/msg/JointState",
                                    Profile::kCommandInput, Profile::kSensorInput, true};
inline constexpr Topic kHumanPoints{"/human/points", "sensor_msgs/msg/PointCloud2",
                                    Profile::kCommandInput, Profile::kSensorInput, true};
inline constexpr Topic kWrench{"/ft_sensor/wrench", "geometry_msgs/msg/WrenchStamped",
                               Profile::kCommandInput, Profile::kSensorInput, true};
inline constexpr Topic kGuidingEnable{"/hand_guiding/enable", "std_msgs/msg/Bool",
                                      Profile::kCommandInput, Profile::kCommandInput, true};
inline constexpr Topic kReset{"/safety/reset", "std_msgs/msg/Bool", Profile::kCommandInput,
                              Profile::kCommandInput, true};
inline constexpr Topic kClock{"/clock", "rosgraph_msgs/msg/Clock", Profile::kCommandInput,
                              Profile::kSensorInput, true};
inline constexpr Topic kSpeedScaling{"/safety/speed_scaling", "std_msgs/msg/Float64",
                                     Profile::kSafetyOutput, Profile::kSafetyWatch, false};
inline constexpr Topic kStatus{"/safety/status", "cobot_guard/msg/SafetyStatus",
                               Profile::kSafetyOutput, Profile::kSafetyWatch, false};
inline constexpr Topic kGuidingCommand{"/hand_guiding/joint_velocity_cmd",
                                       "std_msgs/msg/Float64MultiArray", Profile::kCommandInput,
                                       Profile::kCommandInput, false};

/// Every topic of the monitor.
inline constexpr std::array<const Topic*, 9> kAll{&kJointStates,   &kHumanPoints, &kWrench,
                                                  &kGuidingEnable, &kReset,       &kClock,
                                                  &kSpeedScaling,  &kStatus,      &kGuidingCommand};

/// The topic of that ROS name, or null.
[[nodiscard]] constexpr const Topic* find(std::string_view name) noexcept {
  for (const Topic* t : kAll) {
    if (t->name == name)
      return t;
  }
  return nullptr;
}

}  // namespace cobot_guard::topics
