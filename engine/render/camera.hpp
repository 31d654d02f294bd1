// The camera of a view and the limits every camera obeys (docs/geometry.md, "Frame and view
// angles").
// Degrees at this interface (yaw right of forward, pitch up, horizontal field of view); the
// basis comes from occ::viewBasis (yaw, then pitch, no look-at up vector), so the view stays
// defined at pitch +-90 where the paper's look-at camera (Section 3.3.2) is not.
//
// applyLimits is THE one piece of code that clamps a camera: the API, the CLI, tours and the
// window all call it, so a request beyond the limits is clamped the same way everywhere.
#pragma once

#include "engine/geometry/direction.hpp"

#include <optional>
#include <string>
#include <utility>

namespace occ {

struct Camera {
  double yaw = 0.0;    // degrees, right of forward (-Z); any real, wrapped by applyLimits
  double pitch = 0.0;  // degrees, up
  double fov = 90.0;   // degrees, horizontal
};

struct ViewLimits {
  double pitchMin = -90.0, pitchMax = 90.0;  // degrees
  double fovMin = 0.001, fovMax = 179.9;     // degrees, horizontal
  // The yaw arc [from, to] (degrees, from `from` rightwards to `to`), for partial panoramas.
  std::optional<std::pair<double, double>> yaw;
};

// The hard limits of every camera: pitch [-90, 90], FOV [0.001, 179.9] degrees, any yaw.
ViewLimits hardLimits();

// A tour's limits narrowed to the hard ones (each bound clamped into the hard range; an empty
// range collapses onto its clamped lower bound; a yaw arc of 360 degrees or more is dropped).
ViewLimits intersect(const ViewLimits& tour);

// The camera moved into `limits` (which should come from hardLimits() or intersect()): pitch
// and FOV clamped, yaw wrapped to (-180, 180] (occ::wrapDegrees, double precision, so a million
// turns do not drift) and clamped onto the yaw arc if there is one. Non-finite values become the
// defaults (yaw 0, pitch 0, fov 90, then clamped). When `note` is given it receives a one-line
// description of what was clamped ("" when nothing was; wrapping yaw is not a clamp).
Camera applyLimits(const Camera& camera, const ViewLimits& limits, std::string* note = nullptr);

// The camera's view basis (radians inside; occ::viewBasis).
ViewBasis cameraBasis(const Camera& camera);

// Half-extents of the image plane at distance 1: tan(hfov / 2) and tan(vfov / 2), with the
// vertical FOV from the aspect ratio (square pixels). The camera should already be limited.
Vec2d imagePlaneHalfExtent(const Camera& camera, int width, int height);

// The (unit) ray through a pixel coordinate of a width x height image: origin at the top left,
// pixel centres at +0.5, rectilinear projection.
Vec3d pixelRay(const Camera& camera, int width, int height, double px, double py);

// pixelRay for many pixels of one view, the basis and the image plane computed once:
// direction(px, py) is pixelRay's ray before it is normalised.
class PixelRays {
 public:
  PixelRays(const Camera& camera, int width, int height);
  Vec3d direction(double px, double py) const {
    const double sx = (2.0 * px / width_ - 1.0) * extent_.x;
    const double sy = (1.0 - 2.0 * py / height_) * extent_.y;
    return basis_.forward + sx * basis_.right + sy * basis_.up;
  }

 private:
  ViewBasis basis_;
  Vec2d extent_;
  int width_, height_;
};

// The pixel coordinate a direction projects to (same convention), or nullopt when the direction
// is behind the camera (or on its plane). Coordinates outside [0, width] x [0, height] are
// returned as they are: the caller decides what off-screen means.
std::optional<Vec2d> projectToPixel(const Camera& camera, int width, int height, const Vec3d& dir);

}  // namespace occ
