// The viewer's input handling and frame scheduling, free of GLFW and OpenGL: the window's
// callbacks translate their events into these calls (src/viewer/window.cpp), and the tests make
// the same calls (tests/viewer/input_test.cpp), so what is tested is what the user drives.
//
// Coordinates are frame pixels (origin top left, as occ::Session and occ::projectToPixel use
// them); times are seconds on any monotonic clock (glfwGetTime in the window, chosen in tests).
#pragma once

#include "engine/render/raycaster.hpp"
#include "engine/render/tonemap.hpp"
#include "engine/tour/session.hpp"

#include <string>
#include <vector>

namespace occ::viewer {

// The keys the viewer knows (the window maps GLFW key codes onto these).
enum class Key {
  Left, Right, Up, Down,        // look (held: continuous turn)
  ZoomIn, ZoomOut,              // + / - (held: continuous zoom)
  Fullscreen,                   // F
  Screenshot,                   // S
  Quit,                         // Esc
  SamplingPoint, SamplingU, SamplingV, SamplingBilinear, SamplingBicubic,  // 1..5 (at rest)
  ToggleDuplication,            // D (at rest)
  CycleSupersamples,            // G: 1, 2, 4, 8 rays per pixel (at rest)
  ToggleLiveQuality,            // Q: fast mode while moving on/off
  ExposureUp, ExposureDown,     // ] / [ : +-0.5 EV
  ExposureReset,                // 0
  ToggleHud,                    // H
};

// What a key asks of the window itself (everything else is handled here).
enum class WindowAction { None, Fullscreen, Screenshot, Quit };

struct InputConfig {
  // A drag turns the view so that the panorama follows the cursor: fov / width degrees per pixel.
  double inertiaDecay = 6.0;       // 1/s: after a release the turn rate falls as exp(-k t)
  double inertiaStop = 0.5;        // degrees/s: below this the view has stopped
  double releaseStill = 0.08;      // s: a release this long after the last move has no inertia
  double velocitySmoothing = 0.04; // s: time constant of the drag velocity estimate
  double keyTurnRate = 1.0;        // fields of view per second while an arrow key is held
  double keyZoomRate = 1.5;        // FOV factor per second while + or - is held
  double wheelStep = 0.9;          // FOV factor per wheel notch (wheel up zooms in)
  double clickSlop = 4.0;          // pixels: a press and release closer than this is a click
  double exposureStep = 0.5;       // EV per key press
  double restDelay = 0.15;         // s of stillness before the view counts as at rest
};

// The two render qualities of the live mode: `moving` while the view moves, `rest` once it has
// stopped (re-rendering the same view once). `live` off renders every frame at `rest`.
struct Quality {
  RenderOptions moving = qualityPreset("fast");
  RenderOptions rest = qualityPreset("accurate");
  bool live = true;
  double exposureEv = kDefaultExposureEv;  // applied at tone mapping (occ::toneMapToSrgb8)
  ToneMap toneMap = kDefaultToneMap;
};

// What the next frame needs.
struct FramePlan {
  bool render = false;   // ray cast a new frame (else the last one is shown again)
  bool atRest = false;   // with Quality::rest (else Quality::moving)
  RenderOptions options;
};

class ViewerInput {
 public:
  explicit ViewerInput(Session& session, InputConfig config = {}, Quality quality = {});

  // ---- Events (the window's callbacks call these) ------------------------------------------
  // The left mouse button at a frame pixel. A press and release within clickSlop is a click
  // (Session::click: follows a link, selects an info hotspot); more is a drag.
  void mouseButton(bool down, double x, double y, double time);
  void mouseMove(double x, double y, double time);
  void mouseLeave();
  void scroll(double notches);  // positive: wheel up, zooms in
  WindowAction key(Key k, bool down);
  void resize(int width, int height);  // frame pixels

  // ---- Time --------------------------------------------------------------------------------
  // Applies held keys and inertia over dt seconds, then advances the session (unless something
  // else drives its clock: a playback script); call once a frame before plan().
  void update(double dt, bool advanceSession = true);
  // Whether the next frame must be ray cast, and at which quality; call once a frame, then
  // rendered() after ray casting as planned (`complete` false when a layer's map was missing:
  // SessionRenderInfo::mapMissing).
  FramePlan plan() const;
  void rendered(const FramePlan& plan, bool complete = true);

  // ---- State -------------------------------------------------------------------------------
  Session& session() { return session_; }
  const Session& session() const { return session_; }
  Quality& quality() { return quality_; }
  const Quality& quality() const { return quality_; }
  bool hudVisible() const { return hud_; }
  void setHudVisible(bool v) { hud_ = v; }
  // The view moved (or is in a transition) in the last update(), or a drag is going on.
  bool moving() const { return moving_; }
  bool dragging() const { return dragging_; }
  double yawRate() const { return vyaw_; }    // degrees/s of the inertia (0 at rest)
  double pitchRate() const { return vpitch_; }
  // The hotspot under the cursor (index into the current node's hotspots), -1 none.
  int hovered() const { return hovered_; }
  // The info hotspot whose text is shown after a click on it (-1 none; cleared by a click
  // elsewhere and by a change of node).
  int infoShown() const { return infoShown_; }
  // How many frames were ray cast at rest and moving (for the HUD and the measurements).
  long restRenders() const { return restRenders_; }
  long movingRenders() const { return movingRenders_; }

  // What a rendered frame depends on (the layers on screen and the frame size), so that a frame
  // cast in the background can be checked against the view when it is done.
  struct ViewKey {
    std::vector<SessionLayer> layers;
    int width = 0, height = 0;
    bool operator==(const ViewKey& o) const;
  };
  ViewKey viewKey() const;

 private:
  void refreshHover();
  double degreesPerPixel() const;

  Session& session_;
  InputConfig config_;
  Quality quality_;
  bool hud_ = true;

  bool pressed_ = false, dragging_ = false;
  double pressX_ = 0, pressY_ = 0, lastX_ = 0, lastY_ = 0, lastMoveTime_ = 0;
  bool cursorInside_ = false;
  double vyaw_ = 0, vpitch_ = 0;  // degrees/s
  bool held_[6] = {};             // Left, Right, Up, Down, ZoomIn, ZoomOut
  int hovered_ = -1, infoShown_ = -1, infoNode_ = -1;
  bool moving_ = false;
  double stillFor_ = 1e9;  // seconds the view has not changed (starts at rest)

  // The last frame ray cast, and whether at rest quality (then the same view is not re-cast).
  bool haveRendered_ = false, renderedAtRest_ = false;
  RenderOptions renderedOptions_;
  ViewKey renderedKey_;
  ViewKey lastKey_;  // at the end of the previous update()
  long restRenders_ = 0, movingRenders_ = 0;
};

}  // namespace occ::viewer
