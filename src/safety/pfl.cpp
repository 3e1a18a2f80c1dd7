#include "safety/pfl.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cobot_guard {

namespace {
bool positive(double v) noexcept {
  return std::isfinite(v) && v > 0.0;
}
}  // namespace

double iso_effective_mass(double moving_mass_kg, double payload_kg) noexcept {
  return 0.5 * moving_mass_kg + payload_kg;
}

double reduced_mass(double human_kg, double robot_kg) noexcept {
  // A robot point that cannot move along the contact direction has infinite reflected mass:
  // the person meets an immovable body, mu = m_H.
  if (positive(human_kg) && robot_kg == std::numeric_limits<double>::infinity())
    return human_kg;
  if (!positive(human_kg) || !positive(robot_kg))
    return 0.0;
  return 1.0 / (1.0 / human_kg + 1.0 / robot_kg);
}

double max_relative_speed(const BodyRegion& region, double robot_mass_kg) noexcept {
  if (!region.transient_force_n)
    return 0.0;  // head: no transient contact
  const double mu = reduced_mass(region.effective_mass_kg, robot_mass_kg);
  const double k = region.spring_constant_n_per_m;
  if (!positive(mu) || !positive(k) || !positive(*region.transient_force_n))
    return 0.0;
  return *region.transient_force_n / std::sqrt(mu * k);
}

double max_relative_speed_pressure(const BodyRegion& region, double robot_mass_kg,
                                   double pressure_max_n_per_m2, double area_m2) noexcept {
  if (!region.transient_force_n)
    return 0.0;
  const double mu = reduced_mass(region.effective_mass_kg, robot_mass_kg);
  const double k = region.spring_constant_n_per_m;
  if (!positive(mu) || !positive(k) || !positive(pressure_max_n_per_m2) || !positive(area_m2)) {
    return 0.0;
  }
  return pressure_max_n_per_m2 * area_m2 / std::sqrt(mu * k);
}

double permitted_contact_speed(const BodyRegion& region, double robot_mass_kg,
                               const std::optional<double>& contact_area_m2) noexcept {
  const double by_force = max_relative_speed(region, robot_mass_kg);
  if (!region.transient_pressure_n_per_m2 || !contact_area_m2)
    return by_force;
  return std::min(
      by_force, max_relative_speed_pressure(region, robot_mass_kg,
                                            *region.transient_pressure_n_per_m2, *contact_area_m2));
}

double allowed_robot_speed(double v_rel_max, double v_H) noexcept {
  if (std::isnan(v_H))
    return 0.0;  // no speed to subtract: no contact
  return std::max(0.0, v_rel_max - std::max(0.0, v_H));
}

std::uint8_t unlabelled_region(const UnlabelledRegionRule& rule,
                               double height_above_floor_m) noexcept {
  if (!std::isfinite(height_above_floor_m))
    return 0;
  for (const UnlabelledRegionRule::Band& b : rule.bands) {
    if (height_above_floor_m < b.below_m)
      return b.region;
  }
  return 0;
}

std::uint8_t unlabelled_region(const UnlabelledRegionRule& rule, double low_m,
                               double high_m) noexcept {
  if (!(low_m <= high_m))
    return 0;  // NaN, or an empty interval
  const std::uint8_t r = unlabelled_region(rule, low_m);
  if (r == 0 || high_m >= rule.bands.back().below_m)
    return 0;
  double from_m = -std::numeric_limits<double>::infinity();
  for (const UnlabelledRegionRule::Band& b : rule.bands) {
    // Band [from_m, b.below_m) touched by [low_m, high_m] and naming another region: unknown.
    if (low_m < b.below_m && high_m >= from_m && b.region != r)
      return 0;
    from_m = b.below_m;
  }
  return r;
}

}  // namespace cobot_guard
