// occ view TOUR|MAP: the interactive walkthrough window (src/viewer/window.hpp). Compiled into the
// occ command from src/viewer/, so that nothing else in src/ touches GLFW or OpenGL.
#include "src/cli.hpp"
#include "src/viewer/input.hpp"
#include "src/cli_memory.hpp"
#include "src/viewer/tour_source.hpp"
#include "src/viewer/window.hpp"

#include "engine/io/path.hpp"
#include "engine/play/script.hpp"
#include "engine/tour/build.hpp"

#include <filesystem>
#include <iostream>
#include <memory>
#include <vector>

namespace {

struct Args {
  std::string input, node, size = "1280x800", script, screenshot, quality = "accurate", out;
  std::string renderer = "auto";
  int gpuMemoryMib = 1024;
  bool sizeGiven = false, qualityGiven = false;
  int frames = 0;
  std::int64_t memoryMib = occ::kDefaultCacheBytes >> 20;
  double exposure = 0.0;
  bool noHud = false, noLive = false, bench = false;
  // --edit, --autorotate [SPEED]
  bool edit = false;
  std::vector<double> autorotate;
  bool autorotateGiven = false;
};

// --size WxH: occ::cli::parseSize (src/cli.hpp); windows up to 16384 a side.
bool parseSize(const std::string& s, int& w, int& h) { return occ::cli::parseSize(s, w, h, 16384); }

int run(const Args& a) {
  occ::viewer::ViewerOptions o;
  parseSize(a.size, o.width, o.height);
  o.hud = !a.noHud;
  o.frames = a.frames;
  o.screenshot = a.screenshot;
  o.restQuality = a.quality;
  o.live = !a.noLive;
  o.exposureEv = a.exposure;
  o.bench = a.bench;
  o.renderer = a.renderer;
  o.gpuMemoryBytes = std::int64_t(a.gpuMemoryMib) << 20;
  o.memoryBytes = a.memoryMib << 20;

  std::string input = a.input;
  occ::ScriptLoad script;
  if (!a.script.empty()) {
    occ::cli::requireReadableFile(a.script);
    script = occ::loadScript(a.script);
    for (const auto& d : script.diagnostics)
      if (d.severity == occ::Severity::Warning || !script.ok()) std::cerr << d.str() << "\n";
    if (!script.ok()) return 2;
    const occ::Script& s = script.script;
    if (input.empty()) input = s.tour;
    if (!occ::samePath(input, s.tour)) {
      std::cerr << "occ view: " << a.input << ": the script " << a.script << " plays "
                << s.tourAsWritten << "\n";
      return 2;
    }
    // The script's clicks are pixels of its own size, so the window takes that size.
    if (a.sizeGiven && (o.width != s.width || o.height != s.height)) {
      std::cerr << "occ view: --size " << a.size << " differs from the script's size "
                << s.width << "x" << s.height << "\n";
      return 2;
    }
    o.width = s.width, o.height = s.height;
    if (!a.qualityGiven) o.restQuality = s.quality;
    o.script = &s;
    o.play.outDir = a.out;
    if (a.qualityGiven) o.play.quality = a.quality;
  }
  if (input.empty()) {
    std::cerr << "occ view: TOUR is required (or a --script naming its tour)\n";
    return 2;
  }
  occ::cli::requireReadableFile(input);
  if (a.autorotateGiven)
    o.autorotate = a.autorotate.empty() ? occ::viewer::kDefaultAutorotateSpeed : a.autorotate[0];
  // --edit: the tour file's editor; the window walks its tour (started at --node).
  const std::string ext = occ::lowerExtension(input);
  if (a.edit && ext != ".yaml" && ext != ".yml") {
    std::cerr << "occ view: --edit edits a tour file (.yaml), not a map: " << input << "\n";
    return 2;
  }
  auto tour = std::make_shared<const occ::Tour>(occ::viewer::openTourOrMap(input, a.node));
  std::unique_ptr<occ::TourEditor> editor;
  if (a.edit) {
    editor = std::make_unique<occ::TourEditor>(input);
    o.editor = editor.get();
  }
  for (const auto& d : occ::builtMapDiagnostics(*tour, occ::Severity::Warning)) std::cerr << d.str() << "\n";
  try {
    return occ::viewer::runViewer(tour, o);
  } catch (const occ::viewer::NoDisplay& e) {
    throw occ::cli::Failure(e.what());
  }
}

occ::cli::Register reg{
    {"view", "Walk through a tour (or look around one map) in a window",
     [](CLI::App& app) {
       auto a = std::make_shared<Args>();
       app.add_option("TOUR", a->input,
                      "A tour file (.yaml) or one OCC map file (with --script: the script's "
                      "tour when left out)");
       auto node =
           app.add_option("--node", a->node, "Start at this node (default: the tour's start)");
       auto size = app.add_option("--size", a->size, "Window size WxH (with --script: its size)")
           ->capture_default_str()
           ->check([](const std::string& s) {
             int w, h;
             return parseSize(s, w, h) ? std::string()
                                       : "size '" + s + "' is not WxH (1..16384 each)";
           });
       app.add_option("--script", a->script,
                      "Drive the window with a playback script (the format of occ play: "
                      "docs/script-format.md), one playback frame a window frame")
           ->excludes(node);
       app.add_option("--out", a->out,
                      "With --script: folder for its snapshots (default: beside the script)");
       app.add_option("--frames", a->frames,
                      "Show this many frames, stepping time by 1/30 s each, then quit")
           ->check(CLI::Range(1, 1000000));
       app.add_option("--screenshot", a->screenshot,
                      "With --frames: save the last frame as shown to this PNG")
           ->needs("--frames");
       app.add_flag("--no-hud", a->noHud, "Hide the HUD and the hotspot markers (H toggles)");
       auto quality = app.add_option("--quality", a->quality,
                      "Quality of the frames at rest: fast, balanced or accurate (while the "
                      "view moves: fast; with --script: the script's unless given)")
           ->capture_default_str()
           ->check(CLI::IsMember({"fast", "balanced", "accurate"}));
       app.add_flag("--no-live", a->noLive,
                    "Render every frame at --quality, moving or not (Q toggles)");
       app.add_option("--exposure", a->exposure, "Exposure, EV, on top of each node's own")
           ->capture_default_str();
       occ::cli::addMemoryOption(app, a->memoryMib);
       app.add_flag("--bench", a->bench,
                    "Measure fps and input-to-frame latency (synthetic drags through the input "
                    "code path), print one JSON line and quit");
       app.add_option("--renderer", a->renderer,
                      "Who draws the panorama: cpu (the ray caster), gpu (a fragment shader on "
                      "the map's textures) or auto (gpu on a hardware OpenGL renderer, cpu on a "
                      "software one such as llvmpipe)")
           ->capture_default_str()
           ->check(CLI::IsMember({"auto", "cpu", "gpu"}));
       app.add_option("--gpu-memory", a->gpuMemoryMib,
                      "MiB of the GPU renderer's tile atlas (the rest of a map streams "
                      "through it)")
           ->capture_default_str()
           ->check(CLI::Range(16, 1 << 20));
       auto edit = app.add_flag("--edit", a->edit,
                                "Edit the tour in the window: place, move and delete hotspots, set "
                                "start views and north, undo, save with Ctrl+S (docs/viewer.md)");
       edit->excludes("--script")->excludes("--bench");
       auto autorotate =
           app.add_option("--autorotate", a->autorotate,
                          "Turn the view by itself when idle, SPEED degrees a second (default 5; "
                          "0: never) for every node, instead of the tour's own autorotate "
                          "(without SPEED: give it after TOUR)")
               ->expected(0, 1)
               ->check(CLI::Range(-360.0, 360.0));
       return [a, size, quality, autorotate] {
         a->sizeGiven = size->count() > 0;
         a->qualityGiven = quality->count() > 0;
         a->autorotateGiven = autorotate->count() > 0;
         return run(*a);
       };
     }}};

}  // namespace
