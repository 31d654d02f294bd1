// The paper's first renderer (Section 3.3.1: the OCC map texture-mapped in OpenGL) as the window's
// GPU path: the same frame as the CPU ray caster (engine/render/raycaster.hpp) drawn by a
// fragment shader (gpu_occ_shader.cpp) from the map's levels held as GPU textures. Every layout,
// every sampling mode, supersampling, pixel duplication and the caster's choice of level
// (occ::mipLevelFor); a transition's layers are summed in linear HDR as Session::render sums
// them. The target is a linear RGBA32F texture, first row the top of the picture, shown by
// GpuDisplay like a CPU frame. Fast math is the CPU's approximation: the GPU always maps exactly.
//
// The map's texels come from the process's tile cache through a tile atlas and a page table per
// map (gpu_atlas.hpp: virtual texturing within `budgetBytes`): the shader samples a ray at the
// frame's level where its tile is in the atlas and otherwise at the finest coarser level that is,
// as the CPU's streamed frames do, so any map, a 16K cross among them, draws on the GPU.
//
// Test hook: the environment variable OCC_GPU_FAULT=shader makes every OCC shader fail to
// compile, OCC_GPU_FAULT=texture the atlas's allocation fail (docs/viewer.md).
#pragma once

#include "src/viewer/gpu_atlas.hpp"
#include "src/viewer/gpu_gl.hpp"

#include "engine/maps/tile_cache.hpp"
#include "engine/render/raycaster.hpp"

#include <cstdint>
#include <memory>
#include <vector>

namespace occ::viewer {

extern const char* const kOccFragment;

// One node on screen: its map, its camera, its weight times 2^(its exposure).
struct GpuLayer {
  std::shared_ptr<const StreamedMap> map;
  Camera camera;
  float scale = 1.0f;
};

class GpuRenderer {
 public:
  // budgetBytes: the atlas's memory at most; tileSize: the tile cache's. Throws GpuError when the
  // shader (its cross bilinear variant, compiled here) does not compile or the atlas cannot be
  // allocated.
  GpuRenderer(std::int64_t budgetBytes, int tileSize);
  ~GpuRenderer();
  GpuRenderer(const GpuRenderer&) = delete;
  GpuRenderer& operator=(const GpuRenderer&) = delete;

  // The layers' sum at `options` into the target, resized to width x height. waitForTiles: load
  // every tile the view needs from the cache first (the commands' deterministic frames);
  // otherwise never wait (request what is missing, upload a bounded number of tiles, draw the
  // rest coarser). Throws GpuError when a texture cannot be allocated, a map's coarsest levels do
  // not fit the atlas or (waiting) a tile cannot be loaded. Leaves the default framebuffer bound.
  // The caller publishes the cache's loaded tiles and ends its frame, as after a CPU frame.
  void render(const std::vector<GpuLayer>& layers, const RenderOptions& options, int width,
              int height, bool waitForTiles);
  GLuint texture() const { return target_; }
  // The target read back as a Frame (linear RGB, top row first).
  void readLinear(Frame& out) const;
  // The last frame's tiles that were not in the atlas (drawn coarser): 0 when it is sharp.
  int missing() const { return atlas_->missing(); }
  // After a streaming frame and the cache's publication (`published` tiles): true when a frame
  // that lacks tiles would lack them again however often it is cast, because nothing more can
  // reach the atlas: it uploaded nothing this frame (full, or the tiles' neighbours are not in the
  // cache), the publication brought nothing and no load is pending in the cache. The window then
  // stops casting the same view (an atlas too small for it).
  bool waitsInVain(const TileCache& cache, int published) const {
    return missing() > 0 && atlas_->uploaded() == 0 && published == 0 && cache.pendingLoads() == 0;
  }
  const GpuAtlas& atlas() const { return *atlas_; }
  // The map textures: the atlas and the page tables.
  std::int64_t textureBytes() const { return atlas_->atlasBytes() + atlas_->pageTableBytes(); }

 private:
  // The shader of a variant (layout mapping x sampling x duplication), compiled on first use.
  struct Program {
    int key = -1;
    GLuint id = 0;
    GLint atlas, pages, level, levels, size, p0, p1, first, tilesX, tile, nss, offsets, fwd, rgt,
        up, view, scale;
  };
  const Program& programFor(int kind, int variant, Sampling s, bool dup);
  std::vector<Program> programs_;
  bool faultShader_ = false;

  std::unique_ptr<GpuAtlas> atlas_;
  GLuint vao_ = 0, fbo_ = 0, target_ = 0;
  int w_ = 0, h_ = 0;
};

}  // namespace occ::viewer
