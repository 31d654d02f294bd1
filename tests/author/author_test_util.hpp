// Shared by the import tests: the source viewers' own cameras (from their shaders and view
// matrices), the plain reprojection of an equirectangular image through them, occ's view of an
// imported node (its map built, then ray cast), and PSNR.
#pragma once

#include "engine/author/import.hpp"
#include "engine/maps/map_file.hpp"
#include "engine/render/raycaster.hpp"
#include "engine/tour/build.hpp"
#include "tests/tour/photos.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

namespace occ::test {

// A viewer's ray through pixel (px, py) of a w x h view, in occ's frame.
using ViewerRay = std::function<Vec3d(double px, double py)>;

// Pannellum's fragment shader (libpannellum.js, fragEquiCubeBase) for yaw psi, pitch theta and
// horizontal fov, roll 0: canvas coordinates in [-1, 1] (y up), x scaled by the aspect, focal
// length from the vertical fov, then lambda = atan(x, a) + psi, phi = atan(..., root).
inline ViewerRay pannellumRay(double yawDeg, double pitchDeg, double hfovDeg, int w, int h) {
  const double aspect = double(w) / h, psi = degToRad(yawDeg), theta = degToRad(pitchDeg);
  const double vfov = 2 * std::atan(std::tan(degToRad(hfovDeg) * 0.5) / aspect),
               f = 1 / std::tan(vfov * 0.5);
  return [=](double px, double py) {
    const double x = (2 * (px + 0.5) / w - 1) * aspect, y = 1 - 2 * (py + 0.5) / h;
    const double a = f * std::cos(theta) - y * std::sin(theta), root = std::sqrt(x * x + a * a);
    const double lambda = std::atan2(x / root, a / root) + psi,
                 phi = std::atan((y * std::cos(theta) + f * std::sin(theta)) / root);
    return fromLatLong(lambda, phi);
  };
}

// Marzipano's RectilinearView (roll 0): perspective of vertical fov `fov` (radians), the world
// turned by rotateX(pitch) then rotateY(yaw) (gl-matrix), pitch positive down; a camera ray
// (x tan(hfov/2), y tan(vfov/2), -1) goes back through rotateX(-pitch) and rotateY(-yaw).
inline ViewerRay marzipanoRay(double yaw, double pitch, double fov, int w, int h) {
  const double ty = std::tan(fov / 2), tx = ty * double(w) / h;
  return [=](double px, double py) {
    Vec3d c{(2 * (px + 0.5) / w - 1) * tx, (1 - 2 * (py + 0.5) / h) * ty, -1.0};
    const double a = -pitch;  // rotateX(a): y' = y cos a - z sin a, z' = y sin a + z cos a
    c = {c.x, c.y * std::cos(a) - c.z * std::sin(a), c.y * std::sin(a) + c.z * std::cos(a)};
    const double b = -yaw;  // rotateY(b): x' = z sin b + x cos b, z' = z cos b - x sin b
    c = {c.z * std::sin(b) + c.x * std::cos(b), c.y, c.z * std::cos(b) - c.x * std::sin(b)};
    return glm::normalize(c);
  };
}

struct Image {
  int w = 0, h = 0;
  std::vector<float> rgb;
};

// An equirectangular image in memory (the same pixels writeEquirect writes).
inline Image equirectOf(int w, const Scene& scene) {
  Image img{w, w / 2, std::vector<float>(std::size_t(w) * (w / 2) * 3)};
  for (int y = 0; y < img.h; ++y)
    for (int x = 0; x < w; ++x) {
      const Vec3d v =
          scene(fromLatLong(((x + 0.5) / w - 0.5) * kTwoPi, (0.5 - (y + 0.5) / img.h) * kPi));
      float* o = img.rgb.data() + (std::size_t(y) * w + x) * 3;
      o[0] = float(v.x), o[1] = float(v.y), o[2] = float(v.z);
    }
  return img;
}

// The plain reprojection: each view pixel a bilinear tap of the equirect along the viewer's ray.
inline Image reproject(const Image& eq, const ViewerRay& ray, int w, int h) {
  Image out{w, h, std::vector<float>(std::size_t(w) * h * 3)};
  for (int py = 0; py < h; ++py)
    for (int px = 0; px < w; ++px) {
      const Vec2d ll = toLatLong(ray(px, py));
      const double u = (ll.x / kTwoPi + 0.5) * eq.w - 0.5, v = (0.5 - ll.y / kPi) * eq.h - 0.5;
      const int x0 = int(std::floor(u)), y0 = int(std::floor(v));
      const double fx = u - x0, fy = v - y0;
      float* o = out.rgb.data() + (std::size_t(py) * w + px) * 3;
      for (int c = 0; c < 3; ++c) {
        double acc = 0;
        for (int j = 0; j < 2; ++j)
          for (int i = 0; i < 2; ++i) {
            const int xi = ((x0 + i) % eq.w + eq.w) % eq.w, yj = std::clamp(y0 + j, 0, eq.h - 1);
            acc += eq.rgb[(std::size_t(yj) * eq.w + xi) * 3 + c] * (i ? fx : 1 - fx) *
                   (j ? fy : 1 - fy);
          }
        o[c] = float(acc);
      }
    }
  return out;
}

// occ's view of a node of a tour: its map built (as occ build does), ray cast bilinear.
inline Image occView(const Tour& tour, const std::string& nodeId, const Camera& camera, int w,
                     int h) {
  const int i = tour.find(nodeId);
  EXPECT_GE(i, 0) << nodeId;
  if (i < 0) return {};
  if (!builtMapStatus(tour.nodes[i]).upToDate()) buildNodeMap(tour.nodes[i]);
  const auto map = RenderMap::prepare(readMap(tour.nodes[i].map));
  RenderOptions o;
  Frame f;
  renderFrame(*map, applyLimits(camera, hardLimits()), o, w, h, f);
  return {f.width, f.height, f.rgb};
}

inline double psnr(const Image& ref, const Image& test) {
  double peak = 0, se = 0;
  for (std::size_t k = 0; k < ref.rgb.size(); ++k) {
    peak = std::max(peak, double(ref.rgb[k]));
    const double e = double(ref.rgb[k]) - test.rgb[k];
    se += e * e;
  }
  return 10 * std::log10(peak * peak / (se / double(ref.rgb.size())));
}

// Loads OUTDIR/tour.yaml as written by the import (maps not built yet).
inline Tour importedTour(const std::filesystem::path& outDir) {
  TourLoadOptions o;
  o.checkMapFiles = false;
  const TourLoad l = loadTour((outDir / "tour.yaml").string(), o);
  EXPECT_TRUE(l.ok()) << joinDiagnostics(l.diagnostics);
  return l.tour;
}

}  // namespace occ::test
