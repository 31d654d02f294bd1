#include "engine/maps/tile_source.hpp"

#include "engine/maps/convert.hpp"
#include "engine/maps/levels.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace occ {

TileLevel tileLevel(const Layout& layout, int tileSize) {
  TileLevel t;
  t.layout = layout;
  t.tilesX = (layout.width() + tileSize - 1) / tileSize;
  t.tilesY = (layout.height() + tileSize - 1) / tileSize;
  return t;
}

namespace {

class MemoryTileSource final : public TileSource {
 public:
  MemoryTileSource(EnvMap map, int tileSize) : tile_(tileSize) {
    name_ = map.meta.source.empty() ? std::string("map in memory") : map.meta.source;
    meta_ = map.meta;
    if (map.layout.guard() != kRenderGuard) map = withGuard(map, kRenderGuard);
    images_.push_back(std::move(map));
    while (images_.back().layout.delta() * 2.0 <= kCoarsestLevelDelta)
      images_.push_back(nextLevel(images_.back()));
    for (const EnvMap& m : images_) levels_.push_back(tileLevel(m.layout, tile_));
  }

  const std::string& name() const override { return name_; }
  const MapMetadata& metadata() const override { return meta_; }
  int tileSize() const override { return tile_; }
  const std::vector<TileLevel>& levels() const override { return levels_; }

  void readTile(int level, int tx, int ty, float* out) const override {
    const EnvMap& m = images_.at(std::size_t(level));
    const int T = tile_;
    std::memset(out, 0, std::size_t(T) * T * 4 * sizeof(float));
    const int x0 = tx * T, y0 = ty * T;
    const int x1 = std::min(x0 + T, m.width()), y1 = std::min(y0 + T, m.height());
    for (int y = y0; y < y1; ++y) {
      float* o = out + std::size_t(y - y0) * T * 4;
      for (int x = x0; x < x1; ++x, o += 4) {
        const float* t = m.texel(x, y);
        o[0] = t[0], o[1] = t[1], o[2] = t[2];
      }
    }
  }

 private:
  int tile_;
  std::string name_;
  MapMetadata meta_;
  std::vector<EnvMap> images_;
  std::vector<TileLevel> levels_;
};

}  // namespace

std::shared_ptr<const TileSource> memoryTileSource(EnvMap map, int tileSize) {
  if (tileSize < 16 || tileSize > 4096 || (tileSize & (tileSize - 1)) != 0)
    throw std::invalid_argument("tile size " + std::to_string(tileSize) +
                                " is not a power of two from 16 to 4096");
  const std::size_t expect = std::size_t(map.layout.texelCount()) * 3;
  if (map.layout.texelCount() <= 0 || map.rgb.size() != expect)
    throw std::invalid_argument(
        (map.meta.source.empty() ? std::string("map") : map.meta.source) + ": " +
        std::to_string(map.rgb.size()) + " floats of pixel data for a " +
        std::to_string(map.layout.width()) + " x " + std::to_string(map.layout.height()) +
        " layout (expected " + std::to_string(expect) + ")");
  return std::make_shared<MemoryTileSource>(std::move(map), tileSize);
}

}  // namespace occ
