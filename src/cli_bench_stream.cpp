#include "src/cli_bench_stream.hpp"

#include "engine/maps/tile_cache.hpp"
#include "engine/render/measure.hpp"
#include "engine/render/raycaster.hpp"
#include "engine/render/streamed_render.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <memory>
#include <vector>

namespace occ::cli {

namespace {
// CPU milliseconds of the whole process (every render thread): on a machine shared with other
// work a frame's CPU time still measures the caster, where its wall time measures the load.
double cpuMs() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) * 1e3 + double(t.tv_nsec) / 1e6;
}
}  // namespace

double benchStreamedVsFlat(EnvMap map, const std::string& label, int w, int h, int threads,
                           int frames) {
  const auto flat = RenderMap::prepare(map);
  TileCache cache(std::int64_t(1024) << 20);
  const auto streamed = cache.open(memoryTileSource(std::move(map)));
  struct Mode {
    const char* name;
    Sampling s;
    bool dup;
  };
  const Mode modes[] = {{"point", Sampling::Point, false},
                        {"bilinear", Sampling::Bilinear, false},
                        {"bicubic", Sampling::Bicubic, false},
                        {"bilinear+dup", Sampling::Bilinear, true}};
  const Camera cam{30, 10, 90};
  std::printf(
      "Warm frames, flat vs streamed (tiles of %d, all resident), %s, %dx%d, view "
      "30/10/90, %d threads; CPU ms a frame (all threads), median of %d each, in alternating "
      "blocks:\n",
      cache.tileSize(), label.c_str(), w, h, threads, frames);
  std::printf("  %-13s %5s %10s %12s %7s %5s\n", "mode", "level", "flat ms", "streamed ms", "ratio",
              "same");
  Frame ff, sf;
  ff.width = sf.width = w, ff.height = sf.height = h;
  TileUse use;
  double worst = 0;
  for (const Mode& m : modes) {
    RenderOptions o;
    o.sampling = m.s;
    o.pixelDuplication = m.dup;
    o.threads = threads;
    renderFrameWaiting(*streamed, cam, o, sf, use);  // the view's tiles loaded
    cache.endFrame();
    renderFrame(*flat, cam, o, ff);
    // Blocks of frames of each in turn, the first of a block not counted: every counted frame
    // finds its own texels in the CPU's caches, as a viewer's next frame would.
    std::vector<double> fm, sm;
    constexpr int kBlock = 5;
    for (int r = 0; r < (frames + kBlock - 2) / (kBlock - 1); ++r) {
      for (int i = 0; i < kBlock; ++i) {
        const double t = cpuMs();
        renderFrame(*flat, cam, o, ff);
        if (i > 0) fm.push_back(cpuMs() - t);
      }
      for (int i = 0; i < kBlock; ++i) {
        const double t = cpuMs();
        renderFrameStreaming(*streamed, cam, o, sf, use);
        cache.endFrame();
        if (i > 0) sm.push_back(cpuMs() - t);
      }
    }
    const bool same = ff.rgb.size() == sf.rgb.size() &&
                      std::memcmp(ff.rgb.data(), sf.rgb.data(), ff.rgb.size() * 4) == 0;
    const double f = median(fm), s = median(sm);
    worst = std::max(worst, s / f);
    std::printf("  %-13s %5d %10.3f %12.3f %7.3f %5s\n", m.name, mipLevelFor(*flat, cam, o, w, h),
                f, s, s / f, same ? "yes" : "NO");
  }
  std::printf("  worst streamed / flat: %.3f (target <= 1.15)\n\n", worst);
  return worst;
}

}  // namespace occ::cli
