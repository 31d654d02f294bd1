// occ bench-convert: how fast panoramas become maps. A panorama is resampled (untimed) to an
// equirect of the benchmark's size, float, then converted to each layout at its own resolution
// several times in this process; every conversion's time is split as convert() reports it
// (allocate the output, prepare the source's polar levels, resample).
#include "engine/maps/convert.hpp"
#include "engine/render/measure.hpp"
#include "src/cli.hpp"

#include <tbb/global_control.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

struct Args {
  std::string panorama = "tours/outdoors/source/courtyard.exr";
  int size = 8192;
  int runs = 7;
  int threads = 0;
  std::vector<std::string> layouts{"cross", "cross-ea", "clover", "octahedral", "cube"};
  std::string csv;
  double target = 50.0;
  std::string filter = occ::resampleFilterName(occ::kDefaultResampleFilter);
};

int run(const Args& a);

occ::cli::Register reg{
    {"bench-convert",
     "Conversion speed: a panorama, as a float equirect of --size, converted to each layout",
     [](CLI::App& app) {
       auto a = std::make_shared<Args>();
       app.add_option("PANORAMA", a->panorama,
                      "Equirectangular panorama (any format occ convert reads); tools/setup.sh "
                      "fetches the default")
           ->capture_default_str();
       app.add_option("--size", a->size, "Width of the equirect converted (height: half of it)")
           ->capture_default_str()
           ->check(CLI::Range(64, 32768));
       app.add_option("--runs", a->runs, "Conversions per layout")
           ->capture_default_str()
           ->check(CLI::Range(1, 1000));
       app.add_option("--threads", a->threads, "Threads (0 = all cores)")
           ->capture_default_str()
           ->check(CLI::Range(0, 1024));
       app.add_option("--layouts", a->layouts,
                      "Layouts to convert to (cross, cross-ea, clover, octahedral, cube, latlong)")
           ->delimiter(',')
           ->capture_default_str();
       app.add_option("--filter", a->filter, "Resampling filter (occ convert --filter)")
           ->check(CLI::IsMember({"box", "catmull-rom"}))
           ->capture_default_str();
       app.add_option("--csv", a->csv, "Also write every run to this CSV file");
       app.add_option("--target", a->target, "Mtexels/s the first layout is compared with")
           ->capture_default_str()
           ->check(CLI::Range(0.0, 1e6));
       return [a] { return run(*a); };
     }}};

using occ::median;

int run(const Args& a) {
  using occ::cli::Failure;
  std::vector<occ::LayoutKind> kinds;
  for (const std::string& name : a.layouts) {
    const auto k = occ::parseLayoutKind(name);
    if (!k) throw Failure("unknown layout '" + name + "' (cross, cross-ea, clover, octahedral, cube, latlong)");
    kinds.push_back(*k);
  }
  if (kinds.empty()) throw Failure("--layouts: give at least one layout");
  occ::cli::requireReadableFile(a.panorama);
  std::optional<tbb::global_control> limit;
  if (a.threads > 0) limit.emplace(tbb::global_control::max_allowed_parallelism, a.threads);
  const int threads = a.threads > 0 ? a.threads : int(std::thread::hardware_concurrency());

  std::ofstream csv;
  if (!a.csv.empty()) {
    csv.open(a.csv);
    if (!csv) throw Failure(a.csv + ": cannot be written");
    csv << "layout,width,height,texels,run,allocate_s,prepare_s,resample_s,total_s\n";
  }

  const occ::EnvMap pano = occ::loadPanoramaOrMap(a.panorama);
  if (pano.layout.kind() != occ::LayoutKind::LatLong)
    throw Failure(a.panorama + ": is an OCC map (" + std::string(pano.layout.name()) + "); give an equirectangular panorama");
  // The benchmark's input: the panorama at --size (our own separable resampler; untimed).
  const occ::EnvMap input =
      pano.width() == a.size ? pano : occ::convert(pano, occ::Layout::fromWidth(occ::LayoutKind::LatLong, a.size, 0));
  std::printf("input: %s resampled to %d x %d float (%.0f MB), %d threads, %d runs per layout\n",
              a.panorama.c_str(), input.width(), input.height(), double(input.rgb.size()) * 4e-6, threads, a.runs);
  std::printf("%-10s %8s | %-21s | %-51s | %s\n", "", "output", "first run",
              ("median of " + std::to_string(a.runs) + " runs (the first included)").c_str(), "resample");
  std::printf("%-10s %8s | %9s %11s | %8s %8s %8s %8s %14s | %11s\n", "layout", "Mtexels", "total", "", "allocate",
              "prepare", "resample", "total", "", "only");
  std::fflush(stdout);

  double firstTargetTotal = 0, firstTargetResample = 0, firstTargetFirst = 0;
  for (std::size_t li = 0; li < kinds.size(); ++li) {
    const occ::Layout dst = occ::Layout::fromDelta(kinds[li], occ::defaultDelta(input), occ::defaultGuard(kinds[li]));
    const double mt = double(dst.texelCount()) * 1e-6;
    std::vector<double> alloc, prep, res, tot;
    for (int r = 0; r < a.runs; ++r) {
      occ::ConvertTiming t;
      { const occ::EnvMap out = occ::convert(input, dst, {}, &t, *occ::parseResampleFilter(a.filter)); }
      alloc.push_back(t.allocate), prep.push_back(t.prepare), res.push_back(t.resample), tot.push_back(t.total());
      if (csv)
        csv << dst.name() << ',' << dst.width() << ',' << dst.height() << ',' << dst.texelCount() << ',' << r + 1 << ','
            << t.allocate << ',' << t.prepare << ',' << t.resample << ',' << t.total() << '\n';
    }
    const double mTot = median(tot), mRes = median(res);
    std::printf("%-10s %8.1f | %7.3f s %6.1f Mt/s | %6.3f s %6.3f s %6.3f s %6.3f s %9.1f Mt/s | %6.1f Mt/s\n",
                std::string(dst.name()).c_str(), mt, tot[0], mt / tot[0], median(alloc), median(prep), mRes, mTot,
                mt / mTot, mt / mRes);
    std::fflush(stdout);
    if (li == 0) firstTargetTotal = mt / mTot, firstTargetResample = mt / mRes, firstTargetFirst = mt / tot[0];
  }
  std::printf("target %.0f Mtexels/s (%s): median whole conversion %.1f (%s), resample only %.1f (%s), first run %.1f\n",
              a.target, a.layouts.front().c_str(), firstTargetTotal, firstTargetTotal >= a.target ? "met" : "NOT met",
              firstTargetResample, firstTargetResample >= a.target ? "met" : "NOT met", firstTargetFirst);
  std::printf("(allocate is the output's fresh pages: on a virtual machine that hands memory back to its host, "
              "a process's first touch of new memory can cost more than the resampling)\n");
  return 0;
}

}  // namespace
