// The scene file loader (docs/scene-format.md). Reads YAML with yaml-cpp and validates every
// field, collecting every problem as "FILE:LINE:COLUMN: message" before throwing one SceneError,
// so a user fixes a file in one round rather than one error at a time.
#include "engine/scene/scene.hpp"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <map>
#include <sstream>

namespace occ {

namespace {

std::string joinLines(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) {
    if (!s.empty()) s += '\n';
    s += l;
  }
  return s;
}

std::size_t editDistance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// "did you mean 'x'?" for a close name, else the list of known names.
std::string suggest(std::string_view got, const std::vector<std::string>& known) {
  std::string best;
  std::size_t bestD = std::string::npos;
  for (const auto& k : known) {
    const std::size_t d = editDistance(got, k);
    if (d < bestD) bestD = d, best = k;
  }
  if (!best.empty() && bestD <= std::max<std::size_t>(2, got.size() / 3))
    return "did you mean '" + best + "'?";
  std::string list;
  for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
  return list.empty() ? std::string("none are defined") : "known: " + list;
}

std::string fmt(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

bool validName(const std::string& s) {
  if (s.empty()) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
}

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  std::vector<std::string> problems;

  void problem(const YAML::Mark& m, const std::string& msg) {
    if (m.line < 0)
      problems.push_back(file_ + ": " + msg);
    else
      problems.push_back(file_ + ":" + std::to_string(m.line + 1) + ":" +
                         std::to_string(m.column + 1) + ": " + msg);
  }
  void problem(const YAML::Node& n, const std::string& msg) { problem(n.Mark(), msg); }

  // A map with only the known keys (each at most once). False (and a problem) if not a map.
  bool checkMap(const YAML::Node& n, const std::string& what, const std::vector<std::string>& keys) {
    if (!n.IsMap()) {
      problem(n, what + " must be a map of keys, not " + kindName(n));
      return false;
    }
    std::vector<std::string> seen;
    for (auto it = n.begin(); it != n.end(); ++it) {
      if (!it->first.IsScalar()) {
        problem(it->first, "keys of " + what + " must be names");
        continue;
      }
      const std::string k = it->first.Scalar();
      if (std::find(keys.begin(), keys.end(), k) == keys.end())
        problem(it->first, "unknown key '" + k + "' in " + what + ": " + suggest(k, keys));
      else if (std::find(seen.begin(), seen.end(), k) != seen.end())
        problem(it->first, "duplicate key '" + k + "' in " + what);
      seen.push_back(k);
    }
    return true;
  }

  static std::string kindName(const YAML::Node& n) {
    switch (n.Type()) {
      case YAML::NodeType::Null:
        return "empty";
      case YAML::NodeType::Scalar: {
        // A message quotes at most a line's worth of a (maybe 10 MB) scalar.
        const std::string& s = n.Scalar();
        return "'" + (s.size() > 40 ? s.substr(0, 37) + "..." : s) + "'";
      }
      case YAML::NodeType::Sequence:
        return "a list";
      case YAML::NodeType::Map:
        return "a map";
      default:
        return "undefined";
    }
  }

  bool number(const YAML::Node& n, const std::string& what, double& out) {
    double x;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, x)) {
      problem(n, what + " must be a number, not " + kindName(n));
      return false;
    }
    if (!std::isfinite(x)) {
      problem(n, what + " must be finite, not " + n.Scalar());
      return false;
    }
    out = x;
    return true;
  }

  bool numberIn(const YAML::Node& n, const std::string& what, double lo, double hi, double& out,
                bool openLo = false) {
    double x;
    if (!number(n, what, x)) return false;
    if (x < lo || x > hi || (openLo && x == lo)) {
      problem(n, what + " must be in " + (openLo ? "(" : "[") + fmt(lo) + ", " + fmt(hi) +
                     "], not " + fmt(x));
      return false;
    }
    out = x;
    return true;
  }

  bool vec3(const YAML::Node& n, const std::string& what, Vec3d& out, double limit = 1e6) {
    if (!n.IsSequence() || n.size() != 3) {
      problem(n, what + " must be a list of three numbers [x, y, z], not " + kindName(n));
      return false;
    }
    Vec3d v;
    bool ok = true;
    for (int i = 0; i < 3; ++i) ok = numberIn(n[i], what + " component", -limit, limit, v[i]) && ok;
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
      problem(n, what + " must be a number or a list [r, g, b], not " + kindName(n));
      return false;
    }
    glm::vec3 c;
    bool ok = true;
    for (int i = 0; i < 3; ++i) {
      double x = 0;
      ok = numberIn(n[i], what + " component", 0, hi, x) && ok;
      c[i] = float(x);
    }
    if (ok) out = c;
    return ok;
  }

  bool string(const YAML::Node& n, const std::string& what, std::string& out) {
    if (!n.IsScalar()) {
      problem(n, what + " must be a string, not " + kindName(n));
      return false;
    }
    out = n.Scalar();
    return true;
  }

  bool oneOf(const YAML::Node& n, const std::string& what, const std::vector<std::string>& options,
             std::string& out) {
    std::string s;
    if (!string(n, what, s)) return false;
    if (std::find(options.begin(), options.end(), s) == options.end()) {
      problem(n, what + " '" + s + "' is not one of the choices: " + suggest(s, options));
      return false;
    }
    out = s;
    return true;
  }

  void missing(const YAML::Node& map, const std::string& what, const std::string& key) {
    problem(map, what + " needs '" + key + "'");
  }

 private:
  std::string file_;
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
    rd.problem(n, what + " names unknown material '" + name + "': " + suggest(name, names));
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
    if (!n.IsMap()) {
      rd.problem(n, "materials must be a map from names to materials, not " + Reader::kindName(n));
      return;
    }
    for (auto it = n.begin(); it != n.end(); ++it) {
      std::string name;
      if (!rd.string(it->first, "material name", name)) continue;
      if (!validName(name)) {
        rd.problem(it->first, "material name '" + name + "' must be lower-case letters, digits, '_' or '-'");
        continue;
      }
      const std::string what = "material '" + name + "'";
      if (materialIndex.count(name) && name != "default") {
        rd.problem(it->first, "duplicate " + what);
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
    if (n["texture"]) rd.oneOf(n["texture"], what + " texture", {"solid", "checker", "brick", "grid"}, kind);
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
        rd.problem(s, what + " size must be a number or a list [u, v] of two, not " +
                          Reader::kindName(s));
      }
    }
    if (const YAML::Node l = n["line"]) {
      double line;
      if (rd.numberIn(l, what + " line (metres)", 0, 100, line)) {
        if (line >= std::min(t.sizeU, t.sizeV))
          rd.problem(l, what + " line " + fmt(line) + " must be narrower than its size " +
                            fmt(std::min(t.sizeU, t.sizeV)));
        else
          t.line = line;
      }
    }
    if (n["variation"]) rd.numberIn(n["variation"], what + " variation", 0, 1, t.variation);
  }

  void rooms(const YAML::Node& n) {
    if (!n.IsSequence()) {
      rd.problem(n, "rooms must be a list, not " + Reader::kindName(n));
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
        rd.problem(n["id"], "room id '" + r.id + "' must be lower-case letters, digits, '_' or '-'");
      for (const Room& o : scene.rooms)
        if (o.id == r.id) rd.problem(n["id"], "duplicate room id '" + r.id + "'");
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
          rd.problem(n["max"], what + " max must exceed min by at least 0.01 m along " +
                                   std::string(1, "xyz"[a]) + " (" + fmt(r.min[a]) + " .. " +
                                   fmt(r.max[a]) + ")");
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
        rd.problem(ops, what + " openings must be a list, not " + Reader::kindName(ops));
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
      ok = rd.oneOf(n["wall"], "opening wall", {"north", "south", "east", "west"}, op.wall) && ok;
    op.type = "door";
    if (n["type"]) ok = rd.oneOf(n["type"], "opening type", {"door", "window"}, op.type) && ok;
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
      rd.problem(n["center"], what + " spans " + std::string(1, "xyz"[a]) + " " + fmt(lo) + " .. " +
                                  fmt(hi) + ", outside its " + op.wall + " wall (" + fmt(r.min[a]) +
                                  " .. " + fmt(r.max[a]) + ")");
      return;
    }
    if (op.sill + op.height > roomH + 1e-9) {
      rd.problem(n, what + " reaches " + fmt(op.sill + op.height) + " m above the floor, above the " +
                        "room's height " + fmt(roomH) + " m");
      return;
    }
    r.openings.push_back(op);
  }

  void objects(const YAML::Node& n) {
    if (!n.IsSequence()) {
      rd.problem(n, "objects must be a list, not " + Reader::kindName(n));
      return;
    }
    for (const YAML::Node& o : n) object(o);
  }

  void object(const YAML::Node& n) {
    if (!n.IsMap()) {
      rd.problem(n, "an object must be a map of keys, not " + Reader::kindName(n));
      return;
    }
    std::string type;
    if (!n["type"]) {
      rd.missing(n, "an object", "type (box, sphere or plane)");
      return;
    }
    if (!rd.oneOf(n["type"], "object type", {"box", "sphere", "plane"}, type)) return;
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
            rd.problem(n["max"], what + " max must exceed min along " + std::string(1, "xyz"[a]));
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
            rd.problem(n["normal"], what + " normal must not be zero"), ok = false;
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
      rd.problem(n, "viewpoints must be a list, not " + Reader::kindName(n));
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
          rd.problem(v["name"], "viewpoint name '" + vp.name +
                                    "' must be lower-case letters, digits, '_' or '-' (it names a file)");
          ok = false;
        }
        if (findViewpoint(scene, vp.name)) {
          rd.problem(v["name"], "duplicate viewpoint name '" + vp.name + "'");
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

SceneError::SceneError(std::vector<std::string> problems)
    : std::runtime_error(joinLines(problems)), problems_(std::move(problems)) {}

Scene parseScene(const std::string& text, const std::string& file) {
  Reader rd(file);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    // yaml-cpp 0.7 stops runaway nesting with DeepRecursion but gives it the message "bad file".
    const bool deep = dynamic_cast<const YAML::DeepRecursion*>(&e) != nullptr;
    rd.problem(e.mark, deep ? std::string("malformed YAML: nested too deeply") : "malformed YAML: " + e.msg);
    throw SceneError(rd.problems);
  }
  if (!root || root.IsNull()) {
    rd.problem(YAML::Mark(), "empty scene file: expected a map with rooms, objects, viewpoints, ...");
    throw SceneError(rd.problems);
  }

  Scene scene;
  scene.file = file;
  Material def;
  def.name = "default";
  scene.materials.push_back(def);
  Loader ld{rd, scene, {{"default", 0}}};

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
  if (!rd.problems.empty()) throw SceneError(rd.problems);
  scene.finalize();
  return scene;
}

Scene loadScene(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw SceneError({path + ": is a directory, not a scene file"});
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError({path + ": cannot open scene file"});
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw SceneError({path + ": cannot read scene file"});
  return parseScene(ss.str(), path);
}

}  // namespace occ
