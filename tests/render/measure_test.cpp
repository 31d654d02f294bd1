// The measuring code: ground truth from a radiance function, relative RMSE and PSNR, the median,
// and the plain latlong caster against the double-precision reference.
#include "engine/render/measure.hpp"
#include "tests/render/render_test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace occ {
namespace {

TEST(Measure, GroundTruthAveragesAStratifiedGrid) {
  const Camera cam{30, 10, 70};
  // Constant radiance: every pixel that value, exactly.
  const GroundTruth flat =
      groundTruth([](const Vec3d&) { return glm::vec3(0.5f, 1.0f, 2.0f); }, cam, 8, 6);
  ASSERT_EQ(flat.frame.rgb.size(), 8u * 6u * 3u);
  for (std::size_t k = 0; k < flat.frame.rgb.size(); k += 3) {
    EXPECT_EQ(flat.frame.rgb[k], 0.5f);
    EXPECT_EQ(flat.frame.rgb[k + 2], 2.0f);
  }
  ASSERT_EQ(flat.shown.size(), flat.frame.rgb.size());
  // One ray a side: exactly the pixel centre's ray; two a side: the mean of the four quarters'.
  const RadianceFn up = [](const Vec3d& d) { return glm::vec3(float(d.y), float(d.x), 0.0f); };
  const GroundTruth one = groundTruth(up, cam, 8, 6, 1), two = groundTruth(up, cam, 8, 6, 2);
  const Vec3d c = pixelRay(cam, 8, 6, 3.5, 2.5);
  EXPECT_FLOAT_EQ(one.frame.pixel(3, 2)[0], float(c.y));
  double y = 0;
  for (double dy : {0.25, 0.75})
    for (double dx : {0.25, 0.75}) y += pixelRay(cam, 8, 6, 3 + dx, 2 + dy).y / 4;
  EXPECT_FLOAT_EQ(two.frame.pixel(3, 2)[0], float(y));
}

TEST(Measure, RelativeRmseAndPsnr) {
  const GroundTruth t =
      groundTruth([](const Vec3d&) { return glm::vec3(0.2f, 0.3f, 0.4f); }, Camera{}, 4, 4);
  ErrorMeter same;
  same.add(t.frame, t);
  EXPECT_EQ(same.relativeRmse(), 0.0);
  EXPECT_EQ(same.psnr(), 99.0);
  Frame brighter = t.frame;
  for (float& v : brighter.rgb) v *= 1.1f;
  ErrorMeter e;
  e.add(brighter, t);
  EXPECT_NEAR(e.relativeRmse(), 0.1, 1e-6);
  EXPECT_GT(e.psnr(), 20.0);
  EXPECT_LT(e.psnr(), 99.0);
  // Summed over views: the same error twice is the same relative RMSE.
  e.add(brighter, t);
  EXPECT_NEAR(e.relativeRmse(), 0.1, 1e-6);
  Frame small;
  small.width = 2, small.height = 2;
  small.rgb.assign(12, 0.0f);
  EXPECT_THROW(e.add(small, t), std::invalid_argument);
}

TEST(Measure, Median) {
  EXPECT_EQ(median({}), 0.0);
  EXPECT_EQ(median({3.0}), 3.0);
  EXPECT_EQ(median({5.0, 1.0, 3.0}), 3.0);
  EXPECT_EQ(median({4.0, 1.0, 3.0, 2.0}), 2.5);
}

TEST(Measure, PlainLatLongCasterAgreesWithTheReference) {
  const EnvMap m = testing::analyticMap(LayoutKind::LatLong, kTwoPi / 256);
  const auto rm = RenderMap::prepare(m);
  const PlainLatLongCaster plain(m, 2);
  EXPECT_EQ(plain.width(), 256);
  for (const Camera cam : {Camera{0, 0, 90}, Camera{170, 40, 60}, Camera{-100, -70, 120}}) {
    Frame f;
    f.width = 64, f.height = 48;
    plain.render(cam, f);
    const Frame ref = testing::referenceRender(*rm, cam, 64, 48);
    EXPECT_LT(testing::maxRelDiff(f, ref), 2e-3) << cam.yaw;
  }
  EXPECT_THROW(PlainLatLongCaster(testing::analyticMap(LayoutKind::Cross, 0.1)),
               std::invalid_argument);
}

}  // namespace
}  // namespace occ
