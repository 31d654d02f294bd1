// The tour file, block by block (engine/tour/tour_parser.hpp): each reader reports what is wrong
// where it stands and goes on, so that a file's problems come out together.
#include "engine/tour/tour_parser.hpp"

#include <cmath>

namespace fs = std::filesystem;

namespace occ::tour_detail {

std::optional<std::pair<double, double>> Parser::pair(const YAML::Node& n,
                                                      const std::string& what) {
  if (!n.IsSequence() || n.size() != 2) {
    error(markOf(n), "type",
          what + ": expected a list of two numbers [min, max], got " +
              (n.IsSequence() ? "a list of " + std::to_string(n.size()) : describe(n)));
    return std::nullopt;
  }
  auto a = number(n[0], what + " min"), b = number(n[1], what + " max");
  if (!a || !b) return std::nullopt;
  return std::make_pair(*a, *b);
}

RawView Parser::view(const YAML::Node& n, const std::string& where) {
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

RawLimits Parser::limits(const YAML::Node& n, const std::string& where) {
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
        error(m, "range",
              where + ".pitch: [" + fmtNum(p->first) + ", " + fmtNum(p->second) +
                  "] must be an interval within [-90, 90] with min <= max");
        continue;
      }
      l.pitch = p;
    } else {
      if (!(p->first > 0.0) || !(p->second < 180.0) || p->first > p->second) {
        error(m, "range",
              where + ".fov: [" + fmtNum(p->first) + ", " + fmtNum(p->second) +
                  "] must be an interval within (0, 180) with min <= max");
        continue;
      }
      l.fov = p;
    }
  }
  return l;
}

RawTransition Parser::transition(const YAML::Node& n, const std::string& where) {
  RawTransition t;
  if (!expectMap(n, where)) return t;
  for (const auto& e : entries(n, {"type", "duration"}, where)) {
    if (e.key == "type") {
      auto s = string(e.value, where + ".type");
      if (!s) continue;
      t.type = parseTransitionType(*s);
      if (!t.type) {
        std::string msg =
            where + ".type: unknown transition '" + *s + "' (known: cut, blend, zoom-blend)";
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

RawConvert Parser::convert(const YAML::Node& n, const std::string& where) {
  RawConvert c;
  c.mark = markOf(n);
  c.given = true;
  if (!expectMap(n, where)) return c;
  bool width = false, delta = false;
  for (const auto& e : entries(n, {"layout", "width", "delta", "pixel_type"}, where)) {
    if (e.key == "layout") {
      auto s = string(e.value, where + ".layout");
      if (!s) continue;
      c.layout = parseLayoutKind(*s);
      if (!c.layout) {
        std::vector<std::string> names;
        for (LayoutKind k : kAllLayouts) names.emplace_back(layoutName(k));
        std::string msg = where + ".layout: unknown layout '" + *s +
                          "' (cross, clover, octahedral, cross-ea, latlong, cube)";
        const std::string near = nearestWord(*s, names);
        if (!near.empty()) msg += "; did you mean '" + near + "'?";
        error(markOf(e.value), "range", msg);
      }
    } else if (e.key == "width") {
      width = true;
      // occ convert's range for --width.
      if (auto v = numberIn(e.value, where + ".width", 4, 1000000)) {
        if (*v != std::floor(*v))
          error(markOf(e.value), "type",
                where + ".width: " + fmtNum(*v) + " is not a whole number");
        else
          c.width = int(*v);
      }
    } else if (e.key == "delta") {
      delta = true;
      c.delta = numberIn(e.value, where + ".delta", 1e-5, 0.5);  // occ convert's range
    } else if (e.key == "pixel_type") {
      auto s = string(e.value, where + ".pixel_type");
      if (!s) continue;
      if (*s == "auto")
        c.pixelType = std::optional<PixelType>();
      else if (*s == "half")
        c.pixelType = PixelType::Half;
      else if (*s == "float")
        c.pixelType = PixelType::Float;
      else
        error(markOf(e.value), "range",
              where + ".pixel_type: '" + *s + "' is not auto, half or float");
    }
  }
  if (width && delta)
    error(c.mark, "conflict",
          where + ": give 'width' or 'delta', not both (one is 2 pi / the other)");
  return c;
}

std::optional<Autorotate> Parser::autorotate(const YAML::Node& n, const std::string& where) {
  if (!expectMap(n, where)) return std::nullopt;
  Autorotate a;
  bool speed = false, ok = true;
  for (const auto& e : entries(n, {"speed", "after"}, where)) {
    if (e.key == "speed") {
      speed = true;
      auto v = number(e.value, where + ".speed");
      if (v) a.speed = *v;
      ok = ok && v.has_value();
    } else {
      auto v = number(e.value, where + ".after");
      if (v && *v < 0.0) {
        error(markOf(e.value), "range", where + ".after: " + fmtNum(*v) + " is negative (seconds)");
        v.reset();
      }
      if (v) a.after = *v;
      ok = ok && v.has_value();
    }
  }
  if (!speed)
    error(markOf(n), "missing", where + ": missing required key 'speed' (degrees a second)");
  if (!speed || !ok) return std::nullopt;
  return a;
}

std::optional<PanoramaSource> Parser::panorama(const YAML::Node& n, const std::string& where,
                                               const fs::path& dir) {
  PanoramaSource p;
  p.mark = markOf(n);
  auto resolve = [&](const std::string& f) {
    fs::path q(f);
    if (q.is_relative()) q = dir / q;
    return q.lexically_normal().string();
  };
  if (n.IsScalar()) {  // panorama: photo.jpg
    auto s = string(n, where);
    if (!s) return std::nullopt;
    p.files = {resolve(*s)};
    p.filesAsWritten = {*s};
    return p;
  }
  if (!n.IsMap()) {
    error(
        markOf(n), "type",
        where + ": expected an image path or a mapping with 'image' or 'cube', got " + describe(n));
    return std::nullopt;
  }
  bool image = false, cube = false, ok = true;
  for (const auto& e :
       entries(n, {"image", "cube", "hfov", "vfov", "v_offset", "horizon"}, where)) {
    if (e.key == "image") {
      image = true;
      auto s = string(e.value, where + ".image");
      if (s) p.files = {resolve(*s)}, p.filesAsWritten = {*s};
      ok = ok && s.has_value();
    } else if (e.key == "cube") {
      cube = true;
      p.kind = PanoramaSource::Kind::Cube;
      if (!e.value.IsSequence() || e.value.size() != 6) {
        error(markOf(e.value), "type",
              where + ".cube: expected the six faces [front, right, back, left, up, down], got " +
                  (e.value.IsSequence() ? "a list of " + std::to_string(e.value.size())
                                        : describe(e.value)));
        ok = false;
        continue;
      }
      int faces = 0;
      for (std::size_t i = 0; i < 6; ++i) {
        if (e.value[i].IsNull()) {  // a missing face (a partial cube): black
          p.files.emplace_back();
          p.filesAsWritten.emplace_back();
          continue;
        }
        auto s = string(e.value[i], where + ".cube[" + std::to_string(i) + "]");
        ok = ok && s.has_value();
        p.files.push_back(s ? resolve(*s) : std::string());
        p.filesAsWritten.push_back(s.value_or(""));
        faces += s.has_value();
      }
      if (ok && faces == 0) {
        error(markOf(e.value), "range", where + ".cube: every face is null");
        ok = false;
      }
    } else if (e.key == "hfov") {
      p.hfov = numberIn(e.value, where + ".hfov", 0.0, 360.0, true, false);
      ok = ok && p.hfov.has_value();
    } else if (e.key == "vfov") {
      p.vfov = numberIn(e.value, where + ".vfov", 0.0, 180.0, true, false);
      ok = ok && p.vfov.has_value();
    } else if (e.key == "v_offset") {
      auto v = numberIn(e.value, where + ".v_offset", -90.0, 90.0);
      if (v) p.vOffset = *v;
      ok = ok && v.has_value();
    } else if (e.key == "horizon") {
      if (!expectMap(e.value, where + ".horizon")) {
        ok = false;
        continue;
      }
      for (const auto& h : entries(e.value, {"pitch", "roll"}, where + ".horizon")) {
        auto v = numberIn(h.value, where + ".horizon." + h.key, -90.0, 90.0);
        if (v) (h.key == "pitch" ? p.horizonPitch : p.horizonRoll) = *v;
        ok = ok && v.has_value();
      }
    }
  }
  if (image == cube) {
    error(p.mark, image ? "conflict" : "missing",
          where + (image ? ": give 'image' or 'cube', not both"
                         : ": needs 'image' (an equirectangular photo) or 'cube' (six faces)"));
    return std::nullopt;
  }
  if (cube && (p.hfov || p.vfov || p.vOffset != 0.0)) {
    error(p.mark, "conflict",
          where +
              ": hfov, vfov and v_offset describe a partial "
              "equirectangular image, not a cube");
    ok = false;
  }
  if (p.vOffset != 0.0 && !p.vfov && !p.hfov) {
    error(p.mark, "missing", where + ": v_offset places a partial image; give its hfov or vfov");
    ok = false;
  }
  if (!ok) return std::nullopt;
  return p;
}

bool Parser::common(const Entry& e, RawCommon& c, const std::string& where) {
  if (e.key == "view") {
    c.view = view(e.value, where + ".view");
    c.viewMark = markOf(e.value);
  } else if (e.key == "limits") {
    c.limits = limits(e.value, where + ".limits");
  } else if (e.key == "transition") {
    c.transition = transition(e.value, where + ".transition");
  } else if (e.key == "convert") {
    c.convert = convert(e.value, where + ".convert");
  } else if (e.key == "exposure") {
    c.exposure = number(e.value, where + ".exposure");
  } else if (e.key == "autorotate") {
    c.autorotate = autorotate(e.value, where + ".autorotate");
  } else {
    return false;
  }
  return true;
}

RawHotspot Parser::hotspot(const YAML::Node& n, const std::string& where) {
  RawHotspot r;
  r.h.mark = markOf(n);
  r.h.pitchMark = r.h.mark;
  if (!expectMap(n, where)) return r;
  bool hasId = false;
  for (const auto& e : entries(
           n, {"id", "title", "target", "yaw", "pitch", "target_view", "transition", "text", "url"},
           where)) {
    if (e.key == "id") {
      if (auto s = string(e.value, where + ".id")) r.h.id = *s, hasId = true;
    } else if (e.key == "title") {
      if (auto s = string(e.value, where + ".title")) r.h.title = *s;
    } else if (e.key == "text") {
      if (auto s = string(e.value, where + ".text")) r.h.text = *s;
    } else if (e.key == "url") {
      if (auto s = string(e.value, where + ".url")) r.h.url = *s;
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

RawNode Parser::node(const YAML::Node& n, const std::string& where, const fs::path& dir) {
  RawNode r;
  r.n.mark = markOf(n);
  r.n.idMark = r.n.mark;
  r.n.mapMark = r.n.mark;
  if (!expectMap(n, where)) return r;
  bool hasMap = false, hasPanorama = false, idKey = false;
  std::vector<std::string> keys = {"id",    "title",    "map",     "panorama",
                                   "north", "position", "hotspots"};
  keys.insert(keys.end(), kCommonKeys.begin(), kCommonKeys.end());
  for (const auto& e : entries(n, keys, where)) {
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
    } else if (e.key == "panorama") {
      hasPanorama = true;
      if (!hasMap) r.n.mapMark = markOf(e.value);
      r.n.panorama = panorama(e.value, where + ".panorama", dir);
    } else if (e.key == "north") {
      r.northMark = markOf(e.value);
      if (e.value.IsScalar() && e.value.Scalar() == "map")
        r.n.northFromMap = true;  // the map's heading (tour_load.cpp: resolveMap)
      else if (auto v = number(e.value, where + ".north"))
        r.n.north = wrapDegrees(*v);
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
  if (!hasMap && !hasPanorama)
    error(r.n.mark, "missing",
          where + ": missing required key 'map' (or 'panorama', a photo that occ build converts)");
  if (r.common.convert.given && !hasPanorama)
    warning(r.common.convert.mark, "convert-without-panorama",
            where + ": 'convert' applies to a 'panorama' (occ build); this node has a map only");
  return r;
}

}  // namespace occ::tour_detail
