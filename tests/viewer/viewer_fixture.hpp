// What the viewer's GL-free tests share: tiny in-memory maps (loads are instant, nothing touches
// the disk) and a session with its ViewerInput over a tour given as text.
#pragma once

#include "src/viewer/input.hpp"

#include "engine/render/camera.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <string>

namespace occ::test {

inline NodeCacheOptions tinyMaps() {
  NodeCacheOptions o;
  o.source.estimateBytes = [](const std::string&) { return std::int64_t(1) << 20; };
  o.source.load = [](const std::string&) {
    return EnvMap::allocate(Layout::fromDelta(LayoutKind::Cross, 0.2));
  };
  return o;
}

// A session of `tour` on a 320 x 180 frame and its ViewerInput.
struct ViewerRig {
  std::shared_ptr<const Tour> tour;
  std::unique_ptr<NodeCache> cache;
  std::unique_ptr<Session> session;
  std::unique_ptr<viewer::ViewerInput> input;

  explicit ViewerRig(std::shared_ptr<const Tour> t, viewer::InputConfig config = {})
      : tour(std::move(t)),
        cache(std::make_unique<NodeCache>(*tour, tinyMaps())),
        session(std::make_unique<Session>(tour, *cache, SessionOptions{320, 180})),
        input(std::make_unique<viewer::ViewerInput>(*session, config)) {}

  // Where a hotspot of the current node is on the frame.
  Vec2d pixelOf(int hotspot) const {
    const Hotspot& h = session->node().hotspots[std::size_t(hotspot)];
    auto p = projectToPixel(session->layers().back().camera, 320, 180,
                            viewDirection(degToRad(h.yaw), degToRad(h.pitch)));
    EXPECT_TRUE(p.has_value());
    return p.value_or(Vec2d(-1, -1));
  }
};

// The tour of a text (map files not checked: the maps are tinyMaps()).
inline std::shared_ptr<const Tour> tourOf(const char* text) {
  TourLoad l =
      parseTour(text, std::string(OCC_TEST_TMP) + "/viewer/tour.yaml", TourLoadOptions{false});
  EXPECT_TRUE(l.ok()) << joinDiagnostics(l.diagnostics);
  return std::make_shared<const Tour>(std::move(l.tour));
}

}  // namespace occ::test
