// The walkthrough: arrival views, transitions (t = 0, 1, duration 0, interrupted, A -> B -> A),
// picking, hotspots on screen, animated looks, failing maps, determinism.
#include "engine/tour/session.hpp"

#include "tests/tour/test_maps.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace occ;
using occ::test::FakeMaps;

namespace {

const char* kTour = R"(occ_tour: 1
defaults:
  transition: {type: blend, duration: 1}
nodes:
  - id: a
    map: maps/c1.exr
    view: {yaw: 10, pitch: 5, fov: 80}
    limits: {pitch: [-60, 60]}
    hotspots:
      - {id: to-b, target: b, yaw: 75, pitch: -5}
      - {id: info, text: hello, yaw: -40, pitch: 0}
      - {id: to-z, target: z, yaw: 150, pitch: 0}
      - {id: to-c, target: c, yaw: -120, pitch: 0}
  - id: b
    map: maps/c3.exr
    north: 90
    exposure: 1
    view: {yaw: 0, pitch: 0, fov: 70}
    hotspots:
      - {id: to-a, target: a, yaw: 20, pitch: 0, target_view: {yaw: 100}}
      - {id: to-c, target: c, yaw: 120, pitch: 0, transition: {type: cut}}
  - id: c
    map: maps/fail.exr
    hotspots: [{id: to-a, target: a, yaw: 0, pitch: 0}]
  - id: z
    map: maps/c5.exr
    transition: {type: zoom-blend, duration: 2}
    view: {fov: 60}
    hotspots: [{id: to-a, target: a, yaw: 0, pitch: 0}]
  - id: instant
    map: maps/c7.exr
    transition: {type: blend, duration: 0}
  - id: arc
    map: maps/c2.exr
    limits: {yaw: [-90, 90]}
    view: {yaw: -80}
)";

std::shared_ptr<const Tour> loadTestTour(const char* text = kTour) {
  TourLoadOptions lo;
  lo.checkMapFiles = false;  // the maps come from FakeMaps
  TourLoad l = parseTour(text, std::string(OCC_TEST_TMP) + "/session/tour.yaml", lo);
  EXPECT_TRUE(l.ok()) << joinDiagnostics(l.diagnostics);
  return std::make_shared<const Tour>(std::move(l.tour));
}

struct Fixture {
  FakeMaps fake;
  std::shared_ptr<const Tour> tour;
  std::unique_ptr<NodeCache> cache;
  std::unique_ptr<Session> s;
  explicit Fixture(const char* text = kTour, bool background = false) {
    tour = loadTestTour(text);
    NodeCacheOptions o;
    o.source = fake.source();
    o.background = background;
    cache = std::make_unique<NodeCache>(*tour, o);
    SessionOptions so;
    so.width = 64;
    so.height = 48;
    s = std::make_unique<Session>(tour, *cache, so);
  }
};

double weightOf(const Session& s, int node) {
  double w = 0;
  for (const auto& l : s.layers())
    if (l.node == node) w += l.weight;
  return w;
}

double sumWeights(const Session& s) {
  double w = 0;
  for (const auto& l : s.layers()) w += l.weight;
  return w;
}

float centre(const Frame& f) { return f.pixel(f.width / 2, f.height / 2)[0]; }

TEST(Session, StartsAtTheStartNodeWithItsOwnView) {
  Fixture f;
  EXPECT_EQ(f.s->node().id, "a");
  EXPECT_FALSE(f.s->inTransition());
  EXPECT_DOUBLE_EQ(f.s->camera().yaw, 10.0);
  EXPECT_DOUBLE_EQ(f.s->camera().pitch, 5.0);
  EXPECT_DOUBLE_EQ(f.s->camera().fov, 80.0);
  ASSERT_EQ(f.s->layers().size(), 1u);
  EXPECT_DOUBLE_EQ(f.s->layers()[0].weight, 1.0);
}

TEST(Session, FollowKeepsTheDirectionOfTravelThroughEachNodesNorth) {
  Fixture f;
  ASSERT_TRUE(f.s->follow("to-b"));
  EXPECT_EQ(f.s->node().id, "b");
  // World direction of travel: 75 (a's north 0); in b's panorama (north 90): -15. Pitch: b's
  // own view; fov: kept from a.
  EXPECT_DOUBLE_EQ(f.s->camera().yaw, -15.0);
  EXPECT_DOUBLE_EQ(f.s->camera().pitch, 0.0);
  EXPECT_DOUBLE_EQ(f.s->camera().fov, 80.0);
  EXPECT_FALSE(f.s->follow("nope"));
  EXPECT_EQ(f.s->node().id, "b");
}

TEST(Session, TargetViewWinsOnArrival) {
  Fixture f;
  f.s->follow("to-b");
  f.s->advance(1.0);
  f.s->lookTo(33, 12);
  ASSERT_TRUE(f.s->follow("to-a"));
  EXPECT_DOUBLE_EQ(f.s->camera().yaw, 100.0);  // target_view.yaw
  EXPECT_DOUBLE_EQ(f.s->camera().pitch, 5.0);  // a's own view pitch
}

TEST(Session, ArrivalFromPositions) {
  Fixture f(R"(occ_tour: 1
nodes:
  - {id: p, map: maps/c1.exr, position: [0, 0, 0], north: 0,
     hotspots: [{id: go, target: q, yaw: 0, pitch: 0}]}
  - {id: q, map: maps/c2.exr, position: [-2, 0, -2], north: 30}
)");
  // The hotspot says yaw 0, but the positions say the travel goes to world yaw -45: arriving at
  // q (north 30) that is -75 in q's panorama.
  f.s->follow("go");
  EXPECT_NEAR(f.s->camera().yaw, -75.0, 1e-12);
}

TEST(Session, BlendAtStartMiddleAndEndInLinearHdrWithExposure) {
  Fixture f;
  Frame out;
  const RenderOptions ro;
  f.s->render(ro, out);
  EXPECT_NEAR(centre(out), 1.0f, 1e-5);
  f.s->follow("to-b");
  ASSERT_TRUE(f.s->inTransition());
  EXPECT_DOUBLE_EQ(weightOf(*f.s, 0), 1.0);  // t = 0: only the source shows
  EXPECT_DOUBLE_EQ(weightOf(*f.s, 1), 0.0);
  f.s->render(ro, out);
  EXPECT_NEAR(centre(out), 1.0f, 1e-5);
  f.s->advance(0.5);
  EXPECT_DOUBLE_EQ(f.s->transitionProgress(), 0.5);
  EXPECT_DOUBLE_EQ(weightOf(*f.s, 1), 0.5);  // smoothstep(0.5)
  const SessionRenderInfo info = f.s->render(ro, out);
  EXPECT_EQ(info.layersRendered, 2);
  // 0.5 * 1 + 0.5 * (3 * 2^1): the mix is of linear radiance, each with its node's exposure.
  EXPECT_NEAR(centre(out), 3.5f, 1e-5);
  EXPECT_NEAR(out.pixel(0, 0)[2], 3.5f, 1e-5);
  f.s->advance(0.25);
  EXPECT_NEAR(weightOf(*f.s, 1), easeInOut(0.75), 1e-15);
  f.s->advance(0.25);  // t = 1
  EXPECT_FALSE(f.s->inTransition());
  ASSERT_EQ(f.s->layers().size(), 1u);
  f.s->render(ro, out);
  EXPECT_NEAR(centre(out), 6.0f, 1e-5);
}

TEST(Session, DurationZeroAndCutsSwitchAtOnce) {
  Fixture f;
  f.s->goTo("instant");
  EXPECT_FALSE(f.s->inTransition());
  EXPECT_EQ(f.s->node().id, "instant");
  Frame out;
  f.s->render(RenderOptions{}, out);
  EXPECT_NEAR(centre(out), 7.0f, 1e-5);
  f.s->goTo("b");
  f.s->advance(1.0);
  ASSERT_TRUE(f.s->follow("to-c"));  // a `cut` override
  EXPECT_FALSE(f.s->inTransition());
  EXPECT_EQ(f.s->node().id, "c");
}

TEST(Session, GoToUsesTheTargetsOwnViewAndTransition) {
  Fixture f;
  f.s->lookTo(50, 20);
  f.s->goTo("z");
  EXPECT_DOUBLE_EQ(f.s->camera().yaw, 0.0);
  EXPECT_DOUBLE_EQ(f.s->camera().fov, 60.0);
  f.s->advance(1.0);
  EXPECT_TRUE(f.s->inTransition());  // z's transition lasts 2 s
  f.s->advance(1.0);
  EXPECT_FALSE(f.s->inTransition());
  try {
    f.s->goTo("bb");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "unknown node 'bb' (did you mean 'b'?)");
  }
}

TEST(Session, ZoomBlendPushesInAndTheTargetSettles) {
  Fixture f;
  f.s->lookTo(150, 0);  // at the hotspot to z
  ASSERT_TRUE(f.s->follow("to-z"));
  auto ls = f.s->layers();
  ASSERT_EQ(ls.size(), 2u);
  EXPECT_NEAR(ls[0].camera.fov, 80.0, 1e-12);  // t = 0: the source as it was
  EXPECT_NEAR(ls[1].camera.fov, 80.0 * kZoomBlendFactor, 1e-12);  // target starts zoomed in
  f.s->advance(1.0);  // half way
  ls = f.s->layers();
  EXPECT_NEAR(ls[0].camera.fov, 80.0 * std::sqrt(kZoomBlendFactor), 1e-9);
  EXPECT_NEAR(ls[1].camera.fov, 80.0 * std::sqrt(kZoomBlendFactor), 1e-9);
  EXPECT_NEAR(ls[1].weight, 0.5, 1e-12);
  f.s->advance(1.0);
  ls = f.s->layers();
  ASSERT_EQ(ls.size(), 1u);
  EXPECT_NEAR(ls[0].camera.fov, 80.0, 1e-12);  // settled on the user's fov (kept from a)
}

TEST(Session, ZoomBlendTurnsTheSourceTowardsTheHotspot) {
  Fixture f;
  f.s->lookTo(120, 0);
  f.s->follow("to-z");  // hotspot at yaw 150
  f.s->advance(1.0);
  EXPECT_NEAR(f.s->layers()[0].camera.yaw, 135.0, 1e-9);
}

TEST(Session, AnInterruptedTransitionStartsFromWhatIsOnScreen) {
  Fixture f;
  Frame before, after;
  const RenderOptions ro;
  f.s->follow("to-b");
  f.s->advance(0.3);
  const double wb = weightOf(*f.s, 1);
  f.s->render(ro, before);
  // A -> B -> A: back to a while b is still fading in.
  ASSERT_TRUE(f.s->follow("to-a"));
  EXPECT_EQ(f.s->node().id, "a");
  EXPECT_NEAR(sumWeights(*f.s), 1.0, 1e-12);
  EXPECT_NEAR(weightOf(*f.s, 1), wb, 1e-12);  // no jump: b keeps its weight at t = 0
  f.s->render(ro, after);
  ASSERT_EQ(before.rgb.size(), after.rgb.size());
  for (size_t i = 0; i < before.rgb.size(); ++i) ASSERT_NEAR(before.rgb[i], after.rgb[i], 1e-5);
  f.s->advance(0.5);
  EXPECT_NEAR(sumWeights(*f.s), 1.0, 1e-12);
  EXPECT_NEAR(weightOf(*f.s, 1), wb * (1.0 - easeInOut(0.5)), 1e-12);
  f.s->advance(0.5);
  EXPECT_FALSE(f.s->inTransition());
  ASSERT_EQ(f.s->layers().size(), 1u);
  EXPECT_EQ(f.s->layers()[0].node, 0);
  EXPECT_DOUBLE_EQ(f.s->camera().yaw, 100.0);
  f.s->render(ro, after);
  EXPECT_NEAR(centre(after), 1.0f, 1e-5);
}

TEST(Session, RepeatedInterruptionsKeepAtMostMaxLayers) {
  Fixture f;
  for (int i = 0; i < 6; ++i) {
    f.s->follow(f.s->node().id == "a" ? "to-b" : "to-a");
    f.s->advance(0.2);
    EXPECT_LE(int(f.s->layers().size()), f.s->options().maxLayers);
    EXPECT_NEAR(sumWeights(*f.s), 1.0, 1e-12);
  }
}

TEST(Session, LookingAroundDuringATransitionMovesBothNodes) {
  Fixture f;
  f.s->follow("to-b");
  f.s->advance(0.5);
  const auto before = f.s->layers();
  f.s->lookBy(10, 0);
  const auto after = f.s->layers();
  ASSERT_EQ(before.size(), after.size());
  for (size_t i = 0; i < before.size(); ++i)
    EXPECT_NEAR(wrapDegrees(after[i].camera.yaw - before[i].camera.yaw), 10.0, 1e-9);
}

TEST(Session, PickingHotspotsOnScreenAndBehind) {
  Fixture f;
  f.s->lookTo(75, -5);
  auto on = f.s->hotspotsOnScreen();
  ASSERT_FALSE(on.empty());
  EXPECT_EQ(on[0].id, "to-b");
  EXPECT_NEAR(on[0].x, 32.0, 1e-9);  // straight ahead: the frame's centre
  EXPECT_NEAR(on[0].y, 24.0, 1e-9);
  EXPECT_TRUE(on[0].link);
  for (const auto& h : on) EXPECT_NE(h.id, "to-c");  // at yaw -120: behind the camera
  EXPECT_EQ(f.s->pick(2, 2), -1);  // 40+ degrees away from every hotspot
  EXPECT_EQ(f.s->pick(33, 24), 0);
  // An info hotspot is selected, not followed.
  f.s->lookTo(-40, 0);
  EXPECT_EQ(f.s->click(32, 24), 1);
  EXPECT_EQ(f.s->selectedHotspot(), 1);
  EXPECT_FALSE(f.s->inTransition());
  EXPECT_FALSE(f.s->follow("info"));
  // A link is followed.
  f.s->lookTo(75, -5);
  EXPECT_EQ(f.s->click(34, 25), 0);
  EXPECT_EQ(f.s->node().id, "b");
  EXPECT_TRUE(f.s->inTransition());
}

TEST(Session, PickRadiusIsAnAngle) {
  Fixture f;
  f.s->lookTo(75 + 4.9, -5);  // the hotspot 4.9 degrees left of the centre: within 5
  EXPECT_EQ(f.s->pick(32, 24), 0);
  f.s->lookTo(75 + 5.1, -5);
  EXPECT_EQ(f.s->pick(32, 24), -1);
}

TEST(Session, AnimatedLookTakesTheShortWayAndStaysInTheArc) {
  Fixture f;
  f.s->lookTo(170, 0);
  f.s->lookTo(-170, 20, 1.0);
  f.s->advance(0.5);
  EXPECT_NEAR(f.s->camera().yaw, 180.0, 1e-9);  // through 180, not through 0
  EXPECT_NEAR(f.s->camera().pitch, 10.0, 1e-9);
  f.s->advance(0.5);
  EXPECT_NEAR(f.s->camera().yaw, -170.0, 1e-9);
  f.s->goTo("arc");
  f.s->advance(1.0);
  EXPECT_DOUBLE_EQ(f.s->camera().yaw, -80.0);
  f.s->lookTo(80, 0, 2.0);
  f.s->advance(1.0);
  EXPECT_NEAR(f.s->camera().yaw, 0.0, 1e-9);  // through the arc, not round the back
  f.s->zoomTo(40, 1.0);
  f.s->advance(0.5);
  EXPECT_NEAR(f.s->camera().fov, 65.0, 1e-9);
}

TEST(Session, EveryMoveObeysTheLimits) {
  Fixture f;
  f.s->lookBy(0, 200);
  EXPECT_DOUBLE_EQ(f.s->camera().pitch, 60.0);
  f.s->zoomBy(100);
  EXPECT_DOUBLE_EQ(f.s->camera().fov, 120.0);  // the default fov limits
  f.s->lookTo(0, -90);
  EXPECT_DOUBLE_EQ(f.s->camera().pitch, -60.0);
  f.s->goTo("arc");
  f.s->lookBy(500, 0);  // -80 + 500 = 420: 60, inside the arc
  EXPECT_DOUBLE_EQ(f.s->camera().yaw, 60.0);
  f.s->lookBy(100, 0);  // 160 is past the arc's right end
  EXPECT_DOUBLE_EQ(f.s->camera().yaw, 90.0);
}

TEST(Session, AMapThatFailsShowsAnErrorAndTheTourStaysWalkable) {
  Fixture f;
  f.s->goTo("c");
  f.s->advance(1.0);
  Frame out;
  const SessionRenderInfo info = f.s->render(RenderOptions{}, out);
  EXPECT_TRUE(info.mapMissing);
  EXPECT_EQ(info.layersRendered, 0);
  EXPECT_EQ(f.s->status(),
            "c: map failed to load: " + f.tour->nodes[2].map + ": not an OpenEXR file");
  for (float v : out.rgb) ASSERT_EQ(v, 0.0f);
  ASSERT_TRUE(f.s->follow("to-a"));
  f.s->advance(1.0);
  f.s->render(RenderOptions{}, out);
  EXPECT_EQ(f.s->status(), "");
  EXPECT_NEAR(centre(out), 1.0f, 1e-5);
}

TEST(Session, DuringAFadeIntoAFailedMapTheSourceStaysOnScreen) {
  Fixture f;
  Frame out;
  f.s->render(RenderOptions{}, out);  // a is in memory
  f.s->goTo("c");
  f.s->advance(0.5);
  const SessionRenderInfo info = f.s->render(RenderOptions{}, out);
  EXPECT_EQ(info.layersRendered, 1);
  EXPECT_NEAR(centre(out), 1.0f, 1e-5);  // a alone, renormalised: no fade to black
}

TEST(Session, WaitsOnlyForTheTransitionTarget) {
  Fixture f(kTour, true);
  f.cache->drain();
  Frame out;
  f.s->render(RenderOptions{}, out);
  f.s->goTo("z");
  // The prefetch of a's neighbours has loaded z already, or render() waits for it (only it).
  const SessionRenderInfo info = f.s->render(RenderOptions{}, out);
  EXPECT_EQ(info.layersRendered, 1);  // t = 0: z's weight is 0
  f.s->advance(1.0);
  const SessionRenderInfo mid = f.s->render(RenderOptions{}, out);
  EXPECT_EQ(mid.layersRendered, 2);
  EXPECT_EQ(f.s->status(), "");
  EXPECT_EQ(f.cache->status(3), NodeStatus::Ready);
}

TEST(Session, TheSameInputsGiveTheSameWalk) {
  auto walk = [](Session& s) {
    std::vector<SessionLayer> trace;
    s.lookBy(13, -2);
    s.advance(0.1);
    s.click(40, 20);
    s.follow("to-b");
    s.advance(0.37);
    s.zoomTo(50, 0.4);
    s.advance(0.2);
    s.follow("to-a");
    for (int i = 0; i < 10; ++i) {
      s.advance(0.05);
      for (const auto& l : s.layers()) trace.push_back(l);
    }
    return trace;
  };
  Fixture f1, f2;
  const auto t1 = walk(*f1.s), t2 = walk(*f2.s);
  ASSERT_EQ(t1.size(), 30u);  // 10 frames, 30 layers (blends overlap): the walk is not empty
  ASSERT_EQ(t1.size(), t2.size());
  for (size_t i = 0; i < t1.size(); ++i) {
    EXPECT_EQ(t1[i].node, t2[i].node);
    EXPECT_EQ(t1[i].camera.yaw, t2[i].camera.yaw);
    EXPECT_EQ(t1[i].camera.pitch, t2[i].camera.pitch);
    EXPECT_EQ(t1[i].camera.fov, t2[i].camera.fov);
    EXPECT_EQ(t1[i].weight, t2[i].weight);
  }
}

TEST(Session, PinsWhatIsOnScreenAndPrefetchesTheNeighbours) {
  Fixture f(kTour, true);
  f.cache->drain();
  // a's link targets (b, z, c) were prefetched; c failed.
  EXPECT_EQ(f.cache->status(0), NodeStatus::Ready);
  EXPECT_EQ(f.cache->status(1), NodeStatus::Ready);
  EXPECT_EQ(f.cache->status(3), NodeStatus::Ready);
  EXPECT_EQ(f.cache->status(2), NodeStatus::Failed);
  EXPECT_EQ(f.cache->status(4), NodeStatus::Absent);  // not a neighbour
}

}  // namespace
