#include "engine/play/player.hpp"

#include "engine/diag/format.hpp"
#include "engine/diag/suggest.hpp"
#include "engine/io/image.hpp"
#include "engine/io/path.hpp"
#include "engine/maps/map_file.hpp"
#include "engine/render/tonemap.hpp"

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

std::string fmtG(double v) {
  return formatNumber(v, 4);
}

std::string rgbText(const double* c) {
  return "[" + fmtG(c[0]) + ", " + fmtG(c[1]) + ", " + fmtG(c[2]) + "]";
}

// The frame number put into a pattern the loader checked (one %d / %Nd / %0Nd, '%%' for '%').
std::string framePath(const std::string& pattern, int n) {
  std::string out;
  for (size_t i = 0; i < pattern.size(); ++i) {
    if (pattern[i] != '%') {
      out += pattern[i];
      continue;
    }
    if (pattern[i + 1] == '%') {
      out += '%';
      ++i;
      continue;
    }
    size_t j = i + 1;
    const bool zero = pattern[j] == '0';
    int width = 0;
    while (std::isdigit((unsigned char)pattern[j])) width = width * 10 + (pattern[j++] - '0');
    std::string num = std::to_string(n);
    if (int(num.size()) < width) num.insert(0, size_t(width) - num.size(), zero ? '0' : ' ');
    out += num;
    i = j;  // the 'd'
  }
  return out;
}

void writeFrame(const Frame& f, const std::string& path) {
  createParentDirectories(path);
  if (fs::path(path).extension() == ".exr")
    writeFrameExr(f, 0.0, path);
  else
    writeFramePng(f, kDefaultExposureEv, kDefaultToneMap, path);
}

// A linear RGB EXR as a frame; throws std::runtime_error naming the file.
Frame readGolden(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec))
    throw std::runtime_error(path + ": no such file (write it with tools/update_goldens.sh)");
  FloatImage img = readImage(path, 3);
  Frame f;
  f.width = img.width;
  f.height = img.height;
  f.rgb = std::move(img.pixels);
  return f;
}

}  // namespace

std::unique_ptr<Playback> openPlayback(const Script& script) {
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
  NodeCacheOptions co;
  co.background = false;
  p->cache = std::make_unique<NodeCache>(*p->tour, co);
  SessionOptions so;
  so.width = script.width;
  so.height = script.height;
  so.waitForTarget = true;
  p->session = std::make_unique<Session>(p->tour, *p->cache, so);
  return p;
}

Player::Player(const Script& script, Session& session, NodeCache& cache, PlayOptions options)
    : script_(script), session_(session), cache_(cache), options_(std::move(options)) {
  render_ = qualityPreset(options_.quality.value_or(script_.quality));
  render_.threads = options_.threads;
  session_.resize(script_.width, script_.height);
}

bool Player::done() const { return stopped_ || current_ >= int(script_.steps.size()); }

int Player::framesFor(double seconds) const {
  return int(std::llround(std::max(0.0, seconds) * script_.fps));
}

std::string Player::outPath(const std::string& relative) const {
  const fs::path base = options_.outDir.empty() ? fs::path(script_.dir) : fs::path(options_.outDir);
  return (base / relative).lexically_normal().string();
}

std::string Player::stateLine() const {
  const Camera c = session_.camera();
  std::string s = session_.node().id + " yaw " + fmt1(c.yaw) + " pitch " + fmt1(c.pitch) +
                  " fov " + fmt1(c.fov);
  if (session_.inTransition())
    s += " (in transition, " + std::to_string(int(std::lround(100 * session_.transitionProgress()))) +
         "%)";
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
  landing_.reset();
  StepResult& r = pending_;
  const double dt = 1.0 / script_.fps;
  try {
    std::visit(
        [&](const auto& a) {
          using T = std::decay_t<decltype(a)>;
          if constexpr (std::is_same_v<T, LookStep>) {
            const Camera c = session_.camera();
            const double yaw = a.yaw.value_or(c.yaw), pitch = a.pitch.value_or(c.pitch);
            const int n = framesFor(a.duration);
            // A blocking look lasts whole frames: animate over exactly that time so that it ends
            // on the goal (an async one keeps its own duration).
            session_.lookTo(yaw, pitch, a.async ? a.duration : n * dt);
            if (!a.async && n > 0) {
              framesLeft_ = n;
              landing_ = Camera{yaw, pitch, c.fov};
            }
          } else if constexpr (std::is_same_v<T, ZoomStep>) {
            const int n = framesFor(a.duration);
            session_.zoomTo(a.fov, a.async ? a.duration : n * dt);
            if (!a.async && n > 0) {
              framesLeft_ = n;
              landing_ = Camera{0.0, 0.0, a.fov};
            }
          } else if constexpr (std::is_same_v<T, SnapshotStep>) {
            if (!renderNow(r)) return;
            const std::string path = outPath(a.path);
            writeFrame(frame_, path);
            r.written.push_back(path);
            r.framesRendered = 1;
            SnapshotImage img;
            img.path = path;
            img.label = a.path + " (" + session_.node().id + ")";
            img.width = frame_.width;
            img.height = frame_.height;
            toneMapToSrgb8(frame_, kDefaultExposureEv, kDefaultToneMap, img.rgb8);
            snapshots_.push_back(std::move(img));
          } else if constexpr (std::is_same_v<T, ClickStep>) {
            const std::string from = session_.node().id;
            const int i = session_.click(a.x + 0.5, a.y + 0.5);
            if (i < 0) {
              r.message = "nothing at (" + std::to_string(a.x) + ", " + std::to_string(a.y) +
                          "); " + stateLine();
            } else {
              const Hotspot& h = session_.tour().nodes[session_.tour().find(from)].hotspots[i];
              r.message = "picked '" + h.id + "'" +
                          (h.isLink() ? " to " + h.target : std::string(" (info)")) + "; " +
                          stateLine();
            }
          } else if constexpr (std::is_same_v<T, FollowStep>) {
            const TourNode& n = session_.node();
            const int i = n.findHotspot(a.hotspot);
            if (i < 0) {
              std::vector<std::string> ids;
              for (const auto& h : n.hotspots) ids.push_back(h.id);
              r.ok = false, r.fatal = true;
              r.message = "node '" + n.id + "' has no hotspot '" + a.hotspot + "'" +
                          didYouMean(a.hotspot, ids);
            } else if (!n.hotspots[i].isLink()) {
              r.ok = false, r.fatal = true;
              r.message = "hotspot '" + a.hotspot + "' of node '" + n.id +
                          "' is an info hotspot, not a link (click it to select it)";
            } else {
              session_.follow(a.hotspot);
            }
          } else if constexpr (std::is_same_v<T, WaitStep>) {
            framesLeft_ = framesFor(a.seconds);
          } else if constexpr (std::is_same_v<T, GotoStep>) {
            session_.goTo(a.node);
          } else if constexpr (std::is_same_v<T, RecordStep>) {
            framesTotal_ = framesLeft_ = framesFor(a.duration);
            frameNumber_ = 0;
          } else if constexpr (std::is_same_v<T, ExpectStep>) {
            std::vector<std::string> bad;
            const Camera c = session_.camera();
            constexpr double eps = 1e-9;  // a range's own ends hold despite rounding
            if (a.node && session_.node().id != *a.node)
              bad.push_back("node '" + *a.node + "'");
            if (a.yaw && !yawInArc(c.yaw, a.yaw->first - eps, a.yaw->second + eps))
              bad.push_back("yaw in [" + fmtG(a.yaw->first) + ", " + fmtG(a.yaw->second) + "]");
            if (a.pitch && !(c.pitch >= a.pitch->first - eps && c.pitch <= a.pitch->second + eps))
              bad.push_back("pitch in [" + fmtG(a.pitch->first) + ", " + fmtG(a.pitch->second) + "]");
            if (a.fov && !(c.fov >= a.fov->first - eps && c.fov <= a.fov->second + eps))
              bad.push_back("fov in [" + fmtG(a.fov->first) + ", " + fmtG(a.fov->second) + "]");
            if (a.inTransition && session_.inTransition() != *a.inTransition)
              bad.push_back(*a.inTransition ? "in transition" : "not in transition");
            if (a.selected) {
              const int sel = session_.selectedHotspot();
              const std::string now = sel >= 0 ? session_.node().hotspots[sel].id : "";
              if (now != *a.selected)
                bad.push_back(a.selected->empty() ? "nothing selected"
                                                  : "'" + *a.selected + "' selected");
            }
            if (!a.visible.empty()) {
              const auto on = session_.hotspotsOnScreen();
              std::vector<std::string> missing;
              for (const auto& id : a.visible)
                if (std::none_of(on.begin(), on.end(),
                                 [&](const HotspotOnScreen& h) { return h.id == id; }))
                  missing.push_back(id);
              if (!missing.empty()) {
                std::string list, seen;
                for (const auto& m : missing) list += (list.empty() ? "'" : ", '") + m + "'";
                for (const auto& h : on) seen += (seen.empty() ? "'" : ", '") + h.id + "'";
                bad.push_back("hotspot " + list + " on screen (on screen: " +
                              (seen.empty() ? "none" : seen) + ")");
              }
            }
            if (!bad.empty()) {
              std::string msg = "expected ";
              for (size_t k = 0; k < bad.size(); ++k) msg += (k ? ", " : "") + bad[k];
              r.ok = false;
              r.message = msg + "; saw " + stateLine();
            }
          } else if constexpr (std::is_same_v<T, ExpectPixelStep>) {
            if (!renderNow(r)) return;
            r.framesRendered = 1;
            const float* p = frame_.pixel(a.x, a.y);
            const double seen[3] = {p[0], p[1], p[2]};
            double worst = 0.0;
            for (int c = 0; c < 3; ++c) {
              const double d = std::abs(seen[c] - a.rgb[c]);
              worst = std::isnan(d) ? INFINITY : std::max(worst, d);
            }
            if (!(worst <= a.tolerance)) {
              r.ok = false;
              r.message = "expected pixel (" + std::to_string(a.x) + ", " + std::to_string(a.y) +
                          ") = " + rgbText(a.rgb.data()) + " +- " + fmtG(a.tolerance) +
                          " (linear), saw " + rgbText(seen) + " (off by " + fmtG(worst) +
                          "); " + stateLine();
            } else {
              r.message = "pixel " + rgbText(seen) + "; " + stateLine();
            }
          } else if constexpr (std::is_same_v<T, ExpectImageStep>) {
            Frame g;
            if (!options_.updateGoldens) {
              // The golden first: a missing one fails without loading a map to render.
              try {
                g = readGolden(a.golden);
              } catch (const std::exception& e) {
                r.ok = false;
                r.message = e.what();
                return;
              }
            }
            if (!renderNow(r)) return;
            r.framesRendered = 1;
            if (options_.updateGoldens) {
              createParentDirectories(a.golden);
              writeFrameExr(frame_, 0.0, a.golden);
              r.written.push_back(a.golden);
              r.message = "wrote golden " + a.golden;
              return;
            }
            if (g.width != frame_.width || g.height != frame_.height) {
              r.ok = false;
              r.message = a.golden + " is " + std::to_string(g.width) + "x" +
                          std::to_string(g.height) + ", the frame " + std::to_string(frame_.width) +
                          "x" + std::to_string(frame_.height);
              return;
            }
            // RMSE of the two images as shown (see ExpectImageStep), and a difference image of
            // the same values (scaled 4x, so a 0.05 error is a visible grey).
            Frame diff;
            diff.width = g.width;
            diff.height = g.height;
            diff.rgb.resize(g.rgb.size());
            double sum = 0.0;
            for (size_t k = 0; k < g.rgb.size(); ++k) {
              const double d = double(toneMapValue(frame_.rgb[k], kDefaultToneMap)) -
                               toneMapValue(g.rgb[k], kDefaultToneMap);
              sum += d * d;
              diff.rgb[k] = float(std::min(1.0, 4.0 * std::abs(d)));
            }
            const double rmse = std::sqrt(sum / double(std::max<size_t>(1, g.rgb.size())));
            r.rmse = rmse;
            if (!(rmse <= a.maxRmse)) {
              const std::string stem = fs::path(a.golden).stem().string();
              const std::string diffPath = outPath(stem + ".diff.png");
              const std::string actualPath = outPath(stem + ".actual.exr");
              createParentDirectories(diffPath);
              writeFramePng(diff, 0.0, ToneMap::Clamp, diffPath);
              writeFrameExr(frame_, 0.0, actualPath);
              r.written.push_back(diffPath);
              r.written.push_back(actualPath);
              r.ok = false;
              r.message = "expected " + a.goldenAsWritten + " within RMSE " + fmtG(a.maxRmse) +
                          ", saw RMSE " + fmtG(rmse) + " (difference image " + diffPath +
                          ", frame " + actualPath + ")";
            } else {
              r.message = "RMSE " + fmtG(rmse) + " against " + a.goldenAsWritten + "; " + stateLine();
            }
          }
        },
        step.action);
  } catch (const std::exception& e) {
    // Writing a file or an engine call failed: nothing later can be trusted to mean the same.
    r.ok = false;
    r.fatal = true;
    r.message = e.what();
    framesLeft_ = 0;
  }
}

void Player::frameOfStep() {
  const Step& step = script_.steps[current_];
  if (const auto* rec = std::get_if<RecordStep>(&step.action)) {
    try {
      if (!renderNow(pending_)) {
        framesLeft_ = 0;
        return;
      }
      const std::string path = outPath(framePath(rec->pattern, frameNumber_));
      writeFrame(frame_, path);
      pending_.written.push_back(path);
      ++pending_.framesRendered;
    } catch (const std::exception& e) {
      pending_.ok = false;
      pending_.fatal = true;
      pending_.message = e.what();
      framesLeft_ = 0;
      return;
    }
    ++frameNumber_;
    if (progress_) progress_(double(frameNumber_) / std::max(1, framesTotal_));
  }
  session_.advance(1.0 / script_.fps);
  --framesLeft_;
}

StepResult Player::finish() {
  if (landing_ && pending_.ok) {
    // Land exactly on the goal: a sum of frame steps may stop a hair short of the duration.
    const Step& step = script_.steps[current_];
    if (std::holds_alternative<LookStep>(step.action))
      session_.lookTo(landing_->yaw, landing_->pitch, 0.0);
    else
      session_.zoomTo(landing_->fov, 0.0);
  }
  landing_.reset();
  StepResult r = std::move(pending_);
  pending_ = StepResult{};
  r.time = session_.time();
  if (r.ok && r.message.empty()) {
    r.message = stateLine();
    if (r.framesRendered > 1) r.message = std::to_string(r.framesRendered) + " frames; " + r.message;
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
