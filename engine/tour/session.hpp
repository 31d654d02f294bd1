// A walkthrough of a tour: the current node, the camera, the active transition. The session is
// the only driver of the ray caster in a tour (Pannellum's split: the renderer knows nothing of
// tours). Deterministic: time advances only through advance(dt), so a given input sequence gives
// the same cameras, transitions and frames whatever the machine (only render() waits on loads,
// and only for the map a transition goes to).
//
// Tiles (engine/render/streamed_render.hpp): by default every frame waits for the tiles it needs
// at its level (deterministic: the frames do not depend on timing or budget). With
// SessionOptions::waitForTiles false a frame never waits: what is missing is drawn from a coarser
// level and requested, and after the frame at most publishPerFrame loaded tiles appear (in a fixed
// order when publishInOrder, so that the refinement is reproducible). In that mode the session
// also prefetches, once the current node is reached, the tiles of each link's arrival view.
//
// Cameras are per node, in the node's panorama frame (degrees). Every camera move goes through
// occ::applyLimits with the node's limits. During a transition both nodes are rendered live:
// look input moves every layer, so the user can keep looking around; a new click or goto during
// a transition starts from what is on screen (the layers shown, with their cameras and weights
// as they are at that instant), so nothing jumps.
#pragma once

#include "engine/render/camera.hpp"
#include "engine/render/raycaster.hpp"
#include "engine/tour/node_cache.hpp"
#include "engine/tour/tour.hpp"
#include "engine/tour/transition.hpp"

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace occ {

struct SessionOptions {
  int width = 1280, height = 720;  // of the frames (picking and hotspot positions use it too)
  double pickRadius = 5.0;         // degrees: how far from a hotspot a click still picks it
  // A transition's target that is not in memory yet: render() waits for it (true), or shows the
  // source alone until the background thread has it (false; status() says "loading ...").
  bool waitForTarget = true;
  // At most this many layers on screen; interrupting transitions over and over merges the
  // faintest away (renormalising the rest) so a frame never costs more than this many renders.
  int maxLayers = 3;
  // Tiles: wait for every tile a frame needs (true), or stream (see above).
  bool waitForTiles = true;
  int publishPerFrame = 1 << 30;
  bool publishInOrder = false;
  // Streaming: request the tiles of each link's arrival view once the current node is reached.
  bool prefetchArrivalTiles = true;
};

// A hotspot's place on the current frame (hotspots behind the camera or outside the frame are
// not listed).
struct HotspotOnScreen {
  int index = -1;  // into the current node's hotspots
  std::string id;
  double x = 0.0, y = 0.0;  // pixel coordinates, origin top left (occ::projectToPixel)
  bool link = false;
};

// One node on screen: during a transition there are two or more, their weights summing to 1.
struct SessionLayer {
  int node = -1;
  Camera camera;  // as rendered (transition zoom included)
  double weight = 1.0;
};

struct SessionRenderInfo {
  int layersRendered = 0;
  bool waitedForLoad = false;  // render() blocked on the transition target's map
  bool mapMissing = false;     // a layer was skipped: its map failed or is not loaded
  std::int64_t tilesRead = 0;  // decoded during this frame (waiting, or published when streaming)
  double tileWaitSeconds = 0;  // spent waiting for tiles (waitForTiles)
  int tilesMissing = 0;        // streaming: tiles at their level the frame drew coarser
  bool sharp = true;           // every layer drew from its own level (nothing missing)
  bool drewTarget = false;     // the current node's map was drawn (from any level)
  bool targetSharp = false;    // ... and from its own level everywhere
  // Streaming: the level the current node's map was drawn from, and the level its view asks
  // for (coarser while that one's tiles are mostly loading); -1 when not drawn.
  int targetLevel = -1, targetViewLevel = -1;
  // Streaming: tiles that failed to decode since the last frame, each reported once.
  std::vector<std::string> tileErrors;
};

class Session {
 public:
  // Starts at the tour's start node with its own view (cut: no transition).
  Session(std::shared_ptr<const Tour> tour, NodeCache& cache, SessionOptions options = {});

  // ---- Input ------------------------------------------------------------------------------
  // Look at an absolute yaw/pitch of the current node (degrees), animated over `duration`
  // seconds (eased; 0 = at once). Yaw takes the shorter way round (inside the yaw arc, if any).
  void lookTo(double yaw, double pitch, double duration = 0.0);
  // Look by deltas (degrees), at once; stops a running lookTo animation where it is.
  void lookBy(double dyaw, double dpitch);
  // Field of view (degrees), animated over `duration`; zoomBy multiplies it at once.
  void zoomTo(double fov, double duration = 0.0);
  void zoomBy(double factor);
  // A click at a pixel: picks the hotspot nearest in angle within pickRadius; follows it if it
  // is a link, selects it if it is an info hotspot. Returns the hotspot's index in the current
  // node (before following), or -1 when nothing was picked.
  int click(double px, double py);
  // Follows a link hotspot of the current node by id. Returns false (and does nothing) for an
  // unknown id or an info hotspot (which it selects).
  bool follow(const std::string& hotspotId);
  // Goes to a node by id, with the target's own transition and its own view. Throws
  // std::invalid_argument "unknown node 'x' (did you mean 'y'?)".
  void goTo(const std::string& nodeId);
  void advance(double dt);  // seconds, >= 0 (negative or NaN is ignored)
  void resize(int width, int height);
  // An edited version of the same tour (occ view --edit: the same nodes in the same order and
  // the same maps; hotspots, views and north may differ): the walk stays where it is, its
  // cameras limited anew. std::invalid_argument when the node count differs.
  void replaceTour(std::shared_ptr<const Tour> tour);

  // ---- State -------------------------------------------------------------------------------
  const Tour& tour() const { return *tour_; }
  int currentNode() const { return target_.node; }  // the node walked to (during a transition too)
  const TourNode& node() const { return tour_->nodes[target_.node]; }
  // The current node's camera as the user controls it (no transition zoom).
  Camera camera() const { return target_.base; }
  bool inTransition() const { return transition_.has_value(); }
  double transitionProgress() const;  // 0..1, 1 when none
  // What is on screen now, faintest first, the current node last.
  std::vector<SessionLayer> layers() const;
  std::vector<HotspotOnScreen> hotspotsOnScreen() const;
  // The hotspot a click at this pixel would pick (-1 none), without acting on it.
  int pick(double px, double py) const;
  int selectedHotspot() const { return selected_; }  // the last info hotspot picked, -1 none
  // For the screen: "loading kitchen...", "kitchen: map failed to load: ...", or "".
  std::string status() const;
  const SessionOptions& options() const { return options_; }
  double time() const { return time_; }  // seconds advanced so far
  // Streaming: whether to request the tiles of each link's arrival view (SessionOptions).
  void setPrefetchArrivalTiles(bool on) { options_.prefetchArrivalTiles = on; }
  // Streaming: requests the tiles each link's arrival view needs at its level, once per node
  // reached (drawn at a quarter of the rays from what is resident, into scratch; requested, never
  // pinned). render() calls it after every streaming frame when prefetchArrivalTiles is on; a
  // renderer that draws drawnLayers() itself (the window's GPU path) calls it after its frame,
  // before the tile cache publishes.
  void prefetchArrivals(const RenderOptions& ro);

  // ---- Output ------------------------------------------------------------------------------
  // Renders what is on screen into `out` (options().width x height): linear HDR, each layer
  // scaled by its node's exposure (2^EV) and cross-faded by weight before any tone mapping. A
  // layer whose map failed is left out (the others renormalised); with none left the frame is
  // black and status() says why.
  SessionRenderInfo render(const RenderOptions& renderOptions, Frame& out);
  // The layers render() draws, for it and for renderers of their own (the window's GPU path):
  // those whose map is in memory (waiting for the current node's when waitForTarget), each with
  // its scale, its weight renormalised over them times 2^(its node's exposure). Sets info's
  // waitedForLoad, mapMissing and drewTarget as render() reports them.
  struct DrawnLayer {
    std::shared_ptr<const StreamedMap> map;
    SessionLayer layer;
    float scale = 1.0f;
    bool target = false;  // the current node's layer (the last)
  };
  std::vector<DrawnLayer> drawnLayers(SessionRenderInfo& info);

 private:
  struct View {
    int node = -1;
    Camera base;  // user-controlled, limited by the node's limits
  };
  struct SourceLayer {
    View view;
    double weight = 1.0;  // within the source composite
  };
  struct Transition {
    std::vector<SourceLayer> sources;  // what was on screen when it started
    TransitionSpec spec;
    double elapsed = 0.0;
    // Where a zoom-blend zooms towards: a world-frame direction (yaw, pitch), if any.
    std::optional<std::pair<double, double>> towardsWorld;
  };
  struct Animation {
    bool active = false;
    double from = 0.0, to = 0.0;  // yaw offset within the arc or plain yaw, pitch, or fov
    double fromPitch = 0.0, toPitch = 0.0;
    double elapsed = 0.0, duration = 0.0;
  };

  const ViewLimits& limitsOf(int node) const { return tour_->nodes[node].limits; }
  Camera limited(int node, const Camera& c) const;
  Camera displayed(const View& v, const TransitionFrame& f, bool isTarget) const;
  TransitionFrame frameNow() const;
  void startTransition(int target, const Camera& arrival, const TransitionSpec& spec,
                       std::optional<std::pair<double, double>> towardsWorld);
  void followIndex(int hotspot);
  void updateCache();
  Camera displayedTargetCamera() const;
  Camera arrivalCamera(int hotspot) const;
  TileUse& use(std::size_t k);

  std::shared_ptr<const Tour> tour_;
  NodeCache& cache_;
  SessionOptions options_;
  View target_;
  std::optional<Transition> transition_;
  Animation look_, zoom_;
  int selected_ = -1;
  double time_ = 0.0;
  Frame scratch_;  // one layer's render during a transition (kept: no per-frame allocation)
  std::vector<std::unique_ptr<TileUse>> uses_;  // per layer drawn, then the arrival probes
  int probed_ = -1;        // the node whose links' arrival tiles were requested
  std::string tileError_;  // the last tile that failed (status())
};

}  // namespace occ
