// The GPU renderer's virtual texturing (gpu_renderer.hpp): the tiles of the streamed maps held in
// one atlas texture, each with a border of the neighbouring tiles' texels so that every tap of
// every sampling mode (bicubic reaches one texel before and two after) reads inside its slot, and
// per map a page table texture (per tile of every level: its atlas slot, or -1 when it is not
// resident), numbered as the tile cache numbers them (StreamedMap::key).
//
// The tiles come from the process's TileCache. A frame never waits unless told to: the tiles its
// view needs (found by mapping a grid of its rays, each tile with its neighbours) that are not in
// the atlas are uploaded when they and their neighbours are resident in the cache, at most
// kUploadsPerFrame a frame; the others are requested from the cache, and the shader draws those
// places from the finest coarser level in the atlas. A map's coarsest levels (the cache's
// always-resident ones) are uploaded when it is first drawn and never leave. Slots go least
// recently drawn first, never one the current frame draws, once the atlas has grown (from 64 MiB,
// doubling its rows) as far as the budget allows: never beyond budgetBytes. Page tables are extra
// (4 bytes a tile).
#pragma once

#include "src/viewer/gpu_gl.hpp"

#include "engine/maps/tile_cache.hpp"
#include "engine/render/camera.hpp"

#include <cstdint>
#include <memory>
#include <vector>

namespace occ::viewer {

class GpuAtlas {
 public:
  static constexpr int kBorder = 2;            // texels of the neighbours around a tile
  static constexpr int kUploadsPerFrame = 64;  // tiles a streaming frame uploads at most
  static constexpr int kPageRow = 1024;
  static constexpr std::int64_t kInitialBytes =
      std::int64_t(64)
      << 20;  // the atlas at first  // page table texture width: key at (k % 1024, k / 1024)

  // Throws GpuError when not even one slot fits the budget or the texture cannot be allocated;
  // failAllocation: behave as a failed allocation (the OCC_GPU_FAULT=texture test hook) by asking
  // the driver for a texture wider than its largest.
  GpuAtlas(std::int64_t budgetBytes, int tileSize, bool failAllocation);
  ~GpuAtlas();
  GpuAtlas(const GpuAtlas&) = delete;
  GpuAtlas& operator=(const GpuAtlas&) = delete;

  // Starts a frame: forgets maps nobody holds any more.
  void beginFrame();
  // Makes what a layer's view (camera after the hard limits, width x height, at `level`) needs
  // resident as far as this frame can (wait: loading every tile it needs from the cache and
  // uploading without a bound, as renderFrameWaiting does), and returns the map's page table
  // texture. Throws GpuError when the map's coarsest levels do not fit, a texture cannot be
  // allocated or (wait) a tile cannot be loaded.
  GLuint prepare(const std::shared_ptr<const StreamedMap>& map, const Camera& camera, int level,
                 int width, int height, bool wait);

  GLuint texture() const { return atlas_; }
  int slotSide() const { return side_; }  // tileSize + 2 * kBorder
  int columns() const { return cols_; }
  int slotCount() const { return rows_ * cols_; }        // now
  int maxSlotCount() const { return maxRows_ * cols_; }  // once grown to the budget
  std::int64_t atlasBytes() const { return std::int64_t(cols_) * side_ * rows_ * side_ * 16; }
  std::int64_t pageTableBytes() const;
  // Of the frames since beginFrame: tiles their views needed that are not in the atlas.
  int missing() const { return missing_; }
  int uploaded() const { return uploaded_; }  // tiles uploaded since beginFrame
  int residentSlots() const;                  // slots holding a tile

 private:
  struct MapState {
    std::weak_ptr<const StreamedMap> map;
    const StreamedMap* key = nullptr;
    std::vector<std::int32_t> page;  // per tile: its slot, or -1
    GLuint texture = 0;
    bool dirty = true;
    // Per tile: the mark of the last need set (of the view, of the cache) it joined.
    std::vector<std::uint32_t> needMark, cacheMark;
  };
  struct Slot {
    MapState* map = nullptr;  // null: free
    std::uint32_t key = 0;
    long lastUse = 0;
    bool permanent = false;
  };
  struct Staged {
    std::int32_t slot;
    std::uint32_t key;
  };

  MapState& stateOf(const std::shared_ptr<const StreamedMap>& map);
  void freeMap(MapState& m);
  std::int32_t acquire();
  GLuint allocate(int width, int height);
  void grow();
  // Copies tile `key` of `map` with its border into staging_ and claims a slot for it; false
  // when the atlas has no slot this frame can take. Under the cache's frame lock, shared.
  bool stage(MapState& m, const StreamedMap& map, std::uint32_t key, bool permanent);
  void flush();  // uploads the staged tiles and the dirty page tables
  bool neighboursResident(const StreamedMap& map, std::uint32_t key) const;
  // Adds key's tile and its (up to 8) neighbours in its level to `to`, each once a mark.
  static void addWithNeighbours(const StreamedMap& map, std::uint32_t key,
                                std::vector<std::uint32_t>& to, std::vector<std::uint32_t>& marks,
                                std::uint32_t mark);
  // The tiles the view needs at `level` (with their neighbours) into need_.
  void findNeeds(MapState& m, const StreamedMap& map, const Camera& camera, int level, int width,
                 int height);

  std::int64_t budget_ = 0;
  int tile_ = 0, side_ = 0, cols_ = 0, rows_ = 0, maxRows_ = 0;
  GLuint atlas_ = 0;
  std::vector<Slot> slots_;
  std::vector<std::int32_t> free_;
  std::vector<std::int32_t> evictable_;  // this frame's candidates, the oldest last
  bool evictableBuilt_ = false;
  std::vector<std::unique_ptr<MapState>> maps_;
  std::vector<float> staging_;
  std::vector<Staged> staged_;
  long frame_ = 0;
  std::uint32_t mark_ = 0;  // stamps of the need sets, one per prepare
  int missing_ = 0, uploaded_ = 0;
  // Scratch of prepare (kept: no allocation per frame once grown).
  std::vector<std::uint32_t> need_, cacheNeed_, absent_, touch_, request_;
};

}  // namespace occ::viewer
