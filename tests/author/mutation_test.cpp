// The importers never crash and never write a tour that does not load: thousands of mutations
// of a Pannellum config and a Marzipano data.js (characters deleted, inserted, swapped; numbers,
// strings, nulls, arrays and objects put where other values were) each end in a ConfigError or
// in a tour file that occ's loader accepts.
#include "engine/author/import.hpp"

#include <gtest/gtest.h>

#include <random>

namespace occ {
namespace {

const char* kPannellum =
    R"({"default": {"firstScene": "a", "sceneFadeDuration": 500, "hfov": 90, "autoRotate": 2},
 "scenes": {
  "a": {"title": "A", "panorama": "a.jpg", "yaw": 10, "pitch": 5, "minPitch": -40, "maxPitch": 40,
        "minYaw": -90, "maxYaw": 90, "haov": 200, "vaov": 100, "vOffset": 5, "northOffset": 20,
        "hotSpots": [{"yaw": 30, "pitch": -60, "type": "scene", "sceneId": "b", "targetYaw": "sameAzimuth"},
                     {"yaw": -30, "pitch": 10, "type": "info", "text": "t", "URL": "u"}]},
  "b": {"type": "cubemap", "cubeMap": ["f", "r", "b", null, "u", "d"], "horizonPitch": 3,
        "hotSpots": [{"yaw": 0, "pitch": 0, "type": "scene", "sceneId": "a", "targetPitch": "same"}]},
  "c": {"type": "multires", "multiRes": {"path": "/%l/%s%y_%x", "extension": "jpg", "tileResolution": 256,
        "maxLevel": 2, "cubeResolution": 512}}}})";

const char* kMarzipano = R"(var data = {"scenes": [
  {"id": "a", "name": "A", "levels": [{"tileSize": 256, "size": 256}, {"tileSize": 256, "size": 512}],
   "faceSize": 512, "initialViewParameters": {"yaw": 0.3, "pitch": -0.2, "fov": 1.3},
   "linkHotspots": [{"yaw": 1, "pitch": 0.4, "rotation": 0, "target": "b"}],
   "infoHotspots": [{"yaw": -1, "pitch": 0.1, "title": "T", "text": "x"}]},
  {"id": "b", "levels": [{"tileSize": 128, "size": 128}], "linkHotspots": [{"yaw": 0, "pitch": 0, "target": "a"}]}],
  "name": "N", "settings": {"autorotateEnabled": true}};)";

std::string mutate(std::string s, std::mt19937& rng) {
  static const char* pieces[] = {"0",         "-1",       "1e9",
                                 "400",       "-95",      "\"x\"",
                                 "null",      "[]",       "{}",
                                 "true",      "\"\"",     ",",
                                 ":",         "{",        "}",
                                 "[",         "]",        "\"",
                                 "\\u",       "\\ud800",  "1.5",
                                 "NaN",       "\"same\"", "\"sameAzimuth\"",
                                 "\"scene\"", "\"b\"",    "\"https://x\""};
  const int edits = 1 + int(rng() % 3);
  for (int e = 0; e < edits && !s.empty(); ++e) {
    const std::size_t at = rng() % s.size();
    switch (rng() % 4) {
      case 0:
        s.erase(at, 1 + rng() % 6);
        break;
      case 1:
        s.insert(at, pieces[rng() % std::size(pieces)]);
        break;
      case 2:
        std::swap(s[at], s[rng() % s.size()]);
        break;
      default: {  // a value replaced: from after a ':' to the next ',' or '}'
        const std::size_t colon = s.find(':', at);
        if (colon == std::string::npos) break;
        const std::size_t end = s.find_first_of(",}", colon + 1);
        if (end == std::string::npos) break;
        s.replace(colon + 1, end - colon - 1, std::string(" ") + pieces[rng() % std::size(pieces)]);
      }
    }
  }
  return s;
}

void run(ImportFormat format, const char* text, int rounds) {
  std::mt19937 rng(20261215);
  int imported = 0, refused = 0;
  for (int i = 0; i < rounds; ++i) {
    const std::string t = i == 0 ? std::string(text) : mutate(text, rng);
    try {
      const auto doc = parseJson(
          t, "c.json",
          format == ImportFormat::Marzipano ? JsonWrapper::JsVariable : JsonWrapper::None);
      ImportedTour tour =
          format == ImportFormat::Pannellum ? readPannellum(*doc, {}) : readMarzipano(*doc, {});
      placeFaces(tour, "/tmp/out");
      TourLoadOptions o;
      o.checkMapFiles = false;
      const TourLoad l = parseTour(tourYaml(tour, "/tmp/out"), "/tmp/out/tour.yaml", o);
      ASSERT_TRUE(l.ok()) << "mutation " << i << " imported into a tour that does not load:\n"
                          << t << "\n"
                          << joinDiagnostics(l.diagnostics);
      ++imported;
    } catch (const ConfigError& e) {
      ASSERT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
      ++refused;
    }
  }
  EXPECT_GT(imported, rounds / 20);  // the mutations reach the mapping, not only the parser
  EXPECT_GT(refused, rounds / 10);
  std::printf("%d mutations: %d imported, %d refused with one line\n", rounds, imported, refused);
}

TEST(ImportMutations, PannellumNeverCrashesNorWritesATourThatDoesNotLoad) {
  run(ImportFormat::Pannellum, kPannellum, 3000);
}

TEST(ImportMutations, MarzipanoNeverCrashesNorWritesATourThatDoesNotLoad) {
  run(ImportFormat::Marzipano, kMarzipano, 3000);
}

}  // namespace
}  // namespace occ
