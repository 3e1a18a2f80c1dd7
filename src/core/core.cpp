#include <time.h>

#include "core/clock.hpp"
#include "core/types.hpp"

namespace cobot_guard {

namespace {
std::int64_t read_clock(clockid_t id) noexcept {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
}
}  // namespace

std::int64_t steady_now_ns() noexcept {
  return read_clock(CLOCK_MONOTONIC);
}
std::int64_t wall_now_ns() noexcept {
  return read_clock(CLOCK_REALTIME);
}

const char* mode_name(Mode mode) noexcept {
  switch (mode) {
    case Mode::kNormal:
      return "normal";
    case Mode::kReduced:
      return "reduced";
    case Mode::kProtectiveStop:
      return "protective_stop";
    case Mode::kFaultStop:
      return "fault_stop";
    case Mode::kHandGuiding:
      return "hand_guiding";
  }
  return "fault_stop";
}

}  // namespace cobot_guard
