#include "app/json_out.hpp"

#include <array>

#include <cmath>

namespace cobot_guard::app {

using nlohmann::json;

json number(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

json matrix_rows(const Eigen::Matrix4d& m) {
  json rows = json::array();
  for (int r = 0; r < 4; ++r) {
    json row = json::array();
    for (int c = 0; c < 4; ++c)
      row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}

namespace {

json vec(const Eigen::Vector3d& v) {
  return json::array({v.x(), v.y(), v.z()});
}

json pose(const Eigen::Isometry3d& X) {
  const Eigen::Vector3d rpy = X.rotation().eulerAngles(2, 1, 0).reverse();
  return {{"xyz_m", vec(X.translation())},
          {"rpy_deg", vec(rpy * 180.0 / M_PI)},
          {"matrix", matrix_rows(X.matrix())}};
}

json stopping(const StoppingModel& s) {
  if (s.kind == StoppingModel::Kind::kConstantDeceleration) {
    return {{"model", "constant_deceleration"},
            {"deceleration_m_per_s2", s.deceleration_m_per_s2},
            {"delay_s", s.delay_s}};
  }
  return {{"model", "table"},
          {"speed_m_per_s", s.speed_m_per_s},
          {"stopping_time_s", s.stopping_time_s},
          {"stopping_distance_m", s.stopping_distance_m}};
}

}  // namespace

json to_json(const RobotModel& model) {
  json joints = json::array();
  for (std::size_t i = 0; i < model.dof(); ++i) {
    const JointModel& j = model.joints[i];
    const LinkModel& l = model.links[i];
    const bool rev = j.type == JointType::kRevolute;
    const std::string u = rev ? "rad" : "m";
    json caps = json::array();
    for (const Capsule& c : l.capsules) {
      caps.push_back({{"a_m", vec(c.p_LA)}, {"b_m", vec(c.p_LB)}, {"radius_m", c.radius_m}});
    }
    const Eigen::Matrix3d& I = l.inertia.I_Com_L;
    joints.push_back({
        {"name", j.name},
        {"type", to_string(j.type)},
        {"a_m", j.a_m},
        {"alpha_deg", j.alpha_rad * 180.0 / M_PI},
        {"d_m", j.d_m},
        {"theta_deg", j.theta_rad * 180.0 / M_PI},
        {"limits",
         {{"position_min_" + u, j.position_min},
          {"position_max_" + u, j.position_max},
          {"velocity_max_" + u + "_per_s", j.velocity_max},
          {"acceleration_max_" + u + "_per_s2", j.acceleration_max}}},
        {"link",
         {{"name", l.name},
          {"mass_kg", l.inertia.mass_kg},
          {"com_m", vec(l.inertia.p_LCom)},
          {"inertia_kg_m2", {I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2)}},
          {"capsules", caps}}},
    });
  }
  return {{"kind", "robot"},
          {"name", model.name},
          {"dh_convention", to_string(model.convention)},
          {"dof", model.dof()},
          {"joints", joints},
          {"tool", pose(model.X_NT)},
          {"payload_kg", model.payload_kg},
          {"gravity_in_base_m_per_s2", vec(model.g_B)}};
}

namespace {
/// The cell's hand-guiding section as read (null when the cell has none), keys as in the YAML.
/// perception.unseen (null unless occluded_space is possibly_occupied).
json unseen(const CellConfig& cell) {
  const PerceptionParams& p = cell.perception;
  if (!p.unseen_possibly_occupied)
    return nullptr;
  static constexpr std::array<const char*, 6> kFaces{"x_min", "x_max", "y_min",
                                                     "y_max", "z_min", "z_max"};
  json faces = json::array();
  for (std::size_t f = 0; f < kFaces.size(); ++f) {
    if (p.open_face[f])
      faces.push_back(kFaces[f]);
  }
  return {{"open_faces", faces},
          {"min_person_volume_m3", p.min_person_volume_m3},
          {"depth_margin_m", p.unseen_depth_margin_m}};
}

json hand_guiding(const HandGuidingConfig& g) {
  if (!g.configured)
    return nullptr;
  const HandGuidingParams& p = g.params;
  json axes = json::array();
  json translation = nullptr, rotation = nullptr;
  static const char* const kAxes[6] = {"x", "y", "z", "rx", "ry", "rz"};
  for (std::size_t i = 0; i < 6; ++i) {
    const AdmittanceAxis& a = p.admittance.axes[i];
    if (!a.enabled)
      continue;
    axes.push_back(kAxes[i]);
    if (i < 3) {
      translation = {{"mass_kg", a.mass},
                     {"damping_n_s_per_m", a.damping},
                     {"stiffness_n_per_m", a.stiffness}};
    } else {
      rotation = {{"inertia_kg_m2", a.mass},
                  {"damping_n_m_s_per_rad", a.damping},
                  {"stiffness_n_m_per_rad", a.stiffness}};
    }
  }
  return {{"control_period_s", p.admittance.dt_s},
          {"wrench_frame", g.wrench_frame},
          {"sensor_pose_in_flange", pose(p.wrench.X_NS)},
          {"tool", {{"mass_kg", p.wrench.tool_mass_kg}, {"com_in_sensor_m", vec(p.wrench.p_SC)}}},
          {"deadband",
           {{"force_n", p.wrench.deadband_force_n}, {"torque_n_m", p.wrench.deadband_torque_n_m}}},
          {"low_pass_cutoff_hz", p.wrench.cutoff_hz},
          {"plausible",
           {{"max_force_n", p.wrench.max_force_n}, {"max_torque_n_m", p.wrench.max_torque_n_m}}},
          {"admittance", {{"translation", translation}, {"rotation", rotation}, {"axes", axes}}},
          {"max_linear_speed_m_per_s", p.max_linear_speed_m_per_s},
          {"max_angular_speed_rad_per_s", p.max_angular_speed_rad_per_s},
          {"timeouts", {{"enable_s", g.enable_timeout_s}, {"wrench_s", g.wrench_timeout_s}}},
          {"operator_zone_radius_m", g.operator_zone_radius_m}};
}
}  // namespace

json to_json(const CellConfig& cell) {
  json sensors = json::array();
  for (const SensorConfig& s : cell.sensors) {
    sensors.push_back({{"name", s.name},
                       {"topic", s.topic},
                       {"pose", pose(s.X_WS)},
                       {"resolution_px", {s.width_px, s.height_px}},
                       {"fov_deg", {s.fov_horizontal_deg, s.fov_vertical_deg}},
                       {"rate_hz", s.rate_hz},
                       {"range_min_m", s.range_min_m},
                       {"range_max_m", s.range_max_m},
                       {"range_noise_m", s.range_noise_m},
                       {"dropout", s.dropout}});
  }
  json boxes = json::array();
  for (const BoxConfig& b : cell.boxes) {
    boxes.push_back({{"name", b.name}, {"center_m", vec(b.center_m)}, {"size_m", vec(b.size_m)}});
  }
  json regions = json::array();
  for (const BodyRegion& r : cell.safety.body_regions) {
    regions.push_back({{"id", r.id},
                       {"name", r.name},
                       {"quasi_static_force_n", r.quasi_static_force_n},
                       {"transient_force_n",
                        r.transient_force_n ? json(*r.transient_force_n) : json("not_permitted")},
                       {"effective_mass_kg", r.effective_mass_kg},
                       {"spring_constant_n_per_mm", r.spring_constant_n_per_m / 1000.0}});
  }
  const SsmParams& s = cell.safety.ssm;
  return {{"kind", "cell"},
          {"name", cell.name},
          {"warnings", cell.warnings},
          {"robot",
           {{"model_file", cell.robot_file.string()},
            {"base_pose", pose(cell.X_WB)},
            {"model", to_json(cell.robot)}}},
          {"sensors", sensors},
          {"scene", {{"floor_z_m", cell.floor_z_m}, {"boxes", boxes}}},
          {"safety",
           {{"collaboration", cell.safety.collaboration == Collaboration::kSsm      ? "ssm"
                              : cell.safety.collaboration == Collaboration::kSsmPfl ? "ssm_pfl"
                                                                                    : "pfl"},
            {"unlabelled_region",
             [&] {
               if (cell.safety.unlabelled.bands.empty())
                 return json("most_restrictive");
               json bands = json::array();
               for (const auto& b : cell.safety.unlabelled.bands) {
                 bands.push_back({{"below_m", b.below_m}, {"region", b.region}});
               }
               return json{{"height_bands", bands}};
             }()},
            {"pfl_robot_mass",
             cell.safety.pfl_robot_mass == PflRobotMass::kReflected ? "reflected" : "iso"},
            {"resume",
             {{"hold_s", cell.safety.resume.hold_s}, {"margin_m", cell.safety.resume.margin_m}}},
            {"clamping", cell.safety.clamping.configured
                             ? json{{"distance_m", cell.safety.clamping.distance_m}}
                             : json(nullptr)},
            {"timeouts",
             {{"joint_state_s", cell.safety.timeouts.joint_state_s},
              {"human_points_s", cell.safety.timeouts.human_points_s},
              {"clock_offset_max_s", cell.safety.timeouts.clock_offset_max_s}}},
            {"ssm",
             {{"human_speed_source",
               s.human_speed_source == HumanSpeedSource::kMeasured ? "measured" : "iso_13855"},
              {"human_speed_tracking", s.human_speed_source == HumanSpeedSource::kMeasured
                                           ? json{{"window_frames", s.tracking.window_frames},
                                                  {"confidence_k", s.tracking.confidence_k},
                                                  {"max_gap_s", s.tracking.max_gap_s}}
                                           : json(nullptr)},
              {"human_speed_m_per_s", s.human_speed_m_per_s},
              {"human_speed_close_m_per_s", s.human_speed_close_m_per_s},
              {"close_distance_m", s.close_distance_m},
              {"human_speed_floor_m_per_s", s.human_speed_floor_m_per_s},
              {"reaction_time_s", s.reaction_time_s},
              {"intrusion_distance_m", s.intrusion_distance_m},
              {"human_uncertainty_m", s.human_uncertainty_m},
              {"robot_uncertainty_m", s.robot_uncertainty_m},
              {"max_tool_speed_m_per_s", s.max_tool_speed_m_per_s},
              {"stopping", stopping(s.stopping)}}},
            {"body_regions", regions}}},
          {"perception",
           {{"voxel_size_m", cell.perception.voxel_size_m},
            {"self_filter_margin_m", cell.perception.self_filter_margin_m},
            {"scene_margin_m", cell.perception.scene_margin_m},
            {"monitored_volume",
             {{"min_m", vec(cell.perception.monitored_min_W)},
              {"max_m", vec(cell.perception.monitored_max_W)}}},
            {"max_non_finite_fraction", cell.perception.max_non_finite_fraction},
            {"max_points", cell.perception.max_points},
            {"channel_tolerance_m", cell.perception.channel_tolerance_m},
            {"occluded_space", cell.perception.unseen_possibly_occupied ? "possibly_occupied"
                               : cell.perception.occluded_behind_people_occupied
                                   ? "occupied_behind_people"
                                   : "free"},
            {"occlusion_depth_m", cell.perception.occlusion_depth_m},
            {"unseen", unseen(cell)}}},
          {"hand_guiding", hand_guiding(cell.hand_guiding)},
          {"dds",
           {{"domain", cell.dds_domain},
            {"config", cell.dds_config.empty() ? json(nullptr) : json(cell.dds_config.string())}}},
          {"security", cell.security.keystore.empty()
                           ? json(nullptr)
                           : json{{"keystore", cell.security.keystore.string()},
                                  {"create_if_missing", cell.security.create_if_missing}}}};
}

json to_json(const SafetyStatusSample& s) {
  const auto point = [](const std::array<double, 3>& p) {
    return json::array({number(p[0]), number(p[1]), number(p[2])});
  };
  return {{"stamp_ns", s.stamp_ns},
          {"mode", mode_name(s.mode)},
          {"speed_scaling", number(s.speed_scaling)},
          {"min_distance_m", number(s.min_distance_m)},
          {"protective_distance_m", number(s.protective_distance_m)},
          {"measured_speed_margin_m", number(s.measured_speed_margin_m)},
          {"closest_point_robot_m", point(s.closest_point_robot_m)},
          {"closest_point_human_m", point(s.closest_point_human_m)},
          {"limiting_link", s.limiting_link},
          {"limiting_rule", s.limiting_rule},
          {"body_region_id", s.body_region_id},
          {"human_speed_m_per_s", number(s.human_speed_m_per_s)},
          {"robot_speed_m_per_s", number(s.robot_speed_m_per_s)},
          {"v_rel_max_m_per_s", number(s.v_rel_max_m_per_s)},
          {"effective_mass_kg", number(s.effective_mass_kg)},
          {"reflected_mass_kg", number(s.reflected_mass_kg)},
          {"cycle_latency_s", number(s.cycle_latency_s)},
          {"inputs_taken", s.inputs_taken},
          {"fault_reason", s.fault_reason},
          {"warnings", s.warnings},
          {"security", s.security}};
}

json to_json(const JointStateSample& s) {
  const auto list = [](const std::array<double, kMaxJoints>& a, std::size_t n) {
    json out = json::array();
    for (std::size_t i = 0; i < std::min(n, kMaxJoints); ++i)
      out.push_back(number(a[i]));
    return out;
  };
  json names = json::array();
  for (std::size_t i = 0; i < std::min(s.name_count, kMaxJoints); ++i)
    names.push_back(s.name[i]);
  return {{"stamp_ns", s.stamp_ns},
          {"name", names},
          {"position", list(s.position, s.position_count)},
          {"velocity", list(s.velocity, s.velocity_count)},
          {"effort", list(s.effort, s.effort_count)}};
}

json to_json(const PointCloudSample& s) {
  json fields = json::array();
  for (const CloudField& f : s.fields) {
    fields.push_back(
        {{"name", f.name}, {"offset", f.offset}, {"datatype", f.datatype}, {"count", f.count}});
  }
  return {{"stamp_ns", s.stamp_ns},     {"frame_id", s.frame_id}, {"height", s.height},
          {"width", s.width},           {"fields", fields},       {"is_bigendian", s.is_bigendian},
          {"point_step", s.point_step}, {"row_step", s.row_step}, {"data_bytes", s.data.size()},
          {"is_dense", s.is_dense}};
}

json to_json(const WrenchSample& s) {
  return {
      {"stamp_ns", s.stamp_ns},
      {"frame_id", s.frame_id},
      {"force_n", {number(s.force_n[0]), number(s.force_n[1]), number(s.force_n[2])}},
      {"torque_n_m", {number(s.torque_n_m[0]), number(s.torque_n_m[1]), number(s.torque_n_m[2])}}};
}

}  // namespace cobot_guard::app
