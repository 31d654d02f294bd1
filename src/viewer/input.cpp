#include "src/viewer/input.hpp"

#include "engine/render/camera.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>

namespace occ::viewer {

namespace {

bool sameOptions(const RenderOptions& a, const RenderOptions& b) {
  return a.sampling == b.sampling && a.pixelDuplication == b.pixelDuplication &&
         a.supersamples == b.supersamples && a.mipmap == b.mipmap && a.fastMath == b.fastMath &&
         a.threads == b.threads;
}

enum Held { kLeft, kRight, kUp, kDown, kZoomIn, kZoomOut };

}  // namespace

std::optional<Key> applyModifiers(Key k, Mods m) {
  switch (k) {
    case Key::Left:
    case Key::Right:
    case Key::Up:
    case Key::Down:
    case Key::ZoomIn:
    case Key::ZoomOut:
      return k;  // held keys: a press and its release always arrive
    case Key::Screenshot:
      return m.ctrl ? Key::Save : Key::Screenshot;
    case Key::Undo:
      if (!m.ctrl) return std::nullopt;
      return m.shift ? Key::Redo : Key::Undo;
    case Key::Redo:
      if (!m.ctrl) return std::nullopt;
      return Key::Redo;
    case Key::FocusNext:
      if (m.ctrl) return std::nullopt;
      return m.shift ? Key::FocusPrev : Key::FocusNext;
    default:
      if (m.ctrl) return std::nullopt;
      return k;
  }
}

bool ViewerInput::ViewKey::operator==(const ViewKey& o) const {
  if (width != o.width || height != o.height || layers.size() != o.layers.size()) return false;
  for (std::size_t i = 0; i < layers.size(); ++i) {
    const auto &a = layers[i], &b = o.layers[i];
    if (a.node != b.node || a.weight != b.weight || a.camera.yaw != b.camera.yaw ||
        a.camera.pitch != b.camera.pitch || a.camera.fov != b.camera.fov)
      return false;
  }
  return true;
}

ViewerInput::ViewerInput(Session& session, InputConfig config, Quality quality)
    : session_(session), config_(config), quality_(quality) {
  lastKey_ = viewKey();
}

ViewerInput::ViewKey ViewerInput::viewKey() const {
  return {session_.layers(), session_.options().width, session_.options().height};
}

double ViewerInput::degreesPerPixel() const {
  return session_.camera().fov / double(session_.options().width);
}

void ViewerInput::refreshHover() {
  hovered_ = cursorInside_ && !dragging_ ? session_.pick(lastX_, lastY_) : -1;
}

void ViewerInput::mouseButton(bool down, double x, double y, double time) {
  idleFor_ = 0.0;
  if (down) {
    pressed_ = true;
    dragging_ = false;
    pressX_ = lastX_ = x;
    pressY_ = lastY_ = y;
    lastMoveTime_ = time;
    vyaw_ = vpitch_ = 0.0;  // grabbing the view stops its inertia
    return;
  }
  if (!pressed_) return;
  pressed_ = false;
  if (!dragging_) {
    const int picked = session_.click(x, y);
    // An info hotspot's text stays up after a click on it; a click anywhere else takes it away.
    // (Session::click selects an info hotspot; following a link clears the selection.)
    infoShown_ = picked >= 0 && session_.selectedHotspot() == picked ? picked : -1;
    infoNode_ = session_.currentNode();
    vyaw_ = vpitch_ = 0.0;
  } else {
    dragging_ = false;
    // Held still before letting go: no fling.
    if (time - lastMoveTime_ > config_.releaseStill) vyaw_ = vpitch_ = 0.0;
  }
  lastX_ = x, lastY_ = y;
  refreshHover();
}

void ViewerInput::mouseMove(double x, double y, double time) {
  cursorInside_ = true;
  idleFor_ = 0.0;
  if (pressed_ && !dragging_ && std::hypot(x - pressX_, y - pressY_) >= config_.clickSlop) {
    dragging_ = true;
    // The drag takes over from where the press was, so nothing of the slop is lost.
    lastX_ = pressX_, lastY_ = pressY_;
  }
  if (dragging_) {
    const double k = degreesPerPixel();
    // Grab-and-drag: the panorama follows the cursor, so the camera turns the other way in yaw
    // and pitches up when the cursor goes down.
    const double dyaw = -(x - lastX_) * k, dpitch = (y - lastY_) * k;
    session_.lookBy(dyaw, dpitch);
    const double dt = time - lastMoveTime_;
    if (dt > 1e-6) {
      // Exponential smoothing of the rate, so one jittery event does not decide the fling.
      const double a = 1.0 - std::exp(-dt / config_.velocitySmoothing);
      vyaw_ += a * (dyaw / dt - vyaw_);
      vpitch_ += a * (dpitch / dt - vpitch_);
    }
    lastMoveTime_ = time;
  }
  lastX_ = x, lastY_ = y;
  refreshHover();
}

void ViewerInput::mouseLeave() {
  cursorInside_ = false;
  hovered_ = -1;
}

void ViewerInput::scroll(double notches) {
  if (!std::isfinite(notches) || notches == 0.0) return;
  idleFor_ = 0.0;
  session_.zoomBy(std::pow(config_.wheelStep, notches));
  refreshHover();
}

WindowAction ViewerInput::key(Key k, bool down) {
  auto hold = [&](int i) { held_[i] = down; };
  switch (k) {
    case Key::Left: hold(kLeft); break;
    case Key::Right: hold(kRight); break;
    case Key::Up: hold(kUp); break;
    case Key::Down: hold(kDown); break;
    case Key::ZoomIn: hold(kZoomIn); break;
    case Key::ZoomOut: hold(kZoomOut); break;
    default: break;
  }
  idleFor_ = 0.0;
  if (!down) return WindowAction::None;
  auto sampling = [&](Sampling s) { quality_.rest.sampling = s; };
  switch (k) {
    case Key::Fullscreen: return WindowAction::Fullscreen;
    case Key::Screenshot: return WindowAction::Screenshot;
    case Key::Quit: return WindowAction::Quit;
    case Key::SamplingPoint: sampling(Sampling::Point); break;
    case Key::SamplingU: sampling(Sampling::U); break;
    case Key::SamplingV: sampling(Sampling::V); break;
    case Key::SamplingBilinear: sampling(Sampling::Bilinear); break;
    case Key::SamplingBicubic: sampling(Sampling::Bicubic); break;
    case Key::ToggleDuplication:
      quality_.rest.pixelDuplication = !quality_.rest.pixelDuplication;
      break;
    case Key::CycleSupersamples: {
      const int s = quality_.rest.supersamples;
      quality_.rest.supersamples = s >= 8 ? 1 : s >= 4 ? 8 : s >= 2 ? 4 : 2;
      break;
    }
    case Key::ToggleLiveQuality:
      quality_.live = !quality_.live;
      break;
    case Key::ExposureUp:
      quality_.exposureEv += config_.exposureStep;
      break;
    case Key::ExposureDown:
      quality_.exposureEv -= config_.exposureStep;
      break;
    case Key::ExposureReset:
      quality_.exposureEv = kDefaultExposureEv;
      break;
    case Key::ToggleHud:
      hud_ = !hud_;
      break;
    case Key::FocusNext:
      moveFocus(1);
      break;
    case Key::FocusPrev:
      moveFocus(-1);
      break;
    case Key::Activate:
      activate();
      break;
    default:
      break;
  }
  return WindowAction::None;
}

void ViewerInput::resize(int width, int height) {
  session_.resize(width, height);
  refreshHover();
}

void ViewerInput::update(double dt, bool advanceSession) {
  if (!(dt > 0.0) || !std::isfinite(dt)) dt = 0.0;
  // Held keys turn by keyTurnRate fields of view a second: the same screen speed at any zoom.
  const double turn = config_.keyTurnRate * session_.camera().fov * dt;
  const double kx = double(held_[kRight]) - double(held_[kLeft]);
  const double ky = double(held_[kUp]) - double(held_[kDown]);
  if (dt > 0.0 && (kx != 0.0 || ky != 0.0)) session_.lookBy(kx * turn, ky * turn);
  const double kz = double(held_[kZoomOut]) - double(held_[kZoomIn]);
  if (dt > 0.0 && kz != 0.0) session_.zoomBy(std::pow(config_.keyZoomRate, kz * dt));

  if (!pressed_ && dt > 0.0 && (vyaw_ != 0.0 || vpitch_ != 0.0)) {
    // Inertia: integrate the exponentially decaying rate exactly over dt, so the distance a
    // fling travels does not depend on the frame rate.
    const double decay = std::exp(-config_.inertiaDecay * dt);
    const double travelled = (1.0 - decay) / config_.inertiaDecay;
    const Camera before = session_.camera();
    session_.lookBy(vyaw_ * travelled, vpitch_ * travelled);
    vyaw_ *= decay;
    vpitch_ *= decay;
    // A fling into a pitch limit stops there instead of pushing against it.
    if (session_.camera().pitch == before.pitch) vpitch_ = 0.0;
    if (std::hypot(vyaw_, vpitch_) < config_.inertiaStop) vyaw_ = vpitch_ = 0.0;
  }

  if (advanceSession) autorotateStep(dt);
  if (advanceSession) session_.advance(dt);
  if (session_.currentNode() != infoNode_) infoShown_ = -1;
  if (session_.currentNode() != focusNode_ || focus_ >= int(session_.node().hotspots.size()))
    focus_ = -1;

  const ViewKey now = viewKey();
  // At rest only after restDelay of stillness: the gaps between wheel notches or drag events
  // would otherwise each start an expensive full-quality frame.
  if (pressed_ || session_.inTransition() || !(now == lastKey_))
    stillFor_ = 0.0;
  else
    stillFor_ += dt;
  moving_ = stillFor_ < config_.restDelay;
  lastKey_ = now;
  refreshHover();
}

// ---- Focus, auto-rotation, the cursor's direction ----------------------------------------------

void ViewerInput::moveFocus(int step) {
  std::vector<HotspotOnScreen> on = session_.hotspotsOnScreen();
  if (on.empty()) {
    focus_ = -1;
    return;
  }
  std::stable_sort(on.begin(), on.end(), [](const HotspotOnScreen& a, const HotspotOnScreen& b) {
    return a.x != b.x ? a.x < b.x : a.y < b.y;
  });
  const int n = int(on.size());
  int at = -1;
  for (int i = 0; i < n; ++i)
    if (on[std::size_t(i)].index == focus_) at = i;
  at = at < 0 ? (step > 0 ? 0 : n - 1) : ((at + step) % n + n) % n;
  focus_ = on[std::size_t(at)].index;
  focusNode_ = session_.currentNode();
}

void ViewerInput::activate() {
  if (focus_ < 0 || focus_ >= int(session_.node().hotspots.size())) return;
  const Hotspot& h = session_.node().hotspots[std::size_t(focus_)];
  if (h.isLink()) {
    session_.follow(h.id);
    focus_ = -1;
  } else {
    session_.follow(h.id);  // selects it
    infoShown_ = focus_;
    infoNode_ = session_.currentNode();
  }
}

std::optional<Autorotate> ViewerInput::autorotate() const {
  const std::optional<Autorotate>& own = session_.node().autorotate;
  std::optional<Autorotate> a = own;
  if (autorotateSpeed_)
    a = Autorotate{*autorotateSpeed_, own ? own->after : kDefaultAutorotateAfter};
  if (!a || a->speed == 0.0 || !std::isfinite(a->speed)) return std::nullopt;
  return a;
}

void ViewerInput::autorotateStep(double dt) {
  idleFor_ += dt;
  const std::optional<Autorotate> a = autorotate();
  const bool busy = pressed_ || vyaw_ != 0.0 || vpitch_ != 0.0 || session_.inTransition() ||
                    std::any_of(std::begin(held_), std::end(held_), [](bool h) { return h; });
  autorotating_ = autorotateAllowed_ && a && !busy && idleFor_ >= a->after;
  if (!autorotating_ || !(dt > 0.0)) return;
  // Only the part of dt after the delay: the same turn at any frame rate.
  const double turn = a->speed * std::min(dt, idleFor_ - a->after);
  const double before = session_.camera().yaw;
  session_.lookBy(autorotateSign_ * turn, 0.0);
  // At the end of a partial panorama's yaw arc: turn back.
  if (session_.camera().yaw == before) {
    autorotateSign_ = -autorotateSign_;
    session_.lookBy(autorotateSign_ * turn, 0.0);
  }
}

std::optional<Vec2d> ViewerInput::cursor() const {
  if (!cursorInside_) return std::nullopt;
  return Vec2d(lastX_, lastY_);
}

std::optional<Vec2d> ViewerInput::cursorAngles() const {
  if (!cursorInside_) return std::nullopt;
  return anglesAt(session_, lastX_, lastY_);
}

std::optional<Vec2d> anglesAt(const Session& session, double x, double y) {
  const SessionOptions& o = session.options();
  if (!(x >= 0 && y >= 0 && x <= o.width && y <= o.height)) return std::nullopt;
  const Camera cam = session.layers().back().camera;
  const Vec2d ll = toLatLong(pixelRay(cam, o.width, o.height, x, y));
  return Vec2d(wrapDegrees(radToDeg(ll.x)), radToDeg(ll.y));
}

FramePlan ViewerInput::plan() const {
  FramePlan p;
  p.atRest = !quality_.live || !moving_;
  p.options = p.atRest ? quality_.rest : quality_.moving;
  // A view already ray cast at rest quality is shown again as it is; anything else (a move, a
  // new quality, the first rest frame after moving) is ray cast.
  p.render = !haveRendered_ || !(renderedKey_ == viewKey()) ||
             !sameOptions(renderedOptions_, p.options) || (p.atRest && !renderedAtRest_);
  return p;
}

void ViewerInput::rendered(const FramePlan& p, bool complete) {
  if (!p.render) return;
  // A frame with a map still loading (or failed) is cast again next time: it may come in.
  haveRendered_ = complete;
  renderedAtRest_ = p.atRest;
  renderedOptions_ = p.options;
  renderedKey_ = viewKey();
  (p.atRest ? restRenders_ : movingRenders_)++;
}

}  // namespace occ::viewer
