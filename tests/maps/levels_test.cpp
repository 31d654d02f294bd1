// The mip chain (engine/maps/levels.hpp): nextLevel's texels against its definition in every
// layout (the separable box filter through each part's parametrisation; the outer guard texels
// through their directions), against the radiance of the directions, and the same texels
// whatever the thread count.
#include "engine/maps/levels.hpp"
#include "engine/maps/convert_detail.hpp"
#include "tests/maps/maps_test_util.hpp"

#include <Imath/half.h>
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace occ {
namespace {

// A bilinear tap of m at continuous pixel coordinates (texel centres at +0.5), which the test
// keeps inside the image.
Vec3d bilinearAt(const EnvMap& m, double px, double py) {
  const double x = px - 0.5, y = py - 0.5;
  const int i = int(std::floor(x)), j = int(std::floor(y));
  const double fx = x - i, fy = y - j;
  Vec3d acc(0.0);
  for (int b = 0; b < 2; ++b)
    for (int a = 0; a < 2; ++a) {
      const double w = (a ? fx : 1 - fx) * (b ? fy : 1 - fy);
      if (w == 0) continue;
      const float* t = m.texel(i + a, j + b);
      acc += Vec3d(t[0], t[1], t[2]) * w;
    }
  return acc;
}

Vec3d texel(const EnvMap& m, int i, int j) {
  const float* t = m.texel(i, j);
  return {t[0], t[1], t[2]};
}

// Within 3 texels of a diagonal of clover's squares, where its two parametrisations meet.
bool nearDiagonal(int i, int j, const detail::Parts& p) {
  const int G = kRenderGuard, N = p.pw - 2 * G;
  const double a = ((i % p.pw) + 0.5 - G) * kPi / N - kHalfPi,
               b = kHalfPi - (j + 0.5 - G) * kPi / N;
  return std::abs(std::abs(b) - std::abs(a)) < 3.0 * kPi / N;
}

double maxDiff(const Vec3d& a, const Vec3d& b) {
  return std::max({std::abs(a.x - b.x), std::abs(a.y - b.y), std::abs(a.z - b.z)});
}

// The definition, texel by texel, in double: inside a part's band the four quarter-texel
// centres at the same local coordinates of the finer part; the two outer texels a side through
// their directions.
TEST(Levels, EveryLayoutsNextLevelIsItsDefinition) {
  for (LayoutKind k : kAllLayouts) {
    SCOPED_TRACE(std::string(layoutName(k)));
    const EnvMap fine = test::fill(Layout::fromDelta(k, 0.023, kRenderGuard), test::detailed(0.3));
    const EnvMap coarse = nextLevel(fine);
    ASSERT_EQ(coarse.layout, Layout::fromDelta(k, 0.046, kRenderGuard));
    const detail::Parts pf = detail::partsOf(fine.layout), pc = detail::partsOf(coarse.layout);
    const int G = kRenderGuard;
    const double sx = double(pf.pw - 2 * G) / (pc.pw - 2 * G),
                 sy = double(pf.ph - 2 * G) / (pc.ph - 2 * G);
    double worstInside = 0, worstOuter = 0;
    int outer = 0;
    for (int j = 0; j < coarse.height(); ++j)
      for (int i = 0; i < coarse.width(); ++i) {
        const int li = i % pc.pw, lj = j % pc.ph;
        // Both taps of both quarter-texel centres inside the finer part, along each axis.
        auto within = [&](int c, double scale, int finerPart) {
          for (const double q : {0.25, 0.75}) {
            const double x = G + (c + q - G) * scale - 0.5;
            if (std::floor(x) < 0 || std::floor(x) + 1 >= finerPart) return false;
          }
          return true;
        };
        // Clover's two parametrisations meet on its squares' diagonals: exact within 3 texels.
        const bool diagonal = k == LayoutKind::Clover && nearDiagonal(i, j, pc);
        const bool inside = within(li, sx, pf.pw) && within(lj, sy, pf.ph) && !diagonal;
        Vec3d want(0.0);
        for (int q = 0; q < 4; ++q) {
          const double qx = 0.25 + 0.5 * (q & 1), qy = 0.25 + 0.5 * (q >> 1);
          if (inside) {
            want += bilinearAt(fine, (i / pc.pw) * pf.pw + G + (li + qx - G) * sx,
                               (j / pc.ph) * pf.ph + G + (lj + qy - G) * sy);
          } else {
            want += test::lookup(fine, coarse.layout.direction(i + qx, j + qy));
          }
        }
        want *= 0.25;
        const double d = maxDiff(texel(coarse, i, j), want) / std::max(1.0, want.x);
        (inside ? worstInside : worstOuter) = std::max(inside ? worstInside : worstOuter, d);
        outer += !inside;
      }
    EXPECT_LT(worstInside, 1e-6);
    EXPECT_LT(worstOuter, 1e-6);
    // Two or three texels a side of every part (three where rounding makes the finer part a
    // little less than twice as wide).
    if (k == LayoutKind::Clover) continue;
    EXPECT_GE(outer, pc.nx * pc.ny * (pc.pw * pc.ph - (pc.pw - 4) * (pc.ph - 4)));
    EXPECT_LE(outer, pc.nx * pc.ny * (pc.pw * pc.ph - (pc.pw - 6) * (pc.ph - 6)));
  }
}

// Every stored texel holds its direction's radiance: so does every texel of the next level, the
// guard band and the redundant region included, to the accuracy of a box filter of the texel
// (smooth content). Not the outer two texels a side, which take their taps through toPixel as
// before (checked above), nor the corners of the band, nor clover's band and diagonals: there the
// quarter-texel directions lie far apart (its texels differ from their centre's radiance by up to
// a quarter, with the old per-quarter mapping as with this filter).
TEST(Levels, EveryTexelHoldsItsDirectionsRadiance) {
  for (LayoutKind k : kAllLayouts) {
    const EnvMap fine = test::fill(Layout::fromDelta(k, 0.01, kRenderGuard), test::smooth);
    const EnvMap coarse = nextLevel(fine);
    const EnvMap exact = test::fill(coarse.layout, test::smooth);
    const detail::Parts pc = detail::partsOf(coarse.layout);
    double worst = 0;
    for (int j = 0; j < coarse.height(); ++j)
      for (int i = 0; i < coarse.width(); ++i) {
        const int li = i % pc.pw, lj = j % pc.ph;
        if (li < 2 || lj < 2 || li >= pc.pw - 2 || lj >= pc.ph - 2) continue;
        const int G = kRenderGuard;
        if ((li < G || li >= pc.pw - G) && (lj < G || lj >= pc.ph - G)) continue;  // a corner
        if (k == LayoutKind::Clover && (coarse.layout.inGuard(i, j) || nearDiagonal(i, j, pc)))
          continue;
        worst = std::max(worst, maxDiff(texel(coarse, i, j), texel(exact, i, j)));
      }
    EXPECT_LT(worst, 2e-3) << layoutName(k);
  }
}

TEST(Levels, TheSameTexelsWhateverTheThreadCount) {
  const EnvMap fine =
      test::fill(Layout::fromDelta(LayoutKind::Cross, 0.01, kRenderGuard), test::detailed(0.2));
  const EnvMap many = nextLevel(fine);
  EnvMap one;
  tbb::task_arena(1).execute([&] { one = nextLevel(fine); });
  EXPECT_EQ(one.rgb, many.rgb);
}

TEST(Levels, AConstantMapStaysConstant) {
  for (LayoutKind k : kAllLayouts) {
    EnvMap m = EnvMap::allocate(Layout::fromDelta(k, 0.03, kRenderGuard));
    std::fill(m.rgb.begin(), m.rgb.end(), 0.75f);
    const EnvMap c = nextLevel(m);
    for (float v : c.rgb) ASSERT_NEAR(v, 0.75f, 1e-6f) << layoutName(k);
  }
}

// What a half file stores of every texel of m (as the writers round).
EnvMap roundedToHalf(EnvMap m) {
  for (float& v : m.rgb) v = float(Imath::half(std::clamp(v, -65504.0f, 65504.0f)));
  return m;
}

// The band writer's chain: each level streamed into the next (NextLevelStream handing its rows
// over), read back in bands of another height with its exact texels filled in by finishRows
// (in any order of bands), and streamed into the level after it, is nextLevel of the whole
// level as stored, bit for bit, for every layout, half and float, down to the coarsest level.
TEST(Levels, StreamedCoarserLevelsAreNextLevelOfTheWholeLevel) {
  for (LayoutKind k : kAllLayouts)
    for (const bool half : {false, true}) {
      SCOPED_TRACE(std::string(layoutName(k)) + (half ? " half" : " float"));
      EnvMap finer = test::fill(Layout::fromDelta(k, 0.012, kRenderGuard), test::detailed(0.15));
      for (std::size_t i = 0; i < finer.rgb.size(); i += 991) finer.rgb[i] = 1.0e5f;  // > half
      if (half) finer = roundedToHalf(std::move(finer));
      const std::vector<Layout> layouts = levelLayouts(finer.layout);
      ASSERT_GE(layouts.size(), 4u);
      for (std::size_t level = 1; level < layouts.size(); ++level) {
        SCOPED_TRACE("level " + std::to_string(level));
        EnvMap expected = nextLevel(finer);
        if (half) expected = roundedToHalf(std::move(expected));
        // The coarser rows as handed over, their exact texels left as they come.
        EnvMap got = allocateEnvMap(layouts[level], Fill::Zero);
        const std::size_t w3 = std::size_t(got.width()) * 3;
        NextLevelStream s(finer.layout, half, [&](int y0, int rows, const void* texels) {
          for (std::size_t i = 0; i < std::size_t(rows) * w3; ++i)
            got.rgb[std::size_t(y0) * w3 + i] =
                half ? float(static_cast<const Imath::half*>(texels)[i])
                     : static_cast<const float*>(texels)[i];
        });
        const int band = 3 + int(level);  // bands that end anywhere in a part
        for (int y = 0; y < finer.height(); y += band)
          s.addRows(y, std::min(band, finer.height() - y), finer.texel(0, y));
        EXPECT_THROW(s.finishRows(0, 1, got.texel(0, 0)), std::logic_error);
        s.finishExact();
        // Read back in bands of 5 from the last one up.
        const int h = got.height();
        for (int y = (h - 1) / 5 * 5; y >= 0; y -= 5)
          s.finishRows(y, std::min(5, h - y), got.texel(0, y));
        ASSERT_EQ(got.layout, expected.layout);
        ASSERT_EQ(std::memcmp(got.rgb.data(), expected.rgb.data(), got.rgb.size() * sizeof(float)),
                  0);
        got.meta = finer.meta;
        finer = std::move(got);
      }
    }
}

// What bytesHeld counts grows with the level's edges, not its area: a map 4 times as wide
// holds about 4 times as much, and at a 16K panorama's size a small part of its coarser level
// whole.
TEST(Levels, AStreamHoldsItsExactTexelsNotTheLevel) {
  for (LayoutKind k : kAllLayouts) {
    const Layout small = Layout::fromWidth(k, 4096, kRenderGuard);
    const Layout large = Layout::fromWidth(k, 16384, kRenderGuard);
    const std::int64_t a = NextLevelStream::bytesHeld(small, false, 0);
    const std::int64_t b = NextLevelStream::bytesHeld(large, false, 0);
    EXPECT_GT(a, 0) << layoutName(k);
    EXPECT_LT(b, 6 * a) << layoutName(k);
    EXPECT_LT(b, levelLayouts(large)[1].texelCount() * 12 / 4) << layoutName(k);
  }
}

}  // namespace
}  // namespace occ
