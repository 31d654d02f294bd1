#include "engine/maps/levels.hpp"

#include "engine/maps/convert_detail.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <vector>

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

// One axis of the box filter: for each texel index of the coarser level along it (the whole
// image: every part along this axis has the same size), the finer texels it averages and their
// weights, or none when a tap would need a texel beyond the finer part's band.
struct Axis {
  struct Taps {
    int first = 0, n = 0;  // finer indices first .. first + n - 1
    float w[4] = {0, 0, 0, 0};
  };
  std::vector<Taps> taps;  // n == 0: outside the finer band
};

// Part p's local coordinate c (guard included, texel centres at +0.5) of a part of nc interior
// texels maps to the finer part's G + (c - G) nf / nc: the same parameter of the part.
Axis axis(int parts, int coarsePart, int finerPart, int guard) {
  Axis a;
  a.taps.resize(std::size_t(parts) * std::size_t(coarsePart));
  const double scale = double(finerPart - 2 * guard) / double(coarsePart - 2 * guard);
  for (int p = 0; p < parts; ++p)
    for (int c = 0; c < coarsePart; ++c) {
      Axis::Taps t;
      int idx[4];
      double w[4];
      bool inside = true;
      for (int q = 0; q < 2; ++q) {
        const double x = guard + (c + 0.25 + 0.5 * q - guard) * scale - 0.5;
        const int i = int(std::floor(x));
        const double f = x - i;
        idx[2 * q] = i, idx[2 * q + 1] = i + 1;
        w[2 * q] = 0.5 * (1 - f), w[2 * q + 1] = 0.5 * f;
        inside = inside && i >= 0 && i + 1 < finerPart;
      }
      if (inside) {
        t.first = std::min(idx[0], idx[2]);
        t.n = std::max(idx[1], idx[3]) - t.first + 1;
        double sum[4] = {0, 0, 0, 0};
        for (int k = 0; k < 4; ++k) sum[idx[k] - t.first] += w[k];
        for (int k = 0; k < t.n; ++k) t.w[k] = float(sum[k]);
        t.first += p * finerPart;
      }
      a.taps[std::size_t(p) * std::size_t(coarsePart) + std::size_t(c)] = t;
    }
  return a;
}

}  // namespace

EnvMap nextLevel(const EnvMap& finer) {
  const Layout& fl = finer.layout;
  EnvMap lv =
      allocateEnvMap(Layout::fromDelta(fl.kind(), fl.delta() * 2.0, fl.guard()), Fill::None);
  lv.meta = finer.meta;
  const int w = lv.width(), h = lv.height(), fw = finer.width();
  const detail::Parts pf = detail::partsOf(fl), pc = detail::partsOf(lv.layout);
  const Axis ax = axis(pc.nx, pc.pw, pf.pw, fl.guard());
  const Axis ay = axis(pc.ny, pc.ph, pf.ph, fl.guard());
  // Clover's squares are two parametrisations, split by their diagonals |b| = |a| (the XZ part
  // where |b| <= |a|, the XY part beyond), which disagree there: texels within 3 texels of a
  // diagonal take the exact path too. (Octahedral's warp makes the two agree on the diagonals.)
  const bool clover = fl.kind() == LayoutKind::Clover;
  const int N = pc.pw - 2 * fl.guard();
  auto nearDiagonal = [&](int i, int j) {
    const double x = (i % pc.pw) + 0.5 - fl.guard(), y = j + 0.5 - fl.guard();
    const double a = x * kPi / N - kHalfPi, b = kHalfPi - y * kPi / N;
    return std::abs(std::abs(b) - std::abs(a)) < 3.0 * kPi / N;
  };
  tbb::parallel_for(tbb::blocked_range<int>(0, h, 4), [&](const tbb::blocked_range<int>& r) {
    std::vector<float> row(std::size_t(fw) * 3);
    for (int j = r.begin(); j != r.end(); ++j) {
      const Axis::Taps& ty = ay.taps[std::size_t(j)];
      if (ty.n > 0) {
        // The finer rows this row reaches, blended into one; then its texels along x.
        const float* s = finer.texel(0, ty.first);
        for (std::size_t k = 0; k < row.size(); ++k) row[k] = ty.w[0] * s[k];
        for (int b = 1; b < ty.n; ++b) {
          s = finer.texel(0, ty.first + b);
          for (std::size_t k = 0; k < row.size(); ++k) row[k] += ty.w[b] * s[k];
        }
      }
      for (int i = 0; i < w; ++i) {
        const Axis::Taps& tx = ax.taps[std::size_t(i)];
        float* o = lv.texel(i, j);
        if (ty.n > 0 && tx.n > 0 && !(clover && nearDiagonal(i, j))) {
          const float* b = row.data() + std::size_t(tx.first) * 3;
          float c[3] = {tx.w[0] * b[0], tx.w[0] * b[1], tx.w[0] * b[2]};
          for (int a = 1; a < tx.n; ++a)
            for (int k = 0; k < 3; ++k) c[k] += tx.w[a] * b[3 * a + k];
          o[0] = c[0], o[1] = c[1], o[2] = c[2];
          continue;
        }
        // The outer guard texels, whose taps would leave the finer band (and clover's
        // diagonals): the mean of four bilinear taps of the finer level at the directions of
        // the quarter-texel centres.
        double sum[3] = {0, 0, 0};
        for (int q = 0; q < 4; ++q) {
          const Vec3d d = lv.layout.direction(i + 0.25 + 0.5 * (q & 1), j + 0.25 + 0.5 * (q >> 1));
          const Vec2d p = fl.toPixel(d);
          double c[3];
          bilinear(finer, p.x, p.y, c);
          for (int k = 0; k < 3; ++k) sum[k] += c[k];
        }
        for (int k = 0; k < 3; ++k) o[k] = float(0.25 * sum[k]);
      }
    }
  });
  return lv;
}

}  // namespace occ
