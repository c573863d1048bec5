// The colour maps' build-time tables against OpenImageIO's color_map at run time (the
// reference), and viridis against matplotlib's published end points.
#include <gtest/gtest.h>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include "renderer/images/colormap.h"
#include "renderer/images/image.h"

namespace skinray {
namespace {

OIIO::ImageBuf ramp() {
  OIIO::ImageBuf ramp(OIIO::ImageSpec(Colormap::kSize, 1, 1, OIIO::TypeDesc::FLOAT));
  for (int i = 0; i < Colormap::kSize; ++i) {
    const float t = float(i) / float(Colormap::kSize - 1);
    ramp.setpixel(i, 0, &t, 1);
  }
  return ramp;
}

void expect_table(const Colormap& map, const OIIO::ImageBuf& reference, bool srgb) {
  for (int i = 0; i < Colormap::kSize; ++i) {
    float rgb[3];
    reference.getpixel(i, 0, rgb, 3);
    const glm::vec3 expected = srgb ? srgb_to_linear(glm::vec3(rgb[0], rgb[1], rgb[2]))
                                    : glm::vec3(rgb[0], rgb[1], rgb[2]);
    for (int c = 0; c < 3; ++c) ASSERT_EQ(map.table()[i][c], expected[c]) << i << " " << c;
  }
}

TEST(Colormap, ViridisIsOpenImageIOsTable) {
  expect_table(Colormap(), OIIO::ImageBufAlgo::color_map(ramp(), 0, "viridis"), false);
  // matplotlib's ends, #440154 and #fde725, decoded from sRGB.
  EXPECT_NEAR(linear_to_srgb(Colormap()(0.0f).x) * 255.0f, 0x44, 1.0f);
  EXPECT_NEAR(linear_to_srgb(Colormap()(1.0f).y) * 255.0f, 0xe7, 1.0f);
}

TEST(Colormap, DivergingIsOpenImageIOsInterpolationOfTheRdBuKnots) {
  std::vector<float> knots;
  for (unsigned rgb : kRdBuKnots)
    for (int shift : {16, 8, 0}) knots.push_back(float((rgb >> shift) & 0xff) / 255.0f);
  expect_table(Colormap::diverging(),
               OIIO::ImageBufAlgo::color_map(ramp(), 0, int(std::size(kRdBuKnots)), 3, knots),
               true);
  // Near white in the middle, blue below, red above.
  const glm::vec3 low = Colormap::diverging()(0.0f), high = Colormap::diverging()(1.0f);
  EXPECT_GT(low.z, low.x);
  EXPECT_GT(high.x, high.z);
  EXPECT_GT(Colormap::diverging()(0.5f).y, 0.8f);
}

}  // namespace
}  // namespace skinray
