#pragma once
/// The HTML report of `cobot-guard run --report FILE`: per scenario, time plots of the true and
/// measured distance with S_p, of the speed scaling with the mode, and a top view of the cell
/// with the people's paths. Self-contained (inline SVG, no scripts, nothing fetched).

#include <string>
#include <vector>

#include "scenario/runner.hpp"
#include "scenario/scenario.hpp"

namespace cobot_guard::app {

struct ReportEntry {
  Scenario scenario;
  RunResult result;
};

[[nodiscard]] std::string html_report(const std::vector<ReportEntry>& entries);

}  // namespace cobot_guard::app
