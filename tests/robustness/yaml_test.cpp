// Hostile YAML for the tour and scene loaders (docs/robustness.md): deep nesting, non-finite and
// huge numbers, 10 MB strings, duplicate keys, anchors and aliases (a billion-laughs bomb
// included), binary garbage and empty files. Each must come back as an error at
// FILE:LINE:COLUMN, quickly and without a crash; the exact places below are where yaml-cpp 0.7
// and the loaders put them.
#include "engine/scene/scene.hpp"
#include "engine/tour/tour.hpp"
#include "tests/robustness/robustness_util.hpp"

#include <gtest/gtest.h>

using namespace occ;
using namespace occ::robustness;

namespace {

struct TourResult {
  std::string path;
  TourLoad load;
  double seconds = 0;
};

TourResult tourFrom(const std::string& name, const std::string& bytes) {
  TourResult r;
  r.path = writeBytes(scratchDir("yaml_tour_" + name) / "tour.yaml", bytes);
  TourLoadOptions options;
  options.checkMapFiles = false;  // the maps are beside the point here
  r.seconds = secondsOf([&] { r.load = loadTour(r.path, options); });
  return r;
}

// The error at line:column whose message contains `part`, as FILE:LINE:COLUMN: error: ...
::testing::AssertionResult tourError(const TourResult& r, int line, int column,
                                     const std::string& part) {
  if (r.load.ok()) return ::testing::AssertionFailure() << r.path << " loaded without an error";
  for (const Diagnostic& d : r.load.diagnostics) {
    if (d.line != line || d.column != column || d.severity != Severity::Error) continue;
    const std::string s = d.str();
    const std::string want = r.path + ":" + std::to_string(line) + ":" + std::to_string(column) + ": error: ";
    if (s.rfind(want, 0) == 0 && s.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  }
  std::string all = joinDiagnostics(r.load.diagnostics);
  if (all.size() > 2000) all = all.substr(0, 2000) + "...";
  return ::testing::AssertionFailure() << "no error at " << line << ":" << column << " containing '"
                                       << part << "'; got:\n" << all;
}

struct SceneResult {
  std::string path;
  std::vector<std::string> problems;  // empty: it loaded
  double seconds = 0;
};

SceneResult sceneFrom(const std::string& name, const std::string& bytes) {
  SceneResult r;
  r.path = writeBytes(scratchDir("yaml_scene_" + name) / "scene.yaml", bytes);
  r.seconds = secondsOf([&] {
    try {
      (void)loadScene(r.path);
    } catch (const SceneError& e) {
      r.problems = e.problems();
    }
  });
  return r;
}

::testing::AssertionResult sceneProblem(const SceneResult& r, int line, int column,
                                        const std::string& part) {
  if (r.problems.empty()) return ::testing::AssertionFailure() << r.path << " loaded without an error";
  const std::string want = r.path + ":" + std::to_string(line) + ":" + std::to_string(column) + ": ";
  for (const std::string& p : r.problems)
    if (p.rfind(want, 0) == 0 && p.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  std::string all;
  for (const std::string& p : r.problems) all += p.substr(0, 300) + "\n";
  return ::testing::AssertionFailure() << "no problem at " << line << ":" << column << " containing '"
                                       << part << "'; got:\n" << all;
}

// Every problem of a failed scene names the file, with a place.
void expectAllPlaced(const SceneResult& r) {
  // Built piece by piece: `"^" + std::regex_replace(...)` trips GCC 12's -Wrestrict false
  // positive (https://gcc.gnu.org/bugzilla/show_bug.cgi?id=105329).
  std::string placed = "^";
  placed += std::regex_replace(r.path, std::regex(R"([.^$|()\[\]{}*+?\\])"), R"(\$&)");
  placed += R"(:\d+:\d+: )";
  const std::regex re(placed);
  for (const std::string& p : r.problems) EXPECT_TRUE(std::regex_search(p, re)) << p.substr(0, 300);
}

constexpr std::size_t kTenMegabytes = std::size_t(10) << 20;

const char* kValidTour = R"(occ_tour: 1
nodes:
  - id: a
    map: a.exr
)";

}  // namespace

// ---- tour loader ------------------------------------------------------------------------------

TEST(TourYaml, HundredThousandNestedFlowSequencesAreRefusedNotRecursedInto) {
  const TourResult r = tourFrom("deep_seq", nestedFlowSequences(100000));
  EXPECT_TRUE(tourError(r, 1, 1, "not valid YAML: nested too deeply"));
  EXPECT_EQ(r.load.diagnostics.size(), 1u);
  EXPECT_LT(r.seconds, 30.0);
}

TEST(TourYaml, HundredThousandNestedFlowMapsAreRefused) {
  const TourResult r = tourFrom("deep_map", nestedFlowMaps(100000));
  EXPECT_TRUE(tourError(r, 1, 1, "not valid YAML: nested too deeply"));
}

TEST(TourYaml, DeepBlockNestingIsRefusedWhereTheLimitIsReached) {
  // yaml-cpp counts about four levels of its parser per block sequence: the limit (2000) is
  // reached on line 500, at the 500th "-" (column 2 * 499 + 1 + 1).
  const TourResult r = tourFrom("deep_block", nestedBlockSequences(5000));
  EXPECT_TRUE(tourError(r, 500, 1000, "not valid YAML: nested too deeply"));
}

TEST(TourYaml, NanInfinityAndOverflowingNumbersAreErrorsAtTheirPlace) {
  const TourResult r = tourFrom("nonfinite", R"(occ_tour: 1
nodes:
  - id: a
    map: a.exr
    view: {yaw: .nan, pitch: .inf, fov: 1e400}
    north: -.inf
    position: [1e400, .NaN, 0]
    exposure: .Inf
)");
  EXPECT_TRUE(tourError(r, 5, 17, "nodes[0].view.yaw: must be a finite number, got '.nan'"));
  EXPECT_TRUE(tourError(r, 5, 30, "nodes[0].view.pitch: must be a finite number, got '.inf'"));
  EXPECT_TRUE(tourError(r, 5, 41, "nodes[0].view.fov: expected a number, got '1e400'"));
  EXPECT_TRUE(tourError(r, 6, 12, "nodes[0].north: must be a finite number, got '-.inf'"));
  EXPECT_TRUE(tourError(r, 7, 16, "position x: expected a number, got '1e400'"));
  EXPECT_TRUE(tourError(r, 7, 23, "position y: must be a finite number, got '.NaN'"));
  EXPECT_TRUE(tourError(r, 8, 15, "exposure: must be a finite number, got '.Inf'"));
}

TEST(TourYaml, TenMegabyteStringWhereANumberGoesIsAShortError) {
  const TourResult r = tourFrom("long_value", "occ_tour: " + longString(kTenMegabytes) + "\nnodes: []\n");
  EXPECT_TRUE(tourError(r, 1, 11, "occ_tour: expected a number, got 'xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx...'"));
  for (const Diagnostic& d : r.load.diagnostics) EXPECT_LT(d.message.size(), 200u);
  EXPECT_LT(r.seconds, 60.0);
}

TEST(TourYaml, TenMegabyteTitleLoads) {
  const TourResult r = tourFrom("long_title", std::string(kValidTour) + "title: \"" +
                                                  longString(kTenMegabytes) + "\"\n");
  ASSERT_TRUE(r.load.ok()) << joinDiagnostics(r.load.diagnostics).substr(0, 500);
  EXPECT_EQ(r.load.tour.title.size(), kTenMegabytes);
}

TEST(TourYaml, TenMegabyteKeyIsAShortUnknownKeyError) {
  // An explicit key (`? `) may be any length (an implicit one stops at 1024 characters).
  const TourResult r = tourFrom("long_key", std::string(kValidTour) + "? " + longString(kTenMegabytes) + "\n: 1\n");
  EXPECT_TRUE(tourError(r, 5, 3, "unknown key 'xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx...' in the tour"));
  for (const Diagnostic& d : r.load.diagnostics) EXPECT_LT(d.message.size(), 200u);
  EXPECT_LT(r.seconds, 60.0);
}

TEST(TourYaml, DuplicateKeysAreErrorsAtTheSecondOne) {
  const TourResult r = tourFrom("duplicates", R"(occ_tour: 1
title: a
title: b
nodes:
  - id: a
    map: a.exr
    id: b
)");
  EXPECT_TRUE(tourError(r, 3, 1, "duplicate key 'title' in the tour (first at line 2)"));
  EXPECT_TRUE(tourError(r, 7, 5, "duplicate key 'id'"));
}

TEST(TourYaml, AnchorsAndAliasesShareValues) {
  const TourResult r = tourFrom("aliases", R"(occ_tour: 1
nodes:
  - id: a
    map: a.exr
    view: &v {yaw: 10, fov: 80}
  - id: b
    map: b.exr
    view: *v
)");
  ASSERT_TRUE(r.load.ok()) << joinDiagnostics(r.load.diagnostics);
  ASSERT_EQ(r.load.tour.nodes.size(), 2u);
  EXPECT_DOUBLE_EQ(r.load.tour.nodes[1].view.yaw, 10.0);
  EXPECT_DOUBLE_EQ(r.load.tour.nodes[1].view.fov, 80.0);
}

TEST(TourYaml, AnAliasToNoAnchorIsAnError) {
  const TourResult r = tourFrom("undefined_alias", std::string(kValidTour) + "    hotspots: *nothere\n");
  EXPECT_TRUE(tourError(r, 5, 15, "not valid YAML: the referenced anchor is not defined"));
}

TEST(TourYaml, BillionLaughsIsNotExpanded) {
  // nodes: ten lists of ten lists ... of "lol" (10^9 leaves if expanded): one error per node.
  const TourResult r = tourFrom("alias_bomb", aliasBomb("occ_tour: 1\n", "nodes"));
  EXPECT_TRUE(tourError(r, 2, 1, "unknown key 'a0' in the tour"));
  EXPECT_TRUE(tourError(r, 10, 5, "nodes[9]: expected a mapping, got a list"));
  EXPECT_EQ(r.load.diagnostics.size(), 20u);  // a0..a8 unknown, a9 unknown, ten nodes
  EXPECT_LT(r.seconds, 5.0);
}

TEST(TourYaml, BinaryGarbageIsNotATourFile) {
  const TourResult r = tourFrom("binary", randomBytes(4096, 1));
  EXPECT_TRUE(tourError(r, 1, 1, "not a tour file (binary data; expected YAML text)"));
  std::string noNul = randomBytes(4096, 2);
  for (char& c : noNul)
    if (c == '\0') c = '\x01';
  const TourResult r2 = tourFrom("binary_no_nul", noNul);
  EXPECT_TRUE(tourError(r2, 12, 89, "not valid YAML: illegal map value"));
}

TEST(TourYaml, EmptyAndCommentOnlyFilesAreErrorsAtTheStart) {
  EXPECT_TRUE(tourError(tourFrom("empty", ""), 1, 1, "empty tour file"));
  EXPECT_TRUE(tourError(tourFrom("comment", "# nothing here\n\n"), 1, 1, "empty tour file"));
}

// ---- scene loader -----------------------------------------------------------------------------

TEST(SceneYaml, DeepNestingIsRefused) {
  const SceneResult seq = sceneFrom("deep_seq", nestedFlowSequences(100000));
  EXPECT_TRUE(sceneProblem(seq, 1, 1, "not valid YAML: nested too deeply"));
  EXPECT_EQ(seq.problems.size(), 1u);
  EXPECT_TRUE(sceneProblem(sceneFrom("deep_map", nestedFlowMaps(100000)), 1, 1,
                           "not valid YAML: nested too deeply"));
  EXPECT_TRUE(sceneProblem(sceneFrom("deep_block", nestedBlockSequences(5000)), 500, 1000,
                           "not valid YAML: nested too deeply"));
}

TEST(SceneYaml, NanInfinityAndOverflowingNumbersAreProblemsAtTheirPlace) {
  const SceneResult r = sceneFrom("nonfinite", R"(sky:
  sun: {yaw: .nan, pitch: .inf, diameter: 1e400, radiance: [-.inf, 1, 1]}
shading: {ambient: .NaN}
)");
  EXPECT_TRUE(sceneProblem(r, 2, 14, "sun yaw (degrees): must be a finite number, got '.nan'"));
  EXPECT_TRUE(sceneProblem(r, 2, 27, "sun pitch (degrees): must be a finite number, got '.inf'"));
  EXPECT_TRUE(sceneProblem(r, 2, 43, "sun diameter (degrees): expected a number, got '1e400'"));
  EXPECT_TRUE(sceneProblem(r, 2, 61, "sun radiance[0]: must be a finite number, got '-.inf'"));
  EXPECT_TRUE(sceneProblem(r, 3, 20, "shading ambient: must be a finite number, got '.NaN'"));
  EXPECT_EQ(r.problems.size(), 5u);
}

TEST(SceneYaml, TenMegabyteStringWhereANumberGoesIsAShortProblem) {
  const SceneResult r = sceneFrom("long_value", "sky:\n  sun: {yaw: " + longString(kTenMegabytes) + "}\n");
  EXPECT_TRUE(sceneProblem(
      r, 2, 14,
      "sun yaw (degrees): expected a number, got 'xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx...'"));
  for (const std::string& p : r.problems) EXPECT_LT(p.size(), 400u);
  EXPECT_LT(r.seconds, 60.0);
}

TEST(SceneYaml, TenMegabyteTitleLoads) {
  const SceneResult r = sceneFrom("long_title", "title: \"" + longString(kTenMegabytes) + "\"\n");
  EXPECT_TRUE(r.problems.empty()) << (r.problems.empty() ? "" : r.problems[0].substr(0, 300));
}

TEST(SceneYaml, DuplicateKeysAreProblemsAtTheSecondOne) {
  const SceneResult r = sceneFrom("duplicates", "title: a\nsky: {zenith: [1, 1, 1], zenith: [2, 2, 2]}\ntitle: b\n");
  EXPECT_TRUE(sceneProblem(r, 2, 26, "duplicate key 'zenith' in sky"));
  EXPECT_TRUE(sceneProblem(r, 3, 1, "duplicate key 'title' in the scene"));
}

TEST(SceneYaml, AliasesAreFollowedAndABombIsNotExpanded) {
  const SceneResult undefinedAlias = sceneFrom("undefined_alias", "title: *nothere\n");
  EXPECT_TRUE(
      sceneProblem(undefinedAlias, 1, 8, "not valid YAML: the referenced anchor is not defined"));
  const SceneResult bomb = sceneFrom("alias_bomb", aliasBomb("", "rooms"));
  EXPECT_TRUE(sceneProblem(bomb, 1, 1, "unknown key 'a0' in the scene"));
  EXPECT_TRUE(sceneProblem(bomb, 9, 5, "a room: expected a mapping, got a list"));
  EXPECT_EQ(bomb.problems.size(), 20u);  // a0..a9 unknown, ten rooms that are lists
  EXPECT_LT(bomb.seconds, 5.0);
  expectAllPlaced(bomb);
}

TEST(SceneYaml, BinaryGarbageIsNotASceneFile) {
  const SceneResult r = sceneFrom("binary", randomBytes(4096, 1));
  EXPECT_TRUE(sceneProblem(r, 1, 1, "not a scene (binary data; expected YAML text)"));
  EXPECT_EQ(r.problems.size(), 1u);
  expectAllPlaced(r);
  std::string noNul = randomBytes(4096, 1);
  for (char& c : noNul)
    if (c == '\0') c = '\x01';
  // Without a NUL byte it is read as YAML: here a single scalar where the scene's mapping goes.
  const SceneResult r2 = sceneFrom("binary_no_nul", noNul);
  EXPECT_TRUE(sceneProblem(r2, 2, 1, "error: the scene: expected a mapping, got '"));
  EXPECT_EQ(r2.problems.size(), 1u);
  expectAllPlaced(r2);
}

TEST(SceneYaml, EmptyFileIsAProblemAtTheStart) {
  const SceneResult r = sceneFrom("empty", "");
  EXPECT_TRUE(sceneProblem(r, 1, 1, "empty scene file"));
  EXPECT_EQ(r.problems.size(), 1u);
}
