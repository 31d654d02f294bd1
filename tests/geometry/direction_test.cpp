// Directions, angles and the two cylinders (engine/geometry/direction.hpp).
#include "engine/geometry/direction.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace occ {
namespace {

double angleBetween(const Vec3d& a, const Vec3d& b) {
  // atan2 of |a x b| and a.b: accurate for tiny angles, unlike acos.
  return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

TEST(Direction, WrapDegreesIsHalfOpen) {
  EXPECT_DOUBLE_EQ(wrapDegrees(180.0), 180.0);
  EXPECT_DOUBLE_EQ(wrapDegrees(-180.0), 180.0);
  EXPECT_DOUBLE_EQ(wrapDegrees(540.0), 180.0);
  EXPECT_DOUBLE_EQ(wrapDegrees(-190.0), 170.0);
  EXPECT_DOUBLE_EQ(wrapDegrees(1e9), -80.0);  // 1e9 = 2777777 turns + 280 degrees
  EXPECT_EQ(wrapDegrees(std::numeric_limits<double>::quiet_NaN()), 0.0);
}

TEST(Direction, AMillionTurnsDoNotDrift) {
  double yaw = 0.0;
  for (int i = 0; i < 1000000; ++i) yaw = wrapDegrees(yaw + 360.0 + 0.25);
  // 1e6 * 0.25 = 250000 = 694 turns + 160 degrees; each step is exact in binary.
  EXPECT_DOUBLE_EQ(yaw, 160.0);
}

TEST(Direction, YawArcsRunRightwards) {
  EXPECT_TRUE(yawInArc(180, 170, 190));
  EXPECT_TRUE(yawInArc(-175, 170, 190));
  EXPECT_FALSE(yawInArc(0, 170, 190));
  EXPECT_TRUE(yawInArc(0, -90, 90));
  EXPECT_FALSE(yawInArc(180, -90, 90));
  EXPECT_TRUE(yawInArc(12345, 0, 360));
  EXPECT_DOUBLE_EQ(clampYawToArc(100, -90, 90), 90);
  EXPECT_DOUBLE_EQ(clampYawToArc(-100, -90, 90), -90);
  EXPECT_DOUBLE_EQ(clampYawToArc(175, 170, 190), 175);
  EXPECT_DOUBLE_EQ(clampYawToArc(200, 170, 190), -170);
}

TEST(Direction, SafeNormalizeHandlesDegenerateInput) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(safeNormalize({0, 0, 0}), kForward);
  EXPECT_EQ(safeNormalize({nan, 0, 1}), kForward);
  EXPECT_EQ(safeNormalize({inf, 0, 0}), kForward);
  const double sub = std::numeric_limits<double>::denorm_min();
  const Vec3d s = safeNormalize({sub, 0, -sub});
  EXPECT_NEAR(s.x, std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(s.z, -std::sqrt(0.5), 1e-15);
  const Vec3d h = safeNormalize({1e300, 1e300, 0});
  EXPECT_NEAR(h.x, std::sqrt(0.5), 1e-15);
}

TEST(Direction, ViewBasisIsOrthonormalAndDefinedAtThePoles) {
  for (double pitch : {-kHalfPi, -1.0, 0.0, 0.3, kHalfPi})
    for (double yaw : {-3.0, 0.0, 1.0, 2.5}) {
      const ViewBasis b = viewBasis(yaw, pitch);
      EXPECT_NEAR(glm::length(b.right), 1, 1e-15);
      EXPECT_NEAR(glm::length(b.up), 1, 1e-15);
      EXPECT_NEAR(glm::dot(b.right, b.up), 0, 1e-15);
      EXPECT_NEAR(glm::dot(b.right, b.forward), 0, 1e-15);
      EXPECT_NEAR(glm::length(glm::cross(b.right, b.up) + b.forward), 0, 1e-15);
      EXPECT_NEAR(angleBetween(b.forward, viewDirection(yaw, pitch)), 0, 1e-15);
    }
  const ViewBasis f = viewBasis(0, 0);
  EXPECT_EQ(f.forward, kForward);
  EXPECT_EQ(f.right, Vec3d(1, 0, 0));
  // Yaw grows to the right (towards +X).
  EXPECT_NEAR(viewDirection(kHalfPi, 0).x, 1, 1e-15);
}

// Pannellum's correction, literally as libpannellum's render() turns a view (pitch, yaw) before
// its lookup, in its own frame; here made a direction of occ's frame.
Vec3d pannellumCorrected(double pitch, double yaw, double hp, double hr) {
  const double x = std::cos(hr) * std::sin(pitch) * std::sin(hp) +
                   std::cos(pitch) *
                       (std::cos(hp) * std::cos(yaw) + std::sin(hr) * std::sin(hp) * std::sin(yaw));
  const double y = -std::sin(pitch) * std::sin(hr) + std::cos(pitch) * std::cos(hr) * std::sin(yaw);
  const double z = std::cos(hr) * std::cos(hp) * std::sin(pitch) +
                   std::cos(pitch) * (-std::cos(yaw) * std::sin(hp) +
                                      std::cos(hp) * std::sin(hr) * std::sin(yaw));
  const double p2 = std::asin(std::clamp(z, -1.0, 1.0)), y2 = std::atan2(y, x);
  return viewDirection(y2, p2);
}

TEST(Direction, TheHorizonRotationIsPannellums) {
  EXPECT_TRUE(horizonRotation(0.0, 0.0) == Mat3d(1.0));  // exactly
  for (const auto& [hp, hr] :
       {std::pair{10.0, 0.0}, std::pair{0.0, -7.0}, std::pair{4.0, 12.0}, std::pair{-35.0, 80.0}}) {
    const Mat3d r = horizonRotation(degToRad(hp), degToRad(hr));
    EXPECT_NEAR(glm::determinant(r), 1.0, 1e-12);
    double worst = 0.0;
    for (double yaw : {-150.0, -60.0, 0.0, 35.0, 120.0})
      for (double pitch : {-60.0, -10.0, 0.0, 25.0, 70.0}) {
        const Vec3d want =
            pannellumCorrected(degToRad(pitch), degToRad(yaw), degToRad(hp), degToRad(hr));
        worst =
            std::max(worst, glm::length(r * viewDirection(degToRad(yaw), degToRad(pitch)) - want));
      }
    EXPECT_LT(worst, 1e-12) << hp << " " << hr;
  }
  // The signs, in words: pitched up 10 degrees, the levelled forward is what the photo has 10
  // degrees below its centre; rolled 10 degrees (the horizon turned counterclockwise in the
  // image), the levelled right is what the photo has 10 degrees above its right.
  const Vec3d down = horizonRotation(degToRad(10.0), 0.0) * kForward;
  EXPECT_NEAR(down.y, -std::sin(degToRad(10.0)), 1e-12);
  const Vec3d right = horizonRotation(0.0, degToRad(10.0)) * Vec3d(1.0, 0.0, 0.0);
  EXPECT_NEAR(right.y, std::sin(degToRad(10.0)), 1e-12);
}

TEST(Cylinder, OwnerFollowsTheSeamRule) {
  EXPECT_EQ(ownerCylinder(Vec3d(0, 0, -1)), Cylinder::XZ);
  EXPECT_EQ(ownerCylinder(Vec3d(0, 1, 0)), Cylinder::XY);
  EXPECT_EQ(ownerCylinder(Vec3d(0.3, 0.5, 0.5)), Cylinder::XZ);  // tie on the seam: XZ
  EXPECT_EQ(ownerCylinder(Vec3d(0.3, -0.5, 0.5)), Cylinder::XZ);
  EXPECT_EQ(ownerCylinder(Vec3d(0.3, 0.5000001, 0.5)), Cylinder::XY);
  EXPECT_EQ(ownerCylinder(Vec3d(1, 0, 0)), Cylinder::XZ);  // leaf tip +X
}

TEST(Cylinder, ThetaWrapsAtTheBranchCut) {
  // z = 0 with x > 0 is theta = 0 on XZ; just below, theta is just below 2 pi, never negative.
  const CylinderCoord a = toCylinder({1, 0, 1e-12});
  const CylinderCoord b = toCylinder({1, 0, -1e-12});
  EXPECT_NEAR(a.theta, 1e-12, 1e-20);
  EXPECT_LT(b.theta, kTwoPi);
  EXPECT_NEAR(b.theta, kTwoPi - 1e-12, 1e-15);
  EXPECT_LT(wrapTwoPi(-1e-30f), float(kTwoPi));
  EXPECT_GE(wrapTwoPi(-1e-30f), 0.0f);
}

TEST(Cylinder, RoundTripOnBothCylinders) {
  for (int i = 0; i < 2000; ++i) {
    // Fibonacci sphere
    const double z = 1 - (i + 0.5) * 2 / 2000, r = std::sqrt(1 - z * z);
    const double phi = i * kPi * (3 - std::sqrt(5.0));
    const Vec3d d{r * std::cos(phi), r * std::sin(phi), z};
    const CylinderCoord c = toCylinder(d);
    EXPECT_LE(std::abs(c.v), 1.0);
    EXPECT_TRUE(inUsedRegion(c.cylinder, c.theta, c.v) ||
                std::abs(std::abs(c.v) - std::abs(std::sin(c.theta))) < 1e-12);
    EXPECT_LT(angleBetween(fromCylinder(c.cylinder, c.theta, c.v), d), 1e-14);
  }
}

TEST(Cylinder, NearThePolesOnlyTheOwnerIsEvaluated) {
  // A ray 1e-200 off +Y would give v = 1e200 on XZ; the owner (XY) gives v ~ 1e-200.
  const CylinderCoord c = toCylinder({1e-200, 1, 1e-200});
  EXPECT_EQ(c.cylinder, Cylinder::XY);
  EXPECT_NEAR(c.theta, kHalfPi, 1e-15);
  EXPECT_LT(std::abs(c.v), 1e-150);
}

TEST(Math, SinXOverXNearZero) {
  EXPECT_EQ(sinXOverX(0.0), 1.0);
  EXPECT_EQ(sinXOverX(0.0f), 1.0f);
  for (double x : {1e-300, 1e-8, 1e-4, 3e-4, 1e-2, 0.5, 1.5}) {
    const long double ref = std::sin((long double)x) / x;
    EXPECT_NEAR(sinXOverX(x), double(ref), 2e-16) << x;
    EXPECT_NEAR(sinXOverX(float(x)), float(ref), 2e-7) << x;
  }
}

TEST(LatLong, HuginConvention) {
  // Image centre is forward; longitude grows to the right; latitude by atan2 (accurate at poles).
  EXPECT_NEAR(toLatLong(kForward).x, 0, 1e-15);
  EXPECT_NEAR(toLatLong(Vec3d(1, 0, 0)).x, kHalfPi, 1e-15);
  const Vec2<float> p = toLatLong(Vec3<float>(1e-5f, 1.0f, 0.0f));
  EXPECT_NEAR(p.y, float(kHalfPi) - 1e-5f, 2e-7f);  // asin(y) in float would lose ~1e-4 here
  EXPECT_LT(angleBetween(fromLatLong(0.3, -1.2), safeNormalize(fromLatLong(0.3, -1.2))), 1e-15);
}

}  // namespace
}  // namespace occ
