// The script loader: every step type parsed to its values, every problem reported at once with
// FILE:LINE:COLUMN and the nearest known word, malformed and empty input never crash, ids checked
// against the tour.
#include "engine/play/script.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace fs = std::filesystem;

namespace {

// A tour the scripts can name (its maps need not exist: the loader reads the graph only).
std::string writeTour() {
  // One folder per test: CTest runs the tests of this file in parallel processes.
  const fs::path dir = fs::path(OCC_TEST_TMP) / "play-script" /
                       ::testing::UnitTest::GetInstance()->current_test_info()->name();
  fs::create_directories(dir / "tour");
  const fs::path tour = dir / "tour" / "tour.yaml";
  std::ofstream(tour) << R"(occ_tour: 1
start: hall
nodes:
  - id: hall
    map: hall.exr
    position: [0, 0, 0]
    hotspots:
      - {id: to-kitchen, target: kitchen}
      - {id: vase, text: "A vase", yaw: 10, pitch: -5}
  - id: kitchen
    map: kitchen.exr
    position: [0, 0, -4]
    hotspots:
      - {id: to-hall, target: hall}
)";
  return (dir / "script.yaml").string();
}

std::string messages(const occ::ScriptLoad& l) { return occ::joinDiagnostics(l.diagnostics); }

TEST(ScriptLoad, EveryStepTypeParsesToItsValues) {
  const std::string path = writeTour();
  const auto l = occ::parseScript(R"(occ_script: 1
tour: tour/tour.yaml
size: [320, 180]
fps: 25
quality: fast
steps:
  - expect: {node: hall, yaw: [170, 190], pitch: [-5, 5], fov: [80, 100], in_transition: false, selected: vase, visible: [to-kitchen]}
  - look: {yaw: 75, pitch: -5, duration: 1.0}
  - look: {yaw: 10, duration: 2, async: true}
  - zoom: {fov: 60, duration: 0.5}
  - snapshot: shots/hall-door.png
  - click: [319, 179]
  - follow: to-kitchen
  - wait: 1.5
  - goto: hall
  - record: {duration: 2.0, to: walk-%04d.exr}
  - expect_pixel: {at: [10, 10], rgb: [0.2, 0.3, 0.4], tolerance: 0.05}
  - expect_image: {golden: golden/kitchen.exr, max_rmse: 0.01}
  - expect: {selected: null}
)",
                                   path);
  ASSERT_TRUE(l.ok()) << messages(l);
  const occ::Script& s = l.script;
  EXPECT_EQ(s.width, 320);
  EXPECT_EQ(s.height, 180);
  EXPECT_EQ(s.fps, 25.0);
  EXPECT_EQ(s.quality, "fast");
  EXPECT_EQ(s.tour, (fs::path(path).parent_path() / "tour" / "tour.yaml").string());
  ASSERT_EQ(s.steps.size(), 13u);

  const auto& e = std::get<occ::ExpectStep>(s.steps[0].action);
  EXPECT_EQ(s.steps[0].name, "expect");
  EXPECT_EQ(s.steps[0].mark.line, 7);
  EXPECT_EQ(s.steps[0].mark.column, 5);
  EXPECT_EQ(*e.node, "hall");
  EXPECT_EQ(e.yaw->first, 170.0);
  EXPECT_EQ(e.yaw->second, 190.0);
  EXPECT_EQ(e.pitch->first, -5.0);
  EXPECT_EQ(e.fov->second, 100.0);
  EXPECT_FALSE(*e.inTransition);
  EXPECT_EQ(*e.selected, "vase");
  ASSERT_EQ(e.visible.size(), 1u);
  EXPECT_EQ(e.visible[0], "to-kitchen");

  const auto& look = std::get<occ::LookStep>(s.steps[1].action);
  EXPECT_EQ(*look.yaw, 75.0);
  EXPECT_EQ(*look.pitch, -5.0);
  EXPECT_EQ(look.duration, 1.0);
  EXPECT_FALSE(look.async);
  const auto& look2 = std::get<occ::LookStep>(s.steps[2].action);
  EXPECT_FALSE(look2.pitch.has_value());
  EXPECT_TRUE(look2.async);
  EXPECT_EQ(std::get<occ::ZoomStep>(s.steps[3].action).fov, 60.0);
  EXPECT_EQ(std::get<occ::SnapshotStep>(s.steps[4].action).path, "shots/hall-door.png");
  EXPECT_EQ(std::get<occ::ClickStep>(s.steps[5].action).x, 319);
  EXPECT_EQ(std::get<occ::ClickStep>(s.steps[5].action).y, 179);
  EXPECT_EQ(std::get<occ::FollowStep>(s.steps[6].action).hotspot, "to-kitchen");
  EXPECT_EQ(std::get<occ::WaitStep>(s.steps[7].action).seconds, 1.5);
  EXPECT_EQ(std::get<occ::GotoStep>(s.steps[8].action).node, "hall");
  EXPECT_EQ(std::get<occ::RecordStep>(s.steps[9].action).pattern, "walk-%04d.exr");
  EXPECT_EQ(std::get<occ::RecordStep>(s.steps[9].action).duration, 2.0);
  const auto& px = std::get<occ::ExpectPixelStep>(s.steps[10].action);
  EXPECT_EQ(px.x, 10);
  EXPECT_EQ(px.rgb[2], 0.4);
  EXPECT_EQ(px.tolerance, 0.05);
  const auto& img = std::get<occ::ExpectImageStep>(s.steps[11].action);
  EXPECT_EQ(img.goldenAsWritten, "golden/kitchen.exr");
  EXPECT_EQ(img.golden, (fs::path(path).parent_path() / "golden" / "kitchen.exr").string());
  EXPECT_EQ(img.maxRmse, 0.01);
  EXPECT_EQ(*std::get<occ::ExpectStep>(s.steps[12].action).selected, "");
}

TEST(ScriptLoad, DefaultsWhenSizeFpsAndQualityAreLeftOut) {
  const std::string path = writeTour();
  const auto l = occ::parseScript("occ_script: 1\ntour: tour/tour.yaml\nsteps:\n  - wait: 0\n", path);
  ASSERT_TRUE(l.ok()) << messages(l);
  EXPECT_EQ(l.script.width, 640);
  EXPECT_EQ(l.script.height, 360);
  EXPECT_EQ(l.script.fps, 30.0);
  EXPECT_EQ(l.script.quality, "balanced");
}

TEST(ScriptLoad, ReportsEveryProblemAtOnceWithLineAndColumn) {
  const std::string path = writeTour();
  const auto l = occ::parseScript(R"(occ_script: 1
tour: tour/tour.yaml
size: [160, 90]
quality: balnced
stpes: []
steps:
  - lok: {yaw: 10}
  - look: {yaw: 10, durration: 1}
  - zoom: {fov: 60, duration: -1}
  - click: [160, 10]
  - record: {duration: 1, to: frames.png}
  - snapshot: a.png
  - snapshot: ./a.png
  - snapshot: a.jpg
  - snapshot: ../outside.png
  - goto: kitchn
  - follow: to-kitchn
  - expect: {}
  - expect_pixel: {at: [1, 1], rgb: [1, 2]}
  - expect_image: {golden: g.png, max_rmse: 0.1}
  - look: {yaw: 1}
    zoom: {fov: 50}
)",
                                   path);
  ASSERT_FALSE(l.ok());
  const std::string m = messages(l);
  const std::string f = path + ":";
  for (const std::string& want : {
           f + "4:10: error: quality: unknown quality 'balnced' (known: fast, balanced, accurate); did you mean 'balanced'?",
           f + "5:1: error: unknown key 'stpes' in the script (did you mean 'steps'?)",
           f + "7:5: error: steps[0]: unknown step 'lok' (did you mean 'look'?)",
           f + "8:21: error: unknown key 'durration' in steps[1] (look) (did you mean 'duration'?)",
           f + "9:31: error: steps[2] (zoom).duration: -1 is negative (seconds)",
           f + "10:13: error: steps[3] (click) x: 160 is outside [0, 159]",
           f + "11:31: error: steps[4] (record).to: 'frames.png' needs exactly one frame number such as %04d, has 0",
           f + "13:15: error: steps[6] (snapshot): './a.png' is also written by the step at line 12",
           f + "14:15: error: steps[7] (snapshot): 'a.jpg' must end in .png (tone-mapped) or .exr (linear HDR)",
           f + "15:15: error: steps[8] (snapshot): '../outside.png' leaves the output folder",
           f + "16:11: error: steps[9] (goto): the tour has no node 'kitchn' (did you mean 'kitchen'?)",
           f + "17:13: error: steps[10] (follow): no node of the tour has a hotspot 'to-kitchn' (did you mean 'to-kitchen'?)",
           f + "18:13: error: steps[11] (expect): expects nothing (give node, yaw, pitch, fov, in_transition, selected or visible)",
           f + "19:37: error: steps[12] (expect_pixel).rgb: expected a colour [r, g, b] (linear), got a list of 2",
           f + "19:19: error: steps[12] (expect_pixel): missing required key 'tolerance'",
           f + "20:28: error: steps[13] (expect_image).golden: 'g.png' must be an .exr (linear HDR)",
           f + "21:5: error: steps[14]: a step has one action, got 2 (look, zoom); write each as its own '- ' item",
       })
    EXPECT_NE(m.find(want), std::string::npos) << "missing: " << want << "\nin:\n" << m;
  EXPECT_EQ(l.diagnostics.size(), 17u) << m;
  // In file order.
  for (size_t i = 1; i < l.diagnostics.size(); ++i)
    EXPECT_LE(l.diagnostics[i - 1].line, l.diagnostics[i].line) << m;
}

TEST(ScriptLoad, MissingRequiredKeys) {
  const auto l = occ::parseScript("size: [10, 10]\n", "s.yaml");
  const std::string m = messages(l);
  EXPECT_NE(m.find("s.yaml:1:1: error: missing required key 'occ_script' (the format version, 1)"),
            std::string::npos) << m;
  EXPECT_NE(m.find("s.yaml:1:1: error: missing required key 'tour'"), std::string::npos) << m;
  EXPECT_NE(m.find("s.yaml:1:1: error: missing required key 'steps'"), std::string::npos) << m;
}

TEST(ScriptLoad, MalformedEmptyAndBinaryInputAreDiagnosticsNotCrashes) {
  auto bad = occ::parseScript("occ_script: 1\nsteps: [\n  - look: {yaw: 1\n", "bad.yaml");
  ASSERT_EQ(bad.diagnostics.size(), 1u);
  EXPECT_EQ(bad.diagnostics[0].code, "yaml");
  EXPECT_EQ(bad.diagnostics[0].file, "bad.yaml");
  EXPECT_GT(bad.diagnostics[0].line, 0);
  EXPECT_EQ(bad.diagnostics[0].str().rfind("bad.yaml:", 0), 0u);

  auto empty = occ::parseScript("", "empty.yaml");
  ASSERT_EQ(empty.diagnostics.size(), 1u);
  EXPECT_EQ(empty.diagnostics[0].str(),
            "empty.yaml:1:1: error: empty script (expected a mapping with 'occ_script', 'tour' "
            "and 'steps')");

  auto list = occ::parseScript("- 1\n- 2\n", "list.yaml");
  ASSERT_EQ(list.diagnostics.size(), 1u);
  EXPECT_EQ(list.diagnostics[0].str(),
            "list.yaml:1:1: error: a script is a mapping with 'occ_script', 'tour' and 'steps', "
            "got a list");

  const fs::path bin = fs::path(OCC_TEST_TMP) / "play-binary.yaml";
  std::ofstream(bin, std::ios::binary) << std::string("\x89PNG\r\n\x1a\n\0\0\0", 11);
  auto b = occ::loadScript(bin.string());
  ASSERT_EQ(b.diagnostics.size(), 1u);
  EXPECT_EQ(b.diagnostics[0].str(),
            bin.string() + ":1:1: error: not a script (binary data; expected YAML text)");

  auto none = occ::loadScript("/nonexistent/script.yaml");
  ASSERT_EQ(none.diagnostics.size(), 1u);
  EXPECT_EQ(none.diagnostics[0].str(), "/nonexistent/script.yaml: error: no such file");
}

TEST(ScriptLoad, WrongTypesEverywhereAreReportedNotThrown) {
  const std::string path = writeTour();
  const auto l = occ::parseScript(R"(occ_script: two
tour: [a]
size: big
fps: 0
steps:
  - look: 5
  - wait: soon
  - click: {x: 1}
  - expect: {in_transition: maybe, yaw: 5}
  - record: {duration: 1, to: "f-%s.png"}
  - 42
  - look
)",
                                   path);
  const std::string m = messages(l);
  const std::string f = path + ":";
  for (const std::string& want : {
           f + "1:13: error: occ_script: expected a number, got 'two'",
           f + "2:7: error: tour: expected a string, got a list",
           f + "3:7: error: size: expected [width, height] in pixels, got 'big'",
           f + "4:6: error: fps: 0 is outside (0, 1000]",
           f + "6:11: error: steps[0] (look): expected a mapping, got '5'",
           f + "7:11: error: steps[1] (wait): expected a number, got 'soon'",
           f + "8:12: error: steps[2] (click): expected a pixel [x, y], got a mapping",
           f + "9:29: error: steps[3] (expect).in_transition: expected true or false, got 'maybe'",
           f + "9:41: error: steps[3] (expect).yaw: expected an arc [from, to], got '5'",
           f + "10:31: error: steps[4] (record).to: 'f-%s.png': only %d, %Nd or %0Nd (N < 100) may follow '%'",
           f + "11:5: error: steps[5]: expected a step such as 'look: {yaw: 90}', got '42'",
           f + "12:5: error: steps[6]: 'look' needs a value ('look: ...')",
       })
    EXPECT_NE(m.find(want), std::string::npos) << "missing: " << want << "\nin:\n" << m;
}

TEST(ScriptLoad, StepPlaceNamesFileLineAndColumn) {
  const std::string path = writeTour();
  const auto l = occ::parseScript("occ_script: 1\ntour: tour/tour.yaml\nsteps:\n  - wait: 1\n", path);
  ASSERT_TRUE(l.ok()) << messages(l);
  EXPECT_EQ(occ::stepPlace(l.script, l.script.steps[0]), path + ":4:5");
}

}  // namespace
