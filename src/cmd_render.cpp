// occ render MAP OUT: one view of one map through the OCC ray caster (engine/render), written as
// a tone-mapped PNG or a linear EXR; with --frames N --report, a timing of the ray cast. The map
// streams through a tile cache of --memory MiB and the frame waits for every tile it needs
// (renderFrameWaiting): the image does not depend on the budget once the budget holds the view's
// working set; below it the command fails naming the budget needed, never draws coarser.
#include "engine/io/path.hpp"
#include "engine/maps/map_file.hpp"
#include "engine/maps/tile_cache.hpp"
#include "engine/maps/tiled_map.hpp"
#include "engine/render/measure.hpp"
#include "engine/render/raycaster.hpp"
#include "engine/render/streamed_render.hpp"
#include "engine/render/tonemap.hpp"
#include "engine/tour/tour.hpp"
#include "src/cli.hpp"
#include "src/cli_memory.hpp"
#include "src/cli_progress.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace {

struct Args {
  std::string map, out, size = "1200x800", sampling = "bilinear", tonemap;
  double yaw = 0, pitch = 0, fov = 90, exposure = occ::kDefaultExposureEv;
  bool dup = false, report = false, noMip = false, fast = false;
  int ss = 1, threads = 0, frames = 0;
  std::int64_t memoryMib = occ::kDefaultCacheBytes >> 20;
  // A tour instead of a map (`occ render TOUR OUT --node ID`): the node's view, limits and
  // exposure are the defaults; options given on the command line win.
  std::string node;
  CLI::Option *yawOpt = nullptr, *pitchOpt = nullptr, *fovOpt = nullptr, *exposureOpt = nullptr;
};

bool isTourPath(const std::string& p);

int run(const Args& a);

// --size WxH: occ::cli::parseSize (src/cli.hpp).
bool parseSize(const std::string& s, int& w, int& h) {
  return occ::cli::parseSize(s, w, h, 65536);
}

occ::cli::Register reg{
    {"render", "Render one view of a map (any layout) to a PNG (tone-mapped) or EXR (linear)",
     [](CLI::App& app) {
       auto a = std::make_shared<Args>();
       app.add_option("MAP", a->map,
                      "The map: an OCC map file or a 2:1 equirect EXR; or a tour (.yaml) with "
                      "--node")
           ->required();
       app.add_option("OUT", a->out, "Output image: .png (tone-mapped sRGB) or .exr (linear)")
           ->required()
           ->check([](const std::string& p) {
             const std::string e = occ::lowerExtension(p);
             return e == ".png" || e == ".exr" ? std::string()
                                               : p + ": output must end in .png or .exr";
           });
       app.add_option("--size", a->size, "Output size WxH")
           ->capture_default_str()
           ->check([](const std::string& s) {
             int w, h;
             return parseSize(s, w, h) ? std::string()
                                       : "size '" + s + "' is not WxH (1..65536 each)";
           });
       app.add_option("--node", a->node,
                      "With a tour: the node to render (default: the tour's start), with its "
                      "view, limits and exposure as defaults");
       a->yawOpt =
           app.add_option("--yaw", a->yaw, "Yaw, degrees right of forward (any value; wrapped)")
               ->capture_default_str();
       a->pitchOpt = app.add_option("--pitch", a->pitch, "Pitch, degrees up (clamped to [-90, 90])")
                         ->capture_default_str();
       a->fovOpt = app.add_option("--fov", a->fov,
                                  "Horizontal field of view, degrees (clamped to [0.001, 179.9])")
                       ->capture_default_str();
       app.add_option("--sampling", a->sampling,
                      "point, u, v (the paper's point sampling and U / V interpolation), "
                      "bilinear (its UV interpolation) or bicubic (Catmull-Rom)")
           ->capture_default_str()
           ->check(CLI::IsMember({"point", "u", "v", "bilinear", "bicubic"}));
       app.add_flag("--dup", a->dup,
                    "Pixel duplication (the paper's Table 2): one key ray per 2x2 block");
       app.add_option("--ss", a->ss, "Rays per pixel on a rotated grid (1 = no supersampling)")
           ->capture_default_str()
           ->check(CLI::Range(1, 64));
       app.add_flag("--no-mipmap", a->noMip,
                    "Always sample the full-resolution level (aliases when zoomed out)");
       app.add_flag("--fast-math", a->fast,
                    "Approximate atan2 and reciprocal square root (adds at most 0.02 texel)");
       a->exposureOpt =
           app.add_option("--exposure", a->exposure, "Exposure, EV (radiance times 2^EV)")
               ->capture_default_str();
       app.add_option("--tonemap", a->tonemap,
                      std::string("PNG tone curve: clamp, reinhard or filmic (default ") +
                          std::string(occ::toneMapName(occ::kDefaultToneMap)) + ")")
           ->check(CLI::IsMember({"clamp", "reinhard", "filmic"}));
       app.add_option("--threads", a->threads, "Render threads (0 = all cores)")
           ->capture_default_str()
           ->check(CLI::Range(0, 1024));
       occ::cli::addMemoryOption(app, a->memoryMib);
       app.add_option("--frames", a->frames,
                      "With --report: render the view this many times after one warm-up")
           ->check(CLI::Range(1, 100000));
       app.add_flag("--report", a->report,
                    "Print the timing of the ray cast and the frame's tiles as a JSON last line: "
                    "median_ms, min_ms, mpix_per_s, ..., working_set_tiles, working_set_mib, "
                    "tiles_read, wait_ms (the image is written too)");
       return [a] { return run(*a); };
     }}};

bool isTourPath(const std::string& p) {
  const std::string e = occ::lowerExtension(p);
  return e == ".yaml" || e == ".yml";
}

int run(const Args& args) {
  Args a = args;
  occ::cli::requireReadableFile(a.map);
  int w = 0, h = 0;
  parseSize(a.size, w, h);
  occ::ViewLimits limits = occ::hardLimits();
  if (isTourPath(a.map)) {
    const occ::NodeRenderDefaults d = occ::resolveTourNode(a.map, a.node);
    for (const auto& w : d.warnings) std::cerr << w.str() << "\n";
    a.map = d.map;
    if (!a.yawOpt->count()) a.yaw = d.view.yaw;
    if (!a.pitchOpt->count()) a.pitch = d.view.pitch;
    if (!a.fovOpt->count()) a.fov = d.view.fov;
    if (!a.exposureOpt->count()) a.exposure = d.exposure;
    limits = d.limits;
  } else if (!a.node.empty()) {
    throw occ::cli::Failure("--node " + a.node + ": " + a.map +
                            " is a map, not a tour (.yaml); --node needs a tour");
  }
  occ::Camera cam{a.yaw, a.pitch, a.fov};
  std::string note;
  cam = occ::applyLimits(cam, limits, &note);
  if (!note.empty()) std::cerr << "occ render: note: " << note << "\n";

  occ::RenderOptions opt;
  opt.sampling = *occ::parseSampling(a.sampling);
  opt.pixelDuplication = a.dup;
  opt.supersamples = a.ss;
  opt.mipmap = !a.noMip;
  opt.fastMath = a.fast;
  opt.threads = a.threads;

  std::shared_ptr<const occ::TileSource> source;
  {
    occ::cli::ProgressBar bar("reading");  // a scanline (untiled) map is read whole
    source = occ::openTileSource(a.map, occ::kDefaultMaxMapBytes, bar.fn());
  }
  occ::TileCache cache(a.memoryMib << 20, source->tileSize());
  occ::Frame frame;
  frame.width = w, frame.height = h;
  occ::TileUse use;
  occ::WaitedFrame waited;
  const auto t0 = std::chrono::steady_clock::now();
  // One deterministic frame: the coarse levels are read only if the view samples them.
  const auto map = occ::cli::withMemoryHint([&] { return cache.open(source, false); });
  waited = occ::cli::withMemoryHint(  // also the warm-up of --report
      [&] { return occ::renderFrameWaiting(*map, cam, opt, frame, use); });
  const double firstMs =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  cache.endFrame();

  if (a.report) {
    const int n = a.frames > 0 ? a.frames : 10;
    std::vector<double> ms;
    ms.reserve(std::size_t(n));
    for (int i = 0; i < n; ++i) {
      const auto t1 = std::chrono::steady_clock::now();
      occ::renderFrameWaiting(*map, cam, opt, frame, use);
      cache.endFrame();
      const auto t2 = std::chrono::steady_clock::now();
      ms.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
    }
    const double median = occ::median(ms);
    const double mpix = double(w) * h / 1e6 / (median / 1e3);
    const occ::Layout& layout = map->levels().front().layout;
    const occ::TileCache::Stats st = cache.stats();
    std::printf(
        "{\"median_ms\": %.4f, \"min_ms\": %.4f, \"max_ms\": %.4f, \"mpix_per_s\": %.2f, "
        "\"frames\": %d, \"width\": %d, \"height\": %d, \"layout\": \"%s\", \"delta\": %.9g, "
        "\"sampling\": \"%s\", \"dup\": %s, \"ss\": %d, \"mipmap\": %s, \"mip_level\": %d, "
        "\"fast_math\": %s, \"threads\": %d, \"tile\": %d, \"memory_mib\": %lld, "
        "\"working_set_tiles\": %lld, \"working_set_mib\": %.2f, \"tiles_read\": %lld, "
        "\"resident_tiles_read\": %lld, \"wait_ms\": %.3f, \"passes\": %d, "
        "\"first_frame_ms\": %.3f, \"cache_peak_mib\": %.2f}\n",
        median, *std::min_element(ms.begin(), ms.end()), *std::max_element(ms.begin(), ms.end()),
        mpix, n, w, h, std::string(layout.name()).c_str(), layout.delta(),
        std::string(occ::samplingName(opt.sampling)).c_str(),
        opt.pixelDuplication ? "true" : "false", opt.supersamples, opt.mipmap ? "true" : "false",
        occ::mipLevelFor(*map, cam, opt, w, h), opt.fastMath ? "true" : "false",
        a.threads > 0 ? a.threads : int(std::thread::hardware_concurrency()), cache.tileSize(),
        static_cast<long long>(a.memoryMib), static_cast<long long>(waited.workingSetTiles),
        double(waited.workingSetBytes) / 1048576.0, static_cast<long long>(waited.tilesRead),
        static_cast<long long>(st.tilesRead - waited.tilesRead), waited.waitSeconds * 1e3,
        waited.passes, firstMs, double(st.peakBytes) / 1048576.0);
  }

  if (occ::lowerExtension(a.out) == ".exr") {
    occ::writeFrameExr(frame, a.exposure, a.out);
  } else {
    const occ::ToneMap tm =
        a.tonemap.empty() ? occ::kDefaultToneMap : *occ::parseToneMap(a.tonemap);
    occ::writeFramePng(frame, a.exposure, tm, a.out);
  }
  return 0;
}

}  // namespace
