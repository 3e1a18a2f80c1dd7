#include "config/config.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>
#include <string_view>

#include "config/yaml_reader.hpp"

#include <unistd.h>

namespace cobot_guard {

namespace detail {
extern const char* const kIsoLimitsYaml;  // iso_limits.cpp, generated from the YAML
}  // namespace detail

using yaml::Map;
using yaml::Range;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Eigen::Vector3d vec3(Map& m, const std::string& key, Range range = Range::any()) {
  const std::vector<double> v = m.numbers(key, 3, range);
  return {v[0], v[1], v[2]};
}

/// `{xyz_m: [x, y, z], rpy_deg: [roll, pitch, yaw]}`
Eigen::Isometry3d read_pose(Map m) {
  const Eigen::Vector3d xyz = vec3(m, "xyz_m");
  const Eigen::Vector3d rpy = vec3(m, "rpy_deg", Range::closed(-360.0, 360.0)) * kDeg;
  m.finish();
  return pose_from_xyz_rpy(xyz, rpy);
}

LinkModel read_link(Map m, std::size_t index) {
  LinkModel link;
  link.name = m.has("name") ? m.string("name") : "link" + std::to_string(index + 1);
  link.inertia.mass_kg = m.number("mass_kg", Range::non_negative());
  link.inertia.p_LCom = vec3(m, "com_m");
  const std::vector<double> I = m.numbers("inertia_kg_m2", 6, Range::any());
  // [ixx, iyy, izz, ixy, ixz, iyz] about the centre of mass, in the link frame
  link.inertia.I_Com_L << I[0], I[3], I[4], I[3], I[1], I[5], I[4], I[5], I[2];
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(link.inertia.I_Com_L);
  const Eigen::Vector3d p = eig.eigenvalues();
  const double tol = 1e-9 * std::max(1.0, p.cwiseAbs().maxCoeff());
  if (p.minCoeff() < -tol || p[0] + p[1] < p[2] - tol) {
    m.fail("inertia_kg_m2",
           "must be positive semi-definite with principal moments obeying the triangle "
           "inequality");
  }
  if (m.has("capsules")) {
    for (Map c : m.list("capsules")) {
      Capsule cap;
      cap.p_LA = vec3(c, "a_m");
      cap.p_LB = vec3(c, "b_m");
      cap.radius_m = c.number("radius_m", Range::positive());
      c.finish();
      link.capsules.push_back(cap);
    }
  }
  m.finish();
  return link;
}

JointModel read_joint(Map& m) {
  JointModel j;
  j.name = m.string("name");
  j.type = m.choice("type", {"revolute", "prismatic"}) == 0 ? JointType::kRevolute
                                                            : JointType::kPrismatic;
  j.a_m = m.number("a_m", Range::any());
  j.alpha_rad = m.number("alpha_deg", Range::closed(-360.0, 360.0)) * kDeg;
  j.d_m = m.number("d_m", Range::any());
  j.theta_rad = m.number("theta_deg", Range::closed(-360.0, 360.0)) * kDeg;
  Map lim = m.map("limits");
  const bool rev = j.type == JointType::kRevolute;
  const std::string u = rev ? "rad" : "m";
  j.position_min = lim.number("position_min_" + u, Range::any());
  j.position_max = lim.number("position_max_" + u, Range::any());
  if (!(j.position_max > j.position_min)) {
    lim.fail("position_max_" + u, "must be greater than position_min_" + u);
  }
  j.velocity_max = lim.number("velocity_max_" + u + "_per_s", Range::positive());
  j.acceleration_max = lim.number("acceleration_max_" + u + "_per_s2", Range::positive());
  lim.finish();
  return j;
}

RobotModel read_robot(Map& top) {
  RobotModel model;
  model.name = top.string("name");
  (void)top.optional_string("source");
  model.convention = top.choice("dh_convention", {"standard", "modified"}) == 0
                         ? DhConvention::kStandard
                         : DhConvention::kModified;
  std::vector<Map> joints = top.list("joints");
  if (joints.empty() || joints.size() > kMaxJoints) {
    top.fail("joints", "expected 1 to " + std::to_string(kMaxJoints) + " joints");
  }
  std::set<std::string> names;
  for (std::size_t i = 0; i < joints.size(); ++i) {
    Map& jm = joints[i];
    JointModel j = read_joint(jm);
    if (!names.insert(j.name).second)
      jm.fail("name", "duplicate joint name");
    model.links.push_back(read_link(jm.map("link"), i));
    jm.finish();
    model.joints.push_back(std::move(j));
  }
  model.X_NT = top.has("tool") ? read_pose(top.map("tool")) : Eigen::Isometry3d::Identity();
  model.payload_kg = top.optional_number("payload_kg", Range::non_negative()).value_or(0.0);
  return model;
}

BodyRegion read_region(Map m) {
  BodyRegion r;
  r.id = static_cast<std::uint8_t>(m.integer("id", 1, 255));
  r.name = m.string("name");
  r.quasi_static_force_n = m.number("quasi_static_force_n", Range::positive());
  const YAML::Node t = m.raw("transient_force_n");
  if (t.IsScalar() && t.Scalar() == "not_permitted") {
    r.transient_force_n.reset();
  } else {
    r.transient_force_n = m.number("transient_force_n", Range::positive());
  }
  r.effective_mass_kg = m.number("effective_mass_kg", Range::positive());
  r.spring_constant_n_per_m = m.number("spring_constant_n_per_mm", Range::positive()) * 1000.0;
  if (const auto p = m.optional_number("transient_pressure_n_per_cm2", Range::positive())) {
    if (!r.transient_force_n)
      m.fail("transient_pressure_n_per_cm2", "a region without transient contact has no limit");
    r.transient_pressure_n_per_m2 = *p * 1e4;
  }
  m.finish();
  return r;
}

StoppingModel read_stopping(Map m) {
  StoppingModel s;
  if (m.choice("model", {"constant_deceleration", "table"}) == 0) {
    s.kind = StoppingModel::Kind::kConstantDeceleration;
    s.deceleration_m_per_s2 = m.number("deceleration_m_per_s2", Range::positive());
    s.delay_s = m.number("delay_s", Range::non_negative());
  } else {
    s.kind = StoppingModel::Kind::kTable;
    s.speed_m_per_s = m.numbers("speed_m_per_s", -1, Range::non_negative());
    s.stopping_time_s = m.numbers("stopping_time_s", static_cast<int>(s.speed_m_per_s.size()),
                                  Range::non_negative());
    s.stopping_distance_m = m.numbers(
        "stopping_distance_m", static_cast<int>(s.speed_m_per_s.size()), Range::non_negative());
    for (std::size_t i = 1; i < s.speed_m_per_s.size(); ++i) {
      if (!(s.speed_m_per_s[i] > s.speed_m_per_s[i - 1])) {
        m.fail("speed_m_per_s", "speeds must increase strictly");
      }
      if (s.stopping_time_s[i] < s.stopping_time_s[i - 1] ||
          s.stopping_distance_m[i] < s.stopping_distance_m[i - 1]) {
        m.fail("stopping_distance_m",
               "stopping time and distance must not decrease with speed (a faster robot never "
               "stops sooner)");
      }
    }
  }
  m.finish();
  return s;
}

/// The standard's numbers, compiled in from config/standards/iso_limits.yaml.
struct IsoLimits {
  double human_speed_m_per_s = 0.0;
  double human_speed_close_m_per_s = 0.0;
  double close_distance_m = 0.0;
  std::vector<BodyRegion> body_regions;
};

const IsoLimits& iso_limits() {
  static const std::string file = "config/standards/iso_limits.yaml (compiled in)";
  static const IsoLimits limits = [] {
    IsoLimits l;
    Map top(YAML::Load(detail::kIsoLimitsYaml), "", file);
    Map iso = top.map("iso_13855");
    l.human_speed_m_per_s = iso.number("human_speed_m_per_s", Range::positive());
    l.human_speed_close_m_per_s = iso.number("human_speed_close_m_per_s", Range::positive());
    l.close_distance_m = iso.number("close_distance_m", Range::positive());
    iso.finish();
    for (Map r : top.list("body_regions"))
      l.body_regions.push_back(read_region(r));
    top.finish();
    return l;
  }();
  return limits;
}

std::string number_text(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

/// `safety.deviations`: the parameters a cell relaxes below the standard, each with its
/// reason. A value less safe than the standard is refused unless named here; a named one is
/// reported (status, check-config); a deviation that names a value meeting the standard is
/// refused too (a stale deviation would hide the next change).
class Deviations {
 public:
  explicit Deviations(Map& safety) {
    if (!safety.has("deviations"))
      return;
    for (Map d : safety.list("deviations")) {
      Named n{d.string("parameter"), d.string("reason"), d, false};  // strings are non-empty
      if (find(n.parameter) != nullptr)
        d.fail("parameter", "named twice");
      d.finish();
      named_.push_back(std::move(n));
    }
  }

  /// `meets`: the value is at least as safe as the standard's; `what` says how it is not.
  void check(Map& m, const std::string& key, const std::string& parameter, bool meets,
             const std::string& what) {
    if (meets)
      return;
    Named* n = find(parameter);
    if (n == nullptr) {
      m.fail(key, what + "; to run below the standard, name it in safety.deviations: {parameter: " +
                      parameter + ", reason: ...}");
    }
    n->used = true;
    applied_.push_back(parameter + ": " + what + " (deviation: " + n->reason + ")");
  }

  /// The deviations in effect; throws on one that relaxes nothing.
  std::vector<std::string> finish() const {
    for (const Named& n : named_) {
      if (!n.used) {
        n.where.fail("parameter", "'" + n.parameter +
                                      "' meets the standard or is no parameter it bounds: "
                                      "remove the deviation");
      }
    }
    return applied_;
  }

 private:
  struct Named {
    std::string parameter;
    std::string reason;
    Map where;
    bool used = false;
  };
  Named* find(const std::string& parameter) {
    for (Named& n : named_) {
      if (n.parameter == parameter)
        return &n;
    }
    return nullptr;
  }
  std::vector<Named> named_;
  std::vector<std::string> applied_;
};

/// A body region against its row of ISO/TS 15066 Tables A.2 and A.3: a higher force, a lower
/// effective mass or spring constant, or transient contact where the head permits none, each
/// raises the permitted contact speed.
void check_region(Map& r, const BodyRegion& region, Deviations& deviations) {
  const std::string base = "body_regions." + std::to_string(region.id);
  const BodyRegion* row = nullptr;
  for (const BodyRegion& b : iso_limits().body_regions) {
    if (b.id == region.id)
      row = &b;
  }
  if (row == nullptr) {
    deviations.check(
        r, "id", base, false,
        "region " + std::to_string(region.id) + " is not in ISO/TS 15066 Table A.2 (ids 1 to 12)");
    return;
  }
  const std::string table = " (ISO/TS 15066 Table A.2/A.3, " + row->name + ")";
  deviations.check(r, "quasi_static_force_n", base + ".quasi_static_force_n",
                   region.quasi_static_force_n <= row->quasi_static_force_n,
                   number_text(region.quasi_static_force_n) + " N is above " +
                       number_text(row->quasi_static_force_n) + " N" + table);
  if (!row->transient_force_n) {
    deviations.check(r, "transient_force_n", base + ".transient_force_n",
                     !region.transient_force_n.has_value(),
                     "transient contact is not permitted" + table);
  } else if (region.transient_force_n) {
    deviations.check(r, "transient_force_n", base + ".transient_force_n",
                     *region.transient_force_n <= *row->transient_force_n,
                     number_text(*region.transient_force_n) + " N is above " +
                         number_text(*row->transient_force_n) + " N" + table);
  }
  deviations.check(r, "effective_mass_kg", base + ".effective_mass_kg",
                   region.effective_mass_kg >= row->effective_mass_kg,
                   number_text(region.effective_mass_kg) + " kg is below " +
                       number_text(row->effective_mass_kg) + " kg" + table);
  deviations.check(r, "spring_constant_n_per_mm", base + ".spring_constant_n_per_mm",
                   region.spring_constant_n_per_m >= row->spring_constant_n_per_m,
                   number_text(region.spring_constant_n_per_m / 1000.0) + " N/mm is below " +
                       number_text(row->spring_constant_n_per_m / 1000.0) + " N/mm" + table);
}

/// v_H and the close distance against ISO 13855.
void check_human_speeds(Map& s, const SsmParams& p, Deviations& deviations) {
  const IsoLimits& iso = iso_limits();
  deviations.check(s, "human_speed_m_per_s", "ssm.human_speed_m_per_s",
                   p.human_speed_m_per_s >= iso.human_speed_m_per_s,
                   number_text(p.human_speed_m_per_s) + " m/s is below ISO 13855's " +
                       number_text(iso.human_speed_m_per_s) + " m/s");
  deviations.check(s, "human_speed_close_m_per_s", "ssm.human_speed_close_m_per_s",
                   p.human_speed_close_m_per_s >= iso.human_speed_close_m_per_s,
                   number_text(p.human_speed_close_m_per_s) + " m/s is below ISO 13855's " +
                       number_text(iso.human_speed_close_m_per_s) + " m/s");
  deviations.check(s, "close_distance_m", "ssm.close_distance_m",
                   p.close_distance_m >= iso.close_distance_m,
                   number_text(p.close_distance_m) + " m is below ISO 13855's " +
                       number_text(iso.close_distance_m) + " m");
}

SafetyParams read_safety(Map m) {
  Deviations deviations(m);
  SafetyParams p;
  constexpr Collaboration kCollaborations[] = {Collaboration::kSsm, Collaboration::kSsmPfl,
                                               Collaboration::kPfl};
  p.collaboration = kCollaborations[m.choice("collaboration", {"ssm", "ssm_pfl", "pfl"})];
  const YAML::Node rule = m.raw("unlabelled_region");
  if (rule.IsScalar() && rule.Scalar() == "most_restrictive") {
    p.unlabelled.bands.clear();
  } else {
    Map r = m.map("unlabelled_region");
    double last = 0.0;
    for (Map b : r.list("height_bands")) {
      UnlabelledRegionRule::Band band;
      band.below_m = b.number("below_m", Range{0.0, 3.0, true, false});
      if (!(band.below_m > last))
        b.fail("below_m", "bands must rise from band to band");
      last = band.below_m;
      band.region = static_cast<std::uint8_t>(b.integer("region", 1, 255));
      b.finish();
      p.unlabelled.bands.push_back(band);
    }
    if (p.unlabelled.bands.empty())
      r.fail("height_bands", "expected at least one band");
    r.finish();
  }
  p.pfl_robot_mass = m.choice("pfl_robot_mass", {"reflected", "iso"}) == 0
                         ? PflRobotMass::kReflected
                         : PflRobotMass::kIso;
  if (const auto a = m.optional_number("tool_contact_area_cm2", Range::positive()))
    p.tool_contact_area_m2 = *a * 1e-4;
  Map t = m.map("timeouts");
  p.timeouts.joint_state_s = t.number("joint_state_s", Range{0.0, 1.0, true, false});
  p.timeouts.human_points_s = t.number("human_points_s", Range{0.0, 1.0, true, false});
  p.timeouts.clock_offset_max_s = t.number("clock_offset_max_s", Range{0.0, 1.0, false, true});
  t.finish();
  Map res = m.map("resume");
  p.resume.hold_s = res.number("hold_s", Range::non_negative());
  p.resume.margin_m = res.number("margin_m", Range::non_negative());
  res.finish();
  Map s = m.map("ssm");
  p.ssm.human_speed_source = s.choice("human_speed_source", {"iso_13855", "measured"}) == 1
                                 ? HumanSpeedSource::kMeasured
                                 : HumanSpeedSource::kIso13855;
  if (p.ssm.human_speed_source == HumanSpeedSource::kMeasured) {
    Map tr = s.map("human_speed_tracking");
    p.ssm.tracking.window_frames = static_cast<std::size_t>(tr.integer("window_frames", 3, 64));
    p.ssm.tracking.confidence_k = tr.number("confidence_k", Range::non_negative());
    p.ssm.tracking.max_gap_s = tr.number("max_gap_s", Range::positive());
    tr.finish();
  }
  p.ssm.human_speed_m_per_s = s.number("human_speed_m_per_s", Range::positive());
  p.ssm.human_speed_close_m_per_s = s.number("human_speed_close_m_per_s", Range::positive());
  p.ssm.close_distance_m = s.number("close_distance_m", Range::non_negative());
  p.ssm.human_speed_floor_m_per_s = s.number("human_speed_floor_m_per_s", Range::positive());
  p.ssm.reaction_time_s = s.number("reaction_time_s", Range::non_negative());
  p.ssm.intrusion_distance_m = s.number("intrusion_distance_m", Range::non_negative());
  p.ssm.human_uncertainty_m = s.number("human_uncertainty_m", Range::non_negative());
  p.ssm.robot_uncertainty_m = s.number("robot_uncertainty_m", Range::non_negative());
  p.ssm.max_tool_speed_m_per_s = s.number("max_tool_speed_m_per_s", Range::positive());
  p.ssm.stopping = read_stopping(s.map("stopping"));
  check_human_speeds(s, p.ssm, deviations);
  s.finish();
  // Clamping: only where contact is permitted (pure SSM keeps every region at S_p).
  if (p.collaboration != Collaboration::kSsm || m.has("clamping")) {
    Map c = m.map("clamping");
    p.clamping.configured = true;
    p.clamping.distance_m = c.number("distance_m", Range::positive());
    c.finish();
  }
  std::set<int> ids;
  for (Map r : m.list("body_regions")) {
    BodyRegion region = read_region(r);
    if (!ids.insert(region.id).second)
      r.fail("id", "duplicate body region id");
    check_region(r, region, deviations);
    p.body_regions.push_back(std::move(region));
  }
  if (p.body_regions.empty())
    m.fail("body_regions", "expected at least one body region");
  for (const UnlabelledRegionRule::Band& b : p.unlabelled.bands) {
    if (!ids.count(b.region)) {
      m.fail("unlabelled_region", "height band names region " + std::to_string(b.region) +
                                      ", which body_regions does not define");
    }
  }
  p.deviations = deviations.finish();
  m.finish();
  return p;
}

PerceptionParams read_perception(Map m) {
  PerceptionParams p;
  p.voxel_size_m = m.number("voxel_size_m", Range{0.005, 0.5});
  p.self_filter_margin_m = m.number("self_filter_margin_m", Range::non_negative());
  p.scene_margin_m = m.number("scene_margin_m", Range::non_negative());
  Map vol = m.map("monitored_volume");
  p.monitored_min_W = vec3(vol, "min_m");
  p.monitored_max_W = vec3(vol, "max_m");
  if (!(p.monitored_max_W.array() > p.monitored_min_W.array()).all()) {
    vol.fail("max_m", "must exceed min_m on every axis");
  }
  // The voxel index must fit the grid (PCL's VoxelGrid silently gives up when it does not).
  if (((p.monitored_max_W - p.monitored_min_W) / p.voxel_size_m).maxCoeff() > 1e5) {
    vol.fail("max_m", "the volume spans more than 100000 voxels on an axis");
  }
  vol.finish();
  p.max_non_finite_fraction = m.number("max_non_finite_fraction", Range{0.0, 1.0});
  p.max_points = static_cast<std::size_t>(m.integer("max_points", 1, 4'000'000));
  p.channel_tolerance_m = m.number("channel_tolerance_m", Range::positive());
  const std::size_t occluded =
      m.choice("occluded_space", {"free", "occupied_behind_people", "possibly_occupied"});
  p.occluded_behind_people_occupied = occluded == 1;
  if (p.occluded_behind_people_occupied) {
    p.occlusion_depth_m = m.number("occlusion_depth_m", Range{0.0, 5.0, true, false});
  }
  p.unseen_possibly_occupied = occluded == 2;
  if (p.unseen_possibly_occupied) {
    Map u = m.map("unseen");
    const YAML::Node faces = u.raw("open_faces");
    if (!faces.IsSequence())
      u.fail("open_faces", "expected a list of faces (x_min, x_max, y_min, y_max, z_min, z_max)");
    static constexpr std::array<const char*, 6> kFaces{"x_min", "x_max", "y_min",
                                                       "y_max", "z_min", "z_max"};
    for (const YAML::Node& f : faces) {
      const std::string name = f.IsScalar() ? f.as<std::string>() : std::string("?");
      const auto it =
          std::find_if(kFaces.begin(), kFaces.end(), [&](const char* k) { return name == k; });
      if (it == kFaces.end())
        u.fail("open_faces",
               "'" + name + "' is no face (x_min, x_max, y_min, y_max, z_min, z_max)");
      p.open_face[static_cast<std::size_t>(it - kFaces.begin())] = true;
    }
    p.min_person_volume_m3 = u.number("min_person_volume_m3", Range{0.0, 1.0, true, false});
    p.unseen_depth_margin_m = u.number("depth_margin_m", Range{0.0, 0.5, true, false});
    if (u.has("reset_confirms_clear"))
      p.unseen_reset_confirms_clear = u.boolean("reset_confirms_clear");
    u.finish();
    // The model keeps several bytes per voxel of the volume and per camera (unseen_space.hpp).
    const double voxels =
        ((p.monitored_max_W - p.monitored_min_W) / p.voxel_size_m).array().ceil().prod();
    if (voxels > 16e6) {
      m.fail("occluded_space", "possibly_occupied keeps a grid of the monitored volume: " +
                                   std::to_string(static_cast<long long>(voxels)) +
                                   " voxels, more than 16 million (a coarser voxel_size_m or a "
                                   "smaller volume)");
    }
  }
  m.finish();
  return p;
}

/// `hand_guiding` (docs/formats.md). `period_s`: the robot's joint-state period, the step of
/// the admittance and of the wrench filter.
HandGuidingConfig read_hand_guiding(Map m) {
  HandGuidingConfig g;
  g.configured = true;
  HandGuidingParams& p = g.params;
  const double period = m.number("control_period_s", Range{1e-4, 0.1});
  g.wrench_frame = m.string("wrench_frame");
  p.wrench.X_NS = read_pose(m.map("sensor_pose_in_flange"));
  Map tool = m.map("tool");
  p.wrench.tool_mass_kg = tool.number("mass_kg", Range::non_negative());
  p.wrench.p_SC = vec3(tool, "com_in_sensor_m");
  tool.finish();
  Map db = m.map("deadband");
  p.wrench.deadband_force_n = db.number("force_n", Range::non_negative());
  p.wrench.deadband_torque_n_m = db.number("torque_n_m", Range::non_negative());
  db.finish();
  // 0 turns the filter off; otherwise below the Nyquist frequency of the control period.
  p.wrench.cutoff_hz = m.number("low_pass_cutoff_hz", Range{0.0, 0.5 / period});
  Map pl = m.map("plausible");
  p.wrench.max_force_n = pl.number("max_force_n", Range::positive());
  p.wrench.max_torque_n_m = pl.number("max_torque_n_m", Range::positive());
  p.wrench.tare_max_force_n = pl.number("tare_max_force_n", Range::positive());
  p.wrench.tare_max_torque_n_m = pl.number("tare_max_torque_n_m", Range::positive());
  pl.finish();
  p.wrench.dt_s = period;
  Map adm = m.map("admittance");
  Map tr = adm.map("translation");
  const AdmittanceAxis lin{tr.number("mass_kg", Range::positive()),
                           tr.number("damping_n_s_per_m", Range::positive()),
                           tr.number("stiffness_n_per_m", Range::non_negative()), true};
  tr.finish();
  Map rot = adm.map("rotation");
  const AdmittanceAxis ang{rot.number("inertia_kg_m2", Range::positive()),
                           rot.number("damping_n_m_s_per_rad", Range::positive()),
                           rot.number("stiffness_n_m_per_rad", Range::non_negative()), true};
  rot.finish();
  const YAML::Node axes = adm.raw("axes");
  static const char* const kAxes[6] = {"x", "y", "z", "rx", "ry", "rz"};
  if (!axes.IsSequence() || axes.size() == 0)
    adm.fail("axes", "expected a non-empty list of x, y, z, rx, ry, rz");
  for (const YAML::Node& a : axes) {
    const std::string name = a.IsScalar() ? a.as<std::string>() : "";
    std::size_t i = 0;
    while (i < 6 && name != kAxes[i])
      ++i;
    if (i == 6)
      adm.fail("axes", "'" + name + "' is not one of x, y, z, rx, ry, rz");
    if (p.admittance.axes[i].enabled)
      adm.fail("axes", "'" + name + "' is listed twice");
    p.admittance.axes[i] = i < 3 ? lin : ang;
  }
  adm.finish();
  p.admittance.dt_s = period;
  p.max_linear_speed_m_per_s = m.number("max_linear_speed_m_per_s", Range{0.0, 0.25, true, false});
  p.max_angular_speed_rad_per_s = m.number("max_angular_speed_rad_per_s", Range{0.0, 3.0, true});
  p.ik.dt_s = period;
  Map to = m.map("timeouts");
  g.enable_timeout_s = to.number("enable_s", Range{0.0, 1.0, true});
  g.wrench_timeout_s = to.number("wrench_s", Range{0.0, 1.0, true});
  to.finish();
  g.operator_zone_radius_m = m.number("operator_zone_radius_m", Range{0.0, 1.0});
  m.finish();
  return g;
}

SensorConfig read_sensor(Map m, const std::filesystem::path& dir) {
  SensorConfig s;
  s.name = m.string("name");
  // Names become DDS Security roles (camera_NAME, a certificate's CN) and permission topics:
  // letters, digits and '_' only (a '*' in a topic granted a camera every topic: review).
  const auto plain = [](const std::string& text, const char* extra) {
    return !text.empty() && std::all_of(text.begin(), text.end(), [extra](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) || c == '_' ||
             std::strchr(extra, c) != nullptr;
    });
  };
  if (!plain(s.name, ""))
    m.fail("name", "expected letters, digits and '_' only (it names the camera's role)");
  if (const auto topic = m.optional_string("topic")) {
    s.topic = *topic;
    if (s.topic.size() < 2 || s.topic[0] != '/' || s.topic.back() == '/' ||
        s.topic.find("//") != std::string::npos || !plain(s.topic, "/"))
      m.fail("topic",
             "expected a topic name such as /cameras/side/points (letters, digits, '_' "
             "and '/')");
  }
  s.X_WS = read_pose(m.map("pose"));
  const std::vector<double> res = m.numbers("resolution_px", 2, Range{1.0, 4096.0});
  s.width_px = static_cast<int>(res[0]);
  s.height_px = static_cast<int>(res[1]);
  if (res[0] != s.width_px || res[1] != s.height_px) {
    m.fail("resolution_px", "expected two whole numbers [width, height]");
  }
  const std::vector<double> fov = m.numbers("fov_deg", 2, Range{0.0, 180.0, true, true});
  s.fov_horizontal_deg = fov[0];
  s.fov_vertical_deg = fov[1];
  s.rate_hz = m.number("rate_hz", Range{0.0, 1000.0, true, false});
  s.range_min_m = m.number("range_min_m", Range::non_negative());
  s.range_max_m = m.number("range_max_m", Range::positive());
  if (!(s.range_max_m > s.range_min_m))
    m.fail("range_max_m", "must exceed range_min_m");
  s.range_noise_m = m.number("range_noise_m", Range::non_negative());
  s.dropout = m.number("dropout", Range{0.0, 1.0, false, true});
  // `background: none`: no reference check (an unorganized cloud, e.g. one filtered upstream):
  // a blind, covered or moved camera then reads as an empty cell; warned about.
  if (m.has("background") && m.raw("background").IsScalar()) {
    if (m.string("background") != "none")
      m.fail("background", "expected {tolerance_m, max_mismatch_fraction} or none");
    s.background_check = false;
    m.finish();
    return s;
  }
  if (!(s.range_min_m > 0.0))
    m.fail("range_min_m",
           "must be above 0 with a reference background (an all-zero cloud, a "
           "driver's \"no depth\", would sit within it)");
  Map bg = m.map("background");
  s.background_tolerance_m = bg.number("tolerance_m", Range::positive());
  if (s.background_tolerance_m < 3.0 * s.range_noise_m)
    bg.fail("tolerance_m", "below 3 range_noise_m: the sensor's own noise would count against it");
  s.background_max_mismatch_fraction =
      bg.number("max_mismatch_fraction", Range{0.0, 1.0, true, true});
  if (s.background_max_mismatch_fraction <= s.dropout)
    bg.fail("max_mismatch_fraction",
            "at most the sensor's dropout: its missing returns alone "
            "would make it unhealthy");
  // Taught from recorded frames (`cobot-guard teach-background`): fixtures and walls the
  // cell's geometry does not hold; checked against that geometry once the scene is read.
  if (bg.has("taught")) {
    s.background_taught_file = dir / bg.string("taught");
    try {
      s.background_taught_range_m =
          read_background_pcd(s.background_taught_file.string(), s.width_px, s.height_px);
    } catch (const std::runtime_error& e) {
      bg.fail("taught", e.what());
    }
  }
  bg.finish();
  m.finish();
  return s;
}

}  // namespace

namespace {

/// Sensor i's view as the reference background sees it, and its parameters.
BackgroundSensor background_sensor(const CellConfig& cell, std::size_t i) {
  const SensorConfig& s = cell.sensors.at(i);
  BackgroundSensor sensor;
  sensor.X_WS = s.X_WS;
  sensor.width_px = s.width_px;
  sensor.height_px = s.height_px;
  sensor.fov_horizontal_deg = s.fov_horizontal_deg;
  sensor.fov_vertical_deg = s.fov_vertical_deg;
  sensor.range_min_m = s.range_min_m;
  sensor.range_max_m = s.range_max_m;
  sensor.volume_min_W = cell.perception.monitored_min_W;
  sensor.volume_max_W = cell.perception.monitored_max_W;
  return sensor;
}
BackgroundParams background_params(const SensorConfig& s) {
  return {s.background_tolerance_m, s.background_max_mismatch_fraction};
}

}  // namespace

BackgroundModel sensor_background(const CellConfig& cell, std::size_t i) {
  const SensorConfig& s = cell.sensors.at(i);
  if (!s.background_taught_file.empty())
    return background_from_ranges(background_sensor(cell, i), s.background_taught_range_m,
                                  background_params(s));
  return sensor_background_of_cell(cell, i);
}

BackgroundModel sensor_background_of_cell(const CellConfig& cell, std::size_t i) {
  BackgroundScene scene;
  scene.floor_z_m = cell.floor_z_m;
  for (const BoxConfig& b : cell.boxes)
    scene.boxes.emplace_back(b.center_m - 0.5 * b.size_m, b.center_m + 0.5 * b.size_m);
  return make_background(background_sensor(cell, i), scene, background_params(cell.sensors.at(i)));
}

namespace {
Eigen::AlignedBox3d box_of(const BoxConfig& b) {
  return {b.center_m - 0.5 * b.size_m, b.center_m + 0.5 * b.size_m};
}
}  // namespace

UnseenParams unseen_params(const CellConfig& cell) {
  const PerceptionParams& p = cell.perception;
  UnseenParams u;
  u.voxel_size_m = p.voxel_size_m;
  u.volume_min_W = p.monitored_min_W;
  u.volume_max_W = p.monitored_max_W;
  u.open_face = p.open_face;
  u.growth_speed_m_per_s = cell.safety.ssm.iso_human_speed_max_m_per_s();
  u.depth_margin_m = p.unseen_depth_margin_m;
  u.scene_tolerance_m = p.scene_margin_m;
  u.robot_margin_m = p.self_filter_margin_m;
  u.min_person_volume_m3 = p.min_person_volume_m3;
  u.floor_z_m = cell.floor_z_m;
  for (const BoxConfig& b : cell.boxes)
    u.solid_W.push_back(box_of(b));
  for (const BoxConfig& b : cell.guarded)
    u.solid_W.push_back(box_of(b));
  return u;
}

std::vector<UnseenCamera> unseen_cameras(const CellConfig& cell) {
  BackgroundScene scene;
  scene.floor_z_m = cell.floor_z_m;
  for (const BoxConfig& b : cell.boxes)
    scene.boxes.push_back(box_of(b));
  std::vector<UnseenCamera> cameras;
  for (std::size_t i = 0; i < cell.sensors.size(); ++i)
    cameras.push_back(unseen_camera(background_sensor(cell, i), scene));
  return cameras;
}

Eigen::Isometry3d pose_from_xyz_rpy(const Eigen::Vector3d& xyz_m, const Eigen::Vector3d& rpy_rad) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translate(xyz_m);
  X.rotate(Eigen::AngleAxisd(rpy_rad[2], Eigen::Vector3d::UnitZ()) *
           Eigen::AngleAxisd(rpy_rad[1], Eigen::Vector3d::UnitY()) *
           Eigen::AngleAxisd(rpy_rad[0], Eigen::Vector3d::UnitX()));
  return X;
}

namespace {

void emit_vec(YAML::Emitter& e, const Eigen::Vector3d& v) {
  e << YAML::Flow << YAML::BeginSeq << v.x() << v.y() << v.z() << YAML::EndSeq;
}

}  // namespace

void save_robot_model(const RobotModel& model, const std::filesystem::path& file,
                      const std::string& header) {
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e << YAML::BeginMap;
  e << YAML::Key << "name" << YAML::Value << model.name;
  e << YAML::Key << "dh_convention" << YAML::Value << to_string(model.convention);
  e << YAML::Key << "joints" << YAML::Value << YAML::BeginSeq;
  for (std::size_t i = 0; i < model.dof(); ++i) {
    const JointModel& j = model.joints[i];
    const LinkModel& l = model.links[i];
    const std::string u = j.type == JointType::kRevolute ? "rad" : "m";
    e << YAML::BeginMap;
    e << YAML::Key << "name" << YAML::Value << j.name;
    e << YAML::Key << "type" << YAML::Value << to_string(j.type);
    e << YAML::Key << "a_m" << YAML::Value << j.a_m;
    e << YAML::Key << "alpha_deg" << YAML::Value << j.alpha_rad / kDeg;
    e << YAML::Key << "d_m" << YAML::Value << j.d_m;
    e << YAML::Key << "theta_deg" << YAML::Value << j.theta_rad / kDeg;
    e << YAML::Key << "limits" << YAML::Value << YAML::Flow << YAML::BeginMap;
    e << YAML::Key << "position_min_" + u << YAML::Value << j.position_min;
    e << YAML::Key << "position_max_" + u << YAML::Value << j.position_max;
    e << YAML::Key << "velocity_max_" + u + "_per_s" << YAML::Value << j.velocity_max;
    e << YAML::Key << "acceleration_max_" + u + "_per_s2" << YAML::Value << j.acceleration_max;
    e << YAML::EndMap;
    e << YAML::Key << "link" << YAML::Value << YAML::BeginMap;
    e << YAML::Key << "name" << YAML::Value << l.name;
    e << YAML::Key << "mass_kg" << YAML::Value << l.inertia.mass_kg;
    e << YAML::Key << "com_m" << YAML::Value;
    emit_vec(e, l.inertia.p_LCom);
    const Eigen::Matrix3d& I = l.inertia.I_Com_L;
    e << YAML::Key << "inertia_kg_m2" << YAML::Value << YAML::Flow << YAML::BeginSeq << I(0, 0)
      << I(1, 1) << I(2, 2) << I(0, 1) << I(0, 2) << I(1, 2) << YAML::EndSeq;
    if (!l.capsules.empty()) {
      e << YAML::Key << "capsules" << YAML::Value << YAML::BeginSeq;
      for (const Capsule& c : l.capsules) {
        e << YAML::Flow << YAML::BeginMap << YAML::Key << "a_m" << YAML::Value;
        emit_vec(e, c.p_LA);
        e << YAML::Key << "b_m" << YAML::Value;
        emit_vec(e, c.p_LB);
        e << YAML::Key << "radius_m" << YAML::Value << c.radius_m << YAML::EndMap;
      }
      e << YAML::EndSeq;
    }
    e << YAML::EndMap << YAML::EndMap;
  }
  e << YAML::EndSeq;
  const Eigen::Vector3d rpy = model.X_NT.rotation().eulerAngles(2, 1, 0).reverse() / kDeg;
  e << YAML::Key << "tool" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "xyz_m"
    << YAML::Value;
  emit_vec(e, model.X_NT.translation());
  e << YAML::Key << "rpy_deg" << YAML::Value;
  emit_vec(e, rpy);
  e << YAML::EndMap;
  e << YAML::Key << "payload_kg" << YAML::Value << model.payload_kg;
  e << YAML::EndMap;
  std::ofstream out(file);
  std::istringstream lines(header);
  for (std::string line; std::getline(lines, line);)
    out << "# " << line << "\n";
  out << e.c_str() << "\n";
  if (!out)
    throw ConfigError(file.string() + ": cannot write file");
}

ConfigKind detect_config_kind(const std::filesystem::path& file) {
  const std::string f = file.string();
  const YAML::Node root = yaml::load_file(f);
  if (root["joints"].IsDefined())
    return ConfigKind::kRobot;
  if (root["robot"].IsDefined())
    return ConfigKind::kCell;
  throw ConfigError(f +
                    ":1: top level: neither a robot model (key 'joints') nor a cell (key "
                    "'robot')");
}

RobotModel load_robot_model(const std::filesystem::path& file) {
  const std::string f = file.string();
  Map top(yaml::load_file(f), "", f);
  RobotModel model = read_robot(top);
  top.finish();
  return model;
}

/// The largest tool deceleration any stop within the joints' acceleration limits can give, in
/// any configuration: the tool's speed is at most sum_j r_j |qd_j| (r_j: the reach from joint j's
/// axis to the tool, bounded by the links' lengths beyond it; 1 for a prismatic joint), and
/// joint j stops in no less than |qd_j| / a_j, so a stop from tool speed v lasts at least
/// v / sum_j r_j a_j [m/s^2].
double deliverable_tool_deceleration(const RobotModel& robot) {
  const std::size_t n = robot.dof();
  std::vector<double> beyond(n + 1, robot.X_NT.translation().norm());  // reach beyond joint j
  for (std::size_t k = n; k-- > 0;) {
    const JointModel& j = robot.joints[k];
    double d = std::abs(j.d_m);
    if (j.type == JointType::kPrismatic)
      d += std::max(std::abs(j.position_min), std::abs(j.position_max));
    beyond[k] = beyond[k + 1] + std::abs(j.a_m) + d;
  }
  double a_max = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const JointModel& j = robot.joints[k];
    a_max += (j.type == JointType::kPrismatic ? 1.0 : beyond[k]) * j.acceleration_max;
  }
  return a_max;
}

CellConfig load_cell(const std::filesystem::path& file) {
  const std::string f = file.string();
  Map top(yaml::load_file(f), "", f);
  CellConfig cell;
  cell.file = file;
  cell.name = top.string("name");
  (void)top.optional_string("description");
  const std::filesystem::path dir = file.parent_path();
  Map robot = top.map("robot");
  cell.robot_file = dir / robot.string("model");
  if (!std::filesystem::exists(cell.robot_file)) {
    robot.fail("model", "no such file: " + cell.robot_file.string());
  }
  cell.robot = load_robot_model(cell.robot_file);
  // The monitor's published scale rises at most 2 per second, and its nominal speed divides
  // the measured one by the scales published within T_r: a robot whose joints cannot follow
  // that rise (a_j / qd_max,j < 2 /s) lags more than T_r and would read as slower than it is.
  constexpr double kScaleRisePerS = 2.0;  // monitor/monitor.hpp
  for (const JointModel& j : cell.robot.joints) {
    if (j.acceleration_max < kScaleRisePerS * j.velocity_max) {
      robot.fail("model", "joint " + j.name + ": acceleration_max / velocity_max = " +
                              std::to_string(j.acceleration_max / j.velocity_max) +
                              " /s, below the monitor's scale rise of 2 /s (the robot could not "
                              "follow a rising scale within T_r)");
    }
  }
  cell.X_WB = read_pose(robot.map("base_pose"));
  robot.finish();
  // Gravity points down the cell's z axis; express it in the robot base frame.
  cell.robot.g_B = cell.X_WB.linear().transpose() * Eigen::Vector3d(0.0, 0.0, -9.81);
  if (top.has("sensors")) {
    for (Map s : top.list("sensors"))
      cell.sensors.push_back(read_sensor(s, dir));
    // Each sensor its own topic (its freshness and health are told apart by it): one sensor
    // may keep /human/points (no `topic`); every other names its own.
    if (cell.sensors.size() > kMaxSensors)
      top.fail("sensors", "at most " + std::to_string(kMaxSensors) + " sensors, " +
                              std::to_string(cell.sensors.size()) + " given");
    for (std::size_t i = 0; i < cell.sensors.size(); ++i) {
      SensorConfig& s = cell.sensors[i];
      if (s.topic.empty())
        s.topic = "/human/points";
      // Not one of the monitor's other topics (a cloud reader beside another type there).
      for (const char* own : {"/joint_states", "/ft_sensor/wrench", "/hand_guiding/enable",
                              "/hand_guiding/joint_velocity_cmd", "/safety/reset",
                              "/safety/speed_scaling", "/safety/status", "/clock"}) {
        if (s.topic == own)
          top.fail("sensors", "sensor '" + s.name + "': topic " + s.topic +
                                  " is one of the monitor's own topics");
      }
      for (std::size_t j = 0; j < i; ++j) {
        if (cell.sensors[j].name == s.name)
          top.fail("sensors", "two sensors named '" + s.name + "'");
        if (cell.sensors[j].topic == s.topic)
          top.fail("sensors", "sensors '" + cell.sensors[j].name + "' and '" + s.name +
                                  "' share the topic " + s.topic);
      }
    }
  }
  Map scene = top.map("scene");
  cell.floor_z_m = scene.number("floor_z_m", Range::any());
  // Boxes (solid: the table) and guarded volumes (no person enters): named boxes alike.
  const auto boxes = [&](const char* key, std::vector<BoxConfig>& out) {
    if (!scene.has(key))
      return;
    for (Map b : scene.list(key)) {
      BoxConfig box;
      box.name = b.string("name");
      box.center_m = vec3(b, "center_m");
      box.size_m = vec3(b, "size_m", Range::positive());
      b.finish();
      out.push_back(box);
    }
  };
  boxes("boxes", cell.boxes);
  boxes("guarded", cell.guarded);
  scene.finish();
  // Each sensor's background must hold something to check (a camera looking at nothing of the
  // static cell within its range could be blind unnoticed).
  if (top.has("sensors")) {
    for (std::size_t i = 0; i < cell.sensors.size(); ++i) {
      const SensorConfig& s = cell.sensors[i];
      if (s.background_check && sensor_background(cell, i).expected == 0)
        top.fail("sensors", "sensor '" + s.name +
                                "': no pixel sees the floor or a box within its range: its "
                                "reference background would hold nothing to check");
      if (s.background_check && !s.background_taught_file.empty()) {
        const BackgroundModel computed = sensor_background_of_cell(cell, i);
        if (!taught_agrees_with_cell(computed, s.background_taught_range_m))
          top.fail("sensors",
                   "sensor '" + s.name + "': its taught background " +
                       s.background_taught_file.string() + " shows " +
                       std::to_string(farther_than_cell(computed, s.background_taught_range_m)) +
                       " farther or empty and " +
                       std::to_string(nearer_than_cell(computed, s.background_taught_range_m)) +
                       " nearer of the " + std::to_string(computed.expected) +
                       " pixels where the cell's floor and boxes must be seen (at most "
                       "background.max_mismatch_fraction farther, 60 % nearer): taught with the "
                       "camera elsewhere or covered, or for another cell");
      }
    }
  }
  cell.safety = read_safety(top.map("safety"));
  // A stopping model the joints cannot deliver in any configuration (issue 13 item 2; the law
  // also takes at least the slowest joint's braking time in the configuration at hand).
  {
    const double a_max = deliverable_tool_deceleration(cell.robot);
    const StoppingModel& stop = cell.safety.ssm.stopping;
    const auto refuse = [&](const std::string& claim) {
      Map safety = top.map("safety");
      Map ssm = safety.map("ssm");
      ssm.fail("stopping",
               claim +
                   " is beyond what the robot's joints can deliver at the tool: at "
                   "most " +
                   number_text(a_max) +
                   " m/s^2 (the sum over the joints of acceleration_max times the reach "
                   "to the tool)");
    };
    if (stop.kind == StoppingModel::Kind::kConstantDeceleration &&
        stop.deceleration_m_per_s2 > a_max) {
      refuse("deceleration_m_per_s2 " + number_text(stop.deceleration_m_per_s2) + " m/s^2");
    }
    for (std::size_t i = 0; i < stop.speed_m_per_s.size(); ++i) {
      if (stop.stopping_time_s[i] > 0.0 && stop.speed_m_per_s[i] / stop.stopping_time_s[i] > a_max)
        refuse("stopping " + number_text(stop.speed_m_per_s[i]) + " m/s in " +
               number_text(stop.stopping_time_s[i]) + " s");
    }
  }
  cell.perception = read_perception(top.map("perception"));
  {
    // The map's voxels are indexed in B, and OctoMap's keys (16 levels) reach 32768 voxels from
    // B's origin: a voxel beyond is silently left out of channel A (review of the patched tree:
    // a volume far from the base crashed FCL on a tree without a root).
    const Eigen::Isometry3d X_BW = cell.X_WB.inverse();
    const Eigen::Vector3d lo = cell.perception.monitored_min_W,
                          hi = cell.perception.monitored_max_W;
    double reach = 0.0;
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d corner((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(),
                                   (c & 4) ? hi.z() : lo.z());
      reach = std::max(reach, (X_BW * corner).cwiseAbs().maxCoeff());
    }
    if (reach / cell.perception.voxel_size_m >= 32000.0) {
      Map perception = top.map("perception");
      Map vol = perception.map("monitored_volume");
      vol.fail("max_m", "reaches " + number_text(reach) +
                            " m from the robot's base on an axis: more than 32000 voxels of "
                            "perception.voxel_size_m, beyond the map's octree");
    }
  }
  // The clamping distance must reach past what the scene filter removes and a voxel: a body
  // part lying on the table shows only above scene_margin_m, in voxels of voxel_size_m, so a
  // smaller distance marks almost nothing (the second review of item 7).
  if (cell.safety.clamping.configured) {
    const double least = cell.perception.scene_margin_m + cell.perception.voxel_size_m;
    if (cell.safety.clamping.distance_m < least) {
      Map safety = top.map("safety");
      Map clamping = safety.map("clamping");
      clamping.fail("distance_m", "below perception.scene_margin_m + voxel_size_m (" +
                                      number_text(least) +
                                      " m): a body part on the scene would not be marked");
    }
  }
  for (const std::string& d : cell.safety.deviations)
    cell.warnings.push_back("deviation from the standard: " + d);
  // Unlabelled points counted as a region that permits contact, by their height: the safe
  // choice is the most restrictive (no contact at all).
  for (const UnlabelledRegionRule::Band& b : cell.safety.unlabelled.bands) {
    for (const BodyRegion& r : cell.safety.body_regions) {
      if (r.id == b.region && r.transient_force_n) {
        cell.warnings.push_back("safety.unlabelled_region: unlabelled points below " +
                                number_text(b.below_m) + " m count as region " +
                                std::to_string(r.id) + " (" + r.name +
                                "), which permits contact (most_restrictive is the safe choice)");
      }
    }
  }
  if (cell.safety.ssm.human_speed_source == HumanSpeedSource::kMeasured) {
    cell.warnings.push_back(
        "safety.ssm.human_speed_source: measured: v_H from tracking, as low as " +
        number_text(cell.safety.ssm.human_speed_floor_m_per_s) +
        " m/s (human_speed_floor_m_per_s), below ISO 13855's constants (iso_13855 is the safe "
        "choice)");
  }
  for (const SensorConfig& s : cell.sensors) {
    if (s.background_check &&
        (s.background_tolerance_m > 0.1 || s.background_max_mismatch_fraction > 0.1))
      cell.warnings.push_back("sensors: '" + s.name +
                              "': background tolerance above 0.1 m or mismatch fraction above "
                              "0.1: a covered or moved camera may pass its check");
    if (!s.background_check)
      cell.warnings.push_back("sensors: '" + s.name +
                              "': background: none: a blind, covered or moved camera reads as an "
                              "empty cell (a reference background is the safe choice)");
  }
  if (cell.sensors.empty())
    cell.warnings.push_back(
        "sensors: none: the monitor has no human data and never lets the "
        "robot move");
  if (cell.safety.collaboration == Collaboration::kPfl) {
    cell.warnings.push_back(
        "safety.collaboration: pfl: each link judged at its nearest voxel per body region only, "
        "so a farther voxel the link moves at faster, or a faster person behind, may get more "
        "than its contact speed (docs/safety-case.md; ssm_pfl judges every pair)");
  }
  if (!cell.perception.unseen_possibly_occupied) {
    cell.warnings.push_back(
        cell.perception.occluded_behind_people_occupied
            ? "perception.occluded_space: occupied_behind_people: space no camera sees counts as "
              "free unless it lies just behind a person (possibly_occupied is the safe choice)"
            : "perception.occluded_space: free: space no camera sees counts as free, so a person "
              "hidden behind another is not judged (possibly_occupied is the safe choice)");
  }
  if (cell.perception.unseen_possibly_occupied) {
    // The bands the map's filters drop are cleared with the surfaces they line; the pocket
    // rule's premise (what of a person is in view is in the map) holds within a voxel only.
    const PerceptionParams& p = cell.perception;
    if (p.self_filter_margin_m >= p.voxel_size_m || p.scene_margin_m >= p.voxel_size_m)
      cell.warnings.push_back(
          "perception: self_filter_margin_m or scene_margin_m is a voxel or more: a hand that "
          "close to the robot or the scene is neither seen nor kept possibly occupied");
    if (p.unseen_reset_confirms_clear)
      cell.warnings.push_back(
          "perception.unseen.reset_confirms_clear: a reset while the robot is held, every "
          "input valid and nobody in view, also declares unseen space empty (a restart "
          "interlock): the reset must be sent from outside the cell by someone who sees all "
          "of it (ISO 13849-1 5.2.2)");
    for (std::size_t i = 0; i < cell.sensors.size(); ++i) {
      if (!cell.sensors[i].background_check)
        cell.warnings.push_back("sensors '" + cell.sensors[i].name +
                                "': background: none: its frames show no space free "
                                "(perception.occluded_space: possibly_occupied needs a checked "
                                "view), so space only it sees stays possibly occupied");
    }
  }
  if (top.has("hand_guiding")) {
    cell.hand_guiding = read_hand_guiding(top.map("hand_guiding"));
    if (cell.robot.dof() < 6) {
      top.fail("hand_guiding", "needs a robot with at least 6 joints (Cartesian guiding)");
    }
  }
  Map dds = top.map("dds");
  cell.dds_domain = dds.integer("domain", 0, 232);
  if (const auto xml = dds.optional_string("config")) {
    cell.dds_config = dir / *xml;
    if (!std::filesystem::exists(cell.dds_config)) {
      dds.fail("config", "no such file: " + cell.dds_config.string());
    }
  }
  dds.finish();
  if (top.has("audit")) {
    Map audit = top.map("audit");
    const std::string log_file = audit.string("path");
    if (log_file.empty())
      audit.fail("path", "must name a file");
    cell.audit.path = dir / log_file;
    if (const auto mb = audit.optional_number("max_bytes", yaml::Range::closed(65536, 1e12)))
      cell.audit.max_bytes = static_cast<std::uint64_t>(*mb);
    if (audit.has("keep"))
      cell.audit.keep = audit.integer("keep", 1, 100);
    audit.finish();
  }
  if (top.has("security")) {
    Map security = top.map("security");
    const std::string keystore = security.string("keystore");
    if (keystore.empty())
      security.fail("keystore", "must name a folder");
    static constexpr std::string_view kRuntime = "${RUNTIME_DIR}";
    if (keystore.compare(0, kRuntime.size(), kRuntime) == 0) {
      const std::string rest = keystore.substr(kRuntime.size());
      if (!rest.empty() && rest.front() != '/')
        security.fail("keystore", "${RUNTIME_DIR} must be followed by / or nothing");
      cell.security.keystore = runtime_dir().string() + rest;
    } else {
      cell.security.keystore = dir / keystore;
    }
    if (security.has("create_if_missing"))
      cell.security.create_if_missing = security.boolean("create_if_missing");
    security.finish();
    if (cell.security.create_if_missing) {
      std::string w = "security.create_if_missing: the monitor makes its own keystore, with ";
      w += "both CA keys, on this machine (";
      w += cell.security.keystore.string();
      w += "): a demonstration; a plant keeps the CA keys off the cell's machines";
      cell.warnings.push_back(std::move(w));
    }
  }
  top.finish();
  return cell;
}

std::string security_off_warning(int domain) {
  std::string w = "DDS Security off (no security section, no --keystore): any process on DDS ";
  w += "domain ";
  w += std::to_string(domain);
  w += " may publish the speed scaling, a camera's cloud, joint states or a reset";
  return w;
}

std::filesystem::path runtime_dir() {
  const char* xdg = std::getenv("XDG_RUNTIME_DIR");
  if (xdg != nullptr && xdg[0] == '/')
    return std::filesystem::path(xdg) / "cobot-guard";
  return "/tmp/cobot-guard-" + std::to_string(::getuid());
}

}  // namespace cobot_guard
