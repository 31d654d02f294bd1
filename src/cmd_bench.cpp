// occ bench: the paper's Table 2 (render time per frame) for this machine, and the speed/accuracy
// trade of every rendering mode on the synthetic house against its exact radiance, with a plain
// latlong ray caster (implemented here only, as the baseline) in the same run.
#include "engine/render/raycaster.hpp"
#include "engine/render/tonemap.hpp"
#include "engine/scene/scene.hpp"
#include "src/cli.hpp"
#include "src/median.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

namespace {

namespace fs = std::filesystem;

struct Args {
  bool quick = false, noPlot = false;
  std::string out = "bench-out", scene = "tours/house/scene.yaml", viewpoint = "hall";
  int threads = 0, frames = 0;
};

int run(const Args& a);

occ::cli::Register reg{
    {"bench",
     "Table 2 (ms per frame) for this machine and the speed/accuracy trade of every mode",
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
       return [a] { return run(*a); };
     }}};

using Clock = std::chrono::steady_clock;

using occ::cli::median;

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

// ---- The baseline: a plain latlong bilinear ray caster ------------------------------------
// Straightforward scalar code, as one would write it first: per pixel a ray, std::atan2 for
// longitude and latitude, bilinear on the float RGB equirect (guard 0: columns wrap by modulo,
// rows clamp), rows over oneTBB with the same threads as the OCC caster. No SIMD, no tables.
struct PlainLatLong {
  int W = 0, H = 0;
  std::vector<float> rgb;  // W x H x 3, Hugin's convention (occ-geometry.md)

  void render(const occ::Camera& cam, occ::Frame& out, tbb::task_arena& arena) const {
    const occ::ViewBasis b = occ::cameraBasis(cam);
    const occ::Vec2d e = occ::imagePlaneHalfExtent(cam, out.width, out.height);
    const int w = out.width, h = out.height;
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& r) {
        for (int y = r.begin(); y < r.end(); ++y) {
          const float sy = float((1.0 - 2.0 * (y + 0.5) / h) * e.y);
          for (int x = 0; x < w; ++x) {
            const float sx = float((2.0 * (x + 0.5) / w - 1.0) * e.x);
            const float dx = float(b.forward.x) + sx * float(b.right.x) + sy * float(b.up.x);
            const float dy = float(b.forward.y) + sx * float(b.right.y) + sy * float(b.up.y);
            const float dz = float(b.forward.z) + sx * float(b.right.z) + sy * float(b.up.z);
            const float lambda = std::atan2(dx, -dz);
            const float phi = std::atan2(dy, std::sqrt(dx * dx + dz * dz));
            const float u = (lambda * float(1.0 / occ::kTwoPi) + 0.5f) * W - 0.5f;
            const float v = (0.5f - phi * float(1.0 / occ::kPi)) * H - 0.5f;
            const float fu = std::floor(u), fv = std::floor(v);
            const float tx = u - fu, ty = v - fv;
            int i0 = int(fu) % W;
            if (i0 < 0) i0 += W;
            const int i1 = (i0 + 1) % W;
            const int j0 = std::clamp(int(fv), 0, H - 1), j1 = std::clamp(int(fv) + 1, 0, H - 1);
            const float* p00 = &rgb[(std::size_t(j0) * W + i0) * 3];
            const float* p10 = &rgb[(std::size_t(j0) * W + i1) * 3];
            const float* p01 = &rgb[(std::size_t(j1) * W + i0) * 3];
            const float* p11 = &rgb[(std::size_t(j1) * W + i1) * 3];
            float* o = &out.rgb[(std::size_t(y) * w + x) * 3];
            for (int c = 0; c < 3; ++c)
              o[c] = (1 - ty) * ((1 - tx) * p00[c] + tx * p10[c]) +
                     ty * ((1 - tx) * p01[c] + tx * p11[c]);
          }
        }
      });
    });
  }
};

PlainLatLong plainFrom(const occ::EnvMap& m) {
  // m: a latlong map of any guard; the baseline keeps the file form (guard 0).
  PlainLatLong p;
  const int g = m.layout.guard();
  p.W = m.width() - 2 * g, p.H = m.height() - 2 * g;
  p.rgb.resize(std::size_t(p.W) * p.H * 3);
  for (int j = 0; j < p.H; ++j)
    std::copy_n(m.texel(g, g + j), std::size_t(p.W) * 3, &p.rgb[std::size_t(j) * p.W * 3]);
  return p;
}

// A map of another layout with every texel taken from the source texel its direction falls in
// (for Table 2's timing maps: the content matters to the time only through cache behaviour).
occ::EnvMap nearestResample(const occ::EnvMap& src, const occ::Layout& dst) {
  occ::EnvMap out = occ::EnvMap::allocate(dst);
  tbb::parallel_for(0, dst.height(), [&](int j) {
    for (int i = 0; i < dst.width(); ++i) {
      const occ::Vec2d p = src.layout.toPixel(dst.texelDirection(i, j));
      const int si = std::clamp(int(p.x), 0, src.width() - 1);
      const int sj = std::clamp(int(p.y), 0, src.height() - 1);
      std::copy_n(src.texel(si, sj), 3, out.texel(i, j));
    }
  });
  return out;
}

// ---- Ground truth and errors ----------------------------------------------------------------

struct View {
  occ::Camera cam;
  int w, h;
  occ::Frame truth;  // exact radiance averaged over a 4 x 4 stratified grid per pixel
  std::vector<std::uint8_t> truth8;
};

void groundTruth(const occ::Scene& scene, const occ::Vec3d& origin, View& v,
                 tbb::task_arena& arena) {
  v.truth.width = v.w, v.truth.height = v.h;
  v.truth.rgb.assign(std::size_t(v.w) * v.h * 3, 0.0f);
  const occ::Camera cam = occ::applyLimits(v.cam, occ::hardLimits());
  arena.execute([&] {
    tbb::parallel_for(0, v.h, [&](int y) {
      for (int x = 0; x < v.w; ++x) {
        double s[3] = {0, 0, 0};
        for (int q = 0; q < 16; ++q) {
          const occ::Vec3d d = occ::pixelRay(cam, v.w, v.h, x + ((q & 3) + 0.5) / 4.0,
                                             y + ((q >> 2) + 0.5) / 4.0);
          const glm::vec3 L = occ::radiance(scene, origin, d);
          for (int c = 0; c < 3; ++c) s[c] += L[c];
        }
        for (int c = 0; c < 3; ++c) v.truth.rgb[(std::size_t(y) * v.w + x) * 3 + c] =
            float(s[c] / 16.0);
      }
    });
  });
  occ::toneMapToSrgb8(v.truth, 0.0, occ::kDefaultToneMap, v.truth8);
}

struct Errors {
  double sq = 0, ref = 0, sq8 = 0;
  std::size_t n8 = 0;
  void add(const View& v, const occ::Frame& f) {
    for (std::size_t k = 0; k < f.rgb.size(); ++k) {
      const double d = double(f.rgb[k]) - v.truth.rgb[k];
      sq += d * d;
      ref += double(v.truth.rgb[k]) * v.truth.rgb[k];
    }
    std::vector<std::uint8_t> img;
    occ::toneMapToSrgb8(f, 0.0, occ::kDefaultToneMap, img);
    for (std::size_t k = 0; k < img.size(); ++k) {
      const double d = double(img[k]) - v.truth8[k];
      sq8 += d * d;
    }
    n8 += img.size();
  }
  double relRmse() const { return std::sqrt(sq / std::max(ref, 1e-300)); }
  double psnr() const {
    const double mse = sq8 / std::max<std::size_t>(n8, 1);
    return mse > 0 ? 10.0 * std::log10(255.0 * 255.0 / mse) : 99.0;
  }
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
  for (const fs::path& p : {fs::path("tools/plot_trade.py"),
                           fs::path(exeDir()) / ".." / "tools" / "plot_trade.py",
                           fs::path(exeDir()) / ".." / ".." / "tools" / "plot_trade.py"}) {
    std::error_code ec;
    if (fs::exists(p, ec)) return p.string();
  }
  return "";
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

  // ---- Table 2 ----
  const double delta2048 = occ::kTwoPi / 2048;
  std::fprintf(stderr, "occ bench: rendering the %s map (cross, width 2048) ...\n",
               a.viewpoint.c_str());
  occ::EnvMap crossMap;
  arena.execute([&] {
    crossMap = occ::renderMap(scene, origin,
                              occ::Layout::fromDelta(occ::LayoutKind::Cross, delta2048,
                                                     occ::kRenderGuard),
                              1);
  });
  const occ::LayoutKind t2Layouts[] = {occ::LayoutKind::Cross,  occ::LayoutKind::Octahedral,
                                       occ::LayoutKind::LatLong, occ::LayoutKind::Clover,
                                       occ::LayoutKind::CrossEA, occ::LayoutKind::Cube};
  std::vector<std::shared_ptr<const occ::RenderMap>> t2Maps;
  PlainLatLong plain;
  for (auto k : t2Layouts) {
    occ::EnvMap m = k == occ::LayoutKind::Cross
                        ? crossMap
                        : nearestResample(crossMap, occ::Layout::fromDelta(k, delta2048,
                                                                           occ::kRenderGuard));
    if (k == occ::LayoutKind::LatLong) plain = plainFrom(m);
    t2Maps.push_back(occ::RenderMap::prepare(std::move(m)));
  }
  const std::pair<int, int> sizes[] = {{1200, 800}, {800, 600}, {400, 200}};
  const char* types = "abcd";
  std::ofstream t2(a.out + "/table2.csv");
  t2 << "width,height,type,dup,sampling,layout,median_ms,mpix_per_s\n";
  std::printf("Table 2 on this machine: median ms per frame (%d threads, %d frames, maps at "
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
           << occ::samplingName(o.sampling) << "," << occ::layoutName(t2Layouts[li]) << ","
           << ms << "," << w * h / 1e3 / ms << "\n";
      }
      if (t == 3) {
        frame.width = w, frame.height = h;
        frame.rgb.resize(std::size_t(w) * h * 3);
        const double ms = timeMs(frames, [&] { plain.render(t2cam, frame, arena); });
        std::printf(" %10.3f", ms);
        t2 << w << "," << h << ",d,0,bilinear,plain-latlong," << ms << "," << w * h / 1e3 / ms
           << "\n";
      }
      std::printf("\n");
    }
  }
  std::printf("a: duplication, no interpolation; b: duplication, interpolation; c: no "
              "duplication, no interpolation;\nd: no duplication, interpolation (bilinear). "
              "plain-ll: the plain latlong baseline (scalar atan2, bilinear).\n\n");

  // ---- Targets (issue 4): measured in one run, as ratios ----
  {
    occ::RenderOptions o;
    o.threads = threads;
    frame.width = 1200, frame.height = 800;
    frame.rgb.resize(1200 * 800 * 3);
    const int n = std::max(frames, 10);
    const double occMs = timeMs(n, [&] { occ::renderFrame(*t2Maps[0], t2cam, o, frame); });
    const double plainMs = timeMs(n, [&] { plain.render(t2cam, frame, arena); });
    o.pixelDuplication = true;
    const double dupMs = timeMs(n, [&] { occ::renderFrame(*t2Maps[0], t2cam, o, frame); });
    std::printf("Targets at 1200x800, cross at delta 2 pi / 2048, bilinear, exact math, %d "
                "threads:\n  %.1f Mpix/s (%.3f ms; target >= 150)\n  %.2fx the plain latlong "
                "caster (%.3f ms; target >= 5)\n  pixel duplication %.2fx faster (%.3f ms; "
                "target >= 2.5)\n\n",
                threads, 0.96 / occMs * 1e3, occMs, plainMs / occMs, plainMs, occMs / dupMs,
                dupMs);
  }

  std::fflush(stdout);

  // ---- The trade ----
  std::vector<double> budgets = a.quick ? std::vector<double>{5e5}
                                        : std::vector<double>{5e5, 2e6, 8e6};
  const int vw = a.quick ? 240 : 400, vh = a.quick ? 160 : 300;
  std::vector<View> views = {{{0, 0, 90}, vw, vh, {}, {}},
                             {{120, 20, 90}, vw, vh, {}, {}},
                             {{-60, -20, 150}, vw, vh, {}, {}}};
  if (a.quick) views.pop_back();
  std::fprintf(stderr, "occ bench: ground truth for %zu views (%dx%d, 16 rays a pixel) ...\n",
               views.size(), vw, vh);
  for (View& v : views) groundTruth(scene, origin, v, arena);

  std::vector<occ::Sampling> samplings =
      a.quick ? std::vector<occ::Sampling>{occ::Sampling::Point, occ::Sampling::Bilinear,
                                           occ::Sampling::Bicubic}
              : std::vector<occ::Sampling>{occ::Sampling::Point, occ::Sampling::U,
                                           occ::Sampling::V, occ::Sampling::Bilinear,
                                           occ::Sampling::Bicubic};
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
      PlainLatLong pl;
      if (k == occ::LayoutKind::LatLong) pl = plainFrom(m);
      auto rm = occ::RenderMap::prepare(std::move(m));
      for (occ::Sampling s : samplings)
        for (bool dup : {false, true})
          for (int ss : sss)
            for (bool mip : mips)
              for (bool fast : {false, true}) {
                occ::RenderOptions o;
                o.sampling = s, o.pixelDuplication = dup, o.supersamples = ss;
                o.mipmap = mip, o.fastMath = fast, o.threads = threads;
                Errors err;
                std::vector<double> ms;
                for (View& v : views) {
                  frame.width = v.w, frame.height = v.h;
                  ms.push_back(timeMs(tradeFrames, [&] { occ::renderFrame(*rm, v.cam, o, frame); }));
                  err.add(v, frame);
                }
                double total = 0;
                for (double x : ms) total += x;
                const double per = total / double(ms.size());
                csv << occ::layoutName(k) << "," << stored << "," << delta << ","
                    << L.width() - 2 * occ::kRenderGuard << "," << occ::samplingName(s) << ","
                    << dup << "," << ss << "," << mip << "," << fast << "," << per << ","
                    << vw * vh / 1e3 / per << "," << err.relRmse() << "," << err.psnr() << "\n";
                if (s == occ::Sampling::Bilinear && !dup && ss == 1 && mip && !fast)
                  equalTexels.push_back(
                      {std::string(occ::layoutName(k)), double(stored), err.relRmse(), err.psnr()});
              }
      if (k == occ::LayoutKind::LatLong) {
        Errors err;
        std::vector<double> ms;
        for (View& v : views) {
          frame.width = v.w, frame.height = v.h;
          frame.rgb.resize(std::size_t(v.w) * v.h * 3);
          ms.push_back(timeMs(tradeFrames, [&] { pl.render(v.cam, frame, arena); }));
          err.add(v, frame);
        }
        double total = 0;
        for (double x : ms) total += x;
        const double per = total / double(ms.size());
        csv << "plain-latlong," << stored << "," << delta << "," << pl.W
            << ",bilinear,0,1,0,0," << per << "," << vw * vh / 1e3 / per << "," << err.relRmse()
            << "," << err.psnr() << "\n";
      }
    }
  }
  csv.close();
  std::printf("Equal texels stored: bilinear, no duplication, no supersampling, exact math "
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
  std::printf("\nWrote %s/table2.csv and %s (%.0f s)\n", a.out.c_str(), csvPath.c_str(),
              elapsed());
  if (!a.noPlot) {
    const std::string script = findPlotScript();
    if (script.empty()) {
      std::fprintf(stderr, "occ bench: note: tools/plot_trade.py not found, no plot\n");
    } else {
      const std::string cmd = "/usr/bin/python3 '" + script + "' '" + csvPath + "' '" + a.out +
                              "/trade.png'";
      if (std::system(cmd.c_str()) != 0)
        std::fprintf(stderr, "occ bench: note: the plot failed: %s\n", cmd.c_str());
      else
        std::printf("Wrote %s/trade.png\n", a.out.c_str());
    }
  }
  return 0;
}

}  // namespace
