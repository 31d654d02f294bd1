#include "engine/render/camera.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace occ {
namespace {

TEST(CameraLimits, ClampsPitchAndFovWithANote) {
  std::string note;
  Camera c = applyLimits({10, 95, 200}, hardLimits(), &note);
  EXPECT_EQ(c.pitch, 90.0);
  EXPECT_EQ(c.fov, 179.9);
  EXPECT_EQ(c.yaw, 10.0);
  EXPECT_NE(note.find("pitch 95 clamped to 90"), std::string::npos) << note;
  EXPECT_NE(note.find("fov 200 clamped to 179.9"), std::string::npos) << note;
  EXPECT_EQ(note.find('\n'), std::string::npos);

  c = applyLimits({0, -120, 0.0001}, hardLimits(), &note);
  EXPECT_EQ(c.pitch, -90.0);
  EXPECT_EQ(c.fov, 0.001);

  c = applyLimits({0, 30, 60}, hardLimits(), &note);
  EXPECT_EQ(note, "");
  EXPECT_EQ(c.pitch, 30.0);
  EXPECT_EQ(c.fov, 60.0);
}

TEST(CameraLimits, YawWrapsInDoublePrecisionWithoutDrift) {
  Camera c = applyLimits({1e9, 0, 90}, hardLimits());
  EXPECT_DOUBLE_EQ(c.yaw, std::fmod(1e9, 360.0) - 360.0);  // 1e9 mod 360 = 280 -> -80
  EXPECT_DOUBLE_EQ(c.yaw, -80.0);
  // A million turns plus 10 degrees, accumulated one turn at a time as a viewer would.
  double yaw = 10.0;
  for (int i = 0; i < 1000000; ++i) yaw = applyLimits({yaw + 360.0, 0, 90}, hardLimits()).yaw;
  EXPECT_EQ(yaw, 10.0);
  EXPECT_EQ(applyLimits({180, 0, 90}, hardLimits()).yaw, 180.0);
  EXPECT_EQ(applyLimits({-180, 0, 90}, hardLimits()).yaw, 180.0);
}

TEST(CameraLimits, NonFiniteValuesBecomeDefaults) {
  std::string note;
  Camera c = applyLimits({NAN, INFINITY, NAN}, hardLimits(), &note);
  EXPECT_EQ(c.yaw, 0.0);
  EXPECT_EQ(c.pitch, 0.0);
  EXPECT_EQ(c.fov, 90.0);
  EXPECT_NE(note.find("not finite"), std::string::npos);
}

TEST(CameraLimits, TourLimitsAreNarrowedToTheHardOnes) {
  ViewLimits t;
  t.pitchMin = -120, t.pitchMax = 30, t.fovMin = 0, t.fovMax = 500;
  t.yaw = std::make_pair(-45.0, 45.0);
  const ViewLimits r = intersect(t);
  EXPECT_EQ(r.pitchMin, -90.0);
  EXPECT_EQ(r.pitchMax, 30.0);
  EXPECT_EQ(r.fovMin, 0.001);
  EXPECT_EQ(r.fovMax, 179.9);
  ASSERT_TRUE(r.yaw.has_value());

  std::string note;
  Camera c = applyLimits({100, 60, 90}, r, &note);
  EXPECT_EQ(c.pitch, 30.0);
  EXPECT_EQ(c.yaw, 45.0);  // nearer end of [-45, 45]
  EXPECT_NE(note.find("yaw 100 clamped to 45"), std::string::npos) << note;
  c = applyLimits({-170, 0, 90}, r);
  EXPECT_EQ(c.yaw, -45.0);
  c = applyLimits({370, 0, 90}, r);  // 10 degrees: inside
  EXPECT_EQ(c.yaw, 10.0);

  ViewLimits full;
  full.yaw = std::make_pair(0.0, 360.0);
  EXPECT_FALSE(intersect(full).yaw.has_value());
  ViewLimits empty;
  empty.pitchMin = 40, empty.pitchMax = 10;
  EXPECT_EQ(intersect(empty).pitchMax, 40.0);
  // An arc across 180: [170, 190] holds -175.
  ViewLimits back;
  back.yaw = std::make_pair(170.0, 190.0);
  EXPECT_EQ(applyLimits({-175, 0, 90}, intersect(back)).yaw, -175.0);
}

TEST(CameraRays, CentreRayIsTheViewDirectionAlsoAtThePoles) {
  for (double pitch : {-90.0, -45.0, 0.0, 45.0, 90.0}) {
    for (double yaw : {0.0, 90.0, -135.0}) {
      const Camera c{yaw, pitch, 90};
      const Vec3d d = pixelRay(c, 100, 50, 50, 25);
      const Vec3d f = viewDirection(degToRad(yaw), degToRad(pitch));
      EXPECT_NEAR(glm::length(d - f), 0.0, 1e-12) << yaw << " " << pitch;
      EXPECT_TRUE(std::isfinite(d.x) && std::isfinite(d.y) && std::isfinite(d.z));
    }
  }
  // Forward is -Z, right is +X at yaw 0; yaw 90 looks along +X.
  EXPECT_NEAR(glm::length(pixelRay({0, 0, 90}, 2, 2, 1, 1) - Vec3d(0, 0, -1)), 0, 1e-15);
  EXPECT_NEAR(glm::length(pixelRay({90, 0, 90}, 2, 2, 1, 1) - Vec3d(1, 0, 0)), 0, 1e-15);
  // The right edge of a 90-degree view is 45 degrees to the right; the top edge of a 2:1 view
  // is atan(0.5) up.
  const Vec3d r = pixelRay({0, 0, 90}, 200, 100, 200, 50);
  EXPECT_NEAR(std::atan2(r.x, -r.z), degToRad(45.0), 1e-12);
  const Vec3d t = pixelRay({0, 0, 90}, 200, 100, 100, 0);
  EXPECT_NEAR(std::atan2(t.y, -t.z), std::atan(0.5), 1e-12);
}

TEST(CameraRays, ProjectionInvertsPixelRay) {
  const Camera c{33, 80, 120};
  for (double px : {0.5, 17.25, 399.5})
    for (double py : {0.5, 100.0, 299.5}) {
      auto p = projectToPixel(c, 400, 300, pixelRay(c, 400, 300, px, py));
      ASSERT_TRUE(p.has_value());
      EXPECT_NEAR(p->x, px, 1e-9);
      EXPECT_NEAR(p->y, py, 1e-9);
    }
  const Vec3d back = -viewDirection(degToRad(33), degToRad(80));
  EXPECT_FALSE(projectToPixel(c, 400, 300, back).has_value());
  EXPECT_FALSE(projectToPixel(c, 400, 300, Vec3d(0.0)).has_value());
  EXPECT_FALSE(projectToPixel(c, 400, 300, Vec3d(NAN, 0, 1)).has_value());
}

}  // namespace
}  // namespace occ
