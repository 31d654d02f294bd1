// What the two importers share (internal to engine/author): paths from a config, URLs refused,
// hotspot ids, limits that hold every hotspot, transitions.
#pragma once

#include "engine/author/import.hpp"

#include <filesystem>
#include <map>
#include <string>

namespace occ::import_util {

// %.10g: degrees converted from radians print as 90, not 90.00000000000001.
std::string fmt(double v);

// A scheme ("https:", "data:", "blob:") or a protocol-relative "//": not a local file.
bool isUrl(const std::string& p);
// ConfigError at `where` when `path` is a URL: occ import reads local files.
void refuseUrl(const Json& where, const std::string& path);
// `path` from `dir` (when relative), absolute and lexically normal.
std::string absoluteFrom(const std::filesystem::path& dir, const std::string& path);

// ConfigError at `where`: the scene lacks `key` (with the nearest key it has, when a typo).
[[noreturn]] void failMissing(const Json& where, const std::vector<std::string>& keys,
                              const std::string& key, const std::string& why);

// A fade of `ms` milliseconds as occ's transition: a blend of ms / 1000 s, a cut for 0.
TransitionSpec fadeTransition(double ms);

// Ids for hotspots without one (to-<target>, info-<n>), unique within the node.
void nameHotspots(ImportedNode& n);

// The node's yaw and pitch limits widened to hold each of its hotspots (occ's lint requires a
// hotspot within its node's limits), each widening a warning at `where`.
void widenLimitsForHotspots(ImportedNode& n, const Json& where);

}  // namespace occ::import_util
