// The one home of the math of directions and angles (docs/geometry.md): world frame, view angles,
// the two cylinders of the OCC (Eq. 3-7), latlong angles, and the numerically careful helpers
// used at every branch cut, pole and seam. Converter, ray caster, statistics and tests all call
// these functions; nothing else in the project re-derives them.
//
// Frame: right-handed, +Y up, forward (yaw 0, pitch 0) is -Z, right is +X. Radians inside the
// engine; degrees only at user-facing interfaces (convert with degToRad / radToDeg).
#pragma once

#include <glm/glm.hpp>

#include <cmath>
#include <cstdint>
#include <numbers>

namespace occ {

template <class T>
using Vec3 = glm::vec<3, T, glm::defaultp>;
template <class T>
using Vec2 = glm::vec<2, T, glm::defaultp>;
using Vec3d = Vec3<double>;
using Vec2d = Vec2<double>;
using Mat3d = glm::dmat3;  // column-major (GLM): m * d rotates a direction

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kTwoPi = 2.0 * std::numbers::pi;
inline constexpr double kHalfPi = 0.5 * std::numbers::pi;
inline constexpr double kFourPi = 4.0 * std::numbers::pi;

// The direction every degenerate input (zero, NaN, Inf) maps to: forward.
inline constexpr Vec3d kForward{0.0, 0.0, -1.0};

inline constexpr double degToRad(double deg) { return deg * (kPi / 180.0); }
inline constexpr double radToDeg(double rad) { return rad * (180.0 / kPi); }

// sin(x)/x, with its Taylor series near 0 where the quotient loses precision (pbrt's SinXOverX).
// The octahedral warp's Jacobian (docs/geometry.md, "octahedral").
template <class T>
inline T sinXOverX(T x) {
  // 1 - x^2/6 is exact to rounding while x^4/120 is below the unit roundoff.
  if (x * x < T(std::is_same_v<T, float> ? 1e-3 : 1e-7)) return T(1) - x * x / T(6);
  return std::sin(x) / x;
}

template <class T>
inline T safeSqrt(T x) {
  return std::sqrt(x > T(0) ? x : T(0));
}

// An angle wrapped to [0, 2 pi). Wraps, never clamps: the theta branch cut at the cylinder's
// x axis (docs/geometry.md, "Seam, leaf tips and the theta wrap"). Result is < 2 pi also in float.
template <class T>
inline T wrapTwoPi(T a) {
  constexpr T twoPi = T(kTwoPi);
  if (a >= T(0) && a < twoPi) return a;
  a = std::fmod(a, twoPi);
  if (a < T(0)) a += twoPi;
  if (!(a < twoPi)) a = T(0);  // a tiny negative plus 2 pi rounds to 2 pi
  return a;
}

// Degrees wrapped to (-180, 180], in double precision (a million turns do not drift: fmod is exact).
double wrapDegrees(double deg);

// True when yaw (any real, degrees) lies on the arc from `from` rightwards to `to` (degrees).
// [170, 190] holds 180 and -175; an arc of 360 degrees or more holds everything.
bool yawInArc(double yaw, double from, double to);

// Clamps yaw (degrees) onto the arc [from, to] (to the nearer end when outside). Result wrapped.
double clampYawToArc(double yaw, double from, double to);

// A unit vector for any finite non-zero input, also subnormal or huge (scales before squaring).
// Zero, NaN and Inf components give kForward: the documented result for degenerate input.
Vec3d safeNormalize(const Vec3d& d);

// Direction of a view (yaw right of forward, pitch up), radians. Defined at pitch +-pi/2.
Vec3d viewDirection(double yaw, double pitch);

// The orthonormal camera basis from yaw, then pitch, without an up vector (so pitch +-90 is
// defined, unlike the paper's look-at camera of Section 3.3.2). right x up = -forward.
struct ViewBasis {
  Vec3d right, up, forward;
};
ViewBasis viewBasis(double yaw, double pitch);

// The horizon correction of a photograph whose camera was pitched up by `pitch` and rolled by
// `roll` (radians; positive roll: the horizon turns counterclockwise in the image, its right end
// up): the matrix that takes a levelled direction to the photograph's direction of it. The same
// convention as Pannellum's horizonPitch / horizonRoll (libpannellum's render() turns the view by
// them before the image is looked up) and Google's GPano PosePitchDegrees / PoseRollDegrees.
// Identity (exactly) for pitch = roll = 0.
Mat3d horizonRotation(double pitch, double roll);

// ---- The two cylinders (Eq. 3-7) -----------------------------------------------------------

enum class Cylinder : std::uint8_t { XZ = 0, XY = 1 };

// The owner of a direction: the cylinder its ray hits first. XZ exactly when |z| >= |y| (Eq. 4,
// the seam b^2 = c^2); ties go to XZ. Every direction has exactly one owner.
template <class T>
inline Cylinder ownerCylinder(const Vec3<T>& d) {
  return std::abs(d.z) >= std::abs(d.y) ? Cylinder::XZ : Cylinder::XY;
}

struct CylinderCoord {
  Cylinder cylinder;
  double theta;  // [0, 2 pi)
  double v;      // height on the unit cylinder: Eq. 5
};

// (owner, theta, v) of a direction (any finite non-zero vector; degenerate input: see
// safeNormalize). Only the owner's cylinder is ever evaluated, so v stays within [-1, 1] and
// rays near +-Y never divide by the tiny radius of the XZ cylinder.
CylinderCoord toCylinder(const Vec3d& d);

// Theta and v of a direction on a given cylinder, whether or not it owns it (for guard bands).
// x^2 + (z or y)^2 must be non-zero.
template <class T>
inline Vec2<T> cylinderThetaV(Cylinder c, const Vec3<T>& d) {
  const T side = c == Cylinder::XZ ? d.z : d.y;
  const T axis = c == Cylinder::XZ ? d.y : d.z;
  const T r = std::sqrt(d.x * d.x + side * side);
  return {wrapTwoPi(std::atan2(side, d.x)), r > T(0) ? axis / r : T(0)};
}

// Unit direction of cylinder coordinates: XZ (cos t, v, sin t), XY (cos t, sin t, v), normalised.
Vec3d fromCylinder(Cylinder c, double theta, double v);

// The used region (Eq. 7), the two leaves between v = +sin(theta) and v = -sin(theta):
// XZ where |v| <= |sin theta|, XY where |v| < |sin theta| (ties belong to XZ).
bool inUsedRegion(Cylinder c, double theta, double v);

// ---- Latlong (Hugin / PanoTools convention) -------------------------------------------------

// Longitude lambda = atan2(x, -z) in (-pi, pi], growing to the right; latitude
// phi = atan2(y, hypot(x, z)) (not asin(y), which loses 1e-4 rad near the poles in float).
template <class T>
inline Vec2<T> toLatLong(const Vec3<T>& d) {
  return {std::atan2(d.x, -d.z), std::atan2(d.y, std::sqrt(d.x * d.x + d.z * d.z))};
}

// Unit direction of (lambda, phi); latitudes beyond +-pi/2 continue over the pole.
Vec3d fromLatLong(double lambda, double phi);

}  // namespace occ
