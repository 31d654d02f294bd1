// The exact radiance function of a synthetic scene: analytic ray intersection in double
// precision against room faces (with holes), boxes, spheres and planes, then a procedural
// texture under the scene's fixed shading, or the sky.
#include "engine/scene/scene.hpp"

#include <cmath>
#include <cstdint>
#include <limits>

namespace occ {

namespace {

// Rays start a little off the origin so that a viewpoint exactly on a surface still sees past it.
constexpr double kTMin = 1e-9;

// In-plane axes of an axis-aligned face: x -> (z, y), y -> (x, z), z -> (x, y). Walls get u
// horizontal and v up, so bricks lie flat; floors and ceilings get (x, z).
constexpr int kAxisU[3] = {2, 0, 0};
constexpr int kAxisV[3] = {1, 2, 1};

enum class HitKind : std::uint8_t { None, Axis, Sphere, Plane };

struct Hit {
  double t = std::numeric_limits<double>::infinity();
  HitKind kind = HitKind::None;
  int axis = 0;        // Axis: the face's axis
  int material = 0;
  int index = 0;       // Sphere / Plane: which one
};

// A cell coordinate (an integral double) as an integer. Grazing rays reach planes at any
// distance: clamp first, since converting a double beyond int64's range is undefined.
inline std::int64_t cellIndex(double c) {
  constexpr double kLimit = 4.0e18;
  return c > -kLimit ? (c < kLimit ? std::int64_t(c) : std::int64_t(kLimit)) : -std::int64_t(kLimit);
}

// A hash of a cell's integer coordinates to [0, 1): deterministic per-cell variation.
inline float cellHash(double cu, double cv) {
  std::uint64_t h = std::uint64_t(cellIndex(cu)) * 0x9E3779B97F4A7C15ull ^
                    (std::uint64_t(cellIndex(cv)) + 0x632BE59BD9B4E019ull) * 0xC2B2AE3D27D4EB4Full;
  h ^= h >> 31;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 29;
  return float(h >> 40) * (1.0f / 16777216.0f);
}

inline glm::vec3 textureColor(const Texture& tex, double u, double v) {
  switch (tex.kind) {
    case TextureKind::Solid:
      return tex.color;
    case TextureKind::Checker: {
      const double cu = std::floor(u / tex.sizeU), cv = std::floor(v / tex.sizeV);
      const bool odd = ((cellIndex(cu) ^ cellIndex(cv)) & 1) != 0;  // parity of the sum
      const float k = 1.0f - float(tex.variation) * cellHash(cu, cv);
      return (odd ? tex.color2 : tex.color) * k;
    }
    case TextureKind::Brick: {
      // Running bond: every other course shifted by half a brick; mortar along the low edges.
      const double row = std::floor(v / tex.sizeV);
      const double s = u + ((cellIndex(row) & 1) ? 0.5 * tex.sizeU : 0.0);
      const double col = std::floor(s / tex.sizeU);
      const double lx = s - col * tex.sizeU, ly = v - row * tex.sizeV;
      if (lx < tex.line || ly < tex.line) return tex.color2;
      return tex.color * (1.0f - float(tex.variation) * cellHash(col, row));
    }
    case TextureKind::Grid:
    default: {
      const double cu = std::floor(u / tex.sizeU), cv = std::floor(v / tex.sizeV);
      const double lx = u - cu * tex.sizeU, ly = v - cv * tex.sizeV;
      if (lx < tex.line || ly < tex.line) return tex.color2;
      return tex.color * (1.0f - float(tex.variation) * cellHash(cu, cv));
    }
  }
}

struct Ray {
  Vec3d o, d, inv;  // inv: 1 / d per component (infinite where d is 0: never used there)
};

// The slab test (Kay and Kajiya) against [lo, hi]: the ray's parameter interval inside the box
// and the axes of its entry and exit faces. False when it misses.
inline bool slab(const Vec3d& lo, const Vec3d& hi, const Ray& r, double& tNear, double& tFar,
                 int& aNear, int& aFar) {
  tNear = -std::numeric_limits<double>::infinity();
  tFar = std::numeric_limits<double>::infinity();
  aNear = aFar = 0;
  for (int a = 0; a < 3; ++a) {
    if (r.d[a] == 0.0) {
      if (r.o[a] < lo[a] || r.o[a] > hi[a]) return false;
      continue;
    }
    double t1 = (lo[a] - r.o[a]) * r.inv[a], t2 = (hi[a] - r.o[a]) * r.inv[a];
    if (t1 > t2) std::swap(t1, t2);
    if (t1 > tNear) tNear = t1, aNear = a;
    if (t2 < tFar) tFar = t2, aFar = a;
  }
  return tNear <= tFar;
}

inline void intersectBox(const Box& b, const Ray& r, Hit& hit) {
  double tNear, tFar;
  int aNear, aFar;
  if (!slab(b.min, b.max, r, tNear, tFar, aNear, aFar)) return;
  // From outside the near face; from inside (a viewpoint in a cupboard) the far one.
  const bool inside = !(tNear > kTMin);
  const double t = inside ? tFar : tNear;
  if (!(t > kTMin) || !(t < hit.t)) return;
  hit.t = t;
  hit.kind = HitKind::Axis;
  hit.axis = inside ? aFar : aNear;
  hit.material = b.material;
}

inline void intersectSphere(const Sphere& s, int index, const Ray& r, Hit& hit) {
  const Vec3d oc = r.o - s.center;
  const double a = glm::dot(r.d, r.d);
  const double bh = glm::dot(oc, r.d);
  const double c = glm::dot(oc, oc) - s.radius * s.radius;
  const double disc = bh * bh - a * c;
  if (disc < 0) return;
  const double sq = std::sqrt(disc);
  // Both roots without cancellation (pbrt's quadratic): q = -(b + sign(b) sqrt(disc)).
  const double q = bh < 0 ? -bh + sq : -bh - sq;
  double t0 = q / a, t1 = q != 0 ? c / q : t0;
  if (t0 > t1) std::swap(t0, t1);
  const double t = t0 > kTMin ? t0 : t1;
  if (!(t > kTMin) || !(t < hit.t)) return;
  hit.t = t;
  hit.kind = HitKind::Sphere;
  hit.index = index;
  hit.material = s.material;
}

inline void intersectPlane(const Plane& p, int index, const Ray& r, Hit& hit) {
  double t;
  if (p.axis >= 0) {
    // The same expression as a room face's: bit-identical t where the two coincide.
    if (r.d[p.axis] == 0.0) return;
    t = (p.point[p.axis] - r.o[p.axis]) * r.inv[p.axis];
  } else {
    const double denom = glm::dot(r.d, p.normal);
    if (denom == 0.0) return;
    t = glm::dot(p.point - r.o, p.normal) / denom;
  }
  if (!(t > kTMin) || !(t < hit.t)) return;
  hit.t = t;
  hit.kind = HitKind::Plane;
  hit.index = index;
  hit.material = p.material;
}

inline glm::vec3 skyRadiance(const Sky& sky, const Vec3d& d) {
  const Vec3d n = d / std::sqrt(glm::dot(d, d));
  if (glm::dot(n, sky.sunDirection) >= sky.sunCosRadius) return sky.sun;
  if (n.y < 0) return sky.ground;
  return sky.horizon + (sky.zenith - sky.horizon) * float(n.y);
}

}  // namespace

glm::vec3 radiance(const Scene& scene, const Vec3d& o, const Vec3d& d) {
  const Ray ray{o, d, Vec3d(1.0) / d};
  Hit hit;

  // Room faces first: they bound the search early (a ray inside a room ends at its walls unless
  // it leaves through an opening). Adjacent rooms share a wall plane, so a ray meets two
  // coincident faces at bit-identical t (same coordinate, same expression): the one seen from
  // inside its room wins the tie (<=), the other's outside loses it (<), whatever the order of
  // the rooms. Objects come after with strict <, so faces win their ties with objects too.
  const Rect2* holes = scene.holes.data();
  for (const RoomFace& f : scene.faces) {
    const double dd = d[f.axis];
    if (dd == 0.0) continue;
    const double t = (f.coord - o[f.axis]) * ray.inv[f.axis];
    if (!(t > kTMin)) continue;
    const bool fromInside = dd * f.inward < 0;
    if (fromInside ? !(t <= hit.t) : !(t < hit.t)) continue;
    const int au = kAxisU[f.axis], av = kAxisV[f.axis];
    const double pu = o[au] + t * d[au], pv = o[av] + t * d[av];
    if (pu < f.lo[0] || pu > f.hi[0] || pv < f.lo[1] || pv > f.hi[1]) continue;
    bool inHole = false;
    for (std::uint32_t h = f.holeBegin; h < f.holeEnd; ++h) {
      const Rect2& r = holes[h];
      if (pu >= r.lo[0] && pu < r.hi[0] && pv >= r.lo[1] && pv < r.hi[1]) {
        inHole = true;
        break;
      }
    }
    if (inHole) continue;
    hit.t = t;
    hit.kind = HitKind::Axis;
    hit.axis = f.axis;
    hit.material = fromInside ? f.inside : f.outside;
  }

  for (const ObjectGroup& g : scene.groups) {
    double tNear, tFar;
    int aNear, aFar;
    if (!slab(g.min, g.max, ray, tNear, tFar, aNear, aFar) || tNear > hit.t || !(tFar > kTMin))
      continue;
    for (std::uint32_t k = g.boxBegin; k < g.boxEnd; ++k)
      intersectBox(scene.boxes[scene.groupBoxes[k]], ray, hit);
    for (std::uint32_t k = g.sphereBegin; k < g.sphereEnd; ++k) {
      const std::uint32_t i = scene.groupSpheres[k];
      intersectSphere(scene.spheres[i], int(i), ray, hit);
    }
  }
  for (int i = 0, n = int(scene.planes.size()); i < n; ++i)
    intersectPlane(scene.planes[i], i, ray, hit);

  if (hit.kind == HitKind::None) return skyRadiance(scene.sky, d);

  // Texture coordinates and the normal facing the ray's origin (surfaces are two-sided).
  const Vec3d p = o + hit.t * d;
  double u, v;
  Vec3d n;
  switch (hit.kind) {
    case HitKind::Axis: {
      u = p[kAxisU[hit.axis]];
      v = p[kAxisV[hit.axis]];
      n = Vec3d(0.0);
      n[hit.axis] = d[hit.axis] > 0 ? -1.0 : 1.0;
      break;
    }
    case HitKind::Sphere: {
      const Sphere& s = scene.spheres[hit.index];
      const Vec3d out = (p - s.center) / s.radius;
      // Longitude and latitude in metres of arc, so texture sizes mean the same as on walls.
      u = s.radius * std::atan2(out.z, out.x);
      v = s.radius * std::atan2(out.y, std::sqrt(out.x * out.x + out.z * out.z));
      n = glm::dot(out, d) > 0 ? -out : out;
      break;
    }
    case HitKind::Plane:
    default: {
      const Plane& pl = scene.planes[hit.index];
      u = glm::dot(p - pl.point, pl.tangentU);
      v = glm::dot(p - pl.point, pl.tangentV);
      n = glm::dot(pl.normal, d) > 0 ? -pl.normal : pl.normal;
      break;
    }
  }
  const Material& m = scene.materials[hit.material];
  const double lambert = std::max(0.0, glm::dot(n, scene.shading.toLight));
  const float shade = float(scene.shading.ambient + scene.shading.directional * lambert);
  return textureColor(m.texture, u, v) * shade + m.emission;
}

const Viewpoint* findViewpoint(const Scene& scene, std::string_view name) {
  for (const Viewpoint& v : scene.viewpoints)
    if (v.name == name) return &v;
  return nullptr;
}

const Room* roomAt(const Scene& scene, const Vec3d& p) {
  for (const Room& r : scene.rooms)
    if (p.x >= r.min.x && p.x <= r.max.x && p.y >= r.min.y && p.y <= r.max.y &&
        p.z >= r.min.z && p.z <= r.max.z)
      return &r;
  return nullptr;
}

// Derived data. Faces: six per room; every opening becomes a hole in each face that lies in
// its wall's plane, so a doorway declared in one room also opens the neighbour's coincident wall.
void Scene::finalize() {
  sky.sunDirection = glm::normalize(sky.sunDirection);
  sky.sunCosRadius = std::cos(degToRad(0.5 * sky.sunDiameterDeg));
  shading.toLight = glm::normalize(shading.toLight);
  for (Plane& p : planes) {
    p.normal = glm::normalize(p.normal);
    // u: +X projected into the plane (-Z for planes facing nearly along X); v = normal x u.
    const Vec3d ref = std::abs(p.normal.x) < 0.9 ? Vec3d(1, 0, 0) : Vec3d(0, 0, -1);
    p.tangentU = glm::normalize(ref - p.normal * glm::dot(ref, p.normal));
    p.tangentV = glm::cross(p.normal, p.tangentU);
    p.axis = -1;
    for (int a = 0; a < 3; ++a)
      if (std::abs(p.normal[a]) == 1.0) p.axis = a;
  }

  // Furniture groups: one per room (objects whose bounding-box centre it holds), then one for
  // everything else. Each group's box is the union of its objects' boxes.
  const int nGroups = int(rooms.size()) + 1;
  auto groupOf = [&](const Vec3d& lo, const Vec3d& hi) {
    const Vec3d c = 0.5 * (lo + hi);
    for (int r = 0; r < int(rooms.size()); ++r)
      if (glm::all(glm::greaterThanEqual(c, rooms[r].min)) &&
          glm::all(glm::lessThanEqual(c, rooms[r].max)))
        return r;
    return nGroups - 1;
  };
  std::vector<std::vector<std::uint32_t>> gb(nGroups), gs(nGroups);
  std::vector<Vec3d> gmin(nGroups, Vec3d(std::numeric_limits<double>::infinity()));
  std::vector<Vec3d> gmax(nGroups, Vec3d(-std::numeric_limits<double>::infinity()));
  auto grow = [&](int g, const Vec3d& lo, const Vec3d& hi) {
    gmin[g] = glm::min(gmin[g], lo);
    gmax[g] = glm::max(gmax[g], hi);
  };
  for (std::uint32_t i = 0; i < boxes.size(); ++i) {
    const int g = groupOf(boxes[i].min, boxes[i].max);
    gb[g].push_back(i);
    grow(g, boxes[i].min, boxes[i].max);
  }
  for (std::uint32_t i = 0; i < spheres.size(); ++i) {
    const Vec3d lo = spheres[i].center - Vec3d(spheres[i].radius);
    const Vec3d hi = spheres[i].center + Vec3d(spheres[i].radius);
    const int g = groupOf(lo, hi);
    gs[g].push_back(i);
    grow(g, lo, hi);
  }
  groups.clear();
  groupBoxes.clear();
  groupSpheres.clear();
  for (int g = 0; g < nGroups; ++g) {
    if (gb[g].empty() && gs[g].empty()) continue;
    ObjectGroup og;
    og.min = gmin[g];
    og.max = gmax[g];
    og.boxBegin = std::uint32_t(groupBoxes.size());
    groupBoxes.insert(groupBoxes.end(), gb[g].begin(), gb[g].end());
    og.boxEnd = std::uint32_t(groupBoxes.size());
    og.sphereBegin = std::uint32_t(groupSpheres.size());
    groupSpheres.insert(groupSpheres.end(), gs[g].begin(), gs[g].end());
    og.sphereEnd = std::uint32_t(groupSpheres.size());
    groups.push_back(og);
  }

  struct WorldHole {
    int axis;
    double coord;
    Rect2 rect;
  };
  std::vector<WorldHole> cuts;
  for (const Room& r : rooms) {
    for (const Opening& op : r.openings) {
      WorldHole w{};
      const bool ns = op.wall == "north" || op.wall == "south";
      w.axis = ns ? 2 : 0;
      w.coord = op.wall == "north" ? r.min.z
                : op.wall == "south" ? r.max.z
                : op.wall == "east"  ? r.max.x
                                     : r.min.x;
      // In-plane axes of x and z faces: (z, y) and (x, y); `center` is along the first.
      w.rect.lo[0] = op.center - 0.5 * op.width;
      w.rect.hi[0] = op.center + 0.5 * op.width;
      w.rect.lo[1] = r.min.y + op.sill;
      w.rect.hi[1] = r.min.y + op.sill + op.height;
      cuts.push_back(w);
    }
  }

  faces.clear();
  holes.clear();
  for (int ri = 0; ri < int(rooms.size()); ++ri) {
    const Room& r = rooms[ri];
    for (int axis = 0; axis < 3; ++axis) {
      for (int side = 0; side < 2; ++side) {
        RoomFace f;
        f.axis = axis;
        f.coord = side == 0 ? r.min[axis] : r.max[axis];
        f.inward = side == 0 ? 1 : -1;
        const int au = kAxisU[axis], av = kAxisV[axis];
        f.lo[0] = r.min[au];
        f.hi[0] = r.max[au];
        f.lo[1] = r.min[av];
        f.hi[1] = r.max[av];
        f.inside = axis != 1 ? r.walls : side == 0 ? r.floor : r.ceiling;
        f.outside = r.exterior;
        f.room = ri;
        f.holeBegin = std::uint32_t(holes.size());
        for (const WorldHole& w : cuts)
          if (w.axis == axis && std::abs(w.coord - f.coord) <= 1e-9) holes.push_back(w.rect);
        f.holeEnd = std::uint32_t(holes.size());
        faces.push_back(f);
      }
    }
  }
}

}  // namespace occ
