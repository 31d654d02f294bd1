// The ray caster's texel taps through residency (internal to engine/render: included only by
// raycaster.cpp, compiled with the SIMD flags). Every sampling mode is a footprint of texels
// around a first texel (i, j) plus fractions: prepareTaps computes (i, j), the fractions and the
// tile lookup of a chunk of lanes at once (SIMD); lanes whose footprint lies inside one resident
// tile take tapFast, the others slowTap, which looks each tap's tile up on its own. Both combine
// the loaded texels through the same function (combine), so they give the same bits.
#pragma once

#include "engine/maps/tile_cache.hpp"
#include "engine/render/raycaster.hpp"
#include "engine/render/simd_mapping.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>

// The texel taps use SSE (the x86-64 baseline): an RGBA float texel is one 16-byte load.
#include <immintrin.h>

namespace occ::render {

using Px = __m128;
inline Px loadPx(const float* p) {
  return _mm_loadu_ps(p);
}
inline Px zero() {
  return _mm_setzero_ps();
}
inline Px splat(float a) {
  return _mm_set1_ps(a);
}
inline Px add(Px a, Px b) {
  return _mm_add_ps(a, b);
}
inline Px sub(Px a, Px b) {
  return _mm_sub_ps(a, b);
}
inline Px mul(Px a, Px b) {
  return _mm_mul_ps(a, b);
}
inline Px madd(Px a, float w, Px acc) {
  return _mm_add_ps(acc, _mm_mul_ps(a, _mm_set1_ps(w)));
}
inline Px pmax0(Px a) {
  return _mm_max_ps(a, _mm_setzero_ps());
}
inline void storeAcc(float* o, Px a) {
  _mm_store_ps(o, a);
}
inline Px loadAcc(const float* o) {
  return _mm_load_ps(o);
}

// Coordinate clamps: NaN-safe (a NaN compares false and lands on the lower bound) and keeping
// every tap inside the image; the guard band makes them no-ops for valid directions.
inline float clampf(float x, float lo, float hi) {
  x = x > lo ? x : lo;
  return x < hi ? x : hi;
}

// Catmull-Rom weights for the fraction t: interpolating, so bicubic keeps the texel values.
inline void catmullRom(float t, float w[4]) {
  const float t2 = t * t, t3 = t2 * t;
  w[0] = 0.5f * (-t3 + 2.0f * t2 - t);
  w[1] = 0.5f * (3.0f * t3 - 5.0f * t2 + 2.0f);
  w[2] = 0.5f * (-3.0f * t3 + 4.0f * t2 + t);
  w[3] = 0.5f * (t3 - t2);
}

// A level as the hot loop addresses it (detail::LevelTexels, with the mask and size at hand).
struct Texels {
  const float* base;
  const std::int32_t* pages;
  int shift, mask, tilesX, stride, w, h;
  std::uint32_t firstTile;
};

// The footprint of a mode: taps from lo texels before the first to hi after, per axis; lin: the
// axis is interpolated (coordinates shifted by half a texel, a fraction kept).
template <Sampling S>
struct Foot {
  static constexpr bool linX =
      S == Sampling::U || S == Sampling::Bilinear || S == Sampling::Bicubic;
  static constexpr bool linY =
      S == Sampling::V || S == Sampling::Bilinear || S == Sampling::Bicubic;
  static constexpr int lo = S == Sampling::Bicubic ? 1 : 0;
  static constexpr int hiX = S == Sampling::Bicubic ? 2 : linX ? 1 : 0;
  static constexpr int hiY = S == Sampling::Bicubic ? 2 : linY ? 1 : 0;
};

// The first texel and the fractions of a tap at continuous pixel coordinates (texel centres at
// +0.5), one lane: the scalar form of prepareTaps, operation for operation.
template <Sampling S>
inline void tapCoords(const Texels& t, float px, float py, int& i, int& j, float& fx, float& fy) {
  using F = Foot<S>;
  const float x = clampf(F::linX ? px - 0.5f : px, float(F::lo), float(t.w - 1 - F::lo));
  const float y = clampf(F::linY ? py - 0.5f : py, float(F::lo), float(t.h - 1 - F::lo));
  i = int(x), j = int(y);
  if constexpr (F::linX) i = std::min(i, t.w - 1 - F::hiX), fx = x - float(i);
  if constexpr (F::linY) j = std::min(j, t.h - 1 - F::hiY), fy = y - float(j);
}

// The paper's four modes (Fig. 9) and bicubic from the footprint's texels: tap(a, b) is the
// texel a columns right of and b rows below the footprint's first.
template <Sampling S, class Tap>
inline Px combine(const Tap& tap, float fx, float fy) {
  if constexpr (S == Sampling::Point) {
    return tap(0, 0);
  } else if constexpr (S == Sampling::U) {  // linear in u, nearest in v
    return madd(tap(1, 0), fx, mul(tap(0, 0), splat(1.0f - fx)));
  } else if constexpr (S == Sampling::V) {  // nearest in u, linear in v
    return madd(tap(0, 1), fy, mul(tap(0, 0), splat(1.0f - fy)));
  } else if constexpr (S == Sampling::Bilinear) {  // the paper's UV interpolation
    const Px a = tap(0, 0), b = tap(1, 0), c = tap(0, 1), d = tap(1, 1);
    const Px top = add(a, mul(splat(fx), sub(b, a)));
    const Px bot = add(c, mul(splat(fx), sub(d, c)));
    return add(top, mul(splat(fy), sub(bot, top)));
  } else {  // Bicubic (Catmull-Rom), 4 x 4 taps; clamped at 0 (its lobes can undershoot)
    float wx[4], wy[4];
    catmullRom(fx, wx);
    catmullRom(fy, wy);
    Px acc = zero();
    for (int b = 0; b < 4; ++b) {
      Px row = mul(tap(0, b), splat(wx[0]));
      row = madd(tap(1, b), wx[1], row);
      row = madd(tap(2, b), wx[2], row);
      row = madd(tap(3, b), wx[3], row);
      acc = madd(row, wy[b], acc);
    }
    return pmax0(acc);
  }
}

// The tiles a band of rows touched and missed, handed to the frame's TileUse with the repeats a
// band makes filtered out (a lane mostly lands in the tile of the lane before). No allocation.
class BandLog {
 public:
  explicit BandLog(TileUse* use) : use_(use) { std::memset(recent_, 0xff, sizeof recent_); }
  void touch(std::uint32_t key) {
    if (key == lastTouch_) return;
    lastTouch_ = key;
    std::uint32_t& r = recent_[key & 127];
    if (r == key) return;
    r = key;
    if (use_) use_->touch(key);
  }
  void miss(std::uint32_t key) {
    if (key == lastMiss_) return;
    lastMiss_ = key;
    if (use_) use_->miss(key);
  }

 private:
  TileUse* use_;
  std::uint32_t lastTouch_ = ~0u, lastMiss_ = ~0u;
  std::uint32_t recent_[128];
};

// The lanes of a boolean batch as bits.
inline unsigned laneBits(const simd::IBatch::batch_bool_type& b) {
#if defined(__AVX2__)
  static_assert(simd::kLanes == 8);
  return unsigned(_mm256_movemask_ps(_mm256_castsi256_ps(b)));
#else
  static_assert(simd::kLanes == 4);
  return unsigned(_mm_movemask_ps(_mm_castsi128_ps(b)));
#endif
}

// Texel index (of the footprint's first texel, from t.base) and fractions of n lanes, 8 at a
// time (the clamps, float -> int conversions and tile lookups are most of a tap's cost), leaving
// the loads to the per-lane loop. Returns the lanes (bit k: lane k) that must take slowTap: a
// footprint across a tile edge or in a tile that is not resident. Records the tiles of the
// others as touched.
template <Sampling S>
inline std::uint64_t prepareTaps(const Texels& t, const float* cx, const float* cy, int n,
                                 std::int32_t* idx, float* fx, float* fy, BandLog& log) {
  using B = simd::Batch;
  using I = simd::IBatch;
  using F = Foot<S>;
  const B xLo(float(F::lo)), xHi(float(t.w - 1 - F::lo));
  const B yLo(float(F::lo)), yHi(float(t.h - 1 - F::lo));
  const I iMax(t.w - 1 - F::hiX), jMax(t.h - 1 - F::hiY);
  const I mask(t.mask), tilesX(t.tilesX), stride(t.stride), origin(F::lo * t.stride + F::lo);
  alignas(64) std::int32_t tiles[simd::kLanes];
  std::uint64_t slow = 0;
  for (int k = 0; k < n; k += simd::kLanes) {
    B x = B::load_aligned(cx + k), y = B::load_aligned(cy + k);
    if constexpr (F::linX) x = x - B(0.5f);
    if constexpr (F::linY) y = y - B(0.5f);
    // max first: a NaN lane becomes the lower bound (maxps returns its second operand for NaN).
    x = xsimd::min(xsimd::max(x, xLo), xHi);
    y = xsimd::min(xsimd::max(y, yLo), yHi);
    I i = xsimd::to_int(x), j = xsimd::to_int(y);  // truncation = floor for x >= 0
    if constexpr (F::linX) {
      i = xsimd::min(i, iMax);
      (x - xsimd::to_float(i)).store_aligned(fx + k);
    }
    if constexpr (F::linY) {
      j = xsimd::min(j, jMax);
      (y - xsimd::to_float(j)).store_aligned(fy + k);
    }
    const I tile = (j >> t.shift) * tilesX + (i >> t.shift);
    const I lx = i & mask, ly = j & mask;
    const std::int32_t t0 = tile.get(0);
    const bool oneTile = xsimd::all(tile == I(t0));
    const I off = oneTile ? I(t.pages[t0]) : I::gather(t.pages, tile);
    (off + ly * stride + lx - origin).store_aligned(idx + k);
    auto ok = off >= I(0);
    if constexpr (F::lo > 0) ok = ok && lx >= I(F::lo) && ly >= I(F::lo);
    if constexpr (F::hiX > 0) ok = ok && lx <= I(t.mask - F::hiX);
    if constexpr (F::hiY > 0) ok = ok && ly <= I(t.mask - F::hiY);
    const int valid = std::min(simd::kLanes, n - k);
    const unsigned bad = ~laneBits(ok) & ((1u << valid) - 1u);
    slow |= std::uint64_t(bad) << k;
    if (oneTile && bad == 0 && valid == simd::kLanes) {
      log.touch(t.firstTile + std::uint32_t(t0));
    } else {
      tile.store_aligned(tiles);
      for (int l = 0; l < valid; ++l)
        if (!((bad >> l) & 1u)) log.touch(t.firstTile + std::uint32_t(tiles[l]));
    }
  }
  return slow;
}

// The same, one lane at a time (the scalar path).
template <Sampling S>
inline std::uint64_t prepareTapsScalar(const Texels& t, const float* cx, const float* cy, int n,
                                       std::int32_t* idx, float* fx, float* fy, BandLog& log) {
  using F = Foot<S>;
  std::uint64_t slow = 0;
  for (int k = 0; k < n; ++k) {
    int i, j;
    tapCoords<S>(t, cx[k], cy[k], i, j, fx[k], fy[k]);
    const int tile = (j >> t.shift) * t.tilesX + (i >> t.shift);
    const int lx = i & t.mask, ly = j & t.mask, off = t.pages[tile];
    idx[k] = off + ly * t.stride + lx - (F::lo * t.stride + F::lo);
    const bool ok =
        off >= 0 && lx >= F::lo && ly >= F::lo && lx <= t.mask - F::hiX && ly <= t.mask - F::hiY;
    if (ok)
      log.touch(t.firstTile + std::uint32_t(tile));
    else
      slow |= std::uint64_t(1) << k;
  }
  return slow;
}

// A lane whose footprint lies in one resident tile.
template <Sampling S>
inline Px tapFast(const Texels& t, std::int32_t idx, float fx, float fy) {
  const float* p = t.base + std::size_t(std::uint32_t(idx)) * 4;
  const std::size_t row = std::size_t(t.stride) * 4;
  return combine<S>([&](int a, int b) { return loadPx(p + std::size_t(b) * row + a * 4); }, fx, fy);
}

// A lane tap by tap: each tap's tile looked up on its own. False when one of them is not
// resident (each such tile recorded as missed when `wanted`: the level the frame asks for).
template <Sampling S>
inline bool slowTap(const Texels& t, float px, float py, bool wanted, BandLog& log, Px& out) {
  using F = Foot<S>;
  constexpr int nx = F::lo + F::hiX + 1, ny = F::lo + F::hiY + 1;
  int i, j;
  float fx = 0, fy = 0;
  tapCoords<S>(t, px, py, i, j, fx, fy);
  int tx[nx], lx[nx];
  for (int a = 0; a < nx; ++a) tx[a] = (i - F::lo + a) >> t.shift, lx[a] = (i - F::lo + a) & t.mask;
  const float* tap[ny][nx];
  bool ok = true;
  for (int b = 0; b < ny; ++b) {
    const int jj = j - F::lo + b, ty = jj >> t.shift, ly = jj & t.mask;
    for (int a = 0; a < nx; ++a) {
      const int tile = ty * t.tilesX + tx[a], off = t.pages[tile];
      const std::uint32_t key = t.firstTile + std::uint32_t(tile);
      if (off < 0) {
        ok = false;
        if (wanted) log.miss(key);
        continue;
      }
      log.touch(key);
      tap[b][a] =
          t.base +
          (std::size_t(off) + std::size_t(ly) * std::size_t(t.stride) + std::size_t(lx[a])) * 4;
    }
  }
  if (ok) out = combine<S>([&](int a, int b) { return loadPx(tap[b][a]); }, fx, fy);
  return ok;
}

}  // namespace occ::render
