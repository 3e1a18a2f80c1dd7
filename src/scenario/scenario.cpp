#include "scenario/scenario.hpp"

#include <array>
#include <cmath>
#include <optional>
#include <set>
#include <utility>

#include "config/yaml_reader.hpp"

namespace cobot_guard {

using yaml::Map;
using yaml::Range;

namespace {

constexpr std::array<std::pair<FaultKind, const char*>, 15> kFaultNames{{
    {FaultKind::kDropJointStates, "drop_joint_states"},
    {FaultKind::kDropPoints, "drop_points"},
    {FaultKind::kFreezePoints, "freeze_points"},
    {FaultKind::kNanJointState, "nan_joint_state"},
    {FaultKind::kWrongJointCount, "wrong_joint_count"},
    {FaultKind::kOutOfOrderStamps, "out_of_order_stamps"},
    {FaultKind::kOversizedPoints, "oversized_points"},
    {FaultKind::kKillMonitor, "kill_monitor"},
    {FaultKind::kNanWrench, "nan_wrench"},
    {FaultKind::kDropWrench, "drop_wrench"},
    {FaultKind::kDropEnable, "drop_enable"},
    {FaultKind::kEmptyPoints, "empty_points"},
    {FaultKind::kCoverSensor, "cover_sensor"},
    {FaultKind::kBlindSensor, "blind_sensor"},
    {FaultKind::kKnockSensor, "knock_sensor"},
}};
constexpr std::array<std::pair<ExpectationKind, const char*>, 20> kExpectationNames{{
    {ExpectationKind::kNoContact, "no_contact"},
    {ExpectationKind::kNoMovingContact, "no_moving_contact"},
    {ExpectationKind::kContactWith, "contact_with"},
    {ExpectationKind::kMinSeparationAtLeast, "min_separation_at_least"},
    {ExpectationKind::kScaleBetween, "scale_between"},
    {ExpectationKind::kScaleDipsBelow, "scale_dips_below"},
    {ExpectationKind::kStoppedWithin, "stopped_within"},
    {ExpectationKind::kRobotStoppedWithin, "robot_stopped_within"},
    {ExpectationKind::kResumesWithin, "resumes_within"},
    {ExpectationKind::kModeIs, "mode_is"},
    {ExpectationKind::kToolMoved, "tool_moved"},
    {ExpectationKind::kGuidingStopsWithin, "guiding_stops_within"},
    {ExpectationKind::kContactSpeedAtMost, "contact_speed_at_most"},
    {ExpectationKind::kTaskFinished, "task_finished"},
    {ExpectationKind::kStopsWhenTooClose, "stops_when_too_close"},
    {ExpectationKind::kSeparationKept, "separation_kept"},
    {ExpectationKind::kHiddenFrom, "hidden_from"},
    {ExpectationKind::kSeenBy, "seen_by"},
    {ExpectationKind::kModeNever, "mode_never"},
    {ExpectationKind::kObjectKeptClear, "object_kept_clear"},
}};

/// The kind named `name` in `table`, if any.
template <class Kind, std::size_t N>
std::optional<Kind> kind_named(const std::array<std::pair<Kind, const char*>, N>& table,
                               const std::string& name) {
  for (const auto& [kind, text] : table) {
    if (name == text)
      return kind;
  }
  return std::nullopt;
}

template <class Kind, std::size_t N>
const char* name_of(const std::array<std::pair<Kind, const char*>, N>& table, Kind kind) {
  for (const auto& [k, text] : table) {
    if (k == kind)
      return text;
  }
  return "?";
}

const std::set<std::string> kModes = {"normal", "reduced", "protective_stop", "fault_stop",
                                      "hand_guiding"};

void check_increasing(Map& m, const std::string& key, const std::vector<double>& t) {
  for (std::size_t i = 1; i < t.size(); ++i) {
    if (!(t[i] > t[i - 1]))
      m.fail(key, "t_s must increase strictly from entry to entry");
  }
}

/// `from_s` and `to_s` of an expectation: a window within the scenario.
/// A body's or an object's keyframes: at least one, increasing in time; a heading for a body.
std::vector<ScenarioKeyframe> read_keyframes(Map& m, bool heading) {
  std::vector<ScenarioKeyframe> out;
  std::vector<double> times;
  for (Map k : m.list("keyframes")) {
    ScenarioKeyframe kf;
    kf.t_s = k.number("t_s", Range::non_negative());
    const std::vector<double> xy = k.numbers("xy_m", 2, Range{-50, 50});
    kf.xy_m = Eigen::Vector2d(xy[0], xy[1]);
    if (heading)
      kf.yaw_deg = k.number("yaw_deg", Range{-360, 360});
    k.finish();
    times.push_back(kf.t_s);
    out.push_back(kf);
  }
  if (out.empty())
    m.fail("keyframes", "expected at least one keyframe");
  check_increasing(m, "keyframes", times);
  return out;
}

/// The index of the element of `items` whose `name` is the string at `key`; fails naming it.
template <class T>
int index_named(Map& m, const std::string& key, const std::vector<T>& items, std::string T::*name,
                const std::string& none) {
  const std::string wanted = m.string(key);
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (items[i].*name == wanted)
      return static_cast<int>(i);
  }
  m.fail(key, none + ": '" + wanted + "'");
}

void read_window(Map& e, double duration_s, ScenarioExpectation& x) {
  x.from_s = e.number("from_s", Range{0.0, duration_s});
  x.to_s = e.number("to_s", Range{0.0, duration_s});
  if (!(x.to_s > x.from_s))
    e.fail("to_s", "must be greater than from_s");
}

}  // namespace

const char* fault_kind_name(FaultKind kind) noexcept {
  return name_of(kFaultNames, kind);
}

const char* expectation_kind_name(ExpectationKind kind) noexcept {
  return name_of(kExpectationNames, kind);
}

Scenario load_scenario(const std::filesystem::path& file) {
  const std::string f = file.string();
  Map top(yaml::load_file(f), "", f);
  Scenario sc;
  sc.file = file;
  sc.name = top.string("name");
  sc.description = top.optional_string("description").value_or("");
  const std::filesystem::path cell_file = file.parent_path() / top.string("cell");
  if (!std::filesystem::exists(cell_file))
    top.fail("cell", "no such file: " + cell_file.string());
  sc.cell = load_cell(cell_file);
  sc.duration_s = top.number("duration_s", Range{0.0, 600.0, true, false});
  sc.seed = static_cast<std::uint32_t>(top.integer("seed", 0, 2147483647));
  const std::size_t n = sc.cell.robot.dof();

  Map robot = top.map("robot");
  for (Map p : robot.list("trajectory")) {
    sc.trajectory_t_s.push_back(p.number("t_s", Range::non_negative()));
    std::vector<double> q = p.numbers("q", static_cast<int>(n), Range::any());
    for (std::size_t i = 0; i < n; ++i) {
      const JointModel& j = sc.cell.robot.joints[i];
      if (q[i] < j.position_min || q[i] > j.position_max) {
        p.fail("q", "joint " + j.name + " value " + std::to_string(q[i]) +
                        " is outside its limits [" + std::to_string(j.position_min) + ", " +
                        std::to_string(j.position_max) + "]");
      }
    }
    sc.trajectory_q.push_back(std::move(q));
    p.finish();
  }
  // A hand-guided robot needs only its start; a programmed one a path.
  if (sc.trajectory_t_s.size() < (top.has("hand_guiding") ? 1u : 2u))
    robot.fail("trajectory", top.has("hand_guiding") ? "expected at least the start point"
                                                     : "expected at least two points");
  check_increasing(robot, "trajectory", sc.trajectory_t_s);
  sc.loop = robot.has("loop") ? robot.boolean("loop") : false;
  if (robot.has("command_delay_s"))
    sc.robot_command_delay_s = robot.number("command_delay_s", Range{0.0, 0.5});
  if (sc.loop) {
    // A looped path restarts at its first point: it must end there, or the simulated robot
    // would jump (a real one cannot).
    const std::vector<double>& a = sc.trajectory_q.front();
    const std::vector<double>& b = sc.trajectory_q.back();
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (std::abs(a[i] - b[i]) > 1e-9)
        robot.fail("loop", "a looped trajectory must end where it starts (last q = first q)");
    }
  }
  robot.finish();

  if (top.has("humans")) {
    std::set<std::string> ids;
    for (Map h : top.list("humans")) {
      ScenarioHuman human;
      human.id = h.string("id");
      if (!ids.insert(human.id).second)
        h.fail("id", "duplicate human id");
      human.height_m = h.number("height_m", Range{1.0, 2.2});
      human.keyframes = read_keyframes(h, true);
      if (h.has("reach")) {
        std::vector<double> rt;
        for (Map r : h.list("reach")) {
          ScenarioReach reach;
          reach.t_s = r.number("t_s", Range::non_negative());
          if (r.has("target_m")) {
            const std::vector<double> t = r.numbers("target_m", 3, Range{-50, 50});
            reach.target_m = Eigen::Vector3d(t[0], t[1], t[2]);
          }
          reach.right_hand = r.choice("hand", {"left", "right"}) == 1;
          r.finish();
          rt.push_back(reach.t_s);
          human.reach.push_back(reach);
        }
        check_increasing(h, "reach", rt);
      }
      h.finish();
      sc.humans.push_back(std::move(human));
    }
  }
  if (top.has("objects")) {
    std::set<std::string> ids;
    for (Map o : top.list("objects")) {
      ScenarioObject object;
      object.id = o.string("id");
      if (!ids.insert(object.id).second)
        o.fail("id", "duplicate object id");
      const std::vector<double> size = o.numbers("size_m", 3, Range{0.05, 5.0});
      object.size_m = Eigen::Vector3d(size[0], size[1], size[2]);
      object.keyframes = read_keyframes(o, false);
      o.finish();
      sc.objects.push_back(std::move(object));
    }
  }
  if (top.has("resets")) {
    sc.resets_s = top.numbers("resets", -1, Range{0.0, sc.duration_s});
    for (std::size_t i = 1; i < sc.resets_s.size(); ++i)
      if (!(sc.resets_s[i] > sc.resets_s[i - 1]))
        top.fail("resets", "the times must increase");
  }
  if (top.has("sensor")) {
    Map s = top.map("sensor");
    if (s.has("labels"))
      sc.labels = s.boolean("labels");
    if (s.has("latency_s"))
      sc.sensor_latency_s = s.number("latency_s", Range{0.0, 0.5});
    s.finish();
  }
  if (top.has("faults")) {
    for (Map fm : top.list("faults")) {
      ScenarioFault fault;
      fault.t_s = fm.number("t_s", Range{0.0, sc.duration_s});
      const std::optional<FaultKind> kind = kind_named(kFaultNames, fm.string("kind"));
      if (!kind)
        fm.fail("kind", "unknown fault kind (see docs/formats.md for the list)");
      fault.kind = *kind;
      const bool knock = fault.kind == FaultKind::kKnockSensor;
      fault.duration_s = knock ? 0.0 : fm.number("duration_s", Range::non_negative());
      if (knock)
        fault.angle_deg = fm.number("angle_deg", Range{-90.0, 90.0});
      if (fault.kind == FaultKind::kCoverSensor && fm.has("range_m"))
        fault.range_m = fm.number("range_m", Range{0.0, 10.0, true, false});
      if (fm.has("sensor")) {
        const bool cloud_fault =
            fault.kind == FaultKind::kDropPoints || fault.kind == FaultKind::kFreezePoints ||
            fault.kind == FaultKind::kOversizedPoints || fault.kind == FaultKind::kEmptyPoints ||
            fault.kind == FaultKind::kCoverSensor || fault.kind == FaultKind::kBlindSensor || knock;
        if (!cloud_fault)
          fm.fail("sensor", "only the cloud and sensor faults take a sensor");
        fault.sensor = index_named(fm, "sensor", sc.cell.sensors, &SensorConfig::name,
                                   "names no sensor of the cell");
      }
      fm.finish();
      sc.faults.push_back(fault);
    }
  }
  if (top.has("hand_guiding")) {
    Map g = top.map("hand_guiding");
    ScenarioGuiding& sg = sc.guiding;
    sg.present = true;
    if (!sc.cell.hand_guiding.configured)
      g.fail_here("the cell has no hand_guiding section");
    if (const auto who = g.optional_string("operator")) {
      sg.operator_id = *who;
      bool found = false;
      for (const ScenarioHuman& h : sc.humans)
        found = found || h.id == *who;
      if (!found)
        g.fail("operator", "no human with this id");
      sg.right_hand = g.choice("hand", {"left", "right"}) == 1;
    }
    sg.position_loop_bandwidth_hz =
        g.number("position_loop_bandwidth_hz", Range{0.0, 1000.0, true});
    sg.force_noise_n = g.number("force_noise_n", Range{0.0, 10.0});
    std::vector<double> te, tp;
    for (Map e : g.list("enable")) {
      sg.enable.push_back({e.number("t_s", Range{0.0, sc.duration_s}), e.boolean("pressed")});
      te.push_back(sg.enable.back().t_s);
      e.finish();
    }
    check_increasing(g, "enable", te);
    for (Map pm : g.list("push")) {
      ScenarioGuiding::Push push;
      push.t_s = pm.number("t_s", Range{0.0, sc.duration_s});
      const std::vector<double> fv = pm.numbers("force_n", 3, Range{-500.0, 500.0});
      push.force_n = Eigen::Vector3d(fv[0], fv[1], fv[2]);
      if (pm.has("torque_n_m")) {
        const std::vector<double> t = pm.numbers("torque_n_m", 3, Range{-50.0, 50.0});
        push.torque_n_m = Eigen::Vector3d(t[0], t[1], t[2]);
      }
      pm.finish();
      tp.push_back(push.t_s);
      sg.push.push_back(push);
    }
    check_increasing(g, "push", tp);
    g.finish();
  }
  for (Map e : top.list("expect")) {
    ScenarioExpectation x;
    const std::optional<ExpectationKind> kind = kind_named(kExpectationNames, e.string("kind"));
    if (!kind)
      e.fail("kind", "unknown expectation kind (see docs/formats.md for the list)");
    x.kind = *kind;
    x.line = yaml::line_of(e.raw("kind"));
    switch (x.kind) {
      case ExpectationKind::kNoContact:
        break;
      case ExpectationKind::kNoMovingContact:
        if (e.has("body_region"))
          x.body_region = e.integer("body_region", 0, 255);
        break;
      case ExpectationKind::kContactWith:
      case ExpectationKind::kContactSpeedAtMost:
        x.body_region = e.integer("body_region", 1, 255);
        if (x.kind == ExpectationKind::kContactSpeedAtMost)
          x.speed_m_per_s = e.number("speed_m_per_s", Range::non_negative());
        break;
      case ExpectationKind::kMinSeparationAtLeast:
        x.meters = e.number("meters", Range::non_negative());
        break;
      case ExpectationKind::kScaleBetween:
        read_window(e, sc.duration_s, x);
        x.min = e.number("min", Range{0.0, 1.0});
        x.max = e.number("max", Range{0.0, 1.0});
        if (x.max < x.min)
          e.fail("max", "must be at least min");
        break;
      case ExpectationKind::kScaleDipsBelow:
        read_window(e, sc.duration_s, x);
        x.max = e.number("max", Range{0.0, 1.0});
        break;
      case ExpectationKind::kGuidingStopsWithin:
        if (!sc.guiding.present)
          e.fail("kind", "needs a hand_guiding section in the scenario");
        [[fallthrough]];
      case ExpectationKind::kStoppedWithin:
      case ExpectationKind::kRobotStoppedWithin:
      case ExpectationKind::kResumesWithin:
        x.after_s = e.number("after_s", Range{0.0, sc.duration_s});
        x.within_s = e.number("within_s", Range::positive());
        break;
      case ExpectationKind::kModeIs:
      case ExpectationKind::kModeNever:
        read_window(e, sc.duration_s, x);
        x.mode = e.string("mode");
        if (kModes.count(x.mode) == 0)
          e.fail("mode", "unknown mode");
        break;
      case ExpectationKind::kToolMoved: {
        read_window(e, sc.duration_s, x);
        const std::vector<double> d = e.numbers("displacement_m", 3, Range{-5.0, 5.0});
        x.displacement_m = Eigen::Vector3d(d[0], d[1], d[2]);
        x.tolerance_m = e.number("tolerance_m", Range::positive());
        break;
      }
      case ExpectationKind::kStopsWhenTooClose:
      case ExpectationKind::kSeparationKept:
        // Pure SSM only: PFL allows contact at a limited speed, and the operator's hands are
        // inside the separation while guiding.
        if (sc.cell.safety.collaboration != Collaboration::kSsm)
          e.fail("kind", "needs a cell with collaboration: ssm (PFL allows contact)");
        if (sc.guiding.present)
          e.fail("kind", "not with hand_guiding (the operator's hands are close by design)");
        break;
      case ExpectationKind::kHiddenFrom:
      case ExpectationKind::kSeenBy: {
        read_window(e, sc.duration_s, x);
        x.sensor = index_named(e, "sensor", sc.cell.sensors, &SensorConfig::name,
                               "names no sensor of the cell");
        x.human = index_named(e, "human", sc.humans, &ScenarioHuman::id, "no human with this id");
        if (x.kind == ExpectationKind::kSeenBy)
          x.pixels = e.integer("pixels", 1, 1 << 22);
        break;
      }
      case ExpectationKind::kObjectKeptClear: {
        if (sc.cell.safety.collaboration != Collaboration::kSsm)
          e.fail("kind", "needs a cell with collaboration: ssm (PFL allows contact)");
        x.object =
            index_named(e, "object", sc.objects, &ScenarioObject::id, "no object with this id");
        break;
      }
      case ExpectationKind::kTaskFinished:
        if (e.has("within_s"))
          x.within_s = e.number("within_s", Range::positive());
        break;
    }
    e.finish();
    sc.expect.push_back(x);
  }
  if (sc.expect.empty())
    top.fail("expect", "a scenario must expect something");
  top.finish();
  return sc;
}

}  // namespace cobot_guard
