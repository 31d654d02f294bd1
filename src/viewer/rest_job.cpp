// The viewer's at-rest frame: the full-quality cast of a view that stopped moving, on a background
// thread, shown if the view is still the one it was cast for.
#include "src/viewer/viewer.hpp"

#include "engine/render/streamed_render.hpp"

#include <future>

namespace occ::viewer {

bool Viewer::startRestJob(const FramePlan& plan) {
  // Only a single node on screen (a transition is never at rest) whose map is in memory.
  const auto layers = session_.layers();
  if (layers.size() != 1 || session_.inTransition()) return false;
  std::shared_ptr<const StreamedMap> map = cache_.get(layers[0].node);
  if (!map) return false;
  rest_.active = true;
  rest_.key = input_.viewKey();
  rest_.plan = plan;
  rest_.started = now();
  const Camera cam = layers[0].camera;
  const int w = session_.options().width, h = session_.options().height;
  // The node's exposure scales the linear frame as Session::render does for one layer.
  const float scale = float(std::exp2(session_.node().exposure));
  RenderOptions ro = plan.options;
  rest_.cancel = false;
  ro.cancel = &rest_.cancel;
  // The tiles it will miss, asked for now: they decode while it casts.
  requestViewTiles(*map, cam, ro, w, h);
  Frame* out = &rest_.frame;
  TileUse* use = &rest_.use;
  bool* sharp = &rest_.sharp;
  rest_.done = std::async(std::launch::async, [map, cam, ro, w, h, scale, out, use, sharp] {
    // Never waits for tiles: what is missing is drawn coarser and requested (the window's next
    // frames publish it).
    out->width = w, out->height = h;
    *sharp = renderFrameStreaming(*map, cam, ro, *out, *use).sharp();
    if (scale != 1.0f)
      for (float& v : out->rgb) v *= scale;
    glfwPostEmptyEvent();  // wakes the event wait of idle() (thread-safe in GLFW)
  });
  return true;
}

void Viewer::collectRestJob() {
  if (!rest_.active || rest_.done.wait_for(std::chrono::seconds(0)) != std::future_status::ready)
    return;
  rest_.done.get();
  rest_.active = false;
  // Tiles the rest frame asked for appear in the next one (this thread drives the cache's frames).
  const bool sharp = rest_.sharp && !rest_.cancel;
  tiles_.publish();
  tiles_.endFrame();
  // Shown only if the view is still the one it was cast for (else the next rest casts anew).
  const FramePlan now_ = input_.plan();
  if (rest_.key == input_.viewKey() && now_.atRest && !rest_.cancel) {
    std::swap(frame_, rest_.frame);
    lastRenderMs_ = (now() - rest_.started) * 1e3;
    lastAtRest_ = true;
    ++casts_;
    input_.rendered(rest_.plan, sharp);
    lastInfo_ = SessionRenderInfo{};  // one layer, the current node's
    lastInfo_.layersRendered = 1;
    lastInfo_.drewTarget = true;
    lastInfo_.targetSharp = lastInfo_.sharp = sharp;
    frameDirty_ = true;
  }
}

}  // namespace occ::viewer
