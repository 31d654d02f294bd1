#include "engine/play/player.hpp"

#include "engine/diag/format.hpp"
#include "engine/maps/map_file.hpp"
#include "engine/play/steps.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>

namespace fs = std::filesystem;

namespace occ {

namespace {

std::string fmt1(double v) {
  return formatFixed(v, 1);
}

}  // namespace

std::unique_ptr<Playback> openPlayback(const Script& script, const PlaybackOptions& po) {
  TourLoad t = loadTour(script.tour);
  if (!t.ok()) {
    std::vector<Diagnostic> errors;
    for (auto& d : t.diagnostics)
      if (d.severity == Severity::Error) errors.push_back(d);
    throw PlayError(joinDiagnostics(errors));
  }
  // Every map's header now, so that a corrupt or foreign file fails before the first step
  // rather than as a black frame in the middle of a walk.
  std::vector<Diagnostic> errors;
  for (const auto& n : t.tour.nodes) {
    try {
      readMapHeader(n.map);
    } catch (const std::exception& e) {
      errors.push_back({t.tour.file, n.mapMark.line, n.mapMark.column, Severity::Error,
                        "node '" + n.id + "': map does not load: " + e.what(), "map"});
    }
  }
  if (!errors.empty()) throw PlayError(joinDiagnostics(errors));
  auto p = std::make_unique<Playback>();
  p->tour = std::make_shared<const Tour>(std::move(t.tour));
  // No background prefetch: the player waits for every map it shows anyway, so prefetching the
  // neighbours would only load maps a script may never look at, competing for the cores.
  p->tiles = std::make_unique<TileCache>(po.memoryBytes);
  NodeCacheOptions co;
  co.background = false;
  co.budgetBytes = po.memoryBytes;
  co.tiles = p->tiles.get();
  p->cache = std::make_unique<NodeCache>(*p->tour, co);
  SessionOptions so;
  so.width = script.width;
  so.height = script.height;
  so.waitForTarget = true;
  if (po.streamTiles >= 0) {
    so.waitForTiles = false;
    so.publishPerFrame = po.streamTiles;
    so.publishInOrder = true;
  }
  p->session = std::make_unique<Session>(p->tour, *p->cache, so);
  return p;
}

Player::Player(const Script& script, Session& session, NodeCache& cache, PlayOptions options)
    : script_(script), session_(session), cache_(cache), options_(std::move(options)) {
  render_ = qualityPreset(options_.quality.value_or(script_.quality));
  render_.threads = options_.threads;
  session_.resize(script_.width, script_.height);
}

bool Player::done() const {
  return stopped_ || current_ >= int(script_.steps.size());
}

int Player::framesFor(double seconds) const {
  return int(std::llround(std::max(0.0, seconds) * script_.fps));
}

std::string Player::outPath(const std::string& relative) const {
  const fs::path base = options_.outDir.empty() ? fs::path(script_.dir) : fs::path(options_.outDir);
  return (base / relative).lexically_normal().string();
}

std::string Player::stateLine() const {
  const Camera c = session_.camera();
  std::string s = session_.node().id + " yaw " + fmt1(c.yaw) + " pitch " + fmt1(c.pitch) + " fov " +
                  fmt1(c.fov);
  if (session_.inTransition())
    s += " (in transition, " +
         std::to_string(int(std::lround(100 * session_.transitionProgress()))) + "%)";
  const int sel = session_.selectedHotspot();
  if (sel >= 0) s += ", selected '" + session_.node().hotspots[sel].id + "'";
  return s;
}

bool Player::renderNow(StepResult& r) {
  // Every layer's map first: a frame must not depend on how far the background thread got.
  for (const auto& l : session_.layers()) cache_.wait(l.node);
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();  // process CPU time, every render thread included
  const SessionRenderInfo info = session_.render(render_, frame_);
  r.renderSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.renderCpuSeconds += double(std::clock() - c0) / CLOCKS_PER_SEC;
  r.tilesRead += info.tilesRead;
  r.tileWaitSeconds += info.tileWaitSeconds;
  for (const auto& e : info.tileErrors) r.warnings.push_back(e);
  if (info.mapMissing) {
    std::string why;
    for (const auto& l : session_.layers())
      if (cache_.status(l.node) == NodeStatus::Failed)
        why = session_.tour().nodes[l.node].id + ": map failed to load: " + cache_.error(l.node);
    r.ok = false;
    r.fatal = true;
    r.message = why.empty() ? "a map on screen is not loaded" : why;
    return false;
  }
  return true;
}

void Player::begin() {
  const Step& step = script_.steps[current_];
  pending_ = StepResult{};
  pending_.index = current_;
  started_ = true;
  framesLeft_ = 0;
  landing_ = nullptr;
  try {
    detail::StepRun run(*this);
    detail::stepKinds()[step.action.index()].run(run, step.action);
  } catch (const std::exception& e) {
    // Writing a file or an engine call failed: nothing later can be trusted to mean the same.
    pending_.ok = false;
    pending_.fatal = true;
    pending_.message = e.what();
    framesLeft_ = 0;
  }
}

void Player::frameOfStep() {
  const Step& step = script_.steps[current_];
  const detail::StepKind& kind = detail::stepKinds()[step.action.index()];
  if (kind.frame) {
    detail::StepRun run(*this);
    if (!kind.frame(run, step.action)) {
      framesLeft_ = 0;
      return;
    }
  }
  session_.advance(1.0 / script_.fps);
  --framesLeft_;
}

StepResult Player::finish() {
  // Land exactly on the goal: a sum of frame steps may stop a hair short of the duration.
  if (landing_ && pending_.ok) landing_();
  landing_ = nullptr;
  StepResult r = std::move(pending_);
  pending_ = StepResult{};
  r.time = session_.time();
  if (r.ok && r.message.empty()) {
    r.message = stateLine();
    if (r.framesRendered > 1)
      r.message = std::to_string(r.framesRendered) + " frames; " + r.message;
  }
  if (r.fatal) stopped_ = true;
  ++current_;
  started_ = false;
  framesLeft_ = 0;
  return r;
}

StepResult Player::runStep(const ProgressFn& progress) {
  progress_ = progress;
  if (!started_) begin();
  while (framesLeft_ > 0) frameOfStep();
  StepResult r = finish();
  progress_ = nullptr;
  return r;
}

std::vector<StepResult> Player::advanceFrame() {
  std::vector<StepResult> out;
  while (!done()) {
    if (!started_) begin();
    if (framesLeft_ == 0) {
      out.push_back(finish());
      continue;
    }
    frameOfStep();
    if (framesLeft_ == 0) out.push_back(finish());
    break;
  }
  return out;
}

}  // namespace occ
