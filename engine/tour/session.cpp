#include "engine/tour/session.hpp"

#include "engine/diag/suggest.hpp"
#include "engine/render/streamed_render.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace occ {

namespace {

// Yaw along the arc [from, to]: the offset from `from`, in [0, 360). Animating the offset keeps a
// lookTo inside a partial panorama's arc, where the shorter way round may leave it.
double arcPosition(double yaw, double from) {
  double d = wrapDegrees(yaw - from);
  if (d < 0.0) d += 360.0;
  return d;
}

// The node's limits with the FOV freed to the hard range: a transition's zoom is an effect on
// top of the user's camera and may go beyond the node's zoom limits for a moment, but it never
// turns a partial panorama past its yaw arc or pitch limits.
ViewLimits transitionLimits(const ViewLimits& node) {
  ViewLimits l = node;
  const ViewLimits hard = hardLimits();
  l.fovMin = hard.fovMin;
  l.fovMax = hard.fovMax;
  return l;
}

double angleBetween(const Vec3d& a, const Vec3d& b) {
  // atan2 of |a x b| and a.b: accurate at small angles, where acos(dot) is not.
  return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

Vec3d hotspotDirection(const Hotspot& h) {
  return viewDirection(degToRad(h.yaw), degToRad(h.pitch));
}

}  // namespace

Session::Session(std::shared_ptr<const Tour> tour, NodeCache& cache, SessionOptions options)
    : tour_(std::move(tour)), cache_(cache), options_(options) {
  if (!tour_ || tour_->nodes.empty()) throw std::invalid_argument("session: the tour has no nodes");
  if (cache_.size() != int(tour_->nodes.size()))
    throw std::invalid_argument("session: the node cache has " + std::to_string(cache_.size()) +
                                " nodes, the tour " + std::to_string(tour_->nodes.size()));
  options_.width = std::max(1, options_.width);
  options_.height = std::max(1, options_.height);
  options_.maxLayers = std::max(2, options_.maxLayers);
  target_.node = tour_->start;
  target_.base = limited(target_.node, node().view);
  // Streaming (the window): the transition layer's frame is made now, not at the first
  // transition, whose first frame would otherwise fault its pages in (12 MiB at 1280 x 800:
  // 30-40 ms of the cast on this 2-core virtual machine).
  if (!options_.waitForTiles) {
    scratch_.width = options_.width, scratch_.height = options_.height;
    scratch_.rgb.assign(std::size_t(options_.width) * options_.height * 3, 0.0f);
  }
  updateCache();
}

Camera Session::limited(int n, const Camera& c) const {
  return applyLimits(c, limitsOf(n));
}

TransitionFrame Session::frameNow() const {
  if (!transition_) return {1.0, 1.0, 0.0, 1.0};
  return evaluateTransition(
      transition_->spec.type,
      occ::transitionProgress(transition_->elapsed, transition_->spec.duration));
}

double Session::transitionProgress() const {
  if (!transition_) return 1.0;
  return occ::transitionProgress(transition_->elapsed, transition_->spec.duration);
}

Camera Session::displayed(const View& v, const TransitionFrame& f, bool isTarget) const {
  Camera c = v.base;
  if (isTarget) {
    c.fov *= f.targetZoom;
  } else {
    if (transition_ && transition_->towardsWorld && f.sourceTurn > 0.0) {
      // Turn towards the hotspot, given in the world frame: into this layer's panorama frame.
      const double localYaw = transition_->towardsWorld->first - tour_->nodes[v.node].north;
      c.yaw += f.sourceTurn * wrapDegrees(localYaw - c.yaw);
      c.pitch += f.sourceTurn * (transition_->towardsWorld->second - c.pitch);
    }
    c.fov *= f.sourceZoom;
  }
  return applyLimits(c, transitionLimits(limitsOf(v.node)));
}

Camera Session::displayedTargetCamera() const {
  return displayed(target_, frameNow(), true);
}

std::vector<SessionLayer> Session::layers() const {
  std::vector<SessionLayer> out;
  const TransitionFrame f = frameNow();
  if (transition_) {
    for (const auto& s : transition_->sources)
      out.push_back({s.view.node, displayed(s.view, f, false), s.weight * (1.0 - f.targetWeight)});
  }
  out.push_back({target_.node, displayed(target_, f, true), transition_ ? f.targetWeight : 1.0});
  return out;
}

// ---- Input ----------------------------------------------------------------------------------

void Session::lookTo(double yaw, double pitch, double duration) {
  const Camera goal = limited(target_.node, {yaw, pitch, target_.base.fov});
  if (!(duration > 0.0)) {
    look_.active = false;
    target_.base = limited(target_.node, {goal.yaw, goal.pitch, target_.base.fov});
    return;
  }
  look_ = {};
  look_.active = true;
  look_.duration = duration;
  const auto& arc = limitsOf(target_.node).yaw;
  if (arc) {
    look_.from = arcPosition(target_.base.yaw, arc->first);
    look_.to = arcPosition(goal.yaw, arc->first);
  } else {
    look_.from = target_.base.yaw;
    look_.to = target_.base.yaw + wrapDegrees(goal.yaw - target_.base.yaw);
  }
  look_.fromPitch = target_.base.pitch;
  look_.toPitch = goal.pitch;
}

void Session::lookBy(double dyaw, double dpitch) {
  if (!std::isfinite(dyaw) || !std::isfinite(dpitch)) return;
  look_.active = false;
  auto move = [&](View& v) {
    v.base = limited(v.node, {v.base.yaw + dyaw, v.base.pitch + dpitch, v.base.fov});
  };
  move(target_);
  if (transition_)
    for (auto& s : transition_->sources) move(s.view);
}

void Session::zoomTo(double fov, double duration) {
  const double goal = limited(target_.node, {target_.base.yaw, target_.base.pitch, fov}).fov;
  if (!(duration > 0.0)) {
    zoom_.active = false;
    target_.base.fov = goal;
    return;
  }
  zoom_ = {};
  zoom_.active = true;
  zoom_.duration = duration;
  zoom_.from = target_.base.fov;
  zoom_.to = goal;
}

void Session::zoomBy(double factor) {
  if (!(factor > 0.0) || !std::isfinite(factor)) return;
  zoom_.active = false;
  auto zoom = [&](View& v) {
    v.base = limited(v.node, {v.base.yaw, v.base.pitch, v.base.fov * factor});
  };
  zoom(target_);
  if (transition_)
    for (auto& s : transition_->sources) zoom(s.view);
}

int Session::pick(double px, double py) const {
  const Camera cam = displayedTargetCamera();
  const Vec3d ray = pixelRay(cam, options_.width, options_.height, px, py);
  int best = -1;
  double bestAngle = degToRad(options_.pickRadius);
  const auto& hs = node().hotspots;
  for (int i = 0; i < int(hs.size()); ++i) {
    const double a = angleBetween(ray, hotspotDirection(hs[i]));
    if (a <= bestAngle) {
      bestAngle = a;
      best = i;
    }
  }
  return best;
}

int Session::click(double px, double py) {
  const int i = pick(px, py);
  if (i < 0) return -1;
  if (node().hotspots[i].isLink())
    followIndex(i);
  else
    selected_ = i;
  return i;
}

bool Session::follow(const std::string& hotspotId) {
  const int i = node().findHotspot(hotspotId);
  if (i < 0) return false;
  if (!node().hotspots[i].isLink()) {
    selected_ = i;
    return false;
  }
  followIndex(i);
  return true;
}

Camera Session::arrivalCamera(int i) const {
  const TourNode& from = node();
  const Hotspot& h = from.hotspots[i];
  const TourNode& to = tour_->nodes[h.targetIndex];
  // The direction of travel in the world frame: between the positions when both nodes have one,
  // else the hotspot's direction turned by the source's north.
  double travelYaw = h.yaw + from.north;
  if (from.position && to.position)
    if (auto d = worldDirection(*from.position, *to.position)) travelYaw = d->first;
  Camera arrival{travelYaw - to.north, to.view.pitch, target_.base.fov};
  if (h.targetView.yaw) arrival.yaw = *h.targetView.yaw;
  if (h.targetView.pitch) arrival.pitch = *h.targetView.pitch;
  if (h.targetView.fov) arrival.fov = *h.targetView.fov;
  return limited(h.targetIndex, arrival);
}

void Session::followIndex(int i) {
  const TourNode& from = node();
  const Hotspot& h = from.hotspots[i];
  const TourNode& to = tour_->nodes[h.targetIndex];
  selected_ = -1;
  startTransition(h.targetIndex, arrivalCamera(i), h.transition.value_or(to.transition),
                  std::make_pair(h.yaw + from.north, h.pitch));
}

void Session::goTo(const std::string& nodeId) {
  const int t = tour_->find(nodeId);
  if (t < 0) {
    std::vector<std::string> ids;
    for (const auto& n : tour_->nodes) ids.push_back(n.id);
    throw std::invalid_argument("unknown node '" + nodeId + "'" + didYouMean(nodeId, ids));
  }
  selected_ = -1;
  const TourNode& to = tour_->nodes[t];
  startTransition(t, limited(t, to.view), to.transition, std::nullopt);
}

void Session::startTransition(int target, const Camera& arrival, const TransitionSpec& spec,
                              std::optional<std::pair<double, double>> towardsWorld) {
  look_.active = false;
  zoom_.active = false;
  const bool instant = spec.type == TransitionType::Cut || !(spec.duration > 0.0);
  if (instant) {
    transition_.reset();
  } else {
    // The new source is what is on screen now, each layer frozen with the camera it shows (the
    // old transition's zoom included) and the weight it has: at t = 0 the frame is unchanged.
    Transition t;
    for (const auto& l : layers())
      if (l.weight > 1e-9) t.sources.push_back({{l.node, l.camera}, l.weight});
    while (int(t.sources.size()) > options_.maxLayers - 1) {
      auto faintest = std::min_element(
          t.sources.begin(), t.sources.end(),
          [](const SourceLayer& a, const SourceLayer& b) { return a.weight < b.weight; });
      t.sources.erase(faintest);
    }
    double sum = 0.0;
    for (const auto& s : t.sources) sum += s.weight;
    for (auto& s : t.sources) s.weight /= sum;
    t.spec = spec;
    t.towardsWorld = towardsWorld;
    transition_ = std::move(t);
  }
  target_ = {target, arrival};
  updateCache();
}

void Session::advance(double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt)) return;
  time_ += dt;
  if (look_.active) {
    look_.elapsed += dt;
    const double t = occ::transitionProgress(look_.elapsed, look_.duration);
    const double e = easeInOut(t);
    double yaw = look_.from + e * (look_.to - look_.from);
    if (const auto& arc = limitsOf(target_.node).yaw) yaw += arc->first;
    const double pitch = look_.fromPitch + e * (look_.toPitch - look_.fromPitch);
    target_.base = limited(target_.node, {yaw, pitch, target_.base.fov});
    if (t >= 1.0) look_.active = false;
  }
  if (zoom_.active) {
    zoom_.elapsed += dt;
    const double t = occ::transitionProgress(zoom_.elapsed, zoom_.duration);
    const double e = easeInOut(t);
    target_.base = limited(target_.node, {target_.base.yaw, target_.base.pitch,
                                          zoom_.from + e * (zoom_.to - zoom_.from)});
    if (t >= 1.0) zoom_.active = false;
  }
  if (transition_) {
    transition_->elapsed += dt;
    if (occ::transitionProgress(transition_->elapsed, transition_->spec.duration) >= 1.0) {
      transition_.reset();
      updateCache();
    }
  }
}

void Session::resize(int width, int height) {
  options_.width = std::max(1, width);
  options_.height = std::max(1, height);
}

void Session::replaceTour(std::shared_ptr<const Tour> tour) {
  if (!tour || tour->nodes.size() != tour_->nodes.size())
    throw std::invalid_argument("session: an edited tour must keep its nodes");
  tour_ = std::move(tour);
  target_.base = limited(target_.node, target_.base);
  if (selected_ >= int(node().hotspots.size())) selected_ = -1;
}

void Session::updateCache() {
  std::vector<int> pinned;
  for (const auto& l : layers()) pinned.push_back(l.node);
  cache_.setPinned(pinned);
  // The current node first (so a cold start loads it at once), then its link targets in the
  // order the file lists them.
  std::vector<int> next{target_.node};
  for (const auto& h : node().hotspots)
    if (h.isLink() && std::find(next.begin(), next.end(), h.targetIndex) == next.end())
      next.push_back(h.targetIndex);
  cache_.prefetch(next);
}

// ---- State ----------------------------------------------------------------------------------

std::vector<HotspotOnScreen> Session::hotspotsOnScreen() const {
  std::vector<HotspotOnScreen> out;
  const Camera cam = displayedTargetCamera();
  const auto& hs = node().hotspots;
  for (int i = 0; i < int(hs.size()); ++i) {
    const auto p = projectToPixel(cam, options_.width, options_.height, hotspotDirection(hs[i]));
    if (!p || p->x < 0.0 || p->y < 0.0 || p->x > options_.width || p->y > options_.height) continue;
    out.push_back({i, hs[i].id, p->x, p->y, hs[i].isLink()});
  }
  return out;
}

std::string Session::status() const {
  const TourNode& n = node();
  switch (cache_.status(target_.node)) {
    case NodeStatus::Ready:
      return tileError_;
    case NodeStatus::Failed:
      return n.id + ": map failed to load: " + cache_.error(target_.node);
    default:
      return "loading " + n.id + "...";
  }
}

// ---- Output ---------------------------------------------------------------------------------

TileUse& Session::use(std::size_t k) {
  while (uses_.size() <= k) uses_.push_back(std::make_unique<TileUse>());
  return *uses_[k];
}

void Session::prefetchArrivals(const RenderOptions& ro) {
  // Drawn at a quarter of the rays: pixel duplication picks the same level.
  if (probed_ == target_.node || transition_) return;
  RenderOptions probe = ro;
  probe.pixelDuplication = true;
  probe.supersamples = 1;
  bool all = true;
  const auto& hs = node().hotspots;
  for (int i = 0; i < int(hs.size()); ++i) {
    if (!hs[i].isLink()) continue;
    // Opened by the background thread (get queues it), or here when the cache has none.
    const auto map =
        cache_.background() ? cache_.get(hs[i].targetIndex) : cache_.wait(hs[i].targetIndex);
    if (!map) {
      all = all && cache_.status(hs[i].targetIndex) == NodeStatus::Failed;
      continue;
    }
    TileUse& u = use(std::size_t(options_.maxLayers));  // the probes' own
    scratch_.width = options_.width;
    scratch_.height = options_.height;
    renderFrame(*map, arrivalCamera(i), probe, scratch_, u);
    cache_.tiles().request(*map, u.missed());
  }
  if (all) probed_ = target_.node;
}

std::vector<Session::DrawnLayer> Session::drawnLayers(SessionRenderInfo& info) {
  const auto ls = layers();
  std::vector<DrawnLayer> drawn;
  double total = 0.0;
  for (const auto& l : ls) {
    if (!(l.weight > 0.0)) continue;
    const bool isTarget = &l == &ls.back();
    std::shared_ptr<const StreamedMap> map;
    if (isTarget && options_.waitForTarget) {
      if (cache_.status(l.node) != NodeStatus::Ready && cache_.status(l.node) != NodeStatus::Failed)
        info.waitedForLoad = true;
      map = cache_.wait(l.node);
    } else {
      map = cache_.get(l.node);
    }
    if (!map) {
      info.mapMissing = true;
      continue;
    }
    if (isTarget) info.drewTarget = true;
    drawn.push_back({std::move(map), l, 1.0f, isTarget});
    total += l.weight;
  }
  // Cross-fade in linear HDR with each node's exposure, weights renormalised over the layers
  // actually drawn (a failed map drops out instead of fading to black).
  for (DrawnLayer& d : drawn)
    d.scale = float(d.layer.weight / total * std::exp2(tour_->nodes[d.layer.node].exposure));
  return drawn;
}

SessionRenderInfo Session::render(const RenderOptions& ro, Frame& out) {
  SessionRenderInfo info;
  TileCache& tiles = cache_.tiles();
  const TileCache::Stats before = tiles.stats();
  const int w = options_.width, h = options_.height;
  const std::size_t n = std::size_t(w) * h * 3;
  std::vector<DrawnLayer> drawn = drawnLayers(info);
  out.width = w;
  out.height = h;
  if (drawn.empty()) out.rgb.assign(n, 0.0f);
  for (size_t k = 0; k < drawn.size(); ++k) {
    const SessionLayer& l = drawn[k].layer;
    const StreamedMap& map = *drawn[k].map;
    const float scale = drawn[k].scale;
    Frame& f = k == 0 ? out : scratch_;
    f.width = w, f.height = h;
    TileUse& u = use(k);
    const bool target = l.node == target_.node && drawn[k].target;
    if (options_.waitForTiles) {
      const WaitedFrame wf = renderFrameWaiting(map, l.camera, ro, f, u);
      info.tileWaitSeconds += wf.waitSeconds;
      if (target) info.targetSharp = u.missed().empty();
    } else {
      const StreamedFrame sf = renderFrameStreaming(map, l.camera, ro, f, u);
      info.tilesMissing += sf.missing;
      if (target) {
        info.targetSharp = sf.sharp();
        info.targetLevel = sf.level, info.targetViewLevel = sf.viewLevel;
      }
    }
    if (k == 0) {
      if (scale != 1.0f)
        for (auto& v : out.rgb) v *= scale;
    } else {
      for (std::size_t i = 0; i < n; ++i) out.rgb[i] += scale * scratch_.rgb[i];
    }
    ++info.layersRendered;
  }
  info.sharp = info.tilesMissing == 0 && !info.mapMissing;
  drawn.clear();
  if (!options_.waitForTiles) {
    if (options_.prefetchArrivalTiles) prefetchArrivals(ro);
    info.tilesRead = tiles.publish(options_.publishPerFrame, options_.publishInOrder);
    info.tileErrors = tiles.takeErrors();
    if (!info.tileErrors.empty()) tileError_ = info.tileErrors.back();
  }
  tiles.endFrame();
  if (options_.waitForTiles) info.tilesRead = tiles.stats().tilesRead - before.tilesRead;
  return info;
}

}  // namespace occ
