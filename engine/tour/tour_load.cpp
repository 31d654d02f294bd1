// The tour file as a whole (engine/tour/tour_parser.hpp): ids, targets, maps and the start, the
// merge of `defaults:` into every node, and the entry points loadTour / parseTour.
#include "engine/io/path.hpp"
#include "engine/maps/map_file.hpp"
#include "engine/tour/tour_parser.hpp"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>

namespace fs = std::filesystem;

namespace occ {

namespace tour_detail {

void Parser::resolveCommon(RawNode& r, const RawCommon& d, const std::string& where) {
  const RawCommon& c = r.common;
  ViewLimits l = defaultTourLimits();
  for (const RawLimits* s : {&d.limits, &c.limits}) {
    if (s->pitch) l.pitchMin = s->pitch->first, l.pitchMax = s->pitch->second;
    if (s->fov) l.fovMin = s->fov->first, l.fovMax = s->fov->second;
    if (s->yaw) l.yaw = s->yaw;
  }
  r.n.limits = intersect(l);
  Camera v = defaultView();
  for (const RawView* s : {&d.view, &c.view}) {
    if (s->yaw) v.yaw = *s->yaw;
    if (s->pitch) v.pitch = *s->pitch;
    if (s->fov) v.fov = *s->fov;
  }
  std::string note;
  r.n.view = applyLimits(v, r.n.limits, &note);
  if (!note.empty())
    warning(c.view.yaw || c.view.pitch || c.view.fov ? c.viewMark : r.n.mark, "view-clamped",
            where + ": the view is outside the node's limits: " + note);
  TransitionSpec t = defaultTransition();
  for (const RawTransition* s : {&d.transition, &c.transition}) {
    if (s->type) t.type = *s->type;
    if (s->duration) t.duration = *s->duration;
  }
  r.n.transition = t;
  r.n.exposure = c.exposure ? *c.exposure : d.exposure.value_or(0.0);
  r.n.autorotate = c.autorotate ? c.autorotate : d.autorotate;
  ConvertSpec cs;
  for (const RawConvert* s : {&d.convert, &c.convert}) {
    if (s->layout) cs.layout = *s->layout;
    if (s->width || s->delta) cs.width = s->width, cs.delta = s->delta;
    if (s->pixelType) cs.pixelType = *s->pixelType;
  }
  r.n.convert = cs;
}

void Parser::resolveMap(RawNode& r, const fs::path& dir, const std::string& where) {
  const bool built = r.n.panorama.has_value();
  if (r.n.mapAsWritten.empty() && built && r.hasId)
    r.n.mapAsWritten = buildCachePath(file_, r.n.id);
  if (r.n.mapAsWritten.empty()) return;
  fs::path p(r.n.mapAsWritten);
  if (p.is_relative()) p = dir / p;
  r.n.map = p.lexically_normal().string();
  if (!options_.checkMapFiles) return;
  std::error_code ec;
  const auto st = fs::status(r.n.map, ec);
  if (r.n.northFromMap && fs::is_regular_file(st)) {
    std::string why;
    try {
      const MapHeader header = readMapHeader(r.n.map);
      if (header.meta.headingDeg)
        r.n.north = wrapDegrees(*header.meta.headingDeg);
      else
        why =
            "has no heading (occ:heading: occ convert --heading, or a photo with GPano "
            "PoseHeadingDegrees)";
    } catch (const std::exception& e) {
      why = std::string("does not read (") + e.what() + ")";
    }
    if (!why.empty())
      warning(r.northMark, "north-map",
              where + ": north: map, but map '" + r.n.mapAsWritten + "' " + why + "; north 0");
  }
  if (fs::is_directory(st)) {
    error(r.n.mapMark, "missing-map",
          where + ": map '" + r.n.mapAsWritten + "' is a directory, expected a map file");
  } else if (!fs::exists(st)) {
    if (built)
      error(r.n.mapMark, "missing-map",
            where + ": map not built yet (looked for " + r.n.map + "); run 'occ build " + file_ +
                "'");
    else
      error(r.n.mapMark, "missing-map",
            where + ": map file '" + r.n.mapAsWritten + "' not found (looked for " + r.n.map + ")");
  }
}

Tour Parser::tour(const YAML::Node& root, const fs::path& dir) {
  Tour t;
  t.file = file_;
  t.dir = dir.string();
  if (root.IsNull()) {
    error({1, 1}, "empty", "empty tour file (expected a mapping with 'occ_tour' and 'nodes')");
    return t;
  }
  if (!root.IsMap()) {
    error(markOf(root), "type",
          "a tour file is a mapping with 'occ_tour' and 'nodes', got " + describe(root));
    return t;
  }
  bool hasVersion = false, hasNodes = false;
  std::optional<std::string> start;
  SourceMark startMark;
  RawCommon defaults;
  std::vector<RawNode> nodes;
  for (const auto& e :
       entries(root, {"occ_tour", "title", "start", "defaults", "nodes"}, "the tour")) {
    if (e.key == "occ_tour") {
      hasVersion = true;
      auto v = number(e.value, "occ_tour");
      if (v && *v != double(kTourFormatVersion))
        error(markOf(e.value), "version",
              "occ_tour: unsupported format version " + fmtNum(*v) + " (this occ reads " +
                  std::to_string(kTourFormatVersion) + ")");
    } else if (e.key == "title") {
      if (auto s = string(e.value, "title")) t.title = *s;
    } else if (e.key == "start") {
      startMark = markOf(e.value);
      start = string(e.value, "start");
    } else if (e.key == "defaults") {
      if (!expectMap(e.value, "defaults")) continue;
      for (const auto& d : entries(e.value, kCommonKeys, "defaults"))
        common(d, defaults, "defaults");
    } else if (e.key == "nodes") {
      hasNodes = true;
      if (!e.value.IsSequence() || e.value.size() == 0) {
        error(markOf(e.value), "type",
              "nodes: expected a non-empty list of nodes, got " +
                  (e.value.IsSequence() ? std::string("an empty list") : describe(e.value)));
        continue;
      }
      for (size_t i = 0; i < e.value.size(); ++i)
        nodes.push_back(node(e.value[i], "nodes[" + std::to_string(i) + "]", dir));
    }
  }
  if (!hasVersion)
    error(markOf(root), "missing", "missing required key 'occ_tour' (the format version, 1)");
  if (!hasNodes) error(markOf(root), "missing", "missing required key 'nodes'");

  // Ids: unique among nodes; hotspot ids unique within their node.
  std::map<std::string, SourceMark> ids;
  std::vector<std::string> idList;
  for (auto& r : nodes) {
    if (!r.hasId) continue;
    if (auto it = ids.find(r.n.id); it != ids.end()) {
      error(r.n.idMark, "duplicate-id",
            "duplicate node id '" + r.n.id + "' (first at line " + std::to_string(it->second.line) +
                ")");
      continue;
    }
    ids[r.n.id] = r.n.idMark;
    idList.push_back(r.n.id);
  }
  auto indexOf = [&](const std::string& id) {
    for (size_t i = 0; i < nodes.size(); ++i)
      if (nodes[i].hasId && nodes[i].n.id == id) return int(i);
    return -1;
  };
  auto whereOf = [&](size_t i) {
    return nodes[i].hasId ? "node '" + nodes[i].n.id + "'" : "nodes[" + std::to_string(i) + "]";
  };

  for (size_t i = 0; i < nodes.size(); ++i) {
    resolveCommon(nodes[i], defaults, whereOf(i));
    resolveMap(nodes[i], dir, whereOf(i));
  }

  for (size_t i = 0; i < nodes.size(); ++i) {
    RawNode& r = nodes[i];
    const std::string where = whereOf(i);
    std::map<std::string, SourceMark> hotIds;
    for (auto& rh : r.hotspots) {
      Hotspot& h = rh.h;
      const std::string hw = where + ", hotspot '" + h.id + "'";
      if (!h.id.empty()) {
        if (auto it = hotIds.find(h.id); it != hotIds.end())
          error(h.mark, "duplicate-id",
                where + ": duplicate hotspot id '" + h.id + "' (first at line " +
                    std::to_string(it->second.line) + ")");
        else
          hotIds[h.id] = h.mark;
      }
      if (rh.hasTarget) {
        h.targetIndex = indexOf(h.target);
        if (h.targetIndex < 0) {
          std::string msg = hw + " targets unknown node '" + h.target + "'";
          const std::string near = nearestWord(h.target, idList);
          if (!near.empty()) msg += " (did you mean '" + near + "'?)";
          error(h.targetMark, "unknown-target", msg);
        } else if (h.targetIndex == int(i)) {
          warning(h.targetMark, "self-link", hw + " links to its own node");
        }
      }
      // Direction: as written, or from the two nodes' positions (and each node's north).
      std::optional<std::pair<double, double>> fromPositions;
      if (h.targetIndex >= 0 && r.n.position && nodes[h.targetIndex].n.position) {
        if (auto d = worldDirection(*r.n.position, *nodes[h.targetIndex].n.position))
          fromPositions = std::make_pair(wrapDegrees(d->first - r.n.north), d->second);
      }
      if (rh.yaw) {
        h.yaw = wrapDegrees(*rh.yaw);
      } else if (fromPositions) {
        h.yaw = fromPositions->first;
        h.autoDirection = true;
      }
      if (rh.pitch) {
        h.pitch = *rh.pitch;
      } else if (fromPositions) {
        h.pitch = fromPositions->second;
        h.autoDirection = true;
      }
      // A key that is present but invalid was reported where it stands; an unknown target
      // was reported too, so its missing direction would only repeat it.
      const bool unknownTarget = rh.hasTarget && h.targetIndex < 0;
      if (((!rh.yawKey && !rh.yaw) || (!rh.pitchKey && !rh.pitch)) && !fromPositions &&
          !unknownTarget)
        error(h.mark, "missing",
              hw + ": needs " +
                  (!rh.yawKey && !rh.pitchKey ? "yaw and pitch"
                   : !rh.yawKey               ? "yaw"
                                              : "pitch") +
                  (h.isLink() ? " (or a position on both nodes)" : std::string()));
      if (rh.transition.type || rh.transition.duration) {
        const TransitionSpec base =
            h.targetIndex >= 0 ? nodes[h.targetIndex].n.transition : defaultTransition();
        h.transition = TransitionSpec{rh.transition.type.value_or(base.type),
                                      rh.transition.duration.value_or(base.duration)};
      }
      r.n.hotspots.push_back(h);
    }
  }

  for (auto& r : nodes) t.nodes.push_back(std::move(r.n));
  if (start) {
    t.start = t.find(*start);
    if (t.start < 0) {
      std::string msg = "start: unknown node '" + *start + "'";
      const std::string near = nearestWord(*start, idList);
      if (!near.empty()) msg += " (did you mean '" + near + "'?)";
      error(startMark, "unknown-target", msg);
      t.start = 0;
    }
  }
  return t;
}

}  // namespace tour_detail

namespace {

fs::path absoluteDir(const std::string& path) {
  return fs::path(absoluteParentDir(path));
}

SourceMark markOfException(const YAML::Exception& e) {
  return e.mark.is_null() ? SourceMark{} : SourceMark{e.mark.line + 1, e.mark.column + 1};
}

}  // namespace

TourLoad parseTour(std::string_view text, const std::string& path, const TourLoadOptions& options) {
  tour_detail::Parser p(path, options);
  TourLoad out;
  YAML::Node root;
  try {
    root = YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    // yaml-cpp 0.7 stops runaway nesting with DeepRecursion but gives it the message "bad file".
    const bool deep = dynamic_cast<const YAML::DeepRecursion*>(&e) != nullptr;
    p.error(markOfException(e), "yaml",
            deep ? std::string("not valid YAML: nested too deeply") : "not valid YAML: " + e.msg);
    out.diagnostics = std::move(p.diags);
    return out;
  }
  try {
    out.tour = p.tour(root, absoluteDir(path));
  } catch (const YAML::Exception& e) {
    // Defensive: yaml-cpp reports misuse as exceptions; never let one escape as a crash.
    p.error(markOfException(e), "yaml", e.msg);
  }
  out.diagnostics = std::move(p.diags);
  // In file order, as a compiler reports: the checks run in passes, the reader reads top down.
  std::stable_sort(out.diagnostics.begin(), out.diagnostics.end(),
                   [](const Diagnostic& a, const Diagnostic& b) {
                     return a.line != b.line ? a.line < b.line : a.column < b.column;
                   });
  return out;
}

TourLoad loadTour(const std::string& path, const TourLoadOptions& options) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    TourLoad out;
    out.diagnostics.push_back(
        {path, 0, 0, Severity::Error, "is a directory, expected a tour file", "io"});
    return out;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    TourLoad out;
    out.diagnostics.push_back(
        {path, 0, 0, Severity::Error,
         fs::exists(path, ec) ? "cannot be read (permission denied?)" : "no such file", "io"});
    return out;
  }
  std::ostringstream buf;
  buf << in.rdbuf();
  const std::string text = buf.str();
  // A binary file is not YAML: say so instead of letting the scanner report a stray byte.
  if (text.find('\0') != std::string::npos) {
    TourLoad out;
    out.diagnostics.push_back(
        {path, 1, 1, Severity::Error, "not a tour file (binary data; expected YAML text)", "yaml"});
    return out;
  }
  return parseTour(text, path, options);
}

Tour loadTourOrThrow(const std::string& path, const TourLoadOptions& options) {
  TourLoad l = loadTour(path, options);
  if (!l.ok()) {
    std::vector<Diagnostic> errors;
    for (auto& d : l.diagnostics)
      if (d.severity == Severity::Error) errors.push_back(d);
    throw TourError(std::move(errors));
  }
  return std::move(l.tour);
}

}  // namespace occ
