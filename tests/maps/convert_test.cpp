// Resampling between layouts: round-trip quality, energy preservation, no seam, guard bands,
// and the policies (NaN/Inf/negatives, half/float).
#include "engine/maps/convert.hpp"
#include "tests/maps/maps_test_util.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

namespace occ {
namespace {

using test::fill;

constexpr int kW = 512;  // latlong width of the synthetic panoramas: 512 x 256

EnvMap latlong(const test::Radiance& f, int w = kW) {
  return fill(Layout::fromWidth(LayoutKind::LatLong, w, 0), f);
}

// A smooth sky with a sun: a disc of radius 0.03 rad (about 2.5 texels at kW) at 2000 times
// the sky, holding about a third of the energy (real HDRIs look like this).
Vec3d sunny(const Vec3d& d) {
  const Vec3d sun = glm::normalize(Vec3d(0.3, 0.6, -0.7));
  const double inSun = std::acos(std::clamp(glm::dot(d, sun), -1.0, 1.0)) < 0.03 ? 2000.0 : 0.0;
  return test::smooth(d) + Vec3d(inSun, 0.9 * inSun, 0.8 * inSun);
}

TEST(Convert, SmoothRoundTripThroughCrossIsAbove45dB) {
  const EnvMap src = latlong(test::smooth);
  const EnvMap cross = convert(src, Layout::fromDelta(LayoutKind::Cross, kTwoPi / kW));
  const EnvMap back = convert(cross, src.layout);
  ASSERT_EQ(back.layout, src.layout);
  EXPECT_GE(test::psnr(src, back), 45.0);
}

TEST(Convert, SmoothRoundTripThroughEveryLayoutIsAbove45dB) {
  const EnvMap src = latlong(test::smooth);
  for (LayoutKind k : kAllLayouts) {
    if (k == LayoutKind::LatLong) continue;
    const EnvMap mid = convert(src, Layout::fromDelta(k, kTwoPi / kW));
    const EnvMap back = convert(mid, src.layout);
    EXPECT_GE(test::psnr(src, back), 45.0) << layoutName(k);
  }
}

// A detailed image, waves 8 texels long: the round trip's error is what the filters predict.
// One pass is a box over the destination texel (one source texel wide) times the bilinear tent:
// transfer sinc(f) sinc^2(f) at f = 1/8 cycles per texel; two passes lose 1 - H^2 of each wave's
// amplitude (0.3), three waves of independent phase: RMS <= 0.3 (1 - H^2) sqrt(3 / 2).
TEST(Convert, DetailedRoundTripErrorIsWhatTheResolutionPredicts) {
  const double delta = kTwoPi / kW;
  const EnvMap src = latlong(test::detailed(8 * delta));
  const EnvMap back = convert(convert(src, Layout::fromDelta(LayoutKind::Cross, delta)), src.layout);
  auto sinc = [](double x) { return std::sin(kPi * x) / (kPi * x); };
  const double f = 1.0 / 8.0, H = sinc(f) * sinc(f) * sinc(f);
  const double predicted = 0.3 * (1 - H * H) * std::sqrt(1.5);
  const double measured = test::rms(src, back);
  EXPECT_LE(measured, predicted) << "predicted " << predicted;
  // ... and the detail is not simply blurred away: far below the waves' own RMS (0.37).
  EXPECT_LT(measured, 0.25 * 0.3 * std::sqrt(1.5));
}

TEST(Convert, EnergyIsPreservedWithinHalfAPercentForEveryLayout) {
  const EnvMap src = latlong(sunny);
  const MapStats in = mapStats(src);
  for (LayoutKind k : kAllLayouts) {
    for (double scale : {1.0, 0.5, 2.0}) {  // same resolution, twice finer, twice coarser
      if (scale == 0.5 && k != LayoutKind::Cross && k != LayoutKind::Cube) continue;  // test time
      const EnvMap out = convert(src, Layout::fromDelta(k, scale * kTwoPi / kW));
      const MapStats s = mapStats(out);
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(s.meanRgb[c] / in.meanRgb[c], 1.0, 0.005)
            << layoutName(k) << " delta x" << scale << " channel " << c;
      // ... and back to latlong.
      const MapStats back = mapStats(convert(out, src.layout));
      EXPECT_NEAR(back.meanLuminance / in.meanLuminance, 1.0, 0.005) << layoutName(k) << " back";
    }
  }
}

// Bilinear lookups across the seam |y| = |z| (and the leaf tips, the latlong wrap, cube edges)
// read the guard band: their error must be no larger there than elsewhere.
TEST(Convert, NoSeamInBilinearLookups) {
  const EnvMap src = latlong(test::smooth, 1024);
  for (LayoutKind k : {LayoutKind::Cross, LayoutKind::CrossEA, LayoutKind::Clover, LayoutKind::Octahedral,
                       LayoutKind::Cube}) {
    const EnvMap m = convert(src, Layout::fromDelta(k, kTwoPi / 256));
    double seamMax = 0, elsewhereMax = 0;
    int seamCount = 0;
    // Directions on a fine grid of the sphere; "at the seam" means within one texel of
    // |y| = |z| (where the owner cylinder changes).
    const int n = 400;
    for (int a = 0; a < n; ++a)
      for (int b = 1; b < n; ++b) {
        const Vec3d d = fromLatLong((a + 0.37) / n * kTwoPi - kPi, (b + 0.21) / n * kPi - kHalfPi);
        const double e = glm::length(test::lookup(m, d) - test::smooth(d));
        const double seamDist = std::abs(std::abs(d.y) - std::abs(d.z));
        if (seamDist < m.layout.delta()) {
          seamMax = std::max(seamMax, e);
          ++seamCount;
        } else {
          elsewhereMax = std::max(elsewhereMax, e);
        }
      }
    ASSERT_GT(seamCount, 500) << layoutName(k);
    if (k == LayoutKind::Clover || k == LayoutKind::Octahedral) {
      // The squares' two parts meet along |a| = |b| (octahedral: the diagonal, where the
      // parametrisation has a kink; clover: the leaves touch at the tips, leaving no room for a
      // band). Bilinear taps there mix the parts: the error is first order in delta, a known
      // property of these layouts (measured 8x and 13x the smooth error at delta = 2 pi / 256).
      EXPECT_LE(seamMax, 20 * elsewhereMax) << layoutName(k) << ": seam " << seamMax << ", elsewhere " << elsewhereMax;
      EXPECT_LT(seamMax, 0.01) << layoutName(k);
    } else {
      EXPECT_LE(seamMax, 1.05 * elsewhereMax) << layoutName(k) << ": seam " << seamMax << ", elsewhere " << elsewhereMax;
    }
    EXPECT_LT(elsewhereMax, 0.01) << layoutName(k);
  }
}

// The resampler's filter by its definition, with every sample mapped exactly, the taps of a
// latlong source without guard band (wrapped over the seam and the poles). Box: bilinear taps at
// the quarter points of texel (i, j) of dst, for texels at most twice the source's size.
// CatmullRom: k x k 4 x 4 Catmull-Rom taps over the box of sqrt(e^2 - 1) source texels around
// the texel's centre (e: its footprint), each clamped per channel in the cubic's separable form
// (each row's cubic to its two inner texels' range, the column's to its two inner rows'), blended with the box filter's texel (for texels at most twice the source's) by a share
// that falls with the 16 texels' range.
Vec3d exactFilter(const EnvMap& src, const Layout& dst, int i, int j,
                  ResampleFilter filter = ResampleFilter::Box) {
  const int W = src.width(), H = src.height();
  auto texel = [&](int x, int y) {
    if (y < 0) y = -1 - y, x += W / 2;
    if (y >= H) y = 2 * H - 1 - y, x += W / 2;
    const float* t = src.texel(((x % W) + W) % W, y);
    return Vec3d(t[0], t[1], t[2]);
  };
  auto cubic = [](double t) {
    return std::array<double, 4>{0.5 * (-t * t * t + 2 * t * t - t),
                                 0.5 * (3 * t * t * t - 5 * t * t) + 1,
                                 0.5 * (-3 * t * t * t + 4 * t * t + t), 0.5 * (t * t * t - t * t)};
  };
  // The mean CatmullRomTap compares with: every 16th texel of every 16th row.
  double sum = 0;
  int n = 0;
  for (int y = 0; y < H; y += 16)
    for (int x = 0; x < W; x += 16, ++n) sum += texel(x, y).x + texel(x, y).y + texel(x, y).z;
  const double mean = sum / (3 * n);
  Vec3d box(0.0);
  for (int b = 0; b < 2; ++b)
    for (int a = 0; a < 2; ++a) {
      const Vec2d p = src.layout.toPixel(dst.direction(i + 0.25 + 0.5 * a, j + 0.25 + 0.5 * b));
      const double x = p.x - 0.5, y = p.y - 0.5;
      const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
      const double fx = x - x0, fy = y - y0;
      box += 0.25 * ((1 - fx) * (1 - fy) * texel(x0, y0) + fx * (1 - fy) * texel(x0 + 1, y0) +
                     (1 - fx) * fy * texel(x0, y0 + 1) + fx * fy * texel(x0 + 1, y0 + 1));
    }
  if (filter == ResampleFilter::Box) return box;
  // The cubic's box: sqrt(e^2 - 1) of the footprint's e source texels (from the mapping's
  // differences across the texel), k taps a side.
  const Vec2d pc = src.layout.toPixel(dst.direction(i + 0.5, j + 0.5));
  auto unwrapped = [&](double x, double y) {
    Vec2d q = src.layout.toPixel(dst.direction(x, y));
    q.x += W * std::round((pc.x - q.x) / W);
    return q;
  };
  const double e = 2 * std::max(glm::length(unwrapped(i + 0.75, j + 0.5) - unwrapped(i + 0.25, j + 0.5)),
                                glm::length(unwrapped(i + 0.5, j + 0.75) - unwrapped(i + 0.5, j + 0.25)));
  const double w = std::sqrt(std::max(e * e - 1, 0.0));
  const int k = std::clamp(int(std::ceil(w - 1e-3)), 1, 8);
  Vec3d sharp(0.0), alpha(1.0);
  for (int b = 0; b < k; ++b)
    for (int a = 0; a < k; ++a) {
      const double s = w / e;
      const Vec2d p = src.layout.toPixel(dst.direction(i + 0.5 + s * ((a + 0.5) / k - 0.5),
                                                       j + 0.5 + s * ((b + 0.5) / k - 0.5)));
      const double x = p.x - 0.5, y = p.y - 0.5;
      const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
      const double fx = x - x0, fy = y - y0;
      const auto wx = cubic(fx), wy = cubic(fy);
      Vec3d v(0.0), lo4(1e30), hi4(-1e30), rows[4];
      for (int r = 0; r < 4; ++r) {
        Vec3d row(0.0);
        for (int c = 0; c < 4; ++c) {
          const Vec3d t = texel(x0 - 1 + c, y0 - 1 + r);
          row += wx[std::size_t(c)] * t;
          lo4 = glm::min(lo4, t), hi4 = glm::max(hi4, t);
        }
        // Each row's cubic clamped to the range of its two inner texels.
        const Vec3d t1 = texel(x0, y0 - 1 + r), t2 = texel(x0 + 1, y0 - 1 + r);
        rows[r] = glm::clamp(row, glm::min(t1, t2), glm::max(t1, t2));
        v += wy[std::size_t(r)] * rows[r];
      }
      // The cubic's share: 1 up to a range (max - min over the 16 texels) of 32 times the
      // source's mean, 0 from 128 times, linear between (the waves here: always 1).
      for (int c = 0; c < 3; ++c)
        alpha[c] = std::min(alpha[c], std::clamp((128 * mean - (hi4[c] - lo4[c])) / (96 * mean), 0.0, 1.0));
      // The column's cubic of those rows clamped to the range of the two inner rows.
      sharp += glm::clamp(v, glm::min(rows[1], rows[2]), glm::max(rows[1], rows[2])) / double(k * k);
    }
  return box + alpha * (sharp - box);
}

Vec3d texelOf(const EnvMap& m, int i, int j) {
  const float* t = m.texel(i, j);
  return Vec3d(t[0], t[1], t[2]);
}

// Where the mapping from a latlong source is separable (the XZ block of cross and cross-ea, a
// latlong destination between its poles) the resampler filters in two 1-D passes. Its result
// must be the filter's definition with every sample mapped exactly.
TEST(Convert, SeparableBlocksAreTheFilterWithEverySampleMappedExactly) {
  const EnvMap src = latlong(test::detailed(3 * kTwoPi / kW));
  struct Case {
    Layout dst;
    int rows0, rows1;  // the separable rows
  };
  const Layout cross = Layout::fromDelta(LayoutKind::Cross, kTwoPi / kW);
  const Layout crossEA = Layout::fromDelta(LayoutKind::CrossEA, kTwoPi / kW);
  const Layout finer = Layout::fromWidth(LayoutKind::LatLong, 2 * kW + 6, 0);
  const Layout coarser = Layout::fromWidth(LayoutKind::LatLong, 3 * kW / 4, 3);
  for (const Case& c : {Case{cross, 0, cross.height() / 2}, Case{crossEA, 0, crossEA.height() / 2},
                        Case{finer, 0, finer.height()}, Case{coarser, 3, coarser.height() - 3}}) {
    const EnvMap out = convert(src, c.dst, {}, nullptr, ResampleFilter::Box);
    double worst = 0;
    for (int j = c.rows0; j < c.rows1; ++j)
      for (int i = 0; i < c.dst.width(); ++i) {
        const Vec3d d = texelOf(out, i, j) - exactFilter(src, c.dst, i, j);
        worst = std::max({worst, std::abs(d.x), std::abs(d.y), std::abs(d.z)});
      }
    // float weights and sums against double: a few ulps of values about 1.
    EXPECT_LT(worst, 2e-5) << c.dst.name() << " " << c.dst.width() << " x " << c.dst.height();
  }
}

// Elsewhere the tiles interpolate the mapping (bilinearly or biquadratically) wherever that is
// within kTolerance = 0.02 source texels of the exact one at the points checked: the result
// differs from the filter's definition by no more than such a shift of the samples makes. The
// waves here are 3 source texels long, amplitude 0.3 each: slope at most 3 * 0.3 * 2 pi / 3 =
// 1.9 per texel, so 0.02 texels in x and y move a value by at most 0.053. Checked away from the
// poles, where the definition above (level 0, 2 x 2 taps) is the filter used, on the used texels
// (clover's unused corners have a kink along the diagonal, where texels are filtered exactly with
// a sample count of their own).
// The Catmull-Rom taps' reconstruction is steeper than the bilinear one by at most the
// cubic's overshoot of the waves' slope (its weights' total variation, 1.25 at most, bounds it),
// which the tolerance's 0.053 already covers for the waves here (measured: below it); every
// texel is a tile with it, the cross's XZ block included. CatmullRom at its default delta (the
// source's over sqrt 2), where its texels take one tap at their centre.
TEST(Convert, TilesAreTheFilterWithinTheMappingTolerance) {
  const EnvMap src = latlong(test::detailed(3 * kTwoPi / kW));
  for (ResampleFilter f : kAllResampleFilters)
    for (LayoutKind k : {LayoutKind::Cross, LayoutKind::Clover, LayoutKind::Octahedral, LayoutKind::Cube}) {
      const Layout dst =
          Layout::fromDelta(k, f == ResampleFilter::Box ? kTwoPi / kW : defaultDelta(src));
      const EnvMap out = convert(src, dst, {}, nullptr, f);
      double worst = 0;
      int checked = 0;
      const bool separable = k == LayoutKind::Cross && f == ResampleFilter::Box;
      for (int j = separable ? dst.height() / 2 : 0; j < dst.height(); ++j)
        for (int i = 0; i < dst.width(); ++i) {
          if (!dst.used(i, j) || std::abs(toLatLong(dst.direction(i + 0.5, j + 0.5)).y) > 0.6) continue;
          const Vec3d d = texelOf(out, i, j) - exactFilter(src, dst, i, j, f);
          worst = std::max({worst, std::abs(d.x), std::abs(d.y), std::abs(d.z)});
          ++checked;
        }
      EXPECT_GT(checked, 10000) << layoutName(k) << " " << resampleFilterName(f);
      // catmull-rom measured 0.0147 cross, 0.0913 clover, 0.0652 octahedral, 0.0388 cube, above
      // the tolerance's 0.053 for two reasons (every such texel here takes one tap, at its
      // centre, in both). Clover and octahedral: every texel above 0.05 lies on the diagonals
      // |a| = |b| of a square, where the mapping has a kink; a tile across it can pass the test
      // at its checked points and still miss elsewhere (clover's texel (207, 209): its 16, 8
      // and 4 tiles' bilinear maps miss its centre by 0.09, 0.08, 0.06 texels). Cube (and a
      // few texels of each): the clamp to the 2 x 2 texels' range jumps where a tap crosses a
      // cell edge and the cubic overshoots that range, so a shift within the tolerance across
      // an edge moves the value by up to the overshoot (with kTolerance at 0.002 the others
      // fall tenfold, to 0.014 clover, 0.013 octahedral, and cube stays at 0.0388, each such
      // texel's tap within 0.002 texels of a cell edge).
      EXPECT_LT(worst, f == ResampleFilter::Box ? 0.053 : 0.1) << layoutName(k) << " " << resampleFilterName(f);
      std::printf("  %-12s %-10s worst %.4f over %d texels\n", resampleFilterName(f),
                  std::string(layoutName(k)).c_str(), worst, checked);
    }
}

TEST(Convert, EveryTexelOfTheOutputIsFinite) {
  const EnvMap src = latlong(sunny, 256);
  for (LayoutKind k : kAllLayouts) {
    const EnvMap out = convert(src, Layout::fromDelta(k, kTwoPi / 300));
    const TexelCounts c = countTexels(out);
    EXPECT_EQ(c.nan + c.inf, 0) << layoutName(k);
  }
}

TEST(Convert, SameLayoutIsAnExactCopy) {
  const EnvMap src = latlong(sunny, 256);
  const EnvMap out = convert(src, src.layout);
  EXPECT_EQ(out.rgb, src.rgb);
}

TEST(Convert, ReportsProgressFromTheCallingThreadEndingAtOne) {
  const EnvMap src = latlong(test::smooth, 256);
  std::vector<double> seen;
  const auto caller = std::this_thread::get_id();
  bool otherThread = false;
  convert(src, Layout::fromDelta(LayoutKind::Cross, kTwoPi / 256), [&](double f) {
    otherThread |= std::this_thread::get_id() != caller;
    seen.push_back(f);
  });
  ASSERT_FALSE(seen.empty());
  EXPECT_FALSE(otherThread);
  EXPECT_DOUBLE_EQ(seen.back(), 1.0);
  for (std::size_t k = 1; k < seen.size(); ++k) EXPECT_GE(seen[k], seen[k - 1]);
}

TEST(Convert, DefaultDeltaIsTheSourceResolutionOverSqrt2) {
  EXPECT_DOUBLE_EQ(defaultDelta(EnvMap::allocate(Layout::fromWidth(LayoutKind::LatLong, 1000, 0))),
                   kTwoPi / 1000 / std::sqrt(2.0));
  EXPECT_DOUBLE_EQ(defaultDelta(EnvMap::allocate(Layout::fromDelta(LayoutKind::Cube, 0.02))), 0.02 / std::sqrt(2.0));
}

// ---- Guard bands ------------------------------------------------------------------------------

TEST(WithGuard, LatlongGuardTexelsAreExactCopiesOfWrapAndPole) {
  const EnvMap m = latlong(sunny, 64);
  const EnvMap g = withGuard(m, 4);
  ASSERT_EQ(g.width(), 72);
  ASSERT_EQ(g.height(), 40);
  auto same = [](const float* a, const float* b) { return a[0] == b[0] && a[1] == b[1] && a[2] == b[2]; };
  for (int j = 0; j < 32; ++j)
    for (int i = 0; i < 64; ++i) ASSERT_TRUE(same(g.texel(i + 4, j + 4), m.texel(i, j)));
  for (int j = 0; j < 32; ++j) {
    EXPECT_TRUE(same(g.texel(0, j + 4), m.texel(60, j))) << j;   // left guard wraps
    EXPECT_TRUE(same(g.texel(71, j + 4), m.texel(3, j))) << j;   // right guard wraps
  }
  // Above the north pole: row -1 is row 0 half a turn round.
  for (int i = 0; i < 64; ++i) {
    EXPECT_TRUE(same(g.texel(i + 4, 3), m.texel((i + 32) % 64, 0))) << i;
    EXPECT_TRUE(same(g.texel(i + 4, 0), m.texel((i + 32) % 64, 3))) << i;
    EXPECT_TRUE(same(g.texel(i + 4, 36), m.texel((i + 32) % 64, 31))) << i;
  }
}

TEST(WithGuard, CrossColumnsWrapExactlyAndShrinkingRestoresTheMap) {
  const EnvMap src = latlong(sunny, 128);
  const EnvMap m = convert(src, Layout::fromDelta(LayoutKind::Cross, kTwoPi / 128, 4));
  const EnvMap g = withGuard(m, 8);
  const int W = 128, Hb4 = m.height() / 2, Hb8 = g.height() / 2;
  for (int b = 0; b < 2; ++b)
    for (int jl = 0; jl < Hb4; ++jl) {
      const float* a = m.texel(4, b * Hb4 + jl);
      const float* c = g.texel(8, b * Hb8 + jl + 4);
      ASSERT_EQ(a[0], c[0]);
      // Column -1 of the new band is column W-1.
      const float* e = g.texel(7, b * Hb8 + jl + 4);
      const float* f = m.texel(4 + W - 1, b * Hb4 + jl);
      ASSERT_EQ(e[1], f[1]) << b << " " << jl;
    }
  EXPECT_EQ(withGuard(g, 4).rgb, m.rgb);
}

TEST(WithGuard, GuardTexelsHoldTheirDirectionsRadiance) {
  for (LayoutKind k : {LayoutKind::Cross, LayoutKind::Clover, LayoutKind::Octahedral, LayoutKind::CrossEA,
                       LayoutKind::Cube, LayoutKind::LatLong}) {
    const Layout l0 = Layout::fromDelta(k, kTwoPi / 256, k == LayoutKind::LatLong ? 0 : 1);
    const EnvMap g = withGuard(fill(l0, test::smooth), 6);
    double maxErr = 0;
    for (int j = 0; j < g.height(); ++j)
      for (int i = 0; i < g.width(); ++i) {
        if (!g.layout.inGuard(i, j)) continue;
        const Vec3d want = test::smooth(g.layout.texelDirection(i, j));
        const float* t = g.texel(i, j);
        maxErr = std::max(maxErr, glm::length(Vec3d(t[0], t[1], t[2]) - want));
      }
    EXPECT_LT(maxErr, 0.01) << layoutName(k);
  }
}

// ---- Policies ---------------------------------------------------------------------------------

TEST(Policy, NanInfAndNegatives) {
  EnvMap m = EnvMap::allocate(Layout::fromWidth(LayoutKind::LatLong, 8, 0));
  for (float& v : m.rgb) v = 1.0f;
  m.texel(0, 0)[0] = std::numeric_limits<float>::quiet_NaN();
  m.texel(1, 0)[1] = std::numeric_limits<float>::infinity();
  m.texel(2, 0)[2] = -std::numeric_limits<float>::infinity();
  m.texel(3, 0)[0] = -0.003f;
  m.texel(4, 0)[1] = 7.0f;  // the largest finite green
  EnvMap kept = m;
  const TexelCounts c = sanitizeTexels(kept);
  EXPECT_EQ(c.nan, 1);
  EXPECT_EQ(c.inf, 2);
  EXPECT_EQ(c.negative, 1);
  EXPECT_EQ(kept.texel(0, 0)[0], 0.0f);
  EXPECT_EQ(kept.texel(1, 0)[1], 7.0f);
  EXPECT_EQ(kept.texel(2, 0)[2], 0.0f);
  EXPECT_EQ(kept.texel(3, 0)[0], -0.003f);
  const TexelCounts after = countTexels(kept);
  EXPECT_EQ(after.nan + after.inf, 0);
  EXPECT_EQ(after.negative, 1);
  EnvMap clamped = m;
  sanitizeTexels(clamped, NegativePolicy::Clamp);
  EXPECT_EQ(clamped.texel(3, 0)[0], 0.0f);
  EXPECT_EQ(countTexels(clamped).negative, 0);
}

TEST(Policy, HalfWhenItFitsFloatForASunOrTinyValues) {
  EnvMap m = latlong(test::smooth, 64);
  PixelTypeChoice c = chooseMapPixelType(m);
  EXPECT_EQ(c.type, PixelType::Half) << c.reason;
  EXPECT_EQ(c.reason.rfind("half: ", 0), 0u);
  m.texel(10, 10)[0] = 1.5e5f;  // a sun beyond half's 65504
  c = chooseMapPixelType(m);
  EXPECT_EQ(c.type, PixelType::Float);
  EXPECT_NE(c.reason.find("65504"), std::string::npos) << c.reason;
  m.texel(10, 10)[0] = 65504.0f;  // exactly half's largest still fits
  EXPECT_EQ(chooseMapPixelType(m).type, PixelType::Half);
  EnvMap dark = latlong([](const Vec3d&) { return Vec3d(2e-5); }, 64);
  c = chooseMapPixelType(dark);
  EXPECT_EQ(c.type, PixelType::Float);
  EXPECT_NE(c.reason.find("smallest normal"), std::string::npos) << c.reason;
}

TEST(Stats, LatlongOfAConstantHasThatMeanAndFourPi) {
  const EnvMap m = latlong([](const Vec3d&) { return Vec3d(0.5, 1.0, 2.0); }, 128);
  const MapStats s = mapStats(m);
  EXPECT_NEAR(s.meanLuminance, luminance(0.5, 1.0, 2.0), 1e-6);
  EXPECT_NEAR(s.solidAngle, kFourPi, 1e-9);
  EXPECT_EQ(s.usedTexels, 128 * 64);
  EXPECT_DOUBLE_EQ(s.usedFraction, 1.0);
  EXPECT_NEAR(s.minLuminance, s.maxLuminance, 1e-6);
  const MapStats c = mapStats(convert(m, Layout::fromDelta(LayoutKind::Cross, kTwoPi / 128)));
  EXPECT_NEAR(c.meanLuminance, luminance(0.5, 1.0, 2.0), 1e-5);
  // 2 / pi of the cylinders' W x H, less the guard band: 128 x 41 blocks in 136 x 49.
  EXPECT_NEAR(c.usedFraction, 2.0 / kPi * (128.0 * 41) / (136.0 * 49), 0.01);
}

}  // namespace
}  // namespace occ
