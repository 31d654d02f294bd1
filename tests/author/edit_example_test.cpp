// The "Done when" of the edit mode, end to end (docs/tour-format.md, "From a folder of
// panoramas to a walkable tour"): photographs made here, a tour file naming them with
// panorama: and no hotspots, occ build, the edits occ view --edit makes with its keys (through
// TourEditor, the model the window drives), the save and its lint, occ lint and occ play.
#include "engine/author/edit_model.hpp"
#include "tests/tour/photos.hpp"

#include <gtest/gtest.h>

namespace occ {
namespace {

namespace fs = std::filesystem;

const char* kTour = R"(# Three photographs, no hotspots yet: occ view --edit places them.
occ_tour: 1
title: "Outdoors"
start: courtyard

defaults:
  convert: {layout: cross, width: 256}
  limits: {pitch: [-85, 85], fov: [30, 110]}

nodes:
  - id: courtyard
    title: Courtyard
    panorama: photos/courtyard.exr

  - id: city
    title: "City car park"
    panorama: photos/city.exr

  - id: forest
    title: "Forest path"
    panorama: photos/forest.exr
)";

// After the edits: the photos' nodes, comments and blank lines as they were.
const char* kEdited = R"(# Three photographs, no hotspots yet: occ view --edit places them.
occ_tour: 1
title: "Outdoors"
start: courtyard

defaults:
  convert: {layout: cross, width: 256}
  limits: {pitch: [-85, 85], fov: [30, 110]}

nodes:
  - id: courtyard
    title: Courtyard
    panorama: photos/courtyard.exr
    hotspots:
      - {id: "to-city", target: "city", yaw: -15.04, pitch: -10.01}
      - {id: "to-forest", target: "forest", yaw: 147.48, pitch: -14.04}

  - id: city
    title: "City car park"
    panorama: photos/city.exr
    view: {yaw: -15.04}
    hotspots:
      - {id: "to-courtyard", target: "courtyard", yaw: -15.04, pitch: -14.04}

  - id: forest
    title: "Forest path"
    panorama: photos/forest.exr
    hotspots:
      - {id: "to-courtyard", target: "courtyard", yaw: 147.48, pitch: -15.71}
)";

const char* kWalk = R"(occ_script: 1
tour: tour.yaml
size: [160, 90]
fps: 30
quality: fast
steps:
  - expect: {node: courtyard, visible: [to-city]}
  - follow: to-city
  - wait: 0.6
  - expect: {node: city, yaw: [-15.5, -14.5], in_transition: false}
  - follow: to-courtyard
  - wait: 0.6
  - follow: to-forest
  - wait: 0.6
  - expect: {node: forest, yaw: [147, 148], in_transition: false, visible: [to-courtyard]}
  - snapshot: forest.png
)";

TEST(EditExample, FolderOfPanoramasToAWalkableLintedTour) {
  const fs::path dir = test::scratchDir("edit_example");
  for (const char* n : {"courtyard", "city", "forest"})
    test::writeEquirect((dir / "photos" / (std::string(n) + ".exr")).string(), 256,
                        test::codedScene);
  test::writeText(dir / "tour.yaml", kTour);
  test::Run r = test::runOcc(dir, "build tour.yaml");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(test::lastLine(r.out), "3 converted, 0 up to date");
  r = test::runOcc(dir, "lint tour.yaml");
  EXPECT_EQ(r.status, 1);  // no links yet: city and forest cannot be reached
  EXPECT_NE(r.out.find("node 'forest' is unreachable"), std::string::npos) << r.out;

  // occ view tour.yaml --edit: in the courtyard L at the gate, the city from the list; there
  // L back, V (its start view); back in the courtyard L at the side path, the forest on the mini
  // map; there L back; Ctrl+S.
  TourEditor e((dir / "tour.yaml").string());
  ASSERT_EQ(e.addLink(0, -15.04, -10.01, "city"), "");
  ASSERT_EQ(e.addLink(1, -15.04, -14.04, "courtyard"), "");
  ASSERT_EQ(e.setStartView(1, Camera{-15.04, 0, 90}), "");
  ASSERT_EQ(e.addLink(0, 147.48, -14.04, "forest"), "");
  ASSERT_EQ(e.addLink(2, 147.48, -15.71, "courtyard"), "");
  const TourEditor::SaveResult saved = e.save();
  ASSERT_TRUE(saved.saved) << saved.error;
  EXPECT_EQ(saved.errors, 0);
  EXPECT_EQ(saved.warnings, 0);
  EXPECT_EQ(test::readText(dir / "tour.yaml"), kEdited);

  r = test::runOcc(dir, "lint tour.yaml");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(r.out, "tour.yaml: 0 errors, 0 warnings\n");
  test::writeText(dir / "walk.yaml", kWalk);
  r = test::runOcc(dir, "play walk.yaml --out shots --quiet");
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_TRUE(fs::exists(dir / "shots" / "forest.png"));
}

}  // namespace
}  // namespace occ
