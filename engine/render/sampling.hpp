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
#include <bit>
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
  int shift, mask, tilesX, tilesY, stride, w, h;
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
  static constexpr int nx = lo + hiX + 1, ny = lo + hiY + 1, taps = nx * ny;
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
  [[gnu::always_inline]] void touch(std::uint32_t key) {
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

// The page table entries of a batch of tiles. A batch mostly lies in one tile, or two (the
// first lane's and the last's): one or two loads then, a gather (slow on some CPUs) otherwise.
inline simd::IBatch pagesOf(const std::int32_t* pages, const simd::IBatch& tile) {
  using I = simd::IBatch;
  const std::int32_t a = tile.get(0), b = tile.get(simd::kLanes - 1);
  const auto isA = tile == I(a);
  if (xsimd::all(isA || tile == I(b))) return xsimd::select(isA, I(pages[a]), I(pages[b]));
#if defined(__AVX2__)
  return _mm256_i32gather_epi32(pages, tile, 4);
#else
  return I::gather(pages, tile);
#endif
}

// The tile a band's batches last fell in: the first texel of its footprints' area (the tile's
// origin plus the footprint's lo) and its texel offset (-1: none yet, or not resident).
struct TileCursor {
  std::int32_t x = 0, y = 0, off = -1;
};

// Where a chunk's lanes go: tapFast (neither bit), tapEdge (edge: a footprint across tile edges,
// every tile of it resident) or slowTap (slow).
struct LaneKinds {
  std::uint64_t edge = 0, slow = 0;
};

// The taps of a chunk's edge lanes. Footprints of at most 2 x 2 (point, u, v, bilinear): tap
// (a, b) of lane k at idx[k] + a * dx[k] + b * dy[k] (idx: prepareTaps' index of the footprint's
// first texel; dx, dy: 1 and the stride within a tile, the jump to the next tile across an edge).
// Bicubic: each tap's index, tap[b * nx + a][k].
template <Sampling S, bool Small = Foot<S>::nx <= 2 && Foot<S>::ny <= 2>
struct EdgeTaps {
  alignas(64) std::int32_t dx[64 + simd::kLanes], dy[64 + simd::kLanes];
};
template <Sampling S>
struct EdgeTaps<S, false> {
  alignas(64) std::int32_t tap[Foot<S>::taps][64 + simd::kLanes];
};

// Records as touched tile c of each lane of `use` (bit q: lane q): mostly one tile, or two (the
// first lane's and the last's, a batch across a tile boundary).
inline void touchLanes(const Texels& t, const simd::IBatch& tiles, unsigned use, BandLog& log) {
  if (!use) return;
  alignas(64) std::int32_t id[simd::kLanes];
  tiles.store_aligned(id);
  const std::int32_t a = id[std::countr_zero(use)], b = id[31 - std::countl_zero(use)];
  if (xsimd::all(tiles == simd::IBatch(a) || tiles == simd::IBatch(b))) {
    log.touch(t.firstTile + std::uint32_t(a));
    log.touch(t.firstTile + std::uint32_t(b));
    return;
  }
  for (unsigned m = use; m; m &= m - 1)
    log.touch(t.firstTile + std::uint32_t(id[std::countr_zero(m)]));
}

// A batch that is not inside one tile (lanes `all` of it valid): each lane's footprint located
// from the tile of its first texel (x0, y0) and, where it crosses that tile's right or bottom
// edge, the tiles beyond (looked up only when some lane reaches them). Stores the index of
// every lane's first texel (0 for a lane that must take slowTap: a tile not resident) and the
// edge lanes' taps; records the tiles of the lanes that find theirs resident as touched.
template <Sampling S>
[[gnu::always_inline]] inline LaneKinds straddle(const Texels& t, simd::IBatch x0, simd::IBatch y0,
                                                 unsigned all, int k, std::int32_t* idx,
                                                 EdgeTaps<S>& e, BandLog& log) {
  using I = simd::IBatch;
  using F = Foot<S>;
  const I zero(0), side(t.mask + 1), mask(t.mask), stride(t.stride);
  const I tx = x0 >> t.shift, ty = y0 >> t.shift, lx0 = x0 & mask, ly0 = y0 & mask;
  const I tl = ty * I(t.tilesX) + tx;
  const I off = pagesOf(t.pages, tl);
  auto bad = zero > off;
  const I first = off + ly0 * stride + lx0;
  LaneKinds kinds;
  unsigned rx = 0, ry = 0;
  if constexpr (F::taps > 1) {
    // Columns a < splitX lie in tile column tx, the others in tx + 1; rows likewise. The second
    // column and row of tiles are clamped into the level where the footprint does not reach them.
    const I splitX = side - lx0, splitY = side - ly0;
    const auto crossX = I(F::nx) > splitX, crossY = I(F::ny) > splitY;
    rx = laneBits(crossX) & all, ry = laneBits(crossY) & all;
    if (rx | ry) {
      const I tr = tl + xsimd::select(tx < I(t.tilesX - 1), I(1), zero);
      const I down = xsimd::select(ty < I(t.tilesY - 1), I(t.tilesX), zero);
      const I offR = rx ? pagesOf(t.pages, tr) : off;
      const I offD = ry ? pagesOf(t.pages, tl + down) : off;
      const I offRD = rx & ry ? pagesOf(t.pages, tr + down) : off;
      bad = bad || (crossX && zero > offR) || (crossY && zero > offD) ||
            (crossX && crossY && zero > offRD);
      if constexpr (F::nx <= 2 && F::ny <= 2) {
        // Across an edge the next column (row) is the next tile's first: dx (dy) jumps there.
        // Tap (1, 1) = idx + dx + dy holds only if the tile below-right is where that puts it.
        bad = bad || (crossX && crossY && offRD - offD != offR - off);
        xsimd::select(crossX, offR - off - mask, I(1)).store_aligned(e.dx + k);
        xsimd::select(crossY, offD - off - mask * stride, stride).store_aligned(e.dy + k);
      } else {
        I top[F::nx], bot[F::nx], col[F::nx];
        for (int a = 0; a < F::nx; ++a) {
          const auto right = I(a + 1) > splitX;
          top[a] = xsimd::select(right, offR, off);
          bot[a] = xsimd::select(right, offRD, offD);
          col[a] = lx0 + I(a) - xsimd::select(right, side, zero);
        }
        for (int b = 0; b < F::ny; ++b) {
          const auto below = I(b + 1) > splitY;
          const I row = (ly0 + I(b) - xsimd::select(below, side, zero)) * stride;
          for (int a = 0; a < F::nx; ++a)
            (xsimd::select(below, bot[a], top[a]) + row + col[a])
                .store_aligned(e.tap[b * F::nx + a] + k);
        }
      }
      const unsigned ok = all & ~laneBits(bad);
      touchLanes(t, tr, ok & rx, log);
      touchLanes(t, tl + down, ok & ry, log);
      touchLanes(t, tr + down, ok & rx & ry, log);
    }
  }
  // A slow lane's index is 0 (the first texels of the pool or the level): its fast tap reads
  // valid memory, and slowTap replaces the result.
  xsimd::select(bad, zero, first).store_aligned(idx + k);
  const unsigned badBits = laneBits(bad) & all;
  touchLanes(t, tl, all & ~badBits, log);
  kinds.edge = std::uint64_t((rx | ry) & ~badBits) << k;
  kinds.slow = std::uint64_t(badBits) << k;
  return kinds;
}

// Lane k of a chunk whose taps prepareTaps located (idx) and straddle completed (e).
template <Sampling S>
inline Px tapEdge(const Texels& t, const std::int32_t* idx, const EdgeTaps<S>& e, int k, float fx,
                  float fy) {
  if constexpr (Foot<S>::nx <= 2 && Foot<S>::ny <= 2) {
    const float* p = t.base + std::size_t(std::uint32_t(idx[k])) * 4;
    const std::ptrdiff_t dx = std::ptrdiff_t(e.dx[k]) * 4, dy = std::ptrdiff_t(e.dy[k]) * 4;
    return combine<S>([&](int a, int b) { return loadPx(p + a * dx + b * dy); }, fx, fy);
  } else {
    return combine<S>(
        [&](int a, int b) {
          return loadPx(t.base + std::size_t(std::uint32_t(e.tap[b * Foot<S>::nx + a][k])) * 4);
        },
        fx, fy);
  }
}

// Texel index (of the footprint's first texel, from t.base) and fractions of n lanes, 8 at a
// time (the clamps, float -> int conversions and tile lookups are most of a tap's cost), leaving
// the loads to the per-lane loop. Returns the lanes (bit k: lane k) that must take tapEdge (a
// footprint across tile edges) or slowTap (a tile not resident); a slow lane's index is 0.
// Records the tiles of the others as touched. (Texels by value: a copy in registers, which the
// stores cannot alias.)
template <Sampling S>
[[gnu::always_inline]] inline LaneKinds prepareTaps(const Texels t, const float* cx,
                                                    const float* cy, int n, std::int32_t* idx,
                                                    float* fx, float* fy, EdgeTaps<S>& edges,
                                                    TileCursor& cursor, BandLog& log) {
  using B = simd::Batch;
  using I = simd::IBatch;
  using F = Foot<S>;
  const B xLo(float(F::lo)), xHi(float(t.w - 1 - F::lo));
  const B yLo(float(F::lo)), yHi(float(t.h - 1 - F::lo));
  const I iMax(t.w - 1 - F::hiX), jMax(t.h - 1 - F::hiY);
  const I stride(t.stride), zeroI(0);
  const I limX(t.mask - F::hiX - F::lo), limY(t.mask - F::hiY - F::lo);
  LaneKinds kinds;
  TileCursor cur = cursor;  // a local: the stores to idx cannot alias it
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
    // Mostly every footprint of the batch lies inside the tile the batch before used (a flat
    // level's always do), and one test of all lanes says so (0 <= x <= limit as the sign bits
    // of x | (limit - x)).
    const I lx = i - I(cur.x), ly = j - I(cur.y);
    if (cur.off >= 0 && laneBits(((lx | (limX - lx)) | (ly | (limY - ly))) < zeroI) == 0)
        [[likely]] {
      (I(cur.off) + ly * stride + lx).store_aligned(idx + k);
      continue;
    }
    // Another tile (its lookup is straddle's), or across tile edges, or not resident: lane by
    // lane (in SIMD).
    const int valid = std::min(simd::kLanes, n - k);
    const I x0 = i - I(F::lo), y0 = j - I(F::lo);
    const LaneKinds b = straddle<S>(t, x0, y0, (1u << valid) - 1u, k, idx, edges, log);
    kinds.edge |= b.edge;
    kinds.slow |= b.slow;
    // The next batch most likely continues in the last valid lane's tile (touched: by straddle,
    // or by slowTap, which touches the resident tiles of a footprint it cannot take whole).
    alignas(64) std::int32_t lastX[simd::kLanes], lastY[simd::kLanes];
    x0.store_aligned(lastX);
    y0.store_aligned(lastY);
    const std::int32_t xl = lastX[valid - 1] >> t.shift, yl = lastY[valid - 1] >> t.shift;
    cur = {(xl << t.shift) + F::lo, (yl << t.shift) + F::lo, t.pages[yl * t.tilesX + xl]};
  }
  cursor = cur;
  return kinds;
}

// The same, one lane at a time (the scalar path).
template <Sampling S>
inline LaneKinds prepareTapsScalar(const Texels& t, const float* cx, const float* cy, int n,
                                   std::int32_t* idx, float* fx, float* fy, BandLog& log) {
  using F = Foot<S>;
  LaneKinds kinds;
  for (int k = 0; k < n; ++k) {
    int i, j;
    tapCoords<S>(t, cx[k], cy[k], i, j, fx[k], fy[k]);
    const int tile = (j >> t.shift) * t.tilesX + (i >> t.shift);
    const int lx = i & t.mask, ly = j & t.mask, off = t.pages[tile];
    const bool ok =
        off >= 0 && lx >= F::lo && ly >= F::lo && lx <= t.mask - F::hiX && ly <= t.mask - F::hiY;
    idx[k] = ok ? off + ly * t.stride + lx - (F::lo * t.stride + F::lo) : 0;
    if (ok)
      log.touch(t.firstTile + std::uint32_t(tile));
    else
      kinds.slow |= std::uint64_t(1) << k;
  }
  return kinds;
}

// A lane whose footprint lies in one resident tile.
template <Sampling S>
inline Px tapFast(const Texels t, std::int32_t idx, float fx, float fy) {
  const float* p = t.base + std::size_t(std::uint32_t(idx)) * 4;
  const std::size_t row = std::size_t(t.stride) * 4;
  return combine<S>([&](int a, int b) { return loadPx(p + std::size_t(b) * row + a * 4); }, fx, fy);
}

// A lane tap by tap: the (at most 2 x 2) tiles its footprint spans looked up on their own. False
// when one of them is not resident (each such tile recorded as missed when `wanted`: the level
// the frame asks for).
template <Sampling S>
inline bool slowTap(const Texels& t, float px, float py, bool wanted, BandLog& log, Px& out) {
  using F = Foot<S>;
  constexpr int nx = F::lo + F::hiX + 1, ny = F::lo + F::hiY + 1;
  int i, j;
  float fx = 0, fy = 0;
  tapCoords<S>(t, px, py, i, j, fx, fy);
  const int x0 = i - F::lo, y0 = j - F::lo;
  const int tx = x0 >> t.shift, ty = y0 >> t.shift, lx0 = x0 & t.mask, ly0 = y0 & t.mask;
  // Columns a < splitX lie in tile column tx, the others in tx + 1; rows likewise.
  const int splitX = std::min(nx, t.mask + 1 - lx0), splitY = std::min(ny, t.mask + 1 - ly0);
  std::int32_t off[2][2] = {{-1, -1}, {-1, -1}};
  bool ok = true;
  for (int b = 0; b < (splitY < ny ? 2 : 1); ++b)
    for (int a = 0; a < (splitX < nx ? 2 : 1); ++a) {
      const int tile = (ty + b) * t.tilesX + tx + a;
      const std::uint32_t key = t.firstTile + std::uint32_t(tile);
      off[b][a] = t.pages[tile];
      if (off[b][a] >= 0) {
        log.touch(key);
      } else {
        ok = false;
        if (wanted) log.miss(key);
      }
    }
  if (!ok) return false;
  const int side = t.mask + 1;
  out = combine<S>(
      [&](int a, int b) {
        const int ca = a >= splitX, rb = b >= splitY;
        const std::size_t lx = std::size_t(lx0 + a - ca * side);
        const std::size_t ly = std::size_t(ly0 + b - rb * side);
        return loadPx(t.base + (std::size_t(off[rb][ca]) + ly * std::size_t(t.stride) + lx) * 4);
      },
      fx, fy);
  return true;
}

}  // namespace occ::render
