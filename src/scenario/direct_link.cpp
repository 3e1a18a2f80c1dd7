// The monitor law in the simulated cell's process, without DDS (runner/monitor_link.hpp): every
// input is taken and answered as `serve --sim-time` does (service/service.cpp), so a run gives
// the timeline of the DDS lockstep run.

#include <algorithm>

#include "core/clock.hpp"
#include "monitor/monitor.hpp"
#include "scenario/monitor_link.hpp"
#include "service/service.hpp"

namespace cobot_guard {

namespace {

class DirectLink final : public MonitorLink {
 public:
  explicit DirectLink(const Scenario& sc) : model_(sc.cell), data_(model_) {
    heartbeat_ns_ = ServiceOptions{}.heartbeat_ns;
  }

  void clock(std::int64_t t_ns) override {
    input([&] { now_ns_ = std::max(now_ns_, t_ns); });  // simulated time never runs back
  }
  void joint_state(const JointStateSample& s) override {
    input([&] { monitor_take_joint_state(model_, data_, s, now_ns_, now_ns_); });
  }
  void cloud(std::size_t sensor, const PointCloudSample& s) override {
    input([&] { monitor_take_cloud(model_, data_, sensor, s, now_ns_, now_ns_); });
  }
  void wrench(const WrenchSample& s) override {
    input([&] { monitor_take_wrench(model_, data_, s, now_ns_); });
  }
  void enable(bool pressed) override {
    input([&] { monitor_take_enable(data_, pressed, now_ns_); });
  }
  void reset() override {
    input([&] { monitor_take_reset(data_, true); });
  }
  std::optional<double> take_scaling() override { return take(scaling_); }
  std::optional<SafetyStatusSample> take_status() override { return take(status_); }
  std::optional<std::vector<double>> take_command() override { return take(command_); }
  bool alive() override { return !dead_; }
  void kill() override { dead_ = true; }

 private:
  template <class T>
  static std::optional<T> take(std::optional<T>& slot) {
    std::optional<T> out = std::move(slot);
    slot.reset();
    return out;
  }
  /// One input, as the service's cycle takes it in simulated time: `take` it, refresh, evaluate
  /// when due (a joint state, an enable sample, the heartbeat), and publish (the last
  /// evaluation again when none was due: the lockstep answer). A dead monitor takes nothing.
  template <class Take>
  void input(Take&& take) {
    if (dead_)
      return;
    const std::int64_t wall_start = steady_now_ns();  // the service times its cycle so
    take();
    ++inputs_;
    monitor_refresh(model_, data_, now_ns_);
    if (monitor_due(data_, now_ns_, heartbeat_ns_))
      (void)monitor_evaluate(model_, data_, {now_ns_, nullptr});
    SafetyStatusSample& st = data_.status;
    st.stamp_ns = now_ns_;
    st.cycle_latency_s = static_cast<double>(steady_now_ns() - wall_start) * 1e-9;
    st.inputs_taken = inputs_;
    scaling_ = st.speed_scaling;
    status_ = st;
    const std::span<const double> cmd = monitor_command(model_, data_);
    if (!cmd.empty())
      command_.emplace(cmd.begin(), cmd.end());
  }

  const MonitorModel model_;
  MonitorData data_;
  std::int64_t heartbeat_ns_ = 0;
  std::int64_t now_ns_ = 0;
  std::uint64_t inputs_ = 0;
  bool dead_ = false;
  std::optional<double> scaling_;
  std::optional<SafetyStatusSample> status_;
  std::optional<std::vector<double>> command_;
};

}  // namespace

std::unique_ptr<MonitorLink> make_direct_link(const Scenario& sc) {
  return std::make_unique<DirectLink>(sc);
}

}  // namespace cobot_guard
