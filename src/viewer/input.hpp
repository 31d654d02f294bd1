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

#include <optional>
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
  FocusNext, FocusPrev,         // Tab / Shift+Tab: the focus ring over the hotspots on screen
  Activate,                     // Enter: follow (or open) the focused hotspot
  // Edit mode (occ view --edit, src/viewer/edit_input.hpp); ViewerInput ignores these.
  AddLink,                      // L
  AddInfo,                      // I
  DeleteHotspot,                // Delete, Backspace
  SetStartView,                 // V
  SetNorth,                     // N
  Undo,                         // Ctrl+Z
  Redo,                         // Ctrl+Y, Ctrl+Shift+Z
  Save,                         // Ctrl+S
};

struct Mods {
  bool ctrl = false, shift = false;
};

// A key as the window maps it (ignoring modifiers: S is Screenshot, Z is Undo, Tab is
// FocusNext) with its modifiers applied: Ctrl+S is Save and never a screenshot, Ctrl+Z undo,
// Ctrl+Shift+Z and Ctrl+Y redo, Shift+Tab FocusPrev. Nothing (nullopt) for a plain Z or Y and for
// Ctrl with any other key, except the held keys (arrows, zoom), which keep working so that a
// release is never lost.
std::optional<Key> applyModifiers(Key k, Mods m);

// (yaw, pitch) in degrees, in the current node's panorama frame, of the direction at a frame
// pixel (the camera's inverse, in projectToPixel's coordinates: a hotspot drawn at a pixel reads
// its own angles); nullopt outside the frame.
std::optional<Vec2d> anglesAt(const Session& session, double x, double y);

// When the view turns by itself: the node's `autorotate` (the tour's), or for every node the
// speed --autorotate gives, after the node's own delay or this one.
inline constexpr double kDefaultAutorotateAfter = 3.0;  // seconds
inline constexpr double kDefaultAutorotateSpeed = 5.0;  // degrees a second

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
  WindowAction key(Key k, bool down);  // k after applyModifiers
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

  // ---- Focus, auto-rotation, the cursor's direction ----------------------------------------
  // The hotspot with the focus ring (index into the current node's hotspots), -1 none. Tab moves
  // it over the hotspots on screen left to right (top to bottom at the same x), Shift+Tab back,
  // both wrapping; from none (or one gone off screen) Tab takes the first, Shift+Tab the last.
  int focused() const { return focus_; }
  // Speed (degrees a second) for every node instead of the tour's own `autorotate`; 0 is off.
  void setAutorotateSpeed(std::optional<double> speed) { autorotateSpeed_ = speed; }
  void setAutorotateAllowed(bool allowed) { autorotateAllowed_ = allowed; }  // off in edit mode
  // The auto-rotation of the current node, if any (nullopt: none, or speed 0).
  std::optional<Autorotate> autorotate() const;
  bool autorotating() const { return autorotating_; }
  double idleFor() const { return idleFor_; }  // seconds without input
  // (yaw, pitch) in degrees, in the current node's panorama frame, of the direction under the
  // cursor (the camera's inverse: the pixel's ray); nullopt when the cursor is not over the frame.
  std::optional<Vec2d> cursorAngles() const;
  // Where the cursor is (frame pixels), when over the frame.
  std::optional<Vec2d> cursor() const;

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
  void moveFocus(int step);
  void activate();
  void autorotateStep(double dt);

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
  int focus_ = -1, focusNode_ = -1;
  std::optional<double> autorotateSpeed_;
  bool autorotateAllowed_ = true, autorotating_ = false;
  double idleFor_ = 0.0, autorotateSign_ = 1.0;

  // The last frame ray cast, and whether at rest quality (then the same view is not re-cast).
  bool haveRendered_ = false, renderedAtRest_ = false;
  RenderOptions renderedOptions_;
  ViewKey renderedKey_;
  ViewKey lastKey_;  // at the end of the previous update()
  long restRenders_ = 0, movingRenders_ = 0;
};

}  // namespace occ::viewer
