// PointCloud2 structural check: sizes must add up and x, y, z must be FLOAT32.

#include <gtest/gtest.h>

#include "perception/cloud_layout.hpp"

namespace cg = cobot_guard;

namespace {

/// An organized cloud of width x height points: x, y, z float32 then a uint8 label, 16 bytes
/// per point, rows padded by `row_padding` bytes.
cg::PointCloudSample cloud(std::uint32_t width, std::uint32_t height, std::uint32_t row_padding) {
  cg::PointCloudSample c;
  c.width = width;
  c.height = height;
  c.point_step = 16;
  c.row_step = width * 16 + row_padding;
  c.fields = {{"x", 0, 7, 1}, {"y", 4, 7, 1}, {"z", 8, 7, 1}, {"label", 12, 2, 1}};
  c.data.resize(std::size_t{c.row_step} * height);
  return c;
}

}  // namespace

TEST(CloudLayout, ValidOrganizedCloudWithPaddingAndLabel) {
  const auto check = cg::check_cloud_layout(cloud(160, 120, 8));
  ASSERT_TRUE(check.ok) << check.error;
  EXPECT_EQ(check.layout.x_offset, 0u);
  EXPECT_EQ(check.layout.z_offset, 8u);
  EXPECT_EQ(check.layout.label_offset, 12);
}

TEST(CloudLayout, NoLabelFieldMeansNoLabel) {
  cg::PointCloudSample c = cloud(4, 2, 0);
  c.fields.pop_back();
  const auto check = cg::check_cloud_layout(c);
  ASSERT_TRUE(check.ok);
  EXPECT_EQ(check.layout.label_offset, -1);  // a bug once made this 4294967295
}

TEST(CloudLayout, EmptyCloudIsValid) {
  // A sensor that sees no one publishes an empty cloud: that is data, not a fault.
  EXPECT_TRUE(cg::check_cloud_layout(cloud(0, 1, 0)).ok);
}

TEST(CloudLayout, EachInconsistencyIsNamed) {
  struct Case {
    const char* name;
    std::function<void(cg::PointCloudSample&)> mutate;
    const char* error;
  };
  const Case cases[] = {
      {"data one byte short", [](auto& c) { c.data.pop_back(); },
       "data size differs from row_step * height"},
      {"row_step too small", [](auto& c) { c.row_step = c.width * c.point_step - 1; },
       "row_step smaller than width * point_step"},
      {"no z", [](auto& c) { c.fields.erase(c.fields.begin() + 2); }, "x, y or z field missing"},
      {"float64 x", [](auto& c) { c.fields[0].datatype = 8; },
       "x, y and z must be single FLOAT32 fields"},
      {"z beyond the point", [](auto& c) { c.fields[2].offset = 14; },
       "a coordinate field lies outside point_step"},
      {"label of uint16", [](auto& c) { c.fields[3].datatype = 4; },
       "label field must be a single UINT8 inside point_step"},
      {"height overflow", [](auto& c) { c.height = 0xFFFFFFFFu; },
       "data size differs from row_step * height"},
  };
  for (const Case& c : cases) {
    cg::PointCloudSample s = cloud(4, 3, 0);
    c.mutate(s);
    const auto check = cg::check_cloud_layout(s);
    EXPECT_FALSE(check.ok) << c.name;
    EXPECT_STREQ(check.error, c.error) << c.name;
  }
}
