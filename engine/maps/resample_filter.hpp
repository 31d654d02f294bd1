// The 1-D side of the resampler (engine/maps/resample.cpp): how many samples a texel takes, and
// the separable filter of the rows whose mapping from the source is a product of two 1-D ones.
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
