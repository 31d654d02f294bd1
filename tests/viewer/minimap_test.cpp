// The HUD's mini map layout and compass heading, and the one-node tour of a single map.
#include "src/viewer/minimap.hpp"
#include "src/viewer/tour_source.hpp"

#include "engine/maps/map_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>

using namespace occ;
using namespace occ::viewer;

namespace {

Tour tourOf(const std::string& text) {
  TourLoad l = parseTour(text, std::string(OCC_TEST_TMP) + "/viewer/minimap.yaml",
                         TourLoadOptions{false});
  EXPECT_TRUE(l.ok()) << joinDiagnostics(l.diagnostics);
  return l.tour;
}

TEST(MiniMap, PositionsSeenFromAboveNorthUpOneScale) {
  // A plan 8 m east-west, 4 m north-south: x spans the square, z is centred in it.
  const Tour t = tourOf(R"(occ_tour: 1
start: a
nodes:
  - {id: a, map: a.exr, position: [0, 1.6, 0], hotspots: [{id: ab, target: b, yaw: 0, pitch: 0}]}
  - {id: b, map: b.exr, position: [8, 1.6, 0], hotspots: [{id: ba, target: a, yaw: 0, pitch: 0}, {id: bc, target: c, yaw: 0, pitch: 0}]}
  - {id: c, map: c.exr, position: [8, 1.6, -4]}
)");
  const MiniMap m = layoutMiniMap(t);
  ASSERT_TRUE(m.fromPositions);
  ASSERT_EQ(m.nodes.size(), 3u);
  EXPECT_DOUBLE_EQ(m.nodes[0].x, 0.0);
  EXPECT_DOUBLE_EQ(m.nodes[1].x, 1.0);
  EXPECT_DOUBLE_EQ(m.nodes[2].x, 1.0);
  // c is 4 m north (-Z) of b: above it on the map, half the width apart, the pair centred.
  EXPECT_DOUBLE_EQ(m.nodes[2].y, 0.25);
  EXPECT_DOUBLE_EQ(m.nodes[1].y, 0.75);
  EXPECT_DOUBLE_EQ(m.nodes[0].y, 0.75);
  // a-b both ways is one edge.
  ASSERT_EQ(m.edges.size(), 2u);
  EXPECT_EQ(m.edges[0], std::make_pair(0, 1));
  EXPECT_EQ(m.edges[1], std::make_pair(1, 2));
  EXPECT_EQ(miniMapNodeAt(m, 0.98, 0.27, 0.05), 2);
  EXPECT_EQ(miniMapNodeAt(m, 0.5, 0.5, 0.05), -1);
}

TEST(MiniMap, WithoutPositionsNodesGoOnACircle) {
  const Tour t = tourOf(R"(occ_tour: 1
start: a
nodes:
  - {id: a, map: a.exr, position: [0, 0, 0]}
  - {id: b, map: b.exr}
  - {id: c, map: c.exr}
  - {id: d, map: d.exr}
)");
  const MiniMap m = layoutMiniMap(t);
  EXPECT_FALSE(m.fromPositions);
  EXPECT_NEAR(m.nodes[0].x, 0.5, 1e-12);
  EXPECT_NEAR(m.nodes[0].y, 0.0, 1e-12);
  EXPECT_NEAR(m.nodes[1].x, 1.0, 1e-12);
  EXPECT_NEAR(m.nodes[1].y, 0.5, 1e-12);
  EXPECT_NEAR(m.nodes[2].y, 1.0, 1e-12);
  EXPECT_NEAR(m.nodes[3].x, 0.0, 1e-12);
  EXPECT_TRUE(m.edges.empty());
}

TEST(SingleMap, OneNodeWithTheTourDefaults) {
  const Tour t = singleMapTour("some/dir/atrium.exr");
  ASSERT_EQ(t.nodes.size(), 1u);
  EXPECT_EQ(t.start, 0);
  EXPECT_EQ(t.nodes[0].id, "atrium");
  EXPECT_TRUE(std::filesystem::path(t.nodes[0].map).is_absolute());
  EXPECT_EQ(t.nodes[0].mapAsWritten, "some/dir/atrium.exr");
  EXPECT_EQ(t.nodes[0].limits.fovMin, 20.0);
  EXPECT_EQ(t.nodes[0].limits.fovMax, 120.0);
  EXPECT_EQ(t.nodes[0].view.fov, 90.0);
  EXPECT_TRUE(t.nodes[0].hotspots.empty());
}

TEST(SingleMap, OpensAMapFileAndRejectsOtherNodes) {
  const std::string dir = std::string(OCC_TEST_TMP) + "/viewer";
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/tiny.exr";
  writeMap(EnvMap::allocate(Layout::fromDelta(LayoutKind::Cross, 0.2)), path);
  const Tour t = openTourOrMap(path);
  EXPECT_EQ(t.nodes[0].id, "tiny");
  EXPECT_NO_THROW(openTourOrMap(path, "tiny"));
  EXPECT_THROW(openTourOrMap(path, "hall"), std::runtime_error);
  EXPECT_THROW(openTourOrMap(dir + "/missing.exr"), std::exception);
}

}  // namespace

TEST(Compass, HeadingIsTheViewsYawPlusNorthIn0To360) {
  EXPECT_EQ(compassHeading(0, 0), 0);
  EXPECT_EQ(compassHeading(90, 0), 90);      // facing east
  EXPECT_EQ(compassHeading(-90, 0), 270);    // west
  EXPECT_EQ(compassHeading(30, -30), 0);     // north set to face this view: north
  EXPECT_EQ(compassHeading(170, 20), 190);   // past south
  EXPECT_EQ(compassHeading(-170, -20), 170);
  EXPECT_EQ(compassHeading(180, 0), 180);
  EXPECT_EQ(compassHeading(-180, 0), 180);
  EXPECT_EQ(compassHeading(720 + 45, 0), 45);
}
