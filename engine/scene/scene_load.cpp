// The scene file loader (docs/scene-format.md). Reads YAML with yaml-cpp and validates every
// field with the checks every loader shares (engine/diag/yaml_checker.hpp), collecting every
// problem as a Diagnostic "FILE:LINE:COLUMN: error: message" before throwing one SceneError, so
// a user fixes a file in one round rather than one error at a time.
#include "engine/scene/scene.hpp"

#include "engine/diag/format.hpp"
#include "engine/diag/yaml_checker.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

namespace occ {

namespace {

std::string fmt(double x) {
  return formatNumber(x);
}

bool validName(const std::string& s) {
  if (s.empty()) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
}

// The shared checks, with the out-parameter form the loader below reads best with: each returns
// whether the value was good and leaves `out` alone otherwise (the field keeps its default).
class Reader : public YamlChecker {
 public:
  using YamlChecker::number;
  using YamlChecker::numberIn;
  using YamlChecker::oneOf;
  using YamlChecker::string;
  using YamlChecker::YamlChecker;

  void problem(const YAML::Node& n, std::string code, std::string msg) {
    error(markOf(n), std::move(code), std::move(msg));
  }

  // A mapping with only the known keys, each at most once (a problem for any other). False, and
  // a problem, when n is not a mapping.
  bool checkMap(const YAML::Node& n, const std::string& what, const std::vector<std::string>& keys) {
    if (!expectMap(n, what)) return false;
    (void)entries(n, keys, what);
    return true;
  }

  bool number(const YAML::Node& n, const std::string& what, double& out) {
    const auto v = number(n, what);
    if (v) out = *v;
    return bool(v);
  }

  bool numberIn(const YAML::Node& n, const std::string& what, double lo, double hi, double& out,
                bool openLo = false) {
    const auto v = numberIn(n, what, lo, hi, openLo);
    if (v) out = *v;
    return bool(v);
  }

  // [x, y, z], each component within [-limit, limit].
  bool vec3(const YAML::Node& n, const std::string& what, Vec3d& out, double limit = 1e6) {
    if (!n.IsSequence() || n.size() != 3) {
      problem(n, "type", what + ": expected a list of three numbers [x, y, z], got " + shapeOf(n));
      return false;
    }
    Vec3d v;
    bool ok = true;
    for (int i = 0; i < 3; ++i)
      ok = numberIn(n[i], what + "[" + std::to_string(i) + "]", -limit, limit, v[i]) && ok;
    if (ok) out = v;
    return ok;
  }

  // A colour: one number (grey) or [r, g, b], each in [0, hi].
  bool color(const YAML::Node& n, const std::string& what, double hi, glm::vec3& out) {
    if (n.IsScalar()) {
      double x;
      if (!numberIn(n, what, 0, hi, x)) return false;
      out = glm::vec3(float(x));
      return true;
    }
    if (!n.IsSequence() || n.size() != 3) {
      problem(n, "type", what + ": expected a number or a list [r, g, b], got " + shapeOf(n));
      return false;
    }
    glm::vec3 c;
    bool ok = true;
    for (int i = 0; i < 3; ++i) {
      double x = 0;
      ok = numberIn(n[i], what + "[" + std::to_string(i) + "]", 0, hi, x) && ok;
      c[i] = float(x);
    }
    if (ok) out = c;
    return ok;
  }

  bool string(const YAML::Node& n, const std::string& what, std::string& out) {
    const auto v = string(n, what);
    if (v) out = *v;
    return bool(v);
  }

  bool oneOf(const YAML::Node& n, const std::string& what, const std::string& noun,
             const std::vector<std::string>& options, std::string& out) {
    const auto v = oneOf(n, what, noun, options);
    if (v) out = *v;
    return bool(v);
  }

  void missing(const YAML::Node& map, const std::string& what, const std::string& key) {
    YamlChecker::missing(markOf(map), what, key);
  }

  // "a list of 2" for a list, else describe().
  static std::string shapeOf(const YAML::Node& n) {
    return n.IsSequence() ? "a list of " + std::to_string(n.size()) : describe(n);
  }
};

struct Loader {
  Reader& rd;
  Scene& scene;
  std::map<std::string, int> materialIndex;

  // A material reference: an index, or 0 (the default) with a problem.
  int material(const YAML::Node& n, const std::string& what) {
    std::string name;
    if (!rd.string(n, what, name)) return 0;
    auto it = materialIndex.find(name);
    if (it != materialIndex.end()) return it->second;
    std::vector<std::string> names;
    for (const auto& [k, v] : materialIndex) names.push_back(k);
    rd.problem(n, "unknown-material",
               what + ": unknown material '" + name + "'" + didYouMean(name, names));
    return 0;
  }

  void sky(const YAML::Node& n) {
    if (!rd.checkMap(n, "sky", {"zenith", "horizon", "ground", "sun"})) return;
    if (n["zenith"]) rd.color(n["zenith"], "sky zenith", 1e6, scene.sky.zenith);
    if (n["horizon"]) rd.color(n["horizon"], "sky horizon", 1e6, scene.sky.horizon);
    if (n["ground"]) rd.color(n["ground"], "sky ground", 1e6, scene.sky.ground);
    if (const YAML::Node s = n["sun"]) {
      if (!rd.checkMap(s, "sun", {"yaw", "pitch", "diameter", "radiance"})) return;
      double yaw = 30, pitch = 35;
      if (s["yaw"]) rd.numberIn(s["yaw"], "sun yaw (degrees)", -360, 360, yaw);
      if (s["pitch"]) rd.numberIn(s["pitch"], "sun pitch (degrees)", -90, 90, pitch);
      scene.sky.sunDirection = viewDirection(degToRad(yaw), degToRad(pitch));
      if (s["diameter"])
        rd.numberIn(s["diameter"], "sun diameter (degrees)", 0, 45, scene.sky.sunDiameterDeg, true);
      if (s["radiance"]) rd.color(s["radiance"], "sun radiance", 1e7, scene.sky.sun);
    }
  }

  void shading(const YAML::Node& n) {
    if (!rd.checkMap(n, "shading", {"ambient", "directional", "yaw", "pitch"})) return;
    if (n["ambient"]) rd.numberIn(n["ambient"], "shading ambient", 0, 10, scene.shading.ambient);
    if (n["directional"])
      rd.numberIn(n["directional"], "shading directional", 0, 10, scene.shading.directional);
    double yaw = 30, pitch = 55;
    if (n["yaw"]) rd.numberIn(n["yaw"], "shading yaw (degrees)", -360, 360, yaw);
    if (n["pitch"]) rd.numberIn(n["pitch"], "shading pitch (degrees)", -90, 90, pitch);
    scene.shading.toLight = viewDirection(degToRad(yaw), degToRad(pitch));
  }

  void materials(const YAML::Node& n) {
    if (!rd.expectMap(n, "materials")) return;
    for (auto it = n.begin(); it != n.end(); ++it) {
      std::string name;
      if (!rd.string(it->first, "material name", name)) continue;
      if (!validName(name)) {
        rd.problem(it->first, "name",
                   "material name '" + name + "' must be lower-case letters, digits, '_' or '-'");
        continue;
      }
      const std::string what = "material '" + name + "'";
      if (materialIndex.count(name) && name != "default") {
        rd.problem(it->first, "duplicate", "duplicate " + what);
        continue;
      }
      Material m;
      m.name = name;
      material(it->second, what, m);
      if (name == "default") {
        scene.materials[0] = m;
      } else {
        materialIndex[name] = int(scene.materials.size());
        scene.materials.push_back(m);
      }
    }
  }

  void material(const YAML::Node& n, const std::string& what, Material& m) {
    if (!rd.checkMap(n, what,
                     {"texture", "color", "color2", "size", "line", "variation", "emission"}))
      return;
    Texture& t = m.texture;
    std::string kind = "solid";
    if (n["texture"])
      rd.oneOf(n["texture"], what + " texture", "texture", {"solid", "checker", "brick", "grid"},
               kind);
    t.kind = kind == "checker" ? TextureKind::Checker
             : kind == "brick" ? TextureKind::Brick
             : kind == "grid"  ? TextureKind::Grid
                               : TextureKind::Solid;
    // Defaults per kind: real brick is 240 x 75 mm with 10 mm joints; grid lines 5 mm.
    if (t.kind == TextureKind::Brick) t.sizeU = 0.24, t.sizeV = 0.075, t.line = 0.01;
    if (t.kind == TextureKind::Grid) t.sizeU = t.sizeV = 0.1, t.line = 0.005;
    if (n["emission"]) {
      rd.color(n["emission"], what + " emission", 1e7, m.emission);
      t.color = glm::vec3(0.0f);  // a light is its emission unless it also has a colour
    }
    if (n["color"]) rd.color(n["color"], what + " color (an albedo)", 1, t.color);
    if (n["color2"]) rd.color(n["color2"], what + " color2 (an albedo)", 1, t.color2);
    if (const YAML::Node s = n["size"]) {
      if (s.IsSequence() && s.size() == 2) {
        rd.numberIn(s[0], what + " size along u (metres)", 0, 100, t.sizeU, true);
        rd.numberIn(s[1], what + " size along v (metres)", 0, 100, t.sizeV, true);
      } else if (s.IsScalar()) {
        if (rd.numberIn(s, what + " size (metres)", 0, 100, t.sizeU, true)) t.sizeV = t.sizeU;
      } else {
        rd.problem(s, "type",
                   what + " size: expected a number or a list [u, v], got " + Reader::shapeOf(s));
      }
    }
    if (const YAML::Node l = n["line"]) {
      double line;
      if (rd.numberIn(l, what + " line (metres)", 0, 100, line)) {
        if (line >= std::min(t.sizeU, t.sizeV))
          rd.problem(l, "range",
                     what + " line: " + fmt(line) + " must be narrower than the size " +
                         fmt(std::min(t.sizeU, t.sizeV)));
        else
          t.line = line;
      }
    }
    if (n["variation"]) rd.numberIn(n["variation"], what + " variation", 0, 1, t.variation);
  }

  void rooms(const YAML::Node& n) {
    if (!n.IsSequence()) {
      rd.problem(n, "type", "rooms: expected a list, got " + Reader::describe(n));
      return;
    }
    for (const YAML::Node& r : n) room(r);
  }

  void room(const YAML::Node& n) {
    // Name the room in every message about it, also those about its unknown keys.
    std::string what = "a room";
    if (n.IsMap() && n["id"] && n["id"].IsScalar()) what = "room '" + n["id"].Scalar() + "'";
    if (!rd.checkMap(n, what, {"id", "title", "min", "max", "floor", "ceiling", "walls",
                               "exterior", "openings"}))
      return;
    Room r;
    if (!n["id"]) {
      rd.missing(n, what, "id");
    } else if (rd.string(n["id"], "room id", r.id)) {
      if (!validName(r.id))
        rd.problem(n["id"], "name",
                   "room id '" + r.id + "' must be lower-case letters, digits, '_' or '-'");
      for (const Room& o : scene.rooms)
        if (o.id == r.id) rd.problem(n["id"], "duplicate", "duplicate room id '" + r.id + "'");
      what = "room '" + r.id + "'";
    }
    r.title = r.id;
    if (n["title"]) rd.string(n["title"], what + " title", r.title);
    bool boxOk = true;
    for (const char* k : {"min", "max"}) {
      if (!n[k]) {
        rd.missing(n, what, k);
        boxOk = false;
      } else {
        boxOk = rd.vec3(n[k], what + " " + k, k[1] == 'i' ? r.min : r.max) && boxOk;
      }
    }
    if (boxOk) {
      for (int a = 0; a < 3; ++a) {
        if (!(r.max[a] - r.min[a] >= 0.01)) {
          rd.problem(n["max"], "range",
                     what + " max must exceed min by at least 0.01 m along " +
                         std::string(1, "xyz"[a]) + " (" + fmt(r.min[a]) + " .. " + fmt(r.max[a]) +
                         ")");
          boxOk = false;
        }
      }
    }
    r.walls = n["walls"] ? material(n["walls"], what + " walls") : 0;
    r.floor = n["floor"] ? material(n["floor"], what + " floor") : r.walls;
    r.ceiling = n["ceiling"] ? material(n["ceiling"], what + " ceiling") : r.walls;
    r.exterior = n["exterior"] ? material(n["exterior"], what + " exterior") : r.walls;
    if (const YAML::Node ops = n["openings"]) {
      if (!ops.IsSequence()) {
        rd.problem(ops, "type", what + " openings: expected a list, got " + Reader::describe(ops));
      } else {
        for (const YAML::Node& o : ops) opening(o, what, r, boxOk);
      }
    }
    scene.rooms.push_back(std::move(r));
  }

  void opening(const YAML::Node& n, const std::string& roomWhat, Room& r, bool boxOk) {
    const std::string what = "an opening of " + roomWhat;
    if (!rd.checkMap(n, what, {"wall", "type", "center", "width", "sill", "height"})) return;
    Opening op;
    bool ok = true;
    if (!n["wall"])
      rd.missing(n, what, "wall"), ok = false;
    else
      ok = rd.oneOf(n["wall"], what + " wall", "wall", {"north", "south", "east", "west"},
                    op.wall) &&
           ok;
    op.type = "door";
    if (n["type"])
      ok = rd.oneOf(n["type"], what + " type", "opening type", {"door", "window"}, op.type) && ok;
    const double roomH = boxOk ? r.max.y - r.min.y : 1e6;
    op.sill = op.type == "door" ? 0.0 : 0.9;
    op.height = op.type == "door" ? std::min(2.1, roomH) : std::min(1.2, std::max(0.0, roomH - 0.9));
    for (const char* k : {"center", "width"})
      if (!n[k]) rd.missing(n, what, k), ok = false;
    if (n["center"]) ok = rd.number(n["center"], what + " center", op.center) && ok;
    if (n["width"]) ok = rd.numberIn(n["width"], what + " width", 0, 1e6, op.width, true) && ok;
    if (n["sill"]) ok = rd.numberIn(n["sill"], what + " sill", 0, 1e6, op.sill) && ok;
    if (n["height"]) ok = rd.numberIn(n["height"], what + " height", 0, 1e6, op.height, true) && ok;
    if (!ok || !boxOk) return;
    // The opening must lie inside its wall: `center` runs along x on north/south walls, z on
    // east/west walls.
    const bool ns = op.wall == "north" || op.wall == "south";
    const int a = ns ? 0 : 2;
    const double lo = op.center - 0.5 * op.width, hi = op.center + 0.5 * op.width;
    if (lo < r.min[a] - 1e-9 || hi > r.max[a] + 1e-9) {
      rd.problem(n["center"], "range",
                 what + " spans " + std::string(1, "xyz"[a]) + " " + fmt(lo) + " .. " + fmt(hi) +
                     ", outside its " + op.wall + " wall (" + fmt(r.min[a]) + " .. " +
                     fmt(r.max[a]) + ")");
      return;
    }
    if (op.sill + op.height > roomH + 1e-9) {
      rd.problem(n, "range",
                 what + " reaches " + fmt(op.sill + op.height) + " m above the floor, above the " +
                     "room's height " + fmt(roomH) + " m");
      return;
    }
    r.openings.push_back(op);
  }

  void objects(const YAML::Node& n) {
    if (!n.IsSequence()) {
      rd.problem(n, "type", "objects: expected a list, got " + Reader::describe(n));
      return;
    }
    for (const YAML::Node& o : n) object(o);
  }

  void object(const YAML::Node& n) {
    if (!rd.expectMap(n, "an object")) return;
    std::string type;
    if (!n["type"]) {
      rd.missing(n, "an object (a box, sphere or plane)", "type");
      return;
    }
    if (!rd.oneOf(n["type"], "an object's type", "object type", {"box", "sphere", "plane"}, type))
      return;
    const std::string what = "a " + type;
    if (type == "box") {
      if (!rd.checkMap(n, what, {"type", "min", "max", "material"})) return;
      Box b;
      bool ok = true;
      for (const char* k : {"min", "max"}) {
        if (!n[k])
          rd.missing(n, what, k), ok = false;
        else
          ok = rd.vec3(n[k], what + " " + k, k[1] == 'i' ? b.min : b.max) && ok;
      }
      if (ok)
        for (int a = 0; a < 3; ++a)
          if (!(b.max[a] > b.min[a])) {
            rd.problem(n["max"], "range",
                       what + " max must exceed min along " + std::string(1, "xyz"[a]));
            ok = false;
            break;
          }
      b.material = n["material"] ? material(n["material"], what + " material") : 0;
      if (ok) scene.boxes.push_back(b);
    } else if (type == "sphere") {
      if (!rd.checkMap(n, what, {"type", "center", "radius", "material"})) return;
      Sphere s;
      bool ok = true;
      if (!n["center"]) rd.missing(n, what, "center"), ok = false;
      else ok = rd.vec3(n["center"], what + " center", s.center) && ok;
      if (!n["radius"]) rd.missing(n, what, "radius"), ok = false;
      else ok = rd.numberIn(n["radius"], what + " radius", 0, 1e5, s.radius, true) && ok;
      s.material = n["material"] ? material(n["material"], what + " material") : 0;
      if (ok) scene.spheres.push_back(s);
    } else {
      if (!rd.checkMap(n, what, {"type", "point", "normal", "material"})) return;
      Plane p;
      bool ok = true;
      if (n["point"]) ok = rd.vec3(n["point"], what + " point", p.point) && ok;
      if (n["normal"]) {
        if (rd.vec3(n["normal"], what + " normal", p.normal)) {
          if (!(glm::dot(p.normal, p.normal) > 1e-12))
            rd.problem(n["normal"], "range", what + " normal must not be zero"), ok = false;
        } else {
          ok = false;
        }
      }
      p.material = n["material"] ? material(n["material"], what + " material") : 0;
      if (ok) scene.planes.push_back(p);
    }
  }

  void viewpoints(const YAML::Node& n) {
    if (!n.IsSequence()) {
      rd.problem(n, "type", "viewpoints: expected a list, got " + Reader::describe(n));
      return;
    }
    for (const YAML::Node& v : n) {
      std::string what = "a viewpoint";
      if (v.IsMap() && v["name"] && v["name"].IsScalar())
        what = "viewpoint '" + v["name"].Scalar() + "'";
      if (!rd.checkMap(v, what, {"name", "title", "position"})) continue;
      Viewpoint vp;
      bool ok = true;
      if (!v["name"]) {
        rd.missing(v, what, "name");
        ok = false;
      } else if (rd.string(v["name"], "viewpoint name", vp.name)) {
        what = "viewpoint '" + vp.name + "'";
        if (!validName(vp.name)) {
          rd.problem(v["name"], "name",
                     "viewpoint name '" + vp.name +
                         "' must be lower-case letters, digits, '_' or '-' (it names a file)");
          ok = false;
        }
        if (findViewpoint(scene, vp.name)) {
          rd.problem(v["name"], "duplicate", "duplicate viewpoint name '" + vp.name + "'");
          ok = false;
        }
      } else {
        ok = false;
      }
      vp.title = vp.name;
      if (v["title"]) rd.string(v["title"], what + " title", vp.title);
      if (!v["position"]) rd.missing(v, what, "position"), ok = false;
      else ok = rd.vec3(v["position"], what + " position", vp.position) && ok;
      if (ok) scene.viewpoints.push_back(vp);
    }
  }
};

}  // namespace

SceneError::SceneError(std::vector<Diagnostic> diagnostics)
    : std::runtime_error(joinDiagnostics(diagnostics)), diagnostics_(std::move(diagnostics)) {}

std::vector<std::string> SceneError::problems() const {
  std::vector<std::string> out;
  for (const Diagnostic& d : diagnostics_) out.push_back(d.str());
  return out;
}

Scene parseScene(const std::string& text, const std::string& file) {
  Reader rd(file);
  const std::optional<YAML::Node> parsed = rd.parse(text);
  if (!parsed) throw SceneError(std::move(rd.diags));
  const YAML::Node& root = *parsed;
  if (!root || root.IsNull()) {
    rd.error({1, 1}, "empty",
             "empty scene file: expected a mapping with rooms, objects, viewpoints, ...");
    throw SceneError(std::move(rd.diags));
  }

  Scene scene;
  scene.file = file;
  Material def;
  def.name = "default";
  scene.materials.push_back(def);
  Loader ld{rd, scene, {{"default", 0}}};

  try {
    if (rd.checkMap(root, "the scene",
                    {"title", "sky", "shading", "materials", "rooms", "objects", "viewpoints"})) {
      if (root["title"]) rd.string(root["title"], "title", scene.title);
      if (root["sky"]) ld.sky(root["sky"]);
      if (root["shading"]) ld.shading(root["shading"]);
      // Materials first whatever the order in the file: rooms and objects refer to them.
      if (root["materials"]) ld.materials(root["materials"]);
      if (root["rooms"]) ld.rooms(root["rooms"]);
      if (root["objects"]) ld.objects(root["objects"]);
      if (root["viewpoints"]) ld.viewpoints(root["viewpoints"]);
    }
  } catch (const YAML::Exception& e) {
    // Defensive: yaml-cpp reports misuse as exceptions; never let one escape as a crash.
    rd.error(YamlChecker::markOf(e.mark), "yaml", e.msg);
  }
  if (!rd.diags.empty()) throw SceneError(std::move(rd.diags));
  scene.finalize();
  return scene;
}

Scene loadScene(const std::string& path) {
  std::vector<Diagnostic> diags;
  const std::optional<std::string> text = readYamlFile(path, "scene", diags);
  if (!text) throw SceneError(std::move(diags));
  return parseScene(*text, path);
}

}  // namespace occ
