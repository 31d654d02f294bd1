// The script steps that move the camera and walk the tour (look, zoom, click, follow, wait,
// goto), one section each: how the step's value is read and how it runs; and the table of every
// step (steps.hpp). docs/script-format.md documents the steps for authors.
#include "engine/play/steps.hpp"

#include "engine/diag/suggest.hpp"
#include "engine/io/path.hpp"
#include "engine/render/tonemap.hpp"

#include <filesystem>
#include <stdexcept>

namespace fs = std::filesystem;

namespace occ::detail {

// Reads a value the step must have; false (and the problem) when it is missing.
bool need(ScriptParser& p, const StepInput& in, bool has, const std::string& key) {
  if (!has) p.missing(YamlChecker::markOf(in.value), in.where, key);
  return has;
}

// A frame to path: .exr linear HDR, else a PNG with the default tone map.
void writeFrame(const Frame& f, const std::string& path) {
  createParentDirectories(path);
  if (fs::path(path).extension() == ".exr")
    writeFrameExr(f, 0.0, path);
  else
    writeFramePng(f, kDefaultExposureEv, kDefaultToneMap, path);
}

namespace {

// ---- look, zoom: the camera, animated ------------------------------------------------------

std::optional<LookStep> parseLook(ScriptParser& p, const StepInput& in) {
  LookStep l;
  bool ok = true;
  const std::string& w = in.where;
  for (const auto& e : in.entries) {
    if (e.key == "yaw") (l.yaw = p.number(e.value, w + ".yaw")) || (ok = false);
    if (e.key == "pitch") (l.pitch = p.numberIn(e.value, w + ".pitch", -90, 90)) || (ok = false);
    if (e.key == "duration") take(p.duration(e.value, w + ".duration"), l.duration, ok);
    if (e.key == "async") take(p.boolean(e.value, w + ".async"), l.async, ok);
  }
  if (ok && !l.yaw && !l.pitch) ok = need(p, in, false, "yaw' or 'pitch");
  return ok ? std::optional(l) : std::nullopt;
}

void runLook(StepRun& run, const LookStep& a) {
  Session& s = run.session();
  const Camera c = s.camera();
  const double yaw = a.yaw.value_or(c.yaw), pitch = a.pitch.value_or(c.pitch);
  const int n = run.framesFor(a.duration);
  // A blocking look lasts whole frames: animate over exactly that time so that it ends on the
  // goal (an async one keeps its own duration), and land on it exactly at the end.
  s.lookTo(yaw, pitch, a.async ? a.duration : n * (1.0 / run.script().fps));
  if (!a.async && n > 0) {
    run.framesLeft() = n;
    run.landWith([&s, yaw, pitch] { s.lookTo(yaw, pitch, 0.0); });
  }
}

std::optional<ZoomStep> parseZoom(ScriptParser& p, const StepInput& in) {
  ZoomStep z;
  bool ok = true, hasFov = false;
  const std::string& w = in.where;
  for (const auto& e : in.entries) {
    if (e.key == "fov") {
      hasFov = true;
      take(p.numberIn(e.value, w + ".fov", 0.0, 179.9, true), z.fov, ok);
    }
    if (e.key == "duration") take(p.duration(e.value, w + ".duration"), z.duration, ok);
    if (e.key == "async") take(p.boolean(e.value, w + ".async"), z.async, ok);
  }
  ok = need(p, in, hasFov, "fov") && ok;
  return ok ? std::optional(z) : std::nullopt;
}

void runZoom(StepRun& run, const ZoomStep& a) {
  Session& s = run.session();
  const int n = run.framesFor(a.duration);
  s.zoomTo(a.fov, a.async ? a.duration : n * (1.0 / run.script().fps));
  if (!a.async && n > 0) {
    run.framesLeft() = n;
    const double fov = a.fov;
    run.landWith([&s, fov] { s.zoomTo(fov, 0.0); });
  }
}

// ---- click, follow, wait, goto: moving through the tour ------------------------------------

std::optional<ClickStep> parseClick(ScriptParser& p, const StepInput& in) {
  auto px = p.pixel(in.value, in.where);
  if (!px) return std::nullopt;
  return ClickStep{px->first, px->second};
}

void runClick(StepRun& run, const ClickStep& a) {
  Session& s = run.session();
  StepResult& r = run.result();
  const std::string from = s.node().id;
  const int i = s.click(a.x + 0.5, a.y + 0.5);
  if (i < 0) {
    r.message =
        "nothing at (" + std::to_string(a.x) + ", " + std::to_string(a.y) + "); " + run.stateLine();
  } else {
    const Hotspot& h = s.tour().nodes[s.tour().find(from)].hotspots[i];
    r.message = "picked '" + h.id + "'" +
                (h.isLink() ? " to " + h.target : std::string(" (info)")) + "; " + run.stateLine();
  }
}

std::optional<FollowStep> parseFollow(ScriptParser& p, const StepInput& in) {
  auto h = p.string(in.value, in.where);
  if (!h) return std::nullopt;
  p.hotspotUses.push_back({*h, YamlChecker::markOf(in.value), in.where});
  return FollowStep{*h};
}

void runFollow(StepRun& run, const FollowStep& a) {
  StepResult& r = run.result();
  const TourNode& n = run.session().node();
  const int i = n.findHotspot(a.hotspot);
  if (i < 0) {
    std::vector<std::string> ids;
    for (const auto& h : n.hotspots) ids.push_back(h.id);
    r.ok = false, r.fatal = true;
    r.message =
        "node '" + n.id + "' has no hotspot '" + a.hotspot + "'" + didYouMean(a.hotspot, ids);
  } else if (!n.hotspots[i].isLink()) {
    r.ok = false, r.fatal = true;
    r.message = "hotspot '" + a.hotspot + "' of node '" + n.id +
                "' is an info hotspot, not a link (click it to select it)";
  } else {
    run.session().follow(a.hotspot);
  }
}

std::optional<WaitStep> parseWait(ScriptParser& p, const StepInput& in) {
  auto d = p.duration(in.value, in.where);
  if (!d) return std::nullopt;
  return WaitStep{*d};
}

void runWait(StepRun& run, const WaitStep& a) {
  run.framesLeft() = run.framesFor(a.seconds);
}

std::optional<GotoStep> parseGoto(ScriptParser& p, const StepInput& in) {
  auto id = p.string(in.value, in.where);
  if (!id) return std::nullopt;
  p.nodeUses.push_back({*id, YamlChecker::markOf(in.value), in.where});
  return GotoStep{*id};
}

void runGoto(StepRun& run, const GotoStep& a) {
  run.session().goTo(a.node);
}

}  // namespace

StepKind lookKind() {
  return kind<LookStep>("look", {"yaw", "pitch", "duration", "async"}, parseLook, runLook);
}
StepKind zoomKind() {
  return kind<ZoomStep>("zoom", {"fov", "duration", "async"}, parseZoom, runZoom);
}
StepKind clickKind() {
  return kind<ClickStep>("click", {}, parseClick, runClick);
}
StepKind followKind() {
  return kind<FollowStep>("follow", {}, parseFollow, runFollow);
}
StepKind waitKind() {
  return kind<WaitStep>("wait", {}, parseWait, runWait);
}
StepKind gotoKind() {
  return kind<GotoStep>("goto", {}, parseGoto, runGoto);
}

const std::vector<StepKind>& stepKinds() {
  static const std::vector<StepKind> kinds = [] {
    std::vector<StepKind> k{lookKind(),   zoomKind(),        snapshotKind(),   clickKind(),
                            followKind(), waitKind(),        gotoKind(),       recordKind(),
                            expectKind(), expectPixelKind(), expectImageKind()};
    // One entry per StepAction alternative, in its order (the player indexes by it).
    if (k.size() != std::variant_size_v<StepAction>)
      throw std::logic_error("stepKinds: not one entry per StepAction alternative");
    for (std::size_t i = 0; i < k.size(); ++i)
      if (k[i].index != i) throw std::logic_error("stepKinds: entries out of StepAction's order");
    return k;
  }();
  return kinds;
}

const StepKind* findStepKind(std::string_view name) {
  for (const StepKind& k : stepKinds())
    if (k.name == name) return &k;
  return nullptr;
}

}  // namespace occ::detail
