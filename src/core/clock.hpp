#pragma once
/// Time sources. Every timeout in cobot-guard runs on CLOCK_MONOTONIC (steady_now_ns); the wall
/// clock (wall_now_ns) is used only for message stamps.

#include <cstdint>

namespace cobot_guard {

/// CLOCK_MONOTONIC now [ns]. Never steps backwards; used for every timeout.
std::int64_t steady_now_ns() noexcept;

/// CLOCK_REALTIME now [ns since the Unix epoch]; used only to stamp outgoing messages.
std::int64_t wall_now_ns() noexcept;

inline constexpr std::int64_t kNsPerS = 1'000'000'000;

/// Seconds to nanoseconds, rounded to the nearest nanosecond.
inline constexpr std::int64_t seconds_to_ns(double s) noexcept {
  return static_cast<std::int64_t>(s * 1e9 + (s >= 0 ? 0.5 : -0.5));
}

}  // namespace cobot_guard
