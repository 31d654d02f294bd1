// occ view --bench, the cold transition: from the start node to its first link's target, whose
// map is open (its coarse levels resident, as the background prefetch leaves it) but none of
// whose arrival-view tiles are cached. Times from the click to the first frame that draws from
// the target's texels, and to the first frame that draws the target from its own level everywhere
// (full sharpness), as JSON keys appended to the bench's line, with the time split by frame
// (cold_frames: when each frame ended, what it cost, whether it cast and what it drew).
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
  const double click = now();
  session_.follow(from.hotspots[link].id);
  double firstMs = -1, sharpMs = -1;
  int frames = 0;
  // The time split by frame: when it ended, what it cost, what it drew.
  std::string split;
  while (sharpMs < 0 && now() - click < 10.0) {
    const long casts = casts_;
    const double t0 = now();
    benchShow(last);
    glfwPollEvents();
    ++frames;
    const double ms = (now() - click) * 1e3;
    if (firstMs < 0 && lastInfo_.drewTarget) firstMs = ms;
    if (firstMs >= 0 && lastInfo_.targetSharp && session_.currentNode() == target) sharpMs = ms;
    // [ms since the click, ms of this frame, cast: 0 none, 1 in line, 2 the rest job's (its
    // cast ms), tiles read so far, drew the target, sharp]
    char f[160];
    std::snprintf(f, sizeof f, "%s[%.1f, %.1f, %d, %.1f, %lld, %d, %d]", split.empty() ? "" : ", ",
                  ms, (now() - t0) * 1e3,
                  casts_ == casts ? 0
                  : lastAtRest_   ? 2
                                  : 1,
                  casts_ == casts ? 0.0 : lastRenderMs_,
                  static_cast<long long>(tiles_.stats().tilesRead - before.tilesRead),
                  lastInfo_.drewTarget ? 1 : 0, lastInfo_.targetSharp ? 1 : 0);
    split += f;
  }
  const TileCache::Stats after = tiles_.stats();
  char buf[320];
  std::snprintf(buf, sizeof buf,
                ", \"cold_transition_to\": \"%s\", \"cold_first_target_frame_ms\": %.2f, "
                "\"cold_full_sharpness_ms\": %.2f, \"cold_transition_frames\": %d, "
                "\"cold_tiles_read\": %lld, \"tile_wait_ms\": 0.0",
                session_.tour().nodes[std::size_t(target)].id.c_str(), firstMs, sharpMs, frames,
                static_cast<long long>(after.tilesRead - before.tilesRead));
  // [t_ms, frame_ms, cast (0 none, 1 in line, 2 at rest), cast_ms, tiles_read, target, sharp]
  return buf + std::string(", \"cold_frames\": [") + split + "]";
}

}  // namespace occ::viewer
