// The tour keys of authoring: panorama: (an image, a partial image, a cube), convert: merged key
// by key from defaults, autorotate:, a hotspot's url, and each one's errors with line and column.
#include "engine/tour/tour.hpp"
#include "tests/tour/photos.hpp"

#include <gtest/gtest.h>

namespace occ {
namespace {

namespace fs = std::filesystem;

TourLoad parse(const std::string& text) {
  TourLoadOptions o;
  o.checkMapFiles = false;
  return parseTour(text, "/tours/x/tour.yaml", o);
}

std::string errors(const TourLoad& l) {
  std::string s;
  for (const auto& d : l.diagnostics)
    s += std::to_string(d.line) + ":" + std::to_string(d.column) + " " + d.message + "\n";
  return s;
}

TEST(PanoramaKeys, EveryFormLoadsWithItsValues) {
  const TourLoad l = parse(R"(occ_tour: 1
defaults:
  convert: {layout: octahedral, delta: 0.002}
  autorotate: {speed: -3, after: 2.5}
nodes:
  - id: a
    panorama: photos/a.jpg
    hotspots:
      - {id: to-b, target: b, yaw: 0, pitch: 0}
      - {id: web, yaw: 10, pitch: 0, text: See, url: "https://example.org/a?b=c"}
  - id: b
    panorama: {image: /abs/b.tif, hfov: 200, vfov: 90, v_offset: -10, horizon: {pitch: 2, roll: -1.5}}
    convert: {width: 4096, pixel_type: half}
    autorotate: {speed: 6}
    hotspots: [{id: to-c, target: c, yaw: 0, pitch: 0}]
  - id: c
    map: built/c.exr
    panorama:
      cube: [f.png, r.png, ../b.png, l.png, null, d.png]
    convert: {layout: cube, pixel_type: auto}
    hotspots: [{id: to-a, target: a, yaw: 0, pitch: 0}]
)");
  ASSERT_TRUE(l.ok()) << errors(l);
  EXPECT_TRUE(l.diagnostics.empty()) << errors(l);
  const auto& n = l.tour.nodes;
  ASSERT_TRUE(n[0].panorama);
  EXPECT_EQ(n[0].panorama->kind, PanoramaSource::Kind::Equirect);
  EXPECT_EQ(n[0].panorama->files, std::vector<std::string>{"/tours/x/photos/a.jpg"});
  EXPECT_EQ(n[0].mapAsWritten, ".occ-cache/tour/a.exr");
  EXPECT_EQ(n[0].map, "/tours/x/.occ-cache/tour/a.exr");
  EXPECT_EQ(n[0].convert.layout, LayoutKind::Octahedral);
  EXPECT_EQ(n[0].convert.delta, 0.002);
  EXPECT_FALSE(n[0].convert.width);
  EXPECT_FALSE(n[0].convert.pixelType);
  ASSERT_TRUE(n[0].autorotate);
  EXPECT_EQ(n[0].autorotate->speed, -3);
  EXPECT_EQ(n[0].autorotate->after, 2.5);
  EXPECT_EQ(n[0].hotspots[1].url, "https://example.org/a?b=c");

  const PanoramaSource& b = *n[1].panorama;
  EXPECT_EQ(b.files, std::vector<std::string>{"/abs/b.tif"});
  EXPECT_EQ(b.hfov, 200);
  EXPECT_EQ(b.vfov, 90);
  EXPECT_EQ(b.vOffset, -10);
  EXPECT_EQ(b.horizonPitch, 2);
  EXPECT_EQ(b.horizonRoll, -1.5);
  // The node's width replaces the defaults' delta (one resolution); the layout is inherited.
  EXPECT_EQ(n[1].convert.layout, LayoutKind::Octahedral);
  EXPECT_EQ(n[1].convert.width, 4096);
  EXPECT_FALSE(n[1].convert.delta);
  EXPECT_EQ(n[1].convert.pixelType, PixelType::Half);
  EXPECT_EQ(n[1].autorotate->speed, 6);
  EXPECT_EQ(n[1].autorotate->after, 0);

  const PanoramaSource& c = *n[2].panorama;
  EXPECT_EQ(c.kind, PanoramaSource::Kind::Cube);
  EXPECT_EQ(c.files, (std::vector<std::string>{"/tours/x/f.png", "/tours/x/r.png", "/tours/b.png",
                                               "/tours/x/l.png", "", "/tours/x/d.png"}));
  EXPECT_EQ(n[2].map, "/tours/x/built/c.exr");  // map: names where the build writes
  EXPECT_EQ(n[2].convert.layout, LayoutKind::Cube);
  EXPECT_FALSE(n[2].convert.pixelType);  // auto, overriding nothing
}

TEST(PanoramaKeys, EveryMistakeIsReportedWhereItStands) {
  const TourLoad l = parse(R"(occ_tour: 1
defaults:
  convert: {layuot: cross, width: 10, delta: 0.1}
nodes:
  - id: a
    panorama: {image: a.jpg, cube: [a, b, c, d, e, f]}
  - id: b
    panorama: {cube: [a, b, c]}
  - id: c
    panorama: {image: c.jpg, hfov: 400, v_offset: 100}
  - id: d
    panorama: {image: d.jpg, v_offset: 5}
  - id: e
    panorama: e.jpg
    convert: {layout: octahedrl, pixel_type: double, width: 100.5}
  - id: f
    panorama: [f.jpg]
  - id: g
    map: g.exr
    convert: {layout: cross}
    autorotate: {after: -1}
  - id: h
    panorama: {cube: [null, null, null, null, null, null]}
)");
  const std::string e = errors(l);
  auto expect = [&](const std::string& line) {
    EXPECT_NE(e.find(line + "\n"), std::string::npos) << line << "\nin:\n" << e;
  };
  expect("3:13 unknown key 'layuot' in defaults.convert (did you mean 'layout'?)");
  expect("3:12 defaults.convert: give 'width' or 'delta', not both (one is 2 pi / the other)");
  expect("6:15 nodes[0].panorama: give 'image' or 'cube', not both");
  expect(
      "8:22 nodes[1].panorama.cube: expected the six faces [front, right, back, left, up, down], "
      "got a list of 3");
  expect("10:36 nodes[2].panorama.hfov: 400 is outside (0, 360]");
  expect("10:51 nodes[2].panorama.v_offset: 100 is outside [-90, 90]");
  expect("12:15 nodes[3].panorama: v_offset places a partial image; give its hfov or vfov");
  expect(
      "15:23 nodes[4].convert.layout: unknown layout 'octahedrl' (cross, clover, octahedral, "
      "cross-ea, latlong, cube); did you mean 'octahedral'?");
  expect("15:46 nodes[4].convert.pixel_type: 'double' is not auto, half or float");
  expect("15:61 nodes[4].convert.width: 100.5 is not a whole number");
  expect(
      "17:15 nodes[5].panorama: expected an image path or a mapping with 'image' or 'cube', got a "
      "list");
  expect("20:14 nodes[6]: 'convert' applies to a 'panorama' (occ build); this node has a map only");
  expect("21:17 nodes[6].autorotate: missing required key 'speed' (degrees a second)");
  expect("21:25 nodes[6].autorotate.after: -1 is negative (seconds)");
  expect("23:22 nodes[7].panorama.cube: every face is null");
}

TEST(PanoramaKeys, WithTheMapCheckAMissingBuiltMapSaysToRunOccBuild) {
  const fs::path dir = test::scratchDir("panorama_keys");
  test::writeText(dir / "t.yaml", "occ_tour: 1\nnodes:\n  - id: a\n    panorama: a.jpg\n");
  const TourLoad l = loadTour((dir / "t.yaml").string());
  ASSERT_EQ(l.diagnostics.size(), 1u);
  EXPECT_EQ(l.diagnostics[0].str(), (dir / "t.yaml").string() +
                                        ":4:15: error: node 'a': map not built yet (looked for " +
                                        (dir / ".occ-cache/t/a.exr").string() +
                                        "); run 'occ build " + (dir / "t.yaml").string() + "'");
}

}  // namespace
}  // namespace occ
