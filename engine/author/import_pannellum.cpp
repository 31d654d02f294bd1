// Pannellum's JSON config (its doc/json-config-parameters.md) into occ's terms. Pannellum merges
// a scene's settings from its own defaults, then the `default` block, then the scene, then the
// config's top level (pannellum.js, mergeConfig): the same order here. Its angles are degrees,
// yaw to the right, pitch up and hfov horizontal, as occ's; its view limits bound the view's
// edge where occ's bound its centre (converted at the scene's initial fov); a scene link arrives
// at the target's own view unless targetYaw/Pitch/Hfov say otherwise.
#include "engine/author/import.hpp"
#include "engine/author/import_util.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

namespace fs = std::filesystem;

namespace occ {

namespace {

using Config = std::map<std::string, Json>;  // a scene's settings, each from where it was given

// The keys occ carries over (read where they are used below).
const std::set<std::string> kCarried = {"type",
                                        "title",
                                        "basePath",
                                        "panorama",
                                        "cubeMap",
                                        "multiRes",
                                        "yaw",
                                        "pitch",
                                        "hfov",
                                        "minYaw",
                                        "maxYaw",
                                        "minPitch",
                                        "maxPitch",
                                        "minHfov",
                                        "maxHfov",
                                        "northOffset",
                                        "haov",
                                        "vaov",
                                        "vOffset",
                                        "horizonPitch",
                                        "horizonRoll",
                                        "hotSpots",
                                        "sceneFadeDuration",
                                        "autoRotate",
                                        "autoRotateInactivityDelay",
                                        "firstScene",
                                        "backgroundColor",
                                        "dynamic"};

// Pannellum's other documented keys, each with why it is not carried over.
const std::map<std::string, std::string> kNotCarried = {
    {"author", "occ shows no author"},
    {"authorURL", "occ shows no author"},
    {"strings", "occ's viewer has its own texts"},
    {"autoLoad", "occ loads at once"},
    {"autoRotateStopDelay", "occ's autorotate does not stop by itself"},
    {"orientationOnByDefault", "no device orientation in occ's viewer"},
    {"showZoomCtrl", "a control of Pannellum's page"},
    {"keyboardZoom", "a control of Pannellum's page"},
    {"mouseZoom", "a control of Pannellum's page"},
    {"doubleClickZoom", "a control of Pannellum's page"},
    {"draggable", "a control of Pannellum's page"},
    {"dragConfirm", "a control of Pannellum's page"},
    {"friction", "a control of Pannellum's page"},
    {"disableKeyboardCtrl", "a control of Pannellum's page"},
    {"showFullscreenCtrl", "a control of Pannellum's page"},
    {"showControls", "a control of Pannellum's page"},
    {"touchPanSpeedCoeffFactor", "a control of Pannellum's page"},
    {"capturedKeyNumbers", "a control of Pannellum's page"},
    {"multiResMinHfov", "occ's fov limits are the tour's"},
    {"compass", "occ's viewer draws its compass from each node's north (northOffset is carried)"},
    {"preview", "occ shows no preview"},
    {"previewTitle", "occ shows no preview"},
    {"previewAuthor", "occ shows no preview"},
    {"animationTimingFunction", "an API function"},
    {"escapeHTML", "occ shows text, not HTML"},
    {"targetBlank", "a setting of Pannellum's page"},
    {"crossOrigin", "occ reads local files"},
    {"hotSpotDebug", "occ view --edit shows the yaw and pitch under the cursor"},
    {"avoidShowingBackground", "the view limits are carried, this refinement of them is not"},
    {"ignoreGPanoXMP", "occ does not read Photo Sphere metadata here"},
    {"dynamicUpdate", "no video in occ"},
    {"roll", "occ's views have no roll"},
    {"hfovStep", "a control of Pannellum's page"}};

// Every key of one object of the config (the default block, a scene, the top level) that occ
// does not carry over, as a warning.
void warnUncarried(const Json& obj, const std::set<std::string>& alsoKnown) {
  std::vector<std::string> known(kCarried.begin(), kCarried.end());
  for (const auto& [k, why] : kNotCarried) known.push_back(k);
  for (const auto& [key, value] : obj.members()) {
    if (kCarried.count(key) || alsoKnown.count(key)) continue;
    if (auto it = kNotCarried.find(key); it != kNotCarried.end()) {
      if (key == "roll" && value.isNumber() && value.number() == 0.0) continue;
      value.warn("not carried over (" + it->second + ")");
      continue;
    }
    const std::string near = nearestWord(key, known);
    value.warn("not a key of Pannellum's config; ignored" +
                   (near.empty() ? "" : " (did you mean '" + near + "'?)"),
               "unknown-key");
  }
}

Config merge(const Json& def, const Json& scene, const Json& top) {
  Config c;
  for (const Json* layer : {&def, &scene, &top})
    for (const auto& [k, v] : layer->members())
      if (layer != &top || (k != "default" && k != "scenes")) c[k] = v;
  return c;
}

const Json* find(const Config& c, const std::string& key) {
  auto it = c.find(key);
  return it == c.end() ? nullptr : &it->second;
}

double numberOr(const Config& c, const std::string& key, double fallback) {
  const Json* v = find(c, key);
  return v && !v->isNull() ? v->number() : fallback;
}

std::vector<std::string> keysOf(const Config& c) {
  std::vector<std::string> k;
  for (const auto& [key, v] : c) k.push_back(key);
  return k;
}

// autoRotate (degrees a second, positive turning left: pannellum.js moves the yaw by minus it)
// and autoRotateInactivityDelay (ms; without it Pannellum never resumes after an interaction).
std::optional<Autorotate> pannellumAutorotate(const Config& c) {
  const Json* a = find(c, "autoRotate");
  if (!a || a->isNull() || (a->isBool() && !a->boolean())) return std::nullopt;
  Autorotate r;
  r.speed = -a->number();
  if (r.speed == 0.0) return std::nullopt;
  const Json* d = find(c, "autoRotateInactivityDelay");
  const double ms = d && !d->isNull() ? d->number() : -1;
  if (ms >= 0)
    r.after = ms / 1000.0;
  else
    a->warn(
        "Pannellum rotates until the first interaction and then never again; occ rotates whenever "
        "the "
        "view is left alone",
        "approximated");
  return r;
}

double numberIn(const Json& v, double lo, double hi, bool openLo = false) {
  const double x = v.number();
  if (x < lo || x > hi || (openLo && x == lo))
    v.fail(import_util::fmt(x) + " is outside " + (openLo ? "(" : "[") + import_util::fmt(lo) +
           ", " + import_util::fmt(hi) + "]");
  return x;
}

struct Reader {
  const JsonDoc& doc;
  const ImportOptions& options;
  fs::path configDir;
  std::vector<std::string> sceneIds;
  std::map<std::string, double> sceneNorth;  // each scene's own northOffset (sameAzimuth)

  // basePath + path, as Pannellum concatenates them (not joins), resolved from the config's folder.
  std::string resolve(const Config& c, const Json& value, const std::string& path) const {
    import_util::refuseUrl(value, path);
    std::string p = path;
    const Json* base = find(c, "basePath");
    if (base && !base->isNull() && !(p.size() && p[0] == '/')) p = base->string() + p;
    import_util::refuseUrl(base ? *base : value, p);
    return import_util::absoluteFrom(configDir, p);
  }

  void panorama(const Config& c, const Json& scene, ImportedNode& n) const {
    const Json* typeValue = find(c, "type");
    const std::string type =
        typeValue && !typeValue->isNull() ? typeValue->string() : "equirectangular";
    if (const Json* d = find(c, "dynamic"); d && !d->isNull() && d->boolean())
      d->fail("a dynamic (video) panorama cannot be imported");
    if (type == "equirectangular") {
      const Json* p = find(c, "panorama");
      if (!p)
        import_util::failMissing(scene, keysOf(c), "panorama",
                                 "an equirectangular scene needs its image");
      n.panorama.files = {resolve(c, *p, p->string())};
      n.filePaths = {p->path()};
      const double haov = find(c, "haov") ? numberIn(*find(c, "haov"), 0, 360, true) : 360.0;
      const double vaov = find(c, "vaov") ? numberIn(*find(c, "vaov"), 0, 180, true) : 180.0;
      const double voff = find(c, "vOffset") ? numberIn(*find(c, "vOffset"), -90, 90) : 0.0;
      if (haov != 360.0 || vaov != 180.0 || voff != 0.0) {
        // Both given: Pannellum's defaults (360, 180) hold whatever the image's aspect.
        n.panorama.hfov = haov;
        n.panorama.vfov = vaov;
        n.panorama.vOffset = voff;
      }
    } else if (type == "cubemap") {
      const Json* faces = find(c, "cubeMap");
      if (!faces)
        import_util::failMissing(scene, keysOf(c), "cubeMap",
                                 "a cubemap scene needs its six faces");
      faces->expectArray();
      if (faces->size() != 6)
        faces->fail("expected the six faces (front, right, back, left, up, down), got " +
                    faces->describe());
      n.panorama.kind = PanoramaSource::Kind::Cube;
      for (std::size_t f = 0; f < 6; ++f) {
        const Json face = (*faces)[f];
        // Pannellum's partial cubes give a face as null (or the string "null"): background.
        if (face.isNull() || (face.isString() && face.string() == "null")) {
          n.panorama.files.emplace_back();
          n.filePaths.push_back(face.path());
          continue;
        }
        n.panorama.files.push_back(resolve(c, face, face.string()));
        n.filePaths.push_back(face.path());
      }
    } else if (type == "multires") {
      const Json* m = find(c, "multiRes");
      if (!m)
        import_util::failMissing(scene, keysOf(c), "multiRes", "a multires scene needs its tiles");
      multires(c, *m, n);
    } else {
      typeValue->fail("unknown panorama type '" + type +
                      "' (equirectangular, cubemap or multires)");
    }
    for (const char* k : {"horizonPitch", "horizonRoll"})
      if (const Json* v = find(c, k); v && !v->isNull())
        (std::string(k) == "horizonPitch" ? n.panorama.horizonPitch : n.panorama.horizonRoll) =
            numberIn(*v, -90, 90);
    if (const Json* bg = find(c, "backgroundColor"); bg && !bg->isNull()) {
      bool black = bg->isArray() && bg->size() == 3;
      for (std::size_t i = 0; black && i < 3; ++i)
        black = (*bg)[i].isNumber() && (*bg)[i].number() == 0.0;
      if (!black) bg->warn("not carried over (occ shows black where a panorama has no image)");
    }
  }

  // The highest level's tiles: %s the face letter, %l the level (%l0 the level - 1), %x the
  // column and %y the row, then "." + extension; each replaced once, as JavaScript's replace.
  void multires(const Config& c, const Json& m, ImportedNode& n) const {
    m.expectObject();
    for (const auto& [key, v] : m.members())
      if (key == "fallbackPath" || key == "shtHash" || key == "equirectangularThumbnail")
        v.warn("not carried over (a preview; occ uses the full tiles)");
      else if (key == "missingTiles")
        v.warn("not carried over: every tile of the highest level must exist");
      else if (key != "basePath" && key != "path" && key != "extension" &&
               key != "tileResolution" && key != "maxLevel" && key != "cubeResolution" &&
               key != "missingTiles")
        v.warn("not a key of Pannellum's multiRes; ignored", "unknown-key");
    auto positive = [&](const char* key) {
      const Json v = m[key];
      if (!v.present()) m.fail(std::string("missing '") + key + "'");
      const double x = v.number();
      if (!(x >= 1 && x == std::floor(x) && x <= 1e6))
        v.fail("expected a positive whole number, got " + v.describe());
      return int(x);
    };
    const int tile = positive("tileResolution"), level = positive("maxLevel"),
              size = positive("cubeResolution");
    if (!m["path"].present()) m.fail("missing 'path'");
    const std::string pattern = m["path"].string();
    const std::string ext = m["extension"].present() ? m["extension"].string() : "";
    // pannellum.js: the config's basePath, then multiRes.basePath (alone when it is a URL).
    std::string base;
    const Json* top = find(c, "basePath");
    if (m["basePath"].present()) {
      base = m["basePath"].string();
      if (top && !top->isNull() && !import_util::isUrl(base)) base = top->string() + base;
    } else if (top && !top->isNull()) {
      base = top->string();
    }
    TiledCube t;
    t.faceSize = size;
    t.tileSize = tile;
    const int count = (size + tile - 1) / tile;
    if (count > kMaxTilesPerSide)
      m.fail("more than " + std::to_string(kMaxTilesPerSide) + " tiles a side (" +
             std::to_string(count) + ")");
    const char letters[] = {'f', 'r', 'b', 'l', 'u', 'd'};
    auto once = [](std::string s, const std::string& what, const std::string& with) {
      const auto at = s.find(what);
      if (at != std::string::npos) s.replace(at, what.size(), with);
      return s;
    };
    for (int f = 0; f < 6; ++f) {
      t.tiles[f].resize(count);
      for (int y = 0; y < count; ++y)
        for (int x = 0; x < count; ++x) {
          std::string p = once(pattern, "%s", std::string(1, letters[f]));
          p = once(p, "%l0", std::to_string(level - 1));
          p = once(p, "%l", std::to_string(level));
          p = once(once(p, "%x", std::to_string(x)), "%y", std::to_string(y));
          p = base + p + (ext.empty() ? "" : "." + ext);
          import_util::refuseUrl(m["path"], p);
          t.tiles[f][y].push_back(import_util::absoluteFrom(configDir, p));
        }
      t.tilePaths[f].push_back(m["path"].path());
    }
    n.panorama.kind = PanoramaSource::Kind::Cube;
    n.tiles = std::move(t);
  }

  void limits(const Config& c, ImportedNode& n, double hfov) const {
    const double vfov = verticalFov(hfov, options.aspect);
    // Pannellum keeps the view's edge within [min, max]: its centre within [min + fov / 2,
    // max - fov / 2], the middle when the range is narrower than the view.
    auto centre = [](double lo, double hi, double fov) {
      double a = lo + fov / 2, b = hi - fov / 2;
      if (hi - lo < fov) a = b = (lo + hi) / 2;
      return std::make_pair(a, b);
    };
    const double minYaw = numberOr(c, "minYaw", -180), maxYaw = numberOr(c, "maxYaw", 180);
    if (maxYaw - minYaw < 360) {
      if (!(maxYaw > minYaw))
        (find(c, "maxYaw") ? *find(c, "maxYaw") : *find(c, "minYaw"))
            .fail("maxYaw must be greater than minYaw");
      n.yawLimits = centre(minYaw, maxYaw, hfov);
    }
    const Json* minP = find(c, "minPitch");
    const Json* maxP = find(c, "maxPitch");
    if ((minP && !minP->isNull()) || (maxP && !maxP->isNull())) {
      const double lo = minP && !minP->isNull() ? numberIn(*minP, -90, 90) : std::nan("");
      const double hi = maxP && !maxP->isNull() ? numberIn(*maxP, -90, 90) : std::nan("");
      // An undefined side leaves the centre free to the pole, as pannellum.js's NaN test does.
      auto p =
          centre(std::isnan(lo) ? -90 - vfov / 2 : lo, std::isnan(hi) ? 90 + vfov / 2 : hi, vfov);
      if (std::isnan(lo)) p.first = -90;
      if (std::isnan(hi)) p.second = 90;
      n.pitchLimits =
          std::make_pair(std::clamp(p.first, -90.0, 90.0), std::clamp(p.second, -90.0, 90.0));
    }
  }

  ImportedHotspot hotspot(const Json& h, const std::string& fromScene, double fade,
                          double tourFade) const {
    h.expectObject();
    ImportedHotspot s;
    if (!h["yaw"].present()) h.fail("a hot spot needs a yaw");
    if (!h["pitch"].present()) h.fail("a hot spot needs a pitch");
    s.yaw = h["yaw"].number();
    s.pitch = numberIn(h["pitch"], -90, 90);
    const std::string type = h["type"].present() ? h["type"].string() : "info";
    if (h["id"].present())
      s.id = h["id"].isNumber() ? import_util::fmt(h["id"].number()) : h["id"].string();
    const std::string text = h["text"].present() ? h["text"].string() : "";
    for (const auto& [key, v] : h.members()) {
      static const std::set<std::string> read = {"yaw",         "pitch",     "type",    "id",
                                                 "text",        "URL",       "sceneId", "targetYaw",
                                                 "targetPitch", "targetHfov"};
      if (read.count(key) || (key == "attributes" && type != "scene")) continue;
      v.warn(key == "cssClass" || key == "createTooltipFunc" || key == "createTooltipArgs" ||
                     key == "scale" || key == "scaleFactor"
                 ? "not carried over (occ draws its own hotspots)"
             : key == "clickHandlerFunc" || key == "clickHandlerArgs" || key == "dragHandlerFunc" ||
                     key == "dragHandlerArgs" || key == "draggable"
                 ? "not carried over (an API function)"
                 : "not carried over");
    }
    if (type == "scene") {
      if (!h["sceneId"].present()) h.fail("a scene hot spot needs a sceneId");
      const Json sid = h["sceneId"];
      s.target = sid.string();
      if (std::find(sceneIds.begin(), sceneIds.end(), s.target) == sceneIds.end()) {
        const std::string near = nearestWord(s.target, sceneIds);
        sid.fail("no scene '" + s.target + "'" +
                 (near.empty() ? "" : " (did you mean '" + near + "'?)"));
      }
      s.title = text;
      if (h["URL"].present())
        h["URL"].warn("not carried over (a scene hot spot's URL is not used by Pannellum)");
      arrival(h, fromScene, s);
      if (fade != tourFade) s.transition = import_util::fadeTransition(fade);
    } else {
      if (type != "info") h["type"].warn("type '" + type + "' imported as an info hot spot");
      s.text = text;
      if (h["URL"].present()) s.url = h["URL"].string();
      if (s.text.empty()) {
        s.text = s.url.empty() ? "(no text)" : s.url;
        h.warn("an info hot spot without text: its text is now '" + s.text + "'");
      }
    }
    return s;
  }

  // targetYaw / targetPitch / targetHfov; without them Pannellum arrives at the target's own view.
  void arrival(const Json& h, const std::string& fromScene, ImportedHotspot& s) const {
    const Json ty = h["targetYaw"], tp = h["targetPitch"], tf = h["targetHfov"];
    const Camera& target = views.at(s.target);
    if (!ty.present()) {
      s.targetView.yaw = target.yaw;
    } else if (ty.isString() && ty.string() == "sameAzimuth") {
      // occ's own arrival: the direction of travel kept in the world frame, turned by each
      // node's north (Pannellum: the view's yaw + this scene's northOffset - the target's).
    } else if (ty.isString() && ty.string() == "same") {
      if (sceneNorth.at(fromScene) != sceneNorth.at(s.target))
        ty.warn(
            "'same' keeps the yaw whatever the two scenes' northOffset; occ keeps the direction "
            "(as 'sameAzimuth'), which differs here by " +
            import_util::fmt(sceneNorth.at(fromScene) - sceneNorth.at(s.target)) + " degrees");
    } else {
      s.targetView.yaw = ty.number();
    }
    if (!tp.present()) {
      s.targetView.pitch = target.pitch;
    } else if (tp.isString() && tp.string() == "same") {
      tp.warn(
          "'same' (keep the pitch) is not carried over: occ arrives at the target's own view "
          "pitch");
    } else {
      s.targetView.pitch = numberIn(tp, -90, 90);
    }
    if (!tf.present()) {
      s.targetView.fov = target.fov;
    } else if (!(tf.isString() && tf.string() == "same")) {  // same: occ keeps the user's fov
      s.targetView.fov = numberIn(tf, 0, 180, true);
    }
  }

  std::map<std::string, Config> configs;
  std::map<std::string, Camera> views;  // each scene's initial view as Pannellum shows it
};

}  // namespace

ImportedTour readPannellum(const JsonDoc& doc, const ImportOptions& options) {
  const Json root = doc.root();
  if (!root.isObject()) root.fail("a Pannellum config is a JSON object, got " + root.describe());
  const Json scenes = root["scenes"], def = root["default"];
  if (def.present()) def.expectObject();
  if (!scenes.present() && !root["panorama"].present() && !root["cubeMap"].present() &&
      !root["multiRes"].present() && !def["panorama"].present())
    root.fail("not a Pannellum config: no 'scenes', 'panorama', 'cubeMap' or 'multiRes'");
  Reader r{doc, options, fs::absolute(doc.file).parent_path(), {}, {}, {}, {}};
  const Json none;
  std::vector<std::pair<std::string, Json>> list;
  if (scenes.present()) {
    scenes.expectObject();
    list = scenes.members();
    if (list.empty()) scenes.fail("no scenes");
  } else {
    list.emplace_back(fs::path(doc.file).stem().string(),
                      none);  // one panorama: the config is its scene
  }
  for (const auto& [id, scene] : list) {
    if (scenes.present()) scene.expectObject();
    if (id.empty()) scene.fail("a scene id must not be empty (occ's node ids are not)");
    r.sceneIds.push_back(id);
    r.configs[id] = merge(def, scene, root);
    r.sceneNorth[id] =
        scene.present() && scene["northOffset"].present() ? scene["northOffset"].number() : 0.0;
  }
  // Warnings once per object that holds the key.
  const std::set<std::string> topKeys = {"default", "scenes"};
  warnUncarried(root, topKeys);
  if (def.present()) warnUncarried(def, {});
  for (const auto& [id, scene] : list)
    if (scene.present()) warnUncarried(scene, {});

  ImportedTour t;
  t.source = "pannellum";
  t.configFile = doc.file;
  const Config tourLevel = merge(def, none, root);
  t.fov = numberOr(tourLevel, "hfov", 100);
  t.fovLimits =
      std::make_pair(numberOr(tourLevel, "minHfov", 50), numberOr(tourLevel, "maxHfov", 120));
  const double tourFade = numberOr(tourLevel, "sceneFadeDuration", 0);
  t.transition = import_util::fadeTransition(tourFade);
  t.autorotate = pannellumAutorotate(tourLevel);
  if (const Json* first = find(tourLevel, "firstScene"); first && !first->isNull()) {
    t.start = first->string();
    if (!r.configs.count(t.start)) {
      const std::string near = nearestWord(t.start, r.sceneIds);
      first->fail("no scene '" + t.start + "'" +
                  (near.empty() ? "" : " (did you mean '" + near + "'?)"));
    }
  } else {
    t.start = list.front().first;
    if (scenes.present())
      (def.present() ? def : root)
          .warn("no firstScene: the tour starts at the first scene, '" + t.start + "'", "default");
  }

  // The nodes and their views first (a link arrives at its target's view), then the hotspots.
  for (const auto& [id, scene] : list) {
    const Config& c = r.configs[id];
    ImportedNode n;
    n.id = id;
    if (const Json* title = find(c, "title"); title && !title->isNull()) n.title = title->string();
    r.panorama(c, scene.present() ? scene : root, n);
    const auto fl = std::make_pair(numberOr(c, "minHfov", 50), numberOr(c, "maxHfov", 120));
    if (!(fl.first > 0 && fl.second < 180 && fl.first <= fl.second))
      (find(c, "minHfov") ? *find(c, "minHfov") : *find(c, "maxHfov"))
          .fail("minHfov and maxHfov must make an interval within (0, 180)");
    if (fl != *t.fovLimits) n.fovLimits = fl;
    // The view Pannellum shows: hfov within its limits, then yaw and pitch within the limits
    // that fov gives.
    const double hfov = std::clamp(
        find(c, "hfov") ? numberIn(*find(c, "hfov"), 0, 180, true) : 100.0, fl.first, fl.second);
    r.limits(c, n, hfov);
    double yaw = numberOr(c, "yaw", 0),
           pitch = find(c, "pitch") ? numberIn(*find(c, "pitch"), -90, 90) : 0;
    if (n.yawLimits) yaw = clampYawToArc(yaw, n.yawLimits->first, n.yawLimits->second);
    if (n.pitchLimits) pitch = std::clamp(pitch, n.pitchLimits->first, n.pitchLimits->second);
    r.views[id] = Camera{yaw, pitch, hfov};
    if (yaw != 0) n.yaw = yaw;
    if (pitch != 0) n.pitch = pitch;
    if (hfov != *t.fov) n.fov = hfov;
    n.north = numberOr(c, "northOffset", 0);
    const auto ar = pannellumAutorotate(c);
    if (ar.has_value() != t.autorotate.has_value() ||
        (ar && (ar->speed != t.autorotate->speed || ar->after != t.autorotate->after)))
      n.autorotate = ar;
    t.nodes.push_back(std::move(n));
  }
  for (std::size_t k = 0; k < list.size(); ++k) {
    const auto& [id, scene] = list[k];
    const Config& c = r.configs[id];
    ImportedNode& n = t.nodes[k];
    const double fade = numberOr(c, "sceneFadeDuration", 0);
    if (const Json* hs = find(c, "hotSpots"); hs && !hs->isNull()) {
      hs->expectArray();
      for (std::size_t i = 0; i < hs->size(); ++i)
        n.hotspots.push_back(r.hotspot((*hs)[i], id, fade, tourFade));
    }
    import_util::nameHotspots(n);
    import_util::widenLimitsForHotspots(n, scene.present() ? scene : root);
  }
  return t;
}

}  // namespace occ
