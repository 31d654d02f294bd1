// The viewer's window (window.hpp) as a class, split by concern over src/viewer/: window.cpp the
// GLFW lifetime, input and the loop; gl_frame.cpp the GL frame; hud.cpp the Dear ImGui HUD;
// rest_job.cpp the at-rest frame cast in the background; bench.cpp --bench. Internal to the
// viewer.
#pragma once

#include "engine/play/player.hpp"
#include "engine/render/raycaster.hpp"
#include "engine/render/tonemap.hpp"
#include "engine/tour/node_cache.hpp"
#include "engine/tour/session.hpp"
#include "src/viewer/edit_input.hpp"
#include "src/viewer/gpu_display.hpp"
#include "src/viewer/gpu_renderer.hpp"
#include "src/viewer/input.hpp"
#include "src/viewer/minimap.hpp"
#include "src/viewer/tour_source.hpp"
#include "src/viewer/window.hpp"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <future>
#include <memory>
#include <string>
#include <vector>

namespace occ::viewer {

// Seconds on a steady clock.
inline double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// "bilinear + dup + ss4": a quality as the HUD and --bench name it.
std::string qualityName(const RenderOptions& o);

class Viewer {
 public:
  Viewer(std::shared_ptr<const Tour> tour, const ViewerOptions& o)
      : tour_(std::move(tour)),
        opt_(o),
        tiles_(o.memoryBytes),
        cache_(*tour_, viewerCacheOptions(tiles_, o.memoryBytes)),
        session_(tour_, cache_, viewerSessionOptions(o.width, o.height, o.frames > 0)),
        input_(session_, InputConfig{}, makeQuality(o)),
        miniMap_(layoutMiniMap(*tour_)) {
    input_.setHudVisible(o.hud);
    if (o.script) player_ = std::make_unique<Player>(*o.script, session_, cache_, o.play);
    input_.setAutorotateSpeed(o.autorotate);
    if (o.editor) edit_ = std::make_unique<EditMode>(*o.editor, session_, input_);
  }
  ~Viewer() { shutdown(); }

  int run();

 private:
  static Quality makeQuality(const ViewerOptions& o) {
    Quality q;
    q.rest = qualityPreset(o.restQuality);
    q.moving = qualityPreset(o.movingQuality);
    q.live = o.live;
    q.exposureEv = o.exposureEv;
    return q;
  }
  // The GLFW lifetime, input and the loop (window.cpp).
  void open();
  void shutdown();
  void installCallbacks();
  void toggleFullscreen();
  void act(WindowAction a);
  double scale() const;  // framebuffer pixels per screen coordinate
  void frame(double dt);
  void idle();
  // The GL frame (gl_frame.cpp): the program showing the frame texture, the texture's upload
  // after tone mapping, the draw, reading the picture back.
  void initGl();
  void deleteGl();
  void upload();
  void draw();
  void readBack(std::vector<std::uint8_t>& rgb, int& w, int& h);
  void screenshot(const std::string& path);
  // The renderers (gpu_frame.cpp): the tone-mapping display pass for both, the GPU renderer
  // when it is in use, the one line the HUD shows about them.
  void initRenderer();
  // false: cast on the CPU instead; sharp: every tile at its level was in the atlas.
  bool castGpu(const FramePlan& plan, bool& mapMissing, bool& sharp, bool& settled);
  void dropGpu(const std::string& why);
  void drawRendererNote();
  std::unique_ptr<GpuDisplay> display_;
  std::unique_ptr<GpuRenderer> gpu_;
  bool shownGpu_ = false;  // the frame on screen is the GPU renderer's
  std::string rendererNote_;
  // The HUD (hud.cpp).
  void drawHud();
  void drawHotspots();
  void drawMiniMap();
  // --bench (bench.cpp).
  void bench();
  std::string benchColdTransition();  // bench_transition.cpp: its JSON keys
  // The bench's frame: frame(dt since `last`, which it advances), swap, glFinish (bench.cpp).
  void benchShow(double& last);
  SessionRenderInfo lastInfo_;  // of the last frame Session::render drew

  std::shared_ptr<const Tour> tour_;
  ViewerOptions opt_;
  TileCache tiles_;  // the process's one (before cache_, which closes its maps first)
  NodeCache cache_;
  Session session_;
  ViewerInput input_;
  MiniMap miniMap_;
  std::unique_ptr<Player> player_;
  int failedSteps_ = 0;

  // The full-quality frame of a view at rest, cast on a background thread so that input arriving
  // meanwhile is answered by the next fast frame instead of waiting for it (interactive runs only;
  // --frames casts it in line, so a run is reproducible).
  struct RestJob {
    bool active = false;
    std::future<void> done;
    Frame frame;
    TileUse use;
    bool sharp = false;  // the cast drew its view's level everywhere
    // Set when a frame is cast in line meanwhile (the view moved on): the cast stops at its next
    // band instead of holding the caster's threads, which the in-line frame would wait for.
    std::atomic<bool> cancel{false};
    ViewerInput::ViewKey key;
    FramePlan plan;
    double started = 0.0;
  };
  RestJob rest_;
  bool startRestJob(const FramePlan& plan);  // rest_job.cpp
  void collectRestJob();
  bool stoppedReported_ = false;

  GLFWwindow* window_ = nullptr;
  bool imgui_ = false;
  GLuint program_ = 0, vao_ = 0, texture_ = 0;
  int texW_ = 0, texH_ = 0;
  Frame frame_;
  std::vector<std::uint8_t> rgb8_;
  double shownExposure_ = std::nan("");
  bool frameDirty_ = false;

  // Window state for leaving fullscreen.
  int savedX_ = 0, savedY_ = 0, savedW_ = 0, savedH_ = 0;
  bool quit_ = false, shotWanted_ = false;
  std::string message_;  // bottom line of the HUD ("saved occ-view-....png")
  double messageUntil_ = 0.0;

  // HUD numbers.
  double fps_ = 0.0, lastRenderMs_ = 0.0, lastToneMs_ = 0.0,
         lastToneOnlyMs_ = 0.0;  // cast; tone map + upload
  bool lastAtRest_ = true;
  long framesShown_ = 0;
  long casts_ = 0;  // frames with new content (the HUD's fps counts these, not redraws)

  // occ view --edit (edit_hud.cpp): the edit mode, the tour it edits as walked (tour_ and
  // miniMap_ follow its revisions), the boxes' text.
  std::unique_ptr<EditMode> edit_;
  long editRevision_ = 0;
  EditMode::Box shownBox_ = EditMode::Box::None;
  char boxTitle_[256] = {}, boxText_[4096] = {};
  void syncEdits();
  void drawEditHud();
  void drawEditBoxes();
  void drawCompass();
};

}  // namespace occ::viewer
