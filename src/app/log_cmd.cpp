// `log`: prints an audit log (src/service/audit_log.hpp, docs/formats.md "The audit log").

#include <algorithm>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>

#include "app/cli.hpp"

namespace cobot_guard::app {

namespace {

std::string text_of(const nlohmann::json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end() || it->is_null())
    return {};
  return it->is_string() ? it->get<std::string>() : it->dump();
}

/// One line for a person: the time, the event, and its fields in a fixed order.
void print_event(const nlohmann::json& j) {
  const std::string event = text_of(j, "event");
  std::cout << text_of(j, "t_wall");
  if (j.contains("t_sim_ns") && j["t_sim_ns"].is_number())
    std::cout << " (sim " << j["t_sim_ns"].get<double>() * 1e-9 << " s)";
  std::cout << "  " << event;
  if (event == "mode" || event == "fault") {
    std::cout << "  " << text_of(j, "from") << " -> " << text_of(j, "to") << "  scale "
              << text_of(j, "speed_scaling");
    if (const std::string d = text_of(j, "min_distance_m"); !d.empty())
      std::cout << "  D " << d << " m";
    if (const std::string r = text_of(j, "reason"); !r.empty())
      std::cout << "  (" << r << ")";
  } else if (event == "reset") {
    std::cout << "  from writer " << text_of(j, "writer_guid");
    if (const std::string u = text_of(j, "writer_user_data"); !u.empty())
      std::cout << " '" << u << "'";
    std::cout << "  " << text_of(j, "mode_before") << " -> " << text_of(j, "mode_after");
    if (const std::string r = text_of(j, "reason"); !r.empty())
      std::cout << "  (" << r << ")";
  } else if (event == "start") {
    std::cout << "  " << text_of(j, "program") << "  pid " << text_of(j, "pid") << "  cell '"
              << text_of(j, "cell") << "' " << text_of(j, "cell_file") << " sha256 "
              << text_of(j, "cell_sha256") << "  robot sha256 " << text_of(j, "robot_sha256");
  } else if (event == "stop") {
    std::cout << "  after " << text_of(j, "cycles") << " cycles, last mode "
              << text_of(j, "last_mode");
  }
  if (j.contains("truncated"))
    std::cout << "  [line truncated by the writer]";
  std::cout << "\n";
}

}  // namespace

int cmd_log(const std::vector<std::string>& files, const LogFilter& filter) {
  static const std::set<std::string> kKinds{"start", "stop", "mode", "fault", "reset"};
  for (const std::string& k : filter.kinds) {
    if (kKinds.count(k) == 0) {
      std::cerr << "usage error: --kind " << k << ": expected start, stop, mode, fault or reset\n";
      return kExitConfig;
    }
  }
  int bad = 0;
  for (const std::string& file : files) {
    std::ifstream in(file, std::ios::binary);
    if (!in) {
      std::cerr << "error: " << file << ": cannot be read\n";
      return kExitConfig;
    }
    std::string line;
    long number = 0;
    while (std::getline(in, line)) {
      ++number;
      const bool complete = !in.eof();  // getline hit a newline
      nlohmann::json j;
      const char* problem = nullptr;
      try {
        j = nlohmann::json::parse(line);
        if (!j.is_object() || !j.contains("event") || !j.contains("t_wall"))
          problem = "not an audit event (no event or t_wall)";
      } catch (const nlohmann::json::exception&) {
        problem = "not a JSON object";
      }
      if (!complete)
        problem = "incomplete last line (the writer stopped in it)";
      if (problem != nullptr) {
        std::cerr << file << ":" << number << ": " << problem << "\n";
        ++bad;
        continue;
      }
      const std::string t = text_of(j, "t_wall");
      if (!filter.kinds.empty() && std::find(filter.kinds.begin(), filter.kinds.end(),
                                             text_of(j, "event")) == filter.kinds.end())
        continue;
      // ISO 8601 in UTC with fixed widths: the text's order is time's; a prefix stands for
      // its start.
      if (!filter.since.empty() && t < filter.since)
        continue;
      if (!filter.until.empty() && t >= filter.until)
        continue;
      if (filter.json)
        std::cout << line << "\n";
      else
        print_event(j);
    }
  }
  if (bad > 0) {
    std::cerr << "log: " << bad << " line(s) not complete events\n";
    return kExitRuntime;
  }
  return 0;
}

}  // namespace cobot_guard::app
