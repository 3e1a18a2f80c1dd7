#pragma once
/// PointCloud2 decoding for any valid field layout: offsets, point_step, row_step (row
/// padding), organized or not, either endianness, optional uint8 `label`. Writes into
/// caller-owned buffers sized at configure time; allocates nothing while they suffice.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/types.hpp"
#include "perception/cloud_layout.hpp"

namespace cobot_guard {

/// Decoded points in the sensor frame S.
struct DecodedCloud {
  std::vector<Eigen::Vector3f> p_S;  ///< finite points only [m]
  std::vector<std::uint8_t> label;   ///< body-region id per point, 0 when there is no label
  std::size_t total = 0;             ///< points in the message
  std::size_t non_finite = 0;        ///< points dropped for NaN or infinite coordinates
  bool has_label = false;
};

struct CloudDecodeCheck {
  bool ok = false;
  const char* error = "";
};

/// Decodes `cloud` (already accepted by check_cloud_layout). Rejects the cloud when more than
/// `max_non_finite_fraction` of its points are not finite (a sensor that sees nothing there
/// reports NaN; a mostly-NaN cloud is a blind sensor, not an empty room), or when it has more
/// points than `out`'s reserved capacity.
[[nodiscard]] CloudDecodeCheck decode_cloud(const PointCloudSample& cloud,
                                            const CloudLayout& layout,
                                            double max_non_finite_fraction,
                                            DecodedCloud& out) noexcept;

}  // namespace cobot_guard
