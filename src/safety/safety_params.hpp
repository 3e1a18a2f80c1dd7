#pragma once
/// Safety parameters of a cell: ISO/TS 15066 terms, the body-region table and the input
/// timeouts. Filled by config from the cell YAML; every field is required there (no silent
/// defaults for a safety parameter).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace cobot_guard {

/// One ISO/TS 15066 Annex A body region (Tables A.2 and A.3).
struct BodyRegion {
  std::uint8_t id = 0;  ///< 1..12 as in ../shared/reference/iso_ts_15066.md
  std::string name;
  double quasi_static_force_n = 0.0;
  std::optional<double> transient_force_n;  ///< empty: transient contact not permitted (head)
  double effective_mass_kg = 0.0;           ///< m_H
  double spring_constant_n_per_m = 0.0;     ///< k (the YAML gives N/mm)
  /// Transient pressure limit [N/m^2] (the YAML gives N/cm^2); empty: force limit only.
  std::optional<double> transient_pressure_n_per_m2;
};

/// Robot stopping behaviour, ISO 10218-1 Annex B style.
struct StoppingModel {
  enum class Kind { kConstantDeceleration, kTable };
  Kind kind = Kind::kConstantDeceleration;
  double deceleration_m_per_s2 = 0.0;       ///< kConstantDeceleration: braking at the tool
  double delay_s = 0.0;                     ///< kConstantDeceleration: time before braking starts
  std::vector<double> speed_m_per_s;        ///< kTable: increasing speeds
  std::vector<double> stopping_time_s;      ///< kTable: T_s at each speed
  std::vector<double> stopping_distance_m;  ///< kTable: S_s at each speed
};

/// Where v_H comes from: the ISO 13855 constants, or measured by tracking the human points
/// (perception/human_speed.hpp), never below human_speed_floor_m_per_s, with the constants
/// whenever the measurement is unknown.
enum class HumanSpeedSource { kIso13855, kMeasured };

/// Tracking settings (perception/human_speed.hpp), used with HumanSpeedSource::kMeasured.
struct HumanSpeedTracking {
  std::size_t window_frames = 0;  ///< frames in the least-squares fit, [3, 64]
  double confidence_k = 0.0;      ///< standard errors added to the fitted speed
  double max_gap_s = 0.0;         ///< frames further apart end the estimate
};

/// ISO/TS 15066 5.5.4 speed-and-separation terms.
struct SsmParams {
  HumanSpeedSource human_speed_source = HumanSpeedSource::kIso13855;
  HumanSpeedTracking tracking;
  double human_speed_m_per_s = 0.0;        ///< v_H far (ISO 13855: 1.6)
  double human_speed_close_m_per_s = 0.0;  ///< v_H when S_p < close_distance_m (ISO 13855: 2.0)
  double close_distance_m = 0.0;           ///< threshold for the close speed (ISO 13855: 0.5)
  double human_speed_floor_m_per_s = 0.0;  ///< lowest v_H a measured speed may give
  double reaction_time_s = 0.0;            ///< T_r without the monitor's own measured latency
  double intrusion_distance_m = 0.0;       ///< C
  double human_uncertainty_m = 0.0;        ///< Z_d
  double robot_uncertainty_m = 0.0;        ///< Z_r
  /// The robot's (safety-rated) tool speed limit: the stopping time is taken at this speed
  /// whenever the tool's nominal speed cannot be measured (robot at or near standstill).
  double max_tool_speed_m_per_s = 0.0;
  StoppingModel stopping;

  /// The larger of the two ISO 13855 speeds (2.0 m/s): wherever the close-distance rule cannot
  /// pick one (a reaction lag on top of S_p, PFL's human share while a measurement is unknown).
  [[nodiscard]] double iso_human_speed_max_m_per_s() const noexcept {
    return human_speed_m_per_s > human_speed_close_m_per_s ? human_speed_m_per_s
                                                           : human_speed_close_m_per_s;
  }
};

/// How old an input may be before the monitor stops [s], on CLOCK_MONOTONIC. An input's age is
/// the larger of its time since reception and its header stamp's age on the clock the stamps
/// are on (CLOCK_REALTIME live, /clock in simulated time) plus clock_offset_max_s.
struct InputTimeouts {
  double joint_state_s = 0.0;
  double human_points_s = 0.0;
  /// How far the publishers' clocks (camera pipeline, robot driver) may be from the monitor's:
  /// a stamp's age counts this much more, and a stamp further ahead is a fault.
  double clock_offset_max_s = 0.0;
};

/// Leaving a protective stop (hysteresis).
struct ResumeParams {
  double hold_s = 0.0;    ///< separation must stay restored this long
  double margin_m = 0.0;  ///< restored means D >= S_p(0) + margin
};

/// How the cell collaborates: speed-and-separation only, SSM combined with power-and-force
/// limiting (Lucci et al.), or power-and-force limiting alone.
enum class Collaboration { kSsm, kSsmPfl, kPfl };

/// Which robot mass enters v_rel,max.
enum class PflRobotMass { kReflected, kIso };

/// Body region of a point the cloud did not label.
struct UnlabelledRegionRule {
  /// Height band above the floor [m] and the region assumed below it.
  struct Band {
    double below_m = 0.0;
    std::uint8_t region = 0;
  };
  /// Empty: the most restrictive region (no transient contact: the head). Otherwise the first
  /// band whose `below_m` exceeds the point's height; above every band: most restrictive.
  std::vector<Band> bands;
};

/// Clamping (issue 13 item 7), for cells that permit contact: a body part against a fixed
/// object cannot recoil, so only the quasi-static limits hold there (the monitor permits no
/// contact there at all).
struct ClampingParams {
  bool configured = false;  ///< read (required when collaboration is not ssm)
  /// Human voxels within this distance of the scene (floor, boxes) permit no contact [m].
  double distance_m = 0.0;
};

struct SafetyParams {
  Collaboration collaboration = Collaboration::kSsm;
  ClampingParams clamping;
  /// Contact area of the tool's most exposed edge [m^2] (YAML: cm^2); with a region's pressure
  /// limit, v_rel,max is the smaller of the force and the pressure forms. Empty: force only.
  std::optional<double> tool_contact_area_m2;
  UnlabelledRegionRule unlabelled;
  PflRobotMass pfl_robot_mass = PflRobotMass::kReflected;
  InputTimeouts timeouts;
  ResumeParams resume;
  SsmParams ssm;
  std::vector<BodyRegion> body_regions;
  /// The cell's named deviations from the standard in effect, one line each (parameter, how
  /// it falls short, the cell's reason): reported in the status and by check-config.
  std::vector<std::string> deviations;
};

}  // namespace cobot_guard
