// `occ build`: the maps of a tour's `panorama:` nodes, converted when stale (docs/tour-format.md,
// "Building the maps"). Whether a map is up to date is read from the map itself: `occ build`
// writes a stamp into its occ:source attribute (the photos' paths relative to the map, their
// sizes and modification times, and every conversion option) and a map is up to date exactly
// when its stamp is the one the tour asks for now and its header agrees with the options. So a
// map made anywhere (another machine's `occ build --node`, a job of `--jobs`) counts, and
// nothing besides the maps holds build state.
//
// Size + modification time rather than a content hash: stat costs microseconds a photo, while
// hashing reads every byte (docs/tour-format.md has the measurement), and occ view, play, render
// and lint check every node of a tour on each start.
#pragma once

#include "engine/maps/convert.hpp"
#include "engine/maps/env_map.hpp"
#include "engine/maps/map_file.hpp"
#include "engine/tour/tour.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace occ {

// The stamp the node's map must carry, or nullopt (and *missing the photo's path) when a photo
// cannot be found. node.panorama must be set.
std::optional<std::string> buildStamp(const TourNode& node, std::string* missing = nullptr);

enum class MapState : std::uint8_t { UpToDate, Missing, Stale, SourceMissing };

struct BuiltMapStatus {
  MapState state = MapState::Missing;
  std::string reason;  // one phrase: "not built yet", "photo source/hall.jpg changed", ...
  bool upToDate() const { return state == MapState::UpToDate; }
};

// The state of a panorama node's map (the node must have a panorama).
BuiltMapStatus builtMapStatus(const TourNode& node);

// A diagnostic for every panorama node whose map is missing or stale or whose photo is gone,
// with `severity`, naming the node and saying to run `occ build TOUR`; `onlyNode` >= 0 checks
// that node alone. Nodes without a panorama are never reported (their maps are the user's).
std::vector<Diagnostic> builtMapDiagnostics(const Tour& tour, Severity severity, int onlyNode = -1);

struct BuildItem {
  int node = 0;  // index into Tour::nodes
  BuiltMapStatus status;
  bool convert = false;  // stale (or forced) and its photos exist
};

// Every panorama node, in tour order, with what occ build does with it.
std::vector<BuildItem> planBuild(const Tour& tour, bool force);

// Single-quoted for a POSIX shell ('it'\''s').
std::string shellQuote(const std::string& s);

// One self-contained shell command that builds the node's map: `'OCC' build 'TOUR' --node 'ID'`
// with absolute paths (and `--force`, `--max-memory` when given), for GNU parallel or a job array.
std::string buildJobLine(const std::string& occBinary, const std::string& tourFile,
                         const TourNode& node, std::optional<double> maxMemoryGiB = {},
                         bool force = false);

struct BuildResult {
  Layout layout;
  PixelType pixelType = PixelType::Half;
  std::string pixelReason;  // why that pixel type (as occ convert prints it)
  TexelCounts counts;       // NaN / Inf / negative texels of the photo, before the policy
  double seconds = 0.0;
};

// Converts one panorama node into its map: reads the photo (or the cube's faces), applies the
// partial placement and the horizon correction, converts with the node's options, writes the
// map atomically with its stamp (a failure leaves no partial file). The stamp is taken before
// the photo is read, so a photo changed while it converts leaves a map that is already stale.
// Throws MapError (message starting with the file concerned) or std::runtime_error.
BuildResult buildNodeMap(const TourNode& node, std::int64_t maxBytes = 4 * kDefaultMaxMapBytes,
                         const ProgressFn& progress = {});

// The memory buildNodeMap needs at its peak (the photo as float, the map, and its half copy for
// writing), from the photos' headers: for running several at once within a budget. 0 when a
// header does not read (buildNodeMap then says why).
std::int64_t buildMemoryEstimate(const TourNode& node);

}  // namespace occ
