#pragma once
/// Private to transport: conversions between the generated C wire types and core types.
/// Outgoing samples point into scratch buffers owned by the writer (no copy of bulk data);
/// incoming samples are copied out of Cyclone's loan.

#include <dds/dds.h>

#include <algorithm>
#include <vector>

#include "builtin_interfaces/msg/Time.h"
#include "cobot_guard/msg/SafetyStatus.h"
#include "core/types.hpp"
#include "geometry_msgs/msg/Geometry.h"
#include "rosgraph_msgs/msg/Clock.h"
#include "sensor_msgs/msg/JointState.h"
#include "sensor_msgs/msg/PointCloud2.h"
#include "std_msgs/msg/Bool.h"
#include "std_msgs/msg/Float64.h"
#include "std_msgs/msg/Float64MultiArray.h"
#include "transport/transport.hpp"

namespace cobot_guard::transport {

inline builtin_interfaces_msg_dds__Time_ to_wire_time(std::int64_t ns) noexcept {
  std::int64_t sec = ns / 1'000'000'000;
  std::int64_t rem = ns % 1'000'000'000;
  if (rem < 0) {
    rem += 1'000'000'000;
    --sec;
  }
  return {static_cast<int32_t>(sec), static_cast<uint32_t>(rem)};
}

inline std::int64_t from_wire_time(const builtin_interfaces_msg_dds__Time_& t) noexcept {
  return static_cast<std::int64_t>(t.sec) * 1'000'000'000 + static_cast<std::int64_t>(t.nanosec);
}

/// Sequence view of caller-owned memory (the serializer only reads it).
template <class Seq, class E>
void view(Seq& seq, E* data, std::size_t n) noexcept {
  seq._maximum = static_cast<uint32_t>(n);
  seq._length = static_cast<uint32_t>(n);
  seq._buffer = data;
  seq._release = false;
}

inline char* c_str(const std::string& s) noexcept {
  return const_cast<char*>(s.c_str());
}
inline std::string from_c(const char* s) {
  return s != nullptr ? std::string(s) : std::string();
}

template <class T>
struct Wire;

template <>
struct Wire<JointStateSample> {
  using Type = sensor_msgs_msg_dds__JointState_;
  struct Buffers {
    std::array<char*, kMaxJoints> names{};
  };
  static const dds_topic_descriptor_t* descriptor() {
    return &sensor_msgs_msg_dds__JointState__desc;
  }
  static void to_wire(const JointStateSample& s, Type& w, Buffers& b) noexcept {
    w.header.stamp = to_wire_time(s.stamp_ns);
    w.header.frame_id = const_cast<char*>("");
    const auto cap = [](std::size_t n) { return std::min(n, kMaxJoints); };
    for (std::size_t i = 0; i < cap(s.name_count); ++i)
      b.names[i] = c_str(s.name[i]);
    view(w.name, b.names.data(), cap(s.name_count));
    view(w.position, const_cast<double*>(s.position.data()), cap(s.position_count));
    view(w.velocity, const_cast<double*>(s.velocity.data()), cap(s.velocity_count));
    view(w.effort, const_cast<double*>(s.effort.data()), cap(s.effort_count));
  }
  static void from_wire(const Type& w, JointStateSample& s) {
    s.stamp_ns = from_wire_time(w.header.stamp);
    s.name_count = w.name._length;
    s.position_count = w.position._length;
    s.velocity_count = w.velocity._length;
    s.effort_count = w.effort._length;
    for (std::size_t i = 0; i < std::min<std::size_t>(w.name._length, kMaxJoints); ++i) {
      const char* n = w.name._buffer[i] != nullptr ? w.name._buffer[i] : "";
      s.name[i].assign(n);  // reuses capacity: no allocation once warmed up
    }
    const auto copy = [](const dds_sequence_double& seq, std::array<double, kMaxJoints>& out) {
      std::copy_n(seq._buffer, std::min<std::size_t>(seq._length, kMaxJoints), out.begin());
    };
    copy(w.position, s.position);
    copy(w.velocity, s.velocity);
    copy(w.effort, s.effort);
  }
};

template <>
struct Wire<PointCloudSample> {
  using Type = sensor_msgs_msg_dds__PointCloud2_;
  struct Buffers {
    std::vector<sensor_msgs_msg_dds__PointField_> fields;
  };
  static const dds_topic_descriptor_t* descriptor() {
    return &sensor_msgs_msg_dds__PointCloud2__desc;
  }
  static void to_wire(const PointCloudSample& s, Type& w, Buffers& b) noexcept {
    w.header.stamp = to_wire_time(s.stamp_ns);
    w.header.frame_id = c_str(s.frame_id);
    w.height = s.height;
    w.width = s.width;
    b.fields.resize(s.fields.size());
    for (std::size_t i = 0; i < s.fields.size(); ++i) {
      b.fields[i] = {c_str(s.fields[i].name), s.fields[i].offset, s.fields[i].datatype,
                     s.fields[i].count};
    }
    view(w.fields, b.fields.data(), b.fields.size());
    w.is_bigendian = s.is_bigendian;
    w.point_step = s.point_step;
    w.row_step = s.row_step;
    view(w.data, const_cast<uint8_t*>(s.data.data()), s.data.size());
    w.is_dense = s.is_dense;
  }
  static void from_wire(const Type& w, PointCloudSample& s) {
    s.stamp_ns = from_wire_time(w.header.stamp);
    s.frame_id = from_c(w.header.frame_id);
    s.height = w.height;
    s.width = w.width;
    s.fields.resize(w.fields._length);
    for (std::size_t i = 0; i < w.fields._length; ++i) {
      const auto& f = w.fields._buffer[i];
      s.fields[i].name = from_c(f.name);
      s.fields[i].offset = f.offset;
      s.fields[i].datatype = f.datatype;
      s.fields[i].count = f.count;
    }
    s.is_bigendian = w.is_bigendian;
    s.point_step = w.point_step;
    s.row_step = w.row_step;
    s.data.assign(w.data._buffer, w.data._buffer + w.data._length);
    s.is_dense = w.is_dense;
  }
};

template <>
struct Wire<WrenchSample> {
  using Type = geometry_msgs_msg_dds__WrenchStamped_;
  struct Buffers {};
  static const dds_topic_descriptor_t* descriptor() {
    return &geometry_msgs_msg_dds__WrenchStamped__desc;
  }
  static void to_wire(const WrenchSample& s, Type& w, Buffers&) noexcept {
    w.header.stamp = to_wire_time(s.stamp_ns);
    w.header.frame_id = c_str(s.frame_id);
    w.wrench.force = {s.force_n[0], s.force_n[1], s.force_n[2]};
    w.wrench.torque = {s.torque_n_m[0], s.torque_n_m[1], s.torque_n_m[2]};
  }
  static void from_wire(const Type& w, WrenchSample& s) {
    s.stamp_ns = from_wire_time(w.header.stamp);
    s.frame_id = from_c(w.header.frame_id);
    s.force_n = {w.wrench.force.x, w.wrench.force.y, w.wrench.force.z};
    s.torque_n_m = {w.wrench.torque.x, w.wrench.torque.y, w.wrench.torque.z};
  }
};

template <>
struct Wire<SafetyStatusSample> {
  using Type = cobot_guard_msg_dds__SafetyStatus_;
  struct Buffers {};
  static const dds_topic_descriptor_t* descriptor() {
    return &cobot_guard_msg_dds__SafetyStatus__desc;
  }
  static geometry_msgs_msg_dds__Point_ point(const std::array<double, 3>& p) noexcept {
    return {p[0], p[1], p[2]};
  }
  static void to_wire(const SafetyStatusSample& s, Type& w, Buffers&) noexcept {
    w.stamp = to_wire_time(s.stamp_ns);
    w.mode = static_cast<uint8_t>(s.mode);
    w.mode_name = const_cast<char*>(mode_name(s.mode));
    w.speed_scaling = s.speed_scaling;
    w.min_distance_m = s.min_distance_m;
    w.protective_distance_m = s.protective_distance_m;
    w.measured_speed_margin_m = s.measured_speed_margin_m;
    w.closest_point_robot_m = point(s.closest_point_robot_m);
    w.closest_point_human_m = point(s.closest_point_human_m);
    w.limiting_link = c_str(s.limiting_link);
    w.limiting_rule = c_str(s.limiting_rule);
    w.body_region_id = s.body_region_id;
    w.human_speed_m_per_s = s.human_speed_m_per_s;
    w.robot_speed_m_per_s = s.robot_speed_m_per_s;
    w.v_rel_max_m_per_s = s.v_rel_max_m_per_s;
    w.effective_mass_kg = s.effective_mass_kg;
    w.reflected_mass_kg = s.reflected_mass_kg;
    w.cycle_latency_s = s.cycle_latency_s;
    w.inputs_taken = s.inputs_taken;
    w.fault_reason = c_str(s.fault_reason);
    w.warnings = c_str(s.warnings);
    w.security = c_str(s.security);
  }
  static void from_wire(const Type& w, SafetyStatusSample& s) {
    s.stamp_ns = from_wire_time(w.stamp);
    // An unknown mode number is reported as a fault stop: never read as permission to move.
    s.mode = w.mode <= static_cast<uint8_t>(Mode::kHandGuiding) ? static_cast<Mode>(w.mode)
                                                                : Mode::kFaultStop;
    s.speed_scaling = w.speed_scaling;
    s.min_distance_m = w.min_distance_m;
    s.protective_distance_m = w.protective_distance_m;
    s.measured_speed_margin_m = w.measured_speed_margin_m;
    const auto& r = w.closest_point_robot_m;
    const auto& h = w.closest_point_human_m;
    s.closest_point_robot_m = {r.x, r.y, r.z};
    s.closest_point_human_m = {h.x, h.y, h.z};
    s.limiting_link = from_c(w.limiting_link);
    s.limiting_rule = from_c(w.limiting_rule);
    s.body_region_id = w.body_region_id;
    s.human_speed_m_per_s = w.human_speed_m_per_s;
    s.robot_speed_m_per_s = w.robot_speed_m_per_s;
    s.v_rel_max_m_per_s = w.v_rel_max_m_per_s;
    s.effective_mass_kg = w.effective_mass_kg;
    s.reflected_mass_kg = w.reflected_mass_kg;
    s.cycle_latency_s = w.cycle_latency_s;
    s.inputs_taken = w.inputs_taken;
    s.fault_reason = from_c(w.fault_reason);
    s.warnings = from_c(w.warnings);
    s.security = from_c(w.security);
  }
};

template <>
struct Wire<Float64Sample> {
  using Type = std_msgs_msg_dds__Float64_;
  struct Buffers {};
  static const dds_topic_descriptor_t* descriptor() { return &std_msgs_msg_dds__Float64__desc; }
  static void to_wire(const Float64Sample& s, Type& w, Buffers&) noexcept { w.data = s.data; }
  static void from_wire(const Type& w, Float64Sample& s) { s.data = w.data; }
};

template <>
struct Wire<BoolSample> {
  using Type = std_msgs_msg_dds__Bool_;
  struct Buffers {};
  static const dds_topic_descriptor_t* descriptor() { return &std_msgs_msg_dds__Bool__desc; }
  static void to_wire(const BoolSample& s, Type& w, Buffers&) noexcept { w.data = s.data; }
  static void from_wire(const Type& w, BoolSample& s) { s.data = w.data; }
};

template <>
struct Wire<Float64ArraySample> {
  using Type = std_msgs_msg_dds__Float64MultiArray_;
  struct Buffers {
    std_msgs_msg_dds__MultiArrayDimension_ dim{};
  };
  static const dds_topic_descriptor_t* descriptor() {
    return &std_msgs_msg_dds__Float64MultiArray__desc;
  }
  static void to_wire(const Float64ArraySample& s, Type& w, Buffers& b) noexcept {
    // ros2_control's forward command controllers read `data` only; the layout names the axis.
    b.dim.label = const_cast<char*>("joints");
    b.dim.size = static_cast<uint32_t>(s.data.size());
    b.dim.stride = static_cast<uint32_t>(s.data.size());
    view(w.layout.dim, &b.dim, 1);
    w.layout.data_offset = 0;
    view(w.data, const_cast<double*>(s.data.data()), s.data.size());
  }
  static void from_wire(const Type& w, Float64ArraySample& s) {
    s.data.assign(w.data._buffer, w.data._buffer + w.data._length);
  }
};

template <>
struct Wire<ClockSample> {
  using Type = rosgraph_msgs_msg_dds__Clock_;
  struct Buffers {};
  static const dds_topic_descriptor_t* descriptor() { return &rosgraph_msgs_msg_dds__Clock__desc; }
  static void to_wire(const ClockSample& s, Type& w, Buffers&) noexcept {
    w.clock = to_wire_time(s.clock_ns);
  }
  static void from_wire(const Type& w, ClockSample& s) { s.clock_ns = from_wire_time(w.clock); }
};

}  // namespace cobot_guard::transport
