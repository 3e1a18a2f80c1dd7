#pragma once
/// Structural check of a PointCloud2 before anything reads its bytes. The full decoder, filters
/// and map come with the perception pipeline; this check is what the fail-safe stands on.

#include <cstdint>
#include <cstring>

#include "core/types.hpp"

namespace cobot_guard {

/// Byte offsets of the fields the monitor reads; label_offset < 0 when there is no label.
struct CloudLayout {
  std::uint32_t x_offset = 0;
  std::uint32_t y_offset = 0;
  std::uint32_t z_offset = 0;
  std::int64_t label_offset = -1;
};

struct CloudLayoutCheck {
  bool ok = false;
  const char* error = "";  ///< static text naming what does not add up
  CloudLayout layout;
};

/// A FLOAT32 field at `p`, byte-swapped when the cloud's endianness is not the host's.
[[nodiscard]] inline float read_float32(const std::uint8_t* p, bool swap) noexcept {
  std::uint32_t u;
  std::memcpy(&u, p, 4);
  if (swap)
    u = __builtin_bswap32(u);
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

/// Checks that sizes add up (point_step, row_step, width x height, data size) and that x, y, z
/// are FLOAT32 fields (and label, if present, UINT8) inside a point. Allocates nothing.
[[nodiscard]] CloudLayoutCheck check_cloud_layout(const PointCloudSample& cloud) noexcept;

}  // namespace cobot_guard
