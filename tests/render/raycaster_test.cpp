#include "engine/render/raycaster.hpp"
#include "engine/render/raycaster_detail.hpp"
#include "tests/render/render_test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace occ {
namespace {

using testing::allFinite;
using testing::analyticMap;
using testing::maxRelDiff;
using testing::referenceRender;
using testing::smoothRadiance;

constexpr double kDelta = kTwoPi / 512;

std::shared_ptr<const RenderMap> smoothMap(LayoutKind k, double delta = kDelta) {
  return RenderMap::prepare(analyticMap(k, delta));
}

RenderOptions exact(Sampling s = Sampling::Bilinear) {
  RenderOptions o;
  o.sampling = s;
  o.mipmap = false;
  return o;
}

TEST(Sampling, NamesRoundTrip) {
  for (Sampling s : {Sampling::Point, Sampling::U, Sampling::V, Sampling::Bilinear,
                     Sampling::Bicubic})
    EXPECT_EQ(parseSampling(samplingName(s)), s);
  EXPECT_FALSE(parseSampling("trilinear").has_value());
  EXPECT_EQ(samplingName(Sampling::Bilinear), "bilinear");
}

TEST(QualityPresets, AreTheDocumentedPoints) {
  EXPECT_TRUE(qualityPreset("fast").pixelDuplication);
  EXPECT_TRUE(qualityPreset("fast").fastMath);
  EXPECT_EQ(qualityPreset("balanced").sampling, Sampling::Bilinear);
  EXPECT_FALSE(qualityPreset("balanced").pixelDuplication);
  EXPECT_EQ(qualityPreset("accurate").sampling, Sampling::Bicubic);
  EXPECT_EQ(qualityPreset("accurate").supersamples, 4);
  EXPECT_THROW(qualityPreset("ultra"), std::invalid_argument);
}

TEST(RenderMap, PrepareChecksSizeAndBuildsLevels) {
  EnvMap bad = EnvMap::allocate(Layout::fromDelta(LayoutKind::Cross, kDelta, kRenderGuard));
  bad.rgb.pop_back();
  bad.meta.source = "broken.exr";
  try {
    RenderMap::prepare(bad);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("broken.exr:", 0), 0u) << e.what();
  }
  auto m = smoothMap(LayoutKind::Cross);
  ASSERT_GE(m->levels().size(), 4u);  // 2 pi / 512 = 0.0123 doubled up to <= 0.2
  for (std::size_t l = 1; l < m->levels().size(); ++l)
    EXPECT_DOUBLE_EQ(m->levels()[l].layout.delta(), m->levels()[l - 1].layout.delta() * 2);
  EXPECT_EQ(m->layout().guard(), kRenderGuard);
  EXPECT_GT(m->memoryBytes(), m->layout().texelCount() * 16);
  // The coarser levels keep the smooth function: each texel within 1 % of the exact radiance.
  const auto& lv = m->levels()[2];
  double worst = 0;
  for (int j = 0; j < lv.layout.height(); j += 3)
    for (int i = 0; i < lv.layout.width(); i += 3) {
      const Vec3d want = smoothRadiance(lv.layout.texelDirection(i, j));
      worst = std::max(worst, std::abs(lv.rgba[(std::size_t(j) * lv.layout.width() + i) * 4] -
                                        want.x) / want.x);
    }
  EXPECT_LT(worst, 0.01);
}

TEST(RenderMap, ReguardsALatlongFileMap) {
  // A latlong map as stored in files (guard 0): prepared with guard kRenderGuard, every interior
  // texel copied exactly.
  EnvMap m = EnvMap::allocate(Layout::fromDelta(LayoutKind::LatLong, kDelta, 0));
  for (int j = 0; j < m.height(); ++j)
    for (int i = 0; i < m.width(); ++i) m.texel(i, j)[0] = float(i + 1000 * j);
  auto rm = RenderMap::prepare(m);
  const auto& lv = rm->levels()[0];
  ASSERT_EQ(lv.layout.guard(), kRenderGuard);
  const int w = lv.layout.width();
  EXPECT_EQ(lv.rgba[(std::size_t(kRenderGuard + 7) * w + kRenderGuard + 5) * 4], 5 + 7000.0f);
  // Guard columns wrap: the column left of the first holds the last column.
  EXPECT_EQ(lv.rgba[(std::size_t(kRenderGuard + 7) * w + kRenderGuard - 1) * 4],
            float(m.width() - 1 + 7000));
}

TEST(MapDirections, SimdAndScalarAgreeWithLayoutToPixel) {
  std::mt19937 rng(7);
  std::normal_distribution<float> n01;
  const int n = 20000;
  std::vector<float> x(n), y(n), z(n), px(n), py(n);
  for (int k = 0; k < n; ++k) x[k] = n01(rng), y[k] = n01(rng), z[k] = n01(rng);
  // The hard places: the leaf tips +-X, the poles +-Y, the branch cut (z = 0, x > 0), the seam.
  const float hard[][3] = {{1, 0, 0},  {-1, 0, 0},     {0, 1, 0},     {0, -1, 0},
                           {0, 0, 1},  {0, 0, -1},     {1, 0, 1e-30f}, {1, 0, -1e-30f},
                           {1, 1, 1},  {1e-20f, 1, 0}, {1e-30f, -1, 1e-30f}};
  // (Rays of the renderer have length >= 1: forward plus image-plane offsets. Vectors whose
  // squares underflow are not valid input of the float hot loop, unlike Layout::toPixel.)
  for (int k = 0; k < 11; ++k) x[k] = hard[k][0], y[k] = hard[k][1], z[k] = hard[k][2];
  for (LayoutKind kind : kAllLayouts) {
    for (int width : {2048, 32768}) {
      // Layout objects only: a 32768-wide map is never allocated (it would need gigabytes), but
      // its coordinates are what limits precision.
      const Layout L = Layout::fromWidth(kind, width, kRenderGuard);
      for (bool fast : {false, true}) {
        for (bool simd : {true, false}) {
          detail::mapDirections(L, fast, simd, x.data(), y.data(), z.data(), n, px.data(),
                                py.data());
          double worst = 0;
          for (int k = 0; k < n; ++k) {
            const Vec3d d(x[k], y[k], z[k]);
            // Skip rays whose owner (cylinder, square, face, side of the latlong cut) float may
            // decide differently from double: both answers are valid there (the guard band holds
            // the same radiance) but their coordinates differ by a part.
            const double ay = std::abs(d.y), az = std::abs(d.z), ax = std::abs(d.x);
            const double tie = 1e-5 * (ax + ay + az);
            const bool ambiguous =
                std::abs(ay - az) < tie || ax < tie ||
                (kind == LayoutKind::Cube &&
                 (std::abs(ax - ay) < tie || std::abs(ax - az) < tie)) ||
                (kind == LayoutKind::LatLong && az < tie);
            if (ambiguous && k >= 11) continue;
            const Vec2d want = L.toPixel(d);
            EXPECT_TRUE(std::isfinite(px[k]) && std::isfinite(py[k]))
                << layoutName(kind) << " " << fast << simd << " ray " << k;
            double ex = std::abs(px[k] - want.x), ey = std::abs(py[k] - want.y);
            // theta = 2 pi and 0 name the same column (the branch cut): compare modulo W.
            if (kind == LayoutKind::Cross || kind == LayoutKind::CrossEA ||
                kind == LayoutKind::LatLong) {
              const double W = L.width() - 2 * kRenderGuard;
              ex = std::min(ex, std::abs(ex - W));
            }
            if (ambiguous && (ex > 1 || ey > 1)) continue;  // a hard case on a tie: see above
            worst = std::max({worst, ex, ey});
          }
          const double bound = fast ? kFastMathMaxTexelError : 0.005;
          EXPECT_LT(worst, bound) << layoutName(kind) << " width " << width
                                  << (fast ? " fast" : " exact") << (simd ? " simd" : " scalar");
        }
      }
    }
  }
}

// True where float and double may pick different owners (cylinder, clover square, cube face,
// side of latlong's cut) for a ray: both answers are valid texels of the same direction, and
// they differ by the layout's interpolation error across the seam, not by float precision.
bool nearTie(LayoutKind kind, const Vec3d& d0) {
  const Vec3d d = safeNormalize(d0);
  const double t = 1e-4, ax = std::abs(d.x), ay = std::abs(d.y), az = std::abs(d.z);
  switch (kind) {
    case LayoutKind::Cube:
      return std::abs(ax - ay) < t || std::abs(ax - az) < t || std::abs(ay - az) < t;
    case LayoutKind::LatLong:
      return az < t && ax < t;
    default:
      return std::abs(ay - az) < t || ax < t;
  }
}

TEST(Render, MatchesTheDoublePrecisionReferenceForEveryLayout) {
  const Camera cams[] = {{0, 0, 90},      {90, 0, 60},   {-90, 0, 60},  {0, 90, 100},
                         {37, -90, 100},  {0, 45, 30},   {180, 0, 90},  {1e9, 10, 70},
                         {12, 3, 0.01},   {-70, 20, 179}};
  const int w = 64, h = 48;
  for (LayoutKind kind : kAllLayouts) {
    auto map = smoothMap(kind);
    for (const Camera& c : cams) {
      Frame f;
      renderFrame(*map, c, exact(), w, h, f);
      ASSERT_TRUE(allFinite(f));
      const Frame ref = referenceRender(*map, c, w, h);
      double worst = 0, worstTie = 0;
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          const bool tie = nearTie(kind, pixelRay(applyLimits(c, hardLimits()), w, h, x + 0.5,
                                                  y + 0.5));
          for (int k = 0; k < 3; ++k) {
            const double e = std::abs(f.pixel(x, y)[k] - ref.pixel(x, y)[k]) / ref.pixel(x, y)[k];
            (tie ? worstTie : worst) = std::max(tie ? worstTie : worst, e);
          }
        }
      // Float coordinates are within 0.005 texel of double ones (MapDirections above); the map
      // changes by under 1 % per texel, so 1e-3 is float rounding, far below a texel offset.
      EXPECT_LT(worst, 1e-3) << layoutName(kind) << " yaw " << c.yaw << " pitch " << c.pitch
                             << " fov " << c.fov;
      EXPECT_LT(worstTie, 5e-3) << layoutName(kind) << " yaw " << c.yaw << " (at a tie)";
    }
  }
}

TEST(Render, ExtremeSizes) {
  auto map = smoothMap(LayoutKind::Cross);
  for (auto [w, h] : {std::pair{1, 1}, std::pair{1, 10000}, std::pair{10000, 1}, std::pair{3, 5}}) {
    for (bool dup : {false, true}) {
      RenderOptions o = exact();
      o.pixelDuplication = dup;
      o.supersamples = dup ? 4 : 1;
      Frame f;
      renderFrame(*map, {20, 10, 90}, o, w, h, f);
      ASSERT_EQ(f.rgb.size(), std::size_t(w) * h * 3);
      EXPECT_TRUE(allFinite(f)) << w << "x" << h;
      if (!dup) {
        EXPECT_LT(maxRelDiff(f, referenceRender(*map, {20, 10, 90}, w, h)), 2e-3);
      }
    }
  }
}

TEST(Render, MapOfOneTexelHeight) {
  // delta = 2: the cross is W = 3, H = 1 (plus guard). Still a valid (if coarse) map.
  const EnvMap m = analyticMap(LayoutKind::Cross, 2.0);
  ASSERT_EQ(m.layout.height(), 2 * (1 + 2 * kRenderGuard));
  auto map = RenderMap::prepare(m);
  for (const Camera& c : {Camera{0, 0, 90}, Camera{90, 89, 120}, Camera{-33, -90, 10}}) {
    Frame f;
    renderFrame(*map, c, exact(), 32, 16, f);
    ASSERT_TRUE(allFinite(f));
    EXPECT_LT(maxRelDiff(f, referenceRender(*map, c, 32, 16)), 2e-3);
  }
}

TEST(Render, HugeAndSubnormalTexelsStayFiniteAndAccurate) {
  for (double scale : {1e30, 1e-40}) {
    auto map = RenderMap::prepare(analyticMap(LayoutKind::Octahedral, kDelta, smoothRadiance,
                                              scale));
    for (Sampling s : {Sampling::Point, Sampling::Bilinear, Sampling::Bicubic}) {
      RenderOptions o = exact(s);
      o.supersamples = 4;
      Frame f;
      renderFrame(*map, {30, 60, 100}, o, 40, 30, f);
      ASSERT_TRUE(allFinite(f)) << scale;
      double lo = 1e300, hi = 0;
      for (float v : f.rgb) lo = std::min(lo, double(v)), hi = std::max(hi, double(v));
      // The smooth radiance lies in [0.4, 1.6]; subnormals keep only a few bits.
      EXPECT_GT(lo, 0.3 * scale) << samplingName(s) << " " << scale;
      EXPECT_LT(hi, 1.7 * scale) << samplingName(s) << " " << scale;
    }
    Frame f;
    renderFrame(*map, {30, 60, 100}, exact(), 40, 30, f);
    const Frame ref = referenceRender(*map, {30, 60, 100}, 40, 30);
    EXPECT_LT(maxRelDiff(f, ref), scale > 1 ? 2e-3 : 0.05) << scale;
  }
}

TEST(Render, SimdMatchesScalarPath) {
  for (LayoutKind kind : kAllLayouts) {
    auto map = smoothMap(kind);
    for (bool fast : {false, true}) {
      RenderOptions o = exact(Sampling::Bicubic);
      o.fastMath = fast;
      Frame a, b;
      a.width = b.width = 50, a.height = b.height = 30;
      renderFrame(*map, {-100, 30, 120}, o, a);
      detail::renderFrameScalar(*map, {-100, 30, 120}, o, b);
      EXPECT_LT(maxRelDiff(a, b), 1e-3) << layoutName(kind) << fast;
    }
  }
}

TEST(Render, ThreadCountDoesNotChangeTheImage) {
  auto map = smoothMap(LayoutKind::Cross);
  Frame a, b;
  RenderOptions o;
  o.threads = 1;
  renderFrame(*map, {10, 10, 90}, o, 97, 61, a);
  o.threads = 2;
  renderFrame(*map, {10, 10, 90}, o, 97, 61, b);
  EXPECT_EQ(a.rgb, b.rgb);
}

TEST(Render, NoReallocationWhileTheSizeIsStable) {
  auto map = smoothMap(LayoutKind::Cross);
  Frame f;
  renderFrame(*map, {}, RenderOptions{}, 80, 60, f);
  const float* p = f.rgb.data();
  for (int i = 0; i < 5; ++i) renderFrame(*map, {i * 10.0, 0, 90}, RenderOptions{}, f);
  EXPECT_EQ(f.rgb.data(), p);
}

TEST(Render, PixelDuplicationCopiesOneKeyRayPer2x2Block) {
  auto map = smoothMap(LayoutKind::Cross);
  RenderOptions o = exact();
  o.pixelDuplication = true;
  Frame f;
  renderFrame(*map, {5, 5, 90}, o, 9, 7, f);  // odd: the last column and row are half blocks
  for (int y = 0; y < 7; ++y)
    for (int x = 0; x < 9; ++x)
      for (int c = 0; c < 3; ++c)
        EXPECT_EQ(f.pixel(x, y)[c], f.pixel(x & ~1, y & ~1)[c]) << x << "," << y;
  // The key ray goes through the block's centre: compare with a 2x-smaller reference view.
  Frame g;
  renderFrame(*map, {5, 5, 90}, o, 8, 6, g);
  const Frame ref = referenceRender(*map, {5, 5, 90}, 4, 3);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 4; ++x)
      EXPECT_NEAR(g.pixel(2 * x, 2 * y)[0], ref.pixel(x, y)[0], 2e-3);
}

TEST(Render, UniformMapIsUniformInEveryMode) {
  for (LayoutKind kind : kAllLayouts) {
    auto map = RenderMap::prepare(
        analyticMap(kind, kDelta, [](const Vec3d&) { return Vec3d(0.25, 2.0, 7.0); }));
    for (Sampling s : {Sampling::Point, Sampling::U, Sampling::V, Sampling::Bilinear,
                       Sampling::Bicubic})
      for (int ss : {1, 4, 5}) {
        RenderOptions o;
        o.sampling = s;
        o.supersamples = ss;
        Frame f;
        renderFrame(*map, {123, -67, 170}, o, 33, 21, f);
        for (std::size_t k = 0; k < f.rgb.size(); k += 3) {
          ASSERT_NEAR(f.rgb[k], 0.25f, 1e-6) << layoutName(kind) << samplingName(s) << ss;
          ASSERT_NEAR(f.rgb[k + 2], 7.0f, 3e-5);
        }
      }
  }
}

TEST(Render, NoSeamInAnyLayout) {
  // Views across each layout's seams against the exact radiance of each pixel's ray: the RMS
  // error within 2 texels of a seam against the RMS error elsewhere in the same view. The OCC
  // seam |y| = |z| (pitch +-45) and the leaf tips +-X for the cylinder layouts; cube face edges;
  // latlong's cut behind the viewer (lambda = +-pi).
  struct Case {
    LayoutKind kind;
    double maxRatio;
  };
  // cross and cross-ea keep a guard band at the seam, so bilinear taps never leave the owner's
  // parametrisation: no seam. clover and octahedral (Fig. 5-c/d, 6) pack both cylinders into one
  // square with no band between them: a tap across the seam reads a texel of the other
  // cylinder, whose parametrisation meets this one with a kink (octahedral) or a gap (clover),
  // so bilinear error there is first order in delta, measured at 2.0-2.2x the error elsewhere.
  // That is the layouts' property (the paper's), bounded here so that it cannot grow.
  const Case cases[] = {{LayoutKind::Cross, 1.5},      {LayoutKind::CrossEA, 1.5},
                        {LayoutKind::Cube, 1.5},       {LayoutKind::LatLong, 1.5},
                        {LayoutKind::Clover, 2.6},     {LayoutKind::Octahedral, 2.6}};
  for (const Case& cs : cases) {
    auto map = smoothMap(cs.kind);
    auto seamDistance = [&](const Vec3d& d0) {
      const Vec3d d = safeNormalize(d0);
      const double ax = std::abs(d.x), ay = std::abs(d.y), az = std::abs(d.z);
      switch (cs.kind) {
        case LayoutKind::Cube:
          return std::min({std::abs(ax - ay), std::abs(ax - az), std::abs(ay - az)});
        case LayoutKind::LatLong:
          return d.z > 0 ? ax : 1.0;
        default:
          return std::abs(ay - az);
      }
    };
    const Camera cams[] = {{0, 45, 40}, {90, 0, 40}, {180, -45, 40}, {45, 0, 40}, {180, 0, 40}};
    for (const Camera& c : cams) {
      const int w = 160, h = 120;
      Frame f;
      renderFrame(*map, c, exact(), w, h, f);
      double seamSum = 0, restSum = 0;
      int seamN = 0, restN = 0;
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          const Vec3d d = pixelRay(c, w, h, x + 0.5, y + 0.5);
          const double e = std::abs(f.pixel(x, y)[0] - smoothRadiance(d).x);
          const bool nearSeam = seamDistance(d) < 2 * kDelta;
          (nearSeam ? seamSum : restSum) += e * e;
          (nearSeam ? seamN : restN) += 1;
        }
      if (seamN < 50 || restN < 50) continue;
      const double seam = std::sqrt(seamSum / seamN), rest = std::sqrt(restSum / restN);
      EXPECT_LT(seam, cs.maxRatio * rest + 1e-6)
          << layoutName(cs.kind) << " yaw " << c.yaw << " pitch " << c.pitch << ": seam " << seam
          << " elsewhere " << rest;
    }
  }
}

TEST(Render, FastMathStaysWithinItsBound) {
  // In radiance: the fast lookup differs from the exact one by at most the texel bound times the
  // map's largest texel-to-texel step.
  auto map = smoothMap(LayoutKind::Cross);
  RenderOptions o = exact();
  Frame a, b;
  renderFrame(*map, {40, 20, 90}, o, 120, 80, a);
  o.fastMath = true;
  renderFrame(*map, {40, 20, 90}, o, 120, 80, b);
  EXPECT_LT(maxRelDiff(b, a), kFastMathMaxTexelError * 0.05);  // step per texel < 5 % here
}

TEST(Mipmap, ZoomedOutViewsUseACoarserLevelAndDoNotAlias) {
  // A checkerboard of single texels (the highest frequency the map holds), seen zoomed out:
  // without mip levels the view aliases into a noisy pattern, with them it is close to the mean.
  auto checker = EnvMap::allocate(Layout::fromDelta(LayoutKind::Cross, kTwoPi / 2048,
                                                     kRenderGuard));
  for (int j = 0; j < checker.height(); ++j)
    for (int i = 0; i < checker.width(); ++i)
      checker.texel(i, j)[0] = checker.texel(i, j)[1] = checker.texel(i, j)[2] =
          float((i + j) & 1);
  auto map = RenderMap::prepare(checker);
  const Camera c{10, 5, 150};
  RenderOptions o;
  EXPECT_EQ(mipLevelFor(*map, {0, 0, 90}, o, 1200, 800), 0);
  const int level = mipLevelFor(*map, c, o, 64, 40);
  EXPECT_GE(level, 3);
  auto spread = [&](bool mip) {
    RenderOptions q;
    q.mipmap = mip;
    Frame f;
    renderFrame(*map, c, q, 64, 40, f);
    double s = 0;
    for (std::size_t k = 0; k < f.rgb.size(); k += 3) s += (f.rgb[k] - 0.5) * (f.rgb[k] - 0.5);
    return std::sqrt(s / (f.rgb.size() / 3));
  };
  const double with = spread(true), without = spread(false);
  EXPECT_LT(with, 0.05);
  EXPECT_GT(without, 0.1);
  EXPECT_GT(without, 3 * with);
}

}  // namespace
}  // namespace occ
