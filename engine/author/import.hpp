// `occ import pannellum CONFIG.json OUTDIR` and `occ import marzipano DATA.js OUTDIR`: another
// viewer's tour becomes OUTDIR/tour.yaml with panorama: nodes, ready for `occ build`
// (docs/tour-format.md, "Importing"). Scene ids become node ids unchanged; what occ has no place
// for is a warning naming its JSON path. Tiled panoramas (Pannellum's multires, Marzipano's
// cube tiles) have the tiles of their highest level assembled into six face images in
// OUTDIR/faces/<node>/.
//
// A config that is not JSON, not the viewer's format, or has a value occ cannot read is a
// ConfigError (engine/author/json.hpp): nothing is written. A photo or tile that is missing or
// unreadable is a MapError: nothing is written either (faces are written beside their place and
// renamed once all are, tour.yaml last).
#pragma once

#include "engine/author/json.hpp"
#include "engine/tour/tour.hpp"

#include <optional>
#include <string>
#include <vector>

namespace occ {

struct ImportOptions {
  // Horizontal over vertical extent of the view the source viewer showed: converts Marzipano's
  // vertical fov and Pannellum's pitch limits (which bound the view's edge). 16:9 by default.
  double aspect = 16.0 / 9.0;
  // Where Marzipano's tiles are, relative to data.js: {id} the scene, {z} the level (index into
  // its levels), {f} the face letter (f r b l u d), {x} the column, {y} the row. The Marzipano
  // Tool's export layout by default.
  std::string marzipanoTiles = "tiles/{id}/{z}/{f}/{y}/{x}.jpg";
  bool force = false;  // replace an existing OUTDIR/tour.yaml
};

// One node as imported, every field in occ's terms (degrees, pitch up, horizontal fov).
struct ImportedHotspot {
  std::string id, title, text, url, target;
  double yaw = 0, pitch = 0;
  PartialView targetView;
  std::optional<TransitionSpec> transition;
};

// More tiles a face side than any viewer makes (Pannellum's and Marzipano's tools cut 8192-pixel
// faces into 16 or 32): a config asking for more is refused rather than listed.
inline constexpr int kMaxTilesPerSide = 256;

// Six faces to assemble from tiles, for a tiled scene.
struct TiledCube {
  int faceSize = 0, tileSize = 0;
  // Per face (front, right, back, left, up, down): tile paths by row, then column.
  std::vector<std::vector<std::string>> tiles[6];
  std::vector<std::string> tilePaths[6];  // the JSON path that named each face's tiles
};

struct ImportedNode {
  std::string id, title;
  PanoramaSource panorama;  // files absolute; filled with faces for tiled scenes
  std::optional<TiledCube> tiles;
  std::vector<std::string> filePaths;     // the JSON path of each file, for messages
  std::optional<double> yaw, pitch, fov;  // the node's view where it differs from the defaults
  std::optional<std::pair<double, double>> yawLimits, pitchLimits, fovLimits;
  double north = 0;
  std::optional<Autorotate> autorotate;
  std::vector<ImportedHotspot> hotspots;
};

struct ImportedTour {
  std::string source;  // "pannellum" or "marzipano"
  std::string configFile;
  std::string title, start;
  std::optional<double> fov;                           // defaults.view.fov
  std::optional<std::pair<double, double>> fovLimits;  // defaults.limits.fov
  TransitionSpec transition{TransitionType::Cut, 0.0};
  std::optional<Autorotate> autorotate;
  std::vector<ImportedNode> nodes;
};

// The configs read into the model; warnings go to the JsonDoc. ConfigError for a broken or
// unknown config.
ImportedTour readPannellum(const JsonDoc& doc, const ImportOptions& options);
ImportedTour readMarzipano(const JsonDoc& doc, const ImportOptions& options);

// Where the faces of each tiled node go: OUTDIR/faces/<node>/front.png (or .exr for float
// tiles), ...; sets the node's panorama files to them.
void placeFaces(ImportedTour& tour, const std::string& outDir);

// The tour file's text for a tour written to outDir (paths relative to it).
std::string tourYaml(const ImportedTour& tour, const std::string& outDir);

struct ImportResult {
  std::string tourFile;  // OUTDIR/tour.yaml
  std::vector<Diagnostic> warnings;
  int nodes = 0, hotspots = 0, facesAssembled = 0;
};

enum class ImportFormat { Pannellum, Marzipano };

// Reads the config, checks every photo and tile exists, assembles tiled faces, writes
// OUTDIR/tour.yaml. Throws ConfigError (exit 2) or MapError / std::runtime_error (exit 1);
// either way nothing is left in OUTDIR.
ImportResult importTour(ImportFormat format, const std::string& config, const std::string& outDir,
                        const ImportOptions& options = {}, const ProgressFn& progress = {});

// Degrees of horizontal fov from a vertical one (both degrees) at `aspect`, and back.
double horizontalFov(double verticalDeg, double aspect);
double verticalFov(double horizontalDeg, double aspect);

}  // namespace occ
