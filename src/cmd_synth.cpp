// occ synth SCENE.yaml OUTDIR: renders the OCC map of every viewpoint of a synthetic scene
// (engine/scene, docs/scene-format.md) into OUTDIR/<viewpoint>.exr: the ground truth whose exact
// radiance function the engine also has.
#include "engine/diag/format.hpp"
#include "engine/maps/map_file.hpp"
#include "engine/maps/tiled_map_writer.hpp"
#include "engine/scene/scene.hpp"
#include "src/cli.hpp"
#include "src/cli_progress.hpp"

#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace {

// The house renders in seconds at this size on two cores (docs/scene-format.md).
constexpr int kDefaultWidth = 2048;
constexpr int kDefaultSupersamples = 4;

struct Args {
  std::string scene, outDir, layout = "cross";
  double delta = 0;
  int width = 0, ss = kDefaultSupersamples, threads = 0, tile = occ::kDefaultTileSize;
  double memoryMiB = 1024;
  std::vector<std::string> viewpoints;
  bool list = false;
};

int run(const Args& a);

occ::cli::Register reg{
    {"synth", "Render the OCC maps of a synthetic scene's viewpoints (the exact ground truth)",
     [](CLI::App& app) {
       auto a = std::make_shared<Args>();
       app.add_option("SCENE", a->scene, "The scene file (YAML, docs/scene-format.md)")->required();
       app.add_option("OUTDIR", a->outDir,
                      "Folder for the maps, one <viewpoint>.exr each (created if missing)");
       app.add_option("--layout", a->layout,
                      "Map layout: cross, clover, octahedral, cross-ea, latlong or cube")
           ->capture_default_str()
           ->check([](const std::string& s) {
             return occ::parseLayoutKind(s) ? std::string()
                                            : "unknown layout '" + s +
                                                  "' (cross, clover, octahedral, cross-ea, "
                                                  "latlong, cube)";
           });
       auto* delta =
           app.add_option("--delta", a->delta, "Angular texel size at the equator, radians")
               ->check(CLI::Range(1e-4, 0.5));
       app.add_option("--width", a->width,
                      "Texels around the equator: delta = 2 pi / N (default " +
                          std::to_string(kDefaultWidth) + ")")
           ->check(CLI::Range(16, 32768))
           ->excludes(delta);
       app.add_option("--ss", a->ss,
                      "Rays per texel on a fixed stratified grid: a square (1 = the texel "
                      "centre, 4, 9, 16, ...)")
           ->capture_default_str()
           ->check([](const std::string& s) {
             try {
               return occ::validSupersamples(std::stoi(s))
                          ? std::string()
                          : "--ss must be a square from 1 to 256 (1, 4, 9, 16, ...), not " + s;
             } catch (...) {
               return "--ss must be an integer, not " + s;
             }
           });
       app.add_option("--viewpoint", a->viewpoints,
                      "Render only this viewpoint (repeatable, or NAME,NAME; default: all)")
           ->expected(1)  // one name per occurrence: `--viewpoint hall OUTDIR` keeps OUTDIR
           ->allow_extra_args(false)
           ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
       app.add_option("--tile", a->tile, "Tile side of the map files in texels: 16, 32, ..., 4096")
           ->check(CLI::IsMember({16, 32, 64, 128, 256, 512, 1024, 2048, 4096}))
           ->capture_default_str();
       app.add_option("--memory", a->memoryMiB,
                      "Memory budget, MiB: a map that fits is rendered whole (float RGB), a "
                      "larger one in bands straight into its file (its bands must fit; its "
                      "coarser levels wait in scratch files beside it)")
           ->check(CLI::Range(1.0, 1048576.0))
           ->capture_default_str();
       app.add_option("--threads", a->threads, "Render threads (0 = all cores)")
           ->capture_default_str()
           ->check(CLI::Range(0, 1024));
       app.add_flag("--list", a->list, "List the scene's viewpoints and exit");
       // OUTDIR is required unless --list: checked while parsing, so a miss is a usage error (2).
       app.callback([a] {
         if (!a->list && a->outDir.empty()) throw CLI::RequiredError("OUTDIR");
       });
       return [a] { return run(*a); };
     }}};

std::string knownViewpoints(const occ::Scene& s) {
  std::string k;
  for (const auto& v : s.viewpoints) k += (k.empty() ? "" : ", ") + v.name;
  return k.empty() ? "the scene has none" : "known: " + k;
}

int run(const Args& a) {
  occ::cli::requireReadableFile(a.scene);
  occ::Scene scene;
  try {
    scene = occ::loadScene(a.scene);
  } catch (const occ::SceneError& e) {
    for (const auto& p : e.problems()) std::cerr << p << "\n";
    const std::size_t n = e.problems().size();
    throw occ::cli::Failure(a.scene + ": " + std::to_string(n) +
                            (n == 1 ? " problem" : " problems") + " in the scene file");
  }

  if (a.list) {
    for (const auto& v : scene.viewpoints)
      std::printf("%-12s %-36s [%g, %g, %g]\n", v.name.c_str(), ("\"" + v.title + "\"").c_str(),
                  v.position.x, v.position.y, v.position.z);
    return 0;
  }

  std::vector<const occ::Viewpoint*> todo;
  if (a.viewpoints.empty()) {
    for (const auto& v : scene.viewpoints) todo.push_back(&v);
  } else {
    std::vector<std::string> names;
    for (const auto& arg : a.viewpoints) {  // NAME,NAME,...
      std::size_t start = 0;
      for (std::size_t comma; (comma = arg.find(',', start)) != std::string::npos;
           start = comma + 1)
        names.push_back(arg.substr(start, comma - start));
      names.push_back(arg.substr(start));
    }
    for (const auto& name : names) {
      const occ::Viewpoint* v = occ::findViewpoint(scene, name);
      if (!v)
        throw occ::cli::Failure(a.scene + ": no viewpoint '" + name + "' (" +
                                knownViewpoints(scene) + ")");
      todo.push_back(v);
    }
  }
  if (todo.empty()) throw occ::cli::Failure(a.scene + ": the scene has no viewpoints to render");

  const occ::LayoutKind kind = *occ::parseLayoutKind(a.layout);
  // The guard band every level of a map file has (also latlong's).
  const occ::Layout layout =
      a.delta > 0
          ? occ::Layout::fromDelta(kind, a.delta, occ::kRenderGuard)
          : occ::Layout::fromWidth(kind, a.width > 0 ? a.width : kDefaultWidth, occ::kRenderGuard);
  // A map that fits the budget whole is rendered whole (its pixel type from its brightest
  // texel); a larger one in bands straight into its file (writeMapInBands), its pixel type from
  // the scene's radiance bound, since no texel is known before it is written.
  const std::int64_t budget = std::int64_t(a.memoryMiB * double(1 << 20));
  const bool whole = layout.texelCount() * 12 <= budget;
  const int bandRows = occ::bandRowsFor(layout, budget);
  const std::int64_t need =
      whole ? layout.texelCount() * 12 : occ::mapBandBytes(layout, bandRows, a.tile);
  if (need > budget)
    throw occ::cli::Failure(
        a.scene + ": writing a " + std::to_string(layout.width()) + " x " +
        std::to_string(layout.height()) + " map needs " +
        occ::formatFixed(double(need) / double(1 << 20), 2) +
        " MiB (its bands, a row of tiles and the levels' exact texels), more than "
        "the budget of " +
        std::to_string(budget >> 20) + " MiB (--memory)");
  const double bound = occ::radianceBound(scene);

  std::error_code ec;
  std::filesystem::create_directories(a.outDir, ec);
  if (!std::filesystem::is_directory(a.outDir))
    throw occ::cli::Failure(a.outDir + ": cannot create the output folder" +
                            (ec ? " (" + ec.message() + ")" : std::string()));

  std::optional<tbb::global_control> limit;
  if (a.threads > 0) limit.emplace(tbb::global_control::max_allowed_parallelism, a.threads);

  std::printf("%s: %zu viewpoint%s, %s %dx%d (delta %.6g rad, guard %d), %d ray%s a texel\n",
              a.scene.c_str(), todo.size(), todo.size() == 1 ? "" : "s", a.layout.c_str(),
              layout.width(), layout.height(), layout.delta(), layout.guard(), a.ss,
              a.ss == 1 ? "" : "s");
  double totalSeconds = 0, totalRays = 0;
  const std::clock_t cpu0 = std::clock();  // process CPU time: the speed when cores are shared
  for (const occ::Viewpoint* v : todo) {
    const std::string out = (std::filesystem::path(a.outDir) / (v->name + ".exr")).string();
    const auto t0 = std::chrono::steady_clock::now();
    float peak = 0;
    bool isFloat = false;
    double seconds = 0;  // rendering (in bands: rendering and writing)
    if (whole) {
      occ::EnvMap map;
      {
        occ::cli::ProgressBar bar("synth " + v->name);
        map = occ::renderViewpoint(scene, *v, layout, a.ss, bar.fn());
        bar.finish();
      }
      seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      for (float x : map.rgb) peak = std::max(peak, x);
      isFloat = map.meta.pixelType == occ::PixelType::Float;
      occ::writeMap(std::move(map), out, {}, a.tile);
    } else {
      const occ::MapMetadata meta = occ::renderMetadata(scene, v->name, float(bound));
      isFloat = meta.pixelType == occ::PixelType::Float;
      occ::cli::ProgressBar bar("synth " + v->name);
      occ::writeMapInBands(
          layout, meta, out,
          [&](int y0, int rows, float* rgb) {
            occ::renderMapRows(scene, v->position, layout, a.ss, y0, rows, rgb);
            const std::size_t n = std::size_t(rows) * std::size_t(layout.width()) * 3;
            for (std::size_t k = 0; k < n; ++k) peak = std::max(peak, rgb[k]);
          },
          bandRows, bar.fn(), a.tile);
      bar.finish();
      seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    const double rays = double(layout.texelCount()) * a.ss;
    totalSeconds += seconds;
    totalRays += rays;
    std::printf("%-12s %s  %.1f Mrays in %.2f s = %.2f Mrays/s, max %.6g, %s\n", v->name.c_str(),
                out.c_str(), rays / 1e6, seconds, rays / 1e6 / seconds, peak,
                isFloat ? "float" : "half");
  }
  const double cpuSeconds = double(std::clock() - cpu0) / CLOCKS_PER_SEC;
  std::printf(
      "total: %.1f Mrays in %.2f s = %.2f Mrays/s (%.2f s of CPU, %.2f Mrays per CPU second, "
      "writing included)\n",
      totalRays / 1e6, totalSeconds, totalRays / 1e6 / totalSeconds, cpuSeconds,
      totalRays / 1e6 / cpuSeconds);
  return 0;
}

}  // namespace
