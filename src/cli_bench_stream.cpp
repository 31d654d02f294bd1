#include "src/cli_bench_stream.hpp"

#include "engine/maps/tile_cache.hpp"
#include "engine/render/measure.hpp"
#include "engine/render/raycaster.hpp"
#include "engine/render/streamed_render.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

namespace occ::cli {

namespace {
using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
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
      "30/10/90, %d threads, median of %d each, alternating:\n",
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
    std::vector<double> fm, sm;
    for (int i = 0; i < frames; ++i) {
      auto t = Clock::now();
      renderFrame(*flat, cam, o, ff);
      fm.push_back(msSince(t));
      t = Clock::now();
      renderFrameStreaming(*streamed, cam, o, sf, use);
      cache.endFrame();
      sm.push_back(msSince(t));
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
