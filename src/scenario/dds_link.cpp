// The simulated cell's side of the monitor's topics over real DDS (runner/monitor_link.hpp).

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "core/clock.hpp"
#include "scenario/monitor_link.hpp"
#include "service/service.hpp"
#include "transport/security.hpp"
#include "transport/topics.hpp"
#include "transport/transport.hpp"

namespace cobot_guard {

namespace {

/// The scenario's operator, as the monitor's audit log names the sender of a reset.
transport::Qos reset_qos(const Scenario& sc) {
  transport::Qos q = topics::kReset.writer_qos();
  q.user_data = "cobot-guard scenario '" + sc.name + "': operator";
  return q;
}

/// With DDS Security the monitor runs in a child process, forked before this process makes any
/// DDS entity: Cyclone 0.10.2 checks the endpoints of a second secured participant of a
/// domain in one process against the wrong permissions (seen: the monitor's reader of
/// /joint_states refused once the simulated cell's participant existed; docs/security.md),
/// so one process holds one identity.
class ForkedMonitor {
 public:
  ForkedMonitor(const Scenario& sc, const RunOptions& options, const std::filesystem::path& xml) {
    if (!options.start_service || options.keystore.empty())
      return;
    if (threads_running() != 1)
      throw std::invalid_argument(
          "run with DDS Security forks the monitor, which needs this process single-threaded");
    ServiceOptions so;
    so.domain = options.domain;
    so.dds_config = xml;
    so.sim_time = options.lockstep;
    so.enclave = transport::enclave_of(options.keystore, "monitor");
    std::fflush(nullptr);
    const pid_t parent = ::getpid();
    pid_ = ::fork();
    if (pid_ < 0)
      throw std::runtime_error("run: cannot fork the monitor");
    if (pid_ == 0) {
      // It ends with the run, even a killed one (review: an orphan kept publishing as the
      // monitor on the domain).
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (::getppid() != parent)
        ::_exit(1);
      static std::atomic<bool> quit{false};
      struct sigaction sa {};
      sa.sa_handler = [](int) { quit = true; };
      sigaction(SIGTERM, &sa, nullptr);
      int code = 0;
      try {
        Service service(sc.cell, so);
        service.run(quit);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "run: the monitor (forked): %s\n", e.what());
        code = 1;
      }
      std::fflush(nullptr);
      ::_exit(code);
    }
  }
  ~ForkedMonitor() { stop(); }
  ForkedMonitor(const ForkedMonitor&) = delete;
  ForkedMonitor& operator=(const ForkedMonitor&) = delete;
  [[nodiscard]] bool running() const { return pid_ > 0; }
  /// SIGTERM, then SIGKILL after 5 s; `hard`: SIGKILL at once (kill_monitor).
  void stop(bool hard = false) {
    if (pid_ <= 0)
      return;
    ::kill(pid_, hard ? SIGKILL : SIGTERM);
    int status = 0;
    for (int i = 0; i < 500 && ::waitpid(pid_, &status, WNOHANG) == 0; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (::waitpid(pid_, &status, WNOHANG) == 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, &status, 0);
    }
    pid_ = -1;
  }

 private:
  static int threads_running() {
    std::error_code ec;
    int n = 0;
    for (auto it = std::filesystem::directory_iterator("/proc/self/task", ec);
         !ec && it != std::filesystem::directory_iterator(); it.increment(ec))
      ++n;
    return n;
  }
  pid_t pid_ = -1;
};

class DdsLink final : public MonitorLink {
 public:
  DdsLink(const Scenario& sc, const RunOptions& options)
      : lockstep_(options.lockstep),
        xml_(!options.dds_config.empty() ? options.dds_config : sc.cell.dds_config),
        forked_(sc, options, xml_),
        p_(options.domain, xml_,
           options.keystore.empty() ? std::filesystem::path{}
                                    : transport::enclave_of(options.keystore, "simulated_cell")),
        joints_(p_, topics::kJointStates.name, topics::kJointStates.writer_qos()),
        scaling_(p_, topics::kSpeedScaling.name, topics::kSpeedScaling.reader_qos()),
        status_(p_, topics::kStatus.name, topics::kStatus.reader_qos()),
        enable_(p_, topics::kGuidingEnable.name, topics::kGuidingEnable.writer_qos()),
        reset_(p_, topics::kReset.name, reset_qos(sc)),
        wrench_(p_, topics::kWrench.name, topics::kWrench.writer_qos()),
        command_(p_, topics::kGuidingCommand.name, topics::kGuidingCommand.reader_qos()),
        clock_(p_, topics::kClock.name, topics::kClock.writer_qos()),
        answers_(p_) {
    for (const SensorConfig& s : sc.cell.sensors) {
      points_.push_back(std::make_unique<transport::Writer<PointCloudSample>>(
          p_, s.topic, topics::kHumanPoints.writer_qos()));
    }
    in_process_ = options.start_service && !forked_.running();
    if (in_process_) {
      ServiceOptions so;
      so.domain = options.domain;
      so.dds_config = xml_;
      so.sim_time = options.lockstep;
      CellConfig cell = sc.cell;
      cell.warnings.push_back(security_off_warning(options.domain));
      service_ = std::make_unique<Service>(std::move(cell), so);
      monitor_ = std::thread([this] { service_->run(stop_monitor_); });
    }
    // Wait until the monitor is matched both ways (discovery), at most 10 s.
    const bool guiding = sc.guiding.present;
    const bool resets = !sc.resets_s.empty();
    const std::int64_t match_deadline = steady_now_ns() + 10 * kNsPerS;
    const auto matched = [&] {
      const bool points = std::all_of(points_.begin(), points_.end(),
                                      [](const auto& w) { return w->matched_subscribers() > 0; });
      return joints_.matched_subscribers() > 0 && points && scaling_.publishers().matched > 0 &&
             status_.publishers().matched > 0 &&
             (!guiding ||
              (enable_.matched_subscribers() > 0 && wrench_.matched_subscribers() > 0)) &&
             (!resets || reset_.matched_subscribers() > 0);
    };
    while (steady_now_ns() < match_deadline && !matched())
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    // A monitor on simulated time reads /clock; one found without it is live. Discovery of its
    // clock reader takes no longer than that of the others, 2 s is a wide margin.
    const std::int64_t clock_deadline = steady_now_ns() + 2 * kNsPerS;
    while (lockstep_ && steady_now_ns() < clock_deadline && clock_.matched_subscribers() == 0)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    if (!options.start_service && scaling_.publishers().matched == 0) {
      stop();
      throw std::invalid_argument("no monitor publishes /safety/speed_scaling on domain " +
                                  std::to_string(options.domain) + " (start cobot-guard serve)");
    }
    if (lockstep_ && clock_.matched_subscribers() == 0) {
      stop();
      throw std::invalid_argument(
          "the monitor does not read /clock: start `cobot-guard serve --sim-time`, or replay "
          "with --realtime");
    }
    answers_.attach(status_.handle());
    expect_answers_ = lockstep_;
    if (lockstep_) {
      // A status from before the first input (the monitor's start-up heartbeat) is no answer.
      const std::int64_t settle = steady_now_ns() + 100'000'000;
      SafetyStatusSample st;
      while (steady_now_ns() < settle) {
        if (status_.take_latest(st) > 0) {
          answered_ = st.inputs_taken;
          have_count_ = true;
          keep(st);
        }
        (void)answers_.wait(10'000'000);
      }
    }
  }
  ~DdsLink() override { stop(); }

  void clock(std::int64_t t_ns) override {
    if (!lockstep_)
      return;
    (void)clock_.write(transport::ClockSample{t_ns});
    await_answer();
  }
  void joint_state(const JointStateSample& s) override {
    (void)joints_.write(s);
    await_answer();
  }
  void cloud(std::size_t sensor, const PointCloudSample& s) override {
    if (sensor >= points_.size())
      return;
    (void)points_[sensor]->write(s);
    await_answer();
  }
  void wrench(const WrenchSample& s) override {
    (void)wrench_.write(s);
    await_answer();
  }
  void enable(bool pressed) override {
    (void)enable_.write(transport::BoolSample{pressed});
    await_answer();
  }
  void reset() override {
    (void)reset_.write(transport::BoolSample{true});
    await_answer();
  }
  std::optional<double> take_scaling() override {
    transport::Float64Sample sample;
    if (scaling_.take_latest(sample) > 0)
      return sample.data;
    return std::nullopt;
  }
  std::optional<SafetyStatusSample> take_status() override {
    SafetyStatusSample st;
    if (status_.take_latest(st) > 0)
      keep(st);
    if (!fresh_status_)
      return std::nullopt;
    fresh_status_ = false;
    return last_status_;
  }
  std::optional<std::vector<double>> take_command() override {
    transport::Float64ArraySample c;
    if (command_.take_latest(c) > 0)
      return std::move(c.data);
    return std::nullopt;
  }
  /// Live, and after kill_monitor: DDS liveliness (MANUAL_BY_TOPIC, 4 heartbeats), as a robot
  /// controller subscribed with liveliness sees it. Lockstep, while the monitor runs: the lease
  /// runs on the wall clock, which a loaded machine stretches while simulated time stands still,
  /// so it would stop the simulated robot at random; the monitor counts as alive there (a
  /// monitor that stops answering ends the run with an error instead).
  bool alive() override {
    if (!lockstep_ || killed_)
      return scaling_.publishers().alive > 0;  // a killed monitor's end is seen through DDS
    return in_process_ || scaling_.publishers().matched > 0;
  }
  void kill() override {
    stop();
    forked_.stop(true);
    killed_ = true;
    expect_answers_ = false;
  }

 private:
  void keep(const SafetyStatusSample& st) {
    last_status_ = st;
    fresh_status_ = true;
  }
  /// Lockstep: after each input, wait until the monitor's status counts it (inputs_taken).
  void await_answer() {
    if (!expect_answers_)
      return;
    const std::int64_t deadline = steady_now_ns() + 5 * kNsPerS;
    SafetyStatusSample st;
    for (;;) {
      if (status_.take_latest(st) > 0) {
        keep(st);
        if (!have_count_ || st.inputs_taken > answered_) {
          answered_ = st.inputs_taken;
          have_count_ = true;
          return;
        }
        continue;
      }
      const std::int64_t left = deadline - steady_now_ns();
      if (left <= 0) {
        hung_ = true;  // a monitor that does not answer may never return: not joined
        throw std::invalid_argument(
            "lockstep: the monitor did not answer an input within 5 s (it must run with "
            "simulated time, `cobot-guard serve --sim-time`; or use --realtime)");
      }
      (void)answers_.wait(std::min<std::int64_t>(left, 100'000'000));
    }
  }
  /// Ends the in-process monitor, if any: its participant goes, and its writers' liveliness.
  void stop() {
    if (service_) {
      stop_monitor_ = true;
      if (hung_) {
        // It did not answer for 5 s: it may be stuck in a cycle and never see the flag, so it
        // is left running (and its Service leaked) rather than waited for; the run ends with
        // the error.
        monitor_.detach();
        (void)service_.release();
        return;
      }
      if (monitor_.joinable())
        monitor_.join();
      service_.reset();
    }
  }

  bool lockstep_;
  std::filesystem::path xml_;
  ForkedMonitor forked_;  ///< before p_: forked before this process makes a DDS entity
  std::unique_ptr<Service> service_;
  std::atomic<bool> stop_monitor_{false};
  std::thread monitor_;
  transport::Participant p_;
  transport::Writer<JointStateSample> joints_;
  std::vector<std::unique_ptr<transport::Writer<PointCloudSample>>> points_;  ///< per sensor
  transport::Reader<transport::Float64Sample> scaling_;
  transport::Reader<SafetyStatusSample> status_;
  transport::Writer<transport::BoolSample> enable_;
  transport::Writer<transport::BoolSample> reset_;
  transport::Writer<WrenchSample> wrench_;
  transport::Reader<transport::Float64ArraySample> command_;
  transport::Writer<transport::ClockSample> clock_;
  transport::Waitset answers_;
  bool in_process_ = false;  ///< the Service runs here (run), not in another process (replay)
  bool killed_ = false;
  bool hung_ = false;  ///< an answer did not come within 5 s
  bool expect_answers_ = false;
  std::uint64_t answered_ = 0;  ///< inputs_taken of the last answer
  bool have_count_ = false;
  SafetyStatusSample last_status_;
  bool fresh_status_ = false;
};

}  // namespace

std::unique_ptr<MonitorLink> make_dds_link(const Scenario& sc, const RunOptions& options) {
  return std::make_unique<DdsLink>(sc, options);
}

}  // namespace cobot_guard
