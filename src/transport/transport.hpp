#pragma once
/// Thin RAII layer over the Cyclone DDS C API. It owns participants, topics, readers and
/// writers and converts between the ROS 2 wire types (idl/) and the project's own types
/// (core/types.hpp). Nothing outside this folder includes a Cyclone header.
///
/// Topic names are ROS names ("/joint_states"); on the wire they become "rt/joint_states" and
/// the types "sensor_msgs::msg::dds_::JointState_", so ROS 2 nodes match without a bridge.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "core/types.hpp"

namespace cobot_guard::transport {

/// A DDS call failed; the message names the call and the Cyclone return code.
class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// std_msgs/Float64
struct Float64Sample {
  double data = 0.0;
};
/// std_msgs/Bool
struct BoolSample {
  bool data = false;
};
/// std_msgs/Float64MultiArray with a one-dimensional layout (label "joints").
struct Float64ArraySample {
  std::vector<double> data;
};
/// rosgraph_msgs/Clock
struct ClockSample {
  std::int64_t clock_ns = 0;
};

/// QoS of one endpoint (docs/topics.md gives each topic's profile and the reasons).
struct Qos {
  enum class Reliability { kBestEffort, kReliable };
  enum class Liveliness { kAutomatic, kManualByTopic };
  Reliability reliability = Reliability::kReliable;
  int history_depth = 1;         ///< KEEP_LAST depth
  std::int64_t deadline_ns = 0;  ///< 0: infinite (never 0 on the wire: it crashes 0.10)
  Liveliness liveliness = Liveliness::kAutomatic;
  std::int64_t liveliness_lease_ns = 0;  ///< 0: infinite
  /// USER_DATA of a writer (who it is, for the reader's record); empty: none.
  std::string user_data;
};

/// Who wrote a sample: the writer's GUID and its USER_DATA (as matched; empty when the
/// writer is gone or sent none). Read only for rare samples (resets): it allocates.
struct SampleSource {
  std::string writer_guid;  ///< 32 hex digits (participant prefix, entity id)
  std::string user_data;    ///< printable ASCII only; others as '?'
};

/// The project's profiles.
namespace qos {
/// Inputs from sensors and drivers: best effort (matches reliable and best-effort writers),
/// newest sample only; no deadline requested so any ROS 2 publisher matches.
Qos sensor_input();
/// Commands and enables the monitor reads: reliable, newest only.
Qos command_input();
/// Safety outputs: reliable, newest only, offered deadline and MANUAL_BY_TOPIC liveliness so
/// a subscriber can detect a dead or hung monitor within the lease.
Qos safety_output(std::int64_t deadline_ns, std::int64_t lease_ns);
/// A subscriber of the safety outputs that wants deadline and liveliness detection.
Qos safety_watch(std::int64_t deadline_ns, std::int64_t lease_ns);
}  // namespace qos

/// "rt/joint_states" from "/joint_states"; throws std::invalid_argument on a bad name.
[[nodiscard]] std::string wire_topic_name(std::string_view ros_name);

/// A domain participant. The Cyclone XML (socket buffers, interfaces, discovery) is loaded by
/// the program itself from `config_xml`; an empty path means the bundled config/cyclonedds.xml
/// when it can be found, else Cyclone's own defaults.
///
/// With an `enclave` (KEYSTORE/enclaves/cobot_guard/ROLE, transport/security.hpp) the
/// participant runs DDS Security with that role's identity and permissions: the files are
/// checked first (SecurityError names the file and the problem), then Cyclone's plugins
/// authenticate it and every remote participant, and refuse every topic its permissions do not
/// grant (a Writer or Reader of such a topic throws DdsError). Cyclone refuses a participant
/// without security beside a secured one of the same domain in one process.
class Participant {
 public:
  /// kPluginsOnly leaves the files' check to Cyclone's plugins (for tests of the plugins).
  enum class EnclaveCheck { kFilesFirst, kPluginsOnly };
  Participant(int domain, const std::filesystem::path& config_xml,
              const std::filesystem::path& enclave = {},
              EnclaveCheck check = EnclaveCheck::kFilesFirst);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  [[nodiscard]] std::int32_t handle() const noexcept { return participant_; }
  [[nodiscard]] int domain() const noexcept { return domain_; }
  /// The enclave it runs with; empty: no DDS Security.
  [[nodiscard]] const std::filesystem::path& enclave() const noexcept { return enclave_; }

 private:
  int domain_;
  std::filesystem::path enclave_;
  std::int32_t participant_;
};

/// Status of the writers a reader is matched with.
struct PublisherStatus {
  int matched = 0;                          ///< writers currently matched
  int alive = 0;                            ///< of those, alive per the liveliness QoS
  std::uint32_t deadline_missed_total = 0;  ///< requested-deadline misses so far
};

/// Typed writer. Supported T: JointStateSample, PointCloudSample, WrenchSample,
/// SafetyStatusSample, Float64Sample, BoolSample, Float64ArraySample, ClockSample.
template <class T>
class Writer {
 public:
  Writer(const Participant& participant, std::string_view ros_topic, const Qos& qos);
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// Publishes one sample; false (never a throw) when DDS refuses it.
  [[nodiscard]] bool write(const T& sample) noexcept;
  /// Number of matched readers.
  [[nodiscard]] int matched_subscribers() const noexcept;
  /// Blocks until every reliable reader acknowledged what was written (or the timeout).
  [[nodiscard]] bool wait_for_acks(std::int64_t timeout_ns) noexcept;
  /// DDS topic and type names as on the wire ("rt/...", "pkg::msg::dds_::Type_").
  [[nodiscard]] std::string wire_topic() const;
  [[nodiscard]] std::string wire_type() const;
  [[nodiscard]] std::int32_t handle() const noexcept { return writer_; }

 private:
  struct Scratch;
  std::int32_t topic_;
  std::int32_t writer_;
  std::unique_ptr<Scratch> scratch_;
};

/// Typed reader; see Writer for the supported types.
template <class T>
class Reader {
 public:
  Reader(const Participant& participant, std::string_view ros_topic, const Qos& qos);
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  /// Takes every sample waiting and keeps the newest valid one in `out`; returns how many
  /// valid samples were taken (0: `out` untouched).
  [[nodiscard]] int take_latest(T& out) noexcept;
  /// The same, and who wrote the newest valid sample (allocates: for rare samples only).
  [[nodiscard]] int take_latest(T& out, SampleSource& source) noexcept;
  /// Takes every sample waiting; `out` is the newest valid one `prefer` holds for, else the
  /// newest valid one (for /safety/reset: a true followed by a false in one take still asks);
  /// `source`, when given, who wrote it (allocates: for rare samples only). Converts every
  /// sample: not for large types.
  [[nodiscard]] int take_preferring(T& out, bool (*prefer)(const T&),
                                    SampleSource* source) noexcept;
  [[nodiscard]] PublisherStatus publishers() const noexcept;
  [[nodiscard]] std::string wire_topic() const;
  [[nodiscard]] std::string wire_type() const;
  [[nodiscard]] std::int32_t handle() const noexcept { return reader_; }

 private:
  int take_newest(T& out, std::uint64_t& writer) noexcept;
  /// dds_take in batches until the reader is empty; `on_batch(samples, infos, n, valid)`
  /// returns the valid count so far. The loans are returned here.
  template <class OnBatch>
  int take_batches(OnBatch&& on_batch) noexcept;
  std::int32_t topic_;
  std::int32_t reader_;
};

/// Blocks until any attached reader has data or the timeout passes. Wakes the cycle only;
/// every timeout decision is made on CLOCK_MONOTONIC by the caller (Cyclone's own timers run
/// on the wall clock).
class Waitset {
 public:
  explicit Waitset(const Participant& participant);
  ~Waitset();
  Waitset(const Waitset&) = delete;
  Waitset& operator=(const Waitset&) = delete;

  void attach(std::int32_t reader_handle);
  /// Number of triggered conditions, 0 on timeout.
  int wait(std::int64_t timeout_ns) noexcept;

 private:
  std::int32_t waitset_;
  std::vector<std::int32_t> conditions_;
};

}  // namespace cobot_guard::transport
