// occ stats: the paper's Table 1 (solid angle per texel) for every layout, and Fig. 11 heatmaps.
#include "engine/diag/format.hpp"
#include "engine/geometry/stats.hpp"
#include "src/cli.hpp"
#include "src/cli_picture.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

namespace {

int run(double delta, bool csv, bool exact, const std::string& heatmapDir);

occ::cli::Register reg{{"stats", "Print the paper's Table 1 (solid angle per texel) for every layout",
                        [](CLI::App& app) {
                          auto delta = std::make_shared<double>(0.01);
                          auto csv = std::make_shared<bool>(false);
                          auto exact = std::make_shared<bool>(false);
                          auto heat = std::make_shared<std::string>();
                          app.add_option("--delta", *delta,
                                         "Angular texel size at the equator, radians")
                              ->check(CLI::Range(1e-4, 0.5))
                              ->capture_default_str();
                          app.add_flag("--csv", *csv,
                                       "Rows as CSV: map,samples,total,min,max,avg,dev,covered,"
                                       "texels,used_fraction");
                          app.add_flag("--exact", *exact,
                                       "Exact per-texel integrals where a closed form exists "
                                       "(the paper uses the centre rule)");
                          app.add_option("--heatmap", *heat,
                                         "Write one PNG per layout of the solid angle per texel "
                                         "into this folder (the paper's Fig. 11)");
                          return [=] { return run(*delta, *csv, *exact, *heat); };
                        }}};

// Fig. 11: solid angle per texel in one spectrum colour table shared by every layout, so that
// the pictures compare at a glance; unused texels light grey, the guard band dark grey.
void writeHeatmaps(double delta, const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw occ::cli::Failure(dir + ": cannot create folder (" + ec.message() + ")");
  double lo = 1e300, hi = 0;
  std::vector<std::pair<occ::Layout, std::vector<float>>> images;
  for (occ::LayoutKind k : occ::kAllLayouts) {
    occ::Layout l = occ::Layout::fromDelta(k, delta);
    auto img = occ::solidAngleImage(l);
    for (float v : img)
      if (!std::isnan(v)) lo = std::min(lo, double(v)), hi = std::max(hi, double(v));
    images.emplace_back(l, std::move(img));
  }
  for (const auto& [layout, img] : images) {
    const int scale = std::max(1, 640 / layout.width());
    const int w = layout.width() * scale, h = layout.height() * scale;
    const int legendH = 70, W = std::max(w, 420) + 20;
    occ::cli::Canvas c(W, h + legendH + 30);
    c.text(10, 8,
           std::string(layout.name()) + ": solid angle per texel (sr), delta " +
               occ::formatNumber(delta),
           {0, 0, 0}, 2);
    for (int j = 0; j < h; ++j)
      for (int i = 0; i < w; ++i) {
        const int ti = i / scale, tj = j / scale;
        const float v = img[std::size_t(tj) * layout.width() + ti];
        occ::cli::Rgb8 col = !std::isnan(v) ? occ::cli::spectrum((v - lo) / (hi - lo))
                             : layout.inGuard(ti, tj) ? occ::cli::Rgb8{90, 90, 90}
                                                      : occ::cli::Rgb8{220, 220, 220};
        c.set(10 + i, 30 + j, col);
      }
    // Legend: the shared colour bar with its range.
    const int by = 30 + h + 12, bw = 400;
    for (int i = 0; i < bw; ++i) c.fillRect(10 + i, by, 1, 16, occ::cli::spectrum(double(i) / (bw - 1)));
    c.frame(10, by, bw, 16, {0, 0, 0});
    const std::string low = occ::formatFixed(lo, 6), mid = occ::formatFixed(0.5 * (lo + hi), 6),
                      high = occ::formatFixed(hi, 6);
    c.text(10, by + 22, low, {0, 0, 0});
    c.text(10 + bw / 2 - occ::cli::Canvas::textWidth(mid) / 2, by + 22, mid, {0, 0, 0});
    c.text(10 + bw - occ::cli::Canvas::textWidth(high), by + 22, high, {0, 0, 0});
    c.text(10, by + 36, "grey: outside the used region; dark: guard band", {60, 60, 60});
    const std::string path = (fs::path(dir) / (std::string(layout.name()) + ".png")).string();
    c.writePng(path);
    std::fprintf(stderr, "wrote %s\n", path.c_str());
  }
}

int run(double delta, bool csv, bool exact, const std::string& heatmapDir) {
  auto rows = occ::table1(delta);
  if (exact) {
    for (auto& r : rows)
      if (auto k = occ::parseLayoutKind(r.map))
        r = occ::solidAngleStats(occ::Layout::fromDelta(*k, delta), true);
  }
  if (csv) {
    std::printf("map,samples,total,min,max,avg,dev,covered,texels,used_fraction\n");
    for (const auto& r : rows)
      std::printf("%s,%lld,%.6f,%.6f,%.6f,%.6f,%.6f,%.4f,%lld,%.6f\n", r.map.c_str(),
                  (long long)r.samples, r.total, r.min, r.max, r.avg, r.dev, r.covered,
                  (long long)r.texels, r.usedFraction);
  } else {
    std::printf("Solid angle per texel (the paper's Table 1), delta = %g rad, %s rule\n", delta,
                exact ? "exact-integral" : "centre");
    std::printf("%-11s %8s %10s %9s %9s %9s %9s %8s %8s %6s\n", "map", "samples", "total", "min",
                "max", "avg", "dev", "covered", "texels", "used");
    for (const auto& r : rows)
      std::printf("%-11s %8lld %10.6f %9.6f %9.6f %9.6f %9.6f %7.2f%% %8lld %5.1f%%\n",
                  r.map.c_str(), (long long)r.samples, r.total, r.min, r.max, r.avg, r.dev,
                  r.covered, (long long)r.texels, 100.0 * r.usedFraction);
    std::printf(
        "\nSamples count used texels only (never the guard band); texels counts all stored.\n"
        "The paper prints 239756 samples for cube and 159764 for OCC: ours are 0.1 %% and "
        "0.04 %% higher.\nThe paper does not say which texels it dropped (no texel centre lies "
        "on the seam at delta = 0.01),\nso we report our counts rather than adjust them. Its "
        "totals (cube 12.573205 > 4 pi) differ by up to 0.007.\n");
  }
  if (!heatmapDir.empty()) writeHeatmaps(delta, heatmapDir);
  return 0;
}

}  // namespace
