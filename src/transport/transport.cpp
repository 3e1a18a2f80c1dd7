#include "transport/transport.hpp"

#include <dds/dds.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>

#include "transport/security.hpp"
#include "transport/wire.hpp"

namespace cobot_guard::transport {

namespace {

[[noreturn]] void throw_dds(const char* what, dds_return_t rc) {
  throw DdsError(std::string(what) + " failed: " + dds_strretcode(rc));
}

dds_entity_t check(dds_entity_t e, const char* what) {
  if (e < 0)
    throw_dds(what, e);
  return e;
}

/// Domains created with an explicit config, shared by every participant of the process.
struct DomainRegistry {
  std::mutex mutex;
  std::map<int, std::pair<dds_entity_t, int>> domains;  // id -> (handle, participants)
};

DomainRegistry& registry() {
  static DomainRegistry r;
  return r;
}

std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in)
    throw DdsError("cannot read DDS config " + file.string());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

dds_qos_t* make_qos(const Qos& q) {
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos,
                       q.reliability == Qos::Reliability::kReliable ? DDS_RELIABILITY_RELIABLE
                                                                    : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_MSECS(100));
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, q.history_depth);
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  if (q.deadline_ns > 0)
    dds_qset_deadline(qos, q.deadline_ns);
  dds_qset_liveliness(qos,
                      q.liveliness == Qos::Liveliness::kManualByTopic
                          ? DDS_LIVELINESS_MANUAL_BY_TOPIC
                          : DDS_LIVELINESS_AUTOMATIC,
                      q.liveliness_lease_ns > 0 ? q.liveliness_lease_ns : DDS_INFINITY);
  if (!q.user_data.empty())
    dds_qset_userdata(qos, q.user_data.data(), q.user_data.size());
  return qos;
}

/// The matched writer `writer` of `reader`: its GUID and USER_DATA.
SampleSource source_of(dds_entity_t reader, dds_instance_handle_t writer) {
  SampleSource s;
  dds_builtintopic_endpoint_t* ep = dds_get_matched_publication_data(reader, writer);
  if (ep == nullptr)
    return s;
  static constexpr char kHex[] = "0123456789abcdef";
  for (const unsigned char b : ep->key.v) {
    s.writer_guid += kHex[b >> 4];
    s.writer_guid += kHex[b & 15];
  }
  void* value = nullptr;
  std::size_t size = 0;
  if (ep->qos != nullptr && dds_qget_userdata(ep->qos, &value, &size) && value != nullptr) {
    for (std::size_t i = 0; i < size && i < 256; ++i) {
      const char c = static_cast<const char*>(value)[i];
      s.user_data += (c >= 0x20 && c < 0x7f) ? c : '?';
    }
    dds_free(value);
  }
  dds_builtintopic_free_endpoint(ep);
  return s;
}

/// An endpoint or topic refused; with DDS Security, the role's permissions are named.
[[noreturn]] void throw_endpoint(const char* what, dds_return_t rc, const Participant& p,
                                 std::string_view ros_topic) {
  std::string m = std::string(what) + " of " + std::string(ros_topic) + " failed: ";
  m += dds_strretcode(rc);
  if (!p.enclave().empty() && rc == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY) {
    m += " (DDS Security: the permissions of role '";
    m += p.enclave().filename().string();
    m += "' do not grant this topic)";
  }
  throw DdsError(m);
}

template <class T>
dds_entity_t make_topic(const Participant& p, std::string_view ros_topic) {
  const std::string name = wire_topic_name(ros_topic);
  const dds_entity_t t =
      dds_create_topic(p.handle(), Wire<T>::descriptor(), name.c_str(), nullptr, nullptr);
  if (t < 0)
    throw_endpoint("dds_create_topic", t, p, ros_topic);
  return t;
}

std::string topic_name_of(dds_entity_t topic) {
  char buf[256];
  const dds_return_t rc = dds_get_name(topic, buf, sizeof buf);
  if (rc < 0)
    throw_dds("dds_get_name", rc);
  return buf;
}

std::string type_name_of(dds_entity_t topic) {
  char buf[256];
  const dds_return_t rc = dds_get_type_name(topic, buf, sizeof buf);
  if (rc < 0)
    throw_dds("dds_get_type_name", rc);
  return buf;
}

}  // namespace

std::string wire_topic_name(std::string_view ros_name) {
  if (ros_name.size() < 2 || ros_name.front() != '/' || ros_name.back() == '/') {
    throw std::invalid_argument("topic name must be absolute, like /joint_states: '" +
                                std::string(ros_name) + "'");
  }
  return "rt" + std::string(ros_name);
}

namespace qos {
Qos sensor_input() {
  Qos q;
  q.reliability = Qos::Reliability::kBestEffort;
  return q;
}
Qos command_input() {
  return Qos{};
}
Qos safety_output(std::int64_t deadline_ns, std::int64_t lease_ns) {
  Qos q;
  q.deadline_ns = deadline_ns;
  q.liveliness = Qos::Liveliness::kManualByTopic;
  q.liveliness_lease_ns = lease_ns;
  return q;
}
Qos safety_watch(std::int64_t deadline_ns, std::int64_t lease_ns) {
  Qos q;
  q.deadline_ns = deadline_ns;
  q.liveliness_lease_ns = lease_ns;  // AUTOMATIC requested: matches the MANUAL_BY_TOPIC offer
  return q;
}
}  // namespace qos

namespace {

/// The participant QoS of DDS Security (Cyclone's dds.sec.* properties) for `enclave`.
dds_qos_t* security_qos(const std::filesystem::path& enclave, int domain, bool check_files) {
  const std::filesystem::path plugins = security_plugin_dir();
  if (plugins.empty())
    throw SecurityError(
        "DDS Security: this build found no Cyclone DDS security plugins "
        "(libdds_security_auth.so, in Debian's libddsc0debian) when it was configured");
  // The files as checked: the folder with its links resolved, given to the plugins as such.
  const std::filesystem::path real = check_files ? real_enclave(enclave) : enclave;
  if (check_files)
    check_enclave(real, enclave.filename().string(), domain, std::chrono::system_clock::now());
  const EnclaveFiles f = enclave_files(real);
  dds_qos_t* q = dds_create_qos();
  const auto set = [q](const char* name, const std::string& value) {
    dds_qset_prop(q, name, value.c_str());
  };
  const auto uri = [](const std::filesystem::path& file) {
    return "file:" + std::filesystem::absolute(file).string();
  };
  for (const char* plugin : {"auth", "crypto", "access"}) {
    const std::string kind = plugin;
    const std::string lib = kind == "access" ? "ac" : kind;
    const std::string init = kind == "auth"     ? "authentication"
                             : kind == "crypto" ? "crypto"
                                                : "access_control";
    const std::string prefix = "dds.sec." + kind + ".library.";
    set((prefix + "path").c_str(), (plugins / ("libdds_security_" + lib + ".so")).string());
    set((prefix + "init").c_str(), "init_" + init);
    set((prefix + "finalize").c_str(), "finalize_" + init);
  }
  set("dds.sec.auth.identity_ca", uri(f.identity_ca));
  set("dds.sec.auth.identity_certificate", uri(f.certificate));
  set("dds.sec.auth.private_key", uri(f.private_key));
  set("dds.sec.access.permissions_ca", uri(f.permissions_ca));
  set("dds.sec.access.governance", uri(f.governance));
  set("dds.sec.access.permissions", uri(f.permissions));
  return q;
}

}  // namespace

Participant::Participant(int domain, const std::filesystem::path& config_xml,
                         const std::filesystem::path& enclave, EnclaveCheck check)
    : domain_(domain), enclave_(enclave) {
  if (domain < 0 || domain > 232)
    throw DdsError("DDS domain must be in [0, 232]");
  std::string xml;
  if (!config_xml.empty())
    xml = read_text(config_xml);
  dds_qos_t* qos =
      enclave.empty() ? nullptr : security_qos(enclave, domain, check == EnclaveCheck::kFilesFirst);
  struct QosGuard {
    dds_qos_t* q;
    ~QosGuard() {
      if (q != nullptr)
        dds_delete_qos(q);
    }
  } guard{qos};
  {
    std::lock_guard<std::mutex> lock(registry().mutex);
    auto it = registry().domains.find(domain);
    if (it == registry().domains.end()) {
      const dds_entity_t d = dds_create_domain(static_cast<dds_domainid_t>(domain),
                                               xml.empty() ? nullptr : xml.c_str());
      if (d < 0)
        throw_dds("dds_create_domain (check the DDS config XML)", d);
      it = registry().domains.emplace(domain, std::make_pair(d, 0)).first;
    }
    participant_ = dds_create_participant(static_cast<dds_domainid_t>(domain), qos, nullptr);
    if (participant_ < 0) {
      if (it->second.second == 0) {
        dds_delete(it->second.first);
        registry().domains.erase(it);
      }
      if (!enclave.empty())
        throw SecurityError("DDS Security refused the participant of enclave " + enclave.string() +
                            ": " + dds_strretcode(participant_) +
                            " (Cyclone's log on stderr says why)");
      throw_dds("dds_create_participant", participant_);
    }
    ++it->second.second;
  }
}

Participant::~Participant() {
  std::lock_guard<std::mutex> lock(registry().mutex);
  dds_delete(participant_);
  auto it = registry().domains.find(domain_);
  if (it != registry().domains.end() && --it->second.second == 0) {
    dds_delete(it->second.first);
    registry().domains.erase(it);
  }
}

template <class T>
struct Writer<T>::Scratch {
  typename Wire<T>::Buffers buffers;
  typename Wire<T>::Type wire{};
};

template <class T>
Writer<T>::Writer(const Participant& participant, std::string_view ros_topic, const Qos& qos)
    : topic_(make_topic<T>(participant, ros_topic)), writer_(0), scratch_(new Scratch) {
  dds_qos_t* q = make_qos(qos);
  writer_ = dds_create_writer(participant.handle(), topic_, q, nullptr);
  dds_delete_qos(q);
  if (writer_ < 0) {
    dds_delete(topic_);  // the destructor does not run
    throw_endpoint("dds_create_writer", writer_, participant, ros_topic);
  }
}

template <class T>
Writer<T>::~Writer() {
  dds_delete(writer_);
  dds_delete(topic_);
}

template <class T>
bool Writer<T>::write(const T& sample) noexcept {
  Wire<T>::to_wire(sample, scratch_->wire, scratch_->buffers);
  return dds_write(writer_, &scratch_->wire) == DDS_RETCODE_OK;
}

template <class T>
int Writer<T>::matched_subscribers() const noexcept {
  dds_publication_matched_status_t st{};
  if (dds_get_publication_matched_status(writer_, &st) != DDS_RETCODE_OK)
    return 0;
  return static_cast<int>(st.current_count);
}

template <class T>
bool Writer<T>::wait_for_acks(std::int64_t timeout_ns) noexcept {
  return dds_wait_for_acks(writer_, timeout_ns) == DDS_RETCODE_OK;
}

template <class T>
std::string Writer<T>::wire_topic() const {
  return topic_name_of(topic_);
}

template <class T>
std::string Writer<T>::wire_type() const {
  return type_name_of(topic_);
}

template <class T>
std::string Reader<T>::wire_topic() const {
  return topic_name_of(topic_);
}

template <class T>
std::string Reader<T>::wire_type() const {
  return type_name_of(topic_);
}

template <class T>
Reader<T>::Reader(const Participant& participant, std::string_view ros_topic, const Qos& qos)
    : topic_(make_topic<T>(participant, ros_topic)), reader_(0) {
  dds_qos_t* q = make_qos(qos);
  reader_ = dds_create_reader(participant.handle(), topic_, q, nullptr);
  dds_delete_qos(q);
  if (reader_ < 0) {
    dds_delete(topic_);
    throw_endpoint("dds_create_reader", reader_, participant, ros_topic);
  }
}

template <class T>
Reader<T>::~Reader() {
  dds_delete(reader_);
  dds_delete(topic_);
}

template <class T>
int Reader<T>::take_latest(T& out) noexcept {
  dds_instance_handle_t writer = 0;
  return take_newest(out, writer);
}

template <class T>
int Reader<T>::take_latest(T& out, SampleSource& source) noexcept {
  dds_instance_handle_t writer = 0;
  const int valid = take_newest(out, writer);
  if (valid > 0) {
    try {
      source = source_of(reader_, writer);
    } catch (...) {  // allocation failure: the source stays unknown
      source = SampleSource{};
    }
  }
  return valid;
}

template <class T>
template <class OnBatch>
int Reader<T>::take_batches(OnBatch&& on_batch) noexcept {
  constexpr int kBatch = 8;
  int valid = 0;
  dds_return_t n = kBatch;
  while (n == kBatch) {
    void* samples[kBatch] = {};
    dds_sample_info_t infos[kBatch];
    n = dds_take(reader_, samples, infos, kBatch, kBatch);
    if (n <= 0)
      break;
    valid = on_batch(samples, infos, static_cast<int>(n), valid);
    dds_return_loan(reader_, samples, n);
  }
  return valid;
}

template <class T>
int Reader<T>::take_preferring(T& out, bool (*prefer)(const T&), SampleSource* source) noexcept {
  bool preferred = false;
  dds_instance_handle_t writer = 0;
  const int valid =
      take_batches([&](void** samples, const dds_sample_info_t* infos, int n, int so_far) {
        for (int i = 0; i < n; ++i) {
          if (!infos[i].valid_data)
            continue;
          ++so_far;
          try {
            T sample{};
            Wire<T>::from_wire(*static_cast<const typename Wire<T>::Type*>(samples[i]), sample);
            const bool p = prefer(sample);
            if (p || !preferred) {  // oldest first: a later one of the same kind replaces it
              out = std::move(sample);
              writer = infos[i].publication_handle;
              preferred = preferred || p;
            }
          } catch (...) {  // allocation failure copying a sample: report nothing taken
            so_far = 0;
            preferred = false;
          }
        }
        return so_far;
      });
  if (valid > 0 && source != nullptr) {
    try {
      *source = source_of(reader_, writer);
    } catch (...) {
      *source = SampleSource{};
    }
  }
  return valid;
}

template <class T>
int Reader<T>::take_newest(T& out, std::uint64_t& writer) noexcept {
  return take_batches([&](void** samples, const dds_sample_info_t* infos, int n, int so_far) {
    int newest = -1;  // samples arrive oldest first: keep the last valid one of the batch
    for (int i = 0; i < n; ++i) {
      if (infos[i].valid_data) {
        newest = i;
        ++so_far;
      }
    }
    if (newest >= 0) {
      writer = infos[newest].publication_handle;
      try {  // only the newest is converted (a cloud is a megabyte)
        Wire<T>::from_wire(*static_cast<const typename Wire<T>::Type*>(samples[newest]), out);
      } catch (...) {  // allocation failure copying a sample: report nothing taken
        so_far = 0;
      }
    }
    return so_far;
  });
}

template <class T>
PublisherStatus Reader<T>::publishers() const noexcept {
  PublisherStatus s;
  dds_subscription_matched_status_t m{};
  if (dds_get_subscription_matched_status(reader_, &m) == DDS_RETCODE_OK) {
    s.matched = static_cast<int>(m.current_count);
  }
  dds_liveliness_changed_status_t l{};
  if (dds_get_liveliness_changed_status(reader_, &l) == DDS_RETCODE_OK) {
    s.alive = static_cast<int>(l.alive_count);
  }
  dds_requested_deadline_missed_status_t d{};
  if (dds_get_requested_deadline_missed_status(reader_, &d) == DDS_RETCODE_OK) {
    s.deadline_missed_total = d.total_count;
  }
  return s;
}

Waitset::Waitset(const Participant& participant)
    : waitset_(check(dds_create_waitset(participant.handle()), "dds_create_waitset")) {}

Waitset::~Waitset() {
  for (dds_entity_t c : conditions_)
    dds_delete(c);
  dds_delete(waitset_);
}

void Waitset::attach(std::int32_t reader_handle) {
  const dds_entity_t rc =
      check(dds_create_readcondition(reader_handle, DDS_ANY_STATE), "dds_create_readcondition");
  conditions_.push_back(rc);
  check(dds_waitset_attach(waitset_, rc, rc), "dds_waitset_attach");
}

int Waitset::wait(std::int64_t timeout_ns) noexcept {
  const dds_return_t n = dds_waitset_wait(waitset_, nullptr, 0, timeout_ns);
  return n < 0 ? 0 : static_cast<int>(n);
}

#define COBOT_GUARD_INSTANTIATE(T) \
  template class Writer<T>;        \
  template class Reader<T>;
COBOT_GUARD_INSTANTIATE(JointStateSample)
COBOT_GUARD_INSTANTIATE(PointCloudSample)
COBOT_GUARD_INSTANTIATE(WrenchSample)
COBOT_GUARD_INSTANTIATE(SafetyStatusSample)
COBOT_GUARD_INSTANTIATE(Float64Sample)
COBOT_GUARD_INSTANTIATE(BoolSample)
COBOT_GUARD_INSTANTIATE(Float64ArraySample)
COBOT_GUARD_INSTANTIATE(ClockSample)
#undef COBOT_GUARD_INSTANTIATE

}  // namespace cobot_guard::transport
