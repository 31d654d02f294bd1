// occ import marzipano: a data.js as the Marzipano Tool writes it, with cube tiles made here from
// Marzipano's own face geometry (Cube.js: a tile's vertices (x, y, -0.5) turned by the face's
// rotateX then rotateY); the tour it becomes, its views against Marzipano's RectilinearView over
// the plain equirect of the same scene, the tiles' pixels kept exactly, and broken configs.
#include "tests/author/author_test_util.hpp"

#include <gtest/gtest.h>

namespace occ {
namespace {

namespace fs = std::filesystem;
using test::codedScene;

// Pixel (x, y) (continuous, centres at +0.5) of an n x n face of Marzipano's cube, by letter.
Vec3d marzipanoFace(char face, double x, double y, int n) {
  double rx = 0, ry = 0;  // Cube.js faceRotation
  if (face == 'b') ry = kPi;
  if (face == 'l') ry = kHalfPi;
  if (face == 'r') ry = -kHalfPi;
  if (face == 'u') rx = kHalfPi;
  if (face == 'd') rx = -kHalfPi;
  Vec3d v{x / n - 0.5, 0.5 - y / n, -0.5};
  v = {v.x, v.y * std::cos(rx) - v.z * std::sin(rx),
       v.y * std::sin(rx) + v.z * std::cos(rx)};  // rotateX
  v = {v.z * std::sin(ry) + v.x * std::cos(ry), v.y,
       v.z * std::cos(ry) - v.x * std::sin(ry)};  // rotateY
  return glm::normalize(v);
}

// The highest level (index 2: 128 pixels, 2 x 2 tiles of 64) of a scene's faces.
void writeTiles(const fs::path& dir, const std::string& id, const std::string& ext) {
  for (char f : std::string("fudlrb"))
    for (int ty = 0; ty < 2; ++ty)
      for (int tx = 0; tx < 2; ++tx)
        test::writeImageOf((dir / "tiles" / id / "2" / std::string(1, f) / std::to_string(ty) /
                            (std::to_string(tx) + ext))
                               .string(),
                           64, 64, codedScene, [=](double x, double y) {
                             return marzipanoFace(f, x + 64 * tx, y + 64 * ty, 128);
                           });
}

const char* kData = R"(/*
 * Written by the Marzipano Tool.
 */
var data = {
  "scenes": [
    {
      "id": "0-lobby",
      "name": "Lobby",
      "levels": [
        {"tileSize": 32, "size": 32, "fallbackOnly": true},
        {"tileSize": 64, "size": 64},
        {"tileSize": 64, "size": 128}
      ],
      "faceSize": 128,
      "initialViewParameters": {"yaw": 0.5, "pitch": 0.3, "fov": 1.2},
      "linkHotspots": [{"yaw": -1.2, "pitch": 0.1, "rotation": 0.7853981633974483, "target": "1-roof"}],
      "infoHotspots": [{"yaw": 2.0, "pitch": -0.25, "title": "Clock", "text": "Since 1901."}]
    },
    {
      "id": "1-roof",
      "name": "Roof",
      "levels": [{"tileSize": 64, "size": 64}, {"tileSize": 64, "size": 128}],
      "faceSize": 128,
      "initialViewParameters": {"yaw": -3.0, "pitch": -0.2, "fov": 1.5707963267948966},
      "linkHotspots": [{"yaw": 0, "pitch": 0, "rotation": 0, "target": "0-lobby"}],
      "infoHotspots": []
    }
  ],
  "name": "Station",
  "settings": {"mouseViewMode": "drag", "autorotateEnabled": true, "fullscreenButton": false, "viewControlButtons": false}
};
)";

TEST(Marzipano, TheToolsExportBecomesATour) {
  const fs::path dir = test::scratchDir("marzipano");
  writeTiles(dir, "0-lobby", ".exr");
  // The roof's level is index 1 of its own list: its tiles are at z = 1.
  for (const auto& e : fs::recursive_directory_iterator(dir / "tiles/0-lobby"))
    if (e.is_regular_file()) {
      const fs::path rel = fs::relative(e.path(), dir / "tiles/0-lobby");
      const fs::path to = dir / "tiles/1-roof/1" / fs::relative(rel, "2");
      fs::create_directories(to.parent_path());
      fs::copy_file(e.path(), to);
    }
  test::writeText(dir / "data.js", kData);
  ImportOptions o;
  o.marzipanoTiles = "tiles/{id}/{z}/{f}/{y}/{x}.exr";
  const ImportResult r =
      importTour(ImportFormat::Marzipano, (dir / "data.js").string(), (dir / "out").string(), o);
  EXPECT_EQ(r.facesAssembled, 12);
  const Tour t = test::importedTour(dir / "out");
  EXPECT_EQ(t.title, "Station");
  ASSERT_EQ(t.nodes.size(), 2u);
  EXPECT_EQ(t.nodes[t.start].id, "0-lobby");
  const TourNode& lobby = t.nodes[0];
  EXPECT_EQ(lobby.title, "Lobby");
  EXPECT_NEAR(lobby.view.yaw, 28.64788976, 1e-7);
  EXPECT_NEAR(lobby.view.pitch, -17.18873385, 1e-7);  // Marzipano's pitch is positive down
  // fov 1.2 rad vertical = 68.755 degrees; horizontal at 16:9: 2 atan(tan(34.377) 16/9).
  EXPECT_NEAR(lobby.view.fov, 101.1456435, 1e-6);
  EXPECT_EQ(lobby.transition.type, TransitionType::Blend);
  EXPECT_EQ(lobby.transition.duration, 1.0);
  ASSERT_TRUE(lobby.autorotate);
  EXPECT_NEAR(lobby.autorotate->speed, 1.718873385, 1e-8);
  EXPECT_EQ(lobby.autorotate->after, 3.0);
  EXPECT_EQ(lobby.limits.fovMax, 120);
  ASSERT_EQ(lobby.hotspots.size(), 2u);
  const Hotspot& up = lobby.hotspots[0];
  EXPECT_EQ(up.id, "to-1-roof");
  EXPECT_EQ(up.target, "1-roof");
  EXPECT_NEAR(up.yaw, -68.75493542, 1e-7);
  EXPECT_NEAR(up.pitch, -5.729577951, 1e-8);
  // Arrival: the target's initialViewParameters, as the Tool's switchScene sets them.
  EXPECT_NEAR(*up.targetView.yaw, -171.8873385, 1e-6);
  EXPECT_NEAR(*up.targetView.pitch, 11.45915590, 1e-7);
  EXPECT_EQ(*up.targetView.fov, 120);  // 90 vertical is 121.3 horizontal at 16:9: the Tool's limit
  const Hotspot& clock = lobby.hotspots[1];
  EXPECT_EQ(clock.id, "info-1");
  EXPECT_EQ(clock.title, "Clock");
  EXPECT_EQ(clock.text, "Since 1901.");
  EXPECT_NEAR(clock.pitch, 14.32394488, 1e-7);
  std::vector<std::string> warnings;
  for (const auto& w : r.warnings) warnings.push_back(w.message);
  EXPECT_EQ(warnings,
            (std::vector<std::string>{
                "$.settings.mouseViewMode: not carried over (a control of the Tool's page)",
                "$.settings.fullscreenButton: not carried over (a control of the Tool's page)",
                "$.settings.viewControlButtons: not carried over (a control of the Tool's page)",
                "$.scenes[0].linkHotspots[0].rotation: not carried over (the rotation of the "
                "link's arrow icon)"}));
  EXPECT_EQ(r.warnings[3].line, 16);

  // The view Marzipano shows at the node's initial parameters, and a few more.
  const test::Image eq = test::equirectOf(1024, codedScene);
  const int w = 320, h = 180;
  for (const auto& [yaw, pitch, fov] :
       {std::tuple{0.5, 0.3, 1.2}, std::tuple{-2.5, -1.0, 0.9}, std::tuple{1.7, 1.3, 1.5}}) {
    const test::Image ref = test::reproject(eq, test::marzipanoRay(yaw, pitch, fov, w, h), w, h);
    const Camera c{radToDeg(yaw), -radToDeg(pitch), horizontalFov(radToDeg(fov), double(w) / h)};
    const double p = test::psnr(ref, test::occView(t, "0-lobby", c, w, h));
    EXPECT_GT(p, 60.0) << yaw << " " << pitch << " " << fov;
    std::printf(
        "yaw %.1f pitch %.1f fov %.1f rad: %.1f dB against Marzipano's view of the equirect\n", yaw,
        pitch, fov, p);
    // Marzipano's pitch taken as occ's (no sign change) is another view.
    EXPECT_LT(test::psnr(ref, test::occView(t, "0-lobby", Camera{c.yaw, -c.pitch, c.fov}, w, h)),
              30.0);
  }
}

TEST(Marzipano, EightBitTilesAreAssembledExactly) {
  const fs::path dir = test::scratchDir("marzipano");
  // Tiles in the Tool's layout as PNG (JPEG would re-encode): values k / 255 with k = x + y.
  for (char f : std::string("fudlrb"))
    for (int ty = 0; ty < 2; ++ty)
      for (int tx = 0; tx < 2; ++tx) {
        std::vector<float> px(64 * 64 * 3);
        for (int y = 0; y < 64; ++y)
          for (int x = 0; x < 64; ++x)
            for (int c = 0; c < 3; ++c)
              px[(y * 64 + x) * 3 + c] =
                  float(((x + 64 * tx + y + 64 * ty) / 2 + c * 20) % 256) / 255.0f;
        test::writePixels((dir / "app/tiles/s/1" / std::string(1, f) / std::to_string(ty) /
                           (std::to_string(tx) + ".png"))
                              .string(),
                          64, 64, px, OIIO::TypeDesc::UINT8);
      }
  test::writeText(
      dir / "app/data.js",
      R"(var data = {"scenes": [{"id": "s", "levels": [{"tileSize": 64, "size": 64}, {"tileSize": 64, "size": 128}]}]};)");
  const test::Run run = test::runOcc(
      dir, "import marzipano app/data.js out --tiles 'tiles/{id}/{z}/{f}/{y}/{x}.png'");
  ASSERT_EQ(run.status, 0) << run.err;
  auto in = OIIO::ImageInput::open((dir / "out/faces/s/left.png").string());
  ASSERT_TRUE(in);
  EXPECT_EQ(in->spec().format, OIIO::TypeDesc::UINT8);
  std::vector<unsigned char> face(128 * 128 * 3);
  ASSERT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, face.data()));
  int wrong = 0;
  for (int y = 0; y < 128; ++y)
    for (int x = 0; x < 128; ++x)
      for (int c = 0; c < 3; ++c)
        wrong += face[(y * 128 + x) * 3 + c] != ((x + y) / 2 + c * 20) % 256;
  EXPECT_EQ(wrong, 0);
}

TEST(Marzipano, ABrokenConfigIsOneErrorLineExitTwoAndNothingWritten) {
  const fs::path dir = test::scratchDir("marzipano");
  const std::pair<const char*, const char*> cases[] = {
      {"{\"scenes\": []}",
       "data.js:1:1: error: expected 'var data = {...};' (a Marzipano data.js)"},
      {"var data = {\"name\": \"x\"};",
       "data.js:1:12: error: $: not a Marzipano data.js: no 'scenes'"},
      {"var data = {\"scenes\": [{\"name\": \"a\"}]};",
       "data.js:1:24: error: $.scenes[0]: a scene needs an id"},
      {"var data = {\"scenes\": [{\"id\": \"a\", \"levels\": [{\"tileSize\": 8, \"size\": 8}],\n"
       " \"linkHotspots\": [{\"yaw\": 0, \"pitch\": 0, \"target\": \"b\"}]}]};",
       "data.js:2:52: error: $.scenes[0].linkHotspots[0].target: no scene 'b' (did you mean 'a'?)"},
      {"var data = {\"scenes\": [{\"id\": \"a\"}]};",
       "data.js:1:24: error: $.scenes[0]: no 'levels' (the cube tiles occ assembles)"},
      {"var data = {\"scenes\": [{\"id\": \"a\", \"levels\": [{\"tileSize\": 8, \"size\": 8}], "
       "\"initialViewParameters\": {\"fov\": \"wide\"}}]};",
       "data.js:1:109: error: $.scenes[0].initialViewParameters.fov: expected a number, got the "
       "string \"wide\""},
  };
  for (const auto& [text, error] : cases) {
    test::writeText(dir / "data.js", text);
    const test::Run r = test::runOcc(dir, "import marzipano data.js out");
    EXPECT_EQ(r.status, 2) << text;
    EXPECT_EQ(r.err, std::string(error) + "\n") << text;
    EXPECT_FALSE(fs::exists(dir / "out"));
  }
  // Tiles that are not there: exit 1, nothing written.
  test::writeText(
      dir / "data.js",
      "var data = {\"scenes\": [{\"id\": \"a\", \"levels\": [{\"tileSize\": 8, \"size\": 8}]}]};");
  const test::Run r = test::runOcc(dir, "import marzipano data.js out");
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err, "occ import: " + (dir / "tiles/a/0/f/0/0.jpg").string() +
                       ": no such file (named by $.scenes[0].levels[0])\n");
  EXPECT_FALSE(fs::exists(dir / "out"));
}

}  // namespace
}  // namespace occ
