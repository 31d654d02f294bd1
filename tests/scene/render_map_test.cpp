// renderMap: a synthetic scene's OCC map agrees with its exact radiance function at texel
// centres (guard band included) for every layout; supersampling averages the documented
// stratified pattern; lights above half's 65504 survive; progress and metadata.
#include "engine/scene/scene.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using occ::Vec3d;

// A small room with a doorway, a window, a lamp of 2e5 and a big sun (so that texel centres of
// a coarse map fall inside it), lit with a directional term: every kind of surface.
constexpr const char* kRoom = R"(
sky:
  sun: {yaw: 0, pitch: 10, diameter: 25, radiance: 100000}
materials:
  brick: {texture: brick, color: [0.6, 0.25, 0.15], color2: 0.8, size: [0.24, 0.075]}
  tiles: {texture: checker, color: 0.9, color2: 0.1, size: 0.3}
  bulb: {emission: 200000}
rooms:
  - id: room
    min: [0, 0, 0]
    max: [4, 2.7, 4]
    walls: brick
    floor: tiles
    openings:
      - {wall: north, type: window, center: 2, width: 2, sill: 0.3, height: 2.2}
      - {wall: east, type: door, center: 2, width: 1}
objects:
  - {type: sphere, center: [3, 2.4, 3], radius: 0.2, material: bulb}
  - {type: box, min: [0.5, 0, 0.5], max: [1.2, 0.8, 1.5], material: tiles}
viewpoints:
  - {name: middle, position: [2, 1.6, 2]}
)";

occ::Scene roomScene() { return occ::parseScene(kRoom, "room.yaml"); }

TEST(RenderMap, TexelCentresEqualTheExactRadianceInEveryLayoutGuardIncluded) {
  const occ::Scene s = roomScene();
  const Vec3d o = s.viewpoints[0].position;
  for (occ::LayoutKind kind : occ::kAllLayouts) {
    const occ::Layout layout = occ::Layout::fromWidth(kind, 48, 3);
    const occ::EnvMap m = occ::renderMap(s, o, layout, 1);
    ASSERT_EQ(m.width(), layout.width());
    ASSERT_EQ(m.height(), layout.height());
    ASSERT_EQ(m.rgb.size(), std::size_t(layout.texelCount()) * 3);
    long mismatches = 0, guardTexels = 0;
    for (int j = 0; j < layout.height(); ++j)
      for (int i = 0; i < layout.width(); ++i) {
        const glm::vec3 want = occ::radiance(s, o, layout.texelDirection(i, j));
        const float* got = m.texel(i, j);
        if (got[0] != want.r || got[1] != want.g || got[2] != want.b) ++mismatches;
        if (layout.inGuard(i, j)) ++guardTexels;
      }
    EXPECT_EQ(mismatches, 0) << occ::layoutName(kind);
    EXPECT_GT(guardTexels, 0) << occ::layoutName(kind);  // the band was rendered too
  }
}

TEST(RenderMap, TheHouseMapAgreesWithItsRadianceAtTexelCentres) {
  const occ::Scene s = occ::loadScene(std::string(OCC_SOURCE_DIR) + "/tours/house/scene.yaml");
  const occ::Viewpoint* hall = occ::findViewpoint(s, "hall");
  ASSERT_NE(hall, nullptr);
  const occ::Layout layout = occ::Layout::fromWidth(occ::LayoutKind::Cross, 96, 4);
  const occ::EnvMap m = occ::renderViewpoint(s, *hall, layout, 1);
  long mismatches = 0;
  for (int j = 0; j < layout.height(); ++j)
    for (int i = 0; i < layout.width(); ++i) {
      const glm::vec3 want = occ::radiance(s, hall->position, layout.texelDirection(i, j));
      const float* got = m.texel(i, j);
      mismatches += got[0] != want.r || got[1] != want.g || got[2] != want.b;
    }
  EXPECT_EQ(mismatches, 0);
  EXPECT_EQ(m.meta.source, s.file + "#hall");
  EXPECT_EQ(m.meta.createdBy, "occ synth");
}

TEST(RenderMap, SupersamplingAveragesTheStratifiedGrid) {
  const occ::Scene s = roomScene();
  const Vec3d o = s.viewpoints[0].position;
  const occ::Layout layout = occ::Layout::fromWidth(occ::LayoutKind::Octahedral, 32, 2);
  for (int n : {2, 3}) {
    const occ::EnvMap m = occ::renderMap(s, o, layout, n * n);
    double worst = 0;
    for (int j = 0; j < layout.height(); j += 3)
      for (int i = 0; i < layout.width(); i += 2) {
        double want[3] = {0, 0, 0};
        for (int b = 0; b < n; ++b)
          for (int a = 0; a < n; ++a) {
            const glm::vec3 L =
                occ::radiance(s, o, layout.direction(i + (a + 0.5) / n, j + (b + 0.5) / n));
            for (int c = 0; c < 3; ++c) want[c] += L[c];
          }
        for (int c = 0; c < 3; ++c) {
          want[c] /= n * n;
          worst = std::max(worst, std::abs(m.texel(i, j)[c] - want[c]) / std::max(1.0, want[c]));
        }
      }
    EXPECT_LT(worst, 1e-6) << n << "x" << n;
  }
  // Supersampling differs from the centre where texels straddle edges (here, many do).
  const occ::EnvMap one = occ::renderMap(s, o, layout, 1);
  const occ::EnvMap four = occ::renderMap(s, o, layout, 4);
  long differ = 0;
  for (std::size_t k = 0; k < one.rgb.size(); ++k) differ += one.rgb[k] != four.rgb[k];
  EXPECT_GT(differ, 100);
}

TEST(RenderMap, LightsAboveHalfRangeSurviveAndPickFloat) {
  const occ::Scene s = roomScene();
  const occ::Layout layout = occ::Layout::fromWidth(occ::LayoutKind::Cross, 64, 4);
  const occ::EnvMap m = occ::renderMap(s, s.viewpoints[0].position, layout, 1);
  float peak = 0;
  for (float x : m.rgb) peak = std::max(peak, x);
  // The sun (1e5) through the window and the bulb (2e5): exact, not clamped to 65504.
  EXPECT_EQ(peak, 200000.0f);
  long sunTexels = 0;
  for (std::size_t k = 0; k < m.rgb.size(); k += 3) sunTexels += m.rgb[k] == 100000.0f;
  EXPECT_GT(sunTexels, 0);
  EXPECT_EQ(m.meta.pixelType, occ::PixelType::Float);

  // Without them, half is enough.
  const occ::Scene dim = occ::parseScene(R"(
sky: {sun: {radiance: 10}}
rooms:
  - {id: r, min: [0, 0, 0], max: [3, 3, 3], openings: [{wall: south, center: 1.5, width: 1}]}
)", "dim.yaml");
  const occ::EnvMap d = occ::renderMap(dim, Vec3d(1.5, 1.5, 1.5), layout, 1);
  EXPECT_EQ(d.meta.pixelType, occ::PixelType::Half);
  EXPECT_EQ(d.meta.source, "dim.yaml#(1.5, 1.5, 1.5)");
}

// The rows a writer in bands asks for are renderMap's, bit for bit; the radiance bound is the
// brightest thing in the scene (the bulb), at least every texel, and picks the pixel type.
TEST(RenderMap, RowsInBandsAreTheWholeMapAndTheBoundHoldsEveryTexel) {
  const occ::Scene s = roomScene();
  const occ::Layout layout = occ::Layout::fromWidth(occ::LayoutKind::Octahedral, 64, 4);
  const occ::Vec3d at = s.viewpoints[0].position;
  const occ::EnvMap whole = occ::renderMap(s, at, layout, 4);
  std::vector<float> rows(whole.rgb.size());
  const std::size_t rowFloats = std::size_t(layout.width()) * 3;
  for (int y = 0; y < layout.height(); y += 7) {
    const int n = std::min(7, layout.height() - y);
    occ::renderMapRows(s, at, layout, 4, y, n, rows.data() + std::size_t(y) * rowFloats);
  }
  EXPECT_TRUE(std::equal(rows.begin(), rows.end(), whole.rgb.begin()));
  const double bound = occ::radianceBound(s);
  // The bulb's emission plus its (dark) texture colour fully lit.
  EXPECT_GE(bound, 200000.0);
  EXPECT_LT(bound, 200001.0);
  for (float x : whole.rgb) ASSERT_LE(x, bound);
  EXPECT_EQ(occ::renderMetadata(s, "middle", float(bound)).pixelType, occ::PixelType::Float);
  EXPECT_EQ(occ::renderMetadata(s, "middle", 100.0f).pixelType, occ::PixelType::Half);
  EXPECT_EQ(occ::renderMetadata(s, "middle", 100.0f).source, "room.yaml#middle");
}

TEST(RenderMap, SupersampleCountsMustBeSquares) {
  const occ::Scene s = roomScene();
  const occ::Layout layout = occ::Layout::fromWidth(occ::LayoutKind::Cross, 16, 1);
  for (int bad : {0, -4, 2, 3, 8, 257, 1024})
    EXPECT_THROW(occ::renderMap(s, Vec3d(2, 1, 2), layout, bad), std::invalid_argument) << bad;
  EXPECT_TRUE(occ::validSupersamples(1));
  EXPECT_TRUE(occ::validSupersamples(16));
  EXPECT_TRUE(occ::validSupersamples(256));
  EXPECT_FALSE(occ::validSupersamples(15));
}

TEST(RenderMap, ProgressRisesToOneOnTheCallingThread) {
  const occ::Scene s = roomScene();
  const occ::Layout layout = occ::Layout::fromWidth(occ::LayoutKind::LatLong, 64, 0);
  std::vector<double> seen;
  // Unsynchronised push_back: it would race (and the sanitizer build would say so) if the
  // callback ran on a worker thread.
  occ::renderMap(s, Vec3d(2, 1.6, 2), layout, 1, [&](double f) { seen.push_back(f); });
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.back(), 1.0);
  for (std::size_t k = 1; k < seen.size(); ++k) EXPECT_GE(seen[k], seen[k - 1]);
  for (double f : seen) {
    EXPECT_GE(f, 0.0);
    EXPECT_LE(f, 1.0);
  }
}

TEST(RenderMap, DeterministicAcrossRuns) {
  const occ::Scene s = roomScene();
  const occ::Layout layout = occ::Layout::fromWidth(occ::LayoutKind::Clover, 40, 4);
  const occ::EnvMap a = occ::renderMap(s, Vec3d(2, 1.6, 2), layout, 4);
  const occ::EnvMap b = occ::renderMap(s, Vec3d(2, 1.6, 2), layout, 4);
  EXPECT_EQ(a.rgb, b.rgb);
}

}  // namespace
