// The scene loader: every problem reported with FILE:LINE:COLUMN (1-based), nearest-key
// suggestions, types and ranges checked, malformed and empty input never crash; the shipped
// house satisfies the issue's requirements.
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
  EXPECT_TRUE(contains(p, "s.yaml:3:5: unknown key 'minn' in room 'a': did you mean 'min'?"))
      << joined(p);
  EXPECT_TRUE(contains(p, "s.yaml:2:5: room 'a' needs 'min'")) << joined(p);
  EXPECT_EQ(p.size(), 2u) << joined(p);
}

TEST(SceneLoad, UnknownTopLevelKeyAndFarOffKeysListTheKnownOnes) {
  const auto p = problemsOf("viewpoint: []\nzzzzzzzzzzzz: 1\n");
  ASSERT_EQ(p.size(), 2u) << joined(p);
  EXPECT_EQ(p[0], "s.yaml:1:1: unknown key 'viewpoint' in the scene: did you mean 'viewpoints'?");
  EXPECT_EQ(p[1],
            "s.yaml:2:1: unknown key 'zzzzzzzzzzzz' in the scene: known: title, sky, shading, "
            "materials, rooms, objects, viewpoints");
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
  EXPECT_TRUE(contains(p, "s.yaml:2:15: material 'm' color (an albedo) component must be in [0, 1], not 2"))
      << joined(p);
  EXPECT_TRUE(contains(
      p, "s.yaml:2:34: material 'm' texture 'chequer' is not one of the choices: did you mean 'checker'?"))
      << joined(p);
  EXPECT_TRUE(contains(
      p, "s.yaml:4:28: a sphere center must be a list of three numbers [x, y, z], not a list"))
      << joined(p);
  EXPECT_TRUE(contains(p, "s.yaml:4:44: a sphere radius must be a number, not 'big'")) << joined(p);
  EXPECT_TRUE(contains(p, "s.yaml:5:38: a box max must exceed min along y")) << joined(p);
  EXPECT_TRUE(contains(p, "s.yaml:7:16: sun pitch (degrees) must be in [-90, 90], not 95"))
      << joined(p);
  EXPECT_TRUE(contains(p, "s.yaml:7:30: sun radiance must be in [0, 1e+07], not -1")) << joined(p);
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
  EXPECT_TRUE(contains(p, "s.yaml:4:52: room 'a' walls names unknown material 'brik': did you mean 'brick'?"))
      << joined(p);
  EXPECT_TRUE(contains(p, "s.yaml:5:10: duplicate room id 'a'")) << joined(p);
  EXPECT_TRUE(contains(p,
                       "s.yaml:7:12: viewpoint name 'Hall' must be lower-case letters, digits, "
                       "'_' or '-' (it names a file)"))
      << joined(p);
  EXPECT_TRUE(contains(p, "s.yaml:9:12: duplicate viewpoint name 'b'")) << joined(p);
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
                       "s.yaml:6:30: an opening of room 'a' spans z 3.3 .. 4.3, outside its "
                       "east wall (0 .. 4)"))
      << joined(p);
  EXPECT_TRUE(contains(p,
                       "s.yaml:7:16: opening wall 'norht' is not one of the choices: did you mean "
                       "'north'?"))
      << joined(p);
  EXPECT_TRUE(contains(p,
                       "s.yaml:8:9: an opening of room 'a' reaches 3 m above the floor, above the "
                       "room's height 2.5 m"))
      << joined(p);
  EXPECT_EQ(p.size(), 3u) << joined(p);
}

TEST(SceneLoad, DuplicateKeysAndNonFiniteNumbers) {
  const auto p = problemsOf("title: a\ntitle: b\nshading: {ambient: .nan}\n");
  EXPECT_TRUE(contains(p, "s.yaml:2:1: duplicate key 'title' in the scene")) << joined(p);
  EXPECT_TRUE(contains(p, "s.yaml:3:20: shading ambient must be finite, not .nan")) << joined(p);
  EXPECT_EQ(p.size(), 2u) << joined(p);
}

TEST(SceneLoad, MalformedYamlIsOneProblemWithItsPosition) {
  const auto p = problemsOf("rooms: [a, b\nviewpoints: {\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].rfind("s.yaml:", 0), 0u) << p[0];
  EXPECT_NE(p[0].find("malformed YAML"), std::string::npos) << p[0];
  // Line and column are numbers, 1-based.
  int line = 0, col = 0;
  ASSERT_EQ(std::sscanf(p[0].c_str(), "s.yaml:%d:%d:", &line, &col), 2) << p[0];
  EXPECT_GE(line, 1);
  EXPECT_GE(col, 1);
}

TEST(SceneLoad, EmptyAndNonMapDocuments) {
  EXPECT_EQ(problemsOf(""),
            std::vector<std::string>{
                "s.yaml:1:1: empty scene file: expected a map with rooms, objects, viewpoints, ..."});
  EXPECT_EQ(problemsOf("# only a comment\n"),
            std::vector<std::string>{
                "s.yaml:1:1: empty scene file: expected a map with rooms, objects, viewpoints, ..."});
  EXPECT_EQ(problemsOf("- a\n- b\n"),
            std::vector<std::string>{"s.yaml:1:1: the scene must be a map of keys, not a list"});
  EXPECT_EQ(problemsOf("rooms: 3\n"),
            std::vector<std::string>{"s.yaml:1:8: rooms must be a list, not '3'"});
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
    const std::vector<std::string> problems = problemsOf(in);
    EXPECT_FALSE(problems.empty()) << "loaded: " << in;
    for (const auto& l : problems) EXPECT_EQ(l.rfind("s.yaml:", 0), 0u) << l;
  }
}

TEST(SceneLoad, ErrorMessageHasEveryProblemOnItsOwnLine) {
  try {
    occ::parseScene("a: 1\nb: 2\n", "s.yaml");
    FAIL() << "expected a SceneError";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()),
              "s.yaml:1:1: unknown key 'a' in the scene: known: title, sky, shading, materials, "
              "rooms, objects, viewpoints\n"
              "s.yaml:2:1: unknown key 'b' in the scene: known: title, sky, shading, materials, "
              "rooms, objects, viewpoints");
  }
}

TEST(SceneLoad, MissingFileNamesThePath) {
  const std::string path = std::string(OCC_TEST_TMP) + "/no-such-scene.yaml";
  try {
    occ::loadScene(path);
    FAIL() << "expected a SceneError";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": cannot open scene file");
  }
  try {
    occ::loadScene(OCC_TEST_TMP);
    FAIL() << "expected a SceneError";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()), std::string(OCC_TEST_TMP) + ": is a directory, not a scene file");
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
              path + ":5:12: room 'x' floor names unknown material 'nothing': known: default");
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
