// RenderMap preparation, the choice of level and the ray caster's entry points (the hot loop
// itself is raycaster.cpp).
#include "engine/maps/convert.hpp"
#include "engine/maps/levels.hpp"
#include "engine/render/raycaster.hpp"
#include "engine/render/raycaster_detail.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <mutex>
#include <shared_mutex>
#include <stdexcept>

namespace occ {

std::string_view samplingName(Sampling s) {
  switch (s) {
    case Sampling::Point:
      return "point";
    case Sampling::U:
      return "u";
    case Sampling::V:
      return "v";
    case Sampling::Bilinear:
      return "bilinear";
    case Sampling::Bicubic:
      return "bicubic";
  }
  return "bilinear";
}

std::optional<Sampling> parseSampling(std::string_view name) {
  for (Sampling s :
       {Sampling::Point, Sampling::U, Sampling::V, Sampling::Bilinear, Sampling::Bicubic})
    if (samplingName(s) == name) return s;
  return std::nullopt;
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

// ---- RenderMap: guard band, RGBA padding, mip levels ------------------------------------------

namespace {

RenderMap::Level toRgba(const EnvMap& m) {
  RenderMap::Level lv;
  lv.layout = m.layout;
  const std::size_t n = std::size_t(m.layout.texelCount());
  lv.rgba.resize(n * 4);
  tbb::parallel_for(std::size_t(0), n, std::size_t(1) << 16, [&](std::size_t k) {
    const std::size_t end = std::min(n, k + (std::size_t(1) << 16));
    for (; k < end; ++k) {
      lv.rgba[4 * k + 0] = m.rgb[3 * k + 0];
      lv.rgba[4 * k + 1] = m.rgb[3 * k + 1];
      lv.rgba[4 * k + 2] = m.rgb[3 * k + 2];
      lv.rgba[4 * k + 3] = 0.0f;
    }
  });
  return lv;
}

}  // namespace

std::shared_ptr<const RenderMap> RenderMap::prepare(EnvMap map) {
  const std::string name = map.meta.source.empty() ? std::string("map") : map.meta.source;
  const std::size_t expect = std::size_t(map.layout.texelCount()) * 3;
  if (map.layout.texelCount() <= 0 || map.rgb.size() != expect)
    throw std::invalid_argument(
        name + ": " + std::to_string(map.rgb.size()) + " floats of pixel data for a " +
        std::to_string(map.layout.width()) + " x " + std::to_string(map.layout.height()) +
        " layout (expected " + std::to_string(expect) + ")");
  // Texel indices are 32-bit in the hot loop.
  if (map.layout.withGuard(kRenderGuard).texelCount() >= (std::int64_t(1) << 31))
    throw std::invalid_argument(name + ": too many texels to render (" +
                                std::to_string(map.layout.withGuard(kRenderGuard).texelCount()) +
                                ")");
  auto rm = std::make_shared<RenderMap>();
  rm->meta_ = map.meta;
  // Latlong files have guard 0: the maps module's withGuard fills the band (columns wrap, rows
  // continue over the pole).
  if (map.layout.guard() != kRenderGuard) map = withGuard(map, kRenderGuard);
  // Each level from the RGB form of the one before (levels.hpp: what tiled files and memory
  // sources hold), that RGB form released as soon as the next level and its RGBA copy exist.
  for (;;) {
    EnvMap next;
    const bool more = map.layout.delta() * 2.0 <= kCoarsestLevelDelta;
    if (more) next = nextLevel(map);
    rm->levels_.push_back(toRgba(map));
    if (!more) break;
    map = std::move(next);
  }
  return rm;
}

std::int64_t RenderMap::memoryBytes() const {
  std::int64_t b = sizeof(*this);
  for (const auto& l : levels_) b += std::int64_t(l.rgba.capacity() * sizeof(float));
  return b;
}

// ---- The level of a view ------------------------------------------------------------------

int detail::mipLevel(double delta, int levels, const Camera& camera, const RenderOptions& o,
                     int width, int height) {
  if (!o.mipmap || levels <= 1 || width <= 0 || height <= 0) return 0;
  const Camera c = applyLimits(camera, hardLimits());
  // The angle a sample covers at the view's centre (the largest on a rectilinear image), over
  // the map's texel size: a level whose texels are no smaller than the samples cannot alias.
  const Vec2d e = imagePlaneHalfExtent(c, width, height);
  const double pixelAngle = 2.0 * e.x / width / std::sqrt(double(std::max(o.supersamples, 1)));
  const double ratio = pixelAngle / delta;
  if (!(ratio >= 2.0)) return 0;
  const int level = int(std::floor(std::log2(ratio)));
  return std::clamp(level, 0, levels - 1);
}

int mipLevelFor(const RenderMap& map, const Camera& camera, const RenderOptions& o, int width,
                int height) {
  return detail::mipLevel(map.layout().delta(), int(map.levels().size()), camera, o, width, height);
}

int mipLevelFor(const StreamedMap& map, const Camera& camera, const RenderOptions& o, int width,
                int height) {
  return detail::mipLevel(map.levels().front().layout.delta(), map.levelCount(), camera, o, width,
                          height);
}

// ---- Entry points ---------------------------------------------------------------------------

namespace {

// A flat level: one tile of 2^30 texels at offset 0.
constexpr std::int32_t kFlatPage[1] = {0};

detail::MapTexels flatTexels(const RenderMap& map) {
  detail::MapTexels mt;
  mt.count = int(map.levels().size());
  if (mt.count > detail::kMaxLevels)
    throw std::invalid_argument("renderFrame: a map of " + std::to_string(mt.count) + " levels");
  for (int l = 0; l < mt.count; ++l) {
    const RenderMap::Level& lv = map.levels()[std::size_t(l)];
    detail::LevelTexels& t = mt.level[std::size_t(l)];
    t.layout = lv.layout;
    t.base = lv.rgba.data();
    t.pages = kFlatPage;
    t.stride = lv.layout.width();
    t.firstTile = std::uint32_t(l);
  }
  return mt;
}

void renderFlat(const RenderMap& map, const Camera& camera, const RenderOptions& o, Frame& out,
                bool simd) {
  detail::renderTexels(flatTexels(map), camera, o,
                       mipLevelFor(map, camera, o, out.width, out.height), out, simd);
}

}  // namespace

void detail::renderFrameScalar(const RenderMap& map, const Camera& camera, const RenderOptions& o,
                               Frame& out) {
  renderFlat(map, camera, o, out, false);
}

void renderFrame(const RenderMap& map, const Camera& camera, const RenderOptions& o, Frame& out) {
  renderFlat(map, camera, o, out, true);
}

void renderFrame(const RenderMap& map, const Camera& camera, const RenderOptions& o, int width,
                 int height, Frame& out) {
  out.width = std::max(width, 0);
  out.height = std::max(height, 0);
  renderFrame(map, camera, o, out);
}

void renderFrame(const StreamedMap& map, const Camera& camera, const RenderOptions& o, Frame& out,
                 TileUse& use) {
  renderFrame(map, camera, o, out, use, mipLevelFor(map, camera, o, out.width, out.height));
}

void renderFrame(const StreamedMap& map, const Camera& camera, const RenderOptions& o, Frame& out,
                 TileUse& use, int level) {
  const TileCache& cache = map.cache();
  detail::MapTexels mt;
  mt.count = map.levelCount();
  if (mt.count > detail::kMaxLevels)
    throw std::invalid_argument(map.source().name() + ": a map of " + std::to_string(mt.count) +
                                " levels");
  mt.use = &use;
  const int shift = std::countr_zero(unsigned(cache.tileSize()));
  for (int l = 0; l < mt.count; ++l) {
    const TileLevel& lv = map.levels()[std::size_t(l)];
    detail::LevelTexels& t = mt.level[std::size_t(l)];
    t.layout = lv.layout;
    t.base = cache.pool();
    t.pages = map.pages(l);
    t.shift = shift;
    t.tilesX = lv.tilesX;
    t.tilesY = lv.tilesY;
    t.stride = cache.tileSize();
    t.firstTile = map.firstTile(l);
  }
  use.begin(map.tileCount());
  {
    std::shared_lock<FrameLock> frame(cache.frameLock());
    detail::renderTexels(mt, camera, o, level, out, true);
  }
  use.finish();
}

}  // namespace occ
