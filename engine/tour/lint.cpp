#include "engine/tour/lint.hpp"

#include "engine/maps/map_file.hpp"
#include "engine/tour/build.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <queue>

namespace fs = std::filesystem;

namespace occ {

namespace {

std::string fmt(double v, const char* f = "%g") {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

void add(std::vector<Diagnostic>& out, const Tour& t, SourceMark m, Severity s, std::string code,
         std::string msg) {
  out.push_back({t.file, m.line, m.column, s, std::move(msg), std::move(code)});
}

bool leavesFolder(const std::string& map, const std::string& dir) {
  const fs::path rel = fs::path(map).lexically_relative(fs::path(dir));
  if (rel.empty()) return true;  // other root (or drive)
  const auto first = *rel.begin();
  return first == "..";
}

}  // namespace

void lintGraph(const Tour& t, const std::vector<double>& resolutions,
               std::vector<Diagnostic>& out) {
  const int n = int(t.nodes.size());
  if (n == 0) return;

  // Reachability from the start, following link hotspots (a goto can reach any node, but a
  // visitor clicking through cannot).
  std::vector<bool> seen(n, false);
  std::queue<int> q;
  q.push(t.start);
  seen[t.start] = true;
  while (!q.empty()) {
    const int i = q.front();
    q.pop();
    for (const auto& h : t.nodes[i].hotspots)
      if (h.isLink() && !seen[h.targetIndex]) seen[h.targetIndex] = true, q.push(h.targetIndex);
  }
  for (int i = 0; i < n; ++i)
    if (!seen[i])
      add(out, t, t.nodes[i].idMark, Severity::Error, "unreachable",
          "node '" + t.nodes[i].id + "' is unreachable from the start node '" +
              t.nodes[t.start].id + "'");

  for (int i = 0; i < n; ++i) {
    const TourNode& node = t.nodes[i];
    for (const auto& h : node.hotspots) {
      if (h.isLink() && h.targetIndex != i) {
        const auto& back = t.nodes[h.targetIndex].hotspots;
        const bool wayBack = std::any_of(back.begin(), back.end(),
                                         [&](const Hotspot& b) { return b.targetIndex == i; });
        if (!wayBack)
          add(out, t, h.targetMark, Severity::Warning, "no-way-back",
              "link '" + h.id + "' from '" + node.id + "' to '" + h.target +
                  "' has no way back ('" + h.target + "' has no link to '" + node.id + "')");
      }
      const ViewLimits& l = node.limits;
      if (h.pitch < l.pitchMin || h.pitch > l.pitchMax)
        add(out, t, h.pitchMark, Severity::Error, "hotspot-outside-limits",
            "hotspot '" + h.id + "' at pitch " + fmt(h.pitch) + " is outside node '" + node.id +
                "''s pitch limits [" + fmt(l.pitchMin) + ", " + fmt(l.pitchMax) + "]" +
                (h.autoDirection ? " (pitch computed from the nodes' positions)" : ""));
      if (l.yaw && !yawInArc(h.yaw, l.yaw->first, l.yaw->second))
        add(out, t, h.mark, Severity::Error, "hotspot-outside-limits",
            "hotspot '" + h.id + "' at yaw " + fmt(h.yaw) + " is outside node '" + node.id +
                "''s yaw limits [" + fmt(l.yaw->first) + ", " + fmt(l.yaw->second) + "]");
    }
    if (!node.map.empty() && leavesFolder(node.map, t.dir))
      add(out, t, node.mapMark, Severity::Warning, "path-outside-tour",
          "map '" + node.mapAsWritten + "' is outside the tour's folder (" + t.dir +
              "): the tour will break when the folder is moved or shared");
    if (node.panorama)
      for (std::size_t f = 0; f < node.panorama->files.size(); ++f)
        if (!node.panorama->files[f].empty() && leavesFolder(node.panorama->files[f], t.dir))
          add(out, t, node.panorama->mark, Severity::Warning, "path-outside-tour",
              "photo '" + node.panorama->filesAsWritten[f] + "' is outside the tour's folder (" +
                  t.dir + "): occ build will not find it when the folder is moved or shared");
  }

  // Resolution: each map against the median of the tour's maps, in texel size (radians), which
  // compares across layouts.
  std::vector<double> known;
  for (double r : resolutions)
    if (r > 0.0) known.push_back(r);
  if (known.size() >= 2) {
    std::sort(known.begin(), known.end());
    const double median = known[known.size() / 2];
    for (int i = 0; i < n && i < int(resolutions.size()); ++i) {
      const double r = resolutions[i];
      if (!(r > 0.0)) continue;
      const double ratio = r > median ? r / median : median / r;
      if (ratio > kLintResolutionRatio)
        add(out, t, t.nodes[i].mapMark, Severity::Warning, "resolution",
            "map of node '" + t.nodes[i].id + "' has " + fmt(r * 1000.0, "%.3g") +
                " mrad texels, " + fmt(ratio, "%.1f") + "x " + (r > median ? "coarser" : "finer") +
                " than the tour's median (" + fmt(median * 1000.0, "%.3g") + " mrad)");
    }
  }
}

LintResult lintTour(const std::string& path, const LintOptions& options) {
  LintResult r;
  TourLoad l = loadTour(path);
  r.diagnostics = l.diagnostics;
  const Tour& t = l.tour;
  if (!t.nodes.empty()) {
    std::vector<double> res(t.nodes.size(), 0.0);
    if (options.readMapHeaders) {
      std::error_code ec;
      for (size_t i = 0; i < t.nodes.size(); ++i) {
        const TourNode& n = t.nodes[i];
        if (n.map.empty() || !fs::is_regular_file(n.map, ec)) continue;  // reported by loading
        try {
          res[i] = readMapHeader(n.map).layout.delta();
        } catch (const std::exception& e) {
          add(r.diagnostics, t, n.mapMark, Severity::Error, "unreadable-map",
              "node '" + n.id + "': map file unreadable: " + e.what());
          continue;
        }
        // A map built from a panorama: stale, or its photo gone (missing maps were reported by
        // loading).
        for (auto& d : builtMapDiagnostics(t, Severity::Error, int(i)))
          r.diagnostics.push_back(std::move(d));
      }
    }
    lintGraph(t, res, r.diagnostics);
  }
  std::stable_sort(r.diagnostics.begin(), r.diagnostics.end(),
                   [](const Diagnostic& a, const Diagnostic& b) {
                     return a.line != b.line ? a.line < b.line : a.column < b.column;
                   });
  for (const auto& d : r.diagnostics) (d.severity == Severity::Error ? r.errors : r.warnings)++;
  return r;
}

std::string jsonEscape(const std::string& s) {
  std::string o;
  for (unsigned char c : s) {
    switch (c) {
      case '"':
        o += "\\\"";
        break;
      case '\\':
        o += "\\\\";
        break;
      case '\n':
        o += "\\n";
        break;
      case '\r':
        o += "\\r";
        break;
      case '\t':
        o += "\\t";
        break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          o += buf;
        } else {
          o += char(c);
        }
    }
  }
  return o;
}

std::string lintJson(const std::string& file, const LintResult& r) {
  std::string o = "{\"file\": \"" + jsonEscape(file) +
                  "\", \"errors\": " + std::to_string(r.errors) +
                  ", \"warnings\": " + std::to_string(r.warnings) + ", \"diagnostics\": [";
  for (size_t i = 0; i < r.diagnostics.size(); ++i) {
    const Diagnostic& d = r.diagnostics[i];
    o += i ? ",\n  " : "\n  ";
    o += "{\"file\": \"" + jsonEscape(d.file) + "\", \"line\": " + std::to_string(d.line) +
         ", \"column\": " + std::to_string(d.column) + ", \"severity\": \"" +
         std::string(severityName(d.severity)) + "\", \"code\": \"" + jsonEscape(d.code) +
         "\", \"message\": \"" + jsonEscape(d.message) + "\"}";
  }
  o += r.diagnostics.empty() ? "]}\n" : "\n]}\n";
  return o;
}

}  // namespace occ
