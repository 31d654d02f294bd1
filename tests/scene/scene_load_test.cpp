// The scene loader: every problem a Diagnostic "FILE:LINE:COLUMN: error: message" (1-based),
// with the suggestions tours give (engine/diag), types and ranges checked, malformed, empty and
// binary input never crash; the shipped house has the rooms, viewpoints and lights the demo
// needs.
#include "engine/scene/scene.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <string>

namespace {

using occ::SceneError;

// The problems parseScene reports for `text`, or an empty list when it loads.
std::vector<std::string> problemsOf(const std::string& text) {
  try {
    occ::parseScene(text, "s.yaml");
  } catch (const SceneError& e) {
    return e.problems();
  }
  return {};
}

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& l : v) s += l + "\n";
  return s;
}

constexpr const char* kMinimal = R"(title: one room
materials:
  red: {color: [1, 0, 0]}
rooms:
  - id: box
    min: [0, 0, 0]
    max: [4, 3, 5]
    walls: red
    openings:
      - {wall: north, type: door, center: 2, width: 1}
viewpoints:
  - {name: centre, title: Centre, position: [2, 1.6, 2.5]}
)";

TEST(SceneLoad, MinimalSceneLoadsWithDerivedFaces) {
  const occ::Scene s = occ::parseScene(kMinimal, "s.yaml");
  EXPECT_EQ(s.title, "one room");
  ASSERT_EQ(s.rooms.size(), 1u);
  EXPECT_EQ(s.faces.size(), 6u);
  ASSERT_EQ(s.holes.size(), 1u);  // the door, in the north (z = 0) face only
  EXPECT_DOUBLE_EQ(s.holes[0].lo[0], 1.5);
  EXPECT_DOUBLE_EQ(s.holes[0].hi[0], 2.5);
  EXPECT_DOUBLE_EQ(s.holes[0].lo[1], 0.0);
  EXPECT_DOUBLE_EQ(s.holes[0].hi[1], 2.1);  // a door's default height
  ASSERT_EQ(s.viewpoints.size(), 1u);
  EXPECT_EQ(s.viewpoints[0].title, "Centre");
  const occ::Viewpoint* v = occ::findViewpoint(s, "centre");
  ASSERT_NE(v, nullptr);
  EXPECT_EQ(v->position, occ::Vec3d(2, 1.6, 2.5));
  EXPECT_EQ(occ::findViewpoint(s, "nowhere"), nullptr);
  ASSERT_NE(occ::roomAt(s, v->position), nullptr);
  EXPECT_EQ(occ::roomAt(s, v->position)->id, "box");
  EXPECT_EQ(occ::roomAt(s, occ::Vec3d(9, 1, 1)), nullptr);
}

TEST(SceneLoad, UnknownKeySuggestsTheNearestKnownKey) {
  const auto p = problemsOf("rooms:\n  - id: a\n    minn: [0, 0, 0]\n    max: [1, 1, 1]\n");
  EXPECT_TRUE(
      contains(p, "s.yaml:3:5: error: unknown key 'minn' in room 'a' (did you mean 'min'?)"))
      << joined(p);
  EXPECT_TRUE(contains(p, "s.yaml:2:5: error: room 'a': missing required key 'min'")) << joined(p);
  EXPECT_EQ(p.size(), 2u) << joined(p);
}

TEST(SceneLoad, UnknownTopLevelKeyAndAFarOffKeyWithoutSuggestion) {
  const auto p = problemsOf("viewpoint: []\nzzzzzzzzzzzz: 1\n");
  ASSERT_EQ(p.size(), 2u) << joined(p);
  EXPECT_EQ(p[0],
            "s.yaml:1:1: error: unknown key 'viewpoint' in the scene (did you mean 'viewpoints'?)");
  EXPECT_EQ(p[1], "s.yaml:2:1: error: unknown key 'zzzzzzzzzzzz' in the scene");
}

// The same typo gets the same suggestion in a scene as in a tour: one edit distance, one rule
// (case-insensitive, transpositions count one).
TEST(SceneLoad, SuggestionsFollowTheToursRule) {
  auto p = problemsOf("TITLE: x\n");
  ASSERT_EQ(p.size(), 1u) << joined(p);
  EXPECT_EQ(p[0], "s.yaml:1:1: error: unknown key 'TITLE' in the scene (did you mean 'title'?)");
  p = problemsOf("sky: {zentih: 1}\n");
  ASSERT_EQ(p.size(), 1u) << joined(p);
  EXPECT_EQ(p[0], "s.yaml:1:7: error: unknown key 'zentih' in sky (did you mean 'zenith'?)");
}

TEST(SceneLoad, WrongTypesAndOutOfRangeValuesAreAllReported) {
  const auto p = problemsOf(
      "materials:\n"
      "  m: {color: [2, 0, 0], texture: chequer}\n"
      "objects:\n"
      "  - {type: sphere, center: [0, 0], radius: big}\n"
      "  - {type: box, min: [0, 0, 0], max: [1, -1, 1]}\n"
      "sky:\n"
      "  sun: {pitch: 95, radiance: -1}\n");
  EXPECT_TRUE(
      contains(p, "s.yaml:2:15: error: material 'm' color (an albedo)[0]: 2 is outside [0, 1]"))
      << joined(p);
  EXPECT_TRUE(
      contains(p,
               "s.yaml:2:34: error: material 'm' texture: unknown texture 'chequer' (known: "
               "solid, checker, brick, grid); did you mean 'checker'?"))
      << joined(p);
  EXPECT_TRUE(contains(p,
                       "s.yaml:4:28: error: a sphere center: expected a list of three numbers [x, "
                       "y, z], got a list of 2"))
      << joined(p);
  EXPECT_TRUE(contains(p, "s.yaml:4:44: error: a sphere radius: expected a number, got 'big'"))
      << joined(p);
  EXPECT_TRUE(contains(p, "s.yaml:5:38: error: a box max must exceed min along y")) << joined(p);
  EXPECT_TRUE(contains(p, "s.yaml:7:16: error: sun pitch (degrees): 95 is outside [-90, 90]"))
      << joined(p);
  EXPECT_TRUE(contains(p, "s.yaml:7:30: error: sun radiance: -1 is outside [0, 1e+07]"))
      << joined(p);
  EXPECT_EQ(p.size(), 7u) << joined(p);
}

TEST(SceneLoad, ReferencesAndNamesAreChecked) {
  const auto p = problemsOf(
      "materials:\n"
      "  brick: {texture: brick}\n"
      "rooms:\n"
      "  - {id: a, min: [0, 0, 0], max: [2, 2, 2], walls: brik}\n"
      "  - {id: a, min: [2, 0, 0], max: [4, 2, 2]}\n"
      "viewpoints:\n"
      "  - {name: Hall, position: [1, 1, 1]}\n"
      "  - {name: b, position: [1, 1, 1]}\n"
      "  - {name: b, position: [1, 1, 1]}\n");
  EXPECT_TRUE(contains(
      p, "s.yaml:4:52: error: room 'a' walls: unknown material 'brik' (did you mean 'brick'?)"))
      << joined(p);
  EXPECT_TRUE(contains(p, "s.yaml:5:10: error: duplicate room id 'a'")) << joined(p);
  EXPECT_TRUE(contains(p,
                       "s.yaml:7:12: error: viewpoint name 'Hall' must be lower-case letters, "
                       "digits, '_' or '-' (it names a file)"))
      << joined(p);
  EXPECT_TRUE(contains(p, "s.yaml:9:12: error: duplicate viewpoint name 'b'")) << joined(p);
  EXPECT_EQ(p.size(), 4u) << joined(p);
}

TEST(SceneLoad, OpeningsMustFitTheirWall) {
  const auto p = problemsOf(
      "rooms:\n"
      "  - id: a\n"
      "    min: [0, 0, 0]\n"
      "    max: [4, 2.5, 4]\n"
      "    openings:\n"
      "      - {wall: east, center: 3.8, width: 1}\n"
      "      - {wall: norht, center: 1, width: 1}\n"
      "      - {wall: south, type: window, center: 2, width: 1, sill: 2, height: 1}\n");
  EXPECT_TRUE(contains(p,
                       "s.yaml:6:30: error: an opening of room 'a' spans z 3.3 .. 4.3, outside its "
                       "east wall (0 .. 4)"))
      << joined(p);
  EXPECT_TRUE(contains(p,
                       "s.yaml:7:16: error: an opening of room 'a' wall: unknown wall 'norht' "
                       "(known: north, south, east, west); did you mean 'north'?"))
      << joined(p);
  EXPECT_TRUE(contains(p,
                       "s.yaml:8:9: error: an opening of room 'a' reaches 3 m above the floor, "
                       "above the room's height 2.5 m"))
      << joined(p);
  EXPECT_EQ(p.size(), 3u) << joined(p);
}

TEST(SceneLoad, DuplicateKeysAndNonFiniteNumbers) {
  const auto p = problemsOf("title: a\ntitle: b\nshading: {ambient: .nan}\n");
  EXPECT_TRUE(
      contains(p, "s.yaml:2:1: error: duplicate key 'title' in the scene (first at line 1)"))
      << joined(p);
  EXPECT_TRUE(
      contains(p, "s.yaml:3:20: error: shading ambient: must be a finite number, got '.nan'"))
      << joined(p);
  EXPECT_EQ(p.size(), 2u) << joined(p);
}

TEST(SceneLoad, MalformedYamlIsOneProblemWithItsPosition) {
  const auto p = problemsOf("rooms: [a, b\nviewpoints: {\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].rfind("s.yaml:", 0), 0u) << p[0];
  EXPECT_NE(p[0].find(": error: not valid YAML: "), std::string::npos) << p[0];
  // Line and column are numbers, 1-based.
  int line = 0, col = 0;
  ASSERT_EQ(std::sscanf(p[0].c_str(), "s.yaml:%d:%d: error:", &line, &col), 2) << p[0];
  EXPECT_GE(line, 1);
  EXPECT_GE(col, 1);
}

TEST(SceneLoad, EmptyAndNonMapDocuments) {
  const std::vector<std::string> empty{
      "s.yaml:1:1: error: empty scene file: expected a mapping with rooms, objects, viewpoints, "
      "..."};
  EXPECT_EQ(problemsOf(""), empty);
  EXPECT_EQ(problemsOf("# only a comment\n"), empty);
  EXPECT_EQ(
      problemsOf("- a\n- b\n"),
      std::vector<std::string>{"s.yaml:1:1: error: the scene: expected a mapping, got a list"});
  EXPECT_EQ(problemsOf("rooms: 3\n"),
            std::vector<std::string>{"s.yaml:1:8: error: rooms: expected a list, got '3'"});
}

TEST(SceneLoad, GarbageNeverCrashes) {
  // Odd inputs: none crashes (the sanitizer build checks), and none loads: each is a SceneError
  // whose every problem names the file.
  const char* inputs[] = {"\t\t", ":", "{", "[", "rooms: [{}]", "rooms: [[1, 2]]",
                          "objects: [{type: [1]}]", "materials: {a: 1}", "sky: {sun: 1}",
                          "viewpoints: [{position: [1, 2, 3, 4]}]", "\xff\xfe\x00",
                          "materials: [1, 2]", "rooms: [{id: a, min: [0,0,0], max: [1,1,1], "
                          "openings: [{wall: east}]}]", "&a [*a]", "!!binary abc"};
  for (const char* in : inputs) {
    bool failed = false;
    try {
      occ::parseScene(in, "s.yaml");
    } catch (const SceneError& e) {
      failed = true;
      EXPECT_FALSE(e.problems().empty()) << in;
      for (const auto& l : e.problems()) EXPECT_EQ(l.rfind("s.yaml:", 0), 0u) << l;
      for (const occ::Diagnostic& d : e.diagnostics()) {
        EXPECT_EQ(d.file, "s.yaml");
        EXPECT_EQ(d.severity, occ::Severity::Error);
        EXPECT_FALSE(d.code.empty()) << d.str();
      }
    }
    EXPECT_TRUE(failed) << "loaded: " << in;
  }
}

TEST(SceneLoad, ErrorMessageHasEveryProblemOnItsOwnLine) {
  try {
    occ::parseScene("a: 1\nb: 2\n", "s.yaml");
    FAIL() << "expected a SceneError";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()),
              "s.yaml:1:1: error: unknown key 'a' in the scene\n"
              "s.yaml:2:1: error: unknown key 'b' in the scene");
    ASSERT_EQ(e.diagnostics().size(), 2u);
    EXPECT_EQ(e.diagnostics()[1].line, 2);
    EXPECT_EQ(e.diagnostics()[1].column, 1);
    EXPECT_EQ(e.diagnostics()[1].code, "unknown-key");
  }
}

TEST(SceneLoad, MissingFileNamesThePath) {
  const std::string path = std::string(OCC_TEST_TMP) + "/no-such-scene.yaml";
  try {
    occ::loadScene(path);
    FAIL() << "expected a SceneError";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": error: no such file");
  }
  try {
    occ::loadScene(OCC_TEST_TMP);
    FAIL() << "expected a SceneError";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()),
              std::string(OCC_TEST_TMP) + ": error: is a directory, expected a scene file");
  }
}

TEST(SceneLoad, FileProblemsNameTheFile) {
  const std::string path = std::string(OCC_TEST_TMP) + "/scene_load_bad.yaml";
  {
    std::ofstream out(path);
    out << "rooms:\n  - id: x\n    min: [0, 0, 0]\n    max: [1, 1, 1]\n    floor: nothing\n";
  }
  try {
    occ::loadScene(path);
    FAIL() << "expected a SceneError";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()),
              path + ":5:12: error: room 'x' floor: unknown material 'nothing'");
  }
  // A binary file is not parsed as YAML.
  const std::string bin = std::string(OCC_TEST_TMP) + "/scene_load_binary.yaml";
  std::ofstream(bin, std::ios::binary) << std::string("rooms:\0\x01", 8);
  try {
    occ::loadScene(bin);
    FAIL() << "expected a SceneError";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()),
              bin + ":1:1: error: not a scene (binary data; expected YAML text)");
  }
}

// The shipped house: at least five rooms, a viewpoint per room at eye height inside it, named
// by its id, and a light far brighter than half's 65504.
TEST(SceneLoad, TheHouseMeetsTheIssue) {
  const occ::Scene s = occ::loadScene(std::string(OCC_SOURCE_DIR) + "/tours/house/scene.yaml");
  EXPECT_GE(s.rooms.size(), 5u);
  for (const occ::Room& r : s.rooms) {
    const occ::Viewpoint* v = occ::findViewpoint(s, r.id);
    ASSERT_NE(v, nullptr) << "no viewpoint for room " << r.id;
    EXPECT_DOUBLE_EQ(v->position.y, 1.6) << r.id;
    const occ::Room* in = occ::roomAt(s, v->position);
    ASSERT_NE(in, nullptr) << r.id;
    EXPECT_EQ(in->id, r.id);
    EXPECT_FALSE(v->title.empty());
  }
  // Every room has a doorway: some hole of its faces is a door (starts at its floor).
  for (int ri = 0; ri < int(s.rooms.size()); ++ri) {
    bool door = false;
    for (const occ::RoomFace& f : s.faces)
      if (f.room == ri && f.axis != 1)
        for (auto h = f.holeBegin; h < f.holeEnd; ++h)
          door = door || s.holes[h].lo[1] == s.rooms[ri].min.y;
    EXPECT_TRUE(door) << s.rooms[ri].id << " has no doorway";
  }
  float brightest = s.sky.sun.g;
  for (const occ::Material& m : s.materials) brightest = std::max(brightest, m.emission.g);
  EXPECT_GT(brightest, 65504.0f * 1.5f);
}

}  // namespace
