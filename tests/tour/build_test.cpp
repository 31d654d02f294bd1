// occ build's engine (engine/tour/build.hpp): the stamp decides, and only the stamp and the
// header: a second build converts nothing, a changed photo or option makes the map stale, a map
// made by any means that carries the stamp is up to date; the diagnostics the commands print;
// the horizon correction and the partial placement against Pannellum's own formulas.
#include "engine/tour/build.hpp"
#include "engine/maps/convert.hpp"
#include "tests/tour/photos.hpp"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>

namespace occ {
namespace {

namespace fs = std::filesystem;

const char* kTour = R"(occ_tour: 1
defaults:
  convert: {layout: cross, width: 128}
nodes:
  - id: a
    panorama: photos/a.exr
    hotspots: [{id: to-b, target: b, yaw: 0, pitch: 0}]
  - id: b
    panorama: {image: photos/b.exr}
    convert: {layout: octahedral, pixel_type: float}
    hotspots: [{id: to-a, target: a, yaw: 0, pitch: 0}]
  - id: plain
    map: maps/plain.exr
    hotspots: [{id: to-a, target: a, yaw: 0, pitch: 0}]
)";

Tour load(const fs::path& tourFile) {
  TourLoadOptions o;
  o.checkMapFiles = false;
  const TourLoad l = loadTour(tourFile.string(), o);
  EXPECT_TRUE(l.ok()) << joinDiagnostics(l.diagnostics);
  return l.tour;
}

fs::path setUp(const std::string& tourText = kTour) {
  const fs::path dir = test::scratchDir("build");
  test::writeEquirect((dir / "photos/a.exr").string(), 64, test::codedScene);
  test::writeEquirect((dir / "photos/b.exr").string(), 64,
                      [](const Vec3d& d) { return 2.0 * test::codedScene(d); });
  test::writeText(dir / "tour.yaml", tourText);
  return dir;
}

int toConvert(const Tour& t) {
  int n = 0;
  for (const auto& b : planBuild(t, false)) n += b.convert;
  return n;
}

// Moves a file's modification time by `seconds` (its content unchanged).
void touch(const fs::path& p, int seconds) {
  struct stat st {};
  ASSERT_EQ(::stat(p.c_str(), &st), 0);
  struct timespec times[2] = {st.st_atim, st.st_mtim};
  times[1].tv_sec += seconds;
  ASSERT_EQ(::utimensat(AT_FDCWD, p.c_str(), times, 0), 0);
}

TEST(Build, ASecondBuildConvertsNothing) {
  const fs::path dir = setUp();
  const Tour t = load(dir / "tour.yaml");
  ASSERT_EQ(t.nodes[0].mapAsWritten, ".occ-cache/tour/a.exr");
  EXPECT_EQ(t.nodes[0].map, (dir / ".occ-cache/tour/a.exr").string());
  const auto plan = planBuild(t, false);
  ASSERT_EQ(plan.size(), 2u);  // the plain map node is not the build's
  for (const auto& b : plan) {
    EXPECT_TRUE(b.convert);
    EXPECT_EQ(b.status.state, MapState::Missing);
    EXPECT_EQ(b.status.reason, "not built yet");
  }
  const BuildResult ra = buildNodeMap(t.nodes[0]);
  EXPECT_EQ(ra.layout.kind(), LayoutKind::Cross);
  EXPECT_NEAR(ra.layout.delta(), kTwoPi / 128, 1e-15);
  const BuildResult rb = buildNodeMap(t.nodes[1]);
  EXPECT_EQ(rb.layout.kind(), LayoutKind::Octahedral);
  EXPECT_EQ(rb.pixelType, PixelType::Float);
  const Tour again = load(dir / "tour.yaml");
  EXPECT_EQ(toConvert(again), 0);
  EXPECT_TRUE(builtMapStatus(again.nodes[0]).upToDate());
  EXPECT_TRUE(builtMapDiagnostics(again, Severity::Error).empty());
  // The stamp is the map's own attribute, and force converts all.
  const MapHeader h = readMapHeader(t.nodes[1].map);
  EXPECT_EQ(h.meta.createdBy, "occ build");
  EXPECT_EQ(h.meta.source.rfind("occ build 1; image \"../../photos/b.exr\" ", 0), 0u)
      << h.meta.source;
  EXPECT_NE(h.meta.source.find("; layout octahedral; width 128; pixel float"), std::string::npos)
      << h.meta.source;
  int forced = 0;
  for (const auto& b : planBuild(again, true)) forced += b.convert;
  EXPECT_EQ(forced, 2);
}

TEST(Build, APhotoOrAnOptionChangedMakesTheMapStale) {
  const fs::path dir = setUp();
  const Tour t = load(dir / "tour.yaml");
  buildNodeMap(t.nodes[0]);
  buildNodeMap(t.nodes[1]);
  touch(dir / "photos/a.exr", 2);
  BuiltMapStatus s = builtMapStatus(load(dir / "tour.yaml").nodes[0]);
  EXPECT_EQ(s.state, MapState::Stale);
  EXPECT_EQ(s.reason, "photo photos/a.exr changed since the map was built");
  touch(dir / "photos/a.exr", -2);  // back to the time it was built from: up to date again
  EXPECT_TRUE(builtMapStatus(load(dir / "tour.yaml").nodes[0]).upToDate());

  std::string edited = kTour;
  edited.replace(edited.find("layout: cross, width: 128"), 25, "layout: clover, width: 128");
  test::writeText(dir / "tour.yaml", edited);
  s = builtMapStatus(load(dir / "tour.yaml").nodes[0]);
  EXPECT_EQ(s.state, MapState::Stale);
  EXPECT_EQ(s.reason, "conversion options changed: layout clover (was layout cross)");
  // b sets its own layout but inherits the width: the width changed for it too.
  edited.replace(edited.find("width: 128"), 10, "width: 256");
  test::writeText(dir / "tour.yaml", edited);
  EXPECT_EQ(builtMapStatus(load(dir / "tour.yaml").nodes[1]).reason,
            "conversion options changed: width 256 (was width 128)");

  // Another photo under the node: stale, whatever the map says.
  edited.replace(edited.find("photos/a.exr"), 12, "photos/b.exr");
  test::writeText(dir / "tour.yaml", edited);
  EXPECT_EQ(builtMapStatus(load(dir / "tour.yaml").nodes[0]).reason,
            "it was built from other photos");
}

TEST(Build, AMapMadeByAnyMeansWithTheStampIsUpToDate) {
  const fs::path dir = setUp();
  const Tour t = load(dir / "tour.yaml");
  const TourNode& a = t.nodes[0];
  // Made by hand: the photo converted with the node's options, the stamp written in.
  EnvMap m = convert(loadPanoramaOrMap((dir / "photos/a.exr").string()),
                     Layout::fromWidth(LayoutKind::Cross, 128, defaultGuard(LayoutKind::Cross)));
  m.meta.source = *buildStamp(a);
  fs::create_directories(fs::path(a.map).parent_path());
  writeMap(m, a.map);
  EXPECT_TRUE(builtMapStatus(a).upToDate());
  // The same stamp on a map of another layout: the header decides.
  EnvMap wrong = convert(loadPanoramaOrMap((dir / "photos/a.exr").string()),
                         Layout::fromWidth(LayoutKind::Clover, 128, 4));
  wrong.meta.source = m.meta.source;
  writeMap(wrong, a.map);
  EXPECT_EQ(builtMapStatus(a).reason, "its header says layout clover, its stamp cross");
  // What occ convert writes (the photo's name) is no stamp.
  wrong.meta.source = "a.exr";
  writeMap(wrong, a.map);
  EXPECT_EQ(builtMapStatus(a).reason, "its occ:source ('a.exr') is not a stamp of occ build");
  // Not a map at all.
  test::writeText(a.map, "not an exr");
  EXPECT_EQ(builtMapStatus(a).state, MapState::Stale);
  EXPECT_NE(builtMapStatus(a).reason.find("the map does not load: "), std::string::npos);
}

TEST(Build, AMissingPhotoIsNamedAndNotConverted) {
  const fs::path dir = setUp();
  fs::remove(dir / "photos/b.exr");
  const Tour t = load(dir / "tour.yaml");
  const auto plan = planBuild(t, true);
  EXPECT_TRUE(plan[0].convert);
  EXPECT_FALSE(plan[1].convert);
  EXPECT_EQ(plan[1].status.state, MapState::SourceMissing);
  EXPECT_EQ(plan[1].status.reason, "photo photos/b.exr not found");
  try {
    buildNodeMap(t.nodes[1]);
    ADD_FAILURE() << "no error";
  } catch (const MapError& e) {
    EXPECT_STREQ(e.what(), "photos/b.exr: no such file");
  }
  EXPECT_FALSE(fs::exists(t.nodes[1].map));
}

TEST(Build, DiagnosticsNameTheNodeAndSayToRunOccBuild) {
  const fs::path dir = setUp();
  const std::string tourFile = (dir / "tour.yaml").string();
  Tour t = load(tourFile);
  buildNodeMap(t.nodes[0]);
  touch(dir / "photos/a.exr", 5);
  t = load(tourFile);
  const auto ds = builtMapDiagnostics(t, Severity::Warning);
  ASSERT_EQ(ds.size(), 2u);
  EXPECT_EQ(ds[0].str(),
            tourFile +
                ":6:15: warning: node 'a': map .occ-cache/tour/a.exr is out of date "
                "(photo photos/a.exr changed since the map was built); run 'occ build " +
                tourFile + "'");
  EXPECT_EQ(ds[0].code, "stale-map");
  EXPECT_EQ(ds[1].str(),
            tourFile +
                ":9:15: warning: node 'b': map .occ-cache/tour/b.exr is not built yet; "
                "run 'occ build " +
                tourFile + "'");
  EXPECT_EQ(ds[1].code, "missing-map");
  EXPECT_EQ(builtMapDiagnostics(t, Severity::Error, 1).size(), 1u);
  // Loading with the map check on: the missing one is a load error with the same advice.
  const TourLoad l = loadTour(tourFile);
  ASSERT_FALSE(l.ok());
  ASSERT_EQ(l.diagnostics.size(), 2u) << joinDiagnostics(l.diagnostics);  // b, and plain's map
  EXPECT_EQ(l.diagnostics[0].str(),
            tourFile + ":9:15: error: node 'b': map not built yet (looked for " +
                (dir / ".occ-cache/tour/b.exr").string() + "); run 'occ build " + tourFile + "'");
}

TEST(Build, TheCachePathIsSafeForEveryId) {
  EXPECT_EQ(buildCachePath("tours/home.yaml", "hall"), ".occ-cache/home/hall.exr");
  EXPECT_EQ(buildCachePath("t.yaml", "Hall_2.b-c"), ".occ-cache/t/Hall_2.b-c.exr");
  const std::string a = buildCachePath("t.yaml", "a/b"), b = buildCachePath("t.yaml", "a_b");
  EXPECT_EQ(a.rfind(".occ-cache/t/a_b-", 0), 0u) << a;
  EXPECT_NE(a, b);
  EXPECT_NE(buildCachePath("t.yaml", "a?b"), a);
  const std::string dots = buildCachePath("t.yaml", "..");
  EXPECT_EQ(dots.find(".."), std::string::npos) << dots;
  EXPECT_EQ(fs::path(dots).parent_path(), fs::path(".occ-cache/t"));
  EXPECT_NE(buildCachePath("t.yaml", "caf\xc3\xa9"), buildCachePath("t.yaml", "caf\xc3\xa8"));
}

TEST(Build, ShellQuotingAndJobLinesAreSelfContained) {
  EXPECT_EQ(shellQuote("it's"), "'it'\\''s'");
  const fs::path dir = setUp();
  const Tour t = load(dir / "tour.yaml");
  EXPECT_EQ(buildJobLine("/opt/occ/bin/occ", (dir / "tour.yaml").string(), t.nodes[1]),
            "'/opt/occ/bin/occ' build '" + (dir / "tour.yaml").string() + "' --node 'b'");
  EXPECT_EQ(buildJobLine("/usr/bin/occ", (dir / "tour.yaml").string(), t.nodes[0], 2.5, true),
            "'/usr/bin/occ' build '" + (dir / "tour.yaml").string() +
                "' --node 'a' --force --max-memory 2.5");
}

// A photo of w x h pixels spanning vfov degrees, its value the pixel's pitch above the photo's
// centre in degrees plus 100, built as the one node of a tour with the given panorama keys: the
// map (latlong, float).
EnvMap buildPitchPhoto(int w, int h, double vfov, const std::string& panorama) {
  const fs::path dir = test::scratchDir("build");
  std::vector<float> rgb(std::size_t(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)
        rgb[(std::size_t(y) * w + x) * 3 + c] = float(100.0 + vfov * (0.5 - (y + 0.5) / h));
  test::writePixels((dir / "photo.exr").string(), w, h, rgb);
  test::writeText(dir / "tour.yaml",
                  "occ_tour: 1\nnodes:\n  - id: p\n    panorama: {image: "
                  "photo.exr" +
                      panorama +
                      "}\n    convert: {layout: latlong, "
                      "pixel_type: float}\n");
  const Tour t = load(dir / "tour.yaml");
  buildNodeMap(t.nodes[0]);
  return readMap(t.nodes[0].map);
}

// The red value of map m in the direction (yaw, pitch), degrees.
float valueAt(const EnvMap& m, double yaw, double pitch) {
  const Vec2d px = m.layout.toPixel(viewDirection(degToRad(yaw), degToRad(pitch)));
  return m.texel(int(px.x), int(px.y))[0];
}

TEST(Build, TheHorizonCorrectionIsAppliedInTheConversion) {
  const EnvMap m = buildPitchPhoto(256, 128, 180, ", horizon: {pitch: 10, roll: 0}");
  auto at = [&](double yaw, double pitch) { return valueAt(m, yaw, pitch); };
  // Pitched up 10 degrees: the levelled forward is what the photo has 10 degrees below its
  // centre, the levelled back what it has 10 above its back (horizonRotation; its Pannellum
  // check is tests/geometry).
  EXPECT_NEAR(at(0, 0), 90.0, 1.0);
  EXPECT_NEAR(at(180, 0), 110.0, 1.0);
  EXPECT_NEAR(at(90, 0), 100.0, 1.0);
  EXPECT_DOUBLE_EQ(m.meta.horizonPitchDeg, 10.0);
}

TEST(Build, APartialPhotoIsPlacedAtItsVerticalOffset) {
  // 90 x 45 degrees, 128 x 64 pixels, centred 20 degrees above the horizon.
  const EnvMap m = buildPitchPhoto(128, 64, 45, ", hfov: 90, vfov: 45, v_offset: 20");
  auto at = [&](double yaw, double pitch) { return valueAt(m, yaw, pitch); };
  EXPECT_NEAR(at(0, 20), 100.0, 0.6);   // the photo's centre
  EXPECT_NEAR(at(10, 35), 115.0, 0.6);  // 15 degrees above it
  EXPECT_NEAR(at(-30, 0), 80.0, 0.6);   // 20 below it
  EXPECT_EQ(at(0, -5), 0.0f);           // below its bottom edge (20 - 22.5)
  EXPECT_EQ(at(0, 45), 0.0f);           // above its top edge (42.5)
  EXPECT_EQ(at(60, 20), 0.0f);          // beyond its side (45)
}

}  // namespace
}  // namespace occ
