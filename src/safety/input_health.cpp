#include "safety/input_health.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

namespace cobot_guard {

JointStateCheck validate_joint_state(const RobotModel& model, const JointStateSample& sample,
                                     std::span<double> q, std::span<double> qd) noexcept {
  JointStateCheck check;
  const std::size_t n = model.dof();
  if (sample.position_count != n || (sample.name_count != 0 && sample.name_count != n) ||
      (sample.velocity_count != 0 && sample.velocity_count != n)) {
    check.fault = JointStateFault::kWrongSize;
    return check;
  }
  check.has_velocity = sample.velocity_count == n;
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t k = i;  // index in the sample of model joint i
    if (sample.name_count != 0) {
      k = n;
      for (std::size_t j = 0; j < n; ++j) {
        if (sample.name[j] == model.joints[i].name) {
          k = j;
          break;
        }
      }
      if (k == n) {
        check.fault = JointStateFault::kUnknownNames;
        check.joint = i;
        return check;
      }
    }
    q[i] = sample.position[k];
    qd[i] = check.has_velocity ? sample.velocity[k] : 0.0;
    if (!std::isfinite(q[i]) || !std::isfinite(qd[i])) {
      check.fault = JointStateFault::kNonFinite;
      check.joint = i;
      return check;
    }
    const JointModel& joint = model.joints[i];
    if (q[i] < joint.position_min - kLimitTolerance ||
        q[i] > joint.position_max + kLimitTolerance) {
      check.fault = JointStateFault::kOutOfLimits;
      check.joint = i;
      return check;
    }
    if (std::abs(qd[i]) > joint.velocity_max * (1.0 + kVelocityTolerance)) {
      check.fault = JointStateFault::kOverspeed;
      check.joint = i;
      return check;
    }
  }
  return check;
}

namespace {

void add(std::string& reason, const char* text) noexcept {
  if (!reason.empty())
    reason += "; ";
  reason += text;
}

void add_joint(std::string& reason, const char* text, const char* joint) noexcept {
  add(reason, text);
  reason += joint;
}

void append_ms(std::string& reason, std::int64_t age_ns) noexcept {
  char buf[32];
  const auto ms = static_cast<long long>(age_ns / 1'000'000);
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, ms);
  if (ec == std::errc())
    reason.append(buf, end);
}

void add_age(std::string& reason, const char* text, std::int64_t age_ns) noexcept {
  add(reason, text);
  append_ms(reason, age_ns);
  reason += " ms old)";
}

}  // namespace

std::int64_t stamp_ahead_ns(std::int64_t stamp_ns, std::int64_t clock_ns) noexcept {
  constexpr double kLimit = 1e17;  // about 3 years: any age beyond is "very old"
  const double d =
      std::clamp(static_cast<double>(stamp_ns) - static_cast<double>(clock_ns), -kLimit, kLimit);
  return static_cast<std::int64_t>(d);
}

std::int64_t data_taken_ns(std::int64_t now_ns, std::int64_t stamp_ns, std::int64_t stamp_clock_ns,
                           std::int64_t clock_offset_max_ns) noexcept {
  const std::int64_t age_ns =
      std::max<std::int64_t>(0, clock_offset_max_ns - stamp_ahead_ns(stamp_ns, stamp_clock_ns));
  return now_ns - age_ns;  // |age| <= 1e17 + offset: no overflow for any clock reading in use
}

bool inputs_healthy(const RobotModel& model, const InputHealthLimits& limits,
                    const InputHealthInputs& in, std::string& reason) noexcept {
  const std::size_t before = reason.size();
  if (in.joint_state_taken_ns == kNeverTaken) {
    add(reason, "joint states missing (none received on /joint_states)");
  } else if (in.now_ns - in.joint_state_taken_ns > limits.joint_state_timeout_ns) {
    add_age(reason, "joint states stale (", in.now_ns - in.joint_state_taken_ns);
  } else {
    // The name is referred to, never copied (a ternary with "" would make a std::string
    // temporary on every healthy cycle).
    const char* joint =
        in.joint_state.joint < model.dof() ? model.joints[in.joint_state.joint].name.c_str() : "";
    switch (in.joint_state.fault) {
      case JointStateFault::kNone:
        break;
      case JointStateFault::kWrongSize:
        add(reason, "joint state has the wrong size for the robot model");
        break;
      case JointStateFault::kUnknownNames:
        add_joint(reason, "joint state lacks model joint ", joint);
        break;
      case JointStateFault::kNonFinite:
        add_joint(reason, "joint state not finite at ", joint);
        break;
      case JointStateFault::kOutOfLimits:
        add_joint(reason, "joint state outside position limits at ", joint);
        break;
      case JointStateFault::kOverspeed:
        add_joint(reason, "joint state faster than its velocity limit at ", joint);
        break;
      case JointStateFault::kVelocityMismatch:
        add_joint(reason, "joint state velocity disagrees with its position change at ", joint);
        break;
      case JointStateFault::kOutOfOrder:
        add(reason, "joint state stamp older than the previous one (out of order)");
        break;
      case JointStateFault::kStampAhead:
        add(reason,
            "joint state stamped ahead of the monitor's clock by more than "
            "timeouts.clock_offset_max_s");
        break;
    }
  }
  const std::size_t count = std::min(limits.sensors.size(), kMaxSensors);
  if (count == 0)
    add(reason, "human data missing (the cell has no sensor)");
  for (std::size_t s = 0; s < count; ++s) {
    const InputHealthInputs::Sensor& h = in.human_points[s];
    const char* name = limits.sensors[s].name.c_str();
    const char* topic = limits.sensors[s].topic.c_str();
    // "; ", and with several sensors "sensor 'NAME': ", before the sensor's reason.
    const auto start = [&](const char* what) {
      add(reason, count > 1 ? "sensor '" : "");
      if (count > 1) {
        reason += name;
        reason += "': ";
      }
      reason += what;
    };
    if (h.taken_ns == kNeverTaken) {
      start("human data missing (none received on ");
      reason += topic;
      reason += ")";
    } else if (in.now_ns - h.taken_ns > limits.human_points_timeout_ns) {
      start("human data stale (");
      append_ms(reason, in.now_ns - h.taken_ns);
      reason += " ms old)";
    } else if (!h.valid) {
      start("human data malformed: ");
      reason += h.error;
    }
  }
  return reason.size() == before;
}

}  // namespace cobot_guard
