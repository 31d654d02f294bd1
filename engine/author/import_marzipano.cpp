// Marzipano's data.js (the Marzipano Tool's export, as in its demos/sample-tour) into occ's
// terms: radians to degrees, its pitch (positive down: RectilinearView's coordinatesToScreen
// takes y = -sin(pitch)) negated, its vertical fov made horizontal at the stated aspect. What
// the Tool's index.js does is carried too: the first scene starts, a link arrives at the target's
// initialViewParameters, switchScene fades for 1000 ms, autorotate turns 0.03 rad/s after 3 s
// idle, and the view is limited to 120 degrees horizontal and 100 vertical.
#include "engine/author/import.hpp"
#include "engine/author/import_util.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

namespace fs = std::filesystem;

namespace occ {

namespace {

constexpr double kToolMaxHfov = 120.0, kToolMaxVfov = 100.0;  // index.js: limit.traditional
constexpr double kToolAutorotateSpeed = 0.03;                 // rad/s, index.js
constexpr double kToolIdleSeconds = 3.0;                      // index.js: setIdleMovement(3000)
constexpr double kSwitchSeconds = 1.0;                        // Viewer.js: defaultSwitchDuration

void warnOthers(const Json& obj, const std::set<std::string>& read, const std::string& why) {
  for (const auto& [key, v] : obj.members())
    if (!read.count(key)) v.warn("not carried over (" + why + ")");
}

struct View {
  double yaw = 0, pitch = 0, fov = 0;  // occ's terms
};

View initialView(const Json& scene, double aspect, double maxFov) {
  const Json p = scene["initialViewParameters"];
  View v;
  double vfov = kPi / 4;  // RectilinearView's default
  if (p.present()) {
    p.expectObject();
    if (p["yaw"].present()) v.yaw = radToDeg(p["yaw"].number());
    if (p["pitch"].present()) {
      v.pitch = -radToDeg(p["pitch"].number());
      if (std::abs(v.pitch) > 90) p["pitch"].fail("a pitch beyond +-pi/2");
    }
    if (p["fov"].present()) vfov = p["fov"].number();
    if (!(vfov > 0 && vfov < kPi))
      p["fov"].fail("expected a vertical fov in (0, pi) radians, got " + p["fov"].describe());
    if (p["roll"].present() && p["roll"].number() != 0.0)
      p["roll"].warn("not carried over (occ's views have no roll)");
    warnOthers(p, {"yaw", "pitch", "fov", "roll"}, "not a view parameter occ has");
  }
  v.fov = std::min(horizontalFov(radToDeg(vfov), aspect), maxFov);  // the Tool's limiter holds it
  return v;
}

// A hotspot's place: radians, pitch positive down.
ImportedHotspot placedHotspot(const Json& h) {
  h.expectObject();
  ImportedHotspot hs;
  hs.yaw = radToDeg(h["yaw"].number());
  hs.pitch = -radToDeg(h["pitch"].number());
  if (std::abs(hs.pitch) > 90) h["pitch"].fail("a pitch beyond +-pi/2");
  return hs;
}

}  // namespace

ImportedTour readMarzipano(const JsonDoc& doc, const ImportOptions& options) {
  const Json root = doc.root();
  if (!root.isObject()) root.fail("Marzipano's data is an object, got " + root.describe());
  const Json scenes = root["scenes"];
  if (!scenes.present()) root.fail("not a Marzipano data.js: no 'scenes'");
  scenes.expectArray();
  if (scenes.size() == 0) scenes.fail("no scenes");
  const fs::path dir = fs::absolute(doc.file).parent_path();

  const double maxFov = std::min(kToolMaxHfov, horizontalFov(kToolMaxVfov, options.aspect));
  ImportedTour t;
  t.source = "marzipano";
  t.configFile = doc.file;
  if (root["name"].present()) t.title = root["name"].string();
  t.transition = {TransitionType::Blend, kSwitchSeconds};
  warnOthers(root, {"scenes", "name", "settings"}, "not part of Marzipano's tour data");
  if (const Json s = root["settings"]; s.present()) {
    s.expectObject();
    for (const auto& [key, v] : s.members()) {
      if (key == "autorotateEnabled") {
        if (v.boolean())
          t.autorotate = Autorotate{radToDeg(kToolAutorotateSpeed), kToolIdleSeconds};
      } else {
        v.warn("not carried over (a control of the Tool's page)");
      }
    }
  }

  // Ids and views first: links need their target's view.
  std::vector<std::string> ids;
  std::vector<View> views;
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    const Json s = scenes[i];
    s.expectObject();
    if (!s["id"].present()) s.fail("a scene needs an id");
    const std::string id = s["id"].string();
    if (id.empty()) s["id"].fail("a scene id must not be empty (occ's node ids are not)");
    if (std::find(ids.begin(), ids.end(), id) != ids.end())
      s["id"].fail("the scene id '" + id + "' is given twice");
    ids.push_back(id);
    views.push_back(initialView(s, options.aspect, maxFov));
  }
  t.start = ids.front();
  double minFov = 20.0;
  for (const View& v : views) minFov = std::min(minFov, v.fov);
  t.fovLimits = std::make_pair(minFov, maxFov);

  for (std::size_t i = 0; i < scenes.size(); ++i) {
    const Json s = scenes[i];
    ImportedNode n;
    n.id = ids[i];
    if (s["name"].present()) n.title = s["name"].string();
    warnOthers(s,
               {"id", "name", "levels", "faceSize", "initialViewParameters", "linkHotspots",
                "infoHotspots"},
               "not part of a Marzipano scene occ knows");
    const View& v = views[i];
    if (v.yaw != 0) n.yaw = v.yaw;
    if (v.pitch != 0) n.pitch = v.pitch;
    n.fov = v.fov;

    // The highest level's cube tiles.
    const Json levels = s["levels"];
    if (!levels.present()) s.fail("no 'levels' (the cube tiles occ assembles)");
    levels.expectArray();
    std::size_t best = levels.size();
    double bestSize = 0;
    for (std::size_t z = 0; z < levels.size(); ++z) {
      const Json l = levels[z];
      l.expectObject();
      const double size = l["size"].number();
      if (l["tileSize"].number() <= 0 || size <= 0)
        l.fail("a level needs a positive size and tileSize");
      if (size > bestSize) bestSize = size, best = z;
    }
    if (best == levels.size()) levels.fail("no levels");
    const Json level = levels[best];
    const double size = level["size"].number(), tile = level["tileSize"].number();
    if (size != std::floor(size) || tile != std::floor(tile) || size > 1e6)
      level.fail("a level's size and tileSize are whole numbers of pixels");
    if (s["faceSize"].present() && s["faceSize"].number() != size)
      s["faceSize"].warn("differs from the largest level's size, " + import_util::fmt(size) +
                         ", which is used");
    TiledCube tc;
    tc.faceSize = int(size);
    tc.tileSize = int(tile);
    const int count = (tc.faceSize + tc.tileSize - 1) / tc.tileSize;
    if (count > kMaxTilesPerSide)
      level.fail("more than " + std::to_string(kMaxTilesPerSide) + " tiles a side (" +
                 std::to_string(count) + ")");
    const char letters[] = {'f', 'r', 'b', 'l', 'u', 'd'};
    auto subst = [](std::string p, const std::string& what, const std::string& with) {
      for (auto at = p.find(what); at != std::string::npos; at = p.find(what, at + with.size()))
        p.replace(at, what.size(), with);
      return p;
    };
    for (int f = 0; f < 6; ++f) {
      tc.tiles[f].resize(count);
      for (int y = 0; y < count; ++y)
        for (int x = 0; x < count; ++x) {
          std::string p = subst(options.marzipanoTiles, "{id}", n.id);
          p = subst(subst(p, "{z}", std::to_string(best)), "{f}", std::string(1, letters[f]));
          p = subst(subst(p, "{x}", std::to_string(x)), "{y}", std::to_string(y));
          tc.tiles[f][y].push_back(import_util::absoluteFrom(dir, p));
        }
      tc.tilePaths[f].push_back(level.path());
    }
    n.panorama.kind = PanoramaSource::Kind::Cube;
    n.tiles = std::move(tc);

    if (const Json links = s["linkHotspots"]; links.present()) {
      links.expectArray();
      for (std::size_t k = 0; k < links.size(); ++k) {
        const Json h = links[k];
        ImportedHotspot hs = placedHotspot(h);
        if (!h["target"].present()) h.fail("a link hotspot needs a target");
        hs.target = h["target"].string();
        const auto it = std::find(ids.begin(), ids.end(), hs.target);
        if (it == ids.end()) {
          const std::string near = nearestWord(hs.target, ids);
          h["target"].fail("no scene '" + hs.target + "'" +
                           (near.empty() ? "" : " (did you mean '" + near + "'?)"));
        }
        // The Tool's switchScene sets the target's initial view.
        const View& tv = views[std::size_t(it - ids.begin())];
        hs.targetView = {tv.yaw, tv.pitch, tv.fov};
        if (h["rotation"].present() && h["rotation"].number() != 0.0)
          h["rotation"].warn("not carried over (the rotation of the link's arrow icon)");
        warnOthers(h, {"yaw", "pitch", "target", "rotation"},
                   "not part of a Marzipano link hotspot");
        n.hotspots.push_back(std::move(hs));
      }
    }
    if (const Json infos = s["infoHotspots"]; infos.present()) {
      infos.expectArray();
      for (std::size_t k = 0; k < infos.size(); ++k) {
        const Json h = infos[k];
        ImportedHotspot hs = placedHotspot(h);
        if (h["title"].present()) hs.title = h["title"].string();
        if (h["text"].present()) hs.text = h["text"].string();
        if (hs.text.empty()) {
          hs.text = hs.title.empty() ? "(no text)" : hs.title;
          h.warn("an info hotspot without text: its text is now '" + hs.text + "'");
        }
        warnOthers(h, {"yaw", "pitch", "title", "text"}, "not part of a Marzipano info hotspot");
        n.hotspots.push_back(std::move(hs));
      }
    }
    import_util::nameHotspots(n);
    t.nodes.push_back(std::move(n));
  }
  return t;
}

}  // namespace occ
