#pragma once
/// The last joint states with their header stamps, to place the robot where it was when a
/// sensor frame was taken (the self-filter works at the cloud's stamp, not at the newest joint
/// state). Fixed capacity, no allocation after construction.

#include <array>
#include <cstdint>
#include <span>

#include "core/types.hpp"

namespace cobot_guard {

class JointHistory {
 public:
  static constexpr std::size_t kCapacity = 256;  ///< 0.5 s of a 500 Hz driver

  /// Appends a valid joint state (stamps must not decrease; an older one is ignored).
  void push(std::int64_t stamp_ns, std::span<const double> q) noexcept;
  void clear() noexcept { count_ = 0; }
  [[nodiscard]] std::size_t size() const noexcept { return count_; }

  /// Joint positions at stamp_ns, linear between the two states around it; before the oldest
  /// or after the newest state, that state (no extrapolation). Returns false when empty.
  [[nodiscard]] bool at(std::int64_t stamp_ns, std::span<double> q) const noexcept;

 private:
  struct Entry {
    std::int64_t stamp_ns = 0;
    std::array<double, kMaxJoints> q{};
  };
  [[nodiscard]] const Entry& nth(std::size_t i) const noexcept;  ///< 0 oldest
  std::array<Entry, kCapacity> ring_{};
  std::size_t next_ = 0;
  std::size_t count_ = 0;
  std::size_t n_ = 0;  ///< joints per entry
};

}  // namespace cobot_guard
