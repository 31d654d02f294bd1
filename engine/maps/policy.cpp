// The texel policies (convert.hpp): NaN/Inf/negative counts and their documented replacement, and
// the half/float choice of a map file.
#include "engine/maps/convert.hpp"

#include "engine/diag/format.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace occ {

namespace {

std::string fmt(double v) {
  return formatNumber(v, 4);
}

}  // namespace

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
  if (counts.nan == 0 && counts.inf == 0 &&
      (counts.negative == 0 || negatives == NegativePolicy::Keep))
    return counts;
  std::array<float, 3> maxFinite{0, 0, 0};
  for (std::size_t k = 0; k < map.rgb.size(); ++k)
    if (std::isfinite(map.rgb[k])) maxFinite[k % 3] = std::max(maxFinite[k % 3], map.rgb[k]);
  const bool clamp = negatives == NegativePolicy::Clamp;
  for (std::size_t k = 0; k < map.rgb.size(); ++k) {
    float& v = map.rgb[k];
    if (std::isnan(v))
      v = 0.0f;
    else if (std::isinf(v))
      v = v > 0 ? maxFinite[k % 3] : 0.0f;
    else if (clamp && v < 0)
      v = 0.0f;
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
    return {PixelType::Float,
            "float: the brightest value, " + fmt(a.maxAbs) + ", exceeds half's largest 65504"};
  const double tinyFraction = a.nonzero ? double(a.tiny) / double(a.nonzero) : 0.0;
  if (tinyFraction > 0.001)
    return {PixelType::Float, "float: " + fmt(100.0 * tinyFraction) +
                                  " % of the values are below half's smallest normal 6.1e-05, "
                                  "where half loses precision"};
  return {PixelType::Half, "half: every value fits half's range (brightest " + fmt(a.maxAbs) +
                               " <= 65504) and precision"};
}

}  // namespace occ
