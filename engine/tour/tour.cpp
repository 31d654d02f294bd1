#include "engine/tour/tour.hpp"

#include "engine/diag/suggest.hpp"
#include "engine/tour/build.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>

namespace fs = std::filesystem;

namespace occ {

Camera defaultView() {
  return Camera{0.0, 0.0, 90.0};
}

ViewLimits defaultTourLimits() {
  ViewLimits l;
  l.pitchMin = -90.0;
  l.pitchMax = 90.0;
  l.fovMin = 20.0;
  l.fovMax = 120.0;
  return l;
}

TransitionSpec defaultTransition() {
  return TransitionSpec{TransitionType::Blend, 0.5};
}

int Tour::find(std::string_view nodeId) const {
  for (size_t i = 0; i < nodes.size(); ++i)
    if (nodes[i].id == nodeId) return int(i);
  return -1;
}

int TourNode::findHotspot(std::string_view hotspotId) const {
  for (size_t i = 0; i < hotspots.size(); ++i)
    if (hotspots[i].id == hotspotId) return int(i);
  return -1;
}

std::optional<std::pair<double, double>> worldDirection(const Vec3d& from, const Vec3d& to) {
  const Vec3d d = to - from;
  const double h = std::hypot(d.x, d.z);
  if (!(h > 0.0) && d.y == 0.0) return std::nullopt;
  // The same angles as occ::viewDirection inverts: yaw right of -Z, pitch up.
  return std::make_pair(wrapDegrees(radToDeg(std::atan2(d.x, -d.z))), radToDeg(std::atan2(d.y, h)));
}

std::string safeFileStem(const std::string& nodeId) {
  // A file name from the id: safe characters kept, others replaced, and then (so that two ids
  // never share a name) a hash of the whole id appended. A leading '.' is replaced too: no
  // hidden files, no "..".
  std::string name;
  bool replaced = nodeId.empty();
  for (char c : nodeId) {
    const bool safe = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '_' || c == '-' || (c == '.' && !name.empty());
    name += safe ? c : '_';
    replaced = replaced || !safe;
  }
  if (replaced) {
    std::uint64_t h = 1469598103934665603ull;  // FNV-1a
    for (unsigned char c : nodeId) h = (h ^ c) * 1099511628211ull;
    char buf[24];
    std::snprintf(buf, sizeof buf, "-%08llx", (unsigned long long)(h & 0xffffffffull));
    name += buf;
  }
  return name;
}

std::string buildCachePath(const std::string& tourFile, const std::string& nodeId) {
  const std::string name = safeFileStem(nodeId);
  const std::string stem = fs::path(tourFile).stem().string();
  return (fs::path(kBuildCacheFolder) / (stem.empty() ? "tour" : stem) / (name + ".exr")).string();
}

NodeRenderDefaults resolveTourNode(const std::string& tourPath, const std::string& nodeId) {
  const Tour t = loadTourOrThrow(tourPath);
  int i = t.start;
  if (!nodeId.empty()) {
    i = t.find(nodeId);
    if (i < 0) {
      std::vector<std::string> ids;
      for (const auto& n : t.nodes) ids.push_back(n.id);
      std::string msg = tourPath + ": no node '" + nodeId + "'";
      const std::string near = nearestWord(nodeId, ids);
      if (!near.empty()) msg += " (did you mean '" + near + "'?)";
      throw std::runtime_error(msg);
    }
  }
  const TourNode& n = t.nodes[i];
  return {n.map, n.view, n.limits, n.exposure, builtMapDiagnostics(t, Severity::Warning, i)};
}

}  // namespace occ
