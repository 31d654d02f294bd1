// Shared by the tile cache's tests and the streamed ray caster's: a tile source that wraps
// another, counts the reads of every tile, fails the tiles it is told to (as a corrupt file's
// tile would) and can be slowed down (a disk).
#pragma once

#include "engine/maps/map_file.hpp"
#include "engine/maps/tile_source.hpp"

#include <atomic>
#include <chrono>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

namespace occ::testing {

class TestTileSource final : public TileSource {
 public:
  explicit TestTileSource(std::shared_ptr<const TileSource> inner, std::string name = "test.exr")
      : inner_(std::move(inner)), name_(std::move(name)) {
    std::size_t n = 0;
    for (const TileLevel& l : inner_->levels()) {
      first_.push_back(n);
      n += std::size_t(l.tilesX) * std::size_t(l.tilesY);
    }
    reads_ = std::make_unique<std::atomic<int>[]>(n);
  }
  // Before the source is used.
  void fail(int level, int tx, int ty) { failing_.insert({level, tx, ty}); }
  void setDelay(std::chrono::microseconds d) { delay_ = d; }

  int reads(int level, int tx, int ty) const { return reads_[index(level, tx, ty)].load(); }
  int totalReads() const { return total_.load(); }

  const std::string& name() const override { return name_; }
  const MapMetadata& metadata() const override { return inner_->metadata(); }
  int tileSize() const override { return inner_->tileSize(); }
  const std::vector<TileLevel>& levels() const override { return inner_->levels(); }
  void readTile(int level, int tx, int ty, float* out) const override {
    ++reads_[index(level, tx, ty)];
    ++total_;
    if (delay_.count() > 0) std::this_thread::sleep_for(delay_);
    if (failing_.count({level, tx, ty}))
      throw MapError(name_ + ": level " + std::to_string(level) + " tile (" + std::to_string(tx) +
                     ", " + std::to_string(ty) + "): corrupt compressed data");
    inner_->readTile(level, tx, ty, out);
  }

 private:
  std::size_t index(int level, int tx, int ty) const {
    return first_[std::size_t(level)] +
           std::size_t(ty) * std::size_t(levels()[std::size_t(level)].tilesX) + std::size_t(tx);
  }
  std::shared_ptr<const TileSource> inner_;
  std::string name_;
  std::vector<std::size_t> first_;
  std::set<std::tuple<int, int, int>> failing_;
  std::chrono::microseconds delay_{0};
  mutable std::unique_ptr<std::atomic<int>[]> reads_;
  mutable std::atomic<int> total_{0};
};

// A map whose every texel (guard included) is distinct: red = i, green = j, blue = seed.
inline EnvMap patternMap(LayoutKind kind, double delta, float seed = 1.0f) {
  EnvMap m = EnvMap::allocate(Layout::fromDelta(kind, delta, kRenderGuard));
  for (int j = 0; j < m.height(); ++j)
    for (int i = 0; i < m.width(); ++i) {
      float* t = m.texel(i, j);
      t[0] = float(i), t[1] = float(j), t[2] = seed;
    }
  return m;
}

}  // namespace occ::testing
