#include "engine/tour/tour.hpp"

#include "engine/diag/yaml_checker.hpp"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace fs = std::filesystem;

namespace occ {

Camera defaultView() { return Camera{0.0, 0.0, 90.0}; }

ViewLimits defaultTourLimits() {
  ViewLimits l;
  l.pitchMin = -90.0;
  l.pitchMax = 90.0;
  l.fovMin = 20.0;
  l.fovMax = 120.0;
  return l;
}

TransitionSpec defaultTransition() { return TransitionSpec{TransitionType::Blend, 0.5}; }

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

namespace {

// Everything parsed from one `view:` / `limits:` / `transition:` block, each field optional, so
// that `defaults:` and a node merge key by key (a node's own keys win).
struct RawView {
  std::optional<double> yaw, pitch, fov;
  SourceMark mark;
};
struct RawLimits {
  std::optional<std::pair<double, double>> yaw, pitch, fov;
};
struct RawTransition {
  std::optional<TransitionType> type;
  std::optional<double> duration;
};
struct RawCommon {
  RawView view;
  RawLimits limits;
  RawTransition transition;
  std::optional<double> exposure;
  SourceMark viewMark;
};

struct RawHotspot {
  Hotspot h;
  std::optional<double> yaw, pitch;
  bool yawKey = false, pitchKey = false;  // present in the file (valid or not)
  RawTransition transition;
  bool hasTarget = false;
};

struct RawNode {
  TourNode n;
  RawCommon common;
  std::vector<RawHotspot> hotspots;
  bool hasId = false;
};

class Parser : public YamlChecker {
 public:
  Parser(std::string file, TourLoadOptions options)
      : YamlChecker(std::move(file)), options_(options) {}

  std::optional<std::pair<double, double>> pair(const YAML::Node& n, const std::string& what) {
    if (!n.IsSequence() || n.size() != 2) {
      error(markOf(n), "type", what + ": expected a list of two numbers [min, max], got " +
                                   (n.IsSequence() ? "a list of " + std::to_string(n.size())
                                                   : describe(n)));
      return std::nullopt;
    }
    auto a = number(n[0], what + " min"), b = number(n[1], what + " max");
    if (!a || !b) return std::nullopt;
    return std::make_pair(*a, *b);
  }

  RawView view(const YAML::Node& n, const std::string& where) {
    RawView v;
    v.mark = markOf(n);
    if (!expectMap(n, where)) return v;
    for (const auto& e : entries(n, {"yaw", "pitch", "fov"}, where)) {
      if (e.key == "yaw") v.yaw = number(e.value, where + ".yaw");
      if (e.key == "pitch") v.pitch = numberIn(e.value, where + ".pitch", -90.0, 90.0);
      if (e.key == "fov") v.fov = numberIn(e.value, where + ".fov", 0.0, 180.0, true, true);
    }
    return v;
  }

  RawLimits limits(const YAML::Node& n, const std::string& where) {
    RawLimits l;
    if (!expectMap(n, where)) return l;
    for (const auto& e : entries(n, {"yaw", "pitch", "fov"}, where)) {
      auto p = pair(e.value, where + "." + e.key);
      if (!p) continue;
      const SourceMark m = markOf(e.value);
      if (e.key == "yaw") {
        // The arc from `a` rightwards to `b` ([170, 190] holds 180 and -175; [90, -90] is the
        // back half). Stored as from in (-180, 180] and to = from + the arc's length.
        const double span = p->second - p->first;
        if (span >= 360.0) {
          l.yaw = std::make_pair(-180.0, 180.0);
        } else {
          double len = std::fmod(span, 360.0);
          if (len < 0.0) len += 360.0;
          const double from = wrapDegrees(p->first);
          l.yaw = std::make_pair(from, from + len);
        }
      } else if (e.key == "pitch") {
        if (p->first < -90.0 || p->second > 90.0 || p->first > p->second) {
          error(m, "range", where + ".pitch: [" + fmtNum(p->first) + ", " + fmtNum(p->second) +
                                "] must be an interval within [-90, 90] with min <= max");
          continue;
        }
        l.pitch = p;
      } else {
        if (!(p->first > 0.0) || !(p->second < 180.0) || p->first > p->second) {
          error(m, "range", where + ".fov: [" + fmtNum(p->first) + ", " + fmtNum(p->second) +
                                "] must be an interval within (0, 180) with min <= max");
          continue;
        }
        l.fov = p;
      }
    }
    return l;
  }

  RawTransition transition(const YAML::Node& n, const std::string& where) {
    RawTransition t;
    if (!expectMap(n, where)) return t;
    for (const auto& e : entries(n, {"type", "duration"}, where)) {
      if (e.key == "type") {
        auto s = string(e.value, where + ".type");
        if (!s) continue;
        t.type = parseTransitionType(*s);
        if (!t.type) {
          std::string msg = where + ".type: unknown transition '" + *s +
                            "' (known: cut, blend, zoom-blend)";
          const std::string near = nearestWord(*s, {"cut", "blend", "zoom-blend"});
          if (!near.empty()) msg += "; did you mean '" + near + "'?";
          error(markOf(e.value), "range", msg);
        }
      } else {
        auto d = number(e.value, where + ".duration");
        if (d && *d < 0.0) {
          error(markOf(e.value), "range",
                where + ".duration: " + fmtNum(*d) + " is negative (seconds, 0 for a cut)");
          d.reset();
        }
        t.duration = d;
      }
    }
    return t;
  }

  // view / limits / transition / exposure: the keys `defaults:` and a node share.
  bool common(const Entry& e, RawCommon& c, const std::string& where) {
    if (e.key == "view") {
      c.view = view(e.value, where + ".view");
      c.viewMark = markOf(e.value);
    } else if (e.key == "limits") {
      c.limits = limits(e.value, where + ".limits");
    } else if (e.key == "transition") {
      c.transition = transition(e.value, where + ".transition");
    } else if (e.key == "exposure") {
      c.exposure = number(e.value, where + ".exposure");
    } else {
      return false;
    }
    return true;
  }

  RawHotspot hotspot(const YAML::Node& n, const std::string& where) {
    RawHotspot r;
    r.h.mark = markOf(n);
    r.h.pitchMark = r.h.mark;
    if (!expectMap(n, where)) return r;
    bool hasId = false;
    for (const auto& e : entries(n, {"id", "title", "target", "yaw", "pitch", "target_view",
                                     "transition", "text"},
                                 where)) {
      if (e.key == "id") {
        if (auto s = string(e.value, where + ".id")) r.h.id = *s, hasId = true;
      } else if (e.key == "title") {
        if (auto s = string(e.value, where + ".title")) r.h.title = *s;
      } else if (e.key == "text") {
        if (auto s = string(e.value, where + ".text")) r.h.text = *s;
      } else if (e.key == "target") {
        r.h.targetMark = markOf(e.value);
        if (auto s = string(e.value, where + ".target")) r.h.target = *s, r.hasTarget = true;
      } else if (e.key == "yaw") {
        r.yawKey = true;
        r.yaw = number(e.value, where + ".yaw");
      } else if (e.key == "pitch") {
        r.h.pitchMark = markOf(e.value);
        r.pitchKey = true;
        r.pitch = numberIn(e.value, where + ".pitch", -90.0, 90.0);
      } else if (e.key == "target_view") {
        const RawView v = view(e.value, where + ".target_view");
        r.h.targetView = {v.yaw, v.pitch, v.fov};
      } else if (e.key == "transition") {
        // Fields the override leaves out come from the target node's transition (resolved later).
        r.transition = transition(e.value, where + ".transition");
      }
    }
    if (!hasId) error(r.h.mark, "missing", where + ": missing required key 'id'");
    if (!r.hasTarget && r.h.text.empty())
      error(r.h.mark, "missing",
            where + ": a hotspot needs a 'target' (a link) or a 'text' (an info hotspot)");
    if (r.hasTarget && !r.h.text.empty())
      warning(r.h.mark, "link-with-text",
              where + ": has both 'target' and 'text'; it is a link and the text is its label");
    return r;
  }

  RawNode node(const YAML::Node& n, const std::string& where) {
    RawNode r;
    r.n.mark = markOf(n);
    r.n.idMark = r.n.mark;
    r.n.mapMark = r.n.mark;
    if (!expectMap(n, where)) return r;
    bool hasMap = false, idKey = false;
    for (const auto& e : entries(n, {"id", "title", "map", "north", "position", "view", "limits",
                                     "transition", "exposure", "hotspots"},
                                 where)) {
      if (common(e, r.common, where)) continue;
      if (e.key == "id") {
        r.n.idMark = markOf(e.value);
        idKey = true;
        if (auto s = string(e.value, where + ".id")) r.n.id = *s, r.hasId = true;
      } else if (e.key == "title") {
        if (auto s = string(e.value, where + ".title")) r.n.title = *s;
      } else if (e.key == "map") {
        r.n.mapMark = markOf(e.value);
        hasMap = true;
        if (auto s = string(e.value, where + ".map")) r.n.mapAsWritten = *s;
      } else if (e.key == "north") {
        if (auto v = number(e.value, where + ".north")) r.n.north = wrapDegrees(*v);
      } else if (e.key == "position") {
        if (!e.value.IsSequence() || e.value.size() != 3) {
          error(markOf(e.value), "type",
                where + ".position: expected a list of three numbers [x, y, z] (metres), got " +
                    (e.value.IsSequence() ? "a list of " + std::to_string(e.value.size())
                                          : describe(e.value)));
          continue;
        }
        auto x = number(e.value[0], where + ".position x");
        auto y = number(e.value[1], where + ".position y");
        auto z = number(e.value[2], where + ".position z");
        if (x && y && z) r.n.position = Vec3d{*x, *y, *z};
      } else if (e.key == "hotspots") {
        if (!e.value.IsSequence()) {
          error(markOf(e.value), "type",
                where + ".hotspots: expected a list of hotspots, got " + describe(e.value));
          continue;
        }
        for (size_t i = 0; i < e.value.size(); ++i)
          r.hotspots.push_back(hotspot(e.value[i], where + ".hotspots[" + std::to_string(i) + "]"));
      }
    }
    if (!idKey) error(r.n.mark, "missing", where + ": missing required key 'id'");
    if (!hasMap) error(r.n.mark, "missing", where + ": missing required key 'map'");
    return r;
  }

  // Merges defaults and a node's own keys into the node's final view, limits, transition, exposure.
  void resolveCommon(RawNode& r, const RawCommon& d, const std::string& where) {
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
  }

  Tour tour(const YAML::Node& root, const fs::path& dir) {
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
    for (const auto& e : entries(root, {"occ_tour", "title", "start", "defaults", "nodes"},
                                 "the tour")) {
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
        for (const auto& d : entries(e.value, {"view", "limits", "transition", "exposure"},
                                     "defaults"))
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
          nodes.push_back(node(e.value[i], "nodes[" + std::to_string(i) + "]"));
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
              "duplicate node id '" + r.n.id + "' (first at line " +
                  std::to_string(it->second.line) + ")");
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

    for (size_t i = 0; i < nodes.size(); ++i) {
      RawNode& r = nodes[i];
      const std::string where = r.hasId ? "node '" + r.n.id + "'" : "nodes[" + std::to_string(i) + "]";
      resolveCommon(r, defaults, where);
      if (!r.n.mapAsWritten.empty()) {
        fs::path p(r.n.mapAsWritten);
        if (p.is_relative()) p = dir / p;
        r.n.map = p.lexically_normal().string();
        if (options_.checkMapFiles) {
          std::error_code ec;
          const auto st = fs::status(r.n.map, ec);
          if (!fs::exists(st))
            error(r.n.mapMark, "missing-map",
                  where + ": map file '" + r.n.mapAsWritten + "' not found (looked for " + r.n.map +
                      ")");
          else if (fs::is_directory(st))
            error(r.n.mapMark, "missing-map",
                  where + ": map '" + r.n.mapAsWritten + "' is a directory, expected a map file");
        }
      }
    }

    for (size_t i = 0; i < nodes.size(); ++i) {
      RawNode& r = nodes[i];
      const std::string where = r.hasId ? "node '" + r.n.id + "'" : "nodes[" + std::to_string(i) + "]";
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
                hw + ": needs " + (!rh.yawKey && !rh.pitchKey ? "yaw and pitch"
                                   : !rh.yawKey             ? "yaw"
                                                            : "pitch") +
                    (h.isLink() ? " (or a position on both nodes)" : std::string()));
        if (rh.transition.type || rh.transition.duration) {
          const TransitionSpec base = h.targetIndex >= 0 ? nodes[h.targetIndex].n.transition
                                                         : defaultTransition();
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

 private:
  TourLoadOptions options_;
};

fs::path absoluteDir(const std::string& path) {
  std::error_code ec;
  fs::path abs = fs::absolute(fs::path(path), ec);
  if (ec) abs = fs::path(path);
  return abs.lexically_normal().parent_path();
}

}  // namespace

TourLoad parseTour(std::string_view text, const std::string& path, const TourLoadOptions& options) {
  Parser p(path, options);
  TourLoad out;
  YAML::Node root;
  try {
    root = YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    const SourceMark m = e.mark.is_null() ? SourceMark{} : SourceMark{e.mark.line + 1, e.mark.column + 1};
    // yaml-cpp 0.7 stops runaway nesting with DeepRecursion but gives it the message "bad file".
    const bool deep = dynamic_cast<const YAML::DeepRecursion*>(&e) != nullptr;
    p.error(m, "yaml", deep ? std::string("not valid YAML: nested too deeply") : "not valid YAML: " + e.msg);
    out.diagnostics = std::move(p.diags);
    return out;
  }
  try {
    out.tour = p.tour(root, absoluteDir(path));
  } catch (const YAML::Exception& e) {
    // Defensive: yaml-cpp reports misuse as exceptions; never let one escape as a crash.
    const SourceMark m = e.mark.is_null() ? SourceMark{} : SourceMark{e.mark.line + 1, e.mark.column + 1};
    p.error(m, "yaml", e.msg);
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
    out.diagnostics.push_back({path, 0, 0, Severity::Error, "is a directory, expected a tour file", "io"});
    return out;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    TourLoad out;
    out.diagnostics.push_back({path, 0, 0, Severity::Error,
                               fs::exists(path, ec) ? "cannot be read (permission denied?)"
                                                    : "no such file",
                               "io"});
    return out;
  }
  std::ostringstream buf;
  buf << in.rdbuf();
  const std::string text = buf.str();
  // A binary file is not YAML: say so instead of letting the scanner report a stray byte.
  if (text.find('\0') != std::string::npos) {
    TourLoad out;
    out.diagnostics.push_back({path, 1, 1, Severity::Error,
                               "not a tour file (binary data; expected YAML text)", "yaml"});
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
  return {n.map, n.view, n.limits, n.exposure};
}

}  // namespace occ
