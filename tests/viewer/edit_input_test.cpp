// The edit mode of occ view --edit through EditMode, as the window drives it: the keys (and
// that a box open for typing takes every key: no screenshot, no quit), adding hotspots at the
// cursor, dragging one, deleting, start view and north, undo and redo, saving with lint.
#include "src/viewer/edit_input.hpp"

#include "engine/maps/map_file.hpp"
#include "tests/viewer/viewer_fixture.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using namespace occ;
using namespace occ::viewer;

namespace {

const char* kTour = R"(occ_tour: 1
start: hall
defaults:
  limits: {pitch: [-80, 80], fov: [20, 120]}
  transition: {type: blend, duration: 0.5}
nodes:
  - id: hall
    map: maps/hall.exr
    hotspots:
      - {id: to-kitchen, target: kitchen, yaw: 30, pitch: 0}
      - {id: painting, text: "Oil on canvas", yaw: -30, pitch: 10}
  - id: kitchen
    map: maps/kitchen.exr
    hotspots:
      - {id: back, target: hall, yaw: 180, pitch: 0}
)";

struct Edit : ::testing::Test {
  fs::path dir;
  std::unique_ptr<TourEditor> editor;
  std::unique_ptr<test::ViewerRig> rig;
  std::unique_ptr<EditMode> edit;

  void SetUp() override {
    dir = fs::path(OCC_TEST_TMP) / "viewer-edit" /
          ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir);
    fs::create_directories(dir / "maps");
    for (const char* m : {"hall", "kitchen"})
      writeMap(EnvMap::allocate(Layout::fromDelta(LayoutKind::Cross, 0.2)),
               (dir / "maps" / (std::string(m) + ".exr")).string());
    std::ofstream(dir / "tour.yaml", std::ios::binary) << kTour;
    editor = std::make_unique<TourEditor>((dir / "tour.yaml").string());
    rig = std::make_unique<test::ViewerRig>(editor->snapshot());
    edit = std::make_unique<EditMode>(*editor, *rig->session, *rig->input);
  }
  bool press(Key k) {
    const bool taken = edit->key(k, true);
    edit->key(k, false);
    return taken;
  }
  const TourNode& hall() const { return editor->tour().nodes[0]; }
};

}  // namespace

TEST_F(Edit, ALinkAtTheCursorWithItsTargetFromTheList) {
  edit->mouseMove(200, 60, 0.0);
  const Vec2d want = *anglesAt(*rig->session, 200, 60);
  EXPECT_TRUE(press(Key::AddLink));
  EXPECT_EQ(edit->box(), EditMode::Box::Target);
  edit->chooseTarget(0);  // the hall itself: refused, the box stays
  EXPECT_EQ(edit->message(), "refused: a link from 'hall' to itself");
  EXPECT_TRUE(edit->messageIsError());
  EXPECT_EQ(edit->box(), EditMode::Box::Target);
  edit->chooseTarget(1);
  EXPECT_EQ(edit->box(), EditMode::Box::None);
  ASSERT_EQ(hall().hotspots.size(), 3u);
  const Hotspot& h = hall().hotspots[2];
  EXPECT_EQ(h.id, "to-kitchen-2");
  EXPECT_NEAR(h.yaw, want.x, 0.005);  // kept to hundredths of a degree
  EXPECT_NEAR(h.pitch, want.y, 0.005);
  // The walk sees it at once: the session's node has it, a click there follows it.
  EXPECT_EQ(rig->session->node().hotspots.size(), 3u);
  EXPECT_EQ(rig->session->pick(200, 60), 2);
  EXPECT_EQ(edit->revision(), 1);
}

TEST_F(Edit, WhileABoxIsOpenAClickOnALinkDoesNotFollowIt) {
  edit->mouseMove(100, 100, 0.0);
  press(Key::AddLink);
  const Vec2d p = rig->pixelOf(0);
  EXPECT_TRUE(edit->mouseButton(true, p.x, p.y, 0.1));
  EXPECT_TRUE(edit->mouseButton(false, p.x, p.y, 0.15));
  EXPECT_EQ(rig->session->currentNode(), 0);
  edit->chooseTarget(1);  // the link goes into the hall, where L was pressed
  EXPECT_EQ(hall().hotspots.size(), 3u);
}

TEST_F(Edit, WhileABoxIsOpenEveryKeyGoesToIt) {
  EXPECT_TRUE(press(Key::AddInfo));
  EXPECT_EQ(edit->box(), EditMode::Box::Info);
  // Typing "s", "h", "q", "1" in the box: the window must act on none of them.
  for (Key k : {Key::Screenshot, Key::ToggleHud, Key::ToggleLiveQuality, Key::SamplingPoint,
                Key::Save, Key::Undo, Key::DeleteHotspot})
    EXPECT_TRUE(edit->key(k, true)) << int(k);
  EXPECT_FALSE(edit->key(Key::Screenshot, false));  // releases pass (no key may stick)
  EXPECT_EQ(editor->tour().nodes[0].hotspots.size(), 2u);
  // Esc closes the box and does not quit.
  EXPECT_TRUE(press(Key::Quit));
  EXPECT_EQ(edit->box(), EditMode::Box::None);
  EXPECT_FALSE(edit->key(Key::Screenshot, true));  // now the viewer takes its screenshot
}

TEST_F(Edit, AnInfoHotspotNeedsItsText) {
  press(Key::AddInfo);
  edit->addInfo("Title", "");
  EXPECT_EQ(edit->message(), "refused: an info hotspot needs a text");
  EXPECT_EQ(edit->box(), EditMode::Box::Info);
  edit->addInfo("Old clock", "1890, still running");
  EXPECT_EQ(edit->box(), EditMode::Box::None);
  ASSERT_EQ(hall().hotspots.size(), 3u);
  EXPECT_EQ(hall().hotspots[2].id, "old-clock");
  // No cursor yet: at the view's centre.
  EXPECT_EQ(hall().hotspots[2].yaw, 0.0);
  EXPECT_EQ(hall().hotspots[2].pitch, 0.0);
}

TEST_F(Edit, DraggingAHotspotMovesItNotTheViewAndIsOneUndoStep) {
  const Vec2d p = rig->pixelOf(0);  // to-kitchen
  EXPECT_TRUE(edit->mouseButton(true, p.x, p.y, 0.0));
  for (int i = 1; i <= 10; ++i) EXPECT_TRUE(edit->mouseMove(p.x - 4 * i, p.y + 3 * i, 0.01 * i));
  EXPECT_EQ(edit->dragged(), 0);
  EXPECT_TRUE(edit->mouseButton(false, p.x - 40, p.y + 30, 0.1));
  const Vec2d want = *anglesAt(*rig->session, p.x - 40, p.y + 30);
  EXPECT_NEAR(hall().hotspots[0].yaw, want.x, 0.005);
  EXPECT_NEAR(hall().hotspots[0].pitch, want.y, 0.005);
  EXPECT_EQ(rig->session->camera().yaw, 0.0);  // the view did not turn
  EXPECT_EQ(rig->session->camera().pitch, 0.0);
  EXPECT_TRUE(press(Key::Undo));
  EXPECT_EQ(hall().hotspots[0].yaw, 30.0);
  EXPECT_EQ(hall().hotspots[0].pitch, 0.0);
  EXPECT_FALSE(editor->canUndo());
  EXPECT_TRUE(press(Key::Redo));
  EXPECT_NEAR(hall().hotspots[0].yaw, want.x, 0.005);
}

TEST_F(Edit, DraggingPastTheLimitsStopsAtTheLastPlaceAllowed) {
  // The hotspot at the centre of a view pitched down 60 degrees: 30 px lower is pitch -60 -
  // atan(0.3125 ...) = -77.35, 60 px lower -80.56, beyond the limit of -80.
  ASSERT_EQ(editor->moveHotspot(0, 0, 30, -60), "");
  rig->session->replaceTour(editor->snapshot());
  rig->session->lookTo(30, -60);
  EXPECT_TRUE(edit->mouseButton(true, 160, 90, 0.0));
  edit->mouseMove(160, 140, 0.1);
  EXPECT_NEAR(hall().hotspots[0].pitch, -77.35, 0.006);
  EXPECT_FALSE(edit->messageIsError()) << edit->message();
  edit->mouseMove(160, 150, 0.2);
  EXPECT_EQ(edit->message(),
            "refused: pitch -80.56 is outside node 'hall''s pitch limits [-80, 80]");
  EXPECT_NEAR(hall().hotspots[0].pitch, -77.35, 0.006);
  edit->mouseButton(false, 160, 150, 0.3);
  // The drag was one step; the move before it another.
  EXPECT_TRUE(editor->undo());
  EXPECT_EQ(hall().hotspots[0].pitch, -60);
}

TEST_F(Edit, AClickOnALinkStillFollowsIt) {
  const Vec2d p = rig->pixelOf(0);
  EXPECT_TRUE(edit->mouseButton(true, p.x, p.y, 0.0));
  EXPECT_FALSE(edit->mouseButton(false, p.x, p.y, 0.05));  // not a drag: the viewer's click
  rig->input->mouseButton(false, p.x, p.y, 0.05);
  EXPECT_EQ(rig->session->currentNode(), 1);
  EXPECT_EQ(hall().hotspots[0].yaw, 30.0);
}

TEST_F(Edit, DeleteTakesTheHotspotUnderTheCursorOrTheFocusedOne) {
  EXPECT_TRUE(press(Key::DeleteHotspot));  // nothing there
  EXPECT_EQ(edit->message(),
            "refused: no hotspot under the cursor (or focused with Tab) to delete");
  const Vec2d p = rig->pixelOf(1);
  edit->mouseMove(p.x, p.y, 0.0);
  EXPECT_TRUE(press(Key::DeleteHotspot));
  ASSERT_EQ(hall().hotspots.size(), 1u);
  EXPECT_EQ(hall().hotspots[0].id, "to-kitchen");
  EXPECT_EQ(rig->session->node().hotspots.size(), 1u);
  edit->mouseMove(0, 0, 0.1);
  rig->input->key(Key::FocusNext, true);
  EXPECT_EQ(rig->input->focused(), 0);
  EXPECT_TRUE(press(Key::DeleteHotspot));
  EXPECT_EQ(hall().hotspots.size(), 0u);
  EXPECT_TRUE(press(Key::Undo));
  EXPECT_TRUE(press(Key::Undo));
  EXPECT_EQ(hall().hotspots.size(), 2u);
}

TEST_F(Edit, StartViewAndNorthFromTheCurrentView) {
  rig->session->lookTo(-170, 12.3);
  rig->session->zoomTo(75);
  EXPECT_TRUE(press(Key::SetStartView));
  EXPECT_EQ(hall().view.yaw, -170);
  EXPECT_EQ(hall().view.pitch, 12.3);
  EXPECT_EQ(hall().view.fov, 75);
  EXPECT_TRUE(press(Key::SetNorth));
  EXPECT_EQ(hall().north, 170);  // minus the view's yaw, wrapped
  EXPECT_EQ(edit->message(), "north of 'hall': 170 (this view faces north)");
}

TEST_F(Edit, CtrlSSavesLintsAndReportsTheProblems) {
  rig->session->lookTo(45, 0);
  EXPECT_TRUE(press(Key::SetNorth));
  EXPECT_TRUE(press(Key::Save));
  EXPECT_FALSE(edit->messageIsError()) << edit->message();
  EXPECT_EQ(edit->message(), "saved " + (dir / "tour.yaml").string() + ": 0 errors, 0 warnings");
  std::ifstream in(dir / "tour.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("    map: maps/hall.exr\n    north: -45\n    hotspots:\n"),
            std::string::npos);
  // A link without a way back: a warning after the save.
  press(Key::AddLink);
  edit->chooseTarget(1);
  fs::remove(dir / "maps" / "kitchen.exr");  // and a map gone: an error
  EXPECT_TRUE(press(Key::Save));
  EXPECT_TRUE(edit->messageIsError());
  int missing = 0;
  for (const Diagnostic& d : edit->problems()) missing += d.code == "missing-map";
  EXPECT_EQ(missing, 1);
}

TEST_F(Edit, EscWithUnsavedEditsWarnsOnce) {
  EXPECT_FALSE(press(Key::Quit));  // nothing edited: quits
  press(Key::SetNorth);
  EXPECT_TRUE(press(Key::Quit));  // warned
  EXPECT_EQ(edit->message(), "unsaved edits: Ctrl+S saves them, Esc again quits without saving");
  EXPECT_FALSE(press(Key::Quit));  // quits
}

TEST_F(Edit, ViewKeysPassThrough) {
  EXPECT_FALSE(press(Key::Screenshot));
  EXPECT_FALSE(press(Key::FocusNext));
  EXPECT_FALSE(edit->key(Key::Left, true));
  EXPECT_TRUE(press(Key::Undo));  // an edit key: taken, with nothing to undo
  EXPECT_EQ(edit->message(), "refused: nothing to undo");
}
