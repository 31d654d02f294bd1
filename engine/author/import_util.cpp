#include "engine/author/import_util.hpp"

#include <cmath>
#include <cstdio>
#include <regex>
#include <set>

namespace fs = std::filesystem;

namespace occ {

double horizontalFov(double verticalDeg, double aspect) {
  return radToDeg(2.0 * std::atan(std::tan(degToRad(verticalDeg) / 2.0) * aspect));
}

double verticalFov(double horizontalDeg, double aspect) {
  return radToDeg(2.0 * std::atan(std::tan(degToRad(horizontalDeg) / 2.0) / aspect));
}

namespace import_util {

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v == 0.0 ? 0.0 : v);  // no "-0"
  return b;
}

bool isUrl(const std::string& p) {
  static const std::regex url(R"(^([a-zA-Z][a-zA-Z0-9+.-]*:|//))");
  return std::regex_search(p, url);
}

void refuseUrl(const Json& where, const std::string& path) {
  if (isUrl(path))
    where.fail(std::string("'")
                   .append(path.substr(0, 60))
                   .append("' is a URL; occ import reads local files (download the images first)"));
}

std::string absoluteFrom(const fs::path& dir, const std::string& path) {
  fs::path p(path);
  if (p.is_relative()) p = dir / p;
  return p.lexically_normal().string();
}

void failMissing(const Json& where, const std::vector<std::string>& keys, const std::string& key,
                 const std::string& why) {
  const std::string near = nearestWord(key, keys);
  where.fail("no '" + key + "' (" + why + ")" +
             (near.empty() || near == key ? "" : "; did you mean '" + near + "'?"));
}

TransitionSpec fadeTransition(double ms) {
  if (!(ms > 0)) return {TransitionType::Cut, 0.0};
  return {TransitionType::Blend, ms / 1000.0};
}

void nameHotspots(ImportedNode& n) {
  std::set<std::string> taken;
  for (const auto& h : n.hotspots)
    if (!h.id.empty()) taken.insert(h.id);
  int info = 0;
  for (auto& h : n.hotspots) {
    if (!h.id.empty()) continue;
    const std::string base = h.target.empty() ? "info-" + std::to_string(++info) : "to-" + h.target;
    std::string id = base;
    for (int k = 2; taken.count(id); ++k) id = base + "-" + std::to_string(k);
    h.id = id;
    taken.insert(id);
  }
  // Ids given twice in the source: the later ones get a suffix.
  std::set<std::string> seen;
  for (auto& h : n.hotspots) {
    std::string id = h.id;
    for (int k = 2; seen.count(id); ++k) id = h.id + "-" + std::to_string(k);
    h.id = id;
    seen.insert(id);
  }
}

void widenLimitsForHotspots(ImportedNode& n, const Json& where) {
  for (const auto& h : n.hotspots) {
    if (n.pitchLimits && (h.pitch < n.pitchLimits->first || h.pitch > n.pitchLimits->second)) {
      const auto before = *n.pitchLimits;
      n.pitchLimits->first = std::min(n.pitchLimits->first, h.pitch);
      n.pitchLimits->second = std::max(n.pitchLimits->second, h.pitch);
      where.warn("the pitch limits [" + fmt(before.first) + ", " + fmt(before.second) +
                     "] (the view's centre at the initial fov) are widened to hold hotspot '" +
                     h.id + "' at pitch " + fmt(h.pitch),
                 "limits-widened");
    }
    if (n.yawLimits && !yawInArc(h.yaw, n.yawLimits->first, n.yawLimits->second)) {
      const auto before = *n.yawLimits;
      // The nearer end moves: below `from` by d1, or above `to` by d2.
      const double d1 = std::fmod(std::fmod(n.yawLimits->first - h.yaw, 360.0) + 360.0, 360.0);
      const double d2 = std::fmod(std::fmod(h.yaw - n.yawLimits->second, 360.0) + 360.0, 360.0);
      if (d1 <= d2)
        n.yawLimits->first -= d1;
      else
        n.yawLimits->second += d2;
      where.warn("the yaw limits [" + fmt(before.first) + ", " + fmt(before.second) +
                     "] are widened to hold hotspot '" + h.id + "' at yaw " + fmt(h.yaw),
                 "limits-widened");
    }
  }
}

}  // namespace import_util
}  // namespace occ
