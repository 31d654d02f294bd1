// Guard bands (convert.hpp: withGuard): the parts of a packed image, the texels a new guard band
// copies exactly, and the ones it fills from their direction.
#include "engine/maps/convert.hpp"
#include "engine/maps/convert_detail.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace occ {

namespace detail {

void checkImage(const EnvMap& m, const char* what) {
  if (m.width() <= 0 || m.height() <= 0 || m.rgb.size() != std::size_t(m.layout.texelCount()) * 3)
    throw std::invalid_argument(std::string(what) + ": map image does not match its layout");
}

Parts partsOf(const Layout& l) {
  Parts p;
  switch (l.kind()) {
    case LayoutKind::Cross:
    case LayoutKind::CrossEA:
      p.ny = 2;
      break;
    case LayoutKind::Clover:
    case LayoutKind::Octahedral:
      p.nx = 2;
      break;
    case LayoutKind::Cube:
      p.nx = 6;
      break;
    case LayoutKind::LatLong:
      break;
  }
  p.pw = l.width() / p.nx;
  p.ph = l.height() / p.ny;
  return p;
}

void copyWrappedGuardColumns(const Layout& l, float* rgb, int rows) {
  if (l.guard() == 0 || (l.kind() != LayoutKind::Cross && l.kind() != LayoutKind::CrossEA)) return;
  // A cylinder's columns wrap with period W on every row, the redundant rows too (there the
  // direction is owned by the other cylinder, so the test of coincidentGuardCopies would not
  // see it).
  const int G = l.guard(), W = l.width() - 2 * G;
  tbb::parallel_for(0, rows, [&](int j) {
    float* row = rgb + std::size_t(j) * std::size_t(l.width()) * 3;
    std::memcpy(row, row + std::size_t(W) * 3, std::size_t(G) * 3 * sizeof(float));
    std::memcpy(row + std::size_t(G + W) * 3, row + std::size_t(G) * 3,
                std::size_t(G) * 3 * sizeof(float));
  });
}

std::vector<GuardCopy> coincidentGuardCopies(const Layout& l) {
  if (l.guard() == 0) return {};
  // Only the band around each part (partsOf) can be guard texels: whole rows near a part's top
  // and bottom, the first and last G columns of each part elsewhere.
  const Parts parts = partsOf(l);
  const int G = l.guard(), w = l.width(), h = l.height();
  std::vector<std::vector<GuardCopy>> rows(static_cast<std::size_t>(h));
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
        rows[std::size_t(j)].push_back({i, j, si, sj});
      }
  });
  std::vector<GuardCopy> out;
  for (const auto& row : rows) out.insert(out.end(), row.begin(), row.end());
  return out;
}

void copyCoincidentGuardTexels(EnvMap& m) {
  copyWrappedGuardColumns(m.layout, m.rgb.data(), m.height());
  const std::vector<GuardCopy> copies = coincidentGuardCopies(m.layout);
  tbb::parallel_for(std::size_t(0), copies.size(), [&](std::size_t k) {
    const GuardCopy& c = copies[k];
    std::memcpy(m.texel(c.i, c.j), m.texel(c.si, c.sj), 3 * sizeof(float));
  });
}

}  // namespace detail

namespace {

using detail::Parts;
using detail::partsOf;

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

}  // namespace

EnvMap withGuard(const EnvMap& map, int guard) {
  detail::checkImage(map, "withGuard");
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

}  // namespace occ
