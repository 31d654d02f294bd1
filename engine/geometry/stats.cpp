#include "engine/geometry/stats.hpp"

#include <cmath>
#include <limits>

namespace occ {

namespace {
struct Accumulator {
  std::int64_t n = 0;
  double sum = 0, sumSq = 0;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  void add(double w) {
    ++n;
    sum += w;
    sumSq += w * w;
    lo = std::min(lo, w);
    hi = std::max(hi, w);
  }
  SolidAngleStats finish(std::string map, std::int64_t texels) const {
    SolidAngleStats s;
    s.map = std::move(map);
    s.samples = n;
    s.total = sum;
    s.min = n ? lo : 0;
    s.max = n ? hi : 0;
    s.avg = n ? sum / n : 0;
    s.dev = n ? std::sqrt(std::max(0.0, sumSq / n - s.avg * s.avg)) : 0;
    s.covered = 100.0 * sum / kFourPi;
    s.texels = texels;
    s.usedFraction = texels ? double(n) / texels : 0;
    return s;
  }
};
}  // namespace

SolidAngleStats solidAngleStats(const Layout& layout, bool exact) {
  Accumulator acc;
  for (int j = 0; j < layout.height(); ++j)
    for (int i = 0; i < layout.width(); ++i) {
      if (!layout.used(i, j)) continue;
      double w = layout.solidAngle(i, j);
      if (exact)
        if (auto e = layout.solidAngleExact(i, j)) w = *e;
      acc.add(w);
    }
  return acc.finish(std::string(layout.name()), layout.texelCount());
}

SolidAngleStats cylinder90Stats(double delta) {
  const Layout xz = Layout::fromDelta(LayoutKind::Cross, delta, 0);
  const int W = xz.width(), H = xz.height() / 2;
  Accumulator acc;
  for (int j = 0; j < H; ++j)
    for (int i = 0; i < W; ++i) acc.add(xz.solidAngle(i, j));
  return acc.finish("cylinder90", std::int64_t(W) * H);
}

std::vector<SolidAngleStats> table1(double delta) {
  std::vector<SolidAngleStats> rows;
  rows.push_back(solidAngleStats(Layout::fromDelta(LayoutKind::Cube, delta)));
  rows.push_back(cylinder90Stats(delta));
  for (LayoutKind k : {LayoutKind::LatLong, LayoutKind::Cross, LayoutKind::Octahedral,
                       LayoutKind::Clover, LayoutKind::CrossEA})
    rows.push_back(solidAngleStats(Layout::fromDelta(k, delta)));
  return rows;
}

std::vector<float> solidAngleImage(const Layout& layout) {
  std::vector<float> img(std::size_t(layout.texelCount()), std::numeric_limits<float>::quiet_NaN());
  for (int j = 0; j < layout.height(); ++j)
    for (int i = 0; i < layout.width(); ++i)
      if (layout.used(i, j)) img[std::size_t(j) * layout.width() + i] = float(layout.solidAngle(i, j));
  return img;
}

}  // namespace occ
