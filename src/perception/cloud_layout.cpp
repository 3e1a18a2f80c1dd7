#include "perception/cloud_layout.hpp"

namespace cobot_guard {

namespace {

CloudLayoutCheck fail(const char* error) noexcept {
  CloudLayoutCheck c;
  c.error = error;
  return c;
}

}  // namespace

CloudLayoutCheck check_cloud_layout(const PointCloudSample& cloud) noexcept {
  const CloudField* fx = nullptr;
  const CloudField* fy = nullptr;
  const CloudField* fz = nullptr;
  const CloudField* fl = nullptr;
  for (const CloudField& f : cloud.fields) {
    if (f.name == "x")
      fx = &f;
    if (f.name == "y")
      fy = &f;
    if (f.name == "z")
      fz = &f;
    if (f.name == "label")
      fl = &f;
  }
  if (fx == nullptr || fy == nullptr || fz == nullptr)
    return fail("x, y or z field missing");
  for (const CloudField* f : {fx, fy, fz}) {
    if (f->datatype != static_cast<std::uint8_t>(CloudType::kFloat32) || f->count != 1) {
      return fail("x, y and z must be single FLOAT32 fields");
    }
    if (static_cast<std::uint64_t>(f->offset) + 4 > cloud.point_step) {
      return fail("a coordinate field lies outside point_step");
    }
  }
  if (fl != nullptr && (fl->datatype != static_cast<std::uint8_t>(CloudType::kUint8) ||
                        fl->count != 1 || fl->offset + std::uint64_t{1} > cloud.point_step)) {
    return fail("label field must be a single UINT8 inside point_step");
  }
  const std::uint64_t row_bytes = std::uint64_t{cloud.width} * cloud.point_step;
  if (cloud.row_step < row_bytes)
    return fail("row_step smaller than width * point_step");
  if (std::uint64_t{cloud.row_step} * cloud.height != cloud.data.size()) {
    return fail("data size differs from row_step * height");
  }
  CloudLayoutCheck c;
  c.ok = true;
  c.layout.x_offset = fx->offset;
  c.layout.y_offset = fy->offset;
  c.layout.z_offset = fz->offset;
  c.layout.label_offset = fl != nullptr ? static_cast<std::int64_t>(fl->offset) : -1;
  return c;
}

}  // namespace cobot_guard
