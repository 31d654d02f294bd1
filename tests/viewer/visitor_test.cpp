// What visitors expect of the window, through ViewerInput: the focus ring (Tab, Shift+Tab,
// Enter), auto-rotation when idle (the tour's `autorotate` and --autorotate), the modifiers of
// the keys (Ctrl+S saves and never takes a screenshot) and the direction under the cursor.
#include "tests/viewer/viewer_fixture.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace occ;
using namespace occ::viewer;
using occ::test::ViewerRig;

namespace {

// On the 320 x 180 frame at yaw 0, fov 90: 'left' (x 67), 'middle' (x 160), 'right' (x 253);
// 'behind' is off screen.
const char* kTour = R"(occ_tour: 1
start: hall
defaults:
  limits: {pitch: [-80, 80], fov: [20, 120]}
  transition: {type: blend, duration: 0.5}
nodes:
  - id: hall
    map: maps/hall.exr
    autorotate: {speed: 10, after: 2}
    hotspots:
      - {id: right, target: kitchen, yaw: 30, pitch: 0}
      - {id: left, text: "Left", yaw: -30, pitch: 10}
      - {id: middle, target: porch, yaw: 0, pitch: -20}
      - {id: behind, target: kitchen, yaw: 180, pitch: 0}
  - id: kitchen
    map: maps/kitchen.exr
    hotspots:
      - {id: back, target: hall, yaw: 180, pitch: 0}
  - id: porch
    map: maps/porch.exr
    limits: {yaw: [-20, 20]}
    autorotate: {speed: 30}
    hotspots:
      - {id: back, target: hall, yaw: 0, pitch: 0}
)";

struct Visitor : ::testing::Test {
  ViewerRig rig{test::tourOf(kTour)};
  ViewerInput& input = *rig.input;
  Session& session = *rig.session;
  int tab(bool back = false) {
    input.key(back ? Key::FocusPrev : Key::FocusNext, true);
    input.key(back ? Key::FocusPrev : Key::FocusNext, false);
    return input.focused();
  }
};

}  // namespace

TEST_F(Visitor, TabMovesTheFocusLeftToRightOverTheHotspotsOnScreenAndWraps) {
  EXPECT_EQ(input.focused(), -1);
  EXPECT_EQ(tab(), 1);  // left
  EXPECT_EQ(tab(), 2);  // middle
  EXPECT_EQ(tab(), 0);  // right
  EXPECT_EQ(tab(), 1);  // wrapped; 'behind' is never focused
  EXPECT_EQ(tab(true), 0);
  EXPECT_EQ(tab(true), 2);
}

TEST_F(Visitor, ShiftTabFromNothingTakesTheLast) {
  EXPECT_EQ(tab(true), 0);  // right
}

TEST_F(Visitor, TabFromAHotspotGoneOffScreenStartsAgain) {
  EXPECT_EQ(tab(), 1);     // left, yaw -30
  session.lookTo(150, 0);  // yaw 105 to 195 on screen: only 'behind'
  input.update(0.0);
  const auto on = session.hotspotsOnScreen();
  ASSERT_EQ(on.size(), 1u);
  EXPECT_EQ(on[0].index, 3);
  EXPECT_EQ(tab(), 3);
}

TEST_F(Visitor, EnterFollowsTheFocusedLinkAndOpensTheFocusedInfo) {
  tab();  // left: an info hotspot
  input.key(Key::Activate, true);
  EXPECT_EQ(input.infoShown(), 1);
  EXPECT_EQ(session.currentNode(), 0);
  tab();  // middle: to the porch
  input.key(Key::Activate, true);
  EXPECT_EQ(session.currentNode(), 2);
  EXPECT_TRUE(session.inTransition());
  input.update(0.6);
  EXPECT_EQ(input.focused(), -1);  // a new node: no focus
  input.key(Key::Activate, true);  // nothing focused: nothing happens
  EXPECT_EQ(session.currentNode(), 2);
}

TEST_F(Visitor, NoHotspotOnScreenNoFocus) {
  session.lookTo(0, -80);
  session.zoomTo(20);
  input.update(0.0);
  ASSERT_TRUE(session.hotspotsOnScreen().empty());
  EXPECT_EQ(tab(), -1);
}

TEST_F(Visitor, AutorotationStartsAfterTheIdleDelayAndStopsOnInput) {
  input.update(1.5);
  EXPECT_EQ(session.camera().yaw, 0);
  EXPECT_FALSE(input.autorotating());
  input.update(1.0);  // idle 2.5 s: turning for the last 0.5 s at 10 degrees a second
  EXPECT_TRUE(input.autorotating());
  EXPECT_NEAR(session.camera().yaw, 5.0, 1e-9);
  input.update(1.0);
  EXPECT_NEAR(session.camera().yaw, 15.0, 1e-9);
  input.mouseMove(10, 10, 4.0);  // any input: idle again from 0
  input.update(1.0);
  EXPECT_FALSE(input.autorotating());
  EXPECT_NEAR(session.camera().yaw, 15.0, 1e-9);
  input.update(1.5);
  EXPECT_NEAR(session.camera().yaw, 20.0, 1e-9);
}

TEST_F(Visitor, AutorotationTurnsBackAtTheEndOfAYawArc) {
  session.goTo("porch");  // speed 30, after 0, yaw limits [-20, 20]
  input.update(0.6);      // the transition (no turning during it)
  EXPECT_FALSE(session.inTransition());
  const double y0 = session.camera().yaw;
  input.update(1.0);
  EXPECT_EQ(session.camera().yaw, 20.0);  // clamped at the arc's end
  EXPECT_NEAR(y0, 0.0, 1e-9);
  input.update(1.0);
  EXPECT_NEAR(session.camera().yaw, -10.0, 1e-9);  // turned back
}

TEST_F(Visitor, AutorotateOptionOverridesEveryNodeAndZeroTurnsItOff) {
  session.goTo("kitchen");  // no autorotate of its own
  input.update(0.6);
  input.update(10.0);
  EXPECT_FALSE(input.autorotate().has_value());
  input.setAutorotateSpeed(-20.0);
  ASSERT_TRUE(input.autorotate().has_value());
  EXPECT_EQ(input.autorotate()->after, kDefaultAutorotateAfter);
  const double y0 = session.camera().yaw;
  input.update(0.5);  // idle long since
  EXPECT_NEAR(wrapDegrees(session.camera().yaw - y0), -10.0, 1e-9);
  input.setAutorotateSpeed(0.0);
  input.update(1.0);
  EXPECT_FALSE(input.autorotating());
}

TEST_F(Visitor, NoAutorotationWhileAScriptDrivesTheSessionOrWhenNotAllowed) {
  input.update(5.0, false);
  EXPECT_EQ(session.camera().yaw, 0);
  input.setAutorotateAllowed(false);
  input.update(5.0);
  EXPECT_EQ(session.camera().yaw, 0);
}

TEST(ViewerKeys, ModifiersDecideWhatAKeyIs) {
  EXPECT_EQ(applyModifiers(Key::Screenshot, {}), Key::Screenshot);
  EXPECT_EQ(applyModifiers(Key::Screenshot, {true, false}), Key::Save);
  EXPECT_EQ(applyModifiers(Key::Screenshot, {true, true}), Key::Save);
  EXPECT_EQ(applyModifiers(Key::Undo, {true, false}), Key::Undo);
  EXPECT_EQ(applyModifiers(Key::Undo, {true, true}), Key::Redo);
  EXPECT_EQ(applyModifiers(Key::Redo, {true, false}), Key::Redo);
  EXPECT_EQ(applyModifiers(Key::Undo, {}), std::nullopt);  // a plain Z does nothing
  EXPECT_EQ(applyModifiers(Key::Redo, {}), std::nullopt);
  EXPECT_EQ(applyModifiers(Key::FocusNext, {false, true}), Key::FocusPrev);
  EXPECT_EQ(applyModifiers(Key::ToggleHud, {true, false}), std::nullopt);
  EXPECT_EQ(applyModifiers(Key::Fullscreen, {false, true}), Key::Fullscreen);
  EXPECT_EQ(applyModifiers(Key::Left, {true, false}), Key::Left);  // held keys always pass
}

TEST_F(Visitor, SaveIsNeverAScreenshot) {
  EXPECT_EQ(input.key(Key::Save, true), WindowAction::None);
  EXPECT_EQ(input.key(Key::Screenshot, true), WindowAction::Screenshot);
}

TEST_F(Visitor, TheAnglesUnderTheCursorAreTheCamerasInverse) {
  // The centre of the frame is the view's direction; a hotspot's pixel gives its angles.
  auto c = anglesAt(session, 160, 90);
  ASSERT_TRUE(c.has_value());
  EXPECT_NEAR(c->x, 0.0, 1e-9);
  EXPECT_NEAR(c->y, 0.0, 1e-9);
  session.lookTo(-165, 10);
  session.zoomTo(60);
  const Vec2d p = rig.pixelOf(3);  // 'behind' at yaw 180 is on screen now
  auto a = anglesAt(session, p.x, p.y);
  ASSERT_TRUE(a.has_value());
  EXPECT_NEAR(std::abs(a->x), 180.0, 1e-9);
  EXPECT_NEAR(a->y, 0.0, 1e-9);
  EXPECT_FALSE(anglesAt(session, -1, 90).has_value());
  EXPECT_FALSE(input.cursorAngles().has_value());  // the cursor has not come in yet
  input.mouseMove(160, 90, 0.0);
  ASSERT_TRUE(input.cursorAngles().has_value());
  EXPECT_NEAR(input.cursorAngles()->x, -165.0, 1e-9);
  EXPECT_NEAR(input.cursorAngles()->y, 10.0, 1e-9);
}
