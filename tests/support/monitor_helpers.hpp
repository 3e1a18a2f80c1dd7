#pragma once
/// Taking samples in tests that do not exercise their age: each sample arrives the instant it
/// was stamped, on a clock that agrees with the monitor's (the stamp clock reads the stamp).
/// Tests of stamps and ages call monitor_take_* with the stamp clock themselves.

#include "monitor/monitor.hpp"

namespace cobot_guard::test {

inline void take_joint_state(const MonitorModel& model, MonitorData& data,
                             const JointStateSample& sample, std::int64_t now_ns) {
  monitor_take_joint_state(model, data, sample, now_ns, sample.stamp_ns);
}

inline void take_cloud(const MonitorModel& model, MonitorData& data, const PointCloudSample& sample,
                       std::int64_t now_ns) {
  monitor_take_cloud(model, data, sample, now_ns, sample.stamp_ns);
}

}  // namespace cobot_guard::test
