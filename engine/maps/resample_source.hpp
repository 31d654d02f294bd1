// The source side of the resampler (engine/maps/resample.cpp): the levels it samples (the source
// image and, for a latlong source, copies box-filtered along x for the polar caps) and the taps
// of a level in SSE lanes (bilinear; clamped Catmull-Rom, with its fast path's batch of taps and
// its blend with the box filter). Internal to the maps module.
#pragma once

#include "engine/maps/env_map.hpp"
#include "engine/maps/resample_filter.hpp"

#include <immintrin.h>  // SSE (the x86-64 baseline): a texel tap in one register

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <vector>

namespace occ::detail {

// One level of the source: the source image itself (level 0) or, for a latlong source, a copy
// with its columns box-filtered 2^l : 1 (a "rip map" in x only). Latlong rows near the poles hold
// many texels for a small solid angle, so a texel of the destination covers many of them along x
// and few along y; on the level where its footprint is about as wide as high a few taps suffice.
// Only the polar caps need a coarser level, so level l holds only the `cap` rows nearest each
// pole (rows [0, cap) and [h - cap, h)); level 0 holds every row (cap = h). Pixel coordinates of
// level 0 become x' = x / 2^l on level l (rows are unchanged).
//
// A latlong source has no guard band (wrap = true): taps wrap its columns and continue over the
// poles (row -1 is row 0 half a turn round), so conversion never copies the source. Any other
// source has a guard band of at least 2 texels that toPixel stays inside: there taps clamp, which
// never changes a tap of a valid direction and only makes a wrong coordinate harmless.
struct SourceLevel {
  const float* top;     // row 0
  const float* bottom;  // row h - cap (== top + (h - cap) * stride for a full level)
  int w = 0, h = 0, cap = 0;
  std::size_t stride = 0;  // floats per row
  double xScale = 1.0;
  bool wrap = false;

  bool full() const { return cap >= h; }
  const float* row(int r) const {
    return r < cap ? top + std::size_t(r) * stride : bottom + std::size_t(r - (h - cap)) * stride;
  }
  // Whether rows [r0, r1] are all stored (inside one cap or a full level).
  bool holdsRows(double r0, double r1) const {
    return full() || r1 < double(cap) || r0 >= double(h - cap);
  }
  // A texel at any integer position: wrapped over the seam and the poles, or clamped.
  const float* texel(int i, int j) const {
    if (wrap) {
      if (j < 0) j = -1 - j, i += w / 2;
      if (j >= h) j = 2 * h - 1 - j, i += w / 2;
      j = std::clamp(j, 0, h - 1);
      i = ((i % w) + w) % w;
    } else {
      i = std::clamp(i, 0, w - 1);
      j = std::clamp(j, 0, h - 1);
    }
    return row(j) + std::size_t(i) * 3;
  }
};

// Texels are 3 floats; the fast paths load 4 (one SSE register, the 4th lane is the next texel's
// red and is ignored), so they only run where one more float follows within the row.
inline __m128 load3(const float* t) {
  return _mm_loadu_ps(t);
}
inline __m128 load3Safe(const float* t) {
  return _mm_setr_ps(t[0], t[1], t[2], 0.0f);
}
inline void store3(float* o, __m128 v) {
  alignas(16) float f[4];
  _mm_store_ps(f, v);
  o[0] = f[0], o[1] = f[1], o[2] = f[2];
}
inline __m128 madd(__m128 a, float w, __m128 acc) {
  return _mm_add_ps(acc, _mm_mul_ps(a, _mm_set1_ps(w)));
}

// Tap coordinates (texel centres at +0.5, already shifted by -0.5) are clamped first, so that NaN
// lands on the lower bound and the integer conversion is always defined: rows to [-2, h + 2];
// columns of a wrapping source to one turn either side (Resampler::unwrap moves positions by
// whole turns), otherwise to [-2, w + 2]. max first: maxps returns its second operand for NaN.
inline void clampCoords(const SourceLevel& s, __m128& x, __m128& y) {
  const float w = float(s.w);
  x = _mm_min_ps(_mm_max_ps(x, _mm_set1_ps(s.wrap ? -w - 2.0f : -2.0f)),
                 _mm_set1_ps(s.wrap ? 2.0f * w + 2.0f : w + 2.0f));
  y = _mm_min_ps(_mm_max_ps(y, _mm_set1_ps(-2.0f)), _mm_set1_ps(float(s.h) + 2.0f));
}

// The 2 x 2 texels from (i, j): p, p1 (row j), q, q1 (row j + 1), with 4-float loads inside the
// image, through SourceLevel::texel across the seam, a pole or the border.
inline void texels2x2(const SourceLevel& s, int i, int j, __m128 t[4]) {
  if (i >= 0 && j >= 0 && i + 2 < s.w && j + 1 < s.h) {
    const float* a = s.row(j) + std::size_t(i) * 3;
    const float* b = s.row(j + 1) + std::size_t(i) * 3;
    t[0] = load3(a), t[1] = load3(a + 3), t[2] = load3(b), t[3] = load3(b + 3);
  } else {
    t[0] = load3Safe(s.texel(i, j)), t[1] = load3Safe(s.texel(i + 1, j));
    t[2] = load3Safe(s.texel(i, j + 1)), t[3] = load3Safe(s.texel(i + 1, j + 1));
  }
}

// One bilinear tap at continuous pixel coordinates (texel centres at +0.5), in SSE lanes (the
// clamps above are what make NaN harmless).
// The cell (i, j) of a tap at continuous pixel coordinates (texel centres at +0.5), clamped
// (clampCoords), and the fractions fx, fy within it.
struct Cell {
  int i, j;
  float fx, fy;
};
inline Cell cellOf(const SourceLevel& s, float px, float py) {
  __m128 x = _mm_set1_ps(px - 0.5f), y = _mm_set1_ps(py - 0.5f);
  clampCoords(s, x, y);
  // floor with SSE2: truncate, then step down where that rounded up (negative fractions).
  __m128i ix = _mm_cvttps_epi32(x), iy = _mm_cvttps_epi32(y);
  ix = _mm_add_epi32(ix, _mm_castps_si128(_mm_cmpgt_ps(_mm_cvtepi32_ps(ix), x)));
  iy = _mm_add_epi32(iy, _mm_castps_si128(_mm_cmpgt_ps(_mm_cvtepi32_ps(iy), y)));
  return {_mm_cvtsi128_si32(ix), _mm_cvtsi128_si32(iy),
          _mm_cvtss_f32(_mm_sub_ps(x, _mm_cvtepi32_ps(ix))),
          _mm_cvtss_f32(_mm_sub_ps(y, _mm_cvtepi32_ps(iy)))};
}

inline __m128 tap(const SourceLevel& s, float px, float py) {
  const Cell c = cellOf(s, px, py);
  const float fx = c.fx, fy = c.fy;
  __m128 t[4];
  texels2x2(s, c.i, c.j, t);
  __m128 acc = _mm_mul_ps(t[0], _mm_set1_ps((1 - fx) * (1 - fy)));
  acc = madd(t[1], fx * (1 - fy), acc);
  acc = madd(t[2], (1 - fx) * fy, acc);
  return madd(t[3], fx * fy, acc);
}

// The taps a resampling filter averages over a texel's footprint (convert.hpp, ResampleFilter),
// chosen at compile time. Bilinear: the 2 x 2 tap above, averaged over a box of the whole
// footprint (the box filter). CatmullRom: the 4 x 4 Catmull-Rom cubic, averaged over a box
// shrunk by the cubic's width (boxWidth: one tap at the texel's centre where the texel is no
// larger than the source's), so the cubic reconstructs where the texel is small and the box
// integrates where it is large, continuously between. Safe for HDR two ways. Each tap is clamped
// in the cubic's separable form: every row's cubic to the range of its two inner texels, then
// the column's cubic of those rows to the range of the two inner rows, so that no value leaves
// the range of the 2 x 2 texels around the tap and no sun gets a dark halo (and a small disc
// keeps its energy: a 2 x 2 clamp of the whole tap instead removes the cubic's dark ring in
// all-sky cells but keeps part of its overshoot, +1.7 % of a disc 3 texels across). And the
// cubic is used only where its 4 x 4 texels' range
// (max - min, per channel) is small beside the source's mean radiance: the texel is the box
// filter's plus alpha times the sharp one's difference from it, alpha 1 up to a range of
// kSharpRange means and 0 from kBilinearRange means, linear between (the least over the
// texel's taps). A sun is the box filter's, whose integral over the footprint keeps its energy;
// a ratio of max to min instead of the range would take the sharpness from every dark region
// of a photograph.
struct BilinearTap {
  static constexpr bool kFastPaths = true;   // the resampler's SIMD 2 x 2 and separable paths
  static constexpr bool kShrinkBox = false;  // the box is the whole footprint
  __m128 at(const SourceLevel& s, float px, float py) const { return tap(s, px, py); }
};

// Four floats in SSE lanes with the arithmetic of a float, so that one template computes the
// same values (to the last bit: the same IEEE operations in the same order) for one fraction
// or four.
struct Float4 {
  __m128 v;
  Float4() = default;
  explicit Float4(float f) : v(_mm_set1_ps(f)) {}
  explicit Float4(__m128 x) : v(x) {}
  friend Float4 operator+(Float4 a, Float4 b) { return Float4(_mm_add_ps(a.v, b.v)); }
  friend Float4 operator-(Float4 a, Float4 b) { return Float4(_mm_sub_ps(a.v, b.v)); }
  friend Float4 operator*(Float4 a, Float4 b) { return Float4(_mm_mul_ps(a.v, b.v)); }
  friend Float4 operator-(Float4 a) { return Float4(_mm_xor_ps(a.v, _mm_set1_ps(-0.0f))); }
};

struct CatmullRomTap {
  static constexpr bool kFastPaths = false;  // not bilinear's: its own (Resampler::sharpInside)
  static constexpr bool kShrinkBox = true;
  static constexpr float kSharpRange = 32.0f, kBilinearRange = 128.0f;
  // The box over the footprint of `extent` source texels, shrunk by the cubic's own width (one
  // source texel): sqrt(extent^2 - 1), so that box and cubic together span about the footprint;
  // none (one tap at the texel's centre) where the texel is no larger than the source's.
  static double boxWidth(double extent) { return std::sqrt(std::max(extent * extent - 1.0, 0.0)); }
  float mean = 1.0f;  // the source's mean radiance (sourceMean), > 0
  // The weights of the texels at -1, 0, 1, 2 from the cell's first, at fraction t (a float, or
  // four in a Float4).
  template <class F>
  static void weights(F t, F w[4]) {
    const F t2 = t * t, t3 = t2 * t;
    w[0] = F(0.5f) * (-t3 + F(2.0f) * t2 - t);
    w[1] = F(0.5f) * (F(3.0f) * t3 - F(5.0f) * t2) + F(1.0f);
    w[2] = F(0.5f) * (F(-3.0f) * t3 + F(4.0f) * t2 + t);
    w[3] = F(0.5f) * (t3 - t2);
  }
  // The tap clamped to the range of the 2 x 2 texels around it; alpha lowered (per channel) to
  // the fade of the 4 x 4 texels' range.
  __m128 at(const SourceLevel& s, float px, float py, __m128& alpha) const {
    const Cell c = cellOf(s, px, py);
    const int i = c.i, j = c.j;
    float wx[4], wy[4];
    weights(c.fx, wx);
    weights(c.fy, wy);
    if (i >= 1 && j >= 1 && i + 3 < s.w && j + 2 < s.h) {
      const float* r[4];
      for (int b = 0; b < 4; ++b) r[b] = s.row(j - 1 + b) + std::size_t(i - 1) * 3;
      return combine([&](int a, int b) { return load3(r[b] + 3 * a); }, wx, wy, alpha);
    }
    return combine([&](int a, int b) { return load3Safe(s.texel(i - 1 + a, j - 1 + b)); }, wx, wy,
                   alpha);
  }
  // Taps inside a level (cells [1, w - 4] x [1, h - 3], rows r0 on stored from `base`, stride
  // floats apart), `per` to a texel: the sum of taps [k * per, (k + 1) * per) into acc[k], with
  // alpha[k] lowered from 1 over them. Their cells and weights four at a time in SSE lanes, each
  // tap then as `at` computes it (cellOf's floor is a truncation for these positive
  // coordinates): the same values bit for bit. px, py: count positions (a multiple of per, at
  // most kBatch), then copies of the first up to a multiple of 4.
  static constexpr int kBatch = kMaxSamples * kMaxSamples;
  void sumInside(const float* base, std::ptrdiff_t stride, int r0, const float* px, const float* py,
                 int count, int per, __m128* acc, __m128* alpha) const {
    alignas(16) float wx[4][kBatch], wy[4][kBatch];
    alignas(16) std::int32_t cx[kBatch], cy[kBatch];
    const __m128 half = _mm_set1_ps(0.5f);
    for (int t = 0; t < count; t += 4) {
      const __m128 x = _mm_sub_ps(_mm_load_ps(px + t), half),
                   y = _mm_sub_ps(_mm_load_ps(py + t), half);
      const __m128i ix = _mm_cvttps_epi32(x), iy = _mm_cvttps_epi32(y);
      _mm_store_si128(reinterpret_cast<__m128i*>(cx + t), ix);
      _mm_store_si128(reinterpret_cast<__m128i*>(cy + t), iy);
      Float4 w[4];
      weights(Float4(_mm_sub_ps(x, _mm_cvtepi32_ps(ix))), w);
      for (int k = 0; k < 4; ++k) _mm_store_ps(wx[k] + t, w[k].v);
      weights(Float4(_mm_sub_ps(y, _mm_cvtepi32_ps(iy))), w);
      for (int k = 0; k < 4; ++k) _mm_store_ps(wy[k] + t, w[k].v);
    }
    for (int t = 0, k = 0; t < count; ++k) {
      acc[k] = _mm_setzero_ps(), alpha[k] = _mm_set1_ps(1.0f);
      for (int e = 0; e < per; ++e, ++t) {
        const float* p = base + (cy[t] - 1 - r0) * stride + (cx[t] - 1) * 3;
        const float tx[4] = {wx[0][t], wx[1][t], wx[2][t], wx[3][t]};
        const float ty[4] = {wy[0][t], wy[1][t], wy[2][t], wy[3][t]};
        acc[k] = _mm_add_ps(
            acc[k],
            combine([&](int a, int b) { return load3(p + b * stride + 3 * a); }, tx, ty, alpha[k]));
      }
    }
  }
  // The tap from its 4 x 4 texels, texel(a, b) at a - 1, b - 1 from the cell's first (at and
  // the resampler's fast path share it: the same sums in the same order).
  template <class Texel>
  __m128 combine(const Texel& texel, const float wx[4], const float wy[4], __m128& alpha) const {
    __m128 cubic = _mm_setzero_ps(), lo2 = cubic, hi2 = cubic;
    __m128 lo4 = _mm_set1_ps(std::numeric_limits<float>::infinity()),
           hi4 = _mm_set1_ps(-std::numeric_limits<float>::infinity());
    for (int b = 0; b < 4; ++b) {
      __m128 t[4];
      for (int a = 0; a < 4; ++a) t[a] = texel(a, b);
      __m128 row = _mm_mul_ps(t[0], _mm_set1_ps(wx[0]));
      for (int a = 1; a < 4; ++a) row = madd(t[a], wx[a], row);
      // The row's cubic clamped to the range of its two inner texels, as in one dimension.
      row = _mm_min_ps(_mm_max_ps(row, _mm_min_ps(t[1], t[2])), _mm_max_ps(t[1], t[2]));
      cubic = madd(row, wy[b], cubic);
      // Pairwise (a short dependency chain): the same least and greatest values, but for the
      // sign of a zero, which their difference below does not see.
      lo4 = _mm_min_ps(lo4, _mm_min_ps(_mm_min_ps(t[0], t[1]), _mm_min_ps(t[2], t[3])));
      hi4 = _mm_max_ps(hi4, _mm_max_ps(_mm_max_ps(t[0], t[1]), _mm_max_ps(t[2], t[3])));
      // The column's clamp: the range of the two inner rows' clamped cubics.
      if (b == 1) lo2 = hi2 = row;
      if (b == 2) lo2 = _mm_min_ps(lo2, row), hi2 = _mm_max_ps(hi2, row);
    }
    // alpha = clamp((kBilinearRange * mean - (hi4 - lo4)) / ((kBilinearRange - kSharpRange) *
    // mean), 0, 1).
    const __m128 range = _mm_sub_ps(hi4, lo4);
    const __m128 a = _mm_min_ps(
        _mm_max_ps(_mm_mul_ps(_mm_sub_ps(_mm_set1_ps(kBilinearRange * mean), range),
                              _mm_set1_ps(1.0f / ((kBilinearRange - kSharpRange) * mean))),
                   _mm_setzero_ps()),
        _mm_set1_ps(1.0f));
    alpha = _mm_min_ps(alpha, a);
    return _mm_min_ps(_mm_max_ps(cubic, lo2), hi2);
  }
};

// The sharp taps' sum `acc` (of `taps` taps) as a texel: their mean where alpha is 1, else
// blended with the box filter's texel.
template <class Pos>
__m128 blendWithBox(const SourceLevel& lv, __m128 acc, __m128 alpha, int taps, const Box& fu,
                    const Box& fv, int i, int j, int ni, int nj, const Pos& pos) {
  acc = _mm_mul_ps(acc, _mm_set1_ps(1.0f / float(taps)));
  if ((_mm_movemask_ps(_mm_cmplt_ps(alpha, _mm_set1_ps(1.0f))) & 7) == 0) return acc;
  __m128 box = _mm_setzero_ps();
  for (int b = 0; b < fv.k; ++b) {
    const double v = fv.at<BilinearTap>(j, b, nj);
    for (int a = 0; a < fu.k; ++a) {
      const Vec2d q = pos(fu.at<BilinearTap>(i, a, ni), v);
      box = _mm_add_ps(box, tap(lv, float(q.x), float(q.y)));
    }
  }
  box = _mm_mul_ps(box, _mm_set1_ps(1.0f / float(fu.k * fv.k)));
  return _mm_add_ps(box, _mm_mul_ps(alpha, _mm_sub_ps(acc, box)));
}

// The x-only box-filtered levels of a latlong map without guard band: each halves the columns of
// the one below (while that count is even and at least 32) and keeps the rows of the polar caps
// where a destination texel can be more than about 1.5 * 2^l times wider than high in source
// texels (cos(latitude) <= 1.5 / 2^l, plus two rows): the only rows levelFor can pick it for.
// They are stored in `scratch` when it is large enough (convert lends the part of the output
// that is filled last, whose pages are faulted in anyway: fresh pages are what the levels
// cost on a virtual machine), else in a buffer of their own.
struct RipLevels {
  TexelBuffer own;
  std::vector<SourceLevel> levels;  // level 0 (the source) first
};

RipLevels latlongRipLevels(const EnvMap& src, float* scratch, std::size_t scratchFloats);

// The source rows that destination row jj of a separable block (filtered by fy along y) reaches,
// blended by its weights into `row` (the source's width): rows beyond a pole are the rows on the
// far side, half a turn round (SourceLevel::texel).
void blendRows(const SourceLevel& s, const Filter1D& fy, int jj, float* row);

// The mean of the channels of every 16th texel of every 16th row (at least 1e-6; the scale
// CatmullRomTap compares its ranges with).
float sourceMean(const EnvMap& src);

}  // namespace occ::detail
