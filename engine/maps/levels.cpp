#include "engine/maps/levels.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>

namespace occ {

std::vector<Layout> levelLayouts(const Layout& base) {
  std::vector<Layout> out{base};
  while (out.back().delta() * 2.0 <= kCoarsestLevelDelta)
    out.push_back(Layout::fromDelta(base.kind(), out.back().delta() * 2.0, base.guard()));
  return out;
}

namespace {

// Bilinear tap at continuous pixel coordinates, clamped to the image (double: off the hot path).
void bilinear(const EnvMap& m, double px, double py, double rgb[3]) {
  const int w = m.width(), h = m.height();
  const double x = std::clamp(px - 0.5, 0.0, double(w - 1));
  const double y = std::clamp(py - 0.5, 0.0, double(h - 1));
  const int i = std::min(int(x), std::max(w - 2, 0)), j = std::min(int(y), std::max(h - 2, 0));
  const double fx = x - i, fy = y - j;
  const int i1 = std::min(i + 1, w - 1), j1 = std::min(j + 1, h - 1);
  const float *a = m.texel(i, j), *b = m.texel(i1, j), *c = m.texel(i, j1), *d = m.texel(i1, j1);
  for (int k = 0; k < 3; ++k)
    rgb[k] = (1 - fy) * ((1 - fx) * double(a[k]) + fx * double(b[k])) +
             fy * ((1 - fx) * double(c[k]) + fx * double(d[k]));
}

}  // namespace

EnvMap nextLevel(const EnvMap& finer) {
  EnvMap lv = allocateEnvMap(
      Layout::fromDelta(finer.layout.kind(), finer.layout.delta() * 2.0, finer.layout.guard()),
      Fill::None);
  lv.meta = finer.meta;
  const int w = lv.width(), h = lv.height();
  tbb::parallel_for(0, h, [&](int j) {
    for (int i = 0; i < w; ++i) {
      double sum[3] = {0, 0, 0};
      for (int q = 0; q < 4; ++q) {
        const Vec3d d = lv.layout.direction(i + 0.25 + 0.5 * (q & 1), j + 0.25 + 0.5 * (q >> 1));
        const Vec2d p = finer.layout.toPixel(d);
        double c[3];
        bilinear(finer, p.x, p.y, c);
        for (int k = 0; k < 3; ++k) sum[k] += c[k];
      }
      float* o = lv.texel(i, j);
      for (int k = 0; k < 3; ++k) o[k] = float(0.25 * sum[k]);
    }
  });
  return lv;
}

}  // namespace occ
