// The tour editor of occ view --edit (engine/author/edit_model.hpp): scripted edits saved into
// the file's text, compared byte for byte with the expected text and loaded back as the expected
// tour; refusals; undo and redo; north wrapping at +-180; the save itself (atomic, then linted).
#include "engine/author/edit_model.hpp"

#include "engine/maps/map_file.hpp"
#include "tests/tour/photos.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;
using namespace occ;

namespace {

// Comments, flow and block hotspots (one flow mapping over two lines), a flow sequence, a
// non-ASCII title before an edited value, a node without hotspots.
const char* kTour = R"(# An edit test tour.
occ_tour: 1
title: "Edit test"
start: hall

defaults:
  limits: {pitch: [-80, 80], fov: [30, 110]}   # every node

nodes:
  - id: hall
    title: Hall
    map: maps/hall.exr
    # The doors.
    hotspots:
      - {id: to-study, title: Study, target: study, yaw: 10, pitch: -5}   # by hand
      - id: vase
        text: "A vase."
        yaw: 60.3
        pitch: -16.6
      # the last one
      - {id: to-porch, target: porch, yaw: -90,
         pitch: 0}

  - id: study
    map: maps/study.exr
    view: {yaw: -60}
    hotspots:
      - {id: to-hall, title: "Café ☕", target: hall, yaw: 170, pitch: 0}

  - id: porch
    map: maps/porch.exr
    limits: {yaw: [-90, 90]}
    hotspots: [{id: back, target: hall, yaw: 0, pitch: 0}, {id: sign, text: Sign, yaw: 45, pitch: 5}]

  - id: attic
    map: maps/attic.exr
)";

// kTour after the edits of scriptedEdits().
const char* kEdited = R"(# An edit test tour.
occ_tour: 1
title: "Edit test"
start: hall

defaults:
  limits: {pitch: [-80, 80], fov: [30, 110]}   # every node

nodes:
  - id: hall
    title: Hall
    map: maps/hall.exr
    north: -30
    # The doors.
    hotspots:
      - {id: to-study, title: Study, target: study, yaw: 12.5, pitch: -7.25}   # by hand
      # the last one
      - {id: to-porch, target: porch, yaw: -90,
         pitch: 0}
      - {id: "to-attic", target: "attic", yaw: 100, pitch: -10}

  - id: study
    map: maps/study.exr
    view: {yaw: -45, pitch: 10}
    hotspots:
      - {id: to-hall, title: "Café ☕", target: hall, yaw: -170.5, pitch: 2}

  - id: porch
    map: maps/porch.exr
    limits: {yaw: [-90, 90]}
    hotspots: [{id: back, target: hall, yaw: 0, pitch: 0}, {id: "old-map", title: "Old \"map\"", text: "Two\nlines", yaw: 20, pitch: 3}]

  - id: attic
    map: maps/attic.exr
    hotspots:
      - {id: "to-hall", target: "hall", yaw: 0, pitch: 0}
)";

const TourLoadOptions kNoMaps{false};

std::string tourPath() {
  return std::string(OCC_TEST_TMP) + "/author-edit/tour.yaml";
}

void scriptedEdits(TourEditor& e) {
  ASSERT_EQ(e.moveHotspot(0, 0, 11, -6), "");
  ASSERT_EQ(e.moveHotspot(0, 0, 12.5, -7.25, true), "");  // the same drag
  ASSERT_EQ(e.deleteHotspot(0, 1), "");                   // vase
  ASSERT_EQ(e.addLink(0, 100, -10, "attic"), "");
  ASSERT_EQ(e.setNorth(0, 30), "");
  ASSERT_EQ(e.setStartView(1, Camera{-45, 10, 90}), "");
  ASSERT_EQ(e.deleteHotspot(2, 1), "");  // sign
  ASSERT_EQ(e.addInfo(2, 20, 3, "Old \"map\"", "Two\nlines"), "");
  ASSERT_EQ(e.addLink(3, 0, 0, "hall"), "");
  ASSERT_EQ(e.moveHotspot(1, 0, -170.5, 2), "");
}

void expectSameTour(const Tour& want, const Tour& got) {
  ASSERT_EQ(want.nodes.size(), got.nodes.size());
  for (std::size_t i = 0; i < want.nodes.size(); ++i) {
    const TourNode &a = want.nodes[i], &b = got.nodes[i];
    SCOPED_TRACE(a.id);
    EXPECT_EQ(a.id, b.id);
    EXPECT_EQ(a.north, b.north);
    EXPECT_EQ(a.view.yaw, b.view.yaw);
    EXPECT_EQ(a.view.pitch, b.view.pitch);
    EXPECT_EQ(a.view.fov, b.view.fov);
    ASSERT_EQ(a.hotspots.size(), b.hotspots.size());
    for (std::size_t k = 0; k < a.hotspots.size(); ++k) {
      const Hotspot &h = a.hotspots[k], &g = b.hotspots[k];
      EXPECT_EQ(h.id, g.id);
      EXPECT_EQ(h.target, g.target);
      EXPECT_EQ(h.targetIndex, g.targetIndex);
      EXPECT_EQ(h.title, g.title);
      EXPECT_EQ(h.text, g.text);
      EXPECT_EQ(h.yaw, g.yaw);
      EXPECT_EQ(h.pitch, g.pitch);
    }
  }
}

}  // namespace

TEST(TourEditor, ScriptedEditsChangeOnlyWhatTheyEdit) {
  TourEditor e(kTour, tourPath(), kNoMaps);
  scriptedEdits(e);
  const std::string out = e.patchedText();
  EXPECT_EQ(out, kEdited);
  // Loaded back, it is the expected tour and the editor's tour.
  const TourLoad back = parseTour(out, tourPath(), kNoMaps);
  ASSERT_TRUE(back.ok()) << joinDiagnostics(back.diagnostics);
  const TourLoad want = parseTour(kEdited, tourPath(), kNoMaps);
  ASSERT_TRUE(want.ok());
  expectSameTour(want.tour, back.tour);
  expectSameTour(e.tour(), back.tour);
  EXPECT_EQ(back.tour.nodes[0].north, -30);
  EXPECT_EQ(back.tour.nodes[2].hotspots[1].text, "Two\nlines");
}

TEST(TourEditor, AnyAngleSavesAndLoadsBackExactly) {
  // Hundredths that are not exact in binary (-15.04, -10.01): the edited tour holds the double
  // its text reads back as, so every save passes its load-back check.
  TourEditor e(kTour, tourPath(), kNoMaps);
  ASSERT_EQ(e.addLink(3, -15.04, -10.01, "hall"), "");
  ASSERT_NO_THROW(e.patchedText());
  std::uint64_t x = 88172645463325252ull;  // xorshift64
  auto next = [&] {
    x ^= x << 13, x ^= x >> 7, x ^= x << 17;
    return double(x % 2000000) / 2000000.0;
  };
  for (int i = 0; i < 300; ++i) {
    const double yaw = 360.0 * next() - 180.0, pitch = 160.0 * next() - 80.0;
    ASSERT_EQ(e.moveHotspot(3, 0, yaw, pitch), "");
    ASSERT_EQ(e.setStartView(3, Camera{yaw, pitch, 30.0 + 80.0 * next()}), "");
    ASSERT_EQ(e.setNorth(3, yaw), "");
    ASSERT_NO_THROW(e.patchedText()) << yaw << " " << pitch;
  }
}

TEST(TourEditor, UntouchedLinesStayByteForByte) {
  // Only moves: every line but the two edited ones is the original, byte for byte.
  TourEditor e(kTour, tourPath(), kNoMaps);
  ASSERT_EQ(e.moveHotspot(0, 1, 61, -15), "");  // vase: a block mapping
  const std::string out = e.patchedText();
  std::vector<std::string> a, b;
  for (std::istringstream s(kTour); !s.eof();) a.emplace_back(), std::getline(s, a.back());
  for (std::istringstream s(out); !s.eof();) b.emplace_back(), std::getline(s, b.back());
  ASSERT_EQ(a.size(), b.size());
  int changed = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i] != b[i]) {
      ++changed;
      EXPECT_TRUE(b[i] == "        yaw: 61" || b[i] == "        pitch: -15") << b[i];
    }
  EXPECT_EQ(changed, 2);
}

TEST(TourEditor, NothingEditedIsTheSameText) {
  TourEditor e(kTour, tourPath(), kNoMaps);
  EXPECT_EQ(e.patchedText(), kTour);
  EXPECT_FALSE(e.modified());
}

TEST(TourEditor, RefusesEditsThatMakeTheTourInvalid) {
  TourEditor e(kTour, tourPath(), kNoMaps);
  EXPECT_EQ(e.addLink(0, 0, 0, "hall"), "a link from 'hall' to itself");
  EXPECT_EQ(e.addLink(0, 0, 0, "studdy"), "no node 'studdy' to link to (did you mean 'study'?)");
  EXPECT_EQ(e.addLink(0, 0, 85, "study"),
            "pitch 85 is outside node 'hall''s pitch limits [-80, 80]");
  EXPECT_EQ(e.addInfo(2, 120, 0, "x", "y"),
            "yaw 120 is outside node 'porch''s yaw limits [-90, 90]");
  EXPECT_EQ(e.addInfo(0, 0, 0, "Title", ""), "an info hotspot needs a text");
  EXPECT_EQ(e.moveHotspot(0, 7, 0, 0), "node 'hall' has no hotspot 7");
  EXPECT_EQ(e.moveHotspot(0, 0, 0, -81),
            "pitch -81 is outside node 'hall''s pitch limits [-80, 80]");
  EXPECT_EQ(e.deleteHotspot(9, 0), "no node 9");
  EXPECT_EQ(e.setStartView(0, Camera{0, 0, 120}),
            "fov 120 is outside node 'hall''s fov limits [30, 110]");
  EXPECT_EQ(e.setStartView(2, Camera{100, 0, 90}),
            "the view's yaw 100 is outside node 'porch''s yaw limits [-90, 90]");
  EXPECT_EQ(e.moveHotspot(0, 0, std::nan(""), 0), "the direction is not a number");
  // Nothing changed, nothing to undo.
  EXPECT_FALSE(e.canUndo());
  EXPECT_FALSE(e.modified());
  EXPECT_EQ(e.patchedText(), kTour);
}

TEST(TourEditor, UndoAndRedo) {
  TourEditor e(kTour, tourPath(), kNoMaps);
  scriptedEdits(e);
  // Ten calls, one of them merged into the drag before it: nine steps.
  int steps = 0;
  while (e.undo()) ++steps;
  EXPECT_EQ(steps, 9);
  EXPECT_FALSE(e.modified());
  EXPECT_EQ(e.patchedText(), kTour);
  while (e.redo()) --steps;
  EXPECT_EQ(steps, 0);
  EXPECT_EQ(e.patchedText(), kEdited);
  // Undo two, then a new edit: the redo history is gone.
  ASSERT_TRUE(e.undo());
  ASSERT_TRUE(e.undo());
  EXPECT_EQ(e.changedNode(), 3);  // the attic's link
  EXPECT_EQ(e.tour().nodes[3].hotspots.size(), 0u);
  EXPECT_TRUE(e.canRedo());
  ASSERT_EQ(e.setNorth(3, 90), "");
  EXPECT_FALSE(e.canRedo());
  EXPECT_EQ(e.tour().nodes[3].north, -90);
  ASSERT_TRUE(e.undo());
  EXPECT_EQ(e.tour().nodes[3].north, 0);
  EXPECT_EQ(e.lastAction(), "undid: north of 'attic': -90 (this view faces north)");
}

TEST(TourEditor, NorthWrapsAt180) {
  EXPECT_EQ(northFacing(30), -30);
  EXPECT_EQ(northFacing(-170), 170);
  EXPECT_EQ(northFacing(180), 180);  // -180 is 180 in (-180, 180]
  EXPECT_EQ(northFacing(-180), 180);
  EXPECT_EQ(northFacing(190), 170);  // -190
  EXPECT_EQ(northFacing(-190), -170);
  EXPECT_EQ(northFacing(540), 180);
  EXPECT_EQ(northFacing(179.996), 180);  // -179.996 rounds to -180, which is 180
  EXPECT_EQ(northFacing(0), 0);
  TourEditor e(kTour, tourPath(), kNoMaps);
  ASSERT_EQ(e.setNorth(3, 180), "");
  EXPECT_NE(e.patchedText().find("    map: maps/attic.exr\n    north: 180\n"), std::string::npos);
}

TEST(TourEditor, NorthTurnsHotspotsPlacedByPosition) {
  // a's link to b has no yaw: it comes from the positions (b due east: world yaw 90) minus north.
  const char* tour = R"(occ_tour: 1
nodes:
  - id: a
    map: a.exr
    position: [0, 0, 0]
    hotspots:
      - {id: to-b, target: b}
      - {id: by-hand, target: b, yaw: 10, pitch: 0}
  - id: b
    map: b.exr
    position: [5, 0, 0]
    hotspots:
      - {id: to-a, target: a}
)";
  TourEditor e(tour, tourPath(), kNoMaps);
  EXPECT_EQ(e.tour().nodes[0].hotspots[0].yaw, 90);
  ASSERT_EQ(e.setNorth(0, -30), "");  // north 30
  EXPECT_EQ(e.tour().nodes[0].hotspots[0].yaw, 60);
  EXPECT_EQ(e.tour().nodes[0].hotspots[1].yaw, 10);  // written in the file: stays
  const std::string out = e.patchedText();           // loads back as edited (checked inside)
  EXPECT_NE(out.find("    north: 30\n    hotspots:\n      - {id: to-b, target: b}\n"),
            std::string::npos)
      << out;
  // Moving it writes its direction.
  ASSERT_EQ(e.moveHotspot(0, 0, 61, -2), "");
  EXPECT_NE(e.patchedText().find("{id: to-b, target: b, yaw: 61, pitch: -2}"), std::string::npos);
}

TEST(TourEditor, BlockStyleItemsGetBlockStyleAndEmptyListsBecomeFlow) {
  const char* tour = R"(occ_tour: 1
nodes:
  - id: a
    map: a.exr
    hotspots:
      - id: to-b
        target: b
        yaw: 0
        pitch: 0
  - id: b
    map: b.exr
    hotspots:
      - {id: to-a, target: a, yaw: 0, pitch: 0}
)";
  TourEditor e(tour, tourPath(), kNoMaps);
  ASSERT_EQ(e.addInfo(0, 5, 6, "", "Note"), "");
  ASSERT_EQ(e.deleteHotspot(1, 0), "");
  EXPECT_EQ(e.patchedText(), R"(occ_tour: 1
nodes:
  - id: a
    map: a.exr
    hotspots:
      - id: to-b
        target: b
        yaw: 0
        pitch: 0
      - id: "info"
        text: "Note"
        yaw: 5
        pitch: 6
  - id: b
    map: b.exr
    hotspots: []
)");
}

TEST(TourEditor, FlowNodesDashLinesAndNoFinalNewline) {
  // A node that is one flow mapping, an item whose '-' stands alone on its line, a file that
  // ends without a newline: each edit still lands where it belongs and loads back.
  const char* tour =
      "occ_tour: 1\n"
      "nodes:\n"
      "  - {id: a, map: a.exr, hotspots: [{id: to-b, target: b, yaw: 1, pitch: 2}]}\n"
      "  -\n"
      "    id: b\n"
      "    map: b.exr\n"
      "    view: {fov: 80}";
  TourEditor e(tour, tourPath(), kNoMaps);
  ASSERT_EQ(e.setNorth(0, 10), "");
  ASSERT_EQ(e.addLink(0, 3, 4, "b"), "");
  ASSERT_EQ(e.addLink(1, 5, 6, "a"), "");
  ASSERT_EQ(e.setStartView(1, Camera{7, 8, 80}), "");
  EXPECT_EQ(e.patchedText(),
            "occ_tour: 1\n"
            "nodes:\n"
            "  - {id: a, map: a.exr, hotspots: [{id: to-b, target: b, yaw: 1, pitch: 2}, "
            "{id: \"to-b-2\", target: \"b\", yaw: 3, pitch: 4}], north: -10}\n"
            "  -\n"
            "    id: b\n"
            "    map: b.exr\n"
            "    view: {fov: 80, yaw: 7, pitch: 8}\n"
            "    hotspots:\n"
            "      - {id: \"to-a\", target: \"a\", yaw: 5, pitch: 6}\n");
  ASSERT_EQ(e.deleteHotspot(0, 0), "");
  ASSERT_EQ(e.deleteHotspot(0, 0), "");
  EXPECT_NE(e.patchedText().find("  - {id: a, map: a.exr, hotspots: [], north: -10}\n"),
            std::string::npos)
      << e.patchedText();
}

TEST(TourEditor, SaveWritesAtomicallyAndLints) {
  const fs::path dir = test::scratchDir("author-edit");
  for (const char* m : {"hall", "study", "porch", "attic"}) {
    fs::create_directories(dir / "maps");
    writeMap(EnvMap::allocate(Layout::fromDelta(LayoutKind::Cross, 0.2)),
             (dir / "maps" / (std::string(m) + ".exr")).string());
  }
  const fs::path file = dir / "tour.yaml";
  test::writeText(file, kTour);
  TourEditor e(file.string());
  ASSERT_EQ(e.addLink(1, 30, 0, "porch"), "");  // porch has no link back to the study
  EXPECT_TRUE(e.modified());
  const TourEditor::SaveResult r = e.save();
  ASSERT_TRUE(r.saved) << r.error;
  EXPECT_FALSE(e.modified());
  EXPECT_EQ(r.errors, 1);    // the attic is unreachable from the start
  EXPECT_EQ(r.warnings, 1);  // the new link study -> porch has no way back
  bool noWayBack = false;
  for (const Diagnostic& d : r.problems) noWayBack |= d.code == "no-way-back";
  EXPECT_TRUE(noWayBack);
  EXPECT_EQ(test::readText(file), e.text());
  // Only the tour file is in the folder: no temporary left.
  int files = 0;
  for (const auto& f : fs::directory_iterator(dir)) files += f.is_regular_file();
  EXPECT_EQ(files, 1);
  // A second edit after the save is diffed against the saved text.
  ASSERT_EQ(e.deleteHotspot(1, 1), "");
  EXPECT_EQ(e.patchedText(), kTour);
}

TEST(TourEditor, SaveThatCannotWriteLeavesTheFile) {
  TourEditor e(kTour, std::string(OCC_TEST_TMP) + "/author-edit/no-such-dir/tour.yaml", kNoMaps);
  ASSERT_EQ(e.setNorth(0, 10), "");
  const TourEditor::SaveResult r = e.save();
  EXPECT_FALSE(r.saved);
  EXPECT_EQ(r.error.rfind(std::string(OCC_TEST_TMP) + "/author-edit/no-such-dir/tour.yaml", 0), 0u)
      << r.error;
  EXPECT_TRUE(e.modified());
}

TEST(TourEditor, OpenReportsATourThatDoesNotLoad) {
  try {
    TourEditor e("occ_tour: 1\nnodes: []\n", tourPath(), kNoMaps);
    FAIL() << "loaded";
  } catch (const TourError& err) {
    EXPECT_NE(std::string(err.what()).find("nodes: expected a non-empty list"), std::string::npos)
        << err.what();
  }
}
