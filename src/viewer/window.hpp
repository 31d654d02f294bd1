// The viewer's window: GLFW, OpenGL 3.3 core and the Dear ImGui HUD, a thin layer over the engine
// (tev's split). Each frame the session is ray cast on the CPU (engine/render) at the quality
// src/viewer/input.hpp plans, tone-mapped by occ::toneMapToSrgb8 (the one default shared with
// `occ render` and `occ play`) and shown as a texture, one texel a pixel.
#pragma once

#include "engine/author/edit_model.hpp"
#include "engine/play/player.hpp"
#include "engine/play/script.hpp"
#include "engine/tour/session.hpp"
#include "engine/tour/tour.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

namespace occ::viewer {

// No window could be opened (no display, no OpenGL 3.3): the message is one line.
struct NoDisplay : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct ViewerOptions {
  int width = 1280, height = 800;  // window size (screen coordinates)
  bool hud = true;                 // HUD and hotspot markers (H toggles)
  // Frames to show before quitting (0: until the window is closed). With frames > 0 time steps
  // by fixedStep a frame instead of the wall clock, so a run gives the same frames everywhere.
  int frames = 0;
  double fixedStep = 1.0 / 30.0;
  std::string screenshot;          // with frames: the last frame, as shown, to this PNG
  std::string restQuality = "accurate";  // occ::qualityPreset name of the at-rest frames
  std::string movingQuality = "fast";    // and of the frames while the view moves
  bool live = true;                // fast while moving; false: always restQuality
  double exposureEv = 0.0;
  // A playback script driving the window (occ::Player::advanceFrame, one playback frame of
  // 1 / fps per window frame); the tour must be the script's and the size the script's (its
  // clicks are pixels of that size). Failed steps are printed; runViewer then returns 1.
  const Script* script = nullptr;
  PlayOptions play;
  // Measure fps and input-to-frame latency with synthetic drags through the input code path,
  // then print one JSON line and quit.
  bool bench = false;
  // Who draws the panorama: "cpu" (the ray caster), "gpu" (the shader of gpu_renderer.hpp) or
  // "auto" (the GPU on a hardware OpenGL renderer, the CPU on a software one such as llvmpipe).
  std::string renderer = "auto";
  std::int64_t gpuMemoryBytes = std::int64_t(1) << 30;  // the GPU path's map textures at most

  // --edit: the editor of the tour file (src/viewer/edit_input.hpp), which outlives the window;
  // nullptr: no edit mode.
  TourEditor* editor = nullptr;
  // --autorotate SPEED: degrees a second for every node (0: off) instead of the tour's own.
  std::optional<double> autorotate;

  // The tile cache's budget (--memory): every map's tiles stream through one cache of this size.
  std::int64_t memoryBytes = kDefaultCacheBytes;
};

// Opens the window and runs until it is closed, Esc, or `frames` frames; 0, or 1 when a script
// step failed. Throws NoDisplay when
// no window can be opened, std::runtime_error for anything else.
int runViewer(std::shared_ptr<const Tour> tour, const ViewerOptions& options);

}  // namespace occ::viewer
