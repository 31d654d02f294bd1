// occ build TOUR: converts the photos of a tour's `panorama:` nodes into their maps, those that
// are stale (engine/tour/build.hpp); --check, --dry-run and --jobs only look.
#include "engine/diag/suggest.hpp"
#include "engine/io/atomic_write.hpp"
#include "engine/tour/build.hpp"
#include "src/cli.hpp"
#include "src/cli_progress.hpp"

#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <mutex>
#include <thread>

#include <unistd.h>

namespace {

namespace fs = std::filesystem;

struct Options {
  std::string tour, jobs, node;
  bool force = false, dryRun = false, check = false;
  double maxMemoryGiB = 4;
  bool maxMemoryGiven = false;
  int parallel = 2;
};

int run(const Options& o);

occ::cli::Register reg{
    {"build",
     "Convert the photos of a tour's panorama: nodes into their maps, those that are stale",
     [](CLI::App& app) {
       auto o = std::make_shared<Options>();
       app.add_option("TOUR", o->tour, "The tour file (YAML, docs/tour-format.md)")->required();
       auto force = app.add_flag("--force", o->force, "Convert every panorama node, stale or not");
       auto dry =
           app.add_flag("--dry-run", o->dryRun, "List what would be converted, convert nothing");
       auto check =
           app.add_flag("--check", o->check,
                        "Convert nothing; list the stale maps; exit 0 when none is, 1 otherwise");
       auto jobs =
           app.add_option("--jobs", o->jobs,
                          "Convert nothing; write FILE with one shell command per stale node "
                          "(absolute paths, each writes its map atomically) for GNU parallel "
                          "or a job array")
               ->type_name("FILE");
       app.add_option("--node", o->node, "Build this node only (what each line of --jobs runs)")
           ->type_name("ID");
       auto mem = app.add_option("--max-memory", o->maxMemoryGiB,
                                 "Refuse a node whose photo and map need more, GiB")
                      ->check(CLI::Range(0.001, 1024.0))
                      ->capture_default_str();
       app.add_option("--parallel", o->parallel,
                      "Photos converted at once (each on all cores), as the memory budget allows")
           ->check(CLI::Range(1, 64))
           ->capture_default_str();
       check->excludes(dry, jobs, force);
       dry->excludes(jobs);
       app.footer(
           "Maps go to the cache folder beside the tour, .occ-cache/<tour>/<node>.exr, unless the "
           "node names a map:.\nA map is up to date when the stamp in its occ:source attribute "
           "matches the node (photos' paths,\nsizes and modification times, conversion options), "
           "however it was made.\nThe last line is 'N converted, M up to date'.\nExit status: 0 "
           "success, 1 a photo that cannot be converted (the others are) or --check\nfinding "
           "stale maps, 2 usage errors.");
       return [o, mem] {
         o->maxMemoryGiven = mem->count() > 0;
         return run(*o);
       };
     }}};

// This program's own path, for the job lines.
std::string selfPath() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("occ") : p.string();
}

std::string plural(int n, const char* word) {
  return std::to_string(n) + " " + word + (n == 1 ? "" : "s");
}

int run(const Options& o) {
  using occ::cli::Failure;
  occ::cli::requireReadableFile(o.tour);
  occ::TourLoadOptions lo;
  lo.checkMapFiles = false;  // building is what makes them
  const occ::TourLoad load = occ::loadTour(o.tour, lo);
  for (const auto& d : load.diagnostics) std::cerr << d.str() << "\n";
  if (!load.ok()) return 1;
  const occ::Tour& tour = load.tour;

  std::vector<occ::BuildItem> plan = occ::planBuild(tour, o.force);
  if (!o.node.empty()) {
    const int i = tour.find(o.node);
    if (i < 0) {
      std::vector<std::string> ids;
      for (const auto& n : tour.nodes) ids.push_back(n.id);
      const std::string near = occ::nearestWord(o.node, ids);
      std::cerr << "occ build: --node " << o.node << ": " << o.tour << " has no such node"
                << (near.empty() ? "" : " (did you mean '" + near + "'?)") << "\n";
      return 2;
    }
    if (!tour.nodes[i].panorama) {
      std::cerr << "occ build: --node " << o.node
                << ": the node has a map: and no panorama: to build\n";
      return 2;
    }
    std::erase_if(plan, [&](const occ::BuildItem& b) { return b.node != i; });
  }

  int upToDate = 0, toConvert = 0, gone = 0;
  for (const auto& b : plan) {
    if (b.status.state == occ::MapState::SourceMissing) {
      ++gone;
      std::cerr << "occ build: node '" << tour.nodes[b.node].id << "': " << b.status.reason << "\n";
    } else if (b.convert) {
      ++toConvert;
    } else {
      ++upToDate;
    }
  }

  if (o.check || o.dryRun) {
    for (const auto& b : plan)
      if (b.convert)
        std::printf("%s %s: %s\n", o.check ? "stale" : "would convert",
                    tour.nodes[b.node].id.c_str(),
                    b.status.upToDate() ? "forced" : b.status.reason.c_str());
    std::printf(o.check ? "%d stale, %d up to date%s\n" : "%d to convert, %d up to date%s\n",
                toConvert, upToDate,
                gone ? (", " + std::to_string(gone) + " without their photos").c_str() : "");
    return (o.check && toConvert > 0) || gone > 0 ? 1 : 0;
  }

  if (!o.jobs.empty()) {
    const std::string self = selfPath();
    std::string text;
    for (const auto& b : plan) {
      if (!b.convert) continue;
      const occ::TourNode& n = tour.nodes[b.node];
      std::error_code ec;
      fs::create_directories(fs::path(n.map).parent_path(), ec);  // the jobs may run at once
      text += occ::buildJobLine(self, o.tour, n,
                                o.maxMemoryGiven ? std::optional(o.maxMemoryGiB) : std::nullopt,
                                o.force) +
              "\n";
    }
    occ::writeFileAtomically(o.jobs, [&](const std::string& tmp) {
      std::ofstream out(tmp, std::ios::binary);
      out << text;
      if (!out.flush()) throw Failure(o.jobs + ": cannot write");
    });
    std::printf("wrote %s: %s, %d up to date\n", o.jobs.c_str(), plural(toConvert, "job").c_str(),
                upToDate);
    return gone > 0 ? 1 : 0;
  }

  // One bar for the whole build: each node's share is its photos' size in bytes.
  std::vector<double> weight(plan.size(), 0.0);
  double total = 0.0;
  for (std::size_t k = 0; k < plan.size(); ++k) {
    if (!plan[k].convert) continue;
    for (const auto& f : tour.nodes[plan[k].node].panorama->files) {
      std::error_code ec;
      const auto bytes = f.empty() ? 0 : fs::file_size(f, ec);
      if (!ec) weight[k] += double(bytes);
    }
    weight[k] = std::max(weight[k], 1.0);
    total += weight[k];
  }
  occ::cli::ProgressBar bar("build");
  const auto budget = std::int64_t(o.maxMemoryGiB * double(std::int64_t(1) << 30));
  // Up to o.parallel photos at once, within the memory budget: a photo's decoding (JPEG, PNG) and
  // parts of the writing run on one core, so a second photo keeps the other busy.
  std::vector<std::size_t> queue;
  std::vector<std::int64_t> need(plan.size(), 0);
  for (std::size_t k = 0; k < plan.size(); ++k)
    if (plan[k].convert)
      queue.push_back(k), need[k] = occ::buildMemoryEstimate(tour.nodes[plan[k].node]);
  std::vector<double> fraction(plan.size(), 0.0);
  std::vector<std::string> failures(plan.size());  // printed once the bar is gone
  std::mutex m;
  std::condition_variable cv;
  std::size_t next = 0;
  std::int64_t inUse = 0;
  int running = 0, converted = 0;
  auto progress = [&](std::size_t k, double f) {
    double sum = 0.0;
    {
      const std::lock_guard l(m);
      fraction[k] = f;
      for (std::size_t j = 0; j < plan.size(); ++j) sum += weight[j] * fraction[j];
    }
    bar.update(sum / total);
  };
  auto worker = [&] {
    for (;;) {
      std::size_t k;
      {
        std::unique_lock l(m);
        cv.wait(l, [&] {
          return next == queue.size() || running == 0 || inUse + need[queue[next]] <= budget;
        });
        if (next == queue.size()) return;
        k = queue[next++];
        inUse += need[k];
        ++running;
      }
      const occ::TourNode& n = tour.nodes[plan[k].node];
      try {
        const occ::BuildResult r =
            occ::buildNodeMap(n, budget, [&progress, k](double f) { progress(k, f); });
        char line[512];
        std::snprintf(line, sizeof line, "converted %s -> %s: %s, %d x %d texels, %s (%.1f s)\n",
                      n.id.c_str(), n.mapAsWritten.c_str(), std::string(r.layout.name()).c_str(),
                      r.layout.width(), r.layout.height(),
                      r.pixelType == occ::PixelType::Half ? "half" : "float", r.seconds);
        bar.print(line);
        const std::lock_guard l(m);
        ++converted;
      } catch (const std::exception& e) {
        const std::lock_guard l(m);
        failures[k] = "occ build: node '" + n.id + "': " + e.what();
      }
      {
        const std::lock_guard l(m);
        inUse -= need[k];
        --running;
      }
      cv.notify_all();
    }
  };
  {
    const occ::cli::QuietStderr quiet;  // libpng & co. would add their own lines to our one
    std::vector<std::thread> workers;
    for (int w = 0; w < std::min<int>(o.parallel, int(queue.size())); ++w)
      workers.emplace_back(worker);
    for (auto& w : workers) w.join();
  }
  bar.finish();
  int failed = gone;
  for (const auto& f : failures)
    if (!f.empty()) std::cerr << f << "\n", ++failed;
  std::printf("%d converted, %d up to date%s\n", converted, upToDate,
              failed ? (", " + std::to_string(failed) + " failed").c_str() : "");
  return failed > 0 ? 1 : 0;
}

}  // namespace
