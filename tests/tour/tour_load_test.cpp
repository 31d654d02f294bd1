// The tour file: loading, defaults inheritance, auto hotspot directions, and every validation
// error with its line and column.
#include "engine/maps/map_file.hpp"
#include "engine/tour/tour.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using namespace occ;

namespace {

// A scratch folder with empty stand-ins for map files: loading checks only that they exist.
fs::path scratch(const std::string& name) {
  const fs::path d = fs::path(OCC_TEST_TMP) / "tour_load" / name;
  fs::create_directories(d / "maps");
  for (const char* m : {"hall", "kitchen", "garden"}) std::ofstream(d / "maps" / (std::string(m) + ".exr")) << "x";
  return d;
}

TourLoad parse(const std::string& text, const std::string& name = "t") {
  return parseTour(text, (scratch(name) / "tour.yaml").string());
}

// The diagnostic at line:column, or a failure listing all of them.
const Diagnostic* at(const TourLoad& l, int line, int col) {
  for (const auto& d : l.diagnostics)
    if (d.line == line && d.column == col) return &d;
  ADD_FAILURE() << "no diagnostic at " << line << ":" << col << "; got:\n"
                << joinDiagnostics(l.diagnostics);
  return nullptr;
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

const char* kExample = R"(occ_tour: 1
title: Demo house
start: hall
defaults:
  view: {yaw: 0, pitch: 0, fov: 90}
  limits: {pitch: [-85, 85], fov: [30, 110]}
  transition: {type: zoom-blend, duration: 0.8}
  exposure: 0
nodes:
  - id: hall
    title: Hall
    map: maps/hall.exr
    north: 0
    position: [0, 1.6, 0]
    view: {yaw: 30}
    limits: {yaw: [-90, 90]}
    hotspots:
      - id: to-kitchen
        title: Kitchen
        target: kitchen
        yaw: 75
        pitch: -5
        target_view: {yaw: 180}
        transition: {type: blend, duration: 0.5}
      - id: painting
        yaw: -20
        pitch: 10
        text: Oil painting, 1890
  - id: kitchen
    map: maps/kitchen.exr
    exposure: 1.5
    transition: {duration: 0.25}
    hotspots:
      - {id: back, target: hall, yaw: 190, pitch: 0}
)";

TEST(TourLoad, TheIssueExampleLoadsWithEveryValue) {
  const TourLoad l = parse(kExample, "example");
  ASSERT_TRUE(l.ok()) << joinDiagnostics(l.diagnostics);
  EXPECT_TRUE(l.diagnostics.empty()) << joinDiagnostics(l.diagnostics);
  const Tour& t = l.tour;
  EXPECT_EQ(t.title, "Demo house");
  ASSERT_EQ(t.nodes.size(), 2u);
  EXPECT_EQ(t.start, 0);
  const TourNode& hall = t.nodes[0];
  EXPECT_EQ(hall.title, "Hall");
  EXPECT_EQ(hall.map, (scratch("example") / "maps" / "hall.exr").lexically_normal().string());
  EXPECT_EQ(hall.mapAsWritten, "maps/hall.exr");
  ASSERT_TRUE(hall.position.has_value());
  EXPECT_DOUBLE_EQ(hall.position->y, 1.6);
  // Defaults inheritance: the node's own yaw wins, pitch and fov come from defaults.
  EXPECT_DOUBLE_EQ(hall.view.yaw, 30.0);
  EXPECT_DOUBLE_EQ(hall.view.pitch, 0.0);
  EXPECT_DOUBLE_EQ(hall.view.fov, 90.0);
  EXPECT_DOUBLE_EQ(hall.limits.pitchMin, -85.0);
  EXPECT_DOUBLE_EQ(hall.limits.pitchMax, 85.0);
  EXPECT_DOUBLE_EQ(hall.limits.fovMin, 30.0);
  EXPECT_DOUBLE_EQ(hall.limits.fovMax, 110.0);
  ASSERT_TRUE(hall.limits.yaw.has_value());
  EXPECT_DOUBLE_EQ(hall.limits.yaw->first, -90.0);
  EXPECT_DOUBLE_EQ(hall.limits.yaw->second, 90.0);
  EXPECT_EQ(hall.transition.type, TransitionType::ZoomBlend);
  EXPECT_DOUBLE_EQ(hall.transition.duration, 0.8);
  ASSERT_EQ(hall.hotspots.size(), 2u);
  const Hotspot& link = hall.hotspots[0];
  EXPECT_EQ(link.id, "to-kitchen");
  EXPECT_EQ(link.title, "Kitchen");
  EXPECT_EQ(link.targetIndex, 1);
  EXPECT_DOUBLE_EQ(link.yaw, 75.0);
  EXPECT_DOUBLE_EQ(link.pitch, -5.0);
  EXPECT_FALSE(link.autoDirection);
  ASSERT_TRUE(link.targetView.yaw.has_value());
  EXPECT_DOUBLE_EQ(*link.targetView.yaw, 180.0);
  EXPECT_FALSE(link.targetView.pitch.has_value());
  ASSERT_TRUE(link.transition.has_value());
  EXPECT_EQ(link.transition->type, TransitionType::Blend);
  EXPECT_DOUBLE_EQ(link.transition->duration, 0.5);
  EXPECT_EQ(link.mark.line, 18);
  EXPECT_EQ(link.targetMark.line, 20);
  EXPECT_EQ(link.targetMark.column, 17);
  const Hotspot& info = hall.hotspots[1];
  EXPECT_FALSE(info.isLink());
  EXPECT_EQ(info.text, "Oil painting, 1890");

  const TourNode& kitchen = t.nodes[1];
  // No own view: all of it from defaults. Own transition duration, type from defaults.
  EXPECT_DOUBLE_EQ(kitchen.view.yaw, 0.0);
  EXPECT_DOUBLE_EQ(kitchen.exposure, 1.5);
  EXPECT_DOUBLE_EQ(hall.exposure, 0.0);
  EXPECT_EQ(kitchen.transition.type, TransitionType::ZoomBlend);
  EXPECT_DOUBLE_EQ(kitchen.transition.duration, 0.25);
  EXPECT_FALSE(kitchen.limits.yaw.has_value());
  // Yaw wraps to (-180, 180].
  EXPECT_DOUBLE_EQ(kitchen.hotspots[0].yaw, -170.0);
  EXPECT_EQ(kitchen.idMark.line, 29);
  EXPECT_EQ(kitchen.idMark.column, 9);
}

TEST(TourLoad, DefaultsWhenTheTourSetsNone) {
  const TourLoad l = parse("occ_tour: 1\nnodes:\n  - {id: a, map: maps/hall.exr}\n", "bare");
  ASSERT_TRUE(l.ok()) << joinDiagnostics(l.diagnostics);
  const TourNode& n = l.tour.nodes[0];
  EXPECT_DOUBLE_EQ(n.limits.pitchMin, -90.0);
  EXPECT_DOUBLE_EQ(n.limits.pitchMax, 90.0);
  EXPECT_DOUBLE_EQ(n.limits.fovMin, 20.0);
  EXPECT_DOUBLE_EQ(n.limits.fovMax, 120.0);
  EXPECT_FALSE(n.limits.yaw.has_value());
  EXPECT_DOUBLE_EQ(n.view.fov, 90.0);
  EXPECT_EQ(n.transition.type, TransitionType::Blend);
  EXPECT_DOUBLE_EQ(n.transition.duration, 0.5);
  EXPECT_EQ(l.tour.start, 0);
}

TEST(TourLoad, YawArcsRunRightwardsAndWrap) {
  const TourLoad l = parse(R"(occ_tour: 1
nodes:
  - {id: a, map: maps/hall.exr, limits: {yaw: [170, 190]}, view: {yaw: 180}}
  - {id: b, map: maps/hall.exr, limits: {yaw: [90, -90]}, view: {yaw: 180}}
  - {id: c, map: maps/hall.exr, limits: {yaw: [0, 360]}}
)",
                           "arcs");
  ASSERT_TRUE(l.ok()) << joinDiagnostics(l.diagnostics);
  const auto& a = *l.tour.nodes[0].limits.yaw;
  EXPECT_TRUE(yawInArc(180.0, a.first, a.second));
  EXPECT_TRUE(yawInArc(-175.0, a.first, a.second));
  EXPECT_FALSE(yawInArc(0.0, a.first, a.second));
  // [90, -90] is the back half: from 90 rightwards through 180 to 270 = -90.
  const auto& b = *l.tour.nodes[1].limits.yaw;
  EXPECT_DOUBLE_EQ(b.second - b.first, 180.0);
  EXPECT_TRUE(yawInArc(180.0, b.first, b.second));
  EXPECT_FALSE(yawInArc(0.0, b.first, b.second));
  EXPECT_FALSE(l.tour.nodes[2].limits.yaw.has_value());  // a full turn is no limit
}

TEST(TourLoad, HotspotDirectionsFromPositionsAndNorth) {
  // b is 3 m right (+X) and 3 m ahead (-Z) of a: world yaw 45; a's panorama forward is at world
  // yaw 30, so the hotspot is at yaw 15 in a's panorama. c is 4 m ahead and 4 m down (-45 pitch).
  const TourLoad l = parse(R"(occ_tour: 1
nodes:
  - id: a
    map: maps/hall.exr
    north: 30
    position: [0, 1.6, 0]
    hotspots:
      - {id: to-b, target: b}
      - {id: to-c, target: c, yaw: 100}
  - id: b
    map: maps/kitchen.exr
    position: [3, 1.6, -3]
    hotspots: [{id: to-a, target: a}]
  - {id: c, map: maps/garden.exr, position: [0, -2.4, -4]}
)",
                           "auto");
  ASSERT_TRUE(l.ok()) << joinDiagnostics(l.diagnostics);
  const Hotspot& toB = l.tour.nodes[0].hotspots[0];
  EXPECT_TRUE(toB.autoDirection);
  EXPECT_NEAR(toB.yaw, 15.0, 1e-12);
  EXPECT_NEAR(toB.pitch, 0.0, 1e-12);
  const Hotspot& toC = l.tour.nodes[0].hotspots[1];
  EXPECT_DOUBLE_EQ(toC.yaw, 100.0);  // as written wins
  EXPECT_NEAR(toC.pitch, -45.0, 1e-12);
  const Hotspot& toA = l.tour.nodes[1].hotspots[0];
  EXPECT_NEAR(toA.yaw, -135.0, 1e-12);  // back: world 225 = -135, b's north 0
}

TEST(TourLoad, NorthMapTakesTheMapsHeading) {
  // b's map says its forward faces compass heading 30 (occ convert --heading 30): with
  // `north: map` that is b's north, and the hotspot from a (world yaw 45) is at yaw 15 in b.
  const fs::path dir = scratch("north-map");
  EnvMap m = EnvMap::allocate(Layout::fromWidth(LayoutKind::Cross, 64, kRenderGuard));
  m.meta.headingDeg = 30.0;
  writeMap(m, (dir / "maps" / "headed.exr").string());
  m.meta.headingDeg.reset();
  writeMap(m, (dir / "maps" / "plain.exr").string());
  const TourLoad l = parse(R"(occ_tour: 1
nodes:
  - id: a
    map: maps/hall.exr
    position: [0, 1.6, 0]
  - id: b
    map: maps/headed.exr
    north: map
    position: [-3, 1.6, 3]
    hotspots: [{id: to-a, target: a}]
  - {id: c, map: maps/plain.exr, north: map}
  - {id: d, map: maps/garden.exr, north: 12}
)",
                           "north-map");
  ASSERT_FALSE(hasErrors(l.diagnostics)) << joinDiagnostics(l.diagnostics);
  EXPECT_TRUE(l.tour.nodes[1].northFromMap);
  EXPECT_DOUBLE_EQ(l.tour.nodes[1].north, 30.0);
  EXPECT_NEAR(l.tour.nodes[1].hotspots[0].yaw, 15.0, 1e-12);  // world 45 seen from b
  // A map without a heading: north 0 and a warning where `north: map` stands.
  EXPECT_DOUBLE_EQ(l.tour.nodes[2].north, 0.0);
  const Diagnostic* w = at(l, 11, 41);
  ASSERT_TRUE(w);
  EXPECT_EQ(w->severity, Severity::Warning);
  EXPECT_TRUE(contains(w->message, "node 'c': north: map, but map 'maps/plain.exr' has no heading"))
      << w->message;
  // Other nodes are unchanged: a number stays a number, no key is 0.
  EXPECT_FALSE(l.tour.nodes[3].northFromMap);
  EXPECT_DOUBLE_EQ(l.tour.nodes[3].north, 12.0);
  EXPECT_DOUBLE_EQ(l.tour.nodes[0].north, 0.0);
  // Anything else than a number or `map` is an error.
  const TourLoad bad = parse("occ_tour: 1\nnodes:\n  - {id: a, map: maps/hall.exr, north: maps}\n");
  EXPECT_TRUE(hasErrors(bad.diagnostics));
}

TEST(TourLoad, MissingDirectionWithoutPositionsIsAnError) {
  const TourLoad l = parse(R"(occ_tour: 1
nodes:
  - id: a
    map: maps/hall.exr
    hotspots:
      - {id: to-b, target: b, yaw: 10}
  - {id: b, map: maps/kitchen.exr}
)");
  ASSERT_FALSE(l.ok());
  const Diagnostic* d = at(l, 6, 9);
  ASSERT_TRUE(d);
  EXPECT_TRUE(contains(d->message, "needs pitch (or a position on both nodes)")) << d->str();
}

TEST(TourLoad, EveryValidationErrorAtOnceWithLineAndColumn) {
  const std::string text = R"(occ_tour: 1
titel: oops
defaults:
  view: {yaw: 0, pitch: 100}
  transition: {type: fade, duration: -1}
nodes:
  - id: hall
    map: maps/hall.exr
    positon: [0, 0, 0]
    view: {fov: 180}
    limits: {pitch: [10, -10], fov: [0, 90]}
    hotspots:
      - {id: h1, target: kitchn, yaw: 0, pitch: 0}
      - {id: h1, text: dup, yaw: 1, pitch: 0}
      - {id: h3, text: t, yaw: abc, pitch: 95}
  - id: hall
    map: maps/nowhere.exr
    exposure: [1]
)";
  const TourLoad l = parse(text, "errors");
  ASSERT_FALSE(l.ok());
  auto expect = [&](int line, int col, const std::string& part) {
    const Diagnostic* d = at(l, line, col);
    if (!d) return;
    EXPECT_EQ(d->severity, Severity::Error);
    EXPECT_TRUE(contains(d->message, part)) << d->str() << " lacks: " << part;
  };
  expect(2, 1, "unknown key 'titel' in the tour (did you mean 'title'?)");
  expect(4, 25, "defaults.view.pitch: 100 is outside [-90, 90]");
  expect(5, 22, "unknown transition 'fade'");
  expect(5, 38, "duration: -1 is negative");
  expect(9, 5, "unknown key 'positon' in nodes[0] (did you mean 'position'?)");
  expect(10, 17, "fov: 180 is outside (0, 180)");
  expect(11, 21, "pitch: [10, -10] must be an interval");
  expect(11, 37, "fov: [0, 90] must be an interval within (0, 180)");
  expect(13, 26, "hotspot 'h1' targets unknown node 'kitchn'");
  expect(14, 9, "duplicate hotspot id 'h1' (first at line 13)");
  expect(15, 32, "expected a number, got 'abc'");
  expect(15, 44, "pitch: 95 is outside [-90, 90]");
  expect(16, 9, "duplicate node id 'hall' (first at line 7)");
  expect(17, 10, "map file 'maps/nowhere.exr' not found");
  expect(18, 15, "expected a number, got a list");
  EXPECT_EQ(l.diagnostics.size(), 15u) << joinDiagnostics(l.diagnostics);
  // The printed form.
  const Diagnostic* d = at(l, 2, 1);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->str(), (scratch("errors") / "tour.yaml").string() +
                          ":2:1: error: unknown key 'titel' in the tour (did you mean 'title'?)");
}

TEST(TourLoad, RequiredKeysAndVersion) {
  {
    const TourLoad l = parse("title: x\n");
    ASSERT_EQ(l.diagnostics.size(), 2u) << joinDiagnostics(l.diagnostics);
    EXPECT_TRUE(contains(l.diagnostics[0].message, "missing required key 'occ_tour'"));
    EXPECT_TRUE(contains(l.diagnostics[1].message, "missing required key 'nodes'"));
  }
  {
    const TourLoad l = parse("occ_tour: 2\nnodes: []\n");
    ASSERT_EQ(l.diagnostics.size(), 2u) << joinDiagnostics(l.diagnostics);
    EXPECT_EQ(l.diagnostics[0].line, 1);
    EXPECT_EQ(l.diagnostics[0].column, 11);
    EXPECT_TRUE(contains(l.diagnostics[0].message, "unsupported format version 2"));
    EXPECT_EQ(l.diagnostics[1].line, 2);
    EXPECT_TRUE(contains(l.diagnostics[1].message, "non-empty list of nodes, got an empty list"));
  }
  {
    const TourLoad l = parse("occ_tour: 1\nstart: kitchenn\nnodes:\n  - {id: kitchen}\n  - {map: maps/hall.exr}\n");
    EXPECT_FALSE(l.ok());
    EXPECT_TRUE(at(l, 2, 8) && contains(at(l, 2, 8)->message, "start: unknown node 'kitchenn' (did you mean 'kitchen'?)"));
    EXPECT_TRUE(at(l, 4, 5) && contains(at(l, 4, 5)->message, "missing required key 'map'"));
    EXPECT_TRUE(at(l, 5, 5) && contains(at(l, 5, 5)->message, "missing required key 'id'"));
  }
  {
    const TourLoad l = parse("occ_tour: 1\nnodes:\n  - id: a\n    map: maps/hall.exr\n    hotspots:\n      - {id: x, yaw: 0, pitch: 0}\n");
    EXPECT_TRUE(at(l, 6, 9) && contains(at(l, 6, 9)->message, "needs a 'target' (a link) or a 'text'"));
  }
}

TEST(TourLoad, MalformedEmptyAndNonYamlFilesAreDiagnosticsNotCrashes) {
  {
    const TourLoad l = parse("");
    ASSERT_EQ(l.diagnostics.size(), 1u);
    EXPECT_EQ(l.diagnostics[0].line, 1);
    EXPECT_TRUE(contains(l.diagnostics[0].message, "empty tour file"));
  }
  {
    const TourLoad l = parse("occ_tour: 1\nnodes: [\n  {id: a, map: x\n");
    ASSERT_EQ(l.diagnostics.size(), 1u);
    EXPECT_TRUE(contains(l.diagnostics[0].message, "not valid YAML")) << l.diagnostics[0].str();
    EXPECT_GE(l.diagnostics[0].line, 2);
  }
  {
    const TourLoad l = parse("just some words\n");
    ASSERT_EQ(l.diagnostics.size(), 1u);
    EXPECT_TRUE(contains(l.diagnostics[0].message, "a tour file is a mapping")) << l.diagnostics[0].str();
  }
  {
    const TourLoad l = parse("- 1\n- 2\n");
    ASSERT_EQ(l.diagnostics.size(), 1u);
    EXPECT_TRUE(contains(l.diagnostics[0].message, "got a list"));
  }
  {
    const fs::path p = scratch("binary") / "tour.yaml";
    std::ofstream(p, std::ios::binary) << std::string("\x89PNG\r\n\x1a\n\0\0\0", 11);
    const TourLoad l = loadTour(p.string());
    ASSERT_EQ(l.diagnostics.size(), 1u);
    EXPECT_EQ(l.diagnostics[0].str(), p.string() + ":1:1: error: not a tour file (binary data; expected YAML text)");
  }
  {
    const TourLoad l = loadTour((scratch("none") / "absent.yaml").string());
    ASSERT_EQ(l.diagnostics.size(), 1u);
    EXPECT_TRUE(contains(l.diagnostics[0].str(), "absent.yaml: error: no such file"));
  }
  // Deep nesting and odd scalars: still a clean diagnostic.
  {
    const TourLoad l = parse("occ_tour: 1\nnodes: " + std::string(200, '[') + "\n");
    EXPECT_FALSE(l.ok());
  }
  {
    const TourLoad l = parse("occ_tour: .inf\nnodes:\n  - {id: a, map: maps/hall.exr, north: .nan}\n");
    EXPECT_TRUE(at(l, 1, 11) && contains(at(l, 1, 11)->message, "must be a finite number"));
    EXPECT_TRUE(at(l, 3, 40) && contains(at(l, 3, 40)->message, "north: must be a finite number"));
  }
}

TEST(TourLoad, DuplicateKeysAreReported) {
  const TourLoad l = parse("occ_tour: 1\nnodes:\n  - {id: a, map: maps/hall.exr, north: 1, north: 2}\n");
  const Diagnostic* d = at(l, 3, 43);
  ASSERT_TRUE(d);
  EXPECT_TRUE(contains(d->message, "duplicate key 'north' in nodes[0] (first at line 3)"));
}

TEST(TourLoad, UnknownTargetSuggestsTheNearestId) {
  const TourLoad l = parse(
      "occ_tour: 1\nnodes:\n  - id: hall\n    map: maps/hall.exr\n    hotspots:\n"
      "      - {id: k, target: kitchn, yaw: 0, pitch: 0}\n  - {id: kitchen, map: maps/kitchen.exr}\n");
  ASSERT_EQ(l.diagnostics.size(), 1u) << joinDiagnostics(l.diagnostics);
  EXPECT_EQ(l.diagnostics[0].line, 6);
  EXPECT_EQ(l.diagnostics[0].column, 25);
  EXPECT_EQ(l.diagnostics[0].message,
            "node 'hall', hotspot 'k' targets unknown node 'kitchn' (did you mean 'kitchen'?)");
}

TEST(TourLoad, ViewOutsideTheLimitsIsClampedWithAWarning) {
  const TourLoad l = parse(
      "occ_tour: 1\nnodes:\n  - id: a\n    map: maps/hall.exr\n    limits: {yaw: [-45, 45]}\n"
      "    view: {yaw: 90}\n");
  ASSERT_TRUE(l.ok()) << joinDiagnostics(l.diagnostics);
  ASSERT_EQ(l.diagnostics.size(), 1u);
  EXPECT_EQ(l.diagnostics[0].severity, Severity::Warning);
  EXPECT_EQ(l.diagnostics[0].line, 6);
  EXPECT_DOUBLE_EQ(l.tour.nodes[0].view.yaw, 45.0);
}

TEST(TourLoad, ResolveTourNodeForRender) {
  const fs::path p = scratch("resolve") / "tour.yaml";
  std::ofstream(p) << kExample;
  const NodeRenderDefaults k = resolveTourNode(p.string(), "kitchen");
  EXPECT_EQ(k.map, (scratch("resolve") / "maps" / "kitchen.exr").string());
  EXPECT_DOUBLE_EQ(k.exposure, 1.5);
  EXPECT_DOUBLE_EQ(k.limits.pitchMax, 85.0);
  const NodeRenderDefaults s = resolveTourNode(p.string(), "");
  EXPECT_DOUBLE_EQ(s.view.yaw, 30.0);  // the start node's own view
  try {
    resolveTourNode(p.string(), "kitchenn");
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), p.string() + ": no node 'kitchenn' (did you mean 'kitchen'?)");
  }
  std::ofstream(p) << "occ_tour: 1\nnodes: 3\n";
  EXPECT_THROW(resolveTourNode(p.string(), "hall"), TourError);
}

}  // namespace
