// The worked example of docs/tour-format.md end to end: the outdoor photographs (fetched by
// tools/setup.sh), tours/outdoors/photos.yaml with panorama: nodes, occ build, occ lint, and
// occ play of tours/outdoors/photos-walk.yaml; in a scratch copy, so that the checkout gets no
// cache folder.
#include "tests/tour/photos.hpp"

#include <gtest/gtest.h>

namespace occ {
namespace {

namespace fs = std::filesystem;

TEST(WorkedExample, PhotosBuildLintAndPlay) {
  const fs::path src = fs::path(OCC_SOURCE_DIR) / "tours/outdoors";
  for (const char* n : {"courtyard", "city", "forest"})
    if (!fs::exists(src / "source" / (std::string(n) + ".exr")))
      GTEST_SKIP() << "tours/outdoors/source/ has no photographs (tools/setup.sh fetches them)";
  const fs::path dir = test::scratchDir("worked_example");
  fs::create_directories(dir / "source");
  for (const char* n : {"courtyard", "city", "forest"})
    fs::copy_file(src / "source" / (std::string(n) + ".exr"),
                  dir / "source" / (std::string(n) + ".exr"));
  fs::copy_file(src / "photos.yaml", dir / "photos.yaml");
  fs::copy_file(src / "photos-walk.yaml", dir / "photos-walk.yaml");

  test::Run r = test::runOcc(dir, "lint photos.yaml");
  EXPECT_EQ(r.status, 1);  // nothing built yet: lint says what to do
  EXPECT_NE(r.out.find("node 'courtyard': map not built yet"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("run 'occ build photos.yaml'"), std::string::npos) << r.out;
  r = test::runOcc(dir, "build photos.yaml");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(test::lastLine(r.out), "3 converted, 0 up to date");
  EXPECT_NE(r.out.find("converted forest -> .occ-cache/photos/forest.exr: octahedral"),
            std::string::npos)
      << r.out;
  r = test::runOcc(dir, "build photos.yaml");
  EXPECT_EQ(r.out, "0 converted, 3 up to date\n");
  r = test::runOcc(dir, "lint photos.yaml");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(r.out, "photos.yaml: 0 errors, 0 warnings\n");
  r = test::runOcc(dir, "play photos-walk.yaml --out shots --quiet");
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_EQ(r.err, "");
  for (const char* shot : {"courtyard.png", "city.png", "forest.png"})
    EXPECT_TRUE(fs::exists(dir / "shots" / shot)) << shot;
}

}  // namespace
}  // namespace occ
