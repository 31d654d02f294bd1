// The resampling filters (convert.hpp, ResampleFilter) on synthetic inputs that make their
// failures visible: a constant (constant in, constant out), a delta and a step (no value outside
// the source's range, no ringing beside an HDR edge), a small disc far above half's range (round,
// no dark halo, its energy kept) and the total radiance. Every filter, at the default delta and
// at 1 / sqrt 2 of it (twice the texels), to cross and octahedral.
#include "engine/maps/convert.hpp"
#include "engine/maps/convert_detail.hpp"
#include "engine/maps/resample_source.hpp"
#include "tests/maps/maps_test_util.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <vector>

namespace occ {
namespace {

using test::fill;

constexpr int kW = 512;

EnvMap latlong(const test::Radiance& f) {
  return fill(Layout::fromWidth(LayoutKind::LatLong, kW, 0), f);
}

struct Case {
  ResampleFilter filter;
  LayoutKind layout;
  double deltaScale;
  std::string name() const {
    return std::string(resampleFilterName(filter)) + " " + std::string(layoutName(layout)) +
           " delta x " + std::to_string(deltaScale);
  }
};

std::vector<Case> cases() {
  std::vector<Case> c;
  for (const ResampleFilter f : kAllResampleFilters)
    for (const LayoutKind k : {LayoutKind::Cross, LayoutKind::Octahedral})
      for (const double s : {1.0, 1.0 / std::sqrt(2.0)}) c.push_back({f, k, s});
  return c;
}

EnvMap convertCase(const EnvMap& src, const Case& c) {
  return convert(src, Layout::fromDelta(c.layout, c.deltaScale * kTwoPi / kW), {}, nullptr,
                 c.filter);
}

// The smallest and largest value of every stored texel's channels.
std::pair<float, float> range(const EnvMap& m) {
  const auto [lo, hi] = std::minmax_element(m.rgb.begin(), m.rgb.end());
  return {*lo, *hi};
}

const Vec3d kSun = glm::normalize(Vec3d(0.3, 0.6, -0.7));

// A disc of `radius` radians at `value` on a sky of 1.
Vec3d disc(const Vec3d& d, double radius, double value) {
  return Vec3d(std::acos(std::clamp(glm::dot(d, kSun), -1.0, 1.0)) < radius ? value : 1.0);
}

TEST(ConvertFilter, ConstantInGivesConstantOut) {
  const EnvMap src = latlong([](const Vec3d&) { return Vec3d(0.7, 3.0, 12000.0); });
  for (const Case& c : cases()) {
    const EnvMap out = convertCase(src, c);
    double worst = 0;
    for (int j = 0; j < out.height(); ++j)
      for (int i = 0; i < out.width(); ++i) {
        const float* t = out.texel(i, j);
        worst = std::max({worst, std::abs(t[0] / 0.7 - 1), std::abs(t[1] / 3.0 - 1),
                          std::abs(t[2] / 12000.0 - 1)});
      }
    EXPECT_LT(worst, 1e-6) << c.name();  // float rounding of weights summing to one
  }
}

// A delta: one source texel at 1e6 on 1. Nothing below the sky (no negative lobe survives),
// nothing above the delta, and its energy kept.
TEST(ConvertFilter, DeltaStaysInTheSourceRangeAndKeepsItsEnergy) {
  EnvMap src = latlong([](const Vec3d&) { return Vec3d(1.0); });
  const int di = 300, dj = 90;
  for (int k = 0; k < 3; ++k) src.texel(di, dj)[k] = 1e6f;
  const double inMean = mapStats(src).meanRgb.x - 1.0;
  for (const Case& c : cases()) {
    const EnvMap out = convertCase(src, c);
    const auto [lo, hi] = range(out);
    EXPECT_GE(lo, 1.0f - 1e-6f) << c.name();
    EXPECT_LE(hi, 1e6f * (1 + 1e-6f)) << c.name();
    // A single texel is not band-limited: the footprint's 2 x 2 samples integrate it to about
    // 2 % (the box filter's own quadrature: 0.980 to cross at delta / sqrt 2).
    EXPECT_NEAR((mapStats(out).meanRgb.x - 1.0) / inMean, 1.0, 0.025) << c.name();
  }
}

// An HDR step (0.01 below the horizon of a tilted plane, 50 above): no ringing, every texel in
// [0.01, 50], and the texels two source texels or more from the edge exactly the side's value.
TEST(ConvertFilter, NoRingingBesideAnHdrStep) {
  const Vec3d n = glm::normalize(Vec3d(0.2, 1.0, 0.3));
  auto step = [&](const Vec3d& d) { return Vec3d(glm::dot(d, n) > 0 ? 50.0 : 0.01); };
  const EnvMap src = latlong(step);
  const double texel = kTwoPi / kW;
  for (const Case& c : cases()) {
    const EnvMap out = convertCase(src, c);
    const auto [lo, hi] = range(out);
    EXPECT_GE(lo, 0.01f * (1 - 1e-6f)) << c.name();
    EXPECT_LE(hi, 50.0f * (1 + 1e-6f)) << c.name();
    double farWorst = 0;
    for (int j = 0; j < out.height(); ++j)
      for (int i = 0; i < out.width(); ++i) {
        if (!out.layout.used(i, j)) continue;
        const Vec3d d = out.layout.texelDirection(i, j);
        // 3 source texels (each up to 1.4 x texel here, near the poles more: skip those).
        if (std::abs(d.y) > 0.9 ||
            std::abs(std::asin(std::clamp(glm::dot(d, n), -1.0, 1.0))) < 6 * texel)
          continue;
        farWorst = std::max(farWorst, std::abs(out.texel(i, j)[0] / step(d).x - 1));
      }
    EXPECT_LT(farWorst, 1e-5) << c.name();
  }
}

// A sun of radius 1.5 source texels at 1e5 (above half's 65504) on a sky of 1: it stays round
// (no texel below the sky around it: no dark halo), it is no brighter than itself, its energy
// is kept within 1 % and the total within 0.5 %.
TEST(ConvertFilter, SmallHdrSunKeepsItsEnergyWithNoDarkHalo) {
  const double radius = 1.5 * kTwoPi / kW;
  const EnvMap src = latlong([&](const Vec3d& d) { return disc(d, radius, 1e5); });
  const MapStats in = mapStats(src);
  std::printf("  %-40s %12s %12s %12s\n", "case", "total", "sun energy", "min/sky");
  for (const Case& c : cases()) {
    const EnvMap out = convertCase(src, c);
    const MapStats s = mapStats(out);
    const auto [lo, hi] = range(out);
    const double total = s.meanRgb.x / in.meanRgb.x, sun = (s.meanRgb.x - 1) / (in.meanRgb.x - 1);
    std::printf("  %-40s %12.5f %12.5f %12.7f\n", c.name().c_str(), total, sun, double(lo));
    EXPECT_GE(lo, 1.0f - 1e-6f) << c.name();
    EXPECT_LE(hi, 1e5f * (1 + 1e-6f)) << c.name();
    EXPECT_NEAR(total, 1.0, 0.005) << c.name();
    EXPECT_NEAR(sun, 1.0, 0.01) << c.name();
  }
}

// The same small disc at every brightness from a highlight (3 x the sky) to a sun: no dark ring
// at any, the map's total within 0.5 % and the disc's own energy within 1 %, on catmull-rom's
// cubic (below 30 x the sky) as on the box filter it fades to. The separable clamp keeps a disc
// 3 source texels across within 0.53 % at twice the texels (measured 1.0042 cross, 1.0053
// octahedral); a 2 x 2 clamp of the whole tap gained 1.7 % (docs/measurements.md, "Resampling
// filters").
TEST(ConvertFilter, DiscsOfEveryBrightnessKeepTheirEnergy) {
  const double radius = 1.5 * kTwoPi / kW;
  std::printf("  %-40s %9s %12s %12s\n", "case", "disc", "disc energy", "min/sky");
  for (const double value : {3.0, 10.0, 30.0, 100.0, 300.0, 1e3, 3e3, 1e4, 1e5}) {
    const EnvMap src = latlong([&](const Vec3d& d) { return disc(d, radius, value); });
    const double in = mapStats(src).meanRgb.x - 1;
    for (const Case& c : cases()) {
      const EnvMap out = convertCase(src, c);
      const double e = (mapStats(out).meanRgb.x - 1) / in;
      const float lo = range(out).first;
      const double total = mapStats(out).meanRgb.x / (in + 1);
      std::printf("  %-40s %9.0f %12.5f %12.7f\n", c.name().c_str(), value, e, double(lo));
      EXPECT_NEAR(e, 1.0, 0.01) << c.name() << " disc " << value;
      EXPECT_NEAR(total, 1.0, 0.005) << c.name() << " disc " << value;
      EXPECT_GE(lo, 1.0f - 1e-6f) << c.name() << " disc " << value;
    }
  }
}

// The resampler's fast paths for catmull-rom (resample.cpp: sharpInside) compute the texels
// they fill as the general path does (sharpTexel, the filter's definition), bit for bit by
// construction: the same positions in double, the same float operations in the same order.
// Checked on a source with what the filter treats apart (waves 3 texels long, an HDR step, a
// sun far above half's range, a bulb near a pole whose range of about 30 means is within the
// fade: the clamp, alpha 1, 0 and between, the box blend), to every layout at the default delta,
// the source's and 2.5 times it (several shrunk-box taps a texel), from a latlong source (taps
// wrapping over the seam and the poles, its polar levels) and from a cross with its guard band, and
// from a rotated source. Bound: 1e-6 of the texel's value (float rounding, if a compiler fused some
// multiply-adds and not others); measured: every texel identical. The fast path must fill most
// texels (else it is not what is measured).
TEST(ConvertFilter, CatmullRomFastPathsAreTheGeneralPath) {
  const Vec3d n = glm::normalize(Vec3d(0.2, 1.0, 0.3));
  const Vec3d bulb = glm::normalize(Vec3d(0.05, 1.0, 0.08));
  const auto waves = test::detailed(3 * kTwoPi / kW);
  const auto radiance = [&](const Vec3d& d) {
    Vec3d v = waves(d) * (glm::dot(d, n) > 0 ? 50.0 : 0.01);
    v += disc(d, 1.5 * kTwoPi / kW, 1e5) - Vec3d(1.0);
    if (std::acos(std::clamp(glm::dot(d, bulb), -1.0, 1.0)) < 2.5 * kTwoPi / kW) v += Vec3d(1e3);
    return v;
  };
  const EnvMap ll = latlong(radiance);
  const EnvMap cross = convert(ll, Layout::fromDelta(LayoutKind::Cross, kTwoPi / kW, kRenderGuard));
  const Mat3d tilt = horizonRotation(0.3, 0.2);
  struct Source {
    const EnvMap* map;
    Mat3d rotation;
    const char* name;
  };
  for (const Source& s : {Source{&ll, Mat3d(1.0), "latlong"}, Source{&cross, Mat3d(1.0), "cross"},
                          Source{&ll, tilt, "latlong rotated"}}) {
    const detail::RipLevels rip =
        s.map->layout.kind() == LayoutKind::LatLong
            ? detail::latlongRipLevels(*s.map, nullptr, 0)
            : detail::RipLevels{
                  {},
                  {detail::SourceLevel{s.map->rgb.data(), s.map->rgb.data(), s.map->width(),
                                       s.map->height(), s.map->height(),
                                       std::size_t(s.map->width()) * 3}}};
    const float mean = detail::sourceMean(*s.map);
    for (const LayoutKind k : {LayoutKind::Cross, LayoutKind::CrossEA, LayoutKind::Clover,
                               LayoutKind::Octahedral, LayoutKind::Cube, LayoutKind::LatLong})
      for (const double scale : {1 / std::sqrt(2.0), 1.0, 2.5}) {
        const Layout dst = Layout::fromDelta(k, scale * kTwoPi / kW);
        auto fill = [&](detail::ResamplePaths paths, float init) {
          std::vector<float> out(std::size_t(dst.texelCount()) * 3, init);
          const auto r = detail::makeRowResampler(
              s.map->layout, dst, rip.levels, ResampleFilter::CatmullRom, mean, s.rotation, paths);
          const ProgressFn none;
          detail::ProgressCounter counter(none, 1);
          r->fill(0, dst.height(), out.data(), counter);
          return out;
        };
        const std::vector<float> general = fill(detail::ResamplePaths::General, 0.0f);
        const std::vector<float> fast =
            fill(detail::ResamplePaths::Fast, std::numeric_limits<float>::quiet_NaN());
        std::size_t filled = 0, identical = 0;
        double worst = 0;
        for (std::size_t t = 0; t < general.size(); t += 3) {
          if (std::isnan(fast[t])) continue;
          ++filled;
          identical += std::memcmp(&fast[t], &general[t], 3 * sizeof(float)) == 0;
          for (std::size_t c = t; c < t + 3; ++c)
            worst = std::max(worst, std::abs(double(fast[c]) - general[c]) /
                                        std::max(std::abs(double(general[c])), 1e-30));
        }
        const std::string name = std::string(s.name) + " -> " + std::string(layoutName(k)) +
                                 " delta x " + std::to_string(scale);
        const std::size_t texels = general.size() / 3;
        std::printf("  %-40s fast %7zu of %7zu texels, %7zu identical, worst %.3g\n", name.c_str(),
                    filled, texels, identical, worst);
        EXPECT_GT(filled, texels / 2) << name;
        EXPECT_LE(worst, 1e-6) << name;
      }
  }
}

}  // namespace
}  // namespace occ
