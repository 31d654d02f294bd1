// The exact radiance function against values known analytically: which checker square or brick
// a ray hits, the shading terms, the sky and the sun, lights above half's range, doorways, the
// tie between coincident walls of adjacent rooms, windows, furniture and planes.
#include "engine/scene/scene.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace {

using occ::Vec3d;

occ::Scene scene(const std::string& yaml) { return occ::parseScene(yaml, "t.yaml"); }

void expectRgb(const glm::vec3& got, float r, float g, float b) {
  EXPECT_FLOAT_EQ(got.r, r);
  EXPECT_FLOAT_EQ(got.g, g);
  EXPECT_FLOAT_EQ(got.b, b);
}

// Unshaded (ambient 1): the radiance is the texture's colour itself.
constexpr const char* kChecker = R"(
shading: {ambient: 1, directional: 0}
materials:
  chk: {texture: checker, color: [0.9, 0.8, 0.7], color2: [0.1, 0.2, 0.3], size: 0.5}
rooms:
  - {id: r, min: [0, 0, 0], max: [4, 3, 4], walls: chk}
)";

TEST(Radiance, StraightAtACheckerWallHitsTheKnownSquare) {
  const occ::Scene s = scene(kChecker);
  const Vec3d o(2, 1.5, 2);
  // The north wall (z = 0) has u = x, v = y: (2.0, 1.5) lies in square (4, 3), odd: color2.
  expectRgb(occ::radiance(s, o, Vec3d(0, 0, -1)), 0.1f, 0.2f, 0.3f);
  // (2.3, 1.5): square (4, 3) again; (2.6, 1.5): square (5, 3), even: color.
  expectRgb(occ::radiance(s, o, Vec3d(0.3, 0, -2)), 0.1f, 0.2f, 0.3f);
  expectRgb(occ::radiance(s, o, Vec3d(0.6, 0, -2)), 0.9f, 0.8f, 0.7f);
  // (2.6, 1.4): square (5, 2), odd.
  expectRgb(occ::radiance(s, o, Vec3d(0.6, -0.1, -2)), 0.1f, 0.2f, 0.3f);
  // The east wall (x = 4) has u = z, v = y: (z, y) = (2.0, 1.5) -> square (4, 3), odd.
  expectRgb(occ::radiance(s, o, Vec3d(1, 0, 0)), 0.1f, 0.2f, 0.3f);
  // The floor has (u, v) = (x, z): (2.6, 2.0) -> square (5, 4), odd; (2.4, 2.0) -> (4, 4), even.
  expectRgb(occ::radiance(s, o, Vec3d(0.6, -1.5, 0)), 0.1f, 0.2f, 0.3f);
  expectRgb(occ::radiance(s, o, Vec3d(0.4, -1.5, 0)), 0.9f, 0.8f, 0.7f);
  // Negative coordinates use floor, not truncation: a ray that does not leave the room cannot
  // reach them, so test the texture through a plane below the origin instead.
  const occ::Scene p = scene(R"(
shading: {ambient: 1, directional: 0}
materials:
  chk: {texture: checker, color: [0.9, 0.8, 0.7], color2: [0.1, 0.2, 0.3], size: 0.5}
objects:
  - {type: plane, point: [0, 0, 0], normal: [0, 1, 0], material: chk}
)");
  // The ground's (u, v) = (x, -z). At (-0.25, 0, -0.25): (u, v) = (-0.25, 0.25), cells (-1, 0),
  // odd. At (0.25, 0, -0.25): cells (0, 0), even.
  expectRgb(occ::radiance(p, Vec3d(0, 1, 0), Vec3d(-0.25, -1, -0.25)), 0.1f, 0.2f, 0.3f);
  expectRgb(occ::radiance(p, Vec3d(0, 1, 0), Vec3d(0.25, -1, -0.25)), 0.9f, 0.8f, 0.7f);
}

TEST(Radiance, ShadingIsAmbientPlusOneLambertTerm) {
  // Light straight from above: the floor gets ambient + directional, the ceiling and the walls
  // ambient only (their normals are perpendicular to or away from the light).
  const occ::Scene s = scene(R"(
shading: {ambient: 0.25, directional: 0.5, yaw: 0, pitch: 90}
materials:
  grey: {color: 0.8}
rooms:
  - {id: r, min: [0, 0, 0], max: [4, 3, 4], walls: grey}
)");
  const Vec3d o(2, 1.5, 2);
  const float floorL = occ::radiance(s, o, Vec3d(0, -1, 0)).g;
  EXPECT_FLOAT_EQ(floorL, 0.8f * 0.75f);
  EXPECT_FLOAT_EQ(occ::radiance(s, o, Vec3d(0, 1, 0)).g, 0.8f * 0.25f);
  EXPECT_NEAR(occ::radiance(s, o, Vec3d(1, 0, 0)).g, 0.8f * 0.25f, 1e-6f);
  // A light at pitch 60 towards the north: cos(30 deg) on the floor, cos(60 deg) on the south
  // wall's inside face, whose normal points north (-Z, towards the light).
  const occ::Scene t = scene(R"(
shading: {ambient: 0.25, directional: 0.5, yaw: 0, pitch: 60}
materials:
  grey: {color: 0.8}
rooms:
  - {id: r, min: [0, 0, 0], max: [4, 3, 4], walls: grey}
)");
  EXPECT_NEAR(occ::radiance(t, o, Vec3d(0, -1, 0)).g, 0.8 * (0.25 + 0.5 * std::sqrt(0.75)), 1e-6);
  EXPECT_NEAR(occ::radiance(t, o, Vec3d(0, 0, 1)).g, 0.8 * (0.25 + 0.5 * 0.5), 1e-6);
  EXPECT_NEAR(occ::radiance(t, o, Vec3d(0, 0, -1)).g, 0.8 * 0.25, 1e-6);  // faces away
}

TEST(Radiance, SkyGradientGroundAndSunDisk) {
  const occ::Scene s = scene(R"(
sky:
  zenith: [0, 0, 1]
  horizon: [1, 1, 1]
  ground: [0.5, 0.4, 0.3]
  sun: {yaw: 90, pitch: 30, diameter: 2, radiance: 150000}
)");
  const Vec3d o(0, 0, 0);
  const Vec3d sun = occ::viewDirection(occ::degToRad(90), occ::degToRad(30));
  expectRgb(occ::radiance(s, o, sun), 150000, 150000, 150000);
  // 0.9 degrees off the centre: inside the disk of radius 1 degree; 1.1 degrees: outside.
  const Vec3d in = occ::viewDirection(occ::degToRad(90), occ::degToRad(30.9));
  const Vec3d out = occ::viewDirection(occ::degToRad(90), occ::degToRad(31.1));
  EXPECT_EQ(occ::radiance(s, o, in).r, 150000.0f);
  const float y = float(out.y);
  expectRgb(occ::radiance(s, o, out), 1 - y, 1 - y, 1);
  // Not normalised on input: the zenith is the zenith.
  expectRgb(occ::radiance(s, o, Vec3d(0, 5, 0)), 0, 0, 1);
  expectRgb(occ::radiance(s, o, Vec3d(0, 0, -1)), 1, 1, 1);
  expectRgb(occ::radiance(s, o, Vec3d(0.3, -1, 0.2)), 0.5f, 0.4f, 0.3f);
  // The sky does not depend on the origin.
  EXPECT_EQ(occ::radiance(s, Vec3d(100, -50, 7), sun).r, 150000.0f);
}

TEST(Radiance, EmissiveSphereFarAboveHalfRange) {
  const occ::Scene s = scene(R"(
materials:
  bulb: {emission: [200000, 100000, 50000]}
objects:
  - {type: sphere, center: [0, 0, -5], radius: 1, material: bulb}
sky: {zenith: 0, horizon: 0, ground: 0}
)");
  expectRgb(occ::radiance(s, Vec3d(0), Vec3d(0, 0, -1)), 200000, 100000, 50000);
  // Tangent rays: sin = 1/5 is the sphere's angular radius.
  expectRgb(occ::radiance(s, Vec3d(0), Vec3d(0.19, 0, -std::sqrt(1 - 0.19 * 0.19))), 200000,
            100000, 50000);
  expectRgb(occ::radiance(s, Vec3d(0), Vec3d(0.21, 0, -std::sqrt(1 - 0.21 * 0.21))), 0, 0, 0);
  // From inside the sphere, its emission too.
  expectRgb(occ::radiance(s, Vec3d(0, 0, -5), Vec3d(1, 0, 0)), 200000, 100000, 50000);
}

constexpr const char* kTwoRooms = R"(
shading: {ambient: 1, directional: 0}
sky: {zenith: 5, horizon: 5, ground: 5}
materials:
  red: {color: [1, 0, 0]}
  blue: {color: [0, 0, 1]}
  green: {color: [0, 1, 0]}
rooms:
  - id: a
    min: [0, 0, 0]
    max: [4, 3, 4]
    walls: red
    openings:
      - {wall: east, type: door, center: 2, width: 1}
      - {wall: north, type: window, center: 2, width: 1}
  - {id: b, min: [4, 0, 0], max: [8, 3, 4], walls: blue, exterior: green}
)";

TEST(Radiance, DoorwaysOpenBothRoomsAndSharedWallsShowTheInside) {
  const occ::Scene s = scene(kTwoRooms);
  // Through the doorway (z 1.5 .. 2.5, y 0 .. 2.1) into b: its far (east) wall, from inside.
  expectRgb(occ::radiance(s, Vec3d(2, 1, 2), Vec3d(1, 0, 0)), 0, 0, 1);
  // Beside it: the shared wall at x = 4. From a, a's face (red), not b's outside (green) which
  // lies in the same plane; from b, b's face (blue), not a's outside.
  expectRgb(occ::radiance(s, Vec3d(2, 1, 1), Vec3d(1, 0, 0)), 1, 0, 0);
  expectRgb(occ::radiance(s, Vec3d(6, 1, 1), Vec3d(-1, 0, 0)), 0, 0, 1);
  // Above the door (y 2.5 > 2.1): wall.
  expectRgb(occ::radiance(s, Vec3d(2, 2.5, 2), Vec3d(1, 0, 0)), 1, 0, 0);
  // From b back through the doorway: a's far (west) wall.
  expectRgb(occ::radiance(s, Vec3d(6, 1, 2), Vec3d(-1, 0, 0)), 1, 0, 0);
  // The window in a's north wall (x 1.5 .. 2.5, y 0.9 .. 2.1 by default) shows the sky.
  expectRgb(occ::radiance(s, Vec3d(2, 1.5, 2), Vec3d(0, 0, -1)), 5, 5, 5);
  expectRgb(occ::radiance(s, Vec3d(2, 0.5, 2), Vec3d(0, 0, -1)), 1, 0, 0);  // below the sill
  // From outside, b's exterior (green) faces the world: its north wall seen from z = -5.
  expectRgb(occ::radiance(s, Vec3d(6, 1, -5), Vec3d(0, 0, 1)), 0, 1, 0);
  // ... and a's outside has the default exterior: its walls' material.
  expectRgb(occ::radiance(s, Vec3d(1, 1, -5), Vec3d(0, 0, 1)), 1, 0, 0);
  // From outside through a's window: across a to its south wall, inside (red), at z = 4.
  expectRgb(occ::radiance(s, Vec3d(2, 1.5, -5), Vec3d(0, 0, 1)), 1, 0, 0);
}

TEST(Radiance, BrickCoursesAreOffsetByHalfABrick) {
  const occ::Scene s = scene(R"(
shading: {ambient: 1, directional: 0}
materials:
  brick: {texture: brick, color: [0.6, 0.2, 0.1], color2: [0.9, 0.9, 0.9], size: [0.24, 0.075], line: 0.01}
rooms:
  - {id: r, min: [0, 0, 0], max: [4, 3, 4], walls: brick}
)");
  const Vec3d o(2, 1.5, 2);
  // A ray to the north wall point (x, y), distance 2.
  auto at = [&](double x, double y) { return occ::radiance(s, o, Vec3d(x - 2, y - 1.5, -2)); };
  // Course 20 (y 1.5 .. 1.575, even, unshifted): its bottom joint is y in [1.5, 1.51).
  expectRgb(at(2.1, 1.505), 0.9f, 0.9f, 0.9f);
  expectRgb(at(2.1, 1.54), 0.6f, 0.2f, 0.1f);
  // x = 1.805: in course 20 inside brick 7 (1.68 .. 1.92); in course 21 (odd, shifted by 0.12)
  // s = 1.925, 5 mm into brick 8: in the vertical joint.
  expectRgb(at(1.805, 1.54), 0.6f, 0.2f, 0.1f);
  expectRgb(at(1.805, 1.62), 0.9f, 0.9f, 0.9f);
  // Course 21 at x = 2.1: s = 2.22, 6 cm into brick 9.
  expectRgb(at(2.1, 1.62), 0.6f, 0.2f, 0.1f);
}

TEST(Radiance, GridLinesAndCellVariation) {
  const occ::Scene s = scene(R"(
shading: {ambient: 1, directional: 0}
materials:
  g: {texture: grid, color: [0.5, 0.5, 0.5], color2: [0, 0, 0], size: 0.1, line: 0.005, variation: 0.5}
rooms:
  - {id: r, min: [0, 0, 0], max: [4, 3, 4], walls: g}
)");
  const Vec3d o(2, 1.5, 2);
  auto at = [&](double x, double y) { return occ::radiance(s, o, Vec3d(x - 2, y - 1.5, -2)); };
  expectRgb(at(2.003, 1.55), 0, 0, 0);  // on a vertical line
  expectRgb(at(2.05, 1.503), 0, 0, 0);  // on a horizontal line
  // Inside a cell: 0.5 * (1 - 0.5 h) with h in [0, 1), the same all over the cell, and
  // deterministic.
  const glm::vec3 c1 = at(2.03, 1.53), c2 = at(2.08, 1.58);
  EXPECT_EQ(c1, c2);
  EXPECT_GT(c1.r, 0.25f - 1e-6f);
  EXPECT_LE(c1.r, 0.5f);
  // Cells differ: over 20 neighbouring cells, more than one brightness.
  int distinct = 0;
  float last = -1;
  for (int k = 0; k < 20; ++k) {
    const float v = at(1.05 + 0.1 * k, 1.55).r;
    if (v != last) ++distinct;
    last = v;
  }
  EXPECT_GT(distinct, 10);
}

TEST(Radiance, FurnitureBoxesAndCoincidentGroundPlane) {
  const occ::Scene s = scene(R"(
shading: {ambient: 1, directional: 0}
sky: {zenith: 5, horizon: 5, ground: 5}
materials:
  floor: {color: [0.3, 0.3, 0.3]}
  grass: {color: [0, 0.5, 0]}
  wood: {color: [0.5, 0.25, 0]}
rooms:
  - id: r
    min: [0, 0, 0]
    max: [4, 3, 4]
    walls: floor
    openings:
      - {wall: south, center: 2, width: 2}
objects:
  - {type: plane, point: [0, 0, 0], normal: [0, 1, 0], material: grass}
  - {type: box, min: [1, 0, 1], max: [2, 1, 2], material: wood}
)");
  // Inside, the ground plane lies exactly in the floor's plane: the floor wins the tie.
  for (double x : {0.3, 2.7, 3.9})
    expectRgb(occ::radiance(s, Vec3d(3, 1.6, 3), Vec3d(x - 3, -1.6, 0.7)), 0.3f, 0.3f, 0.3f);
  // Outside, the ground.
  expectRgb(occ::radiance(s, Vec3d(2, 1.6, 8), Vec3d(0, -1.6, 1)), 0, 0.5f, 0);
  // Out of the doorway (x 1 .. 3, y 0 .. 2.1 in the south wall) down to the ground beyond it.
  expectRgb(occ::radiance(s, Vec3d(2, 1.6, 3), Vec3d(0, -1.6, 3)), 0, 0.5f, 0);
  // The box top from above, its side from the side, its inside from inside.
  expectRgb(occ::radiance(s, Vec3d(1.5, 2, 1.5), Vec3d(0, -1, 0)), 0.5f, 0.25f, 0);
  expectRgb(occ::radiance(s, Vec3d(3.5, 0.5, 1.5), Vec3d(-1, 0, 0)), 0.5f, 0.25f, 0);
  expectRgb(occ::radiance(s, Vec3d(1.5, 0.5, 1.5), Vec3d(0, 0, 1)), 0.5f, 0.25f, 0);
  // Beside the box, the wall behind it.
  expectRgb(occ::radiance(s, Vec3d(3.5, 0.5, 2.5), Vec3d(-1, 0, 0)), 0.3f, 0.3f, 0.3f);
}

TEST(Radiance, GroupedFurnitureIsFoundFromEveryRoom) {
  // Objects are grouped by room for speed; a ray from one room through a doorway must still hit
  // the next room's furniture, and objects outside every room are found too.
  const occ::Scene s = scene(std::string(kTwoRooms) + R"(
objects:
  - {type: sphere, center: [6, 1, 2], radius: 0.5, material: green}
  - {type: sphere, center: [2, 1, -3], radius: 0.5, material: blue}
)");
  ASSERT_EQ(s.groups.size(), 2u);
  expectRgb(occ::radiance(s, Vec3d(2, 1, 2), Vec3d(1, 0, 0)), 0, 1, 0);
  expectRgb(occ::radiance(s, Vec3d(2, 1.2, 2), Vec3d(0, -0.2, -5)), 0, 0, 1);  // out the window
}

TEST(Radiance, GrazingRaysReachFarCellsWithoutOverflow) {
  // A ray almost parallel to the ground meets it ~1e300 m away: the cell index must not
  // overflow (the sanitizer build checks), and the colour is still one of the texture's.
  const occ::Scene s = scene(R"(
shading: {ambient: 1, directional: 0}
materials:
  chk: {texture: checker, color: 0.9, color2: 0.1, size: 0.5, variation: 0.5}
objects:
  - {type: plane, point: [0, 0, 0], normal: [0, 1, 0], material: chk}
)");
  for (double dy : {-1e-300, -1e-20, -1e-12}) {
    const glm::vec3 L = occ::radiance(s, Vec3d(0, 1, 0), Vec3d(1, dy, 0.3));
    EXPECT_TRUE(std::isfinite(L.r)) << dy;
    EXPECT_TRUE((L.r > 0.45f - 1e-6f && L.r <= 0.9f) || (L.r > 0.05f - 1e-6f && L.r <= 0.1f))
        << dy << ": " << L.r;
  }
}

}  // namespace
