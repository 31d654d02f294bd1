// The viewer's input handling through ViewerInput, the object the GLFW callbacks call: drags
// (with inertia), the wheel, keys, hovering and clicking hotspots, and the live-quality plan.
// No window: the session renders nothing here, it only moves cameras.
#include "src/viewer/input.hpp"
#include "tests/viewer/viewer_fixture.hpp"

#include "engine/render/camera.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

using namespace occ;
using namespace occ::viewer;

namespace {

// Two rooms: a link from hall to kitchen at yaw 30, an info hotspot at yaw -40, pitch 10.
const char* kTour = R"(occ_tour: 1
title: Input test
start: hall
defaults:
  limits: {pitch: [-80, 80], fov: [20, 120]}
  transition: {type: blend, duration: 0.5}
nodes:
  - id: hall
    title: Hall
    map: maps/hall.exr
    hotspots:
      - {id: to-kitchen, title: Kitchen, target: kitchen, yaw: 30, pitch: 0}
      - {id: painting, title: Painting, text: "Oil on canvas", yaw: -40, pitch: 10}
  - id: kitchen
    title: Kitchen
    map: maps/kitchen.exr
    hotspots:
      - {id: back, target: hall, yaw: 180, pitch: 0}
)";

using occ::test::tinyMaps;

struct Fixture : ::testing::Test {
  std::shared_ptr<const Tour> tour;
  std::unique_ptr<NodeCache> cache;
  std::unique_ptr<Session> session;
  std::unique_ptr<ViewerInput> input;

  void SetUp() override { make({}); }
  void make(InputConfig config) {
    input.reset();
    session.reset();
    cache.reset();
    TourLoad l = parseTour(kTour, std::string(OCC_TEST_TMP) + "/viewer/tour.yaml",
                           TourLoadOptions{false});
    ASSERT_TRUE(l.ok()) << joinDiagnostics(l.diagnostics);
    tour = std::make_shared<const Tour>(std::move(l.tour));
    cache = std::make_unique<NodeCache>(*tour, tinyMaps());
    session = std::make_unique<Session>(tour, *cache, SessionOptions{320, 180});
    input = std::make_unique<ViewerInput>(*session, config);
  }
  // Where a hotspot of the current node is on the frame.
  Vec2d pixelOf(int hotspot) const {
    const Hotspot& h = session->node().hotspots[std::size_t(hotspot)];
    auto p = projectToPixel(session->camera(), 320, 180,
                            viewDirection(degToRad(h.yaw), degToRad(h.pitch)));
    EXPECT_TRUE(p.has_value());
    return p.value_or(Vec2d(-1, -1));
  }
  // A drag of (dx, dy) pixels in n moves, `step` seconds apart, from the centre.
  void drag(double dx, double dy, int n, double step, double t0 = 0.0, bool release = true) {
    input->mouseButton(true, 160, 90, t0);
    for (int i = 1; i <= n; ++i) input->mouseMove(160 + dx * i / n, 90 + dy * i / n, t0 + step * i);
    if (release) input->mouseButton(false, 160 + dx, 90 + dy, t0 + step * n);
  }
};

TEST_F(Fixture, DragMovesThePanoramaWithTheCursor) {
  const Camera c0 = session->camera();  // yaw 0, pitch 0, fov 90
  // 80 px right and 40 px down at fov 90 over 320 px: 0.28125 degrees a pixel.
  drag(80, 40, 8, 0.01);
  const Camera c1 = session->camera();
  EXPECT_NEAR(c1.yaw, c0.yaw - 80 * 90.0 / 320, 1e-9);   // panorama follows: view turns left
  EXPECT_NEAR(c1.pitch, c0.pitch + 40 * 90.0 / 320, 1e-9);  // cursor down: look up
  EXPECT_EQ(c1.fov, 90.0);
  EXPECT_EQ(session->currentNode(), 0);  // a drag is not a click
}

TEST_F(Fixture, DragPitchStopsAtTheNodesLimitExactly) {
  drag(0, 4000, 20, 0.01);
  EXPECT_EQ(session->camera().pitch, 80.0);
  drag(0, -8000, 20, 0.01, 1.0);
  EXPECT_EQ(session->camera().pitch, -80.0);
}

TEST_F(Fixture, FlingKeepsTurningWithDecayAndStops) {
  InputConfig cfg;
  cfg.inertiaStop = 0.0;  // no cut-off: the travel must equal the integral rate / decay
  make(cfg);
  // 10 px every 10 ms = 1000 px/s = 281.25 degrees/s of yaw, released while moving.
  drag(-200, 0, 20, 0.01);
  const double yawAtRelease = session->camera().yaw;
  const double rate = input->yawRate();
  EXPECT_NEAR(rate, 281.25, 281.25 * 0.01);  // smoothed estimate of a steady drag
  for (int i = 0; i < 600; ++i) input->update(1.0 / 60);  // 10 s: exp(-60) left
  const double travelled = wrapDegrees(session->camera().yaw - yawAtRelease);
  EXPECT_NEAR(travelled, rate / cfg.inertiaDecay, 1e-6);
  EXPECT_LT(std::abs(input->yawRate()), 1e-20);
}

TEST_F(Fixture, FlingTravelDoesNotDependOnTheFrameRate) {
  InputConfig cfg;
  cfg.inertiaStop = 0.0;
  make(cfg);
  drag(-200, 0, 20, 0.01);
  const double y0 = session->camera().yaw;
  for (int i = 0; i < 60; ++i) input->update(1.0 / 60);
  const double fast = wrapDegrees(session->camera().yaw - y0);
  make(cfg);
  drag(-200, 0, 20, 0.01);
  for (int i = 0; i < 10; ++i) input->update(1.0 / 10);
  EXPECT_NEAR(wrapDegrees(session->camera().yaw - y0), fast, 1e-9);
  EXPECT_GT(fast, 30.0);  // it did fling: 281.25 / 6 * (1 - e^-6) = 46.8 degrees
}

TEST_F(Fixture, ReleaseAfterHoldingStillDoesNotFling) {
  drag(-200, 0, 20, 0.01, 0.0, false);
  input->mouseButton(false, -40, 90, 0.2 + 0.5);  // half a second still before letting go
  EXPECT_EQ(input->yawRate(), 0.0);
  const double y = session->camera().yaw;
  input->update(0.1);
  EXPECT_EQ(session->camera().yaw, y);
}

TEST_F(Fixture, PressStopsAFling) {
  drag(-200, 0, 20, 0.01);
  ASSERT_GT(input->yawRate(), 100.0);
  input->mouseButton(true, 100, 100, 1.0);
  EXPECT_EQ(input->yawRate(), 0.0);
}

TEST_F(Fixture, WheelZoomsByStepsWithinTheLimits) {
  input->scroll(1);
  EXPECT_NEAR(session->camera().fov, 81.0, 1e-9);
  input->scroll(-2);
  EXPECT_NEAR(session->camera().fov, 90.0 / 0.9, 1e-9);
  input->scroll(100);
  EXPECT_EQ(session->camera().fov, 20.0);
  input->scroll(-100);
  EXPECT_EQ(session->camera().fov, 120.0);
}

TEST_F(Fixture, HeldKeysTurnAndZoomAtTheirRates) {
  input->key(Key::Right, true);
  input->update(0.5);
  EXPECT_NEAR(session->camera().yaw, 45.0, 1e-9);  // one field of view a second
  input->key(Key::Right, false);
  input->key(Key::Up, true);
  input->update(0.25);
  input->key(Key::Up, false);
  input->update(0.25);
  EXPECT_NEAR(session->camera().pitch, 22.5, 1e-9);
  EXPECT_NEAR(session->camera().yaw, 45.0, 1e-9);
  input->key(Key::ZoomIn, true);
  input->update(1.0);
  input->key(Key::ZoomIn, false);
  EXPECT_NEAR(session->camera().fov, 60.0, 1e-9);  // 90 / 1.5
}

TEST_F(Fixture, WindowKeysAreHandedToTheWindow) {
  EXPECT_EQ(input->key(Key::Fullscreen, true), WindowAction::Fullscreen);
  EXPECT_EQ(input->key(Key::Screenshot, true), WindowAction::Screenshot);
  EXPECT_EQ(input->key(Key::Quit, true), WindowAction::Quit);
  EXPECT_EQ(input->key(Key::Quit, false), WindowAction::None);  // on press only
}

TEST_F(Fixture, QualityKeys) {
  Quality& q = input->quality();
  ASSERT_EQ(q.rest.supersamples, 4);  // qualityPreset("accurate")
  input->key(Key::SamplingPoint, true);
  EXPECT_EQ(q.rest.sampling, Sampling::Point);
  input->key(Key::SamplingV, true);
  EXPECT_EQ(q.rest.sampling, Sampling::V);
  const bool dup = q.rest.pixelDuplication;
  input->key(Key::ToggleDuplication, true);
  EXPECT_EQ(q.rest.pixelDuplication, !dup);
  int seen[4];
  for (int& s : seen) {
    input->key(Key::CycleSupersamples, true);
    s = q.rest.supersamples;
  }
  EXPECT_EQ(seen[0], 8);
  EXPECT_EQ(seen[1], 1);
  EXPECT_EQ(seen[2], 2);
  EXPECT_EQ(seen[3], 4);
  input->key(Key::ExposureUp, true);
  input->key(Key::ExposureUp, true);
  input->key(Key::ExposureDown, true);
  EXPECT_DOUBLE_EQ(q.exposureEv, 0.5);
  input->key(Key::ExposureReset, true);
  EXPECT_DOUBLE_EQ(q.exposureEv, 0.0);
  EXPECT_TRUE(q.live);
  input->key(Key::ToggleLiveQuality, true);
  EXPECT_FALSE(q.live);
  EXPECT_TRUE(input->hudVisible());
  input->key(Key::ToggleHud, true);
  EXPECT_FALSE(input->hudVisible());
}

TEST_F(Fixture, HoverHighlightsTheHotspotUnderTheCursor) {
  const Vec2d p = pixelOf(1);  // the painting
  input->mouseMove(p.x + 2, p.y - 2, 0.0);
  EXPECT_EQ(input->hovered(), 1);
  input->mouseMove(160, 90, 0.1);
  EXPECT_EQ(input->hovered(), -1);
  input->mouseMove(p.x, p.y, 0.2);
  input->mouseLeave();
  EXPECT_EQ(input->hovered(), -1);
}

TEST_F(Fixture, HoverFollowsTheViewWhenItTurnsUnderAStillCursor) {
  const Vec2d p = pixelOf(0);
  input->mouseMove(p.x, p.y, 0.0);
  ASSERT_EQ(input->hovered(), 0);
  input->key(Key::Left, true);
  input->update(0.5);  // 45 degrees away: the link is no longer under the cursor
  EXPECT_EQ(input->hovered(), -1);
}

TEST_F(Fixture, ClickOnInfoShowsItsTextUntilAClickElsewhere) {
  const Vec2d p = pixelOf(1);
  input->mouseButton(true, p.x, p.y, 0.0);
  input->mouseMove(p.x + 2, p.y + 1, 0.05);  // within the click slop
  input->mouseButton(false, p.x + 2, p.y + 1, 0.1);
  EXPECT_EQ(input->infoShown(), 1);
  EXPECT_EQ(session->selectedHotspot(), 1);
  EXPECT_EQ(session->currentNode(), 0);
  EXPECT_EQ(session->camera().yaw, 0.0);  // a click does not turn the view
  input->mouseButton(true, 160, 90, 1.0);
  input->mouseButton(false, 160, 90, 1.1);
  EXPECT_EQ(input->infoShown(), -1);
}

TEST_F(Fixture, ClickOnLinkStartsItsTransitionAndLookingAroundGoesOn) {
  const Vec2d p = pixelOf(0);
  input->mouseButton(true, p.x, p.y, 0.0);
  input->mouseButton(false, p.x, p.y, 0.1);
  EXPECT_EQ(session->currentNode(), 1);
  EXPECT_TRUE(session->inTransition());
  input->update(0.1);
  EXPECT_TRUE(input->moving());
  const auto before = session->layers();
  ASSERT_EQ(before.size(), 2u);
  // Dragging during the transition turns both layers by the same amount.
  drag(32, 0, 4, 0.01, 1.0);
  const auto after = session->layers();
  ASSERT_EQ(after.size(), 2u);
  for (int i = 0; i < 2; ++i)
    EXPECT_NEAR(wrapDegrees(after[i].camera.yaw - before[i].camera.yaw), -32 * 90.0 / 320, 1e-6);
  for (int i = 0; i < 10; ++i) input->update(0.1);
  EXPECT_FALSE(session->inTransition());
  EXPECT_EQ(session->node().id, "kitchen");
}

TEST_F(Fixture, PressAndDragBeyondTheSlopIsNoClick) {
  const Vec2d p = pixelOf(0);
  input->mouseButton(true, p.x, p.y, 0.0);
  input->mouseMove(p.x + 5, p.y, 0.05);
  input->mouseButton(false, p.x + 5, p.y, 0.5);
  EXPECT_EQ(session->currentNode(), 0);
  EXPECT_FALSE(session->inTransition());
  // The whole 5 pixels turned the view, the slop included.
  EXPECT_NEAR(session->camera().yaw, -5 * 90.0 / 320, 1e-9);
}

TEST_F(Fixture, LiveQualityFastWhileMovingFullOnceAtRest) {
  FramePlan p = input->plan();
  EXPECT_TRUE(p.render);
  EXPECT_TRUE(p.atRest);  // the first frame is at full quality
  EXPECT_EQ(p.options.supersamples, 4);
  input->rendered(p);
  input->update(1.0 / 30);
  EXPECT_FALSE(input->plan().render);  // the same view: shown again, not re-cast

  drag(20, 0, 2, 0.01, 0.0, false);
  input->update(1.0 / 30);
  p = input->plan();
  EXPECT_TRUE(p.render);
  EXPECT_FALSE(p.atRest);
  EXPECT_TRUE(p.options.pixelDuplication);  // qualityPreset("fast")
  EXPECT_EQ(p.options.sampling, Sampling::Bilinear);
  input->rendered(p);
  input->mouseButton(false, 180, 90, 1.0);
  // Still, but not yet for restDelay (0.15 s): the fast frame stays.
  input->update(0.1);
  EXPECT_FALSE(input->plan().render);
  EXPECT_TRUE(input->moving());
  input->update(0.1);
  p = input->plan();
  EXPECT_TRUE(p.render);
  EXPECT_TRUE(p.atRest);
  EXPECT_EQ(p.options.sampling, Sampling::Bicubic);
  input->rendered(p);
  input->update(0.1);
  EXPECT_FALSE(input->plan().render);
  EXPECT_EQ(input->restRenders(), 2);
  EXPECT_EQ(input->movingRenders(), 1);

  // A new sampling mode at rest re-casts the view once.
  input->key(Key::SamplingPoint, true);
  p = input->plan();
  EXPECT_TRUE(p.render);
  EXPECT_EQ(p.options.sampling, Sampling::Point);
  input->rendered(p);
  EXPECT_FALSE(input->plan().render);
  // Exposure is applied at tone mapping: no re-cast.
  input->key(Key::ExposureUp, true);
  EXPECT_FALSE(input->plan().render);
}

TEST_F(Fixture, AFrameWithAMissingMapIsCastAgain) {
  FramePlan p = input->plan();
  input->rendered(p, false);
  EXPECT_TRUE(input->plan().render);
}

TEST_F(Fixture, LiveOffRendersMovingFramesAtRestQuality) {
  input->key(Key::ToggleLiveQuality, true);
  drag(20, 0, 2, 0.01, 0.0, false);
  input->update(1.0 / 30);
  const FramePlan p = input->plan();
  EXPECT_TRUE(p.render);
  EXPECT_TRUE(p.atRest);
  EXPECT_EQ(p.options.supersamples, 4);
}

TEST_F(Fixture, ResizeReachesTheSessionAndPicking) {
  input->resize(640, 360);
  EXPECT_EQ(session->options().width, 640);
  EXPECT_EQ(session->options().height, 360);
  // Half the angle per pixel now: the same 80 px drag turns half as far.
  drag(80, 0, 4, 0.01);
  EXPECT_NEAR(session->camera().yaw, -80 * 90.0 / 640, 1e-9);
}

TEST_F(Fixture, AScriptKeepsTheSessionClockInputStillMoves) {
  // With a playback script the player advances the session; update() must not advance it too.
  const Vec2d p = pixelOf(0);
  input->mouseButton(true, p.x, p.y, 0.0);
  input->mouseButton(false, p.x, p.y, 0.0);
  ASSERT_TRUE(session->inTransition());
  input->key(Key::Right, true);
  input->update(1.0, false);
  EXPECT_EQ(session->time(), 0.0);
  EXPECT_TRUE(session->inTransition());
  const double yaw = session->camera().yaw;
  input->update(0.5, true);
  EXPECT_EQ(session->time(), 0.5);
  EXPECT_NEAR(wrapDegrees(session->camera().yaw - yaw), 45.0, 1e-9);
}

TEST_F(Fixture, InfoTextGoesAwayWhenTheNodeChanges) {
  const Vec2d info = pixelOf(1);
  input->mouseButton(true, info.x, info.y, 0.0);
  input->mouseButton(false, info.x, info.y, 0.0);
  ASSERT_EQ(input->infoShown(), 1);
  session->goTo("kitchen");
  input->update(0.01);
  EXPECT_EQ(input->infoShown(), -1);
}

}  // namespace
