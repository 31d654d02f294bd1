// occ play SCRIPT: walks a tour headlessly as a playback script says and checks what the viewer
// would see (docs/script-format.md). Exit 0 when every expectation holds, 1 when one fails or the
// tour or a map does not load, 2 for an invalid script or command line.
#include "engine/play/player.hpp"
#include "engine/tour/build.hpp"
#include "src/cli.hpp"
#include "src/cli_memory.hpp"
#include "src/cli_picture.hpp"
#include "src/cli_progress.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

namespace {

struct Options {
  std::string script, out, quality, contactSheet;
  int threads = 0, stream = -1;
  std::int64_t memoryMib = occ::kDefaultCacheBytes >> 20;
  bool quiet = false, updateGoldens = false;
};

int run(const Options& o);

occ::cli::Register reg{
    {"play", "Play a tour script headlessly: walk, snapshot, record and check expectations",
     [](CLI::App& app) {
       auto o = std::make_shared<Options>();
       app.add_option("script", o->script, "The playback script (YAML, docs/script-format.md)")
           ->required();
       app.add_option("--out", o->out,
                      "Folder for snapshots, recordings and difference images (default: beside "
                      "the script)");
       app.add_option("--quality", o->quality, "Override the script's quality")
           ->check(CLI::IsMember({"fast", "balanced", "accurate"}));
       app.add_option("--threads", o->threads, "Render threads (0 = all cores)")
           ->check(CLI::Range(0, 1024))
           ->capture_default_str();
       occ::cli::addMemoryOption(app, o->memoryMib);
       app.add_option("--stream", o->stream,
                      "Stream as the viewer does: frames never wait for tiles (what is missing is "
                      "drawn coarser) and at most N tile reads complete after each frame, in a "
                      "fixed order (reproducible); default: every frame waits for its tiles")
           ->check(CLI::Range(0, 1 << 20));
       app.add_option("--contact-sheet", o->contactSheet,
                      "Also write every snapshot laid out in one PNG");
       app.add_flag("--quiet,-q", o->quiet, "Print failures only");
       app.add_flag("--update-goldens", o->updateGoldens,
                    "Write each expect_image frame as its golden instead of comparing "
                    "(tools/update_goldens.sh)");
       return [o] { return run(*o); };
     }}};

// Every snapshot as a thumbnail (box-filtered down to at most 320 pixels wide) with its name,
// four to a row.
void writeContactSheet(const occ::Script& script, const std::vector<occ::SnapshotImage>& shots,
                       const std::string& path) {
  constexpr int kThumbW = 320, kGap = 10, kLabelH = 14, kTitleH = 26, kColumns = 4;
  int tw = kThumbW, th = kThumbW * 9 / 16;
  if (!shots.empty()) {
    tw = std::min(kThumbW, shots.front().width);
    th = std::max(1, shots.front().height * tw / shots.front().width);
  }
  const int cols = std::max(1, std::min<int>(kColumns, int(shots.size())));
  const int rows = std::max(1, (int(shots.size()) + cols - 1) / cols);
  const int W = std::max(kGap + cols * (tw + kGap), 420);
  const int H = kTitleH + rows * (th + kLabelH + kGap) + kGap;
  occ::cli::Canvas c(W, H, {32, 32, 32});
  std::string title = script.file + ": " + std::to_string(shots.size()) + " snapshot" +
                      (shots.size() == 1 ? "" : "s");
  c.text(kGap, 8, title, {235, 235, 235});
  if (shots.empty()) c.text(kGap, kTitleH + 4, "no snapshot steps in this script", {235, 235, 235});
  std::vector<std::uint8_t> thumb;
  for (size_t k = 0; k < shots.size(); ++k) {
    const auto& s = shots[k];
    const int x0 = kGap + int(k % cols) * (tw + kGap);
    const int y0 = kTitleH + int(k / cols) * (th + kLabelH + kGap);
    // Box filter: each thumbnail pixel averages the source pixels its footprint covers.
    thumb.assign(std::size_t(tw) * th * 3, 0);
    for (int y = 0; y < th; ++y) {
      const int sy0 = y * s.height / th, sy1 = std::max(sy0 + 1, (y + 1) * s.height / th);
      for (int x = 0; x < tw; ++x) {
        const int sx0 = x * s.width / tw, sx1 = std::max(sx0 + 1, (x + 1) * s.width / tw);
        unsigned sum[3] = {0, 0, 0}, n = 0;
        for (int sy = sy0; sy < std::min(sy1, s.height); ++sy)
          for (int sx = sx0; sx < std::min(sx1, s.width); ++sx, ++n)
            for (int ch = 0; ch < 3; ++ch)
              sum[ch] += s.rgb8[(std::size_t(sy) * s.width + sx) * 3 + ch];
        for (int ch = 0; ch < 3; ++ch)
          thumb[(std::size_t(y) * tw + x) * 3 + ch] = std::uint8_t(n ? sum[ch] / n : 0);
      }
    }
    c.blit(x0, y0, tw, th, thumb.data());
    std::string label = s.label;
    const int maxChars = tw / 6;
    if (int(label.size()) > maxChars) label = label.substr(0, std::max(0, maxChars - 3)) + "...";
    c.text(x0, y0 + th + 4, label, {235, 235, 235});
  }
  const auto parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(parent, ec);
  }
  c.writePng(path);
}

int run(const Options& o) {
  const occ::ScriptLoad load = occ::loadScript(o.script);
  for (const auto& d : load.diagnostics)
    if (d.severity == occ::Severity::Warning || !load.ok()) std::cerr << d.str() << "\n";
  if (!load.ok()) return 2;
  const occ::Script& script = load.script;

  std::unique_ptr<occ::Playback> playback;
  try {
    occ::PlaybackOptions pbo;
    pbo.memoryBytes = o.memoryMib << 20;
    pbo.streamTiles = o.stream;
    playback = occ::openPlayback(script, pbo);
  } catch (const occ::PlayError& e) {
    std::cerr << e.what() << "\n";
    return 1;
  }
  for (const auto& d : occ::builtMapDiagnostics(*playback->tour, occ::Severity::Warning))
    std::cerr << d.str() << "\n";
  occ::PlayOptions po;
  po.outDir = o.out;
  if (!o.quality.empty()) po.quality = o.quality;
  po.threads = o.threads;
  po.updateGoldens = o.updateGoldens;
  occ::Player player(script, *playback, po);

  const int n = int(script.steps.size());
  const int digits = int(std::to_string(n).size());
  int failed = 0, frames = 0;
  double renderSeconds = 0.0, renderCpu = 0.0;
  int recordFrames = 0;
  double recordSeconds = 0.0, tileWait = 0.0;
  std::int64_t tilesRead = 0;
  const auto t0 = std::chrono::steady_clock::now();
  while (!player.done()) {
    const occ::Step& step = script.steps[player.nextStep()];
    const bool isRecord = std::holds_alternative<occ::RecordStep>(step.action);
    const auto s0 = std::chrono::steady_clock::now();
    occ::StepResult r;
    if (isRecord) {
      occ::cli::ProgressBar bar("recording " + std::get<occ::RecordStep>(step.action).pattern,
                                occ::cli::stderrIsTerminal() && !o.quiet);
      r = player.runStep(bar.fn());
      bar.finish();
    } else {
      r = player.runStep();
    }
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - s0).count();
    frames += r.framesRendered;
    tilesRead += r.tilesRead;
    tileWait += r.tileWaitSeconds;
    for (const auto& w : r.warnings) std::cerr << "occ play: warning: " << w << "\n";
    renderSeconds += r.renderSeconds;
    renderCpu += r.renderCpuSeconds;
    if (isRecord) recordFrames += r.framesRendered, recordSeconds += secs;
    const std::string place = occ::stepPlace(script, step);
    if (!r.ok) {
      ++failed;
      std::cerr << place << ": error: " << step.name << ": " << r.message << "\n";
    } else if (!o.quiet) {
      char head[64];
      std::snprintf(head, sizeof head, "[%*d/%d] t=%6.2fs ", digits, r.index + 1, n, r.time);
      std::cout << head << place << " " << step.name << ": " << r.message << "\n";
    }
  }
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (player.nextStep() < n) {
    std::cerr << script.file << ": error: playback stopped after step " << player.nextStep()
              << " of " << n << "\n";
  }
  if (!o.contactSheet.empty()) {
    writeContactSheet(script, player.snapshots(), o.contactSheet);
    if (!o.quiet) std::cout << "contact sheet: " << o.contactSheet << "\n";
  }
  if (!o.quiet) {
    // The playback speed: frames over the time spent rendering them (map loads and file writes
    // left out), per wall-clock second and per CPU-second of all threads; then the recordings'
    // speed with their file writes.
    auto f = [](const char* fmt, auto... v) {
      char buf[160];
      std::snprintf(buf, sizeof buf, fmt, v...);
      return std::string(buf);
    };
    std::string line =
        script.file + ": " + std::to_string(n) + (n == 1 ? " step, " : " steps, ") +
        std::to_string(failed) + " failed; " +
        f("%d frame%s at %dx%d, quality %s", frames, frames == 1 ? "" : "s", script.width,
          script.height, o.quality.empty() ? script.quality.c_str() : o.quality.c_str());
    if (frames > 0 && renderSeconds > 0.0)
      line += f(": rendering %.1f frames/s (%.1f frames per CPU-second)", frames / renderSeconds,
                renderCpu > 0.0 ? frames / renderCpu : 0.0);
    if (recordFrames > 0 && recordSeconds > 0.0)
      line += f(", recording %.1f frames/s with file writes", recordFrames / recordSeconds);
    line += f("; %lld tiles read, %.3f s waiting for tiles", static_cast<long long>(tilesRead),
              tileWait);
    line += f("; %.2f s in all", total);
    std::cout << line << "\n";
  }
  return failed > 0 || player.nextStep() < n ? 1 : 0;
}

}  // namespace
