#include "app/report.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace cobot_guard::app {

namespace {

std::string escape(const std::string& s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

constexpr double kW = 720, kH = 220, kPad = 40;

/// A polyline of (t, value) scaled into the plot box; non-finite values break the line.
std::string series(const std::vector<RunSample>& tl, double t_max, double y_max,
                   double (*get)(const RunSample&), const char* colour, const char* label,
                   int row) {
  std::ostringstream svg;
  const std::size_t step = std::max<std::size_t>(1, tl.size() / 1500);
  std::string points;
  const auto flush = [&] {
    if (!points.empty()) {
      svg << "<polyline fill='none' stroke='" << colour << "' stroke-width='1.5' points='" << points
          << "'/>";
    }
    points.clear();
  };
  for (std::size_t i = 0; i < tl.size(); i += step) {
    const double v = get(tl[i]);
    if (!std::isfinite(v)) {
      flush();
      continue;
    }
    const double x = kPad + (kW - 2 * kPad) * tl[i].t_s / t_max;
    const double y = kH - kPad - (kH - 2 * kPad) * std::clamp(v / y_max, 0.0, 1.05);
    std::ostringstream p;
    p.precision(5);
    p << x << "," << y << " ";
    points += p.str();
  }
  flush();
  // Legend below the plot, one slot per series.
  svg << "<text x='" << kPad + 190 * row << "' y='" << kH - 8 << "' fill='" << colour
      << "' font-size='12'>&#9632; " << label << "</text>";
  return svg.str();
}

std::string axes(double t_max, double y_max, const char* y_label) {
  std::ostringstream svg;
  svg << "<rect x='" << kPad << "' y='" << kPad << "' width='" << kW - 2 * kPad << "' height='"
      << kH - 2 * kPad << "' fill='none' stroke='#999'/>";
  svg << "<text x='" << kPad << "' y='" << kPad - 8 << "' font-size='12'>" << y_label << " (0 to "
      << y_max << ")</text>";
  svg << "<text x='" << kW - kPad - 90 << "' y='" << kH - kPad + 14
      << "' font-size='12'>t [s], 0 to " << t_max << "</text>";
  return svg.str();
}

std::string top_view(const ReportEntry& e) {
  // Cell frame seen from above, 5 m x 5 m around the robot base.
  const Eigen::Vector2d c = e.scenario.cell.X_WB.translation().head<2>();
  const double half = 2.6, size = 320;
  const auto px = [&](const Eigen::Vector2d& p) {
    return Eigen::Vector2d(size / 2 + (p.x() - c.x()) / half * size / 2,
                           size / 2 - (p.y() - c.y()) / half * size / 2);
  };
  std::ostringstream svg;
  svg << "<svg width='" << size << "' height='" << size << "' style='border:1px solid #999'>";
  for (const BoxConfig& b : e.scenario.cell.boxes) {
    const Eigen::Vector2d lo = px((b.center_m - 0.5 * b.size_m).head<2>());
    const Eigen::Vector2d hi = px((b.center_m + 0.5 * b.size_m).head<2>());
    svg << "<rect x='" << std::min(lo.x(), hi.x()) << "' y='" << std::min(lo.y(), hi.y())
        << "' width='" << std::abs(hi.x() - lo.x()) << "' height='" << std::abs(hi.y() - lo.y())
        << "' fill='#ddd'/>";
  }
  const Eigen::Vector2d base = px(c);
  svg << "<circle cx='" << base.x() << "' cy='" << base.y() << "' r='6' fill='#444'/>";
  for (const ScenarioHuman& h : e.scenario.humans) {
    std::string pts;
    for (const ScenarioKeyframe& k : h.keyframes) {
      const Eigen::Vector2d p = px(k.xy_m);
      pts += std::to_string(p.x()) + "," + std::to_string(p.y()) + " ";
    }
    const Eigen::Vector2d last = px(h.keyframes.back().xy_m);
    svg << "<polyline fill='none' stroke='#c33' stroke-width='2' points='" << pts << "'/>"
        << "<circle cx='" << last.x() << "' cy='" << last.y() << "' r='5' fill='#c33'/>"
        << "<text x='" << last.x() + 6 << "' y='" << last.y() - 6 << "' font-size='11'>"
        << escape(h.id) << "</text>";
  }
  svg << "<text x='6' y='14' font-size='11'>top view, 5.2 m across</text>"
      << "<text x='6' y='28' font-size='11'>grey: boxes, dot: robot base, red: people</text></svg>";
  return svg.str();
}

}  // namespace

std::string html_report(const std::vector<ReportEntry>& entries) {
  std::ostringstream h;
  h << "<!doctype html><html><head><meta charset='utf-8'><title>cobot-guard scenario report"
       "</title><style>body{font-family:sans-serif;margin:24px}table{border-collapse:collapse}"
       "td,th{border:1px solid #ccc;padding:3px 8px}.pass{color:#080}.fail{color:#c00}</style>"
       "</head><body><h1>cobot-guard scenario report</h1>";
  for (const ReportEntry& e : entries) {
    const RunResult& r = e.result;
    const double t_max = std::max(1e-3, e.scenario.duration_s);
    h << "<h2>" << escape(r.scenario) << " <span class='"
      << (r.passed ? "pass'>PASS" : "fail'>FAIL") << "</span></h2><p>"
      << escape(e.scenario.description)
      << "</p><table><tr><th>expectation"
         "</th><th>line</th><th>measured</th><th>result</th></tr>";
    for (const ExpectationResult& x : r.expectations) {
      h << "<tr><td>" << escape(x.kind) << "</td><td>" << x.line << "</td><td>" << x.measured
        << (x.detail.empty() ? "" : " (" + escape(x.detail) + ")") << "</td><td class='"
        << (x.passed ? "pass'>ok" : "fail'>FAIL") << "</td></tr>";
    }
    h << "</table><p>min true separation " << r.min_true_separation_m << " m; mean scale "
      << r.mean_speed_scaling << "; stopped " << r.time_stopped_s << " s; contacts "
      << r.contacts.size() << "; max cycle " << r.max_cycle_latency_ms << " ms</p>";
    h << "<svg width='" << kW << "' height='" << kH << "'>" << axes(t_max, 2.5, "distance [m]")
      << series(
             r.timeline, t_max, 2.5, [](const RunSample& s) { return s.true_separation_m; }, "#c33",
             "true separation", 0)
      << series(
             r.timeline, t_max, 2.5, [](const RunSample& s) { return s.measured_distance_m; },
             "#36c", "measured distance", 1)
      << series(
             r.timeline, t_max, 2.5, [](const RunSample& s) { return s.protective_distance_m; },
             "#e90", "protective distance S_p", 2)
      << "</svg><br>";
    h << "<svg width='" << kW << "' height='" << kH << "'>" << axes(t_max, 1.0, "speed scaling")
      << series(
             r.timeline, t_max, 1.0, [](const RunSample& s) { return s.speed_scaling; }, "#393",
             "speed scaling", 0)
      << series(
             r.timeline, t_max, 1.0,
             [](const RunSample& s) {
               return s.mode == "protective_stop" ? 0.1 : s.mode == "fault_stop" ? 0.05 : NAN;
             },
             "#c0c", "stop (0.1 protective, 0.05 fault)", 1)
      << "</svg><br>" << top_view(e);
  }
  h << "</body></html>\n";
  return h.str();
}

}  // namespace cobot_guard::app
