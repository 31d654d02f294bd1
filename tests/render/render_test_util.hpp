// Shared helpers of the render tests: analytic maps and a double-precision reference renderer.
#pragma once

#include "engine/render/raycaster.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

namespace occ::testing {

// A smooth analytic radiance (different per channel), about 1 everywhere.
inline Vec3d smoothRadiance(const Vec3d& d0) {
  const Vec3d d = safeNormalize(d0);
  return {1.0 + 0.4 * std::sin(3.0 * d.x + 1.0) * std::cos(2.0 * d.y),
          1.0 + 0.3 * d.z + 0.2 * d.x * d.y, 0.8 + 0.3 * std::cos(2.5 * d.y + d.z)};
}

// A map of `kind` at delta, guard kRenderGuard, each texel (guard included) the radiance of its
// direction times `scale`.
inline EnvMap analyticMap(LayoutKind kind, double delta,
                          const std::function<Vec3d(const Vec3d&)>& f = smoothRadiance,
                          double scale = 1.0) {
  EnvMap m = EnvMap::allocate(Layout::fromDelta(kind, delta, kRenderGuard));
  for (int j = 0; j < m.height(); ++j)
    for (int i = 0; i < m.width(); ++i) {
      const Vec3d c = f(m.layout.texelDirection(i, j)) * scale;
      float* t = m.texel(i, j);
      t[0] = float(c.x), t[1] = float(c.y), t[2] = float(c.z);
    }
  return m;
}

// Bilinear (the paper's UV interpolation) in double at continuous pixel coordinates of a level,
// with the renderer's clamping rules.
inline Vec3d referenceBilinear(const RenderMap::Level& lv, double px, double py) {
  const int w = lv.layout.width(), h = lv.layout.height();
  const double x = std::clamp(px - 0.5, 0.0, double(w - 1));
  const double y = std::clamp(py - 0.5, 0.0, double(h - 1));
  const int i = std::min(int(x), w - 2), j = std::min(int(y), h - 2);
  const double fx = x - i, fy = y - j;
  auto at = [&](int a, int b) {
    const float* t = lv.rgba.data() + (std::size_t(b) * w + a) * 4;
    return Vec3d(t[0], t[1], t[2]);
  };
  return (1 - fy) * ((1 - fx) * at(i, j) + fx * at(i + 1, j)) +
         fy * ((1 - fx) * at(i, j + 1) + fx * at(i + 1, j + 1));
}

// The double-precision reference: one ray per pixel centre (pixelRay), Layout::toPixel in double,
// bilinear in double, on mip level `level`.
inline Frame referenceRender(const RenderMap& map, const Camera& cam0, int w, int h,
                             int level = 0) {
  const Camera cam = applyLimits(cam0, hardLimits());
  const auto& lv = map.levels()[std::size_t(level)];
  Frame f;
  f.width = w, f.height = h;
  f.rgb.resize(std::size_t(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const Vec2d p = lv.layout.toPixel(pixelRay(cam, w, h, x + 0.5, y + 0.5));
      const Vec3d c = referenceBilinear(lv, p.x, p.y);
      float* o = f.rgb.data() + (std::size_t(y) * w + x) * 3;
      o[0] = float(c.x), o[1] = float(c.y), o[2] = float(c.z);
    }
  return f;
}

inline bool allFinite(const Frame& f) {
  return std::all_of(f.rgb.begin(), f.rgb.end(), [](float v) { return std::isfinite(v); });
}

inline double maxRelDiff(const Frame& a, const Frame& b) {
  double m = 0;
  for (std::size_t k = 0; k < a.rgb.size(); ++k) {
    const double d = std::abs(double(a.rgb[k]) - b.rgb[k]) /
                     std::max(std::abs(double(b.rgb[k])), 1e-300);
    m = std::max(m, d);
  }
  return m;
}

}  // namespace occ::testing
