#pragma once
/// Reading the fuzzers' inputs (fuzz_joint_state, fuzz_wrench): one value at a time, either 8
/// raw bytes (a double of any bits: NaN, infinities, subnormals) or 2 bytes mapped linearly
/// onto [lo, hi] (values a sensor could plausibly send, so that the checks past the finite-ness
/// test are reached too).

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace cobot_guard::fuzz {

/// The value at d[at]: `raw` 8 bytes, else 2 bytes onto [lo, hi]; advances `at`. False, with
/// `out` and `at` untouched, when fewer bytes are left.
inline bool take_value(const std::uint8_t* d, std::size_t n, std::size_t& at, bool raw, double lo,
                       double hi, double& out) noexcept {
  if (raw) {
    if (at + 8 > n)
      return false;
    std::memcpy(&out, d + at, 8);
    at += 8;
    return true;
  }
  if (at + 2 > n)
    return false;
  std::uint16_t u;
  std::memcpy(&u, d + at, 2);
  at += 2;
  out = lo + (hi - lo) * static_cast<double>(u) / 65535.0;
  return true;
}

}  // namespace cobot_guard::fuzz
