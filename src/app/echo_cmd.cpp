// `echo`: one JSON object per sample of a topic.

#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>

#include "app/cli.hpp"
#include "app/json_out.hpp"
#include "core/clock.hpp"
#include "transport/topics.hpp"
#include "transport/transport.hpp"

namespace cobot_guard::app {

namespace cg = cobot_guard;
using nlohmann::json;

json select_fields(const json& j, const std::vector<std::string>& fields) {
  if (fields.empty())
    return j;
  json out = json::object();
  for (const std::string& f : fields) {
    if (!j.contains(f))
      throw CLI::ValidationError("--fields", "no field '" + f + "' in " + j.dump());
    out[f] = j[f];
  }
  return out;
}

template <class T, class ToJson>
int echo_loop(const cg::transport::Participant& p, const std::string& topic,
              const cg::transport::Qos& qos, const EchoOptions& o, ToJson to_json) {
  const long count = o.count;
  const double timeout_s = o.timeout_s;
  cg::transport::Reader<T> reader(p, topic, qos);
  cg::transport::Waitset ws(p);
  ws.attach(reader.handle());
  T sample{};
  long printed = 0;
  const std::int64_t start = cg::steady_now_ns();
  while (!stop_flag().load() && (count <= 0 || printed < count)) {
    if (timeout_s > 0 && cg::steady_now_ns() - start > cg::seconds_to_ns(timeout_s)) {
      spdlog::error("echo: {} sample(s) of {} within {} s, wanted {}", printed, topic, timeout_s,
                    count);
      return kExitRuntime;
    }
    (void)ws.wait(50'000'000);
    // The reader keeps the newest sample (history depth 1), as the monitor's own readers do.
    while (reader.take_latest(sample) > 0 && (count <= 0 || printed < count)) {
      std::cout << select_fields(to_json(sample), o.fields).dump() << "\n" << std::flush;
      ++printed;
    }
  }
  return 0;
}

int cmd_echo(const std::string& topic, const EchoOptions& e, const DdsOptions& o) {
  std::optional<cg::CellConfig> cell;
  if (!o.cell_file.empty())
    cell = cg::load_cell(o.cell_file);
  const DdsSetup dds = resolve_dds(o, cell ? &*cell : nullptr);
  cg::transport::Participant p(dds.domain, dds.xml, enclave_for(dds, o, "observer"));
  namespace t = cg::transport;
  namespace topics = cg::topics;
  const topics::Topic* known = topics::find(topic);
  if (known == nullptr) {
    throw CLI::ValidationError("TOPIC",
                               "unknown topic " + topic + " (see docs/topics.md for the list)");
  }
  // Subscribed as the topic's subscribers are (transport/topics.hpp).
  const t::Qos qos = known->reader_qos();
  if (known == &topics::kSpeedScaling) {
    return echo_loop<t::Float64Sample>(p, topic, qos, e, [](const auto& s) {
      return json{{"data", cg::app::number(s.data)}};
    });
  }
  if (known == &topics::kStatus) {
    return echo_loop<cg::SafetyStatusSample>(p, topic, qos, e,
                                             [](const auto& s) { return cg::app::to_json(s); });
  }
  if (known == &topics::kJointStates) {
    return echo_loop<cg::JointStateSample>(p, topic, qos, e,
                                           [](const auto& s) { return cg::app::to_json(s); });
  }
  if (known == &topics::kHumanPoints) {
    return echo_loop<cg::PointCloudSample>(p, topic, qos, e,
                                           [](const auto& s) { return cg::app::to_json(s); });
  }
  if (known == &topics::kWrench) {
    return echo_loop<cg::WrenchSample>(p, topic, qos, e,
                                       [](const auto& s) { return cg::app::to_json(s); });
  }
  if (known == &topics::kGuidingEnable || known == &topics::kReset) {
    return echo_loop<t::BoolSample>(p, topic, qos, e, [](const auto& s) {
      return json{{"data", s.data}};
    });
  }
  if (known == &topics::kClock) {
    return echo_loop<t::ClockSample>(p, topic, qos, e, [](const auto& s) {
      return json{{"clock_ns", s.clock_ns}};
    });
  }
  if (known == &topics::kGuidingCommand) {
    return echo_loop<t::Float64ArraySample>(p, topic, qos, e, [](const auto& s) {
      return json{{"data", s.data}};
    });
  }
  throw CLI::ValidationError("TOPIC",
                             "unknown topic " + topic + " (see docs/topics.md for the list)");
}

}  // namespace cobot_guard::app
