// occ import pannellum: a config written here with every key the import maps, the tour it
// becomes, the views of its nodes against Pannellum's own (its shader's camera over the plain
// equirect), and broken or unknown configs (one error line with the JSON path, exit 2, nothing
// written).
#include "engine/maps/cube_input.hpp"
#include "tests/author/author_test_util.hpp"

#include <gtest/gtest.h>

namespace occ {
namespace {

namespace fs = std::filesystem;
using test::codedScene;

// Pannellum's cube faces (front, right, back, left, up, down) of a scene: its WebGL cube map,
// faces uploaded as +Z, +X, -Z, -X, +Y, -Y of its frame (+Z forward) in OpenGL's orientation.
Vec3d pannellumFace(int face, double x, double y, int n) {
  const double sc = 2 * x / n - 1, tc = 2 * y / n - 1;
  const Vec3d p = face == 0   ? Vec3d(sc, -tc, 1)
                  : face == 1 ? Vec3d(1, -tc, -sc)
                  : face == 2 ? Vec3d(-sc, -tc, -1)
                  : face == 3 ? Vec3d(-1, -tc, sc)
                  : face == 4 ? Vec3d(sc, 1, tc)
                              : Vec3d(sc, -1, -tc);
  return glm::normalize(Vec3d(p.x, p.y, -p.z));
}

// Pannellum's multires faces as its generator makes them: nona's rectilinear 90 degree views at
// yaw 0, 90, 180, -90 and pitch +-90 (here through occ's camera, which turns by yaw, then pitch).
Vec3d multiresFace(int face, double x, double y, int n) {
  const double yaw[] = {0, 90, 180, -90, 0, 0}, pitch[] = {0, 0, 0, 0, 90, -90};
  return pixelRay(Camera{yaw[face], pitch[face], 90.0}, n, n, x, y);
}

const char* kFaces[] = {"f", "r", "b", "l", "u", "d"};

fs::path writePhotos(const fs::path& dir) {
  test::writeEquirect((dir / "img/hall.exr").string(), 1024, codedScene);
  test::writeEquirect((dir / "img/garden.exr").string(), 256, codedScene);
  for (int f = 0; f < 6; ++f) {
    test::writeImageOf((dir / "img" / (std::string(kFaces[f]) + ".exr")).string(), 256, 256,
                       codedScene, [f](double x, double y) { return pannellumFace(f, x, y, 256); });
    // Multires level 2 of a 256 face: 2 x 2 tiles of 128, named %s%y_%x (row, then column).
    for (int ty = 0; ty < 2; ++ty)
      for (int tx = 0; tx < 2; ++tx)
        test::writeImageOf(
            (dir / "img/mr/2" /
             (std::string(kFaces[f]) + std::to_string(ty) + "_" + std::to_string(tx) + ".exr"))
                .string(),
            128, 128, codedScene,
            [=](double x, double y) { return multiresFace(f, x + 128 * tx, y + 128 * ty, 256); });
  }
  return dir;
}

const char* kConfig = R"({
  "default": {
    "firstScene": "hall",
    "sceneFadeDuration": 1500,
    "hfov": 110,
    "autoRotate": -2,
    "autoRotateInactivityDelay": 3000,
    "author": "Someone",
    "basePath": "img/"
  },
  "scenes": {
    "hall": {
      "title": "Hall \u00e9 \ud83d\ude00",
      "panorama": "hall.exr",
      "yaw": 30, "pitch": -10, "hfov": 90,
      "northOffset": 45,
      "minPitch": -30, "maxPitch": 60,
      "minYaw": -100, "maxYaw": 100,
      "minHfov": 40, "maxHfov": 100,
      "horizonPitch": 2, "horizonRoll": -1,
      "hotSpots": [
        {"pitch": -5, "yaw": 20, "type": "scene", "text": "To the garden", "sceneId": "garden",
         "targetYaw": -40, "targetPitch": 5, "targetHfov": 80},
        {"pitch": 0, "yaw": -20, "type": "scene", "sceneId": "garden", "targetYaw": "sameAzimuth",
         "targetHfov": "same", "id": "door"},
        {"pitch": 10, "yaw": 50, "type": "info", "text": "A painting", "URL": "https://example.org/p",
         "cssClass": "x"}
      ]
    },
    "garden": {
      "type": "equirectangular",
      "panorama": "garden.exr",
      "haov": 200, "vaov": 90, "vOffset": 10,
      "sceneFadeDuration": 500,
      "hotSpots": [{"pitch": 0, "yaw": 0, "type": "scene", "sceneId": "hall"},
                   {"pitch": -10, "yaw": 90, "type": "scene", "sceneId": "cube", "targetYaw": 15}]
    },
    "cube": {
      "type": "cubemap",
      "cubeMap": ["f.exr", "r.exr", "b.exr", "l.exr", null, "d.exr"],
      "northOffset": 10,
      "hotSpots": [{"pitch": 0, "yaw": 0, "type": "scene", "sceneId": "hall", "targetYaw": "same",
                    "targetPitch": "same"},
                   {"pitch": 0, "yaw": 180, "type": "scene", "sceneId": "tiles"}]
    },
    "tiles": {
      "type": "multires",
      "multiRes": {"basePath": "mr", "path": "/%l/%s%y_%x", "extension": "exr",
                   "tileResolution": 128, "maxLevel": 2, "cubeResolution": 256, "fallbackPath": "/fb/%s"},
      "hotSpots": [{"pitch": 0, "yaw": 0, "type": "scene", "sceneId": "garden"}]
    }
  }
})";

bool has(const std::vector<Diagnostic>& ws, const std::string& text) {
  for (const auto& w : ws)
    if (w.message == text) return true;
  std::string all;
  for (const auto& w : ws) all += w.message + "\n";
  ADD_FAILURE() << "no warning '" << text << "' in:\n" << all;
  return false;
}

TEST(Pannellum, EveryMappedKeyLandsInTheTour) {
  const fs::path dir = writePhotos(test::scratchDir("pannellum"));
  test::writeText(dir / "config.json", kConfig);
  const ImportResult r =
      importTour(ImportFormat::Pannellum, (dir / "config.json").string(), (dir / "out").string());
  EXPECT_EQ(r.nodes, 4);
  EXPECT_EQ(r.hotspots, 8);
  EXPECT_EQ(r.facesAssembled, 6);
  const Tour t = test::importedTour(dir / "out");
  ASSERT_EQ(t.nodes.size(), 4u);
  EXPECT_EQ(t.nodes[t.start].id, "hall");

  const TourNode& hall = t.nodes[0];
  EXPECT_EQ(hall.title, "Hall \xc3\xa9 \xf0\x9f\x98\x80");
  ASSERT_TRUE(hall.panorama);
  EXPECT_EQ(hall.panorama->filesAsWritten, std::vector<std::string>{"../img/hall.exr"});
  EXPECT_EQ(hall.panorama->horizonPitch, 2);
  EXPECT_EQ(hall.panorama->horizonRoll, -1);
  EXPECT_EQ(hall.north, 45);
  EXPECT_EQ(hall.limits.fovMin, 40);
  EXPECT_EQ(hall.limits.fovMax, 100);
  // Pannellum bounds the view's edge: at hfov 90 and 16:9 the vertical fov is 58.716 degrees, so
  // the centre lies within [-30 + 29.358, 60 - 29.358]; hotspot at pitch -5 widens it.
  EXPECT_NEAR(hall.limits.pitchMin, -5, 1e-9);
  EXPECT_NEAR(hall.limits.pitchMax, 60 - 29.3577535428, 1e-7);  // written with 10 digits
  ASSERT_TRUE(hall.limits.yaw);
  EXPECT_NEAR(hall.limits.yaw->first, -55, 1e-9);
  EXPECT_NEAR(hall.limits.yaw->second, 55, 1e-9);
  // The view as Pannellum shows it: pitch -10 held at the limit's -0.642.
  EXPECT_EQ(hall.view.yaw, 30);
  EXPECT_NEAR(hall.view.pitch, -30 + 29.3577535428, 1e-7);  // written with 10 digits
  EXPECT_EQ(hall.view.fov, 90);
  EXPECT_EQ(hall.transition.type, TransitionType::Blend);
  EXPECT_EQ(hall.transition.duration, 1.5);
  ASSERT_TRUE(hall.autorotate);
  EXPECT_EQ(hall.autorotate->speed, 2);  // Pannellum's positive turns left
  EXPECT_EQ(hall.autorotate->after, 3);
  ASSERT_EQ(hall.hotspots.size(), 3u);
  const Hotspot& toGarden = hall.hotspots[0];
  EXPECT_EQ(toGarden.id, "to-garden");
  EXPECT_EQ(toGarden.title, "To the garden");
  EXPECT_EQ(toGarden.target, "garden");
  EXPECT_EQ(toGarden.yaw, 20);
  EXPECT_EQ(toGarden.pitch, -5);
  EXPECT_EQ(toGarden.targetView.yaw, -40);
  EXPECT_EQ(toGarden.targetView.pitch, 5);
  EXPECT_EQ(toGarden.targetView.fov, 80);
  EXPECT_FALSE(toGarden.transition);  // the tour's fade
  const Hotspot& door = hall.hotspots[1];
  EXPECT_EQ(door.id, "door");
  EXPECT_FALSE(door.targetView.yaw);  // sameAzimuth: occ keeps the direction of travel
  EXPECT_EQ(door.targetView.pitch, 0);
  EXPECT_FALSE(door.targetView.fov);  // same: occ keeps the visitor's fov
  const Hotspot& painting = hall.hotspots[2];
  EXPECT_EQ(painting.id, "info-1");
  EXPECT_EQ(painting.text, "A painting");
  EXPECT_EQ(painting.url, "https://example.org/p");
  EXPECT_FALSE(painting.isLink());

  const TourNode& garden = t.nodes[1];
  EXPECT_EQ(garden.panorama->hfov, 200);
  EXPECT_EQ(garden.panorama->vfov, 90);
  EXPECT_EQ(garden.panorama->vOffset, 10);
  EXPECT_EQ(garden.view.fov, 110);      // the default block's hfov
  EXPECT_EQ(garden.limits.fovMin, 50);  // Pannellum's own defaults
  EXPECT_EQ(garden.limits.fovMax, 120);
  ASSERT_EQ(garden.hotspots.size(), 2u);
  EXPECT_EQ(garden.hotspots[1].targetView.yaw, 15);
  // No target angles: Pannellum arrives at the target's own view; the scene's own fade.
  EXPECT_EQ(garden.hotspots[0].targetView.yaw, 30);
  EXPECT_NEAR(*garden.hotspots[0].targetView.pitch, -30 + 29.3577535428,
              1e-7);  // written with 10 digits
  EXPECT_EQ(garden.hotspots[0].targetView.fov, 90);
  ASSERT_TRUE(garden.hotspots[0].transition);
  EXPECT_EQ(garden.hotspots[0].transition->duration, 0.5);

  const TourNode& cube = t.nodes[2];
  EXPECT_EQ(cube.panorama->kind, PanoramaSource::Kind::Cube);
  EXPECT_EQ(cube.panorama->filesAsWritten,
            (std::vector<std::string>{"../img/f.exr", "../img/r.exr", "../img/b.exr",
                                      "../img/l.exr", "", "../img/d.exr"}));
  EXPECT_EQ(cube.north, 10);
  EXPECT_FALSE(cube.hotspots[0].targetView.yaw);
  EXPECT_FALSE(cube.hotspots[0].targetView.pitch);
  EXPECT_EQ(cube.hotspots[0].targetView.fov, 90);

  const TourNode& tiles = t.nodes[3];
  EXPECT_EQ(tiles.panorama->filesAsWritten[0], "faces/tiles/front.exr");
  EXPECT_TRUE(fs::exists(dir / "out/faces/tiles/down.exr"));

  for (const char* w :
       {"$.default.author: not carried over (occ shows no author)",
        "$.scenes.hall.hotSpots[2].cssClass: not carried over (occ draws its own hotspots)",
        "$.scenes.tiles.multiRes.fallbackPath: not carried over (a preview; occ uses the full "
        "tiles)",
        "$.scenes.cube.hotSpots[0].targetPitch: 'same' (keep the pitch) is not carried over: occ "
        "arrives at the target's own view pitch",
        "$.scenes.cube.hotSpots[0].targetYaw: 'same' keeps the yaw whatever the two scenes' "
        "northOffset; occ keeps the direction (as 'sameAzimuth'), which differs here by -35 "
        "degrees",
        "$.scenes.hall: the pitch limits [-0.6422464572, 30.64224646] (the view's centre at the "
        "initial fov) are widened to hold hotspot 'to-garden' at pitch -5"})
    has(r.warnings, w);
  EXPECT_EQ(r.warnings.size(), 6u);
  // The written tour lints clean once built (the widened limits hold every hotspot).
  const test::Run build = test::runOcc(dir / "out", "build tour.yaml");
  EXPECT_EQ(build.status, 0) << build.err;
  EXPECT_EQ(test::lastLine(build.out), "4 converted, 0 up to date");
  const test::Run lint = test::runOcc(dir / "out", "lint tour.yaml");
  EXPECT_EQ(lint.status, 0) << lint.out;
}

TEST(Pannellum, AViewOfAnImportedNodeIsPannellumsView) {
  const fs::path dir = writePhotos(test::scratchDir("pannellum"));
  test::writeText(dir / "config.json", R"({"default": {"firstScene": "eq", "basePath": "img/"},
    "scenes": {
      "eq": {"panorama": "hall.exr"},
      "cube": {"type": "cubemap", "cubeMap": ["f.exr", "r.exr", "b.exr", "l.exr", "u.exr", "d.exr"]},
      "tiles": {"type": "multires", "multiRes": {"basePath": "mr", "path": "/%l/%s%y_%x", "extension": "exr",
                "tileResolution": 128, "maxLevel": 2, "cubeResolution": 256}}}})");
  importTour(ImportFormat::Pannellum, (dir / "config.json").string(), (dir / "out").string());
  const Tour t = test::importedTour(dir / "out");
  const test::Image eq = test::equirectOf(1024, codedScene);
  const int w = 320, h = 180;
  double worst[3] = {1e9, 1e9, 1e9};
  for (const auto& [yaw, pitch, hfov] :
       {std::tuple{0.0, 0.0, 100.0}, std::tuple{137.0, 25.0, 70.0},
        std::tuple{-100.0, -50.0, 110.0}, std::tuple{45.0, 80.0, 90.0},
        std::tuple{-170.0, -85.0, 60.0}}) {
    const test::Image ref = test::reproject(eq, test::pannellumRay(yaw, pitch, hfov, w, h), w, h);
    const char* nodes[] = {"eq", "cube", "tiles"};
    for (int k = 0; k < 3; ++k) {
      const double p = test::psnr(ref, test::occView(t, nodes[k], Camera{yaw, pitch, hfov}, w, h));
      EXPECT_GT(p, 60.0) << nodes[k] << " at yaw " << yaw << " pitch " << pitch << " hfov " << hfov;
      worst[k] = std::min(worst[k], p);
    }
  }
  // The bound tells: the same view turned by a fifth of a degree, or with the pitch's sign
  // flipped, falls below it.
  const test::Image ref = test::reproject(eq, test::pannellumRay(30, 20, 90, w, h), w, h);
  EXPECT_LT(test::psnr(ref, test::occView(t, "eq", Camera{30.2, 20, 90}, w, h)), 60.0);
  EXPECT_LT(test::psnr(ref, test::occView(t, "eq", Camera{30, -20, 90}, w, h)), 30.0);
  std::printf(
      "worst PSNR against Pannellum's view of the equirect: equirect node %.1f dB, cube %.1f dB, "
      "multires %.1f dB\n",
      worst[0], worst[1], worst[2]);
}

struct Broken {
  const char* config;
  const char* error;  // the whole line after "config.json:"
};

TEST(Pannellum, ABrokenOrUnknownConfigIsOneErrorLineExitTwoAndNothingWritten) {
  const fs::path dir = writePhotos(test::scratchDir("pannellum"));
  const Broken cases[] = {
      {"[1, 2]", "1:1: error: $: a Pannellum config is a JSON object, got an array of 2"},
      {R"({"name": "x", "scenes2": {}})",
       "1:1: error: $: not a Pannellum config: no 'scenes', 'panorama', 'cubeMap' or 'multiRes'"},
      {"{\"panorama\": \"img/hall.exr\",\n \"yaw\": \"left\"}",
       "2:9: error: $.yaw: expected a number, got the string \"left\""},
      {R"({"scenes": {"a": {"panorma": "img/hall.exr"}}})",
       "1:18: error: $.scenes.a: no 'panorama' (an equirectangular scene needs its image); did you "
       "mean 'panorma'?"},
      {R"({"scenes": {"a": {"panorama": "img/hall.exr", "hotSpots": [{"yaw": 1, "pitch": 2, "type": "scene", "sceneId": "b"}]}}})",
       "1:111: error: $.scenes.a.hotSpots[0].sceneId: no scene 'b' (did you mean 'a'?)"},
      {R"({"scenes": {"hall": {"panorama": "img/hall.exr", "hotSpots": [{"yaw": 1, "pitch": 2, "type": "scene", "sceneId": "hal"}]}}})",
       "1:114: error: $.scenes.hall.hotSpots[0].sceneId: no scene 'hal' (did you mean 'hall'?)"},
      {R"({"type": "flat", "panorama": "img/hall.exr"})",
       "1:10: error: $.type: unknown panorama type 'flat' (equirectangular, cubemap or multires)"},
      {R"({"panorama": "https://example.org/p.jpg"})",
       "1:14: error: $.panorama: 'https://example.org/p.jpg' is a URL; occ import reads local "
       "files (download the images first)"},
      {R"({"type": "cubemap", "cubeMap": ["a", "b"]})",
       "1:32: error: $.cubeMap: expected the six faces (front, right, back, left, up, down), got "
       "an array of 2"},
      {R"({"panorama": "img/hall.exr", "pitch": 95})",
       "1:39: error: $.pitch: 95 is outside [-90, 90]"},
      {R"({"default": {"firstScene": "x"}, "scenes": {"a": {"panorama": "img/hall.exr"}}})",
       "1:28: error: $.default.firstScene: no scene 'x' (did you mean 'a'?)"},
      {"{\"panorama\": \"img/hall.exr\"",
       "1:28: error: the JSON value is not closed (a '}' or ']' missing)"},
  };
  for (const Broken& b : cases) {
    test::writeText(dir / "config.json", b.config);
    const test::Run r = test::runOcc(dir, "import pannellum config.json out");
    EXPECT_EQ(r.status, 2) << b.config;
    EXPECT_EQ(r.err, std::string("config.json:") + b.error + "\n") << b.config;
    EXPECT_FALSE(fs::exists(dir / "out")) << b.config;
  }
}

TEST(Pannellum, AMissingPhotoOrTileIsExitOneAndNothingWritten) {
  const fs::path dir = writePhotos(test::scratchDir("pannellum"));
  fs::remove(dir / "img/mr/2/u1_0.exr");
  test::writeText(dir / "config.json", R"({"default": {"firstScene": "a"}, "scenes": {
    "a": {"panorama": "img/hall.exr", "hotSpots": [{"yaw": 0, "pitch": 0, "type": "scene", "sceneId": "t"}]},
    "t": {"type": "multires", "multiRes": {"basePath": "img/mr", "path": "/%l/%s%y_%x", "extension": "exr",
          "tileResolution": 128, "maxLevel": 2, "cubeResolution": 256}}}})");
  test::Run r = test::runOcc(dir, "import pannellum config.json out");
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err, "occ import: " + (dir / "img/mr/2/u1_0.exr").string() +
                       ": no such file (named by $.scenes.t.multiRes.path)\n");
  EXPECT_FALSE(fs::exists(dir / "out"));
  // A tile that is there but is no image: found while assembling, after other faces were written.
  test::writeText(dir / "img/mr/2/u1_0.exr", "not an image");
  r = test::runOcc(dir, "import pannellum config.json out");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find(dir.string() + "/img/mr/2/u1_0.exr: "), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out")) << "left behind";
  // And when it works, a second import refuses to replace the tour without --force.
  fs::remove(dir / "img/mr/2/u1_0.exr");
  test::writePixels((dir / "img/mr/2/u1_0.exr").string(), 128, 128,
                    std::vector<float>(128 * 128 * 3, 0.5f));
  r = test::runOcc(dir, "import pannellum config.json out");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out, "wrote " + (dir / "out/tour.yaml").string() +
                       ": 2 nodes, 1 hotspot, 6 faces assembled from tiles, 0 warnings\n");
  r = test::runOcc(dir, "import pannellum config.json out");
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err,
            "occ import: " + (dir / "out/tour.yaml").string() + ": exists; --force replaces it\n");
  EXPECT_EQ(test::runOcc(dir, "import pannellum config.json out --force").status, 0);
}

TEST(Pannellum, OnePanoramaIsATourOfOneNodeNamedAfterTheConfig) {
  const fs::path dir = writePhotos(test::scratchDir("pannellum"));
  test::writeText(
      dir / "jordan.json",
      "\xEF\xBB\xBF{\"panorama\": \"img/hall.exr\", \"title\": \"Pond\", \"hfov\": 120}");
  const ImportResult r =
      importTour(ImportFormat::Pannellum, (dir / "jordan.json").string(), (dir / "o").string());
  EXPECT_TRUE(r.warnings.empty());
  const Tour t = test::importedTour(dir / "o");
  ASSERT_EQ(t.nodes.size(), 1u);
  EXPECT_EQ(t.nodes[0].id, "jordan");
  EXPECT_EQ(t.nodes[0].title, "Pond");
  EXPECT_EQ(t.nodes[0].view.fov, 120);
  EXPECT_EQ(t.nodes[0].transition.type, TransitionType::Cut);  // no sceneFadeDuration: no fade
}

}  // namespace
}  // namespace occ
