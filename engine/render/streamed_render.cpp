#include "engine/render/streamed_render.hpp"

#include "engine/io/file_error.hpp"
#include "engine/render/camera.hpp"
#include "engine/render/raycaster_detail.hpp"

#include <bit>
#include <shared_mutex>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace occ {

namespace {

// Rays mapped to predict a frame's tiles: every kPredictStep-th pixel centre in both directions,
// and the last row and column. A tile of the view's level spans 32 pixels or more (the level is
// the one whose texels are no smaller than the pixels), so only slivers of tiles narrower than
// the step escape the prediction; the render then misses them and a second pass loads them.
constexpr int kPredictStep = 2;

// The tiles of `level` that the footprints of the view's pixel centres cover (the caster's
// taps: 2 x 2 texels for the linear modes, 4 x 4 for bicubic), ascending and each once. A
// prediction: tiles at its edges may differ from what the frame touches by float rounding.
std::vector<std::uint32_t> predictTiles(const StreamedMap& map, const Camera& camera,
                                        const RenderOptions& o, int width, int height, int level) {
  const TileLevel& lv = map.levels()[std::size_t(level)];
  const int lo = o.sampling == Sampling::Bicubic ? 1 : 0;
  const int hi = o.sampling == Sampling::Bicubic ? 2 : o.sampling == Sampling::Point ? 0 : 1;
  const float half = o.sampling == Sampling::Point ? 0.0f : 0.5f;
  const int shift = std::countr_zero(unsigned(map.cache().tileSize()));
  std::vector<std::uint8_t> seen(std::size_t(lv.tilesX) * std::size_t(lv.tilesY), 0);
  mapPixelGrid(lv.layout, applyLimits(camera, hardLimits()), width, height, kPredictStep,
               o.fastMath, [&](const float* px, const float* py, int n) {
                 for (int k = 0; k < n; ++k) {
                   const int i = int(std::floor(px[k] - half)), j = int(std::floor(py[k] - half));
                   const int tx0 = std::max(0, (i - lo) >> shift),
                             tx1 = std::min(lv.tilesX - 1, (i + hi) >> shift);
                   const int ty0 = std::max(0, (j - lo) >> shift),
                             ty1 = std::min(lv.tilesY - 1, (j + hi) >> shift);
                   for (int ty = ty0; ty <= ty1; ++ty)
                     for (int tx = tx0; tx <= tx1; ++tx) seen[std::size_t(ty) * lv.tilesX + tx] = 1;
                 }
               });
  std::vector<std::uint32_t> keys;
  for (std::size_t t = 0; t < seen.size(); ++t)
    if (seen[t]) keys.push_back(map.firstTile(level) + std::uint32_t(t));
  return keys;
}

// The grid on which a streaming frame checks what of its level is resident (pixels: a tile of the
// view's level spans 32 or more), and the share of its rays that must find their tile resident
// for the frame to draw from that level (the others take the per-lane path: 25 times the cost
// of a ray that does not).
constexpr int kCheckStep = 32;
constexpr int kDrawShare16 = 15;  // of 16

// The level a streaming frame draws from: the view's when almost all of the tiles its rays hit
// there are resident, else the finest coarser one where they are (the view's when none is).
int streamingLevel(const StreamedMap& map, const Camera& camera, const RenderOptions& o, int width,
                   int height, int view) {
  const Camera c = applyLimits(camera, hardLimits());
  const int shift = std::countr_zero(unsigned(map.cache().tileSize()));
  std::shared_lock<FrameLock> frame(map.cache().frameLock());
  for (int l = view; l < map.levelCount(); ++l) {
    const TileLevel& lv = map.levels()[std::size_t(l)];
    const float W = float(lv.layout.width() - 1), H = float(lv.layout.height() - 1);
    const std::int32_t* pages = map.pages(l);
    int hit = 0, all = 0;
    mapPixelGrid(lv.layout, c, width, height, kCheckStep, o.fastMath,
                 [&](const float* px, const float* py, int n) {
                   for (int k = 0; k < n; ++k) {
                     // NaN-safe: a NaN lands on 0.
                     const float fx = std::clamp(px[k], 0.0f, W), fy = std::clamp(py[k], 0.0f, H);
                     const int tx = std::min(int(fx >= 0.0f ? fx : 0.0f) >> shift, lv.tilesX - 1);
                     const int ty = std::min(int(fy >= 0.0f ? fy : 0.0f) >> shift, lv.tilesY - 1);
                     hit += pages[ty * lv.tilesX + tx] >= 0;
                   }
                   all += n;
                 });
    if (hit * 16 >= all * kDrawShare16) return l;
  }
  return view;
}

// Loads the predicted tiles that are not resident, so that the first render usually finds every
// tile (one pass instead of a pass that samples coarser levels only to learn what it misses).
// Only a help: skipped when the prediction would take more than half the budget (a tight budget
// is left to the passes, which load exactly what the frame touches), and a tile that fails to
// read is left for the pass that needs it to report.
void preload(const StreamedMap& map, const Camera& camera, const RenderOptions& o, int width,
             int height, int level) {
  TileCache& cache = map.cache();
  std::vector<std::uint32_t> keys = predictTiles(map, camera, o, width, height, level);
  std::erase_if(keys, [&](std::uint32_t k) { return cache.resident(map, k); });
  const TileCache::Stats st = cache.stats();
  if (keys.empty() ||
      std::int64_t(keys.size()) * cache.tileBytes() * 2 > st.budgetBytes - st.permanentBytes)
    return;
  try {
    cache.load(map, keys);
  } catch (const TileBudgetError&) {
  } catch (const FileError&) {  // MapError
  }
}

}  // namespace

void mapPixelGrid(const Layout& layout, const Camera& camera, int width, int height, int step,
                  bool fastMath, const PixelGridRow& row) {
  if (width < 1 || height < 1) return;
  step = std::max(1, step);
  const PixelRays rays(camera, width, height);
  std::vector<double> xs;
  for (int x = 0; x < width; x += step) xs.push_back(x + 0.5);
  if (xs.back() != width - 0.5) xs.push_back(width - 0.5);
  const std::size_t n = xs.size();
  std::vector<float> dx(n), dy(n), dz(n), px(n), py(n);
  for (int y = 0;; y = std::min(y + step, height - 1)) {
    for (std::size_t k = 0; k < n; ++k) {
      const Vec3d d = rays.direction(xs[k], y + 0.5);
      dx[k] = float(d.x), dy[k] = float(d.y), dz[k] = float(d.z);
    }
    detail::mapDirections(layout, fastMath, true, dx.data(), dy.data(), dz.data(), int(n),
                          px.data(), py.data());
    row(px.data(), py.data(), int(n));
    if (y == height - 1) break;
  }
}

WaitedFrame renderFrameWaiting(const StreamedMap& map, const Camera& camera, const RenderOptions& o,
                               Frame& out, TileUse& use) {
  TileCache& cache = map.cache();
  const TileCache::Stats before = cache.stats();
  const int level = mipLevelFor(map, camera, o, out.width, out.height);
  const std::uint32_t lo = map.firstTile(level), hi = level + 1 < map.levelCount()
                                                          ? map.firstTile(level + 1)
                                                          : map.tileCount();
  WaitedFrame r;
  preload(map, camera, o, out.width, out.height, level);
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

void requestViewTiles(const StreamedMap& map, const Camera& camera, const RenderOptions& o,
                      int width, int height) {
  TileCache& cache = map.cache();
  const int level = mipLevelFor(map, camera, o, width, height);
  std::vector<std::uint32_t> keys = predictTiles(map, camera, o, width, height, level);
  std::erase_if(keys, [&](std::uint32_t k) { return cache.resident(map, k); });
  if (!keys.empty()) cache.request(map, keys);
}

StreamedFrame renderFrameStreaming(const StreamedMap& map, const Camera& camera,
                                   const RenderOptions& o, Frame& out, TileUse& use) {
  TileCache& cache = map.cache();
  StreamedFrame r;
  r.viewLevel = mipLevelFor(map, camera, o, out.width, out.height);
  r.level = streamingLevel(map, camera, o, out.width, out.height, r.viewLevel);
  renderFrame(map, camera, o, out, use, r.level);
  cache.touch(map, use.touched());
  cache.request(map, use.missed());
  r.missing = int(use.missed().size());
  if (r.level != r.viewLevel) {
    std::vector<std::uint32_t> keys =
        predictTiles(map, camera, o, out.width, out.height, r.viewLevel);
    std::erase_if(keys, [&](std::uint32_t k) { return cache.resident(map, k); });
    cache.request(map, keys);
    r.missing += int(keys.size());
  }
  return r;
}

}  // namespace occ
