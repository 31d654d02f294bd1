// occ lint: each check with its line and column, JSON output, and the command's exit status.
#include "engine/tour/lint.hpp"

#include "engine/maps/map_file.hpp"
#include "tests/occ_command.hpp"
#include "tests/tour/test_maps.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using namespace occ;

namespace {

fs::path lintDir(const std::string& name) {
  const fs::path d = fs::path(OCC_TEST_TMP) / "lint" / name;
  fs::remove_all(d);
  fs::create_directories(d / "maps");
  return d;
}

void writeTinyMap(const fs::path& p, double delta = 0.1) {
  EnvMap m = EnvMap::allocate(Layout::fromDelta(LayoutKind::Cross, delta));
  for (auto& v : m.rgb) v = 0.5f;
  writeMap(m, p.string());
}

const Diagnostic* find(const LintResult& r, const std::string& code, int line) {
  for (const auto& d : r.diagnostics)
    if (d.code == code && d.line == line) return &d;
  std::string all;
  for (const auto& d : r.diagnostics) all += d.str() + " [" + d.code + "]\n";
  ADD_FAILURE() << "no '" << code << "' at line " << line << "; got:\n" << all;
  return nullptr;
}

// A tour with one of each problem lint finds beyond loading.
fs::path brokenTour() {
  const fs::path d = lintDir("broken");
  for (const char* n : {"a", "b", "c", "d"}) writeTinyMap(d / "maps" / (std::string(n) + ".exr"));
  writeTinyMap(d / "maps" / "fine.exr", 0.02);  // 5x finer than the median
  std::ofstream(d / "maps" / "corrupt.exr") << "this is not an OpenEXR file";
  fs::create_directories(d.parent_path() / "elsewhere");
  writeTinyMap(d.parent_path() / "elsewhere" / "out.exr");
  std::ofstream(d / "tour.yaml") << R"(occ_tour: 1
start: a
nodes:
  - id: a
    map: maps/a.exr
    limits: {pitch: [-30, 30]}
    hotspots:
      - {id: to-b, target: b, yaw: 0, pitch: -40}
      - {id: to-c, target: c, yaw: 90, pitch: 0}
  - id: b
    map: maps/b.exr
    hotspots: [{id: back, target: a, yaw: 180, pitch: 0}]
  - id: c
    map: maps/corrupt.exr
  - id: lonely
    map: maps/fine.exr
    hotspots: [{id: x, target: a, yaw: 0, pitch: 0}]
  - id: away
    map: ../elsewhere/out.exr
  - id: d
    map: maps/d.exr
    limits: {yaw: [-45, 45]}
    hotspots: [{id: back, target: a, yaw: 90, pitch: 0}]
)";
  return d / "tour.yaml";
}

TEST(Lint, EveryCheckWithItsPlace) {
  const fs::path p = brokenTour();
  const LintResult r = lintTour(p.string());
  const Diagnostic* d;
  d = find(r, "hotspot-outside-limits", 8);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->column, 46);
  EXPECT_EQ(d->severity, Severity::Error);
  EXPECT_EQ(d->message, "hotspot 'to-b' at pitch -40 is outside node 'a''s pitch limits [-30, 30]");
  d = find(r, "no-way-back", 9);  // a -> c, c has no hotspots
  ASSERT_TRUE(d);
  EXPECT_EQ(d->severity, Severity::Warning);
  EXPECT_EQ(d->column, 28);
  EXPECT_EQ(d->message, "link 'to-c' from 'a' to 'c' has no way back ('c' has no link to 'a')");
  d = find(r, "unreadable-map", 14);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->severity, Severity::Error);
  EXPECT_EQ(d->column, 10);
  d = find(r, "unreachable", 15);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->message, "node 'lonely' is unreachable from the start node 'a'");
  EXPECT_EQ(d->column, 9);
  d = find(r, "resolution", 16);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->severity, Severity::Warning);
  EXPECT_NE(d->message.find("5.0x finer than the tour's median (100 mrad)"), std::string::npos)
      << d->message;
  d = find(r, "path-outside-tour", 19);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->severity, Severity::Warning);
  find(r, "unreachable", 18);  // away
  find(r, "unreachable", 20);  // d
  d = find(r, "hotspot-outside-limits", 23);
  ASSERT_TRUE(d);
  EXPECT_NE(d->message.find("yaw limits [-45, 45]"), std::string::npos);
  // lonely -> a and d -> a have no way back either; b -> a does.
  find(r, "no-way-back", 17);
  find(r, "no-way-back", 23);
  EXPECT_EQ(r.errors, 6);
  EXPECT_EQ(r.warnings, 5);
  // Sorted by line.
  for (size_t i = 1; i < r.diagnostics.size(); ++i)
    EXPECT_LE(r.diagnostics[i - 1].line, r.diagnostics[i].line);
}

TEST(Lint, ACleanTourHasNothingToSay) {
  const fs::path d = lintDir("clean");
  writeTinyMap(d / "maps" / "a.exr");
  writeTinyMap(d / "maps" / "b.exr", 0.05);  // 2x: within 4x
  std::ofstream(d / "tour.yaml") << R"(occ_tour: 1
nodes:
  - {id: a, map: maps/a.exr, hotspots: [{id: go, target: b, yaw: 0, pitch: 0}]}
  - {id: b, map: maps/b.exr, hotspots: [{id: go, target: a, yaw: 0, pitch: 0}]}
)";
  const LintResult r = lintTour((d / "tour.yaml").string());
  EXPECT_TRUE(r.diagnostics.empty()) << r.diagnostics[0].str();
  EXPECT_EQ(lintJson("t.yaml", r), "{\"file\": \"t.yaml\", \"errors\": 0, \"warnings\": 0, \"diagnostics\": []}\n");
}

TEST(Lint, LoadErrorsAreLintErrors) {
  const fs::path d = lintDir("load");
  std::ofstream(d / "tour.yaml") << "occ_tour: 1\nnodes:\n  - {id: a, map: maps/missing.exr}\n";
  const LintResult r = lintTour((d / "tour.yaml").string());
  ASSERT_EQ(r.diagnostics.size(), 1u);
  EXPECT_EQ(r.diagnostics[0].code, "missing-map");
  EXPECT_EQ(r.diagnostics[0].line, 3);
  EXPECT_EQ(r.diagnostics[0].column, 18);
  const std::string j = lintJson("t\"x.yaml", r);
  EXPECT_NE(j.find("\"file\": \"t\\\"x.yaml\""), std::string::npos) << j;
  EXPECT_NE(j.find("\"line\": 3, \"column\": 18, \"severity\": \"error\", \"code\": \"missing-map\""),
            std::string::npos)
      << j;
}

// Runs the occ command; returns the exit status and fills `out` with its stdout, then stderr.
int occ(const std::string& args, std::string& out) {
  const occ::test::OccResult r = occ::test::runOcc(args, OCC_TEST_TMP + std::string("/lint"));
  out = r.out + r.err;
  return r.status;
}

TEST(LintCommand, ExitStatusAndOutput) {
  ASSERT_TRUE(fs::exists(OCC_BINARY)) << "the occ binary is missing: " << OCC_BINARY;
  std::string out;
  const fs::path broken = brokenTour();
  EXPECT_EQ(occ("lint \"" + broken.string() + "\"", out), 1);
  EXPECT_NE(out.find(broken.string() + ":8:46: error: hotspot 'to-b' at pitch -40"), std::string::npos) << out;
  EXPECT_NE(out.find(": 6 errors, 5 warnings"), std::string::npos) << out;
  EXPECT_EQ(occ("lint --json \"" + broken.string() + "\"", out), 1);
  EXPECT_EQ(out.rfind("{\"file\": ", 0), 0u) << out;
  EXPECT_NE(out.find("\"errors\": 6, \"warnings\": 5"), std::string::npos) << out;

  // Warnings only: exit 0.
  const fs::path d = lintDir("warn");
  writeTinyMap(d / "maps" / "a.exr");
  std::ofstream(d / "tour.yaml")
      << "occ_tour: 1\nnodes:\n  - {id: a, map: maps/a.exr, hotspots: [{id: go, target: b, yaw: 0, pitch: 0}]}\n"
         "  - {id: b, map: maps/a.exr}\n";
  EXPECT_EQ(occ("lint \"" + (d / "tour.yaml").string() + "\"", out), 0) << out;
  EXPECT_NE(out.find("0 errors, 1 warning\n"), std::string::npos) << out;

  // Each run of occ costs a process start: one usage error stands for all (CLI11 + main.cpp).
  EXPECT_EQ(occ("lint --bogus x.yaml", out), 2) << out;
}

}  // namespace
