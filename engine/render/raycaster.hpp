// The OCC ray caster (Section 3.3.2): renders one HDR frame (linear float RGB) of one map, any
// layout, for one camera. Per screen pixel a ray from the camera is mapped to texel coordinates
// by the layout (engine/geometry/layout.hpp) and sampled. The renderer knows nothing of tours.
//
// Sampling modes: the paper's point sampling and U, V and UV interpolation (Fig. 9; UV is
// `Bilinear`), plus bicubic (Catmull-Rom), rotated-grid supersampling and mip-mapped lookups
// where the view minifies the map. Pixel duplication (Table 2): one key ray per 2 x 2 block.
// The variant (layout x sampling x duplication x math) is chosen once per frame; the per-pixel
// loop has no allocation, virtual call or branch on options.
#pragma once

#include "engine/maps/env_map.hpp"
#include "engine/maps/tile_cache.hpp"
#include "engine/render/camera.hpp"

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string_view>
#include <vector>

namespace occ {

enum class Sampling : std::uint8_t { Point, U, V, Bilinear, Bicubic };

// "point", "u", "v", "bilinear", "bicubic".
std::string_view samplingName(Sampling s);
std::optional<Sampling> parseSampling(std::string_view name);

struct RenderOptions {
  Sampling sampling = Sampling::Bilinear;
  bool pixelDuplication = false;  // Table 2: one key ray per 2 x 2 block, copied to the others
  int supersamples = 1;           // rays per pixel (rotated grid); 1 = none
  bool mipmap = true;             // use a coarser level where the view minifies the map
  bool fastMath = false;          // approximate atan2 / reciprocal square root (error bound in
                                  // raycaster.cpp: kFastMathMaxTexelError)
  int threads = 0;                // 0 = all cores
  // When set and true, the frame stops at its next band of rows, its pixels left undefined: a
  // background cast whose result is no longer wanted gives the cores (and the frame lock) back.
  const std::atomic<bool>* cancel = nullptr;
};

// The worst-case position error, in texels, that fastMath adds to a lookup (for any map of up to
// 32768 texels across a part): measured by tests/render/raycaster_test.cpp.
inline constexpr double kFastMathMaxTexelError = 0.02;

struct Frame {
  int width = 0, height = 0;
  std::vector<float> rgb;  // linear RGB, row-major, top row first, 3 floats a pixel
  const float* pixel(int x, int y) const { return rgb.data() + (std::size_t(y) * width + x) * 3; }
};

// A map prepared for rendering, whole in memory ("flat"): guard band kRenderGuard, texels padded
// to RGBA float (one 16-byte load per tap) and the mip levels of engine/maps/levels.hpp (each the
// same layout at twice the previous delta, a 2 x 2 box of the finer level: the texels a tiled
// map file of it holds). Immutable once prepared, shared between threads. A map too large to hold
// whole streams instead: a StreamedMap (engine/maps/tile_cache.hpp), drawn by the same hot loop.
class RenderMap {
 public:
  struct Level {
    Layout layout;
    std::vector<float> rgba;  // layout.width() * layout.height() * 4
  };

  // Throws std::invalid_argument when the map's pixel data does not match its layout.
  static std::shared_ptr<const RenderMap> prepare(EnvMap map);

  const Layout& layout() const { return levels_.front().layout; }
  const std::vector<Level>& levels() const { return levels_; }
  std::int64_t memoryBytes() const;
  const MapMetadata& metadata() const { return meta_; }

 private:
  std::vector<Level> levels_;
  MapMetadata meta_;
};

// Renders `camera` (limited with hardLimits() first) into `out`, which is resized only when its
// size changes (no per-frame allocation when the size is stable). width, height >= 1.
void renderFrame(const RenderMap& map, const Camera& camera, const RenderOptions& options,
                 Frame& out);
// The same, resizing `out` to width x height first.
void renderFrame(const RenderMap& map, const Camera& camera, const RenderOptions& options,
                 int width, int height, Frame& out);

// A frame of a streamed map that never waits: where a ray's tiles at the view's level are not
// resident it samples the finest coarser level that has them (the map's coarsest levels always
// have), mapping the same ray through that level's layout. `use` receives the tiles the frame
// touched and missed, for TileCache::touch and request (engine/render/streamed_render.hpp drives
// both ways of rendering). Holds the cache's frame lock (shared) for the frame's duration.
void renderFrame(const StreamedMap& map, const Camera& camera, const RenderOptions& options,
                 Frame& out, TileUse& use);
// The same, every ray drawn from `level` (0 <= level < map.levelCount()) instead of the view's
// own: as a frame whose view asks for that level draws, bit for bit. For a streaming frame whose
// own level is mostly missing (renderFrameStreaming).
void renderFrame(const StreamedMap& map, const Camera& camera, const RenderOptions& options,
                 Frame& out, TileUse& use, int level);

// The mip level renderFrame uses for this view (0 = full resolution).
int mipLevelFor(const RenderMap& map, const Camera& camera, const RenderOptions& options, int width,
                int height);
int mipLevelFor(const StreamedMap& map, const Camera& camera, const RenderOptions& options,
                int width, int height);

// Named quality presets for playback and the viewer, points on the measured speed/accuracy trade
// (docs/measurements.md): "fast" (bilinear + pixel duplication + fast math), "balanced"
// (bilinear), "accurate" (bicubic, 4x rotated-grid supersampling). Throws std::invalid_argument
// for any other name.
RenderOptions qualityPreset(std::string_view name);

}  // namespace occ
