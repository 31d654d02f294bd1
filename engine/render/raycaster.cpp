#include "engine/render/raycaster.hpp"

#include "engine/maps/convert.hpp"
#include "engine/render/raycaster_detail.hpp"
#include "engine/render/simd_mapping.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <thread>

#include <numeric>

// The texel taps use SSE (the x86-64 baseline): an RGBA float texel is one 16-byte load.
#include <immintrin.h>

namespace occ {

std::string_view samplingName(Sampling s) {
  switch (s) {
    case Sampling::Point: return "point";
    case Sampling::U: return "u";
    case Sampling::V: return "v";
    case Sampling::Bilinear: return "bilinear";
    case Sampling::Bicubic: return "bicubic";
  }
  return "bilinear";
}

std::optional<Sampling> parseSampling(std::string_view name) {
  for (Sampling s : {Sampling::Point, Sampling::U, Sampling::V, Sampling::Bilinear,
                     Sampling::Bicubic})
    if (samplingName(s) == name) return s;
  return std::nullopt;
}

// ---- RenderMap: guard band, RGBA padding, mip levels ------------------------------------------

namespace {

// Mip levels stop once a level's texels are coarser than this (a part about 30 texels wide):
// no view of a few pixels needs less, and every level keeps its own guard band.
constexpr double kCoarsestDelta = 0.2;

// Bilinear tap of an RGBA level at continuous pixel coordinates (double; used off the hot path).
void bilinearRgba(const RenderMap::Level& lv, double px, double py, double rgb[3]) {
  const int w = lv.layout.width(), h = lv.layout.height();
  const double x = std::clamp(px - 0.5, 0.0, double(w - 1));
  const double y = std::clamp(py - 0.5, 0.0, double(h - 1));
  const int i = std::min(int(x), std::max(w - 2, 0)), j = std::min(int(y), std::max(h - 2, 0));
  const double fx = x - i, fy = y - j;
  const int i1 = std::min(i + 1, w - 1), j1 = std::min(j + 1, h - 1);
  const float* d = lv.rgba.data();
  auto at = [&](int a, int b, int c) { return double(d[(std::size_t(b) * w + a) * 4 + c]); };
  for (int c = 0; c < 3; ++c)
    rgb[c] = (1 - fy) * ((1 - fx) * at(i, j, c) + fx * at(i1, j, c)) +
             fy * ((1 - fx) * at(i, j1, c) + fx * at(i1, j1, c));
}

// The next coarser level: the same layout at twice the delta, each texel the mean of four
// bilinear taps of the finer level at the directions of its four quarter-texel centres (a 2 x 2
// box filter that works for every layout, guard band included, without knowing its packing).
RenderMap::Level downsample(const RenderMap::Level& fine) {
  RenderMap::Level lv;
  lv.layout = Layout::fromDelta(fine.layout.kind(), fine.layout.delta() * 2.0, kRenderGuard);
  const int w = lv.layout.width(), h = lv.layout.height();
  lv.rgba.assign(std::size_t(w) * h * 4, 0.0f);
  tbb::parallel_for(0, h, [&](int j) {
    for (int i = 0; i < w; ++i) {
      double sum[3] = {0, 0, 0};
      for (int q = 0; q < 4; ++q) {
        const Vec3d d = lv.layout.direction(i + 0.25 + 0.5 * (q & 1), j + 0.25 + 0.5 * (q >> 1));
        const Vec2d p = fine.layout.toPixel(d);
        double c[3];
        bilinearRgba(fine, p.x, p.y, c);
        for (int k = 0; k < 3; ++k) sum[k] += c[k];
      }
      float* o = lv.rgba.data() + (std::size_t(j) * w + i) * 4;
      for (int k = 0; k < 3; ++k) o[k] = float(0.25 * sum[k]);
      o[3] = 0.0f;
    }
  });
  return lv;
}

}  // namespace

std::shared_ptr<const RenderMap> RenderMap::prepare(EnvMap map) {
  const std::size_t expect = std::size_t(map.layout.texelCount()) * 3;
  if (map.layout.texelCount() <= 0 || map.rgb.size() != expect)
    throw std::invalid_argument(
        (map.meta.source.empty() ? std::string("map") : map.meta.source) + ": " +
        std::to_string(map.rgb.size()) + " floats of pixel data for a " +
        std::to_string(map.layout.width()) + " x " + std::to_string(map.layout.height()) +
        " layout (expected " + std::to_string(expect) + ")");
  const Layout target = map.layout.withGuard(kRenderGuard);
  // Texel indices are 32-bit in the hot loop.
  if (target.texelCount() >= (std::int64_t(1) << 31))
    throw std::invalid_argument((map.meta.source.empty() ? std::string("map") : map.meta.source) +
                                ": too many texels to render (" +
                                std::to_string(target.texelCount()) + ")");
  auto rm = std::make_shared<RenderMap>();
  rm->meta_ = map.meta;
  Level base;
  base.layout = target;
  // Latlong files have guard 0: the maps module's withGuard fills the band (columns wrap, rows
  // continue over the pole).
  if (map.layout.guard() != kRenderGuard) map = withGuard(map, kRenderGuard);
  {
    base.rgba.resize(std::size_t(target.texelCount()) * 4);
    const std::size_t n = std::size_t(target.texelCount());
    for (std::size_t k = 0; k < n; ++k) {
      base.rgba[4 * k + 0] = map.rgb[3 * k + 0];
      base.rgba[4 * k + 1] = map.rgb[3 * k + 1];
      base.rgba[4 * k + 2] = map.rgb[3 * k + 2];
      base.rgba[4 * k + 3] = 0.0f;
    }
  }
  map.rgb = {};  // release the RGB copy before building the levels
  rm->levels_.push_back(std::move(base));
  while (rm->levels_.back().layout.delta() * 2.0 <= kCoarsestDelta)
    rm->levels_.push_back(downsample(rm->levels_.back()));
  return rm;
}

std::int64_t RenderMap::memoryBytes() const {
  std::int64_t b = sizeof(*this);
  for (const auto& l : levels_) b += std::int64_t(l.rgba.capacity() * sizeof(float));
  return b;
}

// ---- The view -----------------------------------------------------------------------------

namespace {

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
  for (int k = 0; k < 3; ++k) v.f[k] = float(b.forward[k]), v.r[k] = float(b.right[k]),
                              v.u[k] = float(b.up[k]);
  v.ex = float(e.x), v.ey = float(e.y);
  v.sx = float(2.0 * e.x / w), v.sy = float(2.0 * e.y / h);
  return v;
}

// Sub-pixel offsets of the supersampling patterns, in [0, 1)^2. 4 samples: the rotated grid
// (RGSS); otherwise a rank-1 lattice (k + 1/2) / n, frac(k m / n + 1/(2n)) with m coprime to n
// near n / golden ratio: every row and column of the n x n grid holds exactly one sample, like
// the rotated grid, and the pattern is not aligned with the axes.
constexpr int kMaxSupersamples = 64;
int supersampleOffsets(int n, float ox[], float oy[]) {
  n = std::clamp(n, 1, kMaxSupersamples);
  if (n == 1) {
    ox[0] = oy[0] = 0.5f;
    return 1;
  }
  if (n == 4) {
    const float rx[4] = {0.375f, 0.875f, 0.125f, 0.625f}, ry[4] = {0.125f, 0.375f, 0.625f, 0.875f};
    for (int k = 0; k < 4; ++k) ox[k] = rx[k], oy[k] = ry[k];
    return 4;
  }
  const double target = n / 1.6180339887498949;
  int m = 1;
  for (int c = 1; c < n; ++c)
    if (std::gcd(c, n) == 1 && std::abs(c - target) < std::abs(m - target)) m = c;
  for (int k = 0; k < n; ++k) {
    ox[k] = float((k + 0.5) / n);
    oy[k] = float(((std::int64_t(k) * m) % n + 0.5) / n);
  }
  return n;
}

// ---- Sampling ----------------------------------------------------------------------------

// Texel fetch: one 16-byte load of an RGBA texel.
struct Texels {
  const float* data;
  int w, h;
};

using Px = __m128;
inline Px load(const Texels& t, std::size_t idx) { return _mm_loadu_ps(t.data + idx * 4); }
inline Px zero() { return _mm_setzero_ps(); }
inline Px splat(float a) { return _mm_set1_ps(a); }
inline Px add(Px a, Px b) { return _mm_add_ps(a, b); }
inline Px mul(Px a, Px b) { return _mm_mul_ps(a, b); }
inline Px madd(Px a, float w, Px acc) { return _mm_add_ps(acc, _mm_mul_ps(a, _mm_set1_ps(w))); }
inline Px pmax0(Px a) { return _mm_max_ps(a, _mm_setzero_ps()); }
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
inline void storeAcc(float* o, Px a) { _mm_store_ps(o, a); }
inline Px loadAcc(const float* o) { return _mm_load_ps(o); }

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

// The paper's four modes (Fig. 9) and bicubic, at continuous pixel coordinates (texel centres
// at +0.5).
template <Sampling S>
inline Px sample(const Texels& t, float px, float py) {
  const std::size_t w = std::size_t(t.w);
  if constexpr (S == Sampling::Point) {
    const int i = int(clampf(px, 0.0f, float(t.w - 1)));
    const int j = int(clampf(py, 0.0f, float(t.h - 1)));
    return load(t, std::size_t(j) * w + std::size_t(i));
  } else if constexpr (S == Sampling::U) {  // linear in u, nearest in v
    const float x = clampf(px - 0.5f, 0.0f, float(t.w - 1));
    const int i = std::min(int(x), t.w - 2);
    const float fx = x - float(i);
    const int j = int(clampf(py, 0.0f, float(t.h - 1)));
    const std::size_t o = std::size_t(j) * w + std::size_t(i);
    return madd(load(t, o + 1), fx, mul(load(t, o), splat(1.0f - fx)));
  } else if constexpr (S == Sampling::V) {  // nearest in u, linear in v
    const int i = int(clampf(px, 0.0f, float(t.w - 1)));
    const float y = clampf(py - 0.5f, 0.0f, float(t.h - 1));
    const int j = std::min(int(y), t.h - 2);
    const float fy = y - float(j);
    const std::size_t o = std::size_t(j) * w + std::size_t(i);
    return madd(load(t, o + w), fy, mul(load(t, o), splat(1.0f - fy)));
  } else if constexpr (S == Sampling::Bilinear) {  // the paper's UV interpolation
    const float x = clampf(px - 0.5f, 0.0f, float(t.w - 1));
    const float y = clampf(py - 0.5f, 0.0f, float(t.h - 1));
    const int i = std::min(int(x), t.w - 2), j = std::min(int(y), t.h - 2);
    const float fx = x - float(i), fy = y - float(j);
    const std::size_t o = std::size_t(j) * w + std::size_t(i);
    const Px top = madd(load(t, o + 1), fx, mul(load(t, o), splat(1.0f - fx)));
    const Px bot = madd(load(t, o + w + 1), fx, mul(load(t, o + w), splat(1.0f - fx)));
    return madd(bot, fy, mul(top, splat(1.0f - fy)));
  } else {  // Bicubic (Catmull-Rom), 4 x 4 taps; clamped at 0 (its lobes can undershoot)
    const float x = clampf(px - 0.5f, 1.0f, float(t.w - 2));
    const float y = clampf(py - 0.5f, 1.0f, float(t.h - 2));
    const int i = std::min(int(x), t.w - 3), j = std::min(int(y), t.h - 3);
    float wx[4], wy[4];
    catmullRom(x - float(i), wx);
    catmullRom(y - float(j), wy);
    Px acc = zero();
    std::size_t o = (std::size_t(j) - 1) * w + std::size_t(i) - 1;
    for (int b = 0; b < 4; ++b, o += w) {
      Px row = mul(load(t, o), splat(wx[0]));
      row = madd(load(t, o + 1), wx[1], row);
      row = madd(load(t, o + 2), wx[2], row);
      row = madd(load(t, o + 3), wx[3], row);
      acc = madd(row, wy[b], acc);
    }
    return pmax0(acc);
  }
}

// The lane-wise part of point and bilinear sampling: texel index and fractions of a whole
// chunk of coordinates computed 8 at a time (the clamps and float -> int conversions are most
// of a scalar tap's cost), leaving only the 1 or 4 texel loads per pixel to the scalar loop.
// Same clamping rules as sample<S>.
template <Sampling S>
inline void prepareTaps(const Texels& t, const float* cx, const float* cy, int n,
                        std::int32_t* idx, float* fx, float* fy) {
  using B = simd::Batch;
  using I = simd::IBatch;
  const B zero(0.0f);
  const B wMax(float(t.w - 1)), hMax(float(t.h - 1));
  const I w(t.w);
  for (int k = 0; k < n; k += simd::kLanes) {
    B x = B::load_aligned(cx + k), y = B::load_aligned(cy + k);
    if constexpr (S == Sampling::Bilinear) {
      x = x - B(0.5f);
      y = y - B(0.5f);
    }
    // max(x, 0) first: a NaN lane becomes 0 (maxps returns its second operand for NaN).
    x = xsimd::min(xsimd::max(x, zero), wMax);
    y = xsimd::min(xsimd::max(y, zero), hMax);
    I i = xsimd::to_int(x), j = xsimd::to_int(y);  // truncation = floor for x >= 0
    if constexpr (S == Sampling::Bilinear) {
      i = xsimd::min(i, I(t.w - 2));
      j = xsimd::min(j, I(t.h - 2));
      (x - xsimd::to_float(i)).store_aligned(fx + k);
      (y - xsimd::to_float(j)).store_aligned(fy + k);
    }
    (j * w + i).store_aligned(idx + k);
  }
}

template <Sampling S>
inline Px tapPrepared(const Texels& t, std::int32_t idx, float fx, float fy) {
  const std::size_t o = std::size_t(std::uint32_t(idx));
  if constexpr (S == Sampling::Point) {
    return load(t, o);
  } else {
    const std::size_t w = std::size_t(t.w);
    const Px a = load(t, o), b = load(t, o + 1), c = load(t, o + w), d = load(t, o + w + 1);
    const Px top = add(a, mul(splat(fx), _mm_sub_ps(b, a)));
    const Px bot = add(c, mul(splat(fx), _mm_sub_ps(d, c)));
    return add(top, mul(splat(fy), _mm_sub_ps(bot, top)));
  }
}

// ---- The hot loop ------------------------------------------------------------------------

constexpr int kChunk = 64;      // pixels whose coordinates are computed before sampling
constexpr int kBandRows = 8;    // rows per task (even: pixel duplication blocks never straddle)

// The mapping of a level, with its compile-time variant bits.
template <class M, bool Flag, bool Fast>
struct Mapper {
  const M& m;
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
    if (fastMath) f(Mapper<M, decltype(flag)::value, true>{m});
    else f(Mapper<M, decltype(flag)::value, false>{m});
  };
  layout.visit([&](const auto& m) {
    using M = std::decay_t<decltype(m)>;
    if constexpr (std::is_same_v<M, CrossMapping>) {
      if (m.equalArea) withFast(m, std::true_type{});
      else withFast(m, std::false_type{});
    } else if constexpr (std::is_same_v<M, CloverMapping>) {
      if (m.octahedral) withFast(m, std::true_type{});
      else withFast(m, std::false_type{});
    } else {
      withFast(m, std::false_type{});
    }
  });
}

// Texel coordinates of `n` rays at pixel coordinates (x0 + k * step + ox, py), k < n, into
// cx, cy (which have room for n rounded up to whole batches).
template <bool Simd, class Map>
inline void coords(const Map& map, const View& v, float x0, float step, float py, int n,
                   float* cx, float* cy) {
  const float b = v.ey - py * v.sy;
  const float bx = v.f[0] + v.u[0] * b, by = v.f[1] + v.u[1] * b, bz = v.f[2] + v.u[2] * b;
  if constexpr (Simd) {
    using B = simd::Batch;
    alignas(64) float lane[simd::kLanes];
    for (int k = 0; k < simd::kLanes; ++k) lane[k] = float(k);
    const B laneB = B::load_aligned(lane);
    for (int k = 0; k < n; k += simd::kLanes) {
      const B px = B(x0 + float(k) * step) + laneB * B(step);
      const B a = px * B(v.sx) - B(v.ex);
      const B x = B(bx) + B(v.r[0]) * a, y = B(by) + B(v.r[1]) * a, z = B(bz) + B(v.r[2]) * a;
      B ox, oy;
      map(x, y, z, ox, oy);
      ox.store_unaligned(cx + k);
      oy.store_unaligned(cy + k);
    }
  } else {
    for (int k = 0; k < n; ++k) {
      const float a = (x0 + float(k) * step) * v.sx - v.ex;
      const float x = bx + v.r[0] * a, y = by + v.r[1] * a, z = bz + v.r[2] * a;
      map(x, y, z, cx[k], cy[k]);
    }
  }
}

struct Job {
  const View* view;
  Texels tex;
  Frame* out;
  int nss;
  const float* ox;
  const float* oy;
};

// One band of rows [y0, y1). Dup: one key ray per 2 x 2 block, at the block's centre, copied to
// the block's (up to) four pixels (Table 2's pixel duplication).
template <bool Simd, Sampling S, bool Dup, class Map>
void renderBand(const Map& map, const Job& job, int y0, int y1) {
  Frame& out = *job.out;
  const View& v = *job.view;
  const int W = out.width;
  alignas(64) float cx[kChunk + simd::kLanes], cy[kChunk + simd::kLanes];
  alignas(16) float acc[kChunk * 4];
  alignas(64) std::int32_t idx[kChunk + simd::kLanes];
  alignas(64) float fx[kChunk + simd::kLanes], fy[kChunk + simd::kLanes];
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
        const float step = Dup ? 2.0f : 1.0f;
        const float x0 = float(k0) * step + (Dup ? 2.0f * job.ox[s] : job.ox[s]);
        const float py = float(y) + (Dup ? 2.0f * job.oy[s] : job.oy[s]);
        coords<Simd>(map, v, x0, step, py, n, cx, cy);
        if constexpr (Simd && (S == Sampling::Point || S == Sampling::Bilinear)) {
          prepareTaps<S>(job.tex, cx, cy, n, idx, fx, fy);
          if (s == 0) {
            for (int k = 0; k < n; ++k)
              storeAcc(acc + 4 * k, tapPrepared<S>(job.tex, idx[k], fx[k], fy[k]));
          } else {
            for (int k = 0; k < n; ++k)
              storeAcc(acc + 4 * k, add(loadAcc(acc + 4 * k),
                                        tapPrepared<S>(job.tex, idx[k], fx[k], fy[k])));
          }
        } else if (s == 0) {
          for (int k = 0; k < n; ++k) storeAcc(acc + 4 * k, sample<S>(job.tex, cx[k], cy[k]));
        } else {
          for (int k = 0; k < n; ++k)
            storeAcc(acc + 4 * k, add(loadAcc(acc + 4 * k), sample<S>(job.tex, cx[k], cy[k])));
        }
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
void runFrame(const Map& map, const Job& job, int threads) {
  const int h = job.out->height;
  const int bands = (h + kBandRows - 1) / kBandRows;
  auto body = [&](const tbb::blocked_range<int>& r) {
    for (int b = r.begin(); b < r.end(); ++b)
      renderBand<Simd, S, Dup>(map, job, b * kBandRows, std::min(h, (b + 1) * kBandRows));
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
void dispatch(const Layout& layout, const Job& job, const RenderOptions& o, int threads) {
  auto withSampling = [&](auto map) {
    auto go = [&](auto s, auto dup) {
      runFrame<Simd, decltype(s)::value, decltype(dup)::value>(map, job, threads);
    };
    auto withDup = [&](auto s) {
      if (o.pixelDuplication) go(s, std::true_type{});
      else go(s, std::false_type{});
    };
    switch (o.sampling) {
      case Sampling::Point: withDup(std::integral_constant<Sampling, Sampling::Point>{}); break;
      case Sampling::U: withDup(std::integral_constant<Sampling, Sampling::U>{}); break;
      case Sampling::V: withDup(std::integral_constant<Sampling, Sampling::V>{}); break;
      case Sampling::Bilinear:
        withDup(std::integral_constant<Sampling, Sampling::Bilinear>{});
        break;
      case Sampling::Bicubic: withDup(std::integral_constant<Sampling, Sampling::Bicubic>{}); break;
    }
  };
  withMapper(layout, o.fastMath, withSampling);
}

int resolveThreads(int t) {
  if (t > 0) return t;
  return std::max(1, tbb::this_task_arena::max_concurrency());
}

}  // namespace

int mipLevelFor(const RenderMap& map, const Camera& camera, const RenderOptions& o, int width,
                int height) {
  if (!o.mipmap || map.levels().size() <= 1 || width <= 0 || height <= 0) return 0;
  const Camera c = applyLimits(camera, hardLimits());
  // The angle a sample covers at the view's centre (the largest on a rectilinear image), over
  // the map's texel size: a level whose texels are no smaller than the samples cannot alias.
  const Vec2d e = imagePlaneHalfExtent(c, width, height);
  const double pixelAngle = 2.0 * e.x / width / std::sqrt(double(std::max(o.supersamples, 1)));
  const double ratio = pixelAngle / map.layout().delta();
  if (!(ratio >= 2.0)) return 0;
  const int level = int(std::floor(std::log2(ratio)));
  return std::clamp(level, 0, int(map.levels().size()) - 1);
}

namespace {
void renderImpl(const RenderMap& map, const Camera& camera, const RenderOptions& o, Frame& out,
                bool simd) {
  if (out.width <= 0 || out.height <= 0) {
    out.rgb.clear();
    return;
  }
  const std::size_t n = std::size_t(out.width) * out.height * 3;
  if (out.rgb.size() != n) out.rgb.resize(n);
  const Camera c = applyLimits(camera, hardLimits());
  const View v = makeView(c, out.width, out.height);
  const auto& lv = map.levels()[std::size_t(mipLevelFor(map, c, o, out.width, out.height))];
  float ox[kMaxSupersamples], oy[kMaxSupersamples];
  const int nss = supersampleOffsets(o.supersamples, ox, oy);
  const Job job{&v, Texels{lv.rgba.data(), lv.layout.width(), lv.layout.height()}, &out, nss, ox,
                oy};
  const int threads = resolveThreads(o.threads);
  if (simd) dispatch<true>(lv.layout, job, o, threads);
  else dispatch<false>(lv.layout, job, o, threads);
}
}  // namespace

void detail::renderFrameScalar(const RenderMap& map, const Camera& camera, const RenderOptions& o,
                               Frame& out) {
  renderImpl(map, camera, o, out, false);
}

void renderFrame(const RenderMap& map, const Camera& camera, const RenderOptions& o, Frame& out) {
  renderImpl(map, camera, o, out, true);
}

void renderFrame(const RenderMap& map, const Camera& camera, const RenderOptions& o, int width,
                 int height, Frame& out) {
  out.width = std::max(width, 0);
  out.height = std::max(height, 0);
  renderFrame(map, camera, o, out);
}

int detail::simdLanes() { return simd::kLanes; }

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

RenderOptions qualityPreset(std::string_view name) {
  RenderOptions o;
  if (name == "fast") {
    o.pixelDuplication = true;
    o.fastMath = true;
  } else if (name == "balanced") {
  } else if (name == "accurate") {
    o.sampling = Sampling::Bicubic;
    o.supersamples = 4;
  } else {
    throw std::invalid_argument("unknown quality preset '" + std::string(name) +
                                "' (expected fast, balanced or accurate)");
  }
  return o;
}

}  // namespace occ
