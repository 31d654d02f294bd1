// occ bench: the paper's Table 2 (render time per frame) for this machine, and the speed/accuracy
// trade of every rendering mode on the synthetic house against its exact radiance, with the plain
// latlong ray caster of engine/render/measure.hpp (the baseline) in the same run.
#include "engine/maps/convert.hpp"
#include "engine/render/measure.hpp"
#include "engine/render/raycaster.hpp"
#include "engine/scene/scene.hpp"
#include "src/cli.hpp"
#include "src/cli_bench_stream.hpp"

#include <tbb/task_arena.h>

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace {

namespace fs = std::filesystem;

struct Args {
  bool quick = false, noPlot = false, streamOnly = false;
  std::string out = "bench-out", scene = "tours/house/scene.yaml", viewpoint = "hall";
  int threads = 0, frames = 0, streamWidth = 4096;
};

int run(const Args& a);

occ::cli::Register reg{
    {"bench", "Table 2 (ms per frame) for this machine and the speed/accuracy trade of every mode",
     [](CLI::App& app) {
       auto a = std::make_shared<Args>();
       app.add_flag("--quick", a->quick, "A reduced run that finishes within a minute");
       app.add_option("--out", a->out, "Folder for table2.csv, trade.csv and trade.png")
           ->capture_default_str();
       app.add_option("--scene", a->scene, "The synthetic scene (ground truth)")
           ->capture_default_str();
       app.add_option("--viewpoint", a->viewpoint, "The scene's viewpoint the maps are taken at")
           ->capture_default_str();
       app.add_option("--threads", a->threads, "Render threads for every caster (0 = all cores)")
           ->capture_default_str()
           ->check(CLI::Range(0, 1024));
       app.add_option("--frames", a->frames, "Timed frames per measurement (default 20, quick 5)")
           ->check(CLI::Range(1, 10000));
       app.add_flag("--no-plot", a->noPlot, "Do not call tools/plot_trade.py");
       app.add_option("--stream-width", a->streamWidth,
                      "Width of the synthetic cross map of the flat-vs-streamed warm frames "
                      "(0: only the house's map)")
           ->capture_default_str()
           ->check(CLI::Range(0, 16384));
       app.add_flag("--stream-only", a->streamOnly,
                    "Only the flat-vs-streamed warm frames (no Table 2, no trade)");
       return [a] { return run(*a); };
     }}};

using Clock = std::chrono::steady_clock;

using occ::median;

// Median ms of `frames` calls of f after one warm-up.
template <class F>
double timeMs(int frames, F&& f) {
  f();
  std::vector<double> ms;
  for (int i = 0; i < frames; ++i) {
    const auto t0 = Clock::now();
    f();
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  return median(ms);
}

struct View {
  occ::Camera cam;
  int w, h;
  occ::GroundTruth truth;  // exact radiance averaged over a 4 x 4 stratified grid per pixel
};

// Texels stored (guard excluded) of a layout at delta, and the delta that stores `texels`.
std::int64_t storedTexels(occ::LayoutKind k, double delta) {
  const occ::Layout L = occ::Layout::fromDelta(k, delta, 0);
  return L.texelCount();
}
double deltaForTexels(occ::LayoutKind k, double texels) {
  // texels = c / delta^2 for every layout (c from the layout's shape; measured, not assumed).
  const double c = double(storedTexels(k, 0.01)) * 1e-4;
  return std::sqrt(c / texels);
}

std::string exeDir() {
  char buf[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return ".";
  buf[n] = 0;
  return fs::path(buf).parent_path().string();
}

std::string findPlotScript() {
  for (const fs::path& p :
       {fs::path("tools/plot_trade.py"), fs::path(exeDir()) / ".." / "tools" / "plot_trade.py",
        fs::path(exeDir()) / ".." / ".." / "tools" / "plot_trade.py"}) {
    std::error_code ec;
    if (fs::exists(p, ec)) return p.string();
  }
  return "";
}

// Runs argv[0] with the arguments argv[1..] (no shell: paths are passed as they are) and
// waits for it; its exit status, or -1 when it could not be started or did not exit.
int runProgram(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, args[0], nullptr, nullptr, args.data(), environ) != 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The warm frames of the house's cross map and of a synthetic one of --stream-width, flat and
// streamed (src/cli_bench_stream.hpp).
void benchStreamed(occ::EnvMap house, const Args& a, int threads, int frames) {
  occ::cli::benchStreamedVsFlat(std::move(house), "cross 2048 (" + a.viewpoint + ")", 1200, 800,
                                threads, frames);
  if (a.streamWidth <= 0) return;
  // Hashed texels: the content does not change the cost of a frame, the map's size does.
  occ::EnvMap big = occ::allocateEnvMap(
      occ::Layout::fromWidth(occ::LayoutKind::Cross, a.streamWidth, occ::kRenderGuard),
      occ::Fill::None);
  std::uint32_t hash = 12345;
  for (float& v : big.rgb) {
    hash = hash * 1664525u + 1013904223u;
    v = 0.25f + float(hash >> 8) / float(1 << 24);
  }
  occ::cli::benchStreamedVsFlat(std::move(big), "synthetic cross " + std::to_string(a.streamWidth),
                                1200, 800, threads, frames);
}

int run(const Args& a) {
  occ::cli::requireReadableFile(a.scene);
  const int threads = a.threads > 0 ? a.threads : int(std::thread::hardware_concurrency());
  const int frames = a.frames > 0 ? a.frames : (a.quick ? 5 : 20);
  tbb::task_arena arena(threads);
  std::error_code ec;
  fs::create_directories(a.out, ec);
  if (ec) throw occ::cli::Failure(a.out + ": cannot create the output folder");

  const occ::Scene scene = occ::loadScene(a.scene);
  const occ::Viewpoint* vp = occ::findViewpoint(scene, a.viewpoint);
  if (!vp) throw occ::cli::Failure(a.scene + ": no viewpoint '" + a.viewpoint + "'");
  const occ::Vec3d origin = vp->position;
  const auto tStart = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - tStart).count(); };

  if (a.streamOnly) {
    occ::EnvMap m;
    arena.execute([&] {
      m = occ::renderMap(
          scene, origin,
          occ::Layout::fromDelta(occ::LayoutKind::Cross, occ::kTwoPi / 2048, occ::kRenderGuard), 1);
    });
    benchStreamed(std::move(m), a, threads, std::max(frames, 10));
    return 0;
  }

  // ---- Table 2 ----
  const double delta2048 = occ::kTwoPi / 2048;
  std::fprintf(stderr, "occ bench: rendering the %s map (cross, width 2048) ...\n",
               a.viewpoint.c_str());
  occ::EnvMap crossMap;
  arena.execute([&] {
    crossMap = occ::renderMap(
        scene, origin, occ::Layout::fromDelta(occ::LayoutKind::Cross, delta2048, occ::kRenderGuard),
        1);
  });
  const occ::LayoutKind t2Layouts[] = {occ::LayoutKind::Cross,   occ::LayoutKind::Octahedral,
                                       occ::LayoutKind::LatLong, occ::LayoutKind::Clover,
                                       occ::LayoutKind::CrossEA, occ::LayoutKind::Cube};
  // The other layouts resampled from it (the content matters to the time only through cache
  // behaviour).
  std::vector<std::shared_ptr<const occ::RenderMap>> t2Maps;
  std::unique_ptr<occ::PlainLatLongCaster> plain;
  for (auto k : t2Layouts) {
    occ::EnvMap m;
    if (k == occ::LayoutKind::Cross)
      m = crossMap;
    else
      arena.execute([&] {
        m = occ::convert(crossMap, occ::Layout::fromDelta(k, delta2048, occ::kRenderGuard));
      });
    if (k == occ::LayoutKind::LatLong)
      plain = std::make_unique<occ::PlainLatLongCaster>(m, threads);
    t2Maps.push_back(occ::RenderMap::prepare(std::move(m)));
  }
  const std::pair<int, int> sizes[] = {{1200, 800}, {800, 600}, {400, 200}};
  const char* types = "abcd";
  std::ofstream t2(a.out + "/table2.csv");
  t2 << "width,height,type,dup,sampling,layout,median_ms,mpix_per_s\n";
  std::printf(
      "Table 2 on this machine: median ms per frame (%d threads, %d frames, maps at "
      "delta = 2 pi / 2048)\n",
      threads, frames);
  std::printf("%-9s %-4s", "size", "type");
  for (auto k : t2Layouts) std::printf(" %10s", std::string(occ::layoutName(k)).c_str());
  std::printf(" %10s\n", "plain-ll");
  occ::Frame frame;
  const occ::Camera t2cam{30, 10, 90};
  for (auto [w, h] : sizes) {
    for (int t = 0; t < 4; ++t) {
      // a: duplication, no interpolation; b: duplication, interpolation; c, d: without.
      occ::RenderOptions o;
      o.pixelDuplication = t < 2;
      o.sampling = t % 2 ? occ::Sampling::Bilinear : occ::Sampling::Point;
      o.threads = threads;
      std::printf("%4dx%-4d %-4c", w, h, types[t]);
      for (std::size_t li = 0; li < t2Maps.size(); ++li) {
        frame.width = w, frame.height = h;
        const double ms = timeMs(frames, [&] { occ::renderFrame(*t2Maps[li], t2cam, o, frame); });
        std::printf(" %10.3f", ms);
        t2 << w << "," << h << "," << types[t] << "," << (o.pixelDuplication ? 1 : 0) << ","
           << occ::samplingName(o.sampling) << "," << occ::layoutName(t2Layouts[li]) << "," << ms
           << "," << w * h / 1e3 / ms << "\n";
      }
      if (t == 3) {
        frame.width = w, frame.height = h;
        frame.rgb.resize(std::size_t(w) * h * 3);
        const double ms = timeMs(frames, [&] { plain->render(t2cam, frame); });
        std::printf(" %10.3f", ms);
        t2 << w << "," << h << ",d,0,bilinear,plain-latlong," << ms << "," << w * h / 1e3 / ms
           << "\n";
      }
      std::printf("\n");
    }
  }
  std::printf(
      "a: duplication, no interpolation; b: duplication, interpolation; c: no "
      "duplication, no interpolation;\nd: no duplication, interpolation (bilinear). "
      "plain-ll: the plain latlong baseline (scalar atan2, bilinear).\n\n");

  // ---- The speed targets (docs/measurements.md): measured in one run, as ratios ----
  {
    occ::RenderOptions o;
    o.threads = threads;
    frame.width = 1200, frame.height = 800;
    frame.rgb.resize(1200 * 800 * 3);
    const int n = std::max(frames, 10);
    const double occMs = timeMs(n, [&] { occ::renderFrame(*t2Maps[0], t2cam, o, frame); });
    const double plainMs = timeMs(n, [&] { plain->render(t2cam, frame); });
    o.pixelDuplication = true;
    const double dupMs = timeMs(n, [&] { occ::renderFrame(*t2Maps[0], t2cam, o, frame); });
    std::printf(
        "Targets at 1200x800, cross at delta 2 pi / 2048, bilinear, exact math, %d "
        "threads:\n  %.1f Mpix/s (%.3f ms; target >= 150)\n  %.2fx the plain latlong "
        "caster (%.3f ms; target >= 5)\n  pixel duplication %.2fx faster (%.3f ms; "
        "target >= 2.5)\n\n",
        threads, 0.96 / occMs * 1e3, occMs, plainMs / occMs, plainMs, occMs / dupMs, dupMs);
  }

  // ---- Warm frames: flat vs streamed, side by side ----
  benchStreamed(crossMap, a, threads, std::max(frames, 10));

  std::fflush(stdout);

  // ---- The trade ----
  std::vector<double> budgets =
      a.quick ? std::vector<double>{5e5} : std::vector<double>{5e5, 2e6, 8e6};
  const int vw = a.quick ? 240 : 400, vh = a.quick ? 160 : 300;
  std::vector<View> views = {
      {{0, 0, 90}, vw, vh, {}}, {{120, 20, 90}, vw, vh, {}}, {{-60, -20, 150}, vw, vh, {}}};
  if (a.quick) views.pop_back();
  std::fprintf(stderr, "occ bench: ground truth for %zu views (%dx%d, 16 rays a pixel) ...\n",
               views.size(), vw, vh);
  const occ::RadianceFn radiance = [&](const occ::Vec3d& d) {
    return occ::radiance(scene, origin, d);
  };
  for (View& v : views)
    arena.execute([&] { v.truth = occ::groundTruth(radiance, v.cam, v.w, v.h); });

  std::vector<occ::Sampling> samplings =
      a.quick ? std::vector<occ::Sampling>{occ::Sampling::Point, occ::Sampling::Bilinear,
                                           occ::Sampling::Bicubic}
              : std::vector<occ::Sampling>{occ::Sampling::Point, occ::Sampling::U, occ::Sampling::V,
                                           occ::Sampling::Bilinear, occ::Sampling::Bicubic};
  const std::vector<int> sss = a.quick ? std::vector<int>{1, 4} : std::vector<int>{1, 4, 16};
  const std::vector<bool> mips = a.quick ? std::vector<bool>{true} : std::vector<bool>{true, false};
  const int tradeFrames = a.quick ? 3 : 5;

  const std::string csvPath = a.out + "/trade.csv";
  std::ofstream csv(csvPath);
  csv << "layout,texels,delta,width,sampling,dup,ss,mipmap,fast_math,ms_per_frame,mpix_per_s,"
         "rel_rmse,psnr_db\n";
  struct Best {
    std::string layout;
    double texels, rel, psnr;
  };
  std::vector<Best> equalTexels;
  for (double budget : budgets) {
    for (auto k : occ::kAllLayouts) {
      const double delta = deltaForTexels(k, budget);
      const occ::Layout L = occ::Layout::fromDelta(k, delta, occ::kRenderGuard);
      const std::int64_t stored = storedTexels(k, delta);
      std::fprintf(stderr, "occ bench: [%.0f s] %s at %lld texels ...\n", elapsed(),
                   std::string(occ::layoutName(k)).c_str(), (long long)stored);
      occ::EnvMap m;
      arena.execute([&] { m = occ::renderMap(scene, origin, L, 1); });
      std::unique_ptr<occ::PlainLatLongCaster> pl;
      if (k == occ::LayoutKind::LatLong) pl = std::make_unique<occ::PlainLatLongCaster>(m, threads);
      auto rm = occ::RenderMap::prepare(std::move(m));
      for (occ::Sampling s : samplings)
        for (bool dup : {false, true})
          for (int ss : sss)
            for (bool mip : mips)
              for (bool fast : {false, true}) {
                occ::RenderOptions o;
                o.sampling = s, o.pixelDuplication = dup, o.supersamples = ss;
                o.mipmap = mip, o.fastMath = fast, o.threads = threads;
                occ::ErrorMeter err;
                std::vector<double> ms;
                for (View& v : views) {
                  frame.width = v.w, frame.height = v.h;
                  ms.push_back(
                      timeMs(tradeFrames, [&] { occ::renderFrame(*rm, v.cam, o, frame); }));
                  err.add(frame, v.truth);
                }
                double total = 0;
                for (double x : ms) total += x;
                const double per = total / double(ms.size());
                csv << occ::layoutName(k) << "," << stored << "," << delta << ","
                    << L.width() - 2 * occ::kRenderGuard << "," << occ::samplingName(s) << ","
                    << dup << "," << ss << "," << mip << "," << fast << "," << per << ","
                    << vw * vh / 1e3 / per << "," << err.relativeRmse() << "," << err.psnr()
                    << "\n";
                if (s == occ::Sampling::Bilinear && !dup && ss == 1 && mip && !fast)
                  equalTexels.push_back({std::string(occ::layoutName(k)), double(stored),
                                         err.relativeRmse(), err.psnr()});
              }
      if (k == occ::LayoutKind::LatLong) {
        occ::ErrorMeter err;
        std::vector<double> ms;
        for (View& v : views) {
          frame.width = v.w, frame.height = v.h;
          frame.rgb.resize(std::size_t(v.w) * v.h * 3);
          ms.push_back(timeMs(tradeFrames, [&] { pl->render(v.cam, frame); }));
          err.add(frame, v.truth);
        }
        double total = 0;
        for (double x : ms) total += x;
        const double per = total / double(ms.size());
        csv << "plain-latlong," << stored << "," << delta << "," << pl->width()
            << ",bilinear,0,1,0,0," << per << "," << vw * vh / 1e3 / per << ","
            << err.relativeRmse() << "," << err.psnr() << "\n";
      }
    }
  }
  csv.close();
  std::printf(
      "Equal texels stored: bilinear, no duplication, no supersampling, exact math "
      "(%zu views of %s, %dx%d)\n",
      views.size(), a.viewpoint.c_str(), vw, vh);
  std::printf("%-11s %10s %10s %9s %12s\n", "layout", "texels", "rel_rmse", "psnr_db",
              "vs latlong");
  for (double budget : budgets) {
    double ll = 0;
    for (const auto& b : equalTexels)
      if (b.layout == "latlong" && std::abs(std::log(b.texels / budget)) < 0.1) ll = b.rel;
    for (const auto& b : equalTexels)
      if (std::abs(std::log(b.texels / budget)) < 0.1)
        std::printf("%-11s %10.0f %10.5f %9.2f %+11.1f%%\n", b.layout.c_str(), b.texels, b.rel,
                    b.psnr, ll > 0 ? 100.0 * (b.rel / ll - 1.0) : 0.0);
  }
  std::printf("\nWrote %s/table2.csv and %s (%.0f s)\n", a.out.c_str(), csvPath.c_str(), elapsed());
  if (!a.noPlot) {
    const std::string script = findPlotScript();
    if (script.empty()) {
      std::fprintf(stderr, "occ bench: note: tools/plot_trade.py not found, no plot\n");
    } else {
      const std::vector<std::string> argv{"/usr/bin/python3", script, csvPath,
                                          a.out + "/trade.png"};
      if (runProgram(argv) != 0)
        std::fprintf(stderr, "occ bench: note: the plot failed: %s %s %s %s\n", argv[0].c_str(),
                     argv[1].c_str(), argv[2].c_str(), argv[3].c_str());
      else
        std::printf("Wrote %s/trade.png\n", a.out.c_str());
    }
  }
  return 0;
}

}  // namespace
