// The resampler between layouts (convert.hpp: convert, defaultDelta): every destination texel
// integrates the source over its footprint, with the mapping interpolated over tiles where it is
// smooth and applied as two 1-D filters where it is separable.
#include "engine/maps/convert.hpp"
#include "engine/maps/convert_detail.hpp"
#include "engine/maps/resample_filter.hpp"
#include "engine/maps/resample_source.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace occ {

namespace {

using detail::bilinearPatch;
using detail::BilinearTap;
using detail::blendRows;
using detail::blendWithBox;
using detail::Box;
using detail::Filter1D;
using detail::filter1D;
using detail::kMaxSamples;
using detail::load3;
using detail::madd;
using detail::Patch;
using detail::ProgressCounter;
using detail::ResamplePaths;
using detail::samplesFor;
using detail::separableRows;
using detail::SourceLevel;
using detail::store3;
using detail::tap;
using detail::unwrapNear;

constexpr int kTile = 16;            // texels a side of the tiles the exact mapping is checked on
constexpr double kTolerance = 0.02;  // source texels: largest error of the interpolated mapping
constexpr int kMaxSamplesExact = 8;

// Resamples with the source mapping SM and the destination mapping DM known at compile time (the
// hot loop has no virtual call and no branch on the layouts).
//
// Each destination texel averages a ki x kj grid of bilinear source taps spread over its
// footprint, with samples at most one source texel apart (and at least 2 x 2): a box filter over
// the footprint of the bilinearly reconstructed source, which is antialiased and keeps the
// solid-angle-weighted mean (the partition of unity of the bilinear weights). The sharp filter
// (Tap::kShrinkBox, CatmullRomTap) averages clamped cubic taps over a shrunk box instead, blended
// with that box filter's texel where the taps' range is large (sharpTexel).
//
// Each filter has one definition, the general path (a tap per sample, which wraps and clamps:
// Tap::at, sharpTexel), and fast paths for common tiles with the same texels: bilinear's
// interpolatedInside and separable (to float rounding of the positions), catmull-rom's
// sharpInside (bit for bit; ResamplePaths lets tests compare them).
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
template <class SM, class DM, class Tap>
class Resampler {
 public:
  Resampler(const SM& sm, const DM& dm, const std::vector<SourceLevel>& levels, int dstW, int dstH,
            Tap tap, const Mat3d& rotation, ResamplePaths paths)
      : tap_(tap),
        sm_(sm),
        dm_(dm),
        levels_(levels),
        w_(dstW),
        h_(dstH),
        period_(levels.front().wrap ? double(levels.front().w) : 0.0),
        rotation_(rotation),
        rotated_(rotation != Mat3d(1.0)),
        paths_(paths) {}

  // The rows whose mapping is separable (none without the fast paths, none from a rotated
  // source).
  std::pair<int, int> separableBlock() const {
    if constexpr (!Tap::kFastPaths) return {0, 0};
    if (rotated_ || paths_ == ResamplePaths::General) return {0, 0};
    return separableRows(sm_, dm_);
  }

  // Rows [y0, y1) of the destination into out (row y0 first, the whole width): bit for bit the
  // rows of a run over the whole image, whatever the window, since each tile is split and
  // filled by its own mapping alone and a window only skips the texels outside it. The
  // separable rows last: convert may have lent them to the source's levels.
  void run(int y0, int y1, float* out, ProgressCounter& progress) {
    out_ = out, wy0_ = y0, wy1_ = y1;
    const auto [s0, s1] = separableBlock();
    tiles(0, s0, progress);
    tiles(s1, h_, progress);
    if (s1 > s0) separable(s0, s1, progress);
  }

 private:
  // Texel (i, j) of the output window.
  float* at(int i, int j) const { return out_ + (std::size_t(j - wy0_) * w_ + i) * 3; }

  // The tiles of rows [r0, r1) that reach the window.
  void tiles(int r0, int r1, ProgressCounter& progress) {
    const int first = std::max(0, (wy0_ - r0) / kTile);
    const int tilesY = std::min((r1 - r0 + kTile - 1) / kTile, (wy1_ - r0 + kTile - 1) / kTile);
    if (tilesY <= first) return;
    tbb::parallel_for(
        tbb::blocked_range<int>(first, tilesY, 1), [&](const tbb::blocked_range<int>& r) {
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
            progress.add(std::int64_t(std::min(j0 + nj, wy1_) - std::max(j0, wy0_)) * w_);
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
    const int lo = std::max(r0, wy0_) - r0, hi = std::min(r1, wy1_) - r0;
    if (hi <= lo) return;
    if (!fx_) {  // once for every window
      const double yRef = 0.5 * (r0 + r1), xRef = 0.5 * w_;
      fx_ = filter1D(
          w_, period_, [&](double x) { return exact(x, yRef).x; }, -2.0 * s.w, 3.0 * s.w);
      fy_ = filter1D(
          r1 - r0, 0.0, [&](double y) { return exact(xRef, r0 + y).y; }, -2.0, s.h + 2.0);
    }
    const Filter1D &fx = *fx_, &fy = *fy_;
    // A blended row holds the source's columns plus, to its right, the first maxN again (so that
    // a texel's taps need no wrap) and one float of padding for the 4-float loads.
    const std::size_t rowFloats = std::size_t(s.w + fx.maxN) * 3 + 1;
    tbb::parallel_for(tbb::blocked_range<int>(lo, hi, 8), [&](const tbb::blocked_range<int>& r) {
      std::vector<float> blend(rowFloats, 0.0f);
      for (int jj = r.begin(); jj != r.end(); ++jj) {
        blendRows(s, fy, jj, blend.data());
        std::memcpy(blend.data() + std::size_t(s.w) * 3, blend.data(),
                    std::size_t(fx.maxN) * 3 * sizeof(float));
        float* o = at(0, r0 + jj);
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

  // The identity rotation leaves every direction as it is, to the last bit (1 x + 0 y + 0 z).
  Vec2d exact(double x, double y) const { return sm_.toPixel(rotation_ * dm_.direction(x, y)); }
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
    const double r0 = std::min({p00.y, p10.y, p01.y, p11.y}),
                 r1 = std::max({p00.y, p10.y, p01.y, p11.y});
    return levelFor(xExt, yExt, r0, r1);
  }

  // Whether the interpolated position b is within kTolerance texels of the exact a, in texels of
  // the level sampled (whose columns are 1 / xScale level-0 columns wide): near latlong's poles
  // x curves fast, but only errors in the texels actually read matter.
  static bool close(const Vec2d& a, const Vec2d& b, double xScale) {
    return std::abs(a.x - b.x) * xScale <= kTolerance && std::abs(a.y - b.y) <= kTolerance;
  }

  // The tile [i0, i0 + ni) x [j0, j0 + nj) with the mapping at its corners.
  void tile(int i0, int j0, int ni, int nj, Vec2d p00, Vec2d p10, Vec2d p01, Vec2d p11) {
    if (j0 >= wy1_ || j0 + nj <= wy0_) return;  // none of its texels in the window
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
    while (l + 1 < int(levels_.size()) &&
           xExtent * levels_[std::size_t(l) + 1].xScale >= floorExtent &&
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
    const double eu = std::max(glm::length(B), glm::length(B + D)) / ni;
    const double ev = std::max(glm::length(C), glm::length(C + D)) / nj;
    const Box bu = Box::of<Tap>(eu), bv = Box::of<Tap>(ev);
    const int ki = bu.k, kj = bv.k;
    const bool fast = paths_ != ResamplePaths::General, fastOnly = paths_ == ResamplePaths::Fast;
    if constexpr (Tap::kFastPaths)
      if (fast && ki == 2 && kj == 2 && interpolatedInside(lv, i0, j0, ni, nj, p)) return true;
    if constexpr (Tap::kShrinkBox) {
      const Box fu = Box::of<BilinearTap>(eu), fv = Box::of<BilinearTap>(ev);
      if (fast && sharpInside(lv, i0, j0, ni, nj, p, bu, bv, fu, fv)) return true;
      if (fastOnly) return true;
      for (int j = std::max(j0, wy0_); j < std::min(j0 + nj, wy1_); ++j) {
        float* o = at(i0, j);
        for (int i = 0; i < ni; ++i, o += 3)
          store3(o, sharpTexel(lv, bu, bv, fu, fv, i, j - j0, ni, nj,
                               [&](double u, double v) { return p.at(u, v); }));
      }
    } else {
      if (p.quadratic || fastOnly) return fastOnly;
      // Elsewhere (a border, latlong's seam or a pole within reach, or more samples a texel): a
      // tap per sample, which wraps and clamps.
      const float norm = 1.0f / float(ki * kj);
      for (int j = std::max(j0, wy0_); j < std::min(j0 + nj, wy1_); ++j) {
        float* o = at(i0, j);
        for (int i = 0; i < ni; ++i, o += 3) {
          __m128 acc = _mm_setzero_ps();
          for (int b = 0; b < kj; ++b) {
            Vec2d base, slope, curve;
            p.row(bv.at<Tap>(j - j0, b, nj), base, slope, curve);
            for (int a = 0; a < ki; ++a) {
              const Vec2d q = base + slope * bu.at<Tap>(i, a, ni);
              acc = _mm_add_ps(acc, tap_.at(lv, float(q.x), float(q.y)));
            }
          }
          store3(o, _mm_mul_ps(acc, _mm_set1_ps(norm)));
        }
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
    const auto [x0, x1, y0, y1, m] = pa.sampleBox();
    // Tap cells [floor(c - 0.5), +1]; the 4-float load of a cell's right texel reads one float
    // of the texel after it, so x stays 2 texels from the right border.
    if (!(x0 >= 0.5 + m && x1 < lv.w - 2.5 - m && y0 >= 0.5 + m && y1 < lv.h - 1.5 - m))
      return false;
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
    for (int j = std::max(j0, wy0_); j < std::min(j0 + nj, wy1_); ++j) {
      float* o = at(i0, j);
      // The two sample rows of this texel row: lanes 0, 1 the upper, 2, 3 the lower.
      Vec2d a0, b0, c0, a1, b1, c1;
      pa.row((j - j0 + 0.25) / nj, a0, b0, c0);
      pa.row((j - j0 + 0.75) / nj, a1, b1, c1);
      a0 += shift, a1 += shift;
      auto lanes = [](double p, double q) {
        return _mm_setr_ps(float(p), float(p), float(q), float(q));
      };
      const __m128 baseX = lanes(a0.x, a1.x), baseY = lanes(a0.y, a1.y);
      const __m128 slopeX = lanes(b0.x, b1.x), slopeY = lanes(b0.y, b1.y);
      const __m128 curvX = lanes(c0.x, c1.x), curvY = lanes(c0.y, c1.y);
      for (int i = 0; i < ni; ++i, o += 3) {
        const __m128 u = _mm_mul_ps(_mm_add_ps(_mm_set1_ps(float(i)), da), _mm_set1_ps(du));
        const __m128 x = _mm_add_ps(baseX, _mm_mul_ps(_mm_add_ps(slopeX, _mm_mul_ps(curvX, u)), u));
        const __m128 y = _mm_add_ps(baseY, _mm_mul_ps(_mm_add_ps(slopeY, _mm_mul_ps(curvY, u)), u));
        // Non-negative: truncation is the floor.
        const __m128 fxi = _mm_cvtepi32_ps(_mm_cvttps_epi32(x)),
                     fyi = _mm_cvtepi32_ps(_mm_cvttps_epi32(y));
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
#define OCC_LANE(k)                                                                          \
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

  // A texel of the sharp filters (Tap::kShrinkBox): the mean of the sharp taps over the shrunk
  // box (su x sv), where they are all sharp (alpha 1, per channel: Tap::at lowers alpha where
  // the taps' range is large); elsewhere blended by alpha with the box filter's texel over the
  // whole footprint (fu x fv bilinear taps), which keeps a sun's energy. pos(u, v): the level
  // pixel coordinates at (u, v), texel i of ni (j of nj) spanning [i, i + 1) / ni. This is the
  // filter's definition; sharpInside computes the same values faster where it can.
  template <class Pos>
  __m128 sharpTexel(const SourceLevel& lv, const Box& su, const Box& sv, const Box& fu,
                    const Box& fv, int i, int j, int ni, int nj, const Pos& pos) const {
    __m128 acc = _mm_setzero_ps(), alpha = _mm_set1_ps(1.0f);
    for (int b = 0; b < sv.k; ++b) {
      const double v = sv.at<Tap>(j, b, nj);
      for (int a = 0; a < su.k; ++a) {
        const Vec2d q = pos(su.at<Tap>(i, a, ni), v);
        acc = _mm_add_ps(acc, tap_.at(lv, float(q.x), float(q.y), alpha));
      }
    }
    return blendWithBox(lv, acc, alpha, su.k * sv.k, fu, fv, i, j, ni, nj, pos);
  }

  // sharpTexel over a tile whose every cubic tap lies inside the rows and columns the level
  // stores (one check of the patch's sample box instead of each tap's), with the same values
  // to the last bit: positions in double as Patch::at computes them (its row once per sample
  // row, not per sample), then as in CatmullRomTap::at, with the cells' fractions and weights
  // four taps at a time in SSE lanes (the same float operations) and the 16 texels of a tap
  // read at offsets from the box's first row. Returns false (nothing written) otherwise.
  bool sharpInside(const SourceLevel& lv, int i0, int j0, int ni, int nj, const Patch& pa,
                   const Box& su, const Box& sv, const Box& fu, const Box& fv) const {
    const auto [x0, x1, y0, y1, m] = pa.sampleBox();
    // Cells [floor(c - 0.5) - 1, +2], as CatmullRomTap::at's test for its 4-float loads.
    if (!(x0 >= 1.5 + m && x1 < lv.w - 2.5 - m && y0 >= 1.5 + m && y1 < lv.h - 1.5 - m))
      return false;
    const int r0 = int(y0 - 0.5 - m) - 1, r1 = int(y1 - 0.5 + m) + 2;
    if (!lv.holdsRows(r0, r1)) return false;
    const float* base = lv.row(r0);  // rows r0 .. r1 follow each other (one cap, or all)
    const std::ptrdiff_t stride = std::ptrdiff_t(lv.stride);
    const int taps = su.k * sv.k;                // a texel's
    std::array<double, kTile * kMaxSamples> us;  // u of sample a of texel i: [i * su.k + a]
    for (int i = 0; i < ni; ++i)
      for (int a = 0; a < su.k; ++a) us[std::size_t(i * su.k + a)] = su.at<Tap>(i, a, ni);
    // The taps of `group` texels at a time (at least one: kBatch >= kMaxSamples^2 taps).
    const int group = std::max(1, Tap::kBatch / taps);
    alignas(16) float px[Tap::kBatch], py[Tap::kBatch];
    for (int j = std::max(j0, wy0_); j < std::min(j0 + nj, wy1_); ++j) {
      std::array<Vec2d, kMaxSamples> ra, rb, rc;  // Patch::row of each sample row
      for (int b = 0; b < sv.k; ++b)
        pa.row(sv.at<Tap>(j - j0, b, nj), ra[std::size_t(b)], rb[std::size_t(b)],
               rc[std::size_t(b)]);
      __m128 acc[kTile], alpha[kTile];
      for (int g0 = 0; g0 < ni; g0 += group) {
        const int g1 = std::min(ni, g0 + group), count = (g1 - g0) * taps;
        // Positions: sample (a, b) of each texel, b-major as in sharpTexel.
        int t = 0;
        for (int i = g0; i < g1; ++i)
          for (int b = 0; b < sv.k; ++b)
            for (int a = 0; a < su.k; ++a, ++t) {
              const double u = us[std::size_t(i * su.k + a)];
              const Vec2d q =
                  ra[std::size_t(b)] + (rb[std::size_t(b)] + rc[std::size_t(b)] * u) * u;
              px[t] = float(q.x), py[t] = float(q.y);
            }
        for (; t % 4 != 0; ++t) px[t] = px[0], py[t] = py[0];
        tap_.sumInside(base, stride, r0, px, py, count, taps, acc + g0, alpha + g0);
      }
      float* o = at(i0, j);
      for (int i = 0; i < ni; ++i, o += 3)
        store3(o, blendWithBox(lv, acc[i], alpha[i], taps, fu, fv, i, j - j0, ni, nj,
                               [&](double u, double v) { return pa.at(u, v); }));
    }
    return true;
  }

  // A texel where the mapping is not smooth (a seam crosses it, or it is close to a pole):
  // every sample mapped exactly. Where the texel's centre differences show no seam they pick
  // the level and sample count as above; across a seam level 0 with the count from the ratio of
  // the texel's solid angle to the source texel's under its centre.
  void exactTexel(int i, int j) {
    if (paths_ == ResamplePaths::Fast) return;
    const double x = i + 0.5, y = j + 0.5;
    const Vec2d pc = exact(x, y);
    const Vec2d di = exact(x + 0.25, y, pc) - exact(x - 0.25, y, pc);
    const Vec2d dj = exact(x, y + 0.25, pc) - exact(x, y - 0.25, pc);
    const double jump = 0.25 * levels_[0].w;
    float* o = at(i, j);
    int level = 0;
    double extent;
    if (std::max({std::abs(di.x), std::abs(di.y), std::abs(dj.x), std::abs(dj.y)}) < jump) {
      // di, dj span half a texel: double them for the texel's footprint.
      const double ry = std::abs(di.y) + std::abs(dj.y);
      level = levelFor(2 * (std::abs(di.x) + std::abs(dj.x)), 2 * ry, pc.y - ry, pc.y + ry);
      const double s = levels_[std::size_t(level)].xScale;
      const double span =
          2 * std::max(glm::length(Vec2d(di.x * s, di.y)), glm::length(Vec2d(dj.x * s, dj.y)));
      extent = span;
    } else {
      const int si = std::clamp(int(pc.x), 0, levels_[0].w - 1),
                sj = std::clamp(int(pc.y), 0, levels_[0].h - 1);
      const double ratio =
          std::sqrt(dm_.solidAngle(i, j) / std::max(sm_.solidAngle(si, sj), 1e-30));
      extent = ratio;
    }
    const Box box = Box::of<Tap>(extent, kMaxSamplesExact);
    const SourceLevel& lv = levels_[std::size_t(level)];
    if constexpr (Tap::kShrinkBox) {
      const Box full = Box::of<BilinearTap>(extent, kMaxSamplesExact);
      store3(o, sharpTexel(lv, box, box, full, full, i, j, 1, 1, [&](double u, double v) {
               const Vec2d q = exact(u, v);
               return Vec2d(q.x * lv.xScale, q.y);
             }));
    } else {
      const int k = box.k;
      __m128 acc = _mm_setzero_ps();
      for (int b = 0; b < k; ++b)
        for (int a = 0; a < k; ++a) {
          const Vec2d p = exact(box.at<Tap>(i, a), box.at<Tap>(j, b));
          acc = _mm_add_ps(acc, tap_.at(lv, float(p.x * lv.xScale), float(p.y)));
        }
      store3(o, _mm_mul_ps(acc, _mm_set1_ps(1.0f / float(k * k))));
    }
  }

  const Tap tap_;
  const SM& sm_;
  const DM& dm_;
  const std::vector<SourceLevel>& levels_;
  int w_, h_;
  double period_;   // source texels per turn of a wrapping source, else 0
  Mat3d rotation_;  // the result's direction -> the source's (convert's sourceRotation)
  bool rotated_;
  ResamplePaths paths_;
  float* out_ = nullptr;  // the window's rows [wy0_, wy1_)
  int wy0_ = 0, wy1_ = 0;
  std::optional<Filter1D> fx_, fy_;  // the separable block's, once made
};

}  // namespace

double defaultDelta(const EnvMap& src) {
  return src.layout.delta() / std::sqrt(2.0);
}

std::optional<ResampleFilter> parseResampleFilter(const std::string& name) {
  for (const ResampleFilter f : kAllResampleFilters)
    if (name == resampleFilterName(f)) return f;
  return std::nullopt;
}

const char* resampleFilterName(ResampleFilter f) {
  switch (f) {
    case ResampleFilter::Box:
      return "box";
    case ResampleFilter::CatmullRom:
      return "catmull-rom";
  }
  return "?";
}

namespace detail {

namespace {

template <class SM, class DM, class Tap>
class RowResamplerOf final : public RowResampler {
 public:
  RowResamplerOf(const SM& sm, const DM& dm, const std::vector<SourceLevel>& levels, int w, int h,
                 Tap tap, const Mat3d& rotation, ResamplePaths paths)
      : r_(sm, dm, levels, w, h, tap, rotation, paths) {}
  std::pair<int, int> separableBlock() const override { return r_.separableBlock(); }
  void fill(int y0, int y1, float* out, ProgressCounter& progress) override {
    r_.run(y0, y1, out, progress);
  }

 private:
  Resampler<SM, DM, Tap> r_;
};

}  // namespace

std::unique_ptr<RowResampler> makeRowResampler(const Layout& src, const Layout& dst,
                                               const std::vector<SourceLevel>& levels,
                                               ResampleFilter filter, float mean,
                                               const Mat3d& rotation, ResamplePaths paths) {
  return src.visit([&](const auto& sm) {
    return dst.visit([&](const auto& dm) -> std::unique_ptr<RowResampler> {
      using SM = std::decay_t<decltype(sm)>;
      using DM = std::decay_t<decltype(dm)>;
      auto make = [&](auto tap) -> std::unique_ptr<RowResampler> {
        return std::make_unique<RowResamplerOf<SM, DM, decltype(tap)>>(
            sm, dm, levels, dst.width(), dst.height(), tap, rotation, paths);
      };
      if (filter == ResampleFilter::CatmullRom) return make(CatmullRomTap{mean});
      return make(BilinearTap{});
    });
  });
}

}  // namespace detail

}  // namespace occ
