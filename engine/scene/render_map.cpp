// The virtual line camera of the paper's Section 3.1.1, generalised to every layout: instead of
// sweeping a camera around the Y and Z axes and keeping its centre strip, cast the ray of each
// texel directly (the strip's columns are exactly those rays), guard band included.
#include "engine/scene/scene.hpp"

#include "engine/diag/format.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>
#include <thread>

namespace occ {

namespace {

constexpr float kHalfMax = 65504.0f;

std::string formatPosition(const Vec3d& p) {
  // Appended piece by piece: `"(" + std::string` trips GCC 12's false -Wrestrict.
  std::string s(1, '(');
  s += formatNumber(p.x);
  s += ", ";
  s += formatNumber(p.y);
  s += ", ";
  s += formatNumber(p.z);
  s += ')';
  return s;
}

}  // namespace

bool validSupersamples(int n) {
  if (n < 1 || n > kMaxSupersamples) return false;
  const int s = int(std::lround(std::sqrt(double(n))));
  return s * s == n;
}

void renderMapRows(const Scene& scene, const Vec3d& origin, const Layout& layout, int supersamples,
                   int firstRow, int rows, float* out, const ProgressFn& progress) {
  if (!validSupersamples(supersamples))
    throw std::invalid_argument(
        "supersamples must be a square from 1 to 256 (1, 4, 9, 16, ...), not " +
        std::to_string(supersamples));
  const int W = layout.width();
  const int s = int(std::lround(std::sqrt(double(supersamples))));
  // The fixed stratified pattern: the centres of an s x s grid on the texel's square footprint
  // in pixel coordinates (s = 1: the texel centre, as Layout::texelDirection).
  double offsets[16];
  for (int k = 0; k < s; ++k) offsets[k] = (k + 0.5) / s;
  const double weight = 1.0 / (s * s);

  const std::thread::id caller = std::this_thread::get_id();
  std::atomic<int> rowsDone{0};

  // One dispatch to the concrete mapping, outside the per-texel loop (Layout::visit).
  layout.visit([&](const auto& mapping) {
    tbb::parallel_for(tbb::blocked_range<int>(firstRow, firstRow + rows, 4),
                      [&](const tbb::blocked_range<int>& band) {
                        for (int j = band.begin(); j < band.end(); ++j) {
                          float* row = out + std::size_t(j - firstRow) * W * 3;
                          for (int i = 0; i < W; ++i) {
                            double r = 0, g = 0, b = 0;
                            for (int sy = 0; sy < s; ++sy) {
                              for (int sx = 0; sx < s; ++sx) {
                                const Vec3d d = mapping.direction(i + offsets[sx], j + offsets[sy]);
                                const glm::vec3 L = radiance(scene, origin, d);
                                r += L.r, g += L.g, b += L.b;
                              }
                            }
                            row[3 * i + 0] = float(r * weight);
                            row[3 * i + 1] = float(g * weight);
                            row[3 * i + 2] = float(b * weight);
                          }
                        }
                        const int done = rowsDone.fetch_add(int(band.size())) + int(band.size());
                        if (progress && std::this_thread::get_id() == caller)
                          progress(double(done) / std::max(rows, 1));
                      });
  });
  if (progress) progress(1.0);
}

double radianceBound(const Scene& scene) {
  // A texel is a mean of radiance() values; each is a sky value or a texture colour (at most
  // its brighter colour: variation only darkens) times the shading, plus the emission.
  const double shade =
      std::max(0.0, scene.shading.ambient) + std::max(0.0, scene.shading.directional);
  double bound = 0;
  auto at = [&](const glm::vec3& c) {
    bound = std::max({bound, double(std::abs(c.r)), double(std::abs(c.g)), double(std::abs(c.b))});
  };
  for (const glm::vec3& c : {scene.sky.zenith, scene.sky.horizon, scene.sky.ground, scene.sky.sun})
    at(c);
  for (const Material& m : scene.materials) {
    const glm::vec3 albedo = glm::max(glm::abs(m.texture.color), glm::abs(m.texture.color2));
    at(albedo * float(shade) + glm::abs(m.emission));
  }
  return bound;
}

MapMetadata renderMetadata(const Scene& scene, const std::string& source, float peak) {
  MapMetadata meta;
  // Half would turn the sun and the lamps (up to 1e5) into infinity: keep float then.
  meta.pixelType = peak > kHalfMax ? PixelType::Float : PixelType::Half;
  meta.source = source.empty() ? scene.file : scene.file + "#" + source;
  meta.createdBy = "occ synth";
  return meta;
}

EnvMap renderMap(const Scene& scene, const Vec3d& origin, const Layout& layout, int supersamples,
                 const ProgressFn& progress) {
  EnvMap map = EnvMap::allocate(layout);
  renderMapRows(scene, origin, layout, supersamples, 0, layout.height(), map.rgb.data(), progress);
  const float peak = map.rgb.empty() ? 0.0f : *std::max_element(map.rgb.begin(), map.rgb.end());
  map.meta = renderMetadata(scene, formatPosition(origin), peak);
  return map;
}

EnvMap renderViewpoint(const Scene& scene, const Viewpoint& viewpoint, const Layout& layout,
                       int supersamples, const ProgressFn& progress) {
  EnvMap map = renderMap(scene, viewpoint.position, layout, supersamples, progress);
  map.meta.source = scene.file + "#" + viewpoint.name;  // as renderMetadata(scene, name, ...)
  return map;
}

}  // namespace occ
