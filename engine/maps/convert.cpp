#include "engine/maps/convert.hpp"

#include "engine/diag/format.hpp"
#include "engine/io/image.hpp"

#include <immintrin.h>  // SSE (the x86-64 baseline): a texel tap in one register
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <chrono>
#include <array>
#include <atomic>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <thread>

namespace occ {

namespace {

std::string fmt(double v) {
  return formatNumber(v, 4);
}

void checkImage(const EnvMap& m, const char* what) {
  if (m.width() <= 0 || m.height() <= 0 || m.rgb.size() != std::size_t(m.layout.texelCount()) * 3)
    throw std::invalid_argument(std::string(what) + ": map image does not match its layout");
}

// Calls progress(fraction) from the thread that started the parallel work only: the contract of
// ProgressFn (engine/maps/env_map.hpp).
class ProgressCounter {
 public:
  ProgressCounter(const ProgressFn& fn, std::int64_t total)
      : fn_(fn), total_(std::max<std::int64_t>(1, total)), caller_(std::this_thread::get_id()) {}
  void add(std::int64_t n) {
    const std::int64_t done = done_ += n;
    if (fn_ && std::this_thread::get_id() == caller_) fn_(double(done) / double(total_));
  }
  void finish() {
    if (fn_) fn_(1.0);
  }

 private:
  const ProgressFn& fn_;
  std::int64_t total_;
  std::atomic<std::int64_t> done_{0};
  std::thread::id caller_;
};

// ---- Parts of a packed image ------------------------------------------------------------------
// Every layout packs congruent parts on a grid (layout.hpp): cross two blocks stacked, clover and
// octahedral two squares side by side, cube six faces in a row, latlong one. Each part has the
// guard band around it, so changing the guard shifts each part by its own offset.
struct Parts {
  int nx = 1, ny = 1;  // parts across and down
  int pw = 0, ph = 0;  // part size, guard included
};

Parts partsOf(const Layout& l) {
  Parts p;
  switch (l.kind()) {
    case LayoutKind::Cross:
    case LayoutKind::CrossEA: p.ny = 2; break;
    case LayoutKind::Clover:
    case LayoutKind::Octahedral: p.nx = 2; break;
    case LayoutKind::Cube: p.nx = 6; break;
    case LayoutKind::LatLong: break;
  }
  p.pw = l.width() / p.nx;
  p.ph = l.height() / p.ny;
  return p;
}

// For each column (row) of the new image: the column (row) of the old image holding the same
// texel, or -1 where the new texel lies beyond the old image's part (to be filled from its
// direction).
std::vector<int> sameTexelIndex(int nParts, int newPart, int oldPart, int newGuard, int oldGuard) {
  std::vector<int> idx(std::size_t(nParts) * newPart, -1);
  for (int k = 0; k < nParts; ++k)
    for (int l = 0; l < newPart; ++l) {
      const int lo = l - newGuard + oldGuard;
      if (lo >= 0 && lo < oldPart) idx[std::size_t(k) * newPart + l] = k * oldPart + lo;
    }
  return idx;
}

// Bilinear tap of a whole map at a continuous pixel coordinate (texel centres at +0.5), for the
// few texels of a guard band; latlong wraps its columns (its file form has no guard band),
// everything else clamps at the border.
void sampleSlow(const EnvMap& m, const Vec2d& p, float* out) {
  const int w = m.width(), h = m.height();
  const bool wrap = m.layout.kind() == LayoutKind::LatLong;
  const int G = m.layout.guard(), W = w - 2 * G;
  const double x = p.x - 0.5, y = p.y - 0.5;
  const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
  const double fx = x - x0, fy = y - y0;
  auto col = [&](int i) {
    if (wrap) return G + (((i - G) % W) + W) % W;
    return std::clamp(i, 0, w - 1);
  };
  auto row = [&](int j) { return std::clamp(j, 0, h - 1); };
  const int cx[2] = {col(x0), col(x0 + 1)}, cy[2] = {row(y0), row(y0 + 1)};
  const double wx[2] = {1 - fx, fx}, wy[2] = {1 - fy, fy};
  double acc[3] = {0, 0, 0};
  for (int b = 0; b < 2; ++b)
    for (int a = 0; a < 2; ++a) {
      const float* t = m.texel(cx[a], cy[b]);
      for (int c = 0; c < 3; ++c) acc[c] += wx[a] * wy[b] * t[c];
    }
  for (int c = 0; c < 3; ++c) out[c] = float(acc[c]);
}

// ---- The resampler ----------------------------------------------------------------------------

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
inline __m128 load3(const float* t) { return _mm_loadu_ps(t); }
inline __m128 load3Safe(const float* t) { return _mm_setr_ps(t[0], t[1], t[2], 0.0f); }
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
inline __m128 tap(const SourceLevel& s, float px, float py) {
  __m128 x = _mm_set1_ps(px - 0.5f), y = _mm_set1_ps(py - 0.5f);
  clampCoords(s, x, y);
  // floor with SSE2: truncate, then step down where that rounded up (negative fractions).
  __m128i ix = _mm_cvttps_epi32(x), iy = _mm_cvttps_epi32(y);
  ix = _mm_add_epi32(ix, _mm_castps_si128(_mm_cmpgt_ps(_mm_cvtepi32_ps(ix), x)));
  iy = _mm_add_epi32(iy, _mm_castps_si128(_mm_cmpgt_ps(_mm_cvtepi32_ps(iy), y)));
  const float fx = _mm_cvtss_f32(_mm_sub_ps(x, _mm_cvtepi32_ps(ix)));
  const float fy = _mm_cvtss_f32(_mm_sub_ps(y, _mm_cvtepi32_ps(iy)));
  __m128 t[4];
  texels2x2(s, _mm_cvtsi128_si32(ix), _mm_cvtsi128_si32(iy), t);
  __m128 acc = _mm_mul_ps(t[0], _mm_set1_ps((1 - fx) * (1 - fy)));
  acc = madd(t[1], fx * (1 - fy), acc);
  acc = madd(t[2], (1 - fx) * fy, acc);
  return madd(t[3], fx * fy, acc);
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

RipLevels latlongRipLevels(const EnvMap& src, float* scratch, std::size_t scratchFloats) {
  RipLevels rip;
  const int h = src.height();
  SourceLevel base;
  base.top = base.bottom = src.rgb.data();
  base.w = src.width(), base.h = h, base.cap = h;
  base.stride = std::size_t(base.w) * 3;
  base.wrap = true;
  rip.levels.push_back(base);
  // Plan the levels (their sizes and caps), then place and fill them.
  std::vector<std::size_t> offset;
  std::size_t total = 0;
  for (int l = 1; rip.levels.back().w % 2 == 0 && rip.levels.back().w / 2 >= 32; ++l) {
    const SourceLevel& below = rip.levels.back();
    const double c = std::min(1.0, 1.5 / double(1 << std::min(l, 30)));
    // Rows whose centre latitude has cos <= c: |latitude| >= acos(c), from each pole.
    int cap = int(std::ceil(double(h) * (0.5 - std::acos(c) / kPi))) + 2;
    if (2 * cap >= h) cap = h;
    cap = std::min(cap, below.cap);
    if (cap <= 0) break;
    SourceLevel lv = below;
    lv.w = below.w / 2;
    lv.cap = cap;
    lv.stride = std::size_t(lv.w) * 3;
    lv.xScale = below.xScale * 0.5;
    offset.push_back(total);
    total += std::size_t(lv.full() ? h : 2 * cap) * lv.stride;
    rip.levels.push_back(lv);
  }
  float* store = scratch;
  if (total > scratchFloats || !scratch) {
    resizeZeroed(rip.own, total, Fill::None);  // every texel written below
    store = rip.own.data();
  }
  for (std::size_t l = 1; l < rip.levels.size(); ++l) {
    SourceLevel& lv = rip.levels[l];
    const SourceLevel& below = rip.levels[l - 1];
    const int rows = lv.full() ? h : 2 * lv.cap, cap = lv.cap;
    lv.top = store + offset[l - 1];
    lv.bottom = lv.full() ? lv.top : lv.top + std::size_t(cap) * lv.stride;
    tbb::parallel_for(tbb::blocked_range<int>(0, rows, 16), [&](const tbb::blocked_range<int>& r) {
      for (int k = r.begin(); k != r.end(); ++k) {
        const int j = lv.full() || k < cap ? k : h - cap + (k - cap);  // the row this is
        const float* b = below.row(j);
        float* o = const_cast<float*>(lv.row(j));
        for (int i = 0; i < lv.w; ++i)
          for (int ch = 0; ch < 3; ++ch) o[i * 3 + ch] = 0.5f * (b[6 * i + ch] + b[6 * i + 3 + ch]);
      }
    });
  }
  return rip;
}

constexpr int kTile = 16;            // texels a side of the tiles the exact mapping is checked on
constexpr double kTolerance = 0.02;  // source texels: largest error of the interpolated mapping
constexpr int kMaxSamples = 16;      // per axis and texel, where the source is much finer
constexpr int kMaxSamplesExact = 8;

// p moved by whole periods to within half a period of ref (no change without a period).
inline double unwrapNear(double p, double ref, double period) {
  return period > 0 ? p + period * std::round((ref - p) / period) : p;
}

int samplesFor(double sourceTexels) {
  // At most a source texel apart (the bilinear weights of taps a texel apart sum to one), and
  // at least 2; the small slack keeps an exact 2.0 at 2 samples.
  return std::clamp(int(std::ceil(sourceTexels - 1e-3)), 2, kMaxSamples);
}

// One axis of a separable filter: for each destination texel along it, the weights of source
// texels first .. first + n - 1 (columns are wrapped into [0, period) when there is one).
struct Filter1D {
  struct Taps {
    int first = 0, n = 0;
    std::size_t offset = 0;  // into weights
  };
  std::vector<Taps> taps;
  std::vector<float> weights;
  int maxN = 0;
};

// The 1-D form of the resampler's filter for `count` destination texels, where pos(t) is the
// source pixel coordinate at destination coordinate t (any turn of a wrapping source: positions
// are moved by whole periods to follow on from the texel's first edge): per texel k =
// samplesFor(its extent) samples at the centres of k equal parts, each a linear tap, weights
// 1 / k. Tap coordinates are clamped to [lo, hi] like the tiles' (clampCoords).
template <class Pos>
Filter1D filter1D(int count, double period, const Pos& pos, double lo, double hi) {
  Filter1D f;
  f.taps.resize(std::size_t(count));
  auto near = [&](double t, double ref) { return unwrapNear(pos(t), ref, period); };
  double e0 = pos(0.0);
  std::array<double, kMaxSamples> t{};
  for (int i = 0; i < count; ++i) {
    // The last texel's far edge from inside: at count itself the destination may be another
    // block (cross's XY cylinder follows its XZ block).
    const double e1 = near(i + 1 < count ? i + 1.0 : std::nextafter(double(count), 0.0), e0);
    const int k = samplesFor(std::abs(e1 - e0));
    double tMin = std::numeric_limits<double>::infinity(), tMax = -tMin;
    for (int a = 0; a < k; ++a) {
      t[std::size_t(a)] = std::clamp(near(i + (a + 0.5) / k, e0) - 0.5, lo, hi);
      tMin = std::min(tMin, t[std::size_t(a)]);
      tMax = std::max(tMax, t[std::size_t(a)]);
    }
    Filter1D::Taps& tp = f.taps[std::size_t(i)];
    const int first = int(std::floor(tMin));
    tp.n = int(std::floor(tMax)) + 2 - first;
    tp.offset = f.weights.size();
    f.weights.resize(f.weights.size() + std::size_t(tp.n), 0.0f);
    for (int a = 0; a < k; ++a) {
      const double c = std::floor(t[std::size_t(a)]), fr = t[std::size_t(a)] - c;
      f.weights[tp.offset + std::size_t(int(c) - first)] += float((1.0 - fr) / k);
      f.weights[tp.offset + std::size_t(int(c) - first + 1)] += float(fr / k);
    }
    tp.first = period > 0 ? int(first - period * std::floor(first / period)) : first;
    f.maxN = std::max(f.maxN, tp.n);
    e0 = e1;
  }
  return f;
}

// The destination rows [first, second) whose mapping from the source is separable (none when
// first == second). From a latlong source: the XZ cylinder, the upper block of cross and
// cross-ea, whose angle is the longitude plus a quarter turn and whose height v (w) gives the
// latitude atan(v) (asin(w)) on every column; and a latlong destination's rows between its poles
// (its guard rows beyond a pole are half a turn round).
template <class SM, class DM>
std::pair<int, int> separableRows(const SM&, const DM& dm) {
  if constexpr (std::is_same_v<SM, LatLongMapping> && std::is_same_v<DM, CrossMapping>)
    return {0, dm.blockHeight()};
  if constexpr (std::is_same_v<SM, LatLongMapping> && std::is_same_v<DM, LatLongMapping>)
    return {dm.G, dm.G + dm.H};
  return {0, 0};
}

// Resamples with the source mapping SM and the destination mapping DM known at compile time (the
// hot loop has no virtual call and no branch on the layouts).
//
// Each destination texel averages a ki x kj grid of bilinear source taps spread over its
// footprint, with samples at most one source texel apart (and at least 2 x 2): a box filter over
// the footprint of the bilinearly reconstructed source, which is antialiased and keeps the
// solid-angle-weighted mean (the partition of unity of the bilinear weights). A single sharper
// tap (clamped Catmull-Rom) where the texel is no larger than the source's was tried and dropped:
// it is not an integral over the footprint and lost 0.6-1.4 % of the energy of a small sun
// (tests/maps/convert_test.cpp, Energy...).
//
// Where the samples land in the source is the costly part (a direction per sample, then atan2
// and square roots). Within a tile the map destination pixel -> source pixel is smooth, except
// across seams (a part's edge, latlong's wrap, a cube edge): so it is evaluated exactly at the
// tile's corners and at five more points (the corners of its four quarters); where bilinear
// interpolation of the corners is within kTolerance source texels the samples use it; else,
// where the biquadratic through those nine points is within kTolerance at the quarters' centres
// (four more points), that; elsewhere the tile is split into its quarters (which reuse the
// points already mapped), down to single texels whose samples are all mapped exactly.
//
// Blocks where the mapping is separable (separableRows: the XZ cylinder of cross from a latlong)
// need none of this: there the filter is a product of two 1-D filters with every sample mapped
// exactly, applied in two passes (Resampler::separable).
template <class SM, class DM>
class Resampler {
 public:
  Resampler(const SM& sm, const DM& dm, const std::vector<SourceLevel>& levels, float* out, int dstW,
            int dstH)
      : sm_(sm), dm_(dm), levels_(levels), out_(out), w_(dstW), h_(dstH),
        period_(levels.front().wrap ? double(levels.front().w) : 0.0) {}

  // The separable rows last: convert may have lent them to the source's levels.
  void run(ProgressCounter& progress) {
    const auto [s0, s1] = separableRows(sm_, dm_);
    tiles(0, s0, progress);
    tiles(s1, h_, progress);
    if (s1 > s0) separable(s0, s1, progress);
  }

 private:
  // The tiles of rows [r0, r1).
  void tiles(int r0, int r1, ProgressCounter& progress) {
    const int tilesY = (r1 - r0 + kTile - 1) / kTile;
    tbb::parallel_for(tbb::blocked_range<int>(0, tilesY, 1), [&](const tbb::blocked_range<int>& r) {
      for (int ty = r.begin(); ty != r.end(); ++ty) {
        const int j0 = r0 + ty * kTile, nj = std::min(kTile, r1 - j0);
        Vec2d left0 = exact(0, j0), left1 = exact(0, j0 + nj);
        for (int i0 = 0; i0 < w_; i0 += kTile) {
          const int ni = std::min(kTile, w_ - i0);
          const Vec2d right0 = exact(i0 + ni, j0), right1 = exact(i0 + ni, j0 + nj);
          tile(i0, j0, ni, nj, left0, unwrap(right0, left0), unwrap(left1, left0),
               unwrap(right1, left0));
          left0 = right0;
          left1 = right1;
        }
        progress.add(std::int64_t(nj) * w_);
      }
    });
  }

  // Rows [r0, r1), where the mapping is separable (separableRows): source x depends on the
  // destination x alone, source y on the destination y alone. The same filter as the tiles (a
  // grid of bilinear taps over each texel's footprint, samplesFor of its extent a side) is then
  // a product of two 1-D filters, applied as two passes: per destination row the few source rows
  // it reaches are blended into one row (contiguous, a texel's rows at once), which the row's
  // texels then filter along x. Level 0 only: without the tiles' interpolation the samples cost
  // little, so the coarser levels would save nothing.
  void separable(int r0, int r1, ProgressCounter& progress) {
    const SourceLevel& s = levels_.front();
    const double yRef = 0.5 * (r0 + r1), xRef = 0.5 * w_;
    const Filter1D fx = filter1D(w_, period_, [&](double x) { return exact(x, yRef).x; }, -2.0 * s.w, 3.0 * s.w);
    const Filter1D fy = filter1D(r1 - r0, 0.0, [&](double y) { return exact(xRef, r0 + y).y; }, -2.0, s.h + 2.0);
    // A blended row holds the source's columns plus, to its right, the first maxN again (so that
    // a texel's taps need no wrap) and one float of padding for the 4-float loads.
    const std::size_t rowFloats = std::size_t(s.w + fx.maxN) * 3 + 1;
    tbb::parallel_for(tbb::blocked_range<int>(0, r1 - r0, 8), [&](const tbb::blocked_range<int>& r) {
      std::vector<float> blend(rowFloats, 0.0f);
      for (int jj = r.begin(); jj != r.end(); ++jj) {
        blendRows(s, fy, jj, blend.data());
        std::memcpy(blend.data() + std::size_t(s.w) * 3, blend.data(), std::size_t(fx.maxN) * 3 * sizeof(float));
        float* o = out_ + std::size_t(r0 + jj) * w_ * 3;
        for (int i = 0; i < w_; ++i, o += 3) {
          const Filter1D::Taps& t = fx.taps[std::size_t(i)];
          const float* b = blend.data() + std::size_t(t.first) * 3;
          const float* wt = fx.weights.data() + t.offset;
          __m128 acc = _mm_mul_ps(load3(b), _mm_set1_ps(wt[0]));
          for (int a = 1; a < t.n; ++a) acc = madd(load3(b + 3 * a), wt[a], acc);
          store3(o, acc);
        }
      }
      progress.add(std::int64_t(r.size()) * w_);
    });
  }

  // The source rows that destination row jj of a separable block reaches, blended by its
  // weights into `row` (the source's width): rows beyond a pole are the rows on the far side,
  // half a turn round (SourceLevel::texel).
  static void blendRows(const SourceLevel& s, const Filter1D& fy, int jj, float* row) {
    const Filter1D::Taps& t = fy.taps[std::size_t(jj)];
    const std::size_t n = std::size_t(s.w) * 3;
    for (int b = 0; b < t.n; ++b) {
      int j = t.first + b;
      std::size_t shift = 0;
      if (s.wrap && (j < 0 || j >= s.h)) {
        j = j < 0 ? -1 - j : 2 * s.h - 1 - j;
        shift = std::size_t(s.w / 2) * 3;
      }
      const float* src = s.row(std::clamp(j, 0, s.h - 1));
      const float w = fy.weights[t.offset + std::size_t(b)];
      // row[k] (+)= w * src[(k + shift) mod n], in the two runs the shift makes.
      auto apply = [&](float* o, const float* in, std::size_t len) {
        if (b == 0)
          for (std::size_t k = 0; k < len; ++k) o[k] = w * in[k];
        else
          for (std::size_t k = 0; k < len; ++k) o[k] += w * in[k];
      };
      apply(row, src + shift, n - shift);
      apply(row + (n - shift), src, shift);
    }
  }

  Vec2d exact(double x, double y) const { return sm_.toPixel(dm_.direction(x, y)); }
  // The same, moved by whole turns of a wrapping (latlong) source to within half a turn of
  // `near`: the mapping is smooth across latlong's seam up to that jump of W texels, so tiles
  // across the seam interpolate like any other (their taps wrap, SourceLevel::texel).
  Vec2d exact(double x, double y, const Vec2d& near) const { return unwrap(exact(x, y), near); }
  Vec2d unwrap(Vec2d p, const Vec2d& near) const { return {unwrapNear(p.x, near.x, period_), p.y}; }

  // The level a tile's texels sample (levelFor of their footprint, from the corners).
  int tileLevel(int ni, int nj, const Vec2d& p00, const Vec2d& p10, const Vec2d& p01,
                const Vec2d& p11) const {
    const Vec2d B = p10 - p00, C = p01 - p00, D = p11 - p10 - p01 + p00;
    const double xExt = (std::max(std::abs(B.x), std::abs(B.x + D.x)) / ni +
                         std::max(std::abs(C.x), std::abs(C.x + D.x)) / nj);
    const double yExt = (std::max(std::abs(B.y), std::abs(B.y + D.y)) / ni +
                         std::max(std::abs(C.y), std::abs(C.y + D.y)) / nj);
    const double r0 = std::min({p00.y, p10.y, p01.y, p11.y}), r1 = std::max({p00.y, p10.y, p01.y, p11.y});
    return levelFor(xExt, yExt, r0, r1);
  }

  // Whether the interpolated position b is within kTolerance texels of the exact a, in texels of
  // the level sampled (whose columns are 1 / xScale level-0 columns wide): near latlong's poles
  // x curves fast, but only errors in the texels actually read matter.
  static bool close(const Vec2d& a, const Vec2d& b, double xScale) {
    return std::abs(a.x - b.x) * xScale <= kTolerance && std::abs(a.y - b.y) <= kTolerance;
  }

  // The mapping over a tile, u, v in [0, 1]: bilinear in its corners, or biquadratic in a
  // 3 x 3 grid of nodes (u at 0, um, 1; v at 0, vm, 1), the corners and the points the tile test
  // maps anyway. Along u at a given v it is a polynomial a + b u + c u^2 (bilinear: c = 0).
  struct Patch {
    Vec2d node[3][3];  // [u][v]; a bilinear patch uses the corners [0|2][0|2]
    double um = 0.5, vm = 0.5;
    bool quadratic = false;

    void row(double v, Vec2d& a, Vec2d& b, Vec2d& c) const {
      if (!quadratic) {
        const Vec2d q0 = node[0][0] + (node[0][2] - node[0][0]) * v, q2 = node[2][0] + (node[2][2] - node[2][0]) * v;
        a = q0, b = q2 - q0, c = Vec2d(0.0);
        return;
      }
      // Lagrange over the v nodes, then the u polynomial's coefficients from its three values.
      const double l0 = (v - vm) * (v - 1) / vm, l1 = v * (v - 1) / (vm * (vm - 1)), l2 = v * (v - vm) / (1 - vm);
      Vec2d q[3];
      for (int k = 0; k < 3; ++k) q[k] = node[k][0] * l0 + node[k][1] * l1 + node[k][2] * l2;
      a = q[0];
      c = q[0] / um + q[1] / (um * (um - 1)) + q[2] / (1 - um);
      b = q[2] - q[0] - c;
    }
    Vec2d at(double u, double v) const {
      Vec2d a, b, c;
      row(v, a, b, c);
      return a + (b + c * u) * u;
    }
    Patch onLevel(double xScale) const {  // the mapping is linear in x: move it onto a level
      Patch p = *this;
      for (auto& col : p.node)
        for (Vec2d& n : col) n.x *= xScale;
      return p;
    }
  };

  static Patch bilinearPatch(const Vec2d& p00, const Vec2d& p10, const Vec2d& p01, const Vec2d& p11) {
    Patch p;
    p.node[0][0] = p00, p.node[2][0] = p10, p.node[0][2] = p01, p.node[2][2] = p11;
    return p;
  }

  // The tile [i0, i0 + ni) x [j0, j0 + nj) with the mapping at its corners.
  void tile(int i0, int j0, int ni, int nj, Vec2d p00, Vec2d p10, Vec2d p01, Vec2d p11) {
    const int ha = (ni + 1) / 2, hb = (nj + 1) / 2;
    // The split points, where the tile is split (and reused as its quarters' corners); along a
    // side of one texel, which is not split, its middle.
    const double u = ni > 1 ? double(ha) / ni : 0.5, v = nj > 1 ? double(hb) / nj : 0.5;
    const double xm = i0 + u * ni, ym = j0 + v * nj;
    auto interp = [&](double s, double t) {
      return p00 * ((1 - s) * (1 - t)) + p10 * (s * (1 - t)) + p01 * ((1 - s) * t) + p11 * (s * t);
    };
    // The corners of the quarters, mapped exactly, tested against the interpolation in order.
    const double xs = levels_[std::size_t(tileLevel(ni, nj, p00, p10, p01, p11))].xScale;
    const Vec2d pc = exact(xm, ym, p00);
    bool smooth = close(pc, interp(u, v), xs);
    const Vec2d pt = exact(xm, j0, p00), pb = exact(xm, j0 + nj, p00);
    const Vec2d pl = exact(i0, ym, p00), pr = exact(i0 + ni, ym, p00);
    smooth = smooth && close(pt, interp(u, 0), xs) && close(pb, interp(u, 1), xs) &&
             close(pl, interp(0, v), xs) && close(pr, interp(1, v), xs);
    if (smooth) {
      interpolated(i0, j0, ni, nj, bilinearPatch(p00, p10, p01, p11));
      return;
    }
    // Not bilinear: biquadratic through the nine points mapped, if it predicts the centres of
    // the four quarters (four more points instead of the quarters' twenty).
    if (ni >= 4 && nj >= 4) {
      Patch q;
      q.quadratic = true;
      q.um = u, q.vm = v;
      const Vec2d grid[3][3] = {{p00, pl, p01}, {pt, pc, pb}, {p10, pr, p11}};
      std::copy(&grid[0][0], &grid[0][0] + 9, &q.node[0][0]);
      bool fits = true;
      for (const double s : {0.5 * u, 0.5 * (1 + u)})
        for (const double t : {0.5 * v, 0.5 * (1 + v)})
          fits = fits && close(exact(i0 + s * ni, j0 + t * nj, p00), q.at(s, t), xs);
      if (fits && interpolated(i0, j0, ni, nj, q)) return;
    }
    if (ni == 1 && nj == 1) return exactTexel(i0, j0);
    // pl, pr are corners of the halves when only j is split, pt, pb when only i is.
    if (ni == 1) {  // split along j only
      tile(i0, j0, 1, hb, p00, p10, pl, pr);
      tile(i0, j0 + hb, 1, nj - hb, pl, pr, p01, p11);
      return;
    }
    if (nj == 1) {
      tile(i0, j0, ha, 1, p00, pt, p01, pb);
      tile(i0 + ha, j0, ni - ha, 1, pt, p10, pb, p11);
      return;
    }
    tile(i0, j0, ha, hb, p00, pt, pl, pc);
    tile(i0 + ha, j0, ni - ha, hb, pt, p10, pc, pr);
    tile(i0, j0 + hb, ha, nj - hb, pl, pc, p01, pb);
    tile(i0 + ha, j0 + hb, ni - ha, nj - hb, pc, pr, pb, p11);
  }

  // The level for a footprint spanning xExtent x yExtent level-0 texels over source rows
  // [r0, r1]: the coarsest whose x extent is still at least the y extent (and at least a texel)
  // and that holds those rows.
  int levelFor(double xExtent, double yExtent, double r0, double r1) const {
    int l = 0;
    const double floorExtent = std::max(yExtent, 1.0);
    while (l + 1 < int(levels_.size()) && xExtent * levels_[std::size_t(l) + 1].xScale >= floorExtent &&
           levels_[std::size_t(l) + 1].holdsRows(r0 - 2, r1 + 2))
      ++l;
    return l;
  }

  // The tile's texels from the patch (in level-0 pixels). A biquadratic patch is taken only
  // in the common case (2 x 2 taps, inside the level): false, nothing written, otherwise.
  bool interpolated(int i0, int j0, int ni, int nj, const Patch& patch) {
    const SourceLevel& lv = levels_[std::size_t(
        tileLevel(ni, nj, patch.node[0][0], patch.node[2][0], patch.node[0][2], patch.node[2][2]))];
    const Patch p = patch.onLevel(lv.xScale);
    // The footprint from the bilinear part, A + B u + C v + D u v.
    const Vec2d B = p.node[2][0] - p.node[0][0], C = p.node[0][2] - p.node[0][0];
    const Vec2d D = p.node[2][2] - p.node[2][0] - p.node[0][2] + p.node[0][0];
    const int ki = samplesFor(std::max(glm::length(B), glm::length(B + D)) / ni);
    const int kj = samplesFor(std::max(glm::length(C), glm::length(C + D)) / nj);
    if (ki == 2 && kj == 2 && interpolatedInside(lv, i0, j0, ni, nj, p)) return true;
    if (p.quadratic) return false;
    // Elsewhere (a border, latlong's seam or a pole within reach, or more samples a texel): a
    // tap per sample, which wraps and clamps.
    const float norm = 1.0f / float(ki * kj);
    for (int j = j0; j < j0 + nj; ++j) {
      float* o = out_ + (std::size_t(j) * w_ + i0) * 3;
      for (int i = 0; i < ni; ++i, o += 3) {
        __m128 acc = _mm_setzero_ps();
        for (int b = 0; b < kj; ++b) {
          Vec2d base, slope, curve;
          p.row(((j - j0) * kj + b + 0.5) / (kj * nj), base, slope, curve);
          for (int a = 0; a < ki; ++a) {
            const Vec2d q = base + slope * ((i * ki + a + 0.5) / (ki * ni));
            acc = _mm_add_ps(acc, tap(lv, float(q.x), float(q.y)));
          }
        }
        store3(o, _mm_mul_ps(acc, _mm_set1_ps(norm)));
      }
    }
    return true;
  }

  // The common case of `interpolated` (2 x 2 taps a texel, the patch on the level lv) where
  // every tap lies well inside the rows and columns the level stores: the samples of a bilinear
  // patch lie within its corners' bounding box (of a biquadratic one, within a texel of its
  // nodes' box, which the tile test has checked against the exact mapping), so a box check
  // replaces the per-tap wrap, clamp and border tests, and tap offsets are counted from the
  // box's first row. Returns false (nothing written) otherwise.
  bool interpolatedInside(const SourceLevel& lv, int i0, int j0, int ni, int nj, const Patch& pa) {
    double x0 = pa.node[0][0].x, x1 = x0, y0 = pa.node[0][0].y, y1 = y0;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        if (!pa.quadratic && (a == 1 || b == 1)) continue;
        const Vec2d& p = pa.node[a][b];
        x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
      }
    // Tap cells [floor(c - 0.5), +1]; the 4-float load of a cell's right texel reads one float
    // of the texel after it, so x stays 2 texels from the right border. The margin covers the
    // float rounding of the interpolation (and a biquadratic patch's bulge).
    const double m = pa.quadratic ? 1.0 : 0.01;
    if (!(x0 >= 0.5 + m && x1 < lv.w - 2.5 - m && y0 >= 0.5 + m && y1 < lv.h - 1.5 - m)) return false;
    const int r0 = int(y0 - 0.5 - m), r1 = int(y1 - 0.5 + m) + 1;
    if (!lv.holdsRows(r0, r1)) return false;
    // Offsets within the box are computed in float: exact below 2^24.
    const double span = double(r1 - r0 + 1) * double(lv.stride);
    if (span >= double(1 << 24)) return false;
    const float* base = lv.row(r0);  // rows r0 .. r1 follow each other (one cap, or all)
    const float stride = float(lv.stride);
    const __m128 da = _mm_setr_ps(0.25f, 0.75f, 0.25f, 0.75f);
    const float du = 1.0f / float(ni);
    // Relative to the box's first row, texel centres at integers (the -0.5 of a tap folded in).
    const Vec2d shift(-0.5, -0.5 - r0);
    const __m128 quarter = _mm_set1_ps(0.25f), one = _mm_set1_ps(1.0f);
    for (int j = j0; j < j0 + nj; ++j) {
      float* o = out_ + (std::size_t(j) * w_ + i0) * 3;
      // The two sample rows of this texel row: lanes 0, 1 the upper, 2, 3 the lower.
      Vec2d a0, b0, c0, a1, b1, c1;
      pa.row((j - j0 + 0.25) / nj, a0, b0, c0);
      pa.row((j - j0 + 0.75) / nj, a1, b1, c1);
      a0 += shift, a1 += shift;
      auto lanes = [](double p, double q) { return _mm_setr_ps(float(p), float(p), float(q), float(q)); };
      const __m128 baseX = lanes(a0.x, a1.x), baseY = lanes(a0.y, a1.y);
      const __m128 slopeX = lanes(b0.x, b1.x), slopeY = lanes(b0.y, b1.y);
      const __m128 curvX = lanes(c0.x, c1.x), curvY = lanes(c0.y, c1.y);
      for (int i = 0; i < ni; ++i, o += 3) {
        const __m128 u = _mm_mul_ps(_mm_add_ps(_mm_set1_ps(float(i)), da), _mm_set1_ps(du));
        const __m128 x = _mm_add_ps(baseX, _mm_mul_ps(_mm_add_ps(slopeX, _mm_mul_ps(curvX, u)), u));
        const __m128 y = _mm_add_ps(baseY, _mm_mul_ps(_mm_add_ps(slopeY, _mm_mul_ps(curvY, u)), u));
        // Non-negative: truncation is the floor.
        const __m128 fxi = _mm_cvtepi32_ps(_mm_cvttps_epi32(x)), fyi = _mm_cvtepi32_ps(_mm_cvttps_epi32(y));
        const __m128 fx = _mm_sub_ps(x, fxi), fy = _mm_mul_ps(_mm_sub_ps(y, fyi), quarter);
        const __m128 gx = _mm_sub_ps(one, fx), gy = _mm_sub_ps(quarter, fy);  // 1/4 of each tap
        const __m128 w00 = _mm_mul_ps(gx, gy), w10 = _mm_mul_ps(fx, gy);
        const __m128 w01 = _mm_mul_ps(gx, fy), w11 = _mm_mul_ps(fx, fy);
        alignas(16) std::int32_t off[4];
        _mm_store_si128(reinterpret_cast<__m128i*>(off),
                        _mm_cvttps_epi32(_mm_add_ps(_mm_mul_ps(fyi, _mm_set1_ps(stride)),
                                                    _mm_mul_ps(fxi, _mm_set1_ps(3.0f)))));
        __m128 acc = _mm_setzero_ps();
        auto add = [&](const float* p, __m128 wa, __m128 wb, __m128 wc, __m128 wd) {
          acc = _mm_add_ps(acc, _mm_mul_ps(load3(p), wa));
          acc = _mm_add_ps(acc, _mm_mul_ps(load3(p + 3), wb));
          acc = _mm_add_ps(acc, _mm_mul_ps(load3(p + lv.stride), wc));
          acc = _mm_add_ps(acc, _mm_mul_ps(load3(p + lv.stride + 3), wd));
        };
#define OCC_LANE(k)                                                                        \
  add(base + off[k], _mm_shuffle_ps(w00, w00, k * 0x55), _mm_shuffle_ps(w10, w10, k * 0x55), \
      _mm_shuffle_ps(w01, w01, k * 0x55), _mm_shuffle_ps(w11, w11, k * 0x55))
        OCC_LANE(0);
        OCC_LANE(1);
        OCC_LANE(2);
        OCC_LANE(3);
#undef OCC_LANE
        store3(o, acc);
      }
    }
    return true;
  }

  // A texel where the mapping is not smooth (a seam crosses it, or it is close to a pole):
  // every sample mapped exactly. Where the texel's centre differences show no seam they pick
  // the level and sample count as above; across a seam level 0 with the count from the ratio of
  // the texel's solid angle to the source texel's under its centre.
  void exactTexel(int i, int j) {
    const double x = i + 0.5, y = j + 0.5;
    const Vec2d pc = exact(x, y);
    const Vec2d di = exact(x + 0.25, y, pc) - exact(x - 0.25, y, pc);
    const Vec2d dj = exact(x, y + 0.25, pc) - exact(x, y - 0.25, pc);
    const double jump = 0.25 * levels_[0].w;
    float* o = out_ + (std::size_t(j) * w_ + i) * 3;
    int level = 0, k;
    if (std::max({std::abs(di.x), std::abs(di.y), std::abs(dj.x), std::abs(dj.y)}) < jump) {
      // di, dj span half a texel: double them for the texel's footprint.
      const double ry = std::abs(di.y) + std::abs(dj.y);
      level = levelFor(2 * (std::abs(di.x) + std::abs(dj.x)), 2 * ry, pc.y - ry, pc.y + ry);
      const double s = levels_[std::size_t(level)].xScale;
      const double span = 2 * std::max(glm::length(Vec2d(di.x * s, di.y)), glm::length(Vec2d(dj.x * s, dj.y)));
      k = std::clamp(int(std::ceil(span - 1e-3)), 2, kMaxSamplesExact);
    } else {
      const int si = std::clamp(int(pc.x), 0, levels_[0].w - 1), sj = std::clamp(int(pc.y), 0, levels_[0].h - 1);
      const double ratio = std::sqrt(dm_.solidAngle(i, j) / std::max(sm_.solidAngle(si, sj), 1e-30));
      k = std::clamp(int(std::ceil(ratio - 1e-3)), 2, kMaxSamplesExact);
    }
    const SourceLevel& lv = levels_[std::size_t(level)];
    __m128 acc = _mm_setzero_ps();
    for (int b = 0; b < k; ++b)
      for (int a = 0; a < k; ++a) {
        const Vec2d p = exact(i + (a + 0.5) / k, j + (b + 0.5) / k);
        acc = _mm_add_ps(acc, tap(lv, float(p.x * lv.xScale), float(p.y)));
      }
    store3(o, _mm_mul_ps(acc, _mm_set1_ps(1.0f / float(k * k))));
  }

  const SM& sm_;
  const DM& dm_;
  const std::vector<SourceLevel>& levels_;
  float* out_;
  int w_, h_;
  double period_;  // source texels per turn of a wrapping source, else 0
};

// sRGB transfer function, decoded.
float srgbToLinear(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

// Guard texels whose direction is exactly a texel centre of the used part of the same map
// (cylinder and latlong column wrap, latlong's pole crossing for even W) become exact copies of
// that texel, so that the band agrees with the texels it repeats to the last bit.
void copyCoincidentGuardTexels(EnvMap& m) {
  const Layout& l = m.layout;
  if (l.guard() == 0) return;
  const int w = m.width(), h = m.height();
  if (l.kind() == LayoutKind::Cross || l.kind() == LayoutKind::CrossEA) {
    // A cylinder's columns wrap with period W on every row, the redundant rows too (there the
    // direction is owned by the other cylinder, so the test below would not see it).
    const int G = l.guard(), W = w - 2 * G;
    tbb::parallel_for(0, h, [&](int j) {
      for (int g = 0; g < G; ++g) {
        std::memcpy(m.texel(g, j), m.texel(g + W, j), 3 * sizeof(float));
        std::memcpy(m.texel(G + W + g, j), m.texel(G + g, j), 3 * sizeof(float));
      }
    });
  }
  // Only the band around each part (partsOf) can be guard texels: whole rows near a part's top
  // and bottom, the first and last G columns of each part elsewhere.
  const Parts parts = partsOf(l);
  const int G = l.guard();
  tbb::parallel_for(tbb::blocked_range<int>(0, h, 16), [&](const tbb::blocked_range<int>& r) {
    for (int j = r.begin(); j != r.end(); ++j)
      for (int i = 0; i < w; ++i) {
        const int ly = j % parts.ph, lx = i % parts.pw;
        if (ly >= G && ly < parts.ph - G && lx == G) i += parts.pw - 2 * G;  // skip the interior
        if (!l.inGuard(i, j)) continue;
        const Vec2d p = l.toPixel(l.texelDirection(i, j));
        const double cx = std::floor(p.x) + 0.5, cy = std::floor(p.y) + 0.5;
        if (!(std::abs(p.x - cx) < 1e-6 && std::abs(p.y - cy) < 1e-6)) continue;
        const int si = int(cx), sj = int(cy);
        if (si < 0 || sj < 0 || si >= w || sj >= h || l.inGuard(si, sj)) continue;
        std::memcpy(m.texel(i, j), m.texel(si, sj), 3 * sizeof(float));
      }
  });
}

}  // namespace

// ---- Guard bands ------------------------------------------------------------------------------

EnvMap withGuard(const EnvMap& map, int guard) {
  checkImage(map, "withGuard");
  const Layout nl = map.layout.withGuard(guard);
  if (nl == map.layout) return map;
  EnvMap out = allocateEnvMap(nl, Fill::None);  // every texel is written below
  out.meta = map.meta;
  const Parts po = partsOf(map.layout), pn = partsOf(nl);
  const int og = map.layout.guard();
  const std::vector<int> cols = sameTexelIndex(pn.nx, pn.pw, po.pw, guard, og);
  const std::vector<int> rows = sameTexelIndex(pn.ny, pn.ph, po.ph, guard, og);
  const int w = nl.width(), h = nl.height();
  tbb::parallel_for(tbb::blocked_range<int>(0, h, 16), [&](const tbb::blocked_range<int>& r) {
    for (int j = r.begin(); j != r.end(); ++j) {
      for (int i = 0; i < w; ++i) {
        float* o = out.texel(i, j);
        if (rows[j] >= 0 && cols[i] >= 0) {
          std::memcpy(o, map.texel(cols[i], rows[j]), 3 * sizeof(float));
          continue;
        }
        // A texel beyond the old image: the radiance of its direction, which toPixel puts
        // inside the old map's valid region. Where that is a texel centre (latlong's column
        // wrap and, for even W, the pole crossing; cross's column wrap) copy it exactly.
        const Vec2d p = map.layout.toPixel(nl.texelDirection(i, j));
        const double cx = std::floor(p.x) + 0.5, cy = std::floor(p.y) + 0.5;
        if (std::abs(p.x - cx) < 1e-6 && std::abs(p.y - cy) < 1e-6 && p.x >= 0 && p.y >= 0 &&
            p.x < map.width() && p.y < map.height()) {
          std::memcpy(o, map.texel(int(cx), int(cy)), 3 * sizeof(float));
        } else {
          sampleSlow(map, p, o);
        }
      }
    }
  });
  return out;
}

// ---- Conversion -------------------------------------------------------------------------------

double defaultDelta(const EnvMap& src) { return src.layout.delta(); }

EnvMap convert(const EnvMap& src, const Layout& dst, const ProgressFn& progress, ConvertTiming* timing) {
  using Clock = std::chrono::steady_clock;
  auto t = Clock::now();
  auto lap = [&](double ConvertTiming::*field) {
    const auto now = Clock::now();
    if (timing) timing->*field = std::chrono::duration<double>(now - t).count();
    t = now;
  };
  if (timing) *timing = {};
  checkImage(src, "convert");
  if (src.layout.kind() == dst.kind() && src.layout.width() - 2 * src.layout.guard() * partsOf(src.layout).nx ==
                                             dst.width() - 2 * dst.guard() * partsOf(dst).nx &&
      src.layout.height() - 2 * src.layout.guard() * partsOf(src.layout).ny ==
          dst.height() - 2 * dst.guard() * partsOf(dst).ny) {
    // The same texels: only the guard band differs (or nothing), copy instead of resampling.
    EnvMap out = withGuard(src, dst.guard());
    out.layout = dst;
    lap(&ConvertTiming::resample);
    if (progress) progress(1.0);
    return out;
  }
  // Zeroed (from all cores) although the resampler writes every texel: the fresh pages' faults
  // are then timed apart, and a texel of the tiles missed by a bug would be black, not garbage.
  EnvMap out = allocateEnvMap(dst);
  out.meta = src.meta;
  lap(&ConvertTiming::allocate);
  // A latlong source is read in place (its taps wrap); any other needs a guard band of 2 texels
  // beyond every position toPixel returns.
  EnvMap copy;
  const bool latlong = src.layout.kind() == LayoutKind::LatLong;
  if ((latlong && src.layout.guard() != 0) || (!latlong && src.layout.guard() < 2))
    copy = withGuard(src, latlong ? 0 : kRenderGuard);
  const EnvMap& s = copy.rgb.empty() ? src : copy;
  RipLevels rip;
  if (latlong) {
    // The levels borrow the output's separable rows, which the resampler fills last.
    std::pair<int, int> rows{0, 0};
    s.layout.visit([&](const auto& sm) { dst.visit([&](const auto& dm) { rows = separableRows(sm, dm); }); });
    const std::size_t rowFloats = std::size_t(dst.width()) * 3;
    rip = latlongRipLevels(s, out.rgb.data() + std::size_t(rows.first) * rowFloats,
                           std::size_t(rows.second - rows.first) * rowFloats);
  } else {
    SourceLevel lv;
    lv.top = lv.bottom = s.rgb.data();
    lv.w = s.width(), lv.h = lv.cap = s.height();
    lv.stride = std::size_t(lv.w) * 3;
    rip.levels.push_back(lv);
  }
  const std::vector<SourceLevel>& levels = rip.levels;
  lap(&ConvertTiming::prepare);
  ProgressCounter counter(progress, dst.texelCount());
  s.layout.visit([&](const auto& sm) {
    dst.visit([&](const auto& dm) {
      using SM = std::decay_t<decltype(sm)>;
      using DM = std::decay_t<decltype(dm)>;
      Resampler<SM, DM>(sm, dm, levels, out.rgb.data(), dst.width(), dst.height()).run(counter);
    });
  });
  copyCoincidentGuardTexels(out);
  lap(&ConvertTiming::resample);
  counter.finish();
  return out;
}

// ---- Input ------------------------------------------------------------------------------------

EnvMap loadPanoramaOrMap(const std::string& path, const PanoramaOptions& opt, const ProgressFn& progress) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw MapError(path + ": no such file");
  if (fs::is_directory(path, ec)) throw MapError(path + ": is a directory, expected an image");
  if (!std::ifstream(path, std::ios::binary)) throw MapError(path + ": cannot be opened for reading");
  if (fs::file_size(path, ec) == 0) throw MapError(path + ": empty file");
  const bool partial = opt.hfovDeg || opt.vfovDeg;
  if (isOccMapFile(path)) {
    if (partial) throw MapError(path + ": an OCC map covers the whole sphere; --hfov/--vfov apply to panoramas only");
    return readMap(path, opt.maxBytes, progress);
  }

  ImageReader in(path);
  const ImageInfo& spec = in.info();
  const std::int64_t W = spec.width, H = spec.height;
  const int nch = spec.channels;
  if (W <= 0 || H <= 0 || nch <= 0) throw MapError(path + ": zero-size image");
  const std::int64_t bytes = W * H * std::max(nch, 3) * std::int64_t(sizeof(float));
  if (bytes > opt.maxBytes)
    throw MapError(path + ": " + std::to_string(W) + " x " + std::to_string(H) + " image needs " +
                   std::to_string(bytes >> 20) + " MiB, more than the budget of " +
                   std::to_string(opt.maxBytes >> 20) + " MiB");
  // Full panoramas are read straight into the map's image when the file has 3 or more channels
  // (the first three; alpha dropped); greyscale and partial ones go through `pix`.
  const int readCh = std::min(nch, 3);
  if (!partial && W != 2 * H)
    throw MapError(path + ": image is " + std::to_string(W) + " x " + std::to_string(H) +
                   ", not a 2:1 equirectangular panorama (give --hfov/--vfov for a partial one)");
  const bool direct = !partial && readCh == 3;
  EnvMap img;
  std::vector<float> pix;
  try {
    if (direct) {
      img.layout = Layout::fromWidth(LayoutKind::LatLong, int(W), 0);
      resizeZeroed(img.rgb, std::size_t(W * H * 3), Fill::None);  // read_image writes every value
    } else {
      pix.resize(std::size_t(W * H * readCh));
    }
  } catch (const std::bad_alloc&) {
    throw MapError(path + ": out of memory for a " + std::to_string(W) + " x " + std::to_string(H) + " image");
  }
  in.read(readCh, direct ? img.rgb.data() : pix.data(), progress);

  // Integer formats hold sRGB-encoded values unless the file says linear; floats are linear.
  const bool integer = spec.integer;
  const bool linearise = integer && !spec.linear;
  std::vector<float> lut;
  if (linearise && spec.uint8) {
    lut.resize(256);
    for (int k = 0; k < 256; ++k) lut[k] = srgbToLinear(k / 255.0f);
  }
  auto decode = [&](float v) {
    if (!linearise) return v;
    if (!lut.empty()) return lut[std::size_t(std::clamp(std::lround(v * 255.0f), 0L, 255L))];
    return srgbToLinear(v);
  };

  img.meta.source = fs::path(path).filename().string();
  img.meta.pixelType = integer ? PixelType::Half : PixelType::Float;
  auto rgbAt = [&](std::int64_t x, std::int64_t y, float* o) {
    const float* p = pix.data() + (y * W + x) * readCh;
    for (int c = 0; c < 3; ++c) o[c] = decode(p[readCh == 3 ? c : 0]);
  };

  if (!partial) {
    if (direct) {
      if (linearise)
        tbb::parallel_for(std::int64_t(0), H, [&](std::int64_t y) {
          float* row = img.rgb.data() + y * W * 3;
          for (std::int64_t k = 0; k < W * 3; ++k) row[k] = decode(row[k]);
        });
      return img;
    }
    img.layout = Layout::fromWidth(LayoutKind::LatLong, int(W), 0);
    resizeZeroed(img.rgb, std::size_t(W * H * 3), Fill::None);  // every texel written below
    tbb::parallel_for(std::int64_t(0), H, [&](std::int64_t y) {
      for (std::int64_t x = 0; x < W; ++x) rgbAt(x, y, img.rgb.data() + (y * W + x) * 3);
    });
    return img;
  }

  // A partial equirectangular panorama of hfov x vfov, centred on forward: placed into a full
  // latlong map of the same angular resolution (horizontally), the rest black.
  double hfov = opt.hfovDeg.value_or(0), vfov = opt.vfovDeg.value_or(0);
  if (!opt.hfovDeg) hfov = vfov * double(W) / double(H);
  if (!opt.vfovDeg) vfov = hfov * double(H) / double(W);
  if (!(hfov > 0 && hfov <= 360.0)) throw MapError(path + ": horizontal field of view " + fmt(hfov) + " is not in (0, 360] degrees");
  if (!(vfov > 0 && vfov <= 180.0)) throw MapError(path + ": vertical field of view " + fmt(vfov) + " is not in (0, 180] degrees");
  const std::int64_t fullW = std::max<std::int64_t>(2, 2 * std::llround(double(W) * 180.0 / hfov));
  if (fullW * (fullW / 2) * 12 > opt.maxBytes || fullW > 1'000'000)
    throw MapError(path + ": a " + fmt(hfov) + " degree wide image of " + std::to_string(W) +
                   " texels makes a full panorama too large for the memory budget");
  img.layout = Layout::fromWidth(LayoutKind::LatLong, int(fullW), 0);
  resizeZeroed(img.rgb, std::size_t(img.layout.texelCount()) * 3);
  const double hf = degToRad(hfov), vf = degToRad(vfov);
  const int fw = img.layout.width(), fh = img.layout.height();
  tbb::parallel_for(0, fh, [&](int j) {
    for (int i = 0; i < fw; ++i) {
      const Vec2d ll = toLatLong(img.layout.texelDirection(i, j));
      if (std::abs(ll.x) > 0.5 * hf || std::abs(ll.y) > 0.5 * vf) continue;
      // The partial image is equirectangular over [-hf/2, hf/2] x [-vf/2, vf/2].
      const double u = (ll.x / hf + 0.5) * double(W) - 0.5, v = (0.5 - ll.y / vf) * double(H) - 0.5;
      const std::int64_t x0 = std::clamp<std::int64_t>(std::int64_t(std::floor(u)), 0, W - 1);
      const std::int64_t y0 = std::clamp<std::int64_t>(std::int64_t(std::floor(v)), 0, H - 1);
      const std::int64_t x1 = std::min(x0 + 1, W - 1), y1 = std::min(y0 + 1, H - 1);
      const float fx = float(std::clamp(u - double(x0), 0.0, 1.0)), fy = float(std::clamp(v - double(y0), 0.0, 1.0));
      float a[3], b[3], c[3], d[3];
      rgbAt(x0, y0, a);
      rgbAt(x1, y0, b);
      rgbAt(x0, y1, c);
      rgbAt(x1, y1, d);
      float* o = img.texel(i, j);
      for (int k = 0; k < 3; ++k)
        o[k] = (1 - fy) * ((1 - fx) * a[k] + fx * b[k]) + fy * ((1 - fx) * c[k] + fx * d[k]);
    }
  });
  return img;
}

// ---- Policies ---------------------------------------------------------------------------------

TexelCounts countTexels(const EnvMap& map) {
  const std::size_t n = map.rgb.size() / 3;
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, n, 1 << 16), TexelCounts{},
      [&](const tbb::blocked_range<std::size_t>& r, TexelCounts c) {
        for (std::size_t k = r.begin(); k != r.end(); ++k) {
          const float* t = map.rgb.data() + 3 * k;
          bool nan = false, inf = false, neg = false;
          for (int ch = 0; ch < 3; ++ch) {
            nan |= std::isnan(t[ch]);
            inf |= std::isinf(t[ch]);
            neg |= std::isfinite(t[ch]) && t[ch] < 0;
          }
          c.nan += nan;
          c.inf += inf;
          c.negative += neg;
        }
        return c;
      },
      [](TexelCounts a, const TexelCounts& b) {
        a.nan += b.nan;
        a.inf += b.inf;
        a.negative += b.negative;
        return a;
      });
}

TexelCounts sanitizeTexels(EnvMap& map, NegativePolicy negatives) {
  const TexelCounts counts = countTexels(map);
  if (counts.nan == 0 && counts.inf == 0 && (counts.negative == 0 || negatives == NegativePolicy::Keep))
    return counts;
  std::array<float, 3> maxFinite{0, 0, 0};
  for (std::size_t k = 0; k < map.rgb.size(); ++k)
    if (std::isfinite(map.rgb[k])) maxFinite[k % 3] = std::max(maxFinite[k % 3], map.rgb[k]);
  const bool clamp = negatives == NegativePolicy::Clamp;
  for (std::size_t k = 0; k < map.rgb.size(); ++k) {
    float& v = map.rgb[k];
    if (std::isnan(v)) v = 0.0f;
    else if (std::isinf(v)) v = v > 0 ? maxFinite[k % 3] : 0.0f;
    else if (clamp && v < 0) v = 0.0f;
  }
  return counts;
}

PixelTypeChoice chooseMapPixelType(const EnvMap& map) {
  constexpr float kHalfMax = 65504.0f, kHalfMinNormal = 6.103515625e-05f;
  struct Acc {
    float maxAbs = 0;
    std::int64_t nonzero = 0, tiny = 0;
  };
  const Acc a = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, map.rgb.size(), 1 << 16), Acc{},
      [&](const tbb::blocked_range<std::size_t>& r, Acc acc) {
        for (std::size_t k = r.begin(); k != r.end(); ++k) {
          const float v = std::abs(map.rgb[k]);
          if (!std::isfinite(v) || v == 0.0f) continue;
          acc.maxAbs = std::max(acc.maxAbs, v);
          ++acc.nonzero;
          acc.tiny += v < kHalfMinNormal;
        }
        return acc;
      },
      [](Acc x, const Acc& y) {
        x.maxAbs = std::max(x.maxAbs, y.maxAbs);
        x.nonzero += y.nonzero;
        x.tiny += y.tiny;
        return x;
      });
  if (a.maxAbs > kHalfMax)
    return {PixelType::Float, "float: the brightest value, " + fmt(a.maxAbs) + ", exceeds half's largest 65504"};
  const double tinyFraction = a.nonzero ? double(a.tiny) / double(a.nonzero) : 0.0;
  if (tinyFraction > 0.001)
    return {PixelType::Float, "float: " + fmt(100.0 * tinyFraction) +
                                  " % of the values are below half's smallest normal 6.1e-05, where half loses precision"};
  return {PixelType::Half, "half: every value fits half's range (brightest " + fmt(a.maxAbs) +
                               " <= 65504) and precision"};
}

// ---- Statistics -------------------------------------------------------------------------------

MapStats mapStats(const EnvMap& map) {
  checkImage(map, "mapStats");
  struct Acc {
    std::int64_t used = 0;
    double omega = 0, lumSum = 0;
    double rgbSum[3] = {0, 0, 0};
    double minL = std::numeric_limits<double>::infinity(), maxL = -std::numeric_limits<double>::infinity();
  };
  const Layout& l = map.layout;
  const int w = map.width();
  const Acc a = tbb::parallel_reduce(
      tbb::blocked_range<int>(0, map.height(), 8), Acc{},
      [&](const tbb::blocked_range<int>& r, Acc acc) {
        for (int j = r.begin(); j != r.end(); ++j)
          for (int i = 0; i < w; ++i) {
            if (!l.used(i, j)) continue;
            ++acc.used;
            const float* t = map.texel(i, j);
            if (!(std::isfinite(t[0]) && std::isfinite(t[1]) && std::isfinite(t[2]))) continue;
            const double om = l.solidAngleExact(i, j).value_or(l.solidAngle(i, j));
            const double lum = luminance(t[0], t[1], t[2]);
            acc.omega += om;
            acc.lumSum += om * lum;
            for (int c = 0; c < 3; ++c) acc.rgbSum[c] += om * t[c];
            acc.minL = std::min(acc.minL, lum);
            acc.maxL = std::max(acc.maxL, lum);
          }
        return acc;
      },
      [](Acc x, const Acc& y) {
        x.used += y.used;
        x.omega += y.omega;
        x.lumSum += y.lumSum;
        for (int c = 0; c < 3; ++c) x.rgbSum[c] += y.rgbSum[c];
        x.minL = std::min(x.minL, y.minL);
        x.maxL = std::max(x.maxL, y.maxL);
        return x;
      });
  MapStats s;
  s.texels = l.texelCount();
  s.usedTexels = a.used;
  s.usedFraction = s.texels ? double(a.used) / double(s.texels) : 0.0;
  s.solidAngle = a.omega;
  if (a.omega > 0) {
    s.meanLuminance = a.lumSum / a.omega;
    s.meanRgb = Vec3d(a.rgbSum[0], a.rgbSum[1], a.rgbSum[2]) / a.omega;
    s.minLuminance = a.minL;
    s.maxLuminance = a.maxL;
  }
  s.counts = countTexels(map);
  return s;
}

}  // namespace occ
