// A tour: many OCC maps linked into one walkthrough (docs/tour-format.md). This is the file
// format and its validation; the walkthrough itself is engine/tour/session.hpp. Like Pannellum's
// tour layer, it drives the ray caster and the ray caster knows nothing of it.
//
// Loading validates everything and reports every problem at once (engine/diag/diagnostic.hpp):
// unknown keys (with the nearest known key), wrong types, out-of-range values, negative
// durations, duplicate ids, unknown targets, missing map files. Malformed YAML, an empty file or
// a non-YAML file is a diagnostic like any other, never a crash.
#pragma once

#include "engine/diag/diagnostic.hpp"
#include "engine/geometry/direction.hpp"
#include "engine/geometry/layout.hpp"
#include "engine/maps/env_map.hpp"
#include "engine/render/camera.hpp"
#include "engine/tour/transition.hpp"

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace occ {

inline constexpr int kTourFormatVersion = 1;

// A view with every field optional: a hotspot's `target_view` (missing fields come from the
// direction of travel, see Session).
struct PartialView {
  std::optional<double> yaw, pitch, fov;
};

struct Hotspot {
  std::string id;
  std::string title;              // shown on hover; may be empty
  std::string text;               // an info hotspot's text; may be empty
  std::string url;                // an info hotspot's link (kept from imported tours); may be empty
  std::string target;             // a link hotspot's target node id; empty: an info hotspot
  int targetIndex = -1;           // index into Tour::nodes, -1 for info hotspots
  double yaw = 0.0, pitch = 0.0;  // degrees, in the node's panorama frame; yaw wrapped
  bool autoDirection = false;     // yaw/pitch computed from the two nodes' positions
  PartialView targetView;         // the view on arrival, when given
  std::optional<TransitionSpec> transition;  // overrides the target node's transition
  SourceMark mark, targetMark, pitchMark;

  bool isLink() const { return targetIndex >= 0; }
};

// The photograph a node's map is built from (`panorama:`, docs/tour-format.md): one
// equirectangular image (full, or partial: hfov x vfov degrees centred v_offset degrees above
// the horizon) or the six faces of a cube, and a horizon correction. `occ build` converts it.
struct PanoramaSource {
  enum class Kind : std::uint8_t { Equirect, Cube };
  Kind kind = Kind::Equirect;
  // Absolute, lexically normal: one image, or the cube's faces in the order front, right, back,
  // left, up, down ("" for a face given as null: black).
  std::vector<std::string> files;
  std::vector<std::string> filesAsWritten;  // relative to the tour's folder, as in the file
  std::optional<double> hfov, vfov;         // degrees, a partial equirect
  double vOffset = 0.0;                     // degrees, the partial image's centre above the horizon
  double horizonPitch = 0.0, horizonRoll = 0.0;  // degrees, Pannellum's horizonPitch / horizonRoll
  SourceMark mark;
};

// How a panorama becomes a map (`convert:` in defaults or a node): the options of occ convert.
struct ConvertSpec {
  LayoutKind layout = LayoutKind::Cross;
  std::optional<int> width;            // texels around the equator: delta = 2 pi / width
  std::optional<double> delta;         // radians; neither: the source's own
  std::optional<PixelType> pixelType;  // nullopt: auto (half when the data fits)
};

// Turning the view when the visitor leaves it alone (`autorotate:`).
struct Autorotate {
  double speed = 0.0;  // degrees a second; positive turns right (yaw grows)
  double after = 0.0;  // seconds without input before it starts
};

struct TourNode {
  std::string id;
  std::string title;
  std::string map;           // absolute, lexically normal
  std::string mapAsWritten;  // as in the file (relative to the tour's folder); for a panorama
                             // node without `map:`, its place in the build cache
  std::optional<PanoramaSource> panorama;  // the node's map is built from this (occ build)
  ConvertSpec convert;                     // how (defaults inherited key by key)
  std::optional<Autorotate> autorotate;
  double north = 0.0;             // the yaw, in the tour's world frame, of this panorama's forward
  // `north: map`: north is the map's heading (occ:heading, docs/map-format.md), read when the
  // tour is loaded with its map files checked; 0 with a warning when the map has none.
  bool northFromMap = false;
  std::optional<Vec3d> position;  // metres, world frame of docs/geometry.md
  Camera view;                    // the node's own view (defaults inherited), limited by `limits`
  ViewLimits limits;              // intersect()ed with the hard limits
  double exposure = 0.0;          // EV
  TransitionSpec transition;  // the transition into this node (goto, and links without override)
  std::vector<Hotspot> hotspots;
  SourceMark mark, idMark, mapMark;  // mapMark: of `map:`, else of `panorama:`

  int findHotspot(std::string_view hotspotId) const;  // -1 when absent
};

struct Tour {
  std::string file;  // the path as given (diagnostics name it so)
  std::string dir;   // the tour file's folder, absolute
  std::string title;
  int start = 0;  // index into nodes
  std::vector<TourNode> nodes;

  int find(std::string_view nodeId) const;  // -1 when absent
};

// Where `occ build` puts the map of a panorama node without `map:`: the cache folder beside the
// tour, `.occ-cache/<tour file's stem>/<node id>.exr` (an id with characters other than letters,
// digits, '.', '_' and '-' gets them replaced and a hash of the id appended). Relative to the
// tour's folder.
inline constexpr const char* kBuildCacheFolder = ".occ-cache";
std::string buildCachePath(const std::string& tourFile, const std::string& nodeId);
// The file name (without extension) buildCachePath gives a node id.
std::string safeFileStem(const std::string& nodeId);

// The defaults a tour gets when it sets none (docs/tour-format.md).
Camera defaultView();                // yaw 0, pitch 0, fov 90
ViewLimits defaultTourLimits();      // pitch [-90, 90], fov [20, 120], any yaw
TransitionSpec defaultTransition();  // blend, 0.5 s

struct TourLoad {
  Tour tour;  // complete only when ok()
  std::vector<Diagnostic> diagnostics;
  bool ok() const { return !hasErrors(diagnostics); }
};

struct TourLoadOptions {
  // Missing map files are load errors; tools that only inspect the graph may switch this off.
  bool checkMapFiles = true;
};

// Reads and validates a tour file. Never throws for bad input: every problem is a diagnostic.
TourLoad loadTour(const std::string& path, const TourLoadOptions& options = {});
// The same from text, as if read from `path` (maps resolve against path's folder).
TourLoad parseTour(std::string_view text, const std::string& path,
                   const TourLoadOptions& options = {});

// A tour that failed to load; what() is every diagnostic, one a line.
struct TourError : std::runtime_error {
  explicit TourError(std::vector<Diagnostic> ds)
      : std::runtime_error(joinDiagnostics(ds)), diagnostics(std::move(ds)) {}
  std::vector<Diagnostic> diagnostics;
};

// loadTour, throwing TourError unless it is ok (warnings do not throw).
Tour loadTourOrThrow(const std::string& path, const TourLoadOptions& options = {});

// The direction from one position to another as (yaw, pitch) in the world frame, degrees
// (yaw = atan2(dx, -dz), pitch = atan2(dy, hypot(dx, dz))); nullopt when they coincide.
std::optional<std::pair<double, double>> worldDirection(const Vec3d& from, const Vec3d& to);

// What `occ render TOUR OUT --node ID` needs of a node: its map, view, limits and exposure.
struct NodeRenderDefaults {
  std::string map;
  Camera view;
  ViewLimits limits;
  double exposure = 0.0;
  // The node's map is built from a panorama and stale (engine/tour/build.hpp): one warning
  // saying to run occ build.
  std::vector<Diagnostic> warnings;
};
// Loads the tour (TourError when it does not load) and resolves a node; `nodeId` empty means the
// tour's start node. Throws std::runtime_error "TOUR: no node 'x' (did you mean 'y'?)".
NodeRenderDefaults resolveTourNode(const std::string& tourPath, const std::string& nodeId);

}  // namespace occ
