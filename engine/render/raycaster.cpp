// The ray caster's hot loop (compiled with the SIMD flags): one code path for flat and streamed
// maps (detail::MapTexels). RenderMap preparation, level choice and the public entry points
// are in render_map.cpp; the texel taps in sampling.hpp.
#include "engine/render/raycaster.hpp"

#include "engine/render/raycaster_detail.hpp"
#include "engine/render/sampling.hpp"
#include "engine/render/simd_mapping.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <mutex>
#include <numeric>
#include <stdexcept>
#include <vector>

namespace occ {

namespace {

using namespace occ::render;

// ---- The view -----------------------------------------------------------------------------

// Everything the hot loop needs about the camera, in float: ray(px, py) =
// forward + right * (px * sx - ex) + up * (ey - py * sy) (not normalised: every mapping is
// invariant to the ray's length).
struct View {
  float f[3], r[3], u[3];
  float sx, ex, sy, ey;
};

View makeView(const Camera& c, int w, int h) {
  const ViewBasis b = cameraBasis(c);
  const Vec2d e = imagePlaneHalfExtent(c, w, h);
  View v;
  for (int k = 0; k < 3; ++k)
    v.f[k] = float(b.forward[k]), v.r[k] = float(b.right[k]), v.u[k] = float(b.up[k]);
  v.ex = float(e.x), v.ey = float(e.y);
  v.sx = float(2.0 * e.x / w), v.sy = float(2.0 * e.y / h);
  return v;
}

using detail::kMaxSupersamples;
using detail::supersampleOffsets;

// ---- Output stores -----------------------------------------------------------------------

inline void store3(float* o, Px a) {
  _mm_storel_pi(reinterpret_cast<__m64*>(o), a);
  _mm_store_ss(o + 2, _mm_movehl_ps(a, a));
}
// Four RGB pixels a b c d (each the first three lanes of an RGBA vector) as three 16-byte
// stores instead of eight partial ones.
inline void store4x3(float* o, Px a, Px b, Px c, Px d) {
  const Px a2b0 = _mm_shuffle_ps(a, b, _MM_SHUFFLE(0, 0, 2, 2));           // a2 a2 b0 b0
  _mm_storeu_ps(o, _mm_shuffle_ps(a, a2b0, _MM_SHUFFLE(2, 0, 1, 0)));      // a0 a1 a2 b0
  _mm_storeu_ps(o + 4, _mm_shuffle_ps(b, c, _MM_SHUFFLE(1, 0, 2, 1)));     // b1 b2 c0 c1
  const Px c2d0 = _mm_shuffle_ps(c, d, _MM_SHUFFLE(0, 0, 2, 2));           // c2 c2 d0 d0
  _mm_storeu_ps(o + 8, _mm_shuffle_ps(c2d0, d, _MM_SHUFFLE(2, 1, 2, 0)));  // c2 d0 d1 d2
}
// Pixel duplication: a a b b as three 16-byte stores.
inline void storeDup2x3(float* o, Px a, Px b) {
  _mm_storeu_ps(o, _mm_shuffle_ps(a, a, _MM_SHUFFLE(0, 2, 1, 0)));      // a0 a1 a2 a0
  _mm_storeu_ps(o + 4, _mm_shuffle_ps(a, b, _MM_SHUFFLE(1, 0, 2, 1)));  // a1 a2 b0 b1
  _mm_storeu_ps(o + 8, _mm_shuffle_ps(b, b, _MM_SHUFFLE(2, 1, 0, 2)));  // b2 b0 b1 b2
}

// ---- Mapping rays ------------------------------------------------------------------------

constexpr int kChunk = 64;    // pixels whose coordinates are computed before sampling (<= 64:
                              // the slow lanes of a chunk are one 64-bit mask)
constexpr int kBandRows = 8;  // rows per task (even: pixel duplication blocks never straddle)

// The mapping of a level, with its compile-time variant bits. Levels of a map share M and the
// flag; only the parameters in m differ.
template <class M, bool Flag, bool Fast>
struct Mapper {
  M m;
  template <class V>
  void operator()(const V& x, const V& y, const V& z, V& px, V& py) const {
    if constexpr (std::is_same_v<M, CrossMapping> || std::is_same_v<M, CloverMapping>)
      simd::toPixel<Flag, Fast>(m, x, y, z, px, py);
    else
      simd::toPixel<Fast>(m, x, y, z, px, py);
  }
};

// Calls f(Mapper<M, Flag, Fast>{m}) for the layout's mapping M, its variant flag (equal-area
// cross, octahedral clover) and the math mode, each a compile-time constant: the one place where
// a frame's (or a test's) variant is chosen.
template <class F>
void withMapper(const Layout& layout, bool fastMath, F&& f) {
  auto withFast = [&](const auto& m, auto flag) {
    using M = std::decay_t<decltype(m)>;
    if (fastMath)
      f(Mapper<M, decltype(flag)::value, true>{m});
    else
      f(Mapper<M, decltype(flag)::value, false>{m});
  };
  layout.visit([&](const auto& m) {
    using M = std::decay_t<decltype(m)>;
    if constexpr (std::is_same_v<M, CrossMapping>) {
      if (m.equalArea)
        withFast(m, std::true_type{});
      else
        withFast(m, std::false_type{});
    } else if constexpr (std::is_same_v<M, CloverMapping>) {
      if (m.octahedral)
        withFast(m, std::true_type{});
      else
        withFast(m, std::false_type{});
    } else {
      withFast(m, std::false_type{});
    }
  });
}

// Texel coordinates of the rays at pixel coordinates (x0 + k * step + ox, py), k in
// [k0, k0 + n) rounded up to whole batches, into cx[k - k0], cy[k - k0]. Never inlined: a ray
// that falls back to a coarser level is mapped through that level by this same code, batch for
// batch, so it lands on the coordinates a frame of that level would compute, to the bit.
template <bool Simd, class Map>
[[gnu::noinline]] void coords(const Map& map, const View& v, float x0, float step, float py, int k0,
                              int n, float* cx, float* cy) {
  const float b = v.ey - py * v.sy;
  const float bx = v.f[0] + v.u[0] * b, by = v.f[1] + v.u[1] * b, bz = v.f[2] + v.u[2] * b;
  if constexpr (Simd) {
    using B = simd::Batch;
    alignas(64) static constexpr float kLane[16] = {0, 1, 2,  3,  4,  5,  6,  7,
                                                    8, 9, 10, 11, 12, 13, 14, 15};
    const B laneB = B::load_aligned(kLane);
    for (int k = k0; k < k0 + n; k += simd::kLanes) {
      const B px = B(x0 + float(k) * step) + laneB * B(step);
      const B a = px * B(v.sx) - B(v.ex);
      const B x = B(bx) + B(v.r[0]) * a, y = B(by) + B(v.r[1]) * a, z = B(bz) + B(v.r[2]) * a;
      B ox, oy;
      map(x, y, z, ox, oy);
      ox.store_unaligned(cx + (k - k0));
      oy.store_unaligned(cy + (k - k0));
    }
  } else {
    for (int k = k0; k < k0 + n; ++k) {
      const float a = (x0 + float(k) * step) * v.sx - v.ex;
      const float x = bx + v.r[0] * a, y = by + v.r[1] * a, z = bz + v.r[2] * a;
      map(x, y, z, cx[k - k0], cy[k - k0]);
    }
  }
}

// ---- The hot loop ------------------------------------------------------------------------

struct Job {
  const View* view;
  const Texels* tex;  // per level
  int level, levels;  // the level the frame asks for; how many there are
  TileUse* use;
  Frame* out;
  int nss;
  const float* ox;
  const float* oy;
  const std::atomic<bool>* cancel;  // RenderOptions::cancel
};

// The rays of one chunk and one sample: what a slow lane needs to be mapped again.
struct ChunkRays {
  float x0, step, py;
  int fbLevel = -1, fbBatch = -1;  // the batch whose coordinates fbx, fby hold, and its level
  alignas(64) float fbx[simd::kLanes], fby[simd::kLanes];
};

// A lane that prepareTaps could not take: its footprint crosses a tile edge, or a tile is not
// resident. Tap by tap at the frame's level; failing that, the same ray through each coarser
// level in turn until one has the footprint resident (the map's coarsest levels always have).
template <bool Simd, Sampling S, class Map>
[[gnu::noinline]] Px slowSample(const Map* maps, const Job& job, ChunkRays& cr, int k, float px,
                                float py, BandLog& log) {
  Px out;
  if (slowTap<S>(job.tex[job.level], px, py, true, log, out)) return out;
  const int batch = k - k % simd::kLanes;
  for (int l = job.level + 1; l < job.levels; ++l) {
    if (cr.fbLevel != l || cr.fbBatch != batch) {
      coords<Simd>(maps[l], *job.view, cr.x0, cr.step, cr.py, batch, simd::kLanes, cr.fbx, cr.fby);
      cr.fbLevel = l, cr.fbBatch = batch;
    }
    if (slowTap<S>(job.tex[l], cr.fbx[k - batch], cr.fby[k - batch], false, log, out)) return out;
  }
  return zero();  // not reached: the coarsest level is resident
}

// One band of rows [y0, y1). Dup: one key ray per 2 x 2 block, at the block's centre, copied to
// the block's (up to) four pixels (Table 2's pixel duplication).
template <bool Simd, Sampling S, bool Dup, class Map>
void renderBand(const Map* maps, const Job& job, int y0, int y1) {
  Frame& out = *job.out;
  const View& v = *job.view;
  const Texels tex = job.tex[job.level];  // a copy: in registers, not reloaded past stores
  const int W = out.width;
  alignas(64) float cx[kChunk + simd::kLanes], cy[kChunk + simd::kLanes];
  alignas(16) float acc[kChunk * 4], smp[kChunk * 4];
  alignas(64) std::int32_t idx[kChunk + simd::kLanes];
  alignas(64) float fx[kChunk + simd::kLanes], fy[kChunk + simd::kLanes];
  EdgeTaps<S> edges;
  BandLog log(job.use);
  TileCursor cursor;
  ChunkRays cr;
  const float inv = 1.0f / float(job.nss);
  const int ystep = Dup ? 2 : 1;
  for (int y = y0; y < y1; y += ystep) {
    const int rows = Dup ? std::min(2, out.height - y) : 1;
    const int keys = Dup ? (W + 1) / 2 : W;
    for (int k0 = 0; k0 < keys; k0 += kChunk) {
      const int n = std::min(kChunk, keys - k0);
      for (int s = 0; s < job.nss; ++s) {
        // Dup: the key ray's pixel coordinate is the block's centre (the corner its four pixels
        // share), scaled sub-pixel offsets spread over the block.
        cr.step = Dup ? 2.0f : 1.0f;
        cr.x0 = float(k0) * cr.step + (Dup ? 2.0f * job.ox[s] : job.ox[s]);
        cr.py = float(y) + (Dup ? 2.0f * job.oy[s] : job.oy[s]);
        cr.fbLevel = -1;
        coords<Simd>(maps[job.level], v, cr.x0, cr.step, cr.py, 0, n, cx, cy);
        LaneKinds kinds;
        if constexpr (Simd)
          kinds = prepareTaps<S>(tex, cx, cy, n, idx, fx, fy, edges, cursor, log);
        else
          kinds = prepareTapsScalar<S>(tex, cx, cy, n, idx, fx, fy, log);
        // Every lane the fast way (the others read texel 0), then the edge and slow lanes again:
        // the loop over the chunk has no branch. Samples after the first go through smp.
        float* dst = s == 0 ? acc : smp;
        for (int k = 0; k < n; ++k) storeAcc(dst + 4 * k, tapFast<S>(tex, idx[k], fx[k], fy[k]));
        for (std::uint64_t m = kinds.edge; m; m &= m - 1) {
          const int k = std::countr_zero(m);
          storeAcc(dst + 4 * k, tapEdge<S>(tex, idx, edges, k, fx[k], fy[k]));
        }
        for (std::uint64_t m = kinds.slow; m; m &= m - 1) {
          const int k = std::countr_zero(m);
          storeAcc(dst + 4 * k, slowSample<Simd, S>(maps, job, cr, k, cx[k], cy[k], log));
        }
        if (s > 0)
          for (int k = 0; k < n; ++k)
            storeAcc(acc + 4 * k, add(loadAcc(acc + 4 * k), loadAcc(smp + 4 * k)));
      }
      if (job.nss > 1)  // once per chunk: the average of the samples
        for (int k = 0; k < n; ++k) storeAcc(acc + 4 * k, mul(loadAcc(acc + 4 * k), splat(inv)));
      // Whole groups with wide stores (2 keys = 4 pixels a row with duplication, 4 pixels
      // without), the rest (and a block cut by the right edge) pixel by pixel.
      int k = 0;
      if constexpr (Dup) {
        for (; k + 2 <= n && 2 * (k0 + k) + 4 <= W; k += 2) {
          const Px a = loadAcc(acc + 4 * k), b = loadAcc(acc + 4 * k + 4);
          for (int r = 0; r < rows; ++r)
            storeDup2x3(out.rgb.data() + (std::size_t(y + r) * W + 2 * (k0 + k)) * 3, a, b);
        }
      } else {
        for (; k + 4 <= n; k += 4)
          store4x3(out.rgb.data() + (std::size_t(y) * W + k0 + k) * 3, loadAcc(acc + 4 * k),
                   loadAcc(acc + 4 * k + 4), loadAcc(acc + 4 * k + 8), loadAcc(acc + 4 * k + 12));
      }
      for (; k < n; ++k) {
        const Px p = loadAcc(acc + 4 * k);
        if constexpr (Dup) {
          const int x = 2 * (k0 + k);
          const int cols = std::min(2, W - x);
          for (int r = 0; r < rows; ++r) {
            float* o = out.rgb.data() + (std::size_t(y + r) * W + x) * 3;
            store3(o, p);
            if (cols == 2) store3(o + 3, p);
          }
        } else {
          store3(out.rgb.data() + (std::size_t(y) * W + k0 + k) * 3, p);
        }
      }
    }
  }
}

tbb::task_arena& arenaFor(int threads) {
  // One arena per requested thread count, made once: no per-frame construction.
  static std::mutex mu;
  static std::vector<std::pair<int, std::unique_ptr<tbb::task_arena>>> arenas;
  std::lock_guard<std::mutex> lock(mu);
  for (auto& a : arenas)
    if (a.first == threads) return *a.second;
  arenas.emplace_back(threads, std::make_unique<tbb::task_arena>(threads));
  return *arenas.back().second;
}

template <bool Simd, Sampling S, bool Dup, class Map>
void runFrame(const Map* maps, const Job& job, int threads) {
  const int h = job.out->height;
  const int bands = (h + kBandRows - 1) / kBandRows;
  auto body = [&](const tbb::blocked_range<int>& r) {
    for (int b = r.begin(); b < r.end(); ++b) {
      if (job.cancel && job.cancel->load(std::memory_order_relaxed)) return;
      renderBand<Simd, S, Dup>(maps, job, b * kBandRows, std::min(h, (b + 1) * kBandRows));
    }
  };
  if (threads == 1) {
    body(tbb::blocked_range<int>(0, bands));
    return;
  }
  tbb::task_arena& arena = arenaFor(threads);
  arena.execute([&] { tbb::parallel_for(tbb::blocked_range<int>(0, bands, 1), body); });
}

// The per-frame dispatch: layout x sampling x duplication x math, chosen once.
template <bool Simd>
void dispatch(const detail::MapTexels& mt, const Job& job, const RenderOptions& o, int threads) {
  auto withSampling = [&](auto map) {
    using Map = decltype(map);
    // Every level's mapping (the same struct type, other parameters).
    Map maps[detail::kMaxLevels];
    for (int l = 0; l < mt.count; ++l)
      mt.level[std::size_t(l)].layout.visit([&](const auto& m) {
        if constexpr (std::is_same_v<std::decay_t<decltype(m)>, decltype(map.m)>) maps[l] = {m};
      });
    auto go = [&](auto s, auto dup) {
      runFrame<Simd, decltype(s)::value, decltype(dup)::value>(maps, job, threads);
    };
    auto withDup = [&](auto s) {
      if (o.pixelDuplication)
        go(s, std::true_type{});
      else
        go(s, std::false_type{});
    };
    switch (o.sampling) {
      case Sampling::Point:
        withDup(std::integral_constant<Sampling, Sampling::Point>{});
        break;
      case Sampling::U:
        withDup(std::integral_constant<Sampling, Sampling::U>{});
        break;
      case Sampling::V:
        withDup(std::integral_constant<Sampling, Sampling::V>{});
        break;
      case Sampling::Bilinear:
        withDup(std::integral_constant<Sampling, Sampling::Bilinear>{});
        break;
      case Sampling::Bicubic:
        withDup(std::integral_constant<Sampling, Sampling::Bicubic>{});
        break;
    }
  };
  withMapper(mt.level[std::size_t(job.level)].layout, o.fastMath, withSampling);
}

int resolveThreads(int t) {
  if (t > 0) return t;
  return std::max(1, tbb::this_task_arena::max_concurrency());
}

}  // namespace

void detail::renderTexels(const MapTexels& map, const Camera& camera, const RenderOptions& o,
                          int level, Frame& out, bool simd) {
  if (out.width <= 0 || out.height <= 0) {
    out.rgb.clear();
    return;
  }
  if (map.count < 1 || map.count > kMaxLevels || level < 0 || level >= map.count)
    throw std::invalid_argument("renderFrame: level " + std::to_string(level) + " of a map of " +
                                std::to_string(map.count) + " levels");
  const std::size_t n = std::size_t(out.width) * out.height * 3;
  if (out.rgb.size() != n) out.rgb.resize(n);
  const Camera c = applyLimits(camera, hardLimits());
  const View v = makeView(c, out.width, out.height);
  Texels tex[kMaxLevels];
  for (int l = 0; l < map.count; ++l) {
    const LevelTexels& lt = map.level[std::size_t(l)];
    tex[l] = {lt.base,   lt.pages,  lt.shift,          (1 << lt.shift) - 1, lt.tilesX,
              lt.tilesY, lt.stride, lt.layout.width(), lt.layout.height(),  lt.firstTile};
  }
  float ox[kMaxSupersamples], oy[kMaxSupersamples];
  const int nss = supersampleOffsets(o.supersamples, ox, oy);
  const Job job{&v, tex, level, map.count, map.use, &out, nss, ox, oy, o.cancel};
  const int threads = resolveThreads(o.threads);
  if (simd)
    dispatch<true>(map, job, o, threads);
  else
    dispatch<false>(map, job, o, threads);
}

int detail::simdLanes() {
  return simd::kLanes;
}

void detail::mapDirections(const Layout& layout, bool fastMath, bool simdPath, const float* x,
                           const float* y, const float* z, int n, float* px, float* py) {
  auto run = [&](const auto& mapper) {
    if (simdPath) {
      using B = simd::Batch;
      alignas(64) float bx[simd::kLanes], by[simd::kLanes], bz[simd::kLanes];
      alignas(64) float ox[simd::kLanes], oy[simd::kLanes];
      for (int k0 = 0; k0 < n; k0 += simd::kLanes) {
        const int m = std::min(simd::kLanes, n - k0);
        for (int k = 0; k < simd::kLanes; ++k) {
          const int src = k0 + std::min(k, m - 1);
          bx[k] = x[src], by[k] = y[src], bz[k] = z[src];
        }
        B qx, qy;
        mapper(B::load_aligned(bx), B::load_aligned(by), B::load_aligned(bz), qx, qy);
        qx.store_aligned(ox);
        qy.store_aligned(oy);
        for (int k = 0; k < m; ++k) px[k0 + k] = ox[k], py[k0 + k] = oy[k];
      }
    } else {
      for (int k = 0; k < n; ++k) mapper(x[k], y[k], z[k], px[k], py[k]);
    }
  };
  withMapper(layout, fastMath, run);
}

}  // namespace occ
