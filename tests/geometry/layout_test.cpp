// The storage layouts (engine/geometry/layout.hpp): round trips, ownership, used region, solid angle.
#include "engine/geometry/layout.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace occ {
namespace {

double angleBetween(const Vec3d& a, const Vec3d& b) {
  return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

std::vector<Vec3d> fibonacciSphere(int n) {
  std::vector<Vec3d> dirs;
  dirs.reserve(n);
  const double golden = kPi * (3 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double y = 1 - (i + 0.5) * 2 / n, r = std::sqrt(1 - y * y);
    dirs.push_back({r * std::cos(i * golden), y, r * std::sin(i * golden)});
  }
  return dirs;
}

// The hard places of docs/geometry.md ("Seam, leaf tips and the theta wrap"): axes, leaf tips,
// seam, theta wrap, tiny and huge vectors.
std::vector<Vec3d> extremeDirections() {
  std::vector<Vec3d> d;
  for (int a = 0; a < 3; ++a)
    for (double s : {1.0, -1.0}) {
      Vec3d v(0);
      v[a] = s;
      d.push_back(v);
    }
  const double e = 1e-7, t = 1e-300, sub = std::numeric_limits<double>::denorm_min();
  for (double sx : {1.0, -1.0})
    for (double sy : {1.0, -1.0})
      for (double sz : {1.0, -1.0}) {
        d.push_back({sx * 0.3, sy * 0.5, sz * 0.5});             // on the seam |y| = |z|
        d.push_back({sx * 0.3, sy * 0.5, sz * (0.5 + e)});       // just on the XZ side
        d.push_back({sx * 0.3, sy * (0.5 + e), sz * 0.5});       // just on the XY side
        d.push_back({sx, sy * e, sz * e});                       // near a leaf tip
        d.push_back({sx, sy * t, sz * t});                       // very near a leaf tip
        d.push_back({sx, sy * 1e-4, sz * 2e-4});
        d.push_back({sx * e, sy, sz * e});                       // near the poles of latlong
        d.push_back({sx * sub, sy * sub, sz * 2 * sub});         // subnormal, unnormalised
        d.push_back({sx * 1e300, sy * 2e299, sz * 3e299});       // huge
      }
  d.push_back({1, 0, 1e-300});   // theta wrap
  d.push_back({1, 0, -1e-300});
  d.push_back({1, 1e-300, 0});
  d.push_back({1, -1e-300, 0});
  return d;
}

class EveryLayout : public ::testing::TestWithParam<LayoutKind> {};

TEST_P(EveryLayout, RoundTripDouble) {
  const Layout l = Layout::fromDelta(GetParam(), 0.01);
  for (const Vec3d& d : fibonacciSphere(50000)) {
    const Vec2d p = l.toPixel(d);
    ASSERT_LT(angleBetween(l.direction(p.x, p.y), d), 1e-12) << d.x << " " << d.y << " " << d.z;
  }
  for (const Vec3d& d : extremeDirections()) {
    const Vec2d p = l.toPixel(d);
    ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y));
    ASSERT_LT(angleBetween(l.direction(p.x, p.y), safeNormalize(d)), 1e-12)
        << d.x << " " << d.y << " " << d.z;
  }
}

TEST_P(EveryLayout, RoundTripFloatWithin1e6Radians) {
  // The hot path runs toPixel<float>; at the finest resolution a user is likely to pick.
  for (double delta : {0.01, kTwoPi / 4096}) {
    const Layout l = Layout::fromDelta(GetParam(), delta);
    double worst = 0;
    auto check = [&](const Vec3d& d0) {
      const Vec3d d = safeNormalize(d0);
      const Vec2<float> p = l.visit([&](const auto& m) { return m.toPixel(Vec3<float>(d)); });
      ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y));
      worst = std::max(worst, angleBetween(l.direction(p.x, p.y), d));
    };
    for (const Vec3d& d : fibonacciSphere(50000)) check(d);
    for (const Vec3d& d : extremeDirections()) check(d);
    EXPECT_LT(worst, 1e-6) << layoutName(GetParam()) << " delta " << delta;
  }
}

TEST_P(EveryLayout, EveryDirectionLandsInOrNextToTheUsedRegion) {
  const Layout l = Layout::fromDelta(GetParam(), 0.02);
  auto check = [&](const Vec3d& d) {
    const Vec2d p = l.toPixel(d);
    int i = int(std::floor(p.x)), j = int(std::floor(p.y));
    // latlong without guard: longitude pi (straight back) is x = W, the wrap point of x = 0, and
    // the poles are the image's top and bottom edges.
    if (GetParam() == LayoutKind::LatLong) {
      if (i == l.width()) i = 0;
      if (j == l.height()) j = l.height() - 1;
    }
    ASSERT_GE(i, 0);
    ASSERT_GE(j, 0);
    ASSERT_LT(i, l.width());
    ASSERT_LT(j, l.height());
    if (GetParam() == LayoutKind::LatLong) return;  // no guard: the poles' rows hold every lambda
    // Bilinear and bicubic taps (2 texels each way) stay inside the image.
    ASSERT_GE(p.x, 2.0);
    ASSERT_GE(p.y, 2.0);
    ASSERT_LE(p.x, l.width() - 2.0);
    ASSERT_LE(p.y, l.height() - 2.0);
    // The texel is used, or at the mask's edge with a used neighbour (its centre belongs to the
    // other cylinder): inside the guard band of valid texels, never further.
    bool near = false;
    for (int dj = -1; dj <= 1 && !near; ++dj)
      for (int di = -1; di <= 1 && !near; ++di) near = l.used(i + di, j + dj);
    ASSERT_TRUE(near) << layoutName(GetParam()) << " " << d.x << " " << d.y << " " << d.z;
  };
  for (const Vec3d& d : fibonacciSphere(20000)) check(d);
  for (const Vec3d& d : extremeDirections()) check(d);
}

TEST_P(EveryLayout, UsedTexelsOwnTheirCentreDirectionExactlyOnce) {
  // Texel centres of the used region map back to themselves: each direction has one home.
  const Layout l = Layout::fromDelta(GetParam(), 0.05);
  for (int j = 0; j < l.height(); ++j)
    for (int i = 0; i < l.width(); ++i) {
      if (!l.used(i, j)) continue;
      const Vec2d p = l.toPixel(l.texelDirection(i, j));
      ASSERT_NEAR(p.x, i + 0.5, 1e-9) << i << "," << j;
      ASSERT_NEAR(p.y, j + 0.5, 1e-9) << i << "," << j;
    }
}

TEST_P(EveryLayout, GuardTexelsContinueTheirPart) {
  // The guard band holds valid texels: within one part of the packing (a cylinder map, a square,
  // a face) neighbouring texels, guard included, are about one texel apart on the sphere, so
  // taps that reach into the band read the continuation of the map, not garbage.
  const double delta = 0.03;
  const Layout l = Layout::fromDelta(GetParam(), delta, 4);
  const int G = 4;
  auto part = [&](int i, int j) {
    switch (GetParam()) {
      case LayoutKind::Cross:
      case LayoutKind::CrossEA: return j / (l.height() / 2);
      case LayoutKind::Clover:
      case LayoutKind::Octahedral: return i / (l.width() / 2);
      case LayoutKind::Cube: return i / (l.width() / 6);
      default: return 0;
    }
  };
  int guardPairs = 0;
  for (int j = 0; j < l.height(); ++j)
    for (int i = 0; i < l.width(); ++i)
      for (auto [di, dj] : {std::pair{1, 0}, {0, 1}}) {
        const int i2 = i + di, j2 = j + dj;
        if (i2 >= l.width() || j2 >= l.height() || part(i, j) != part(i2, j2)) continue;
        if (!l.inGuard(i, j) && !l.inGuard(i2, j2)) continue;
        if (GetParam() == LayoutKind::Clover) {
          // The clover's unused gap between the leaves has two interpretations (XZ where
          // |b| <= |a|); compare texels on the same side of the diagonal only.
          const double n = l.width() / 2 - 2 * G, sq = l.width() / 2;
          auto side = [&](int x, int y) {  // -1, +1, or 0 within a texel of the diagonal
            const double a = std::fmod(x + 0.5, sq) - G - n / 2, b = y + 0.5 - G - n / 2;
            const double m = std::abs(a) - std::abs(b);
            return m > 1.01 ? 1 : m < -1.01 ? -1 : 0;
          };
          if (side(i, j) != side(i2, j2) || side(i, j) == 0) continue;
        }
        if (GetParam() == LayoutKind::LatLong &&
            (j < G + 1 || j2 > l.height() - G - 2))
          continue;  // rows at and beyond the poles converge to a point by design
        ++guardPairs;
        ASSERT_LT(angleBetween(l.texelDirection(i, j), l.texelDirection(i2, j2)), 2.5 * delta)
            << layoutName(GetParam()) << " " << i << "," << j << " -> " << i2 << "," << j2;
      }
  EXPECT_GT(guardPairs, 100);
}

TEST_P(EveryLayout, SolidAnglesSumToFourPi) {
  const bool masked = GetParam() == LayoutKind::Cross || GetParam() == LayoutKind::Clover ||
                      GetParam() == LayoutKind::CrossEA;
  const std::vector<double> deltas = {0.001, 0.0023, 0.005, 0.01, 0.02, 0.05};
  for (double delta : deltas) {
    const Layout l = Layout::fromDelta(GetParam(), delta);
    double centre = 0, exact = 0;
    bool hasExact = true;
    for (int j = 0; j < l.height(); ++j)
      for (int i = 0; i < l.width(); ++i) {
        if (!l.used(i, j)) continue;
        centre += l.solidAngle(i, j);
        if (auto e = l.solidAngleExact(i, j)) {
          exact += *e;
        } else {
          hasExact = false;
        }
      }
    if (masked) {
      EXPECT_NEAR(centre, kFourPi, 3 * delta) << layoutName(GetParam()) << " delta " << delta;
    } else if (hasExact) {
      EXPECT_NEAR(exact, kFourPi, 1e-9) << layoutName(GetParam()) << " delta " << delta;
      EXPECT_NEAR(centre, kFourPi, 2 * delta * delta * 10) << layoutName(GetParam());
    } else {
      EXPECT_NEAR(centre, kFourPi, 3 * delta) << layoutName(GetParam()) << " delta " << delta;
    }
  }
}

TEST_P(EveryLayout, CentreRuleAgreesWithExactIntegralToSecondOrder) {
  const Layout l = Layout::fromDelta(GetParam(), 0.01);
  for (int j = 0; j < l.height(); j += 7)
    for (int i = 0; i < l.width(); i += 5)
      if (auto e = l.solidAngleExact(i, j)) {
        ASSERT_NEAR(l.solidAngle(i, j) / *e, 1.0, 0.01 * 0.01 * 2) << i << "," << j;
      }
}

INSTANTIATE_TEST_SUITE_P(Layouts, EveryLayout, ::testing::ValuesIn(kAllLayouts),
                         [](const auto& info) {
                           std::string n(layoutName(info.param));
                           for (char& c : n)
                             if (c == '-') c = '_';
                           return n;
                         });

TEST(Layout, SizesFromDelta) {
  const double d = 0.01;
  EXPECT_EQ(Layout::fromDelta(LayoutKind::Cross, d, 0).width(), 628);
  EXPECT_EQ(Layout::fromDelta(LayoutKind::Cross, d, 0).height(), 400);
  EXPECT_EQ(Layout::fromDelta(LayoutKind::Octahedral, d, 0).width(), 628);
  EXPECT_EQ(Layout::fromDelta(LayoutKind::Octahedral, d, 0).height(), 314);
  EXPECT_EQ(Layout::fromDelta(LayoutKind::LatLong, d).width(), 628);
  EXPECT_EQ(Layout::fromDelta(LayoutKind::LatLong, d).height(), 314);
  EXPECT_EQ(Layout::fromDelta(LayoutKind::Cube, d, 0).width(), 1200);
  EXPECT_EQ(Layout::fromDelta(LayoutKind::CrossEA, d, 0).height(), 2 * 141);
  // --width N means delta = 2 pi / N whatever the layout; latlong stays W x W/2.
  const Layout ll = Layout::fromWidth(LayoutKind::LatLong, 2048, 0);
  EXPECT_EQ(ll.width(), 2048);
  EXPECT_EQ(ll.height(), 1024);
  EXPECT_EQ(Layout::fromWidth(LayoutKind::Cross, 2048, 4).width(), 2048 + 8);
  EXPECT_THROW(Layout::fromDelta(LayoutKind::Cross, 0.0), std::invalid_argument);
  EXPECT_THROW(Layout::fromDelta(LayoutKind::Cross, -1.0), std::invalid_argument);
  EXPECT_THROW(Layout::fromDelta(LayoutKind::Cross, std::nan("")), std::invalid_argument);
  EXPECT_THROW(Layout::fromDelta(LayoutKind::Cross, 1e-9), std::invalid_argument);
}

TEST(Layout, NamesRoundTrip) {
  for (LayoutKind k : kAllLayouts) EXPECT_EQ(parseLayoutKind(layoutName(k)), k);
  EXPECT_FALSE(parseLayoutKind("sphere").has_value());
}

TEST(Layout, ZeroAndNanDirectionsLookForward) {
  for (LayoutKind k : kAllLayouts) {
    const Layout l = Layout::fromDelta(k, 0.02);
    const Vec2d f = l.toPixel(kForward);
    EXPECT_EQ(l.toPixel(Vec3d(0)), f);
    EXPECT_EQ(l.toPixel(Vec3d(std::nan(""), 1, 2)), f);
  }
}

TEST(Layout, TexelSolidAngleRangeOnTheCylinder) {
  // 1 : 2^(-3/2) between the equator and v = +-1 (docs/geometry.md, "The two cylinders").
  const Layout l = Layout::fromDelta(LayoutKind::Cross, 0.001, 0);
  const int H = l.height() / 2, W = l.width();
  const double top = l.solidAngle(W / 4, 0), mid = l.solidAngle(W / 4, H / 2);
  EXPECT_NEAR(mid / top, std::pow(2.0, 1.5), 0.01);
}

}  // namespace
}  // namespace occ
