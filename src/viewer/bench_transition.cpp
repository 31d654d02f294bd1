// occ view --bench, the cold transition: from the start node to its first link's target, whose
// map is open (its coarse levels resident, as the background prefetch leaves it) but none of
// whose arrival-view tiles are cached. Times from the click to the first frame that draws from
// the target's texels, and to the first frame that draws the target from its own level everywhere
// (full sharpness), as JSON keys appended to the bench's line.
#include "src/viewer/viewer.hpp"

#include <cstdio>
#include <string>

namespace occ::viewer {

std::string Viewer::benchColdTransition() {
  const TourNode& from = session_.node();
  int link = -1;
  for (int i = 0; i < int(from.hotspots.size()) && link < 0; ++i)
    if (from.hotspots[i].isLink() && from.hotspots[i].targetIndex != session_.currentNode())
      link = i;
  if (link < 0) return ", \"cold_transition\": null";
  const int target = from.hotspots[link].targetIndex;
  const double t00 = now();
  // The neighbour's map opens in the background (its coarse levels): wait for that, at most 10 s.
  while (cache_.status(target) != NodeStatus::Ready &&
         cache_.status(target) != NodeStatus::Failed && now() - t00 < 10.0) {
    cache_.get(target);
    glfwWaitEventsTimeout(0.01);
  }
  const TileCache::Stats before = tiles_.stats();
  double last = now();
  auto show = [&] {
    const double t = now(), dt = t - last;
    last = t;
    frame(dt);
    glfwSwapBuffers(window_);
    glFinish();
  };
  const double click = now();
  session_.follow(from.hotspots[link].id);
  double firstMs = -1, sharpMs = -1;
  int frames = 0;
  while (sharpMs < 0 && now() - click < 10.0) {
    show();
    glfwPollEvents();
    ++frames;
    const double ms = (now() - click) * 1e3;
    if (firstMs < 0 && lastInfo_.drewTarget) firstMs = ms;
    if (firstMs >= 0 && lastInfo_.targetSharp && session_.currentNode() == target) sharpMs = ms;
  }
  const TileCache::Stats after = tiles_.stats();
  char buf[320];
  std::snprintf(buf, sizeof buf,
                ", \"cold_transition_to\": \"%s\", \"cold_first_target_frame_ms\": %.2f, "
                "\"cold_full_sharpness_ms\": %.2f, \"cold_transition_frames\": %d, "
                "\"cold_tiles_read\": %lld, \"tile_wait_ms\": 0.0",
                session_.tour().nodes[std::size_t(target)].id.c_str(), firstMs, sharpMs, frames,
                static_cast<long long>(after.tilesRead - before.tilesRead));
  return buf;
}

}  // namespace occ::viewer
