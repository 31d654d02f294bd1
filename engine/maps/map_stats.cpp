// The statistics `occ info` prints (convert.hpp: mapStats).
#include "engine/maps/convert.hpp"
#include "engine/maps/convert_detail.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace occ {

MapStats mapStats(const EnvMap& map) {
  detail::checkImage(map, "mapStats");
  struct Acc {
    std::int64_t used = 0;
    double omega = 0, lumSum = 0;
    double rgbSum[3] = {0, 0, 0};
    double minL = std::numeric_limits<double>::infinity(),
           maxL = -std::numeric_limits<double>::infinity();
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
