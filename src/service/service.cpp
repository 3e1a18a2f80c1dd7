#include "service/service.hpp"

#include <algorithm>
#include <array>
#include <memory>
#include <optional>
#include <vector>

#include <systemd/sd-daemon.h>
#include <unistd.h>

#include "core/clock.hpp"
#include "monitor/monitor.hpp"
#include "service/audit_log.hpp"
#include "transport/topics.hpp"
#include "transport/transport.hpp"

namespace cobot_guard {

namespace {
/// /safety/reset's reader keeps 32 samples: with the newest only, a true followed by a false
/// before the take was lost (the newest replaced it in the reader).
transport::Qos reset_reader_qos() {
  transport::Qos q = topics::kReset.reader_qos();
  q.history_depth = 32;
  return q;
}
constexpr const char* kOtherConfigStart =
    "the audit log's last stop was written with another configuration (the cell file changed, "
    "or another cell's log): send a reset (cobot-guard reset) once inputs are valid";
constexpr const char* kAuditFailed = "audit log: a write or sync failed";
constexpr const char* kUncleanStart =
    "the monitor before this one did not stop cleanly (killed, crashed, a watchdog's abort, or "
    "stopped holding a latched fault: its audit log ends so): send a reset (cobot-guard reset) "
    "once inputs are valid";
constexpr const char* kNoRecordStart =
    "start interlock: the audit log holds no record of how the monitor before this one ended "
    "(a new or emptied log): send a reset (cobot-guard reset) once inputs are valid";
}  // namespace

/// Plumbing only: DDS readers and writers, the waitset, the clock. Every decision is the
/// monitor law's (src/monitor).
struct Service::Impl {
  Impl(CellConfig c, const ServiceOptions& o)
      : model(std::move(c)),
        data(model),
        options(o),
        participant(o.domain, o.dds_config, o.enclave),
        joint_reader(participant, topics::kJointStates.name, topics::kJointStates.reader_qos()),
        reset_reader(participant, topics::kReset.name, reset_reader_qos()),
        wrench_reader(participant, topics::kWrench.name, topics::kWrench.reader_qos()),
        enable_reader(participant, topics::kGuidingEnable.name,
                      topics::kGuidingEnable.reader_qos()),
        command_writer(participant, topics::kGuidingCommand.name,
                       topics::kGuidingCommand.writer_qos()),
        scaling_writer(participant, topics::kSpeedScaling.name,
                       topics::kSpeedScaling.writer_qos(o.heartbeat_ns)),
        status_writer(participant, topics::kStatus.name,
                      topics::kStatus.writer_qos(o.heartbeat_ns)),
        waitset(participant) {
    waitset.attach(joint_reader.handle());
    // One reader per sensor, on its own topic (the QoS of /human/points).
    for (const SensorConfig& s : model.cell.sensors) {
      if (cloud_readers.size() == kMaxSensors)
        break;
      cloud_readers.push_back(std::make_unique<transport::Reader<PointCloudSample>>(
          participant, s.topic, topics::kHumanPoints.reader_qos()));
      waitset.attach(cloud_readers.back()->handle());
    }
    waitset.attach(reset_reader.handle());
    waitset.attach(enable_reader.handle());
    if (o.sim_time) {
      clock_reader.emplace(participant, topics::kClock.name, topics::kClock.reader_qos());
      // Every input is answered in simulated time, so every input wakes the loop. Live, the
      // wrench (often 1 kHz) is read when a joint state comes, without waking it.
      waitset.attach(clock_reader->handle());
      waitset.attach(wrench_reader.handle());
    }
    command.data.assign(model.cell.robot.dof(), 0.0);
    wrench.frame_id.reserve(64);
    if (o.enclave.empty()) {
      data.status.security = "off";
    } else {
      data.status.security = "dds_security role ";
      data.status.security += o.enclave.filename().string();
    }
    cloud.data.reserve(model.cell.perception.max_points * 32);
  }

  void take_inputs(std::int64_t now, ServiceCounters& counters);
  /// The record's line for what the evaluation at `now` changed (a reset taken, a new mode),
  /// written before the status that shows it is published. False when the log failed.
  bool record_changes(std::int64_t now);
  void record_start();
  void record_stop(const ServiceCounters& counters);
  [[nodiscard]] AuditLine line(std::string_view event, std::int64_t now) const noexcept {
    return AuditLine(event, steady_now_ns(), wall_now_ns(), options.sim_time ? now : -1);
  }
  void publish(std::int64_t wall_start_ns, ServiceCounters& counters);
  void cycle(ServiceCounters& counters);

  const MonitorModel model;
  MonitorData data;
  ServiceOptions options;
  transport::Participant participant;
  transport::Reader<JointStateSample> joint_reader;
  std::vector<std::unique_ptr<transport::Reader<PointCloudSample>>> cloud_readers;
  transport::Reader<transport::BoolSample> reset_reader;
  transport::Reader<WrenchSample> wrench_reader;
  transport::Reader<transport::BoolSample> enable_reader;
  transport::Writer<transport::Float64ArraySample> command_writer;
  std::optional<transport::Reader<transport::ClockSample>> clock_reader;  ///< sim_time only
  transport::Writer<transport::Float64Sample> scaling_writer;
  transport::Writer<SafetyStatusSample> status_writer;
  transport::Waitset waitset;

  JointStateSample joint_state;
  PointCloudSample cloud;
  WrenchSample wrench;
  transport::Float64ArraySample command;
  std::int64_t sim_now_ns = 0;      ///< latest /clock (sim_time)
  std::unique_ptr<AuditLog> audit;  ///< null: no record kept
  bool published_once = false;
  std::string cell_sha256;         ///< of the cell file, for the record's start and stop lines
  std::uint64_t published_ok = 0;  ///< publications whose every write DDS took
  transport::SampleSource taken_source, reset_source;  ///< the last sample's; the last reset's
  int resets_pending = 0;             ///< resets taken, not yet evaluated (their line waits for it)
  std::uint64_t recorded_onsets = 0;  ///< data.fault_onsets the record last wrote
  std::optional<Mode> recorded_mode;  ///< the mode the record last wrote
  std::int64_t last_publish_ns = std::numeric_limits<std::int64_t>::min() / 2;
};

void Service::Impl::take_inputs(std::int64_t now, ServiceCounters& counters) {
  // Header stamps are on the publishers' clocks: CLOCK_REALTIME live (as ROS 2 stamps), /clock
  // in simulated time.
  const auto stamp_clock = [&] { return options.sim_time ? now : wall_now_ns(); };
  const int joints = joint_reader.take_latest(joint_state);
  if (joints > 0) {
    monitor_take_joint_state(model, data, joint_state, now, stamp_clock());
    counters.joint_states.fetch_add(1, std::memory_order_relaxed);
  }
  int clouds = 0;
  for (std::size_t s = 0; s < cloud_readers.size(); ++s) {
    const int taken = cloud_readers[s]->take_latest(cloud);
    if (taken > 0) {
      monitor_take_cloud(model, data, s, cloud, now, stamp_clock());
      counters.clouds.fetch_add(1, std::memory_order_relaxed);
      clouds += taken;
    }
  }
  transport::BoolSample reset;
  // Any true asks for a reset, whatever follows it in the same take.
  const int resets = reset_reader.take_preferring(
      reset, [](const transport::BoolSample& b) { return b.data; },
      audit ? &taken_source : nullptr);
  // A reset taken before this monitor published anything was sent without its state seen
  // (typed while it was down, say): ignored.
  if (resets > 0 && published_once) {
    monitor_take_reset(data, reset.data);
    if (reset.data && audit) {  // the record names who asked (a later false sample did not)
      reset_source = taken_source;
      ++resets_pending;
    }
  }
  const int wrenches = wrench_reader.take_latest(wrench);
  if (wrenches > 0)
    monitor_take_wrench(model, data, wrench, now);
  transport::BoolSample enable;
  const int enables = enable_reader.take_latest(enable);
  if (enables > 0)
    monitor_take_enable(data, enable.data, now);
  counters.inputs.fetch_add(
      static_cast<std::uint64_t>(joints + clouds + resets + wrenches + enables),
      std::memory_order_relaxed);
  monitor_refresh(model, data, now);
}

void Service::Impl::cycle(ServiceCounters& counters) {
  const std::int64_t wall_start_ns = steady_now_ns();
  const std::uint64_t inputs_before = counters.inputs.load(std::memory_order_relaxed);
  if (options.sim_time) {
    transport::ClockSample c;
    const int ticks = clock_reader->take_latest(c);
    if (ticks > 0) {
      sim_now_ns = std::max(sim_now_ns, c.clock_ns);  // simulated time never runs back
      counters.inputs.fetch_add(static_cast<std::uint64_t>(ticks), std::memory_order_relaxed);
    }
  }
  const std::int64_t start_ns = options.sim_time ? sim_now_ns : wall_start_ns;
  take_inputs(start_ns, counters);
  if (monitor_due(data, start_ns, options.heartbeat_ns)) {
    const MonitorClock clock{start_ns, options.sim_time ? nullptr : &steady_now_ns};
    const bool record_failed = audit && audit->error() != nullptr;
    if (record_failed)
      monitor_take_record_failure(data, audit->error());
    (void)monitor_evaluate(model, data, clock);
    if (audit && !record_failed && (audit->error() != nullptr || !record_changes(start_ns))) {
      // The log failed during this evaluation, or its record could not be written: that
      // evaluation is not published; the law decides again with the failure as an input (a
      // stop). The log's text may still be being written: a fixed one until it is.
      monitor_take_record_failure(data, audit->error() != nullptr ? audit->error() : kAuditFailed);
      (void)monitor_evaluate(model, data, clock);
    }
  } else if (!options.sim_time ||
             counters.inputs.load(std::memory_order_relaxed) == inputs_before) {
    return;
  }
  // Live: published after each evaluation. Simulated time: also after every other input, the
  // last evaluation again with the new input count (the player's answer).
  publish(wall_start_ns, counters);
  last_publish_ns = start_ns;
}

void Service::Impl::publish(std::int64_t wall_start_ns, ServiceCounters& counters) {
  SafetyStatusSample& status = data.status;
  const transport::Float64Sample scale{status.speed_scaling};
  status.stamp_ns = options.sim_time ? sim_now_ns : wall_now_ns();
  status.cycle_latency_s = static_cast<double>(steady_now_ns() - wall_start_ns) * 1e-9;
  status.inputs_taken = counters.inputs.load(std::memory_order_relaxed);
  const bool ok_scale = scaling_writer.write(scale);
  const bool ok_status = status_writer.write(status);
  bool ok_command = true;
  const std::span<const double> cmd = monitor_command(model, data);
  if (!cmd.empty()) {
    std::copy(cmd.begin(), cmd.end(), command.data.begin());
    ok_command = command_writer.write(command);
  }
  published_once = true;
  if (!ok_scale || !ok_status || !ok_command)
    counters.publish_failures.fetch_add(1, std::memory_order_relaxed);
  else
    ++published_ok;
  counters.cycles.fetch_add(1, std::memory_order_relaxed);
}

bool Service::Impl::record_changes(std::int64_t now) {
  const SafetyStatusSample& st = data.status;
  if (resets_pending > 0) {
    AuditLine l = line("reset", now);
    l.integer("resets", resets_pending)  // taken since the last evaluation: the last one named
        .text("writer_guid", reset_source.writer_guid)
        .text("writer_user_data", reset_source.user_data)
        .text("mode_before", recorded_mode ? mode_name(*recorded_mode) : "none")
        .text("mode_after", mode_name(st.mode))
        .text("reason", st.fault_reason);
    if (!audit->append(l.finish()))
      return false;
    resets_pending = 0;
  }
  // A fault's start is recorded even when the mode stays (another fault latched already).
  const bool onset = data.fault_onsets != recorded_onsets;
  if (recorded_mode == st.mode && !onset)
    return true;
  AuditLine l = line(st.mode == Mode::kFaultStop || onset ? "fault" : "mode", now);
  l.text("from", recorded_mode ? mode_name(*recorded_mode) : "none")
      .text("to", mode_name(st.mode))
      .text("reason", st.fault_reason)
      .number("speed_scaling", st.speed_scaling)
      .number("min_distance_m", st.min_distance_m)
      .number("protective_distance_m", st.protective_distance_m)
      .text("limiting_rule", st.limiting_rule)
      .text("limiting_link", st.limiting_link);
  if (!audit->append(l.finish()))
    return false;
  recorded_mode = st.mode;
  recorded_onsets = data.fault_onsets;
  return true;
}

void Service::Impl::record_start() {
  const CellConfig& cell = model.cell;
  std::string warnings;
  for (const std::string& w : cell.warnings)
    warnings += (warnings.empty() ? "" : "; ") + w;
  AuditLine l = line("start", sim_now_ns);
  l.text("program", options.program)
      .integer("pid", ::getpid())
      .text("cell", cell.name)
      .text("cell_file", std::filesystem::absolute(cell.file).string())
      .text("cell_sha256", cell_sha256)
      .text("robot_file", std::filesystem::absolute(cell.robot_file).string())
      .text("robot_sha256", file_sha256(cell.robot_file))
      .text("dds_config", options.dds_config.string())
      .text("dds_config_sha256",
            options.dds_config.empty() ? std::string() : file_sha256(options.dds_config))
      .integer("dds_domain", options.domain)
      .text("security", data.status.security)
      .text("keystore", options.enclave.empty()
                            ? std::string()
                            : std::filesystem::absolute(options.enclave).string())
      .boolean("sim_time", options.sim_time)
      .text("previous_end", audit->previous_end() == AuditLog::PreviousEnd::kNone      ? "none"
                            : audit->previous_end() == AuditLog::PreviousEnd::kStopped ? "stopped"
                                                                                       : "unclean")
      .text("previous_last_event", audit->previous_last_event())
      .text("warnings", warnings);
  if (!audit->append(l.finish()) || !audit->flush())
    throw AuditError(audit->error() != nullptr ? audit->error()
                                               : "audit log: the start line was not synced");
}

void Service::Impl::record_stop(const ServiceCounters& counters) {
  AuditLine l = line("stop", sim_now_ns);
  l.integer("cycles", static_cast<std::int64_t>(counters.cycles.load()))
      .integer("joint_states", static_cast<std::int64_t>(counters.joint_states.load()))
      .integer("clouds", static_cast<std::int64_t>(counters.clouds.load()))
      .integer("publish_failures", static_cast<std::int64_t>(counters.publish_failures.load()))
      .text("last_mode", recorded_mode ? mode_name(*recorded_mode) : "none")
      .boolean("latched", data.modes.latched())  // the next start is held if true
      .text("cell_sha256", cell_sha256);         // and if the next runs another configuration
  (void)audit->append(l.finish());
  (void)audit->flush();
}

Service::Service(CellConfig cell, const ServiceOptions& options)
    : impl_(std::make_unique<Impl>(std::move(cell), options)) {
  if (!options.audit.path.empty()) {
    impl_->audit = std::make_unique<AuditLog>(options.audit);
    impl_->cell_sha256 = file_sha256(impl_->model.cell.file);
    const bool same_config =
        !impl_->cell_sha256.empty() && impl_->audit->previous_cell_sha256() == impl_->cell_sha256;
    // Held until a reset unless the record shows the monitor before this one stopped cleanly,
    // holding no latched fault: it may have been killed while it held the robot (a fault,
    // somebody close), and without a record nothing says otherwise (a start interlock).
    if (impl_->audit->previous_end() == AuditLog::PreviousEnd::kUnclean)
      monitor_latch_at_start(impl_->data, kUncleanStart);
    else if (impl_->audit->previous_end() == AuditLog::PreviousEnd::kNone)
      monitor_latch_at_start(impl_->data, kNoRecordStart);
    else if (!same_config)
      monitor_latch_at_start(impl_->data, kOtherConfigStart);
    impl_->record_start();
  }
}

Service::~Service() = default;

void Service::run(const std::atomic<bool>& stop) {
  // systemd (Type=notify): ready once every DDS entity exists; with WatchdogSec, the watchdog
  // is fed from this loop, after a cycle that published, at half its period: a cycle that
  // hangs stops the feed and systemd restarts the service (the robot meanwhile sees the
  // outputs' liveliness end, and stops). Without systemd (no NOTIFY_SOCKET) each call does
  // nothing. sd_notify sends a datagram from this thread (open: it could block were systemd's
  // socket full).
  std::uint64_t watchdog_us = 0;
  const bool watchdog = sd_watchdog_enabled(0, &watchdog_us) > 0 && watchdog_us > 0;
  const std::int64_t feed_every_ns = static_cast<std::int64_t>(watchdog_us) * 1000 / 2;
  std::int64_t fed_ns = steady_now_ns();
  std::uint64_t fed_publications = 0;
  std::optional<Mode> told_mode;
  // systemd's STATUS= line per mode, made once (nothing is formatted in the cycle).
  std::array<std::string, 5> status_lines;
  for (std::size_t m = 0; m < status_lines.size(); ++m)
    status_lines[m] = std::string("STATUS=mode ") + mode_name(static_cast<Mode>(m));
  (void)sd_notify(0, "READY=1\nSTATUS=monitoring");
  while (!stop.load(std::memory_order_relaxed)) {
    // Simulated time: the heartbeat is counted in it, the waitset only wakes the loop.
    const std::int64_t since =
        impl_->options.sim_time ? 0 : steady_now_ns() - impl_->last_publish_ns;
    const std::int64_t wait_ns = std::clamp<std::int64_t>(impl_->options.heartbeat_ns - since, 0,
                                                          impl_->options.heartbeat_ns);
    (void)impl_->waitset.wait(wait_ns);
    impl_->cycle(counters_);
    const Mode mode = impl_->data.status.mode;
    if (told_mode != mode) {
      (void)sd_notify(0, status_lines[static_cast<std::size_t>(mode)].c_str());
      told_mode = mode;
    }
    // Fed only when the monitor published since the last feed: a loop that turns without
    // publishing (writes refused, simulated time stalled) is as dead to the robot.
    if (watchdog && steady_now_ns() - fed_ns >= feed_every_ns &&
        impl_->published_ok != fed_publications) {
      (void)sd_notify(0, "WATCHDOG=1");
      fed_ns = steady_now_ns();
      fed_publications = impl_->published_ok;
    }
  }
  (void)sd_notify(0, "STOPPING=1");
  if (impl_->audit) {
    // One evaluation more: a fault since the last (a heartbeat at most) latches before the
    // stop line says whether the monitor held one.
    Impl& m = *impl_;
    const std::int64_t now = m.options.sim_time ? m.sim_now_ns : steady_now_ns();
    m.take_inputs(now, counters_);
    (void)monitor_evaluate(m.model, m.data,
                           MonitorClock{now, m.options.sim_time ? nullptr : &steady_now_ns});
    if (m.audit->error() == nullptr)
      (void)m.record_changes(now);
  }
  if (impl_->audit)
    impl_->record_stop(counters_);
}

}  // namespace cobot_guard
