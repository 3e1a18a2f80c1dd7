// `cobot-guard run`: scenarios end to end, the service and the simulated cell on a private
// DDS domain.

#include <unistd.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "app/bundled.hpp"
#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/json_out.hpp"
#include "app/report.hpp"
#include "scenario/runner.hpp"
#include "scenario/scenario.hpp"

namespace cobot_guard::app {

namespace {

/// A progress bar on a terminal (stderr), nothing when it is not one.
std::function<void(double)> progress_bar(const std::string& name) {
  if (::isatty(STDERR_FILENO) == 0)
    return {};
  return [name](double f) {
    const int done = static_cast<int>(f * 30.0 + 0.5);
    std::cerr << "\r" << name << " [" << std::string(static_cast<std::size_t>(done), '#')
              << std::string(static_cast<std::size_t>(30 - done), ' ') << "] "
              << static_cast<int>(f * 100.0 + 0.5) << " %" << (f >= 1.0 ? "\n" : "") << std::flush;
  };
}

bool run_one(const std::string& f, RunOptions o, bool json, std::vector<ReportEntry>* report) {
  const Scenario sc = load_scenario(f);
  RunResult r;
  o.progress = progress_bar(sc.name);
  if (o.keystore.empty() && !o.direct)
    o.keystore = cell_keystore(sc.cell, o.domain);
  try {
    r = run_scenario(sc, o);
  } catch (const std::invalid_argument& e) {
    if (o.progress)
      std::cerr << "\n";
    throw ConfigError(f + ": " + e.what());
  }
  if (o.progress)
    o.progress(1.0);
  nlohmann::json contacts = nlohmann::json::array();
  for (const ContactEvent& c : r.contacts) {
    contacts.push_back({{"t_s", c.t_s},
                        {"body_region", c.body_region},
                        {"relative_speed_m_per_s", c.relative_speed_m_per_s},
                        {"robot_speed_m_per_s", c.robot_speed_m_per_s}});
  }
  nlohmann::json expectations = nlohmann::json::array();
  for (const ExpectationResult& x : r.expectations) {
    expectations.push_back({{"kind", x.kind},
                            {"line", x.line},
                            {"passed", x.passed},
                            {"measured", number(x.measured)},
                            {"detail", x.detail}});
  }
  const nlohmann::json out = {
      {"scenario", r.scenario},
      {"file", f},
      {"passed", r.passed},
      {"min_true_separation_m", number(r.min_true_separation_m)},
      {"min_speed_scaling", r.min_speed_scaling},
      {"mean_speed_scaling", r.mean_speed_scaling},
      {"time_stopped_s", r.time_stopped_s},
      {"task_time_s", r.task_time_s < 0 ? nlohmann::json(nullptr) : nlohmann::json(r.task_time_s)},
      {"nominal_task_time_s", r.nominal_task_time_s},
      {"contacts", contacts},
      {"expectations", expectations},
      {"max_cycle_latency_ms", r.max_cycle_latency_ms}};
  if (json) {
    std::cout << out.dump() << "\n" << std::flush;
  } else {
    std::cout << (r.passed ? "PASS " : "FAIL ") << r.scenario << " (" << f << ")\n";
    for (const ExpectationResult& x : r.expectations) {
      std::cout << "  " << (x.passed ? "ok   " : "FAIL ") << x.kind << " (line " << x.line
                << "): measured " << x.measured << (x.detail.empty() ? "" : ", " + x.detail)
                << "\n";
    }
    std::cout << "  min true separation " << r.min_true_separation_m << " m, mean scale "
              << r.mean_speed_scaling << ", stopped " << r.time_stopped_s << " s, task "
              << (r.task_time_s < 0 ? std::string("unfinished") : std::to_string(r.task_time_s))
              << " s of nominal " << r.nominal_task_time_s << " s, " << r.contacts.size()
              << " contact(s), max cycle " << r.max_cycle_latency_ms << " ms\n"
              << std::flush;
  }
  const bool passed = r.passed;
  if (report != nullptr)
    report->push_back({sc, std::move(r)});
  return passed;
}

void write_timeline(const std::string& file, const std::vector<ReportEntry>& entries) {
  if (file.empty())
    return;
  std::ofstream out(file);
  out << "scenario,t_s,true_separation_m,measured_distance_m,protective_distance_m,"
         "speed_scaling,mode,tool_x_m,tool_y_m,tool_z_m,guiding_command_zero,human_speed_m_per_s,"
         "robot_speed_m_per_s,measured_speed_margin_m,physical_margin_m,closest_robot_x_m,"
         "closest_robot_y_m,closest_robot_z_m,closest_human_x_m,closest_human_y_m,"
         "closest_human_z_m,limiting_link\n";
  out.precision(9);
  for (const ReportEntry& e : entries) {
    for (const RunSample& s : e.result.timeline) {
      out << e.result.scenario << ',' << s.t_s << ',' << s.true_separation_m << ','
          << s.measured_distance_m << ',' << s.protective_distance_m << ',' << s.speed_scaling
          << ',' << s.mode << ',' << s.tool_W[0] << ',' << s.tool_W[1] << ',' << s.tool_W[2] << ','
          << (s.command_zero ? 1 : 0) << ',' << s.human_speed_m_per_s << ','
          << s.robot_speed_m_per_s << ',' << s.measured_speed_margin_m << ','
          << s.physical_margin_m;
      for (const double x : s.closest_robot_B)
        out << ',' << x;
      for (const double x : s.closest_human_B)
        out << ',' << x;
      out << ',' << s.limiting_link << '\n';
    }
  }
  if (!out)
    throw std::runtime_error("cannot write the timeline " + file);
}

void write_report(const std::string& file, const std::vector<ReportEntry>& entries) {
  if (file.empty())
    return;
  std::ofstream out(file);
  out << html_report(entries);
  if (!out)
    throw std::runtime_error("cannot write the report " + file);
}

}  // namespace

int cmd_run(const std::vector<std::string>& files, bool json, int domain,
            const std::string& report_file, const std::string& timeline_file, bool realtime,
            bool direct, const std::string& keystore) {
  if (direct && realtime)
    throw ConfigError("run: --direct runs in lockstep simulated time; it excludes --realtime");
  std::vector<std::string> list = files;
  if (list.empty()) {
    const std::filesystem::path demo = bundled_file("scenarios/demo.yaml");
    if (demo.empty()) {
      throw ConfigError(
          "run: no scenario given and the bundled scenarios/demo.yaml was not found (set "
          "COBOT_GUARD_DATA_DIR to the folder holding config/ and scenarios/)");
    }
    list.push_back(demo.string());
  }
  RunOptions o;
  o.lockstep = !realtime;
  o.direct = direct;
  o.keystore = keystore;
  // A private domain per process, so parallel runs do not meet.
  o.domain = domain >= 0 ? domain : 100 + static_cast<int>(::getpid() % 120);
  bool all = true;
  std::vector<ReportEntry> report;
  for (const std::string& f : list) {
    const bool keep = !report_file.empty() || !timeline_file.empty();
    all = run_one(f, o, json, keep ? &report : nullptr) && all;
  }
  write_report(report_file, report);
  write_timeline(timeline_file, report);
  return all ? 0 : 1;
}

int cmd_replay(const std::string& scenario, bool json, int domain, bool realtime,
               const std::string& keystore) {
  RunOptions o;
  o.keystore = keystore;
  o.domain = domain;
  o.start_service = false;
  o.lockstep = !realtime;
  return run_one(scenario, o, json, nullptr) ? 0 : 1;
}

}  // namespace cobot_guard::app
