// Hostile YAML for the playback-script loader (docs/robustness.md): the same cases as the tour
// and scene loaders (yaml_test.cpp), each an error at FILE:LINE:COLUMN, never a crash.
#include "engine/play/script.hpp"
#include "tests/robustness/robustness_util.hpp"

#include <gtest/gtest.h>

using namespace occ;
using namespace occ::robustness;

namespace {

struct ScriptResult {
  std::string path;
  ScriptLoad load;
  double seconds = 0;
};

ScriptResult scriptFrom(const std::string& name, const std::string& bytes) {
  ScriptResult r;
  const fs::path dir = scratchDir("yaml_script_" + name);
  // The tour it names exists and loads (its maps need not): the script's own problems only.
  writeBytes(dir / "tour.yaml", "occ_tour: 1\nnodes:\n  - {id: hall, map: hall.exr, hotspots: [{id: door, target: hall}]}\n");
  r.path = writeBytes(dir / "walk.yaml", bytes);
  r.seconds = secondsOf([&] { r.load = loadScript(r.path); });
  return r;
}

::testing::AssertionResult scriptError(const ScriptResult& r, int line, int column,
                                       const std::string& part) {
  if (r.load.ok()) return ::testing::AssertionFailure() << r.path << " loaded without an error";
  const std::string want = r.path + ":" + std::to_string(line) + ":" + std::to_string(column) + ": error: ";
  for (const Diagnostic& d : r.load.diagnostics) {
    const std::string s = d.str();
    if (s.rfind(want, 0) == 0 && s.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  }
  std::string all = joinDiagnostics(r.load.diagnostics);
  if (all.size() > 2000) all = all.substr(0, 2000) + "...";
  return ::testing::AssertionFailure() << "no error at " << line << ":" << column << " containing '"
                                       << part << "'; got:\n" << all;
}

constexpr std::size_t kTenMegabytes = std::size_t(10) << 20;
const char* kHead = "occ_script: 1\ntour: tour.yaml\n";

}  // namespace

TEST(ScriptYaml, DeepNestingIsRefused) {
  EXPECT_TRUE(scriptError(scriptFrom("deep_seq", nestedFlowSequences(100000)), 1, 1,
                          "not valid YAML: nested too deeply"));
  EXPECT_TRUE(scriptError(scriptFrom("deep_map", nestedFlowMaps(100000)), 1, 1,
                          "not valid YAML: nested too deeply"));
  EXPECT_TRUE(scriptError(scriptFrom("deep_block", nestedBlockSequences(5000)), 500, 1000,
                          "not valid YAML: nested too deeply"));
}

TEST(ScriptYaml, NanInfinityAndOverflowingNumbersAreErrorsAtTheirPlace) {
  const ScriptResult r = scriptFrom("nonfinite", std::string(kHead) + R"(fps: .inf
steps:
  - look: {yaw: .nan, pitch: 1e400, duration: 1}
  - wait: -.inf
  - zoom: {fov: .NaN}
)");
  EXPECT_TRUE(scriptError(r, 3, 6, "fps: must be a finite number, got '.inf'"));
  EXPECT_TRUE(scriptError(r, 5, 17, "steps[0] (look).yaw: must be a finite number, got '.nan'"));
  EXPECT_TRUE(scriptError(r, 5, 30, "steps[0] (look).pitch: expected a number, got '1e400'"));
  EXPECT_TRUE(scriptError(r, 6, 11, "steps[1] (wait): must be a finite number, got '-.inf'"));
  EXPECT_TRUE(scriptError(r, 7, 17, "steps[2] (zoom).fov: must be a finite number, got '.NaN'"));
  EXPECT_EQ(r.load.diagnostics.size(), 5u);
}

TEST(ScriptYaml, TenMegabyteStringsAreShortErrors) {
  const ScriptResult r = scriptFrom("long_value", std::string(kHead) + "fps: " + longString(kTenMegabytes) + "\nsteps: [{wait: 1}]\n");
  EXPECT_TRUE(scriptError(r, 3, 6, "'xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx...'"));
  for (const Diagnostic& d : r.load.diagnostics) EXPECT_LT(d.message.size(), 200u);
  const ScriptResult k = scriptFrom("long_key", std::string(kHead) + "steps: [{wait: 1}]\n? " + longString(kTenMegabytes) + "\n: 1\n");
  EXPECT_TRUE(scriptError(k, 4, 3, "unknown key 'xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx...'"));
  for (const Diagnostic& d : k.load.diagnostics) EXPECT_LT(d.message.size(), 200u);
  EXPECT_LT(r.seconds + k.seconds, 120.0);
}

TEST(ScriptYaml, DuplicateKeysAreErrorsAtTheSecondOne) {
  const ScriptResult r = scriptFrom("duplicates", std::string(kHead) + "fps: 30\nfps: 25\nsteps: [{wait: 1}]\n");
  EXPECT_TRUE(scriptError(r, 4, 1, "duplicate key 'fps'"));
}

TEST(ScriptYaml, AliasesAreFollowedAndABombIsNotExpanded) {
  const ScriptResult ok = scriptFrom("aliases", std::string(kHead) + "steps:\n  - &w {wait: 0.5}\n  - *w\n");
  ASSERT_TRUE(ok.load.ok()) << joinDiagnostics(ok.load.diagnostics);
  EXPECT_EQ(ok.load.script.steps.size(), 2u);
  const ScriptResult undefinedAlias = scriptFrom("undefined_alias", std::string(kHead) + "steps: *nothere\n");
  EXPECT_TRUE(scriptError(undefinedAlias, 3, 8, "not valid YAML: the referenced anchor is not defined"));
  const ScriptResult bomb = scriptFrom("alias_bomb", aliasBomb(kHead, "steps"));
  EXPECT_FALSE(bomb.load.ok());
  EXPECT_LT(bomb.load.diagnostics.size(), 40u);
  EXPECT_LT(bomb.seconds, 5.0);
  for (const Diagnostic& d : bomb.load.diagnostics) {
    EXPECT_GT(d.line, 0);
    EXPECT_GT(d.column, 0);
  }
}

TEST(ScriptYaml, BinaryGarbageAndEmptyFilesAreErrorsAtTheStart) {
  EXPECT_TRUE(scriptError(scriptFrom("binary", randomBytes(4096, 1)), 1, 1,
                          "not a script (binary data; expected YAML text)"));
  std::string noNul = randomBytes(4096, 2);
  for (char& c : noNul)
    if (c == '\0') c = '\x01';
  EXPECT_TRUE(scriptError(scriptFrom("binary_no_nul", noNul), 12, 89, "not valid YAML: illegal map value"));
  const ScriptResult empty = scriptFrom("empty", "");
  ASSERT_FALSE(empty.load.ok());
  ASSERT_FALSE(empty.load.diagnostics.empty());
  EXPECT_EQ(empty.load.diagnostics[0].line, 1);
  EXPECT_EQ(empty.load.diagnostics[0].column, 1);
}
