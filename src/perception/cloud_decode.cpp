#include "perception/cloud_decode.hpp"

#include <bit>
#include <cmath>
#include <cstring>

namespace cobot_guard {

CloudDecodeCheck decode_cloud(const PointCloudSample& cloud, const CloudLayout& layout,
                              double max_non_finite_fraction, DecodedCloud& out) noexcept {
  CloudDecodeCheck c;
  out.p_S.clear();
  out.label.clear();
  out.non_finite = 0;
  out.has_label = layout.label_offset >= 0;
  out.total = std::size_t{cloud.width} * cloud.height;
  if (out.total > out.p_S.capacity() || out.total > out.label.capacity()) {
    c.error = "more points than the configured maximum (perception.max_points)";
    return c;
  }
  const bool swap = cloud.is_bigendian != (std::endian::native == std::endian::big);
  const std::uint8_t* data = cloud.data.data();
  for (std::uint32_t row = 0; row < cloud.height; ++row) {
    const std::uint8_t* p = data + std::size_t{row} * cloud.row_step;
    for (std::uint32_t col = 0; col < cloud.width; ++col, p += cloud.point_step) {
      const float x = read_float32(p + layout.x_offset, swap);
      const float y = read_float32(p + layout.y_offset, swap);
      const float z = read_float32(p + layout.z_offset, swap);
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
        ++out.non_finite;
        continue;
      }
      out.p_S.emplace_back(x, y, z);
      out.label.push_back(out.has_label ? p[layout.label_offset] : std::uint8_t{0});
    }
  }
  if (out.total > 0 && static_cast<double>(out.non_finite) >
                           max_non_finite_fraction * static_cast<double>(out.total)) {
    c.error = "too many non-finite points (more than perception.max_non_finite_fraction)";
    return c;
  }
  c.ok = true;
  return c;
}

}  // namespace cobot_guard
