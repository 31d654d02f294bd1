// The paper's first renderer (Section 3.3.1: the OCC map texture-mapped in OpenGL) as the window's
// GPU path: the same frame as the CPU ray caster (engine/render/raycaster.hpp) drawn by a
// fragment shader (gpu_occ_shader.cpp) from the map's levels held as GPU textures. Every layout,
// every sampling mode, supersampling, pixel duplication and the caster's choice of level
// (occ::mipLevelFor); a transition's layers are summed in linear HDR as Session::render sums
// them. The target is a linear RGBA32F texture, first row the top of the picture, shown by
// GpuDisplay like a CPU frame. Fast math is the CPU's approximation: the GPU always maps exactly.
//
// A level is uploaded on its first use, whole, as one texture, read tile by tile from the map's
// TileSource (not through the tile cache: the GPU holds its own copy within `budgetBytes`); a level larger than the GPU's
// largest texture (a 16K cross on many GPUs) or a failed allocation throws GpuError, and the
// window casts on the CPU instead. The textures of a map go when the node cache drops it, and
// the least recently drawn go first when the textures would pass `budgetBytes`.
#pragma once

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
  // Throws GpuError when the shader (its cross bilinear variant, compiled here) does not compile.
  explicit GpuRenderer(std::int64_t budgetBytes);
  ~GpuRenderer();
  GpuRenderer(const GpuRenderer&) = delete;
  GpuRenderer& operator=(const GpuRenderer&) = delete;

  // The layers' sum at `options` into the target, resized to width x height. Throws GpuError
  // when a level cannot be held as a texture. Leaves the default framebuffer bound.
  void render(const std::vector<GpuLayer>& layers, const RenderOptions& options, int width,
              int height);
  GLuint texture() const { return target_; }
  // The target read back as a Frame (linear RGB, top row first).
  void readLinear(Frame& out) const;
  std::int64_t textureBytes() const { return bytes_; }

 private:
  struct MapTextures {
    std::weak_ptr<const StreamedMap> map;
    const StreamedMap* key = nullptr;
    std::vector<GLuint> level;  // 0: not uploaded yet
    std::vector<std::int64_t> levelBytes;
    long lastUse = 0;
  };
  GLuint levelTexture(const std::shared_ptr<const StreamedMap>& map, int level);
  void release(MapTextures& m);
  void evict(std::int64_t incoming, const StreamedMap* keep);

  // The shader of a variant (layout mapping x sampling x duplication), compiled on first use.
  struct Program {
    int key = -1;
    GLuint id = 0;
    GLint level, size, p0, p1, nss, offsets, fwd, rgt, up, view, scale;
  };
  const Program& programFor(int kind, int variant, Sampling s, bool dup);
  std::vector<Program> programs_;

  GLuint vao_ = 0, fbo_ = 0, target_ = 0;
  int w_ = 0, h_ = 0;
  std::int64_t budget_ = 0, bytes_ = 0;
  long frame_ = 0;
  GLint maxTexture_ = 0;
  std::vector<MapTextures> maps_;
};

}  // namespace occ::viewer
