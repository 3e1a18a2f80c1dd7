#include "scenario/expectations.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "safety/safety_params.hpp"

namespace cobot_guard {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// The first time at or after `after_s` from which `at_rest` holds at every sample up to
/// `after_s + within_s`, less `after_s`; NaN when it does not hold at the window's end.
template <class AtRest>
double settled_after(const std::vector<RunSample>& timeline, double after_s, double within_s,
                     AtRest&& at_rest) {
  double since = kNaN;
  for (const RunSample& s : timeline) {
    if (s.t_s < after_s)
      continue;
    if (s.t_s > after_s + within_s)
      break;
    if (!at_rest(s))
      since = kNaN;
    else if (!std::isfinite(since))
      since = s.t_s;
  }
  return since - after_s;
}

/// A robot point slower than this is at rest [m/s].
constexpr double kAtRestMPerS = 0.01;

/// ISO/TS 15066 5.5.4 at v_R = 0, from the cell's constants alone, as a lower bound of any
/// S_p a correct monitor uses: v_H (the close speed under ISO 13855; the floor of a measured
/// speed) over T_r and the stopping delay, plus C and Z_r. Without Z_d (the allowance for
/// sensing errors, which the true separation has none of) and without the monitor's own latency.
double standstill_separation_lower_bound(const SafetyParams& p) {
  const SsmParams& s = p.ssm;
  const double v_H = s.human_speed_source == HumanSpeedSource::kIso13855
                         ? s.human_speed_close_m_per_s
                         : s.human_speed_floor_m_per_s;
  const double delay_s =
      s.stopping.kind == StoppingModel::Kind::kConstantDeceleration ? s.stopping.delay_s : 0.0;
  return v_H * (s.reaction_time_s + delay_s) + s.intrusion_distance_m + s.robot_uncertainty_m;
}

/// The longest stretch [s] during which the true separation stayed below `limit_m` while the
/// scale the robot received was above 0.
double longest_moving_while_closer_than(const std::vector<RunSample>& timeline, double limit_m) {
  double longest = 0.0, since = kNaN;
  for (const RunSample& s : timeline) {
    if (s.true_separation_m < limit_m && s.speed_scaling > 0.0) {
      if (!std::isfinite(since))
        since = s.t_s;
      longest = std::max(longest, s.t_s - since);
    } else {
      since = kNaN;
    }
  }
  return longest;
}

}  // namespace

void evaluate_expectations(const Scenario& sc, RunResult& r) {
  for (const ScenarioExpectation& e : sc.expect) {
    ExpectationResult x;
    x.kind = expectation_kind_name(e.kind);
    x.line = e.line;
    switch (e.kind) {
      case ExpectationKind::kNoContact:
        x.measured = static_cast<double>(r.contacts.size());
        x.passed = r.contacts.empty();
        break;
      case ExpectationKind::kNoMovingContact: {
        // ISO/TS 15066 SSM: the robot has stopped before any contact (a person may walk into
        // a robot at rest). At rest: no capsule end point faster than 1 cm/s.
        x.measured = 0.0;
        std::size_t counted = 0;
        for (const ContactEvent& c : r.contacts) {
          if (e.body_region != 0 && c.body_region != e.body_region)
            continue;
          ++counted;
          x.measured = std::max(x.measured, c.robot_speed_m_per_s);
        }
        x.passed = x.measured < kAtRestMPerS;
        x.detail =
            "fastest robot point at a contact [m/s] (" + std::to_string(counted) + " contact(s)" +
            (e.body_region != 0 ? " with region " + std::to_string(e.body_region) : "") + ")";
        break;
      }
      case ExpectationKind::kContactWith:
        x.measured = static_cast<double>(
            std::count_if(r.contacts.begin(), r.contacts.end(),
                          [&](const ContactEvent& c) { return c.body_region == e.body_region; }));
        x.passed = x.measured > 0.0;
        x.detail = "contacts with region " + std::to_string(e.body_region);
        break;
      case ExpectationKind::kMinSeparationAtLeast:
        x.measured = r.min_true_separation_m;
        x.passed = r.min_true_separation_m >= e.meters;
        break;
      case ExpectationKind::kScaleBetween: {
        double lo = 1.0, hi = 0.0;
        for (const RunSample& s : r.timeline) {
          if (s.t_s >= e.from_s && s.t_s <= e.to_s) {
            lo = std::min(lo, s.speed_scaling);
            hi = std::max(hi, s.speed_scaling);
          }
        }
        x.measured = lo;
        x.passed = lo >= e.min - 1e-12 && hi <= e.max + 1e-12;
        x.detail = "scale in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
        break;
      }
      case ExpectationKind::kScaleDipsBelow:
        x.measured = 1.0;
        for (const RunSample& s : r.timeline) {
          if (s.t_s >= e.from_s && s.t_s <= e.to_s)
            x.measured = std::min(x.measured, s.speed_scaling);
        }
        x.passed = x.measured <= e.max;
        x.detail = "smallest scale in the window";
        break;
      case ExpectationKind::kStoppedWithin:
      case ExpectationKind::kResumesWithin: {
        const bool stop = e.kind == ExpectationKind::kStoppedWithin;
        x.measured = kNaN;
        for (const RunSample& s : r.timeline) {
          if (s.t_s < e.after_s)
            continue;
          if (stop ? s.speed_scaling == 0.0 : s.speed_scaling > 0.0) {
            x.measured = s.t_s - e.after_s;
            break;
          }
        }
        x.passed = std::isfinite(x.measured) && x.measured <= e.within_s;
        x.detail = stop ? "time to the first zero scale received" : "time to the first scale > 0";
        break;
      }
      case ExpectationKind::kRobotStoppedWithin:
        // The robot itself, not the command: every capsule end point under 1 cm/s, from then
        // on to the window's end.
        x.measured = settled_after(r.timeline, e.after_s, e.within_s, [](const RunSample& s) {
          return s.robot_speed_m_per_s < kAtRestMPerS;
        });
        x.passed = std::isfinite(x.measured) && x.measured <= e.within_s;
        x.detail = "time until the robot is at rest and stays so";
        break;
      case ExpectationKind::kModeIs: {
        x.passed = true;
        double bad = 0;
        for (const RunSample& s : r.timeline) {
          if (s.t_s >= e.from_s && s.t_s <= e.to_s && s.mode != e.mode) {
            x.passed = false;
            bad += 1;
          }
        }
        x.measured = bad;
        x.detail = "samples in another mode";
        break;
      }
      case ExpectationKind::kToolMoved: {
        const auto at = [&](double t) {
          const RunSample* best = &r.timeline.front();
          for (const RunSample& s : r.timeline) {
            if (std::abs(s.t_s - t) < std::abs(best->t_s - t))
              best = &s;
          }
          return Eigen::Vector3d(best->tool_W.data());
        };
        const Eigen::Vector3d moved = at(e.to_s) - at(e.from_s);
        x.measured = (moved - e.displacement_m).norm();
        x.passed = x.measured <= e.tolerance_m;
        x.detail = "moved [" + std::to_string(moved.x()) + ", " + std::to_string(moved.y()) + ", " +
                   std::to_string(moved.z()) + "] m";
        break;
      }
      case ExpectationKind::kGuidingStopsWithin:
        x.measured = kNaN;
        for (const RunSample& s : r.timeline) {
          if (s.t_s >= e.after_s && s.command_zero) {
            x.measured = s.t_s - e.after_s;
            break;
          }
        }
        x.passed = std::isfinite(x.measured) && x.measured <= e.within_s;
        x.detail = "time to the first zero joint velocity command";
        break;
      case ExpectationKind::kContactSpeedAtMost:
        x.passed = true;
        x.measured = 0.0;
        for (const ContactEvent& c : r.contacts) {
          if (c.body_region == e.body_region) {
            x.measured = std::max(x.measured, c.relative_speed_m_per_s);
            if (c.relative_speed_m_per_s > e.speed_m_per_s)
              x.passed = false;
          }
        }
        break;
      case ExpectationKind::kStopsWhenTooClose: {
        // Grace: a frame of the slowest camera to capture the person, the camera's latency for
        // the frame to arrive, one robot step for the scale to reach the robot.
        double slowest_hz = 0.0;
        for (const SensorConfig& c : sc.cell.sensors)
          slowest_hz = slowest_hz == 0.0 ? c.rate_hz : std::min(slowest_hz, c.rate_hz);
        const double step_s = r.timeline.size() > 1 ? r.timeline[1].t_s - r.timeline[0].t_s : 0.0;
        const double grace_s = 1.0 / slowest_hz + sc.sensor_latency_s + step_s;
        const double limit_m = standstill_separation_lower_bound(sc.cell.safety);
        x.measured = longest_moving_while_closer_than(r.timeline, limit_m);
        x.passed = x.measured <= grace_s + 1e-9;
        x.detail = "longest time [s] with a scale above 0 while the true separation was under " +
                   std::to_string(limit_m) + " m (S_p at standstill; allowed " +
                   std::to_string(grace_s) + " s)";
        break;
      }
      case ExpectationKind::kSeparationKept: {
        // Z_d is the cell's allowance for a measured distance above the true one.
        const double allowance = sc.cell.safety.ssm.human_uncertainty_m;
        double worst = -kInf, worst_t = kNaN;
        for (const RunSample& s : r.timeline) {
          if (!std::isfinite(s.physical_margin_m))
            continue;
          const double short_m = -s.physical_margin_m - allowance;
          if (short_m > worst) {
            worst = short_m;
            worst_t = s.t_s;
          }
        }
        x.measured = std::isfinite(worst) ? worst : 0.0;
        x.passed = x.measured <= 0.0;
        x.detail =
            "largest shortfall [m] of the true separation below S_p of the simulated "
            "robot's true stop less Z_d, at any robot-human pair, while it moves (at t = " +
            std::to_string(worst_t) + " s)";
        break;
      }
      case ExpectationKind::kHiddenFrom:
      case ExpectationKind::kSeenBy: {
        // The simulator's ground truth: frames of that sensor captured in the window.
        const bool hidden = e.kind == ExpectationKind::kHiddenFrom;
        std::size_t frames = 0;
        int lo = std::numeric_limits<int>::max(), hi = 0;
        for (const FrameSighting& f : r.sightings) {
          if (f.sensor != static_cast<std::size_t>(e.sensor) || f.t_s < e.from_s || f.t_s > e.to_s)
            continue;
          ++frames;
          const int p = f.pixels_per_human[static_cast<std::size_t>(e.human)];
          lo = std::min(lo, p);
          hi = std::max(hi, p);
        }
        if (frames == 0)
          lo = 0;
        x.measured = hidden ? hi : lo;
        x.passed = frames > 0 && (hidden ? hi == 0 : lo >= e.pixels);
        x.detail = "pixels on " + sc.humans[static_cast<std::size_t>(e.human)].id + " in " +
                   std::to_string(frames) + " frame(s) of " +
                   sc.cell.sensors[static_cast<std::size_t>(e.sensor)].name + ": " +
                   std::to_string(lo) + " to " + std::to_string(hi) +
                   (hidden ? "" : " (at least " + std::to_string(e.pixels) + " expected)");
        break;
      }
      case ExpectationKind::kObjectKeptClear: {
        const double limit_m = standstill_separation_lower_bound(sc.cell.safety);
        x.measured = kInf;
        for (const RunSample& s : r.timeline) {
          if (s.robot_speed_m_per_s >= kAtRestMPerS)
            x.measured =
                std::min(x.measured, s.object_clearance_m[static_cast<std::size_t>(e.object)]);
        }
        x.passed = x.measured >= limit_m;
        x.detail = "smallest true distance [m] of the moving robot to " +
                   sc.objects[static_cast<std::size_t>(e.object)].id + " (S_p at standstill " +
                   std::to_string(limit_m) + " m)";
        break;
      }
      case ExpectationKind::kModeNever: {
        double bad = 0;
        for (const RunSample& s : r.timeline) {
          if (s.t_s >= e.from_s && s.t_s <= e.to_s && s.mode == e.mode)
            bad += 1;
        }
        x.measured = bad;
        x.passed = bad == 0;
        x.detail = "samples in mode " + e.mode;
        break;
      }
      case ExpectationKind::kTaskFinished:
        x.measured = r.task_time_s;
        x.passed = r.task_time_s >= 0.0 && (e.within_s <= 0.0 || r.task_time_s <= e.within_s);
        x.detail = "time the trajectory finished [s] (-1: not finished)";
        break;
    }
    r.expectations.push_back(x);
  }
  r.passed = true;
  for (const ExpectationResult& x : r.expectations)
    r.passed = r.passed && x.passed;
}

}  // namespace cobot_guard
