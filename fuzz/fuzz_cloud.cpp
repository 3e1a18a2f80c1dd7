// libFuzzer target (issue 17, a first one): the PointCloud2 layout check, the decoder, the
// reference background check and the depth image of the unseen-space evidence on arbitrary
// clouds, under ASan and UBSan (scripts/fuzz.sh).
// Input: a 12-byte header, up to 8 field descriptors of 10 bytes, then the data bytes:
//   [0..1] width, [2..3] height, [4..5] point_step (u16 LE), [6..9] row_step (u32 LE),
//   [10] is_bigendian, [11] field count (mod 9);
//   each field: [0] name (0 x, 1 y, 2 z, 3 label, else "f"), [1..4] offset (u32 LE),
//   [5] datatype, [6..9] count (u32 LE).
// The background is a 16 x 12 sensor looking straight down at a floor 2 m below.

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "perception/background.hpp"
#include "perception/cloud_decode.hpp"
#include "perception/cloud_layout.hpp"

namespace cg = cobot_guard;

namespace {

std::uint32_t u32(const std::uint8_t* p) {
  std::uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}
std::uint16_t u16(const std::uint8_t* p) {
  std::uint16_t v;
  std::memcpy(&v, p, 2);
  return v;
}

const cg::BackgroundModel& background() {
  static const cg::BackgroundModel m = [] {
    cg::BackgroundSensor s;
    s.X_WS.translation() = Eigen::Vector3d(0.0, 0.0, 2.0);
    s.X_WS.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
    s.width_px = 16;
    s.height_px = 12;
    s.fov_horizontal_deg = 80.0;
    s.fov_vertical_deg = 60.0;
    s.range_min_m = 0.3;
    s.range_max_m = 6.0;
    s.volume_min_W = Eigen::Vector3d(-3, -3, 0);
    s.volume_max_W = Eigen::Vector3d(3, 3, 2.5);
    return cg::make_background(s, cg::BackgroundScene{}, cg::BackgroundParams{0.03, 0.05});
  }();
  return m;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* d, std::size_t n) {
  if (n < 12)
    return 0;
  cg::PointCloudSample c;
  c.width = u16(d);
  c.height = u16(d + 2);
  c.point_step = u16(d + 4);
  c.row_step = u32(d + 6);
  c.is_bigendian = d[10] & 1;
  const std::size_t fields = d[11] % 9;
  std::size_t at = 12;
  static const char* const kNames[] = {"x", "y", "z", "label", "f"};
  for (std::size_t i = 0; i < fields && at + 10 <= n; ++i, at += 10) {
    cg::CloudField f;
    f.name = kNames[d[at] < 4 ? d[at] : 4];
    f.offset = u32(d + at + 1);
    f.datatype = d[at + 5];
    f.count = u32(d + at + 6);
    c.fields.push_back(f);
  }
  c.data.assign(d + at, d + n);
  const cg::CloudLayoutCheck layout = cg::check_cloud_layout(c);
  if (!layout.ok)
    return 0;
  static cg::DecodedCloud decoded = [] {
    cg::DecodedCloud x;
    x.p_S.reserve(1 << 16);
    x.label.reserve(1 << 16);
    return x;
  }();
  (void)cg::decode_cloud(c, layout.layout, 0.6, decoded);
  std::vector<std::uint16_t> tiles(background().tile_expected.size());
  (void)cg::check_background(background(), c, layout.layout, tiles);
  // The depth image the unseen-space evidence reads (issue 15), any cloud, any layout.
  static std::vector<float> z(16 * 12);
  (void)cg::depth_image(background(), c, layout.layout, z);
  return 0;
}
