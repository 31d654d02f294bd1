#include "engine/render/streamed_render.hpp"

#include <algorithm>
#include <stdexcept>
#include <vector>

namespace occ {

WaitedFrame renderFrameWaiting(const StreamedMap& map, const Camera& camera, const RenderOptions& o,
                               Frame& out, TileUse& use) {
  TileCache& cache = map.cache();
  const TileCache::Stats before = cache.stats();
  const int level = mipLevelFor(map, camera, o, out.width, out.height);
  const std::uint32_t lo = map.firstTile(level), hi = level + 1 < map.levelCount()
                                                          ? map.firstTile(level + 1)
                                                          : map.tileCount();
  WaitedFrame r;
  // A pass loads every tile of the level its rays missed, none of which is evicted before the
  // next pass (load evicts only tiles the current frame has not touched): two passes at most,
  // unless a tile vanished on the way (a map closed by another thread).
  constexpr int kMaxPasses = 8;
  for (r.passes = 1;; ++r.passes) {
    renderFrame(map, camera, o, out, use);
    // What the final frame draws from: the level's tiles (a coarser tile sampled by a ray whose
    // own tiles were missing is not needed once they are loaded).
    const auto t = use.touched();
    cache.touch(
        map, {std::lower_bound(t.begin(), t.end(), lo), std::lower_bound(t.begin(), t.end(), hi)});
    if (use.missed().empty()) break;
    if (r.passes == kMaxPasses)
      throw std::runtime_error(map.source().name() + ": tiles still missing after " +
                               std::to_string(kMaxPasses) + " passes");
    cache.load(map, use.missed());
  }
  const TileCache::Stats after = cache.stats();
  r.workingSetTiles = std::int64_t(use.touched().size());
  r.workingSetBytes = r.workingSetTiles * cache.tileBytes();
  r.tilesRead = after.tilesRead - before.tilesRead;
  r.waitSeconds = after.waitSeconds - before.waitSeconds;
  return r;
}

void renderFrameStreaming(const StreamedMap& map, const Camera& camera, const RenderOptions& o,
                          Frame& out, TileUse& use) {
  renderFrame(map, camera, o, out, use);
  map.cache().touch(map, use.touched());
  map.cache().request(map, use.missed());
}

}  // namespace occ
