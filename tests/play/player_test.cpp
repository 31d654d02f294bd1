// The step runner on a tour of constant-colour in-memory maps (no map file is read): timed steps
// last whole frames and land on their goal, transitions show in pixels and expectations, files
// are written where the script says, goldens round-trip, failures say what was expected and seen.
#include "engine/play/player.hpp"

#include "engine/render/tonemap.hpp"
#include "engine/tour/transition.hpp"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;

namespace {

// Maps named "cVALUE.exr" are a constant radiance VALUE in every channel; "gVALUE.exr" add a
// ramp over the texels, so that what a frame shows depends on the camera.
occ::MapSource constantMaps() {
  occ::MapSource s;
  const occ::Layout layout = occ::Layout::fromDelta(occ::LayoutKind::Cross, 0.1, occ::kRenderGuard);
  s.estimateBytes = [layout](const std::string&) { return occ::loadPeakBytesEstimate(layout); };
  s.load = [layout](const std::string& path) {
    const std::string stem = fs::path(path).stem().string();
    const float v = std::stof(stem.substr(1));
    occ::EnvMap m = occ::EnvMap::allocate(layout);
    for (size_t k = 0; k < m.rgb.size(); ++k)
      m.rgb[k] = stem[0] == 'g' ? v + 0.01f * float((k / 3) % 101) : v;
    return m;
  };
  return s;
}

constexpr const char* kTour = R"(occ_tour: 1
start: a
defaults:
  transition: {type: blend, duration: 1.0}
nodes:
  - id: a
    map: c0.25.exr
    hotspots:
      - {id: to-b, target: b, yaw: 0, pitch: 0}
      - {id: note, text: "A note", yaw: 30, pitch: 0}
      - {id: behind, text: "Behind", yaw: 180, pitch: 0}
  - id: b
    map: c4.exr
    view: {yaw: 90}
    hotspots:
      - {id: to-a, target: a, yaw: -90, pitch: 0}
)";

struct Fixture {
  fs::path dir;
  occ::Script script;
  std::shared_ptr<const occ::Tour> tour;
  std::unique_ptr<occ::NodeCache> cache;
  std::unique_ptr<occ::Session> session;

  Fixture(const std::string& name, const std::string& steps, double fps = 10.0,
          const std::string& tourText = kTour) {
    dir = fs::path(OCC_TEST_TMP) / ("play-" + name);
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::ofstream(dir / "tour.yaml") << tourText;
    const std::string text = "occ_script: 1\ntour: tour.yaml\nsize: [32, 18]\nfps: " +
                             std::to_string(fps) + "\nquality: balanced\nsteps:\n" + steps;
    const std::string path = (dir / "script.yaml").string();
    std::ofstream(path) << text;
    occ::ScriptLoad l = occ::loadScript(path);
    if (!l.ok()) throw std::runtime_error(occ::joinDiagnostics(l.diagnostics));
    script = l.script;
    occ::TourLoadOptions to;
    to.checkMapFiles = false;
    tour = std::make_shared<const occ::Tour>(occ::loadTourOrThrow((dir / "tour.yaml").string(), to));
    std::vector<std::string> maps;
    for (const auto& n : tour->nodes) maps.push_back(n.map);
    occ::NodeCacheOptions co;
    co.source = constantMaps();
    co.background = false;
    cache = std::make_unique<occ::NodeCache>(maps, co);
    session = std::make_unique<occ::Session>(tour, *cache);
  }

  occ::Player player(occ::PlayOptions o = {}) {
    if (o.outDir.empty()) o.outDir = (dir / "out").string();
    return occ::Player(script, *session, *cache, o);
  }
};

std::vector<occ::StepResult> runAll(occ::Player& p) {
  std::vector<occ::StepResult> out;
  while (!p.done()) out.push_back(p.runStep());
  return out;
}

std::vector<float> readExr(const std::string& path, int& w, int& h) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) return {};
  w = in->spec().width;
  h = in->spec().height;
  std::vector<float> px(std::size_t(w) * h * 3);
  in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, px.data());
  in->close();
  return px;
}

TEST(Player, TimedLookLastsWholeFramesAndLandsOnItsGoal) {
  Fixture f("look", "  - look: {yaw: 75, pitch: -5, duration: 1.0}\n  - expect: {yaw: [75, 75], pitch: [-5, -5]}\n");
  occ::Player p = f.player();
  // One call of advanceFrame is one frame: the 1 s look at 10 fps ends in the tenth call.
  for (int i = 1; i <= 9; ++i) {
    EXPECT_TRUE(p.advanceFrame().empty()) << "frame " << i;
    EXPECT_NEAR(p.time(), 0.1 * i, 1e-12);
  }
  const auto done = p.advanceFrame();
  ASSERT_EQ(done.size(), 1u);
  EXPECT_TRUE(done[0].ok) << done[0].message;
  EXPECT_NEAR(done[0].time, 1.0, 1e-12);
  EXPECT_EQ(f.session->camera().yaw, 75.0);
  EXPECT_EQ(f.session->camera().pitch, -5.0);
  EXPECT_EQ(done[0].message, "a yaw 75.0 pitch -5.0 fov 90.0");
  const auto r = p.runStep();
  EXPECT_TRUE(r.ok) << r.message;
  EXPECT_TRUE(p.done());
}

TEST(Player, DurationsRoundToWholeFrames) {
  // 0.26 s at 10 fps is 3 frames; 0.04 s is none (a jump).
  Fixture f("round", "  - wait: 0.26\n  - look: {yaw: 20, duration: 0.04}\n");
  occ::Player p = f.player();
  EXPECT_NEAR(p.runStep().time, 0.3, 1e-12);
  const auto r = p.runStep();
  EXPECT_NEAR(r.time, 0.3, 1e-12);
  EXPECT_EQ(f.session->camera().yaw, 20.0);
}

TEST(Player, AsyncLookRunsUnderTheFollowingSteps) {
  Fixture f("async", "  - look: {yaw: 40, duration: 1.0, async: true}\n  - expect: {yaw: [0, 0]}\n"
                     "  - wait: 0.5\n  - expect: {yaw: [19.999, 20.001]}\n  - wait: 0.5\n"
                     "  - expect: {yaw: [39.999, 40.001]}\n");
  occ::Player p = f.player();
  const auto rs = runAll(p);
  ASSERT_EQ(rs.size(), 6u);  // every step ran, none stopped playback
  for (const auto& r : rs) EXPECT_TRUE(r.ok) << r.index << ": " << r.message;
}

TEST(Player, FollowBlendsInLinearHdrAndExpectationsSeeTheTransition) {
  Fixture f("follow",
            "  - expect_pixel: {at: [3, 4], rgb: [0.25, 0.25, 0.25], tolerance: 1e-5}\n"
            "  - follow: to-b\n"
            "  - expect: {node: b, in_transition: true}\n"
            "  - wait: 0.5\n"
            // Halfway: smoothstep(0.5) = 0.5, so (0.25 + 4) / 2.
            "  - expect_pixel: {at: [31, 17], rgb: [2.125, 2.125, 2.125], tolerance: 1e-4}\n"
            "  - wait: 0.6\n"
            "  - expect: {node: b, yaw: [-1, 1], in_transition: false}\n"
            "  - expect_pixel: {at: [0, 0], rgb: [4, 4, 4], tolerance: 1e-5}\n");
  occ::Player p = f.player();
  const auto rs = runAll(p);
  ASSERT_EQ(rs.size(), 8u);
  for (const auto& r : rs) EXPECT_TRUE(r.ok) << r.index << ": " << r.message;
  EXPECT_EQ(p.frame().width, 32);
  EXPECT_EQ(p.frame().height, 18);
}

TEST(Player, FailedExpectationsSayWhatWasExpectedAndSeenAndPlaybackGoesOn) {
  Fixture f("fail",
            "  - expect: {node: b, fov: [10, 20]}\n"
            "  - expect_pixel: {at: [1, 2], rgb: [1, 0.25, 0.25], tolerance: 0.1}\n"
            "  - expect: {visible: [to-b, behind]}\n"
            "  - expect: {selected: note}\n"
            "  - goto: b\n");
  occ::Player p = f.player();
  const auto rs = runAll(p);
  ASSERT_EQ(rs.size(), 5u);
  EXPECT_FALSE(rs[0].ok);
  EXPECT_FALSE(rs[0].fatal);
  EXPECT_EQ(rs[0].message, "expected node 'b', fov in [10, 20]; saw a yaw 0.0 pitch 0.0 fov 90.0");
  EXPECT_FALSE(rs[1].ok);
  EXPECT_EQ(rs[1].message,
            "expected pixel (1, 2) = [1, 0.25, 0.25] +- 0.1 (linear), saw [0.25, 0.25, 0.25] (off "
            "by 0.75); a yaw 0.0 pitch 0.0 fov 90.0");
  EXPECT_FALSE(rs[2].ok);
  EXPECT_EQ(rs[2].message,
            "expected hotspot 'behind' on screen (on screen: 'to-b', 'note'); saw a yaw 0.0 pitch "
            "0.0 fov 90.0");
  EXPECT_FALSE(rs[3].ok);
  EXPECT_EQ(rs[3].message, "expected 'note' selected; saw a yaw 0.0 pitch 0.0 fov 90.0");
  EXPECT_TRUE(rs[4].ok) << rs[4].message;  // failed expectations change nothing
  EXPECT_EQ(f.session->node().id, "b");
}

TEST(Player, FollowingAnUnknownOrInfoHotspotStopsPlayback) {
  {
    // 'to-a' is a hotspot of the tour (node b), so the script loads; node a has none of it.
    Fixture f("unknown", "  - follow: to-a\n  - wait: 1\n");
    occ::Player p = f.player();
    const auto r = p.runStep();
    EXPECT_FALSE(r.ok);
    EXPECT_TRUE(r.fatal);
    EXPECT_EQ(r.message, "node 'a' has no hotspot 'to-a' (did you mean 'to-b'?)");
    EXPECT_TRUE(p.done());
    EXPECT_EQ(p.nextStep(), 1);
  }
  {
    Fixture f("info", "  - follow: note\n");
    occ::Player p = f.player();
    const auto r = p.runStep();
    EXPECT_TRUE(r.fatal);
    EXPECT_EQ(r.message,
              "hotspot 'note' of node 'a' is an info hotspot, not a link (click it to select it)");
  }
}

TEST(Player, ClickFollowsTheLinkUnderThePixelAndSelectsInfoHotspots) {
  // At fov 90 over 32 pixels, yaw 30 is at x = 16 + 16 tan(30 deg) = 25.2.
  Fixture f("click",
            "  - click: [0, 0]\n"
            "  - expect: {selected: null, node: a}\n"
            "  - click: [25, 9]\n"
            "  - expect: {selected: note, node: a}\n"
            "  - click: [16, 9]\n"
            "  - expect: {node: b, in_transition: true, selected: null}\n");
  occ::Player p = f.player();
  const auto rs = runAll(p);
  ASSERT_EQ(rs.size(), 6u);
  for (const auto& r : rs) EXPECT_TRUE(r.ok) << r.index << ": " << r.message;
  EXPECT_EQ(rs[0].message, "nothing at (0, 0); a yaw 0.0 pitch 0.0 fov 90.0");
  EXPECT_EQ(rs[2].message, "picked 'note' (info); a yaw 0.0 pitch 0.0 fov 90.0, selected 'note'");
  EXPECT_EQ(rs[4].message.rfind("picked 'to-b' to b; b yaw 0.0", 0), 0u) << rs[4].message;
}

TEST(Player, SnapshotAndRecordWriteWhereTheScriptSays) {
  Fixture f("files",
            "  - snapshot: shots/a.png\n"
            "  - snapshot: shots/a.exr\n"
            "  - record: {duration: 0.3, to: rec/f-%03d.exr}\n"
            "  - record: {duration: 0.2, to: rec/p%d.png}\n");
  occ::Player p = f.player();
  const auto rs = runAll(p);
  ASSERT_EQ(rs.size(), 4u);
  for (const auto& r : rs) ASSERT_TRUE(r.ok) << r.index << ": " << r.message;
  const fs::path out = f.dir / "out";
  EXPECT_TRUE(fs::exists(out / "shots" / "a.png"));
  int w = 0, h = 0;
  const auto px = readExr((out / "shots" / "a.exr").string(), w, h);
  ASSERT_EQ(w, 32);
  ASSERT_EQ(h, 18);
  EXPECT_NEAR(px[3 * (5 * 32 + 7) + 1], 0.25f, 1e-6);  // linear, not tone-mapped
  ASSERT_EQ(rs[2].written.size(), 3u);
  EXPECT_EQ(rs[2].framesRendered, 3);
  for (const char* name : {"f-000.exr", "f-001.exr", "f-002.exr", "p0.png", "p1.png"})
    EXPECT_TRUE(fs::exists(out / "rec" / name)) << name;
  EXPECT_FALSE(fs::exists(out / "rec" / "f-003.exr"));
  EXPECT_NEAR(rs[3].time, 0.5, 1e-12);
  ASSERT_EQ(p.snapshots().size(), 2u);
  EXPECT_EQ(p.snapshots()[0].label, "shots/a.png (a)");
  EXPECT_EQ(p.snapshots()[0].width, 32);
  EXPECT_EQ(p.snapshots()[0].rgb8.size(), 32u * 18u * 3u);
}

TEST(Player, GoldenImagesRoundTripAndAMismatchWritesADifferenceImage) {
  const std::string steps = "  - expect_image: {golden: golden/a.exr, max_rmse: 0.001}\n";
  {
    Fixture f("golden", steps);
    occ::PlayOptions o;
    o.updateGoldens = true;
    occ::Player p = f.player(o);
    const auto r = p.runStep();
    ASSERT_TRUE(r.ok) << r.message;
    EXPECT_TRUE(fs::exists(f.dir / "golden" / "a.exr"));
    // Fixture() below would wipe the folder: keep the golden aside.
    fs::copy_file(f.dir / "golden" / "a.exr", fs::path(OCC_TEST_TMP) / "play-golden-a.exr",
                  fs::copy_options::overwrite_existing);
  }
  auto withGolden = [&](const std::string& name, const std::string& s) {
    auto f = std::make_unique<Fixture>(name, s);
    fs::create_directories(f->dir / "golden");
    fs::copy_file(fs::path(OCC_TEST_TMP) / "play-golden-a.exr", f->dir / "golden" / "a.exr");
    return f;
  };
  {
    auto f = withGolden("golden-same", steps);
    occ::Player p = f->player();
    const auto r = p.runStep();
    EXPECT_TRUE(r.ok) << r.message;
    ASSERT_TRUE(r.rmse.has_value());
    EXPECT_EQ(*r.rmse, 0.0);
  }
  {
    // Node b is radiance 4 against a's 0.25: filmic(4) - filmic(0.25) everywhere.
    auto f = withGolden("golden-diff", "  - goto: b\n  - wait: 1\n" + steps);
    occ::Player p = f->player();
    const auto rs = runAll(p);
    ASSERT_EQ(rs.size(), 3u);
    const auto& r = rs[2];
    EXPECT_FALSE(r.ok);
    ASSERT_TRUE(r.rmse.has_value());
    const double want = occ::toneMapValue(4.0f, occ::kDefaultToneMap) -
                        occ::toneMapValue(0.25f, occ::kDefaultToneMap);
    EXPECT_NEAR(*r.rmse, want, 1e-5);
    const std::string diff = (f->dir / "out" / "a.diff.png").string();
    EXPECT_TRUE(fs::exists(diff));
    EXPECT_TRUE(fs::exists(f->dir / "out" / "a.actual.exr"));
    EXPECT_NE(r.message.find("expected golden/a.exr within RMSE 0.001, saw RMSE "), std::string::npos)
        << r.message;
    EXPECT_NE(r.message.find("difference image " + diff), std::string::npos) << r.message;
  }
  {
    Fixture f("golden-missing", steps);
    occ::Player p = f.player();
    const auto r = p.runStep();
    EXPECT_FALSE(r.ok);
    EXPECT_EQ(r.message, (f.dir / "golden" / "a.exr").string() +
                             ": no such file (write it with tools/update_goldens.sh)");
  }
}

TEST(Player, PlaybackIsDeterministic) {
  // Ramp maps: every frame depends on the camera, the transition and the weights.
  std::string tour = kTour;
  tour.replace(tour.find("c0.25.exr"), 9, "g0.25.exr");
  tour.replace(tour.find("c4.exr"), 6, "g4.exr");
  const std::string steps =
      "  - look: {yaw: 30, duration: 0.4, async: true}\n  - follow: to-b\n"
      "  - record: {duration: 0.3, to: r%d.exr}\n";
  std::vector<std::vector<float>> runs;
  for (int k = 0; k < 2; ++k) {
    Fixture f("det" + std::to_string(k), steps, 10.0, tour);
    occ::Player p = f.player();
    const auto rs = runAll(p);
    ASSERT_EQ(rs.size(), 3u);
    for (const auto& r : rs) ASSERT_TRUE(r.ok) << r.message;
    runs.push_back(p.frame().rgb);
  }
  EXPECT_EQ(runs[0], runs[1]);
  // And the frames do vary: a second look elsewhere gives another picture.
  Fixture f("det-other", "  - look: {yaw: 120, pitch: 30}\n  - record: {duration: 0.1, to: o%d.exr}\n",
            10.0, tour);
  occ::Player p = f.player();
  const auto rs = runAll(p);
  ASSERT_EQ(rs.size(), 2u);
  for (const auto& r : rs) ASSERT_TRUE(r.ok) << r.message;
  EXPECT_NE(p.frame().rgb, runs[0]);
}

TEST(Player, OpenPlaybackNamesTheNodeWhoseMapDoesNotLoad) {
  const fs::path dir = fs::path(OCC_TEST_TMP) / "play-badmap";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "tour.yaml") << "occ_tour: 1\nnodes:\n  - id: a\n    map: a.exr\n";
  std::ofstream(dir / "a.exr") << "not an exr";
  std::ofstream(dir / "s.yaml") << "occ_script: 1\ntour: tour.yaml\nsteps:\n  - wait: 1\n";
  const auto l = occ::loadScript((dir / "s.yaml").string());
  ASSERT_TRUE(l.ok()) << occ::joinDiagnostics(l.diagnostics);
  try {
    occ::openPlayback(l.script);
    FAIL() << "expected PlayError";
  } catch (const occ::PlayError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind((dir / "tour.yaml").string() + ":4:10: error: node 'a': map does not load: ", 0), 0u)
        << m;
  }
  fs::remove(dir / "a.exr");
  try {
    occ::openPlayback(l.script);
    FAIL() << "expected PlayError";
  } catch (const occ::PlayError& e) {
    EXPECT_NE(std::string(e.what()).find(":4:10: error: node 'a': map file 'a.exr' not found"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
