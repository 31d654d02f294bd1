// The mip chain (engine/maps/levels.hpp): nextLevel's texels against its definition in every
// layout (the separable box filter through each part's parametrisation; the outer guard texels
// through their directions), against the radiance of the directions, and the same texels
// whatever the thread count.
#include "engine/maps/levels.hpp"
#include "engine/maps/convert_detail.hpp"
#include "tests/maps/maps_test_util.hpp"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>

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

}  // namespace
}  // namespace occ
