// The 1-D side of the resampler (engine/maps/resample.cpp): how many samples a texel takes, and
// the separable filter of the rows whose mapping from the source is a product of two 1-D ones,
// and the interpolated mapping over a tile (Patch).
// Internal to the maps module.
#pragma once

#include "engine/geometry/layout.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <type_traits>
#include <utility>
#include <vector>

namespace occ::detail {

constexpr int kMaxSamples = 16;  // per axis and texel, where the source is much finer

// p moved by whole periods to within half a period of ref (no change without a period).
inline double unwrapNear(double p, double ref, double period) {
  return period > 0 ? p + period * std::round((ref - p) / period) : p;
}

inline int samplesFor(double sourceTexels) {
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

// The samples along one axis of a texel whose footprint spans `extent` source texels: k of them
// at the centres of k equal parts of a box of Tap::boxWidth(extent) source texels around the
// texel's centre (the whole footprint for the box filter, bit for bit its positions before the
// box could shrink).
struct Box {
  int k = 2;
  double scale = 1.0;  // the box's width over the footprint's
  template <class Tap>
  static Box of(double extent, int maxK = kMaxSamples) {
    if constexpr (!Tap::kShrinkBox) {
      return {std::clamp(int(std::ceil(extent - 1e-3)), 2, maxK), 1.0};
    } else {
      const double w = Tap::boxWidth(extent);
      return {std::clamp(int(std::ceil(w - 1e-3)), 1, maxK), extent > 0 ? w / extent : 0.0};
    }
  }
  // Sample a of texel i of n (a position in [0, 1) over the n texels), and of texel i itself.
  template <class Tap>
  double at(int i, int a, int n) const {
    if constexpr (!Tap::kShrinkBox) return (i * k + a + 0.5) / (k * n);
    return (i + 0.5 + scale * ((a + 0.5) / k - 0.5)) / n;
  }
  template <class Tap>
  double at(int i, int a) const {
    if constexpr (!Tap::kShrinkBox) return i + (a + 0.5) / k;
    return i + 0.5 + scale * ((a + 0.5) / k - 0.5);
  }
};

// The mapping over a tile, u, v in [0, 1]: bilinear in its corners, or biquadratic in a
// 3 x 3 grid of nodes (u at 0, um, 1; v at 0, vm, 1), the corners and the points the tile test
// maps anyway. Along u at a given v it is a polynomial a + b u + c u^2 (bilinear: c = 0).
struct Patch {
  Vec2d node[3][3];  // [u][v]; a bilinear patch uses the corners [0|2][0|2]
  double um = 0.5, vm = 0.5;
  bool quadratic = false;

  void row(double v, Vec2d& a, Vec2d& b, Vec2d& c) const {
    if (!quadratic) {
      const Vec2d q0 = node[0][0] + (node[0][2] - node[0][0]) * v,
                  q2 = node[2][0] + (node[2][2] - node[2][0]) * v;
      a = q0, b = q2 - q0, c = Vec2d(0.0);
      return;
    }
    // Lagrange over the v nodes, then the u polynomial's coefficients from its three values.
    const double l0 = (v - vm) * (v - 1) / vm, l1 = v * (v - 1) / (vm * (vm - 1)),
                 l2 = v * (v - vm) / (1 - vm);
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
  // The box its samples over [0, 1]^2 lie in: a bilinear patch's within its corners' bounding
  // box, a biquadratic one's within a texel of its nodes' (the tile test has checked it against
  // the exact mapping); m, the margin, also covers the float rounding of positions.
  struct SampleBox {
    double x0, x1, y0, y1, m;
  };
  SampleBox sampleBox() const {
    SampleBox r{node[0][0].x, node[0][0].x, node[0][0].y, node[0][0].y, quadratic ? 1.0 : 0.01};
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        if (!quadratic && (a == 1 || b == 1)) continue;
        const Vec2d& p = node[a][b];
        r.x0 = std::min(r.x0, p.x), r.x1 = std::max(r.x1, p.x), r.y0 = std::min(r.y0, p.y),
        r.y1 = std::max(r.y1, p.y);
      }
    return r;
  }
  Patch onLevel(double xScale) const {  // the mapping is linear in x: move it onto a level
    Patch p = *this;
    for (auto& col : p.node)
      for (Vec2d& n : col) n.x *= xScale;
    return p;
  }
};

inline Patch bilinearPatch(const Vec2d& p00, const Vec2d& p10, const Vec2d& p01, const Vec2d& p11) {
  Patch p;
  p.node[0][0] = p00, p.node[2][0] = p10, p.node[0][2] = p01, p.node[2][2] = p11;
  return p;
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

}  // namespace occ::detail
