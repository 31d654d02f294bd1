// Synthetic scenes: the ground truth no photograph gives (docs/scene-format.md). A scene is a
// small YAML description of rooms (the insides of axis-aligned boxes, with doorways and windows
// cut through their walls), furniture (boxes, spheres, planes), procedural textures, emissive
// lights and a sky with a sun. Its radiance is known exactly in every direction from every point:
// radiance(scene, origin, dir) is that function, and renderMap() samples it through the texels of
// an OCC map like the paper's virtual line camera (Section 3.1.1) sweeping the XZ and XY
// cylinders, so a map's error can always be measured against the exact answer.
//
// Radiance is emission plus the texture's albedo under a fixed, unshadowed shading (ambient plus
// one Lambert term from a fixed direction): no global illumination, deterministic, cheap enough
// to call millions of times per ground-truth frame.
#pragma once

#include "engine/diag/diagnostic.hpp"
#include "engine/geometry/direction.hpp"
#include "engine/geometry/layout.hpp"
#include "engine/maps/env_map.hpp"

#include <glm/glm.hpp>

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace occ {

// All problems of a scene file, as diagnostics like a tour's (engine/diag/diagnostic.hpp); what()
// is every one, a line each, "FILE:LINE:COLUMN: error: message" (1-based).
class SceneError : public std::runtime_error {
 public:
  explicit SceneError(std::vector<Diagnostic> diagnostics);
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }
  // Each diagnostic's str(), in order.
  std::vector<std::string> problems() const;

 private:
  std::vector<Diagnostic> diagnostics_;
};

// Procedural textures over a surface's 2D coordinates (u, v) in metres (docs/scene-format.md
// says which world axes they are on each kind of surface). Fine detail on purpose: mortar and
// grid lines a few millimetres wide alias visibly when a map or a view samples too coarsely.
enum class TextureKind : std::uint8_t { Solid, Checker, Brick, Grid };

struct Texture {
  TextureKind kind = TextureKind::Solid;
  glm::vec3 color{0.7f};   // squares / bricks / background
  glm::vec3 color2{0.1f};  // the other squares / mortar / lines
  double sizeU = 0.25;     // checker square, brick length, grid spacing along u (metres)
  double sizeV = 0.25;     // the same along v (brick height)
  double line = 0.01;      // mortar or grid line width (metres)
  double variation = 0.0;  // per-cell brightness jitter in [0, 1): color * (1 - variation * hash)
};

struct Material {
  std::string name;
  Texture texture;
  glm::vec3 emission{0.0f};  // added unshaded: lights (may be far above half's 65504)
};

// One of a room's six faces: an axis-aligned rectangle at `coord` on `axis`, spanning [lo, hi]
// in the face's in-plane axes (x: (z, y), y: (x, z), z: (x, y)), with rectangular holes (the
// openings of this room and of every room sharing the wall plane).
struct RoomFace {
  int axis = 0;
  double coord = 0;
  double lo[2] = {0, 0}, hi[2] = {0, 0};
  int inward = 1;       // the sign along `axis` of the normal pointing into the room
  int inside = 0;       // material seen from inside the room
  int outside = 0;      // material seen from outside
  std::uint32_t holeBegin = 0, holeEnd = 0;  // into Scene::holes
  int room = 0;
};

struct Rect2 {
  double lo[2], hi[2];
};

struct Opening {
  std::string wall;  // north (-Z), south (+Z), east (+X), west (-X)
  std::string type;  // door or window
  double center = 0, width = 0, sill = 0, height = 0;
};

struct Room {
  std::string id, title;
  Vec3d min{0.0}, max{0.0};
  int floor = 0, ceiling = 0, walls = 0;  // materials seen from inside
  int exterior = 0;                       // material of every face seen from outside
  std::vector<Opening> openings;
};

struct Box {
  Vec3d min{0.0}, max{0.0};
  int material = 0;
};

struct Sphere {
  Vec3d center{0.0};
  double radius = 1;
  int material = 0;
};

struct Plane {
  Vec3d point{0.0}, normal{0, 1, 0};
  Vec3d tangentU{1, 0, 0}, tangentV{0, 0, -1};  // texture axes, orthonormal with the normal
  int material = 0;
  int axis = -1;  // derived: 0..2 when the normal is a coordinate axis (intersected exactly
                  // like a room face, so a ground plane at a floor's height ties it exactly)
};

// Derived acceleration data: furniture grouped by the room holding its centre (the last group:
// everything outside every room), with the group's bounding box, so that a ray skips the
// furniture of rooms it never reaches.
struct ObjectGroup {
  Vec3d min{0.0}, max{0.0};
  std::uint32_t boxBegin = 0, boxEnd = 0;        // into Scene::groupBoxes
  std::uint32_t sphereBegin = 0, sphereEnd = 0;  // into Scene::groupSpheres
};

struct Sky {
  glm::vec3 zenith{0.6f, 0.9f, 2.0f};
  glm::vec3 horizon{1.8f, 2.0f, 2.3f};
  glm::vec3 ground{0.25f, 0.22f, 0.2f};  // below the horizon when nothing else is hit
  Vec3d sunDirection = viewDirection(degToRad(30.0), degToRad(35.0));
  double sunCosRadius = 0;       // cos of the disk's angular radius
  double sunDiameterDeg = 0.53;  // as written in the file
  glm::vec3 sun{1.0e5f};         // the disk's radiance
};

struct Shading {
  double ambient = 0.4;
  double directional = 0.6;
  Vec3d toLight = viewDirection(degToRad(30.0), degToRad(55.0));  // unit, towards the light
};

struct Viewpoint {
  std::string name;   // [a-z0-9_-]+, the map's file name
  std::string title;  // for people
  Vec3d position{0.0};
};

struct Scene {
  std::string file;  // the path it was loaded from (maps record "<file>#<viewpoint>")
  std::string title;
  Sky sky;
  Shading shading;
  std::vector<Material> materials;
  std::vector<Room> rooms;
  std::vector<RoomFace> faces;  // six per room, holes cut
  std::vector<Rect2> holes;
  std::vector<Box> boxes;
  std::vector<Sphere> spheres;
  std::vector<Plane> planes;
  std::vector<Viewpoint> viewpoints;

  std::vector<ObjectGroup> groups;          // derived
  std::vector<std::uint32_t> groupBoxes;    // derived: indices into boxes
  std::vector<std::uint32_t> groupSpheres;  // derived: indices into spheres

  // Derived data (faces, holes, groups, sun radius, plane tangents) from the fields above: loadScene
  // calls it; call it again after building or editing a scene in code.
  void finalize();
};

// Loads and validates a scene file. Throws SceneError listing every problem found (unknown keys
// and names with the nearest known one, as tours suggest them; wrong types, out-of-range values,
// unknown material names, ...); malformed YAML, empty and binary files are problems like any
// other, never a crash.
Scene loadScene(const std::string& path);
// The same from YAML text; `file` names it in messages.
Scene parseScene(const std::string& text, const std::string& file);

// Exact radiance (linear RGB) arriving at `origin` from direction `dir` (any non-zero vector).
// Pure and thread-safe.
glm::vec3 radiance(const Scene& scene, const Vec3d& origin, const Vec3d& dir);

const Viewpoint* findViewpoint(const Scene& scene, std::string_view name);
// The room whose box holds p (the first one, on a shared wall), or null.
const Room* roomAt(const Scene& scene, const Vec3d& p);

// The largest supersampling count accepted; counts must be squares (1, 4, 9, ..., 256).
inline constexpr int kMaxSupersamples = 256;
// True for the counts renderMap accepts: perfect squares in [1, kMaxSupersamples].
bool validSupersamples(int supersamples);

// The map seen from `origin`: one ray per sample through every texel of the layout, the guard
// band included, averaged over a fixed stratified sqrt(n) x sqrt(n) grid on the texel's footprint
// in pixel coordinates (supersamples = 1: exactly the texel centre, Layout::texelDirection).
// Rows in parallel (oneTBB); progress is reported from the calling thread. Pixel type Float when
// any value exceeds half's 65504, else Half. Throws std::invalid_argument on a bad count.
EnvMap renderMap(const Scene& scene, const Vec3d& origin, const Layout& layout, int supersamples,
                 const ProgressFn& progress = {});
// Rows firstRow .. firstRow + rows - 1 of renderMap's image into out (width * 3 floats a row),
// the same values: a map rendered band by band (writeMapInBands) is never whole in memory.
void renderMapRows(const Scene& scene, const Vec3d& origin, const Layout& layout,
                   int supersamples, int firstRow, int rows, float* out,
                   const ProgressFn& progress = {});
// An upper bound of every value radiance() returns (so of every texel renderMap makes): the
// brightest of the sky's colours and its sun, and of each material's brighter texture colour
// under the full shading plus its emission.
double radianceBound(const Scene& scene);
// renderMap's metadata: pixel type Float when peak (the brightest value, or a bound of it)
// exceeds half's 65504, else Half; source "<scene file>#<source>"; created by occ synth.
MapMetadata renderMetadata(const Scene& scene, const std::string& source, float peak);
// renderMap at a viewpoint, with meta.source "<scene file>#<viewpoint name>".
EnvMap renderViewpoint(const Scene& scene, const Viewpoint& viewpoint, const Layout& layout,
                       int supersamples, const ProgressFn& progress = {});

}  // namespace occ
