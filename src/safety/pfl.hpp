#pragma once
/// Power-and-force limiting, ISO/TS 15066 Annex A (transient contact). Pure.
///
///   m_R = M/2 + m_L                       effective robot mass (ISO formula)
///   mu = (1/m_H + 1/m_R)^-1               reduced mass
///   v_rel,max = F_max / sqrt(mu k)        from the body region's transient force limit
///   v_rel,max = p_max A / sqrt(mu k)      from a pressure limit over a contact area
///
/// A region where transient contact is not permitted (the head) allows v_rel,max = 0.

#include <optional>

#include "safety/safety_params.hpp"

namespace cobot_guard {

/// ISO/TS 15066 A.3: m_R = M/2 + m_L [kg] (M: mass of the moving parts, m_L: payload).
[[nodiscard]] double iso_effective_mass(double moving_mass_kg, double payload_kg) noexcept;

/// mu = (1/m_H + 1/m_R)^-1 [kg]; m_H for m_R = +inf (a robot point that cannot move along the
/// contact direction); 0 for other non-positive or non-finite inputs.
[[nodiscard]] double reduced_mass(double human_kg, double robot_kg) noexcept;

/// v_rel,max [m/s] for a transient contact of a robot of effective mass m_R with `region`;
/// 0 where transient contact is not permitted or an input is not positive and finite.
[[nodiscard]] double max_relative_speed(const BodyRegion& region, double robot_mass_kg) noexcept;

/// The pressure form: v_rel,max = p_max A / sqrt(mu k) [m/s], p_max [N/m^2], A [m^2].
[[nodiscard]] double max_relative_speed_pressure(const BodyRegion& region, double robot_mass_kg,
                                                 double pressure_max_n_per_m2,
                                                 double area_m2) noexcept;

/// v_rel,max of a region for the cell: the force form, and where both the region has a pressure
/// limit and the cell a tool contact area, the smaller of it and the pressure form [m/s].
[[nodiscard]] double permitted_contact_speed(const BodyRegion& region, double robot_mass_kg,
                                             const std::optional<double>& contact_area_m2) noexcept;

/// Lucci et al.: the relative contact speed is the robot's plus the human's towards it, so the
/// robot's own may be v_rel,max less the human's (a person moving away earns nothing):
/// max(0, v_rel,max - max(0, v_H)) [m/s]. v_H NaN: 0 (nothing known, no contact). v_H is an
/// approach speed (negative: moving away), not SsmInputs' "ISO constants" sentinel: a caller
/// with no measurement passes the ISO 13855 speed.
[[nodiscard]] double allowed_robot_speed(double v_rel_max_m_per_s,
                                         double v_H_measured_m_per_s) noexcept;

/// Region id for an unlabelled point at `height_above_floor_m`: the rule's band, or 0 (unknown,
/// treated as the most restrictive region) when there is none.
[[nodiscard]] std::uint8_t unlabelled_region(const UnlabelledRegionRule& rule,
                                             double height_above_floor_m) noexcept;

/// Region id for unlabelled points spanning heights [low_m, high_m] above the floor (a voxel):
/// the region of the bands that interval touches if they all name the same one, else 0 (a
/// voxel across a band boundary may hold either: unknown, the most restrictive).
[[nodiscard]] std::uint8_t unlabelled_region(const UnlabelledRegionRule& rule, double low_m,
                                             double high_m) noexcept;

}  // namespace cobot_guard
