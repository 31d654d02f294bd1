// An imported tour as a tour file (docs/tour-format.md): every string double-quoted with YAML's
// escapes, numbers at ten significant digits, hotspots one flow mapping a line.
#include "engine/author/import.hpp"
#include "engine/author/import_util.hpp"
#include "engine/author/yaml_patch.hpp"

#include <filesystem>
#include <initializer_list>
#include <optional>
#include <sstream>

namespace fs = std::filesystem;

namespace occ {

namespace {

using import_util::fmt;

// A YAML double-quoted scalar (engine/author/yaml_patch.hpp).
std::string q(const std::string& s) {
  return yaml_patch::quote(s);
}

std::string pair(const std::pair<double, double>& p) {
  return std::string("[").append(fmt(p.first)).append(", ").append(fmt(p.second)).append("]");
}

std::string transition(const TransitionSpec& t) {
  return std::string("{type: ") + (t.type == TransitionType::Cut ? "cut" : "blend") +
         ", duration: " + fmt(t.duration) + "}";
}

std::string autorotate(const Autorotate& a) {
  return "{speed: " + fmt(a.speed) + ", after: " + fmt(a.after) + "}";
}

std::string relative(const std::string& file, const fs::path& outDir) {
  if (file.empty()) return "";
  const fs::path rel = fs::path(file).lexically_relative(outDir);
  return rel.empty() ? file : rel.string();
}

std::string panorama(const ImportedNode& n, const fs::path& outDir) {
  const PanoramaSource& p = n.panorama;
  if (p.kind == PanoramaSource::Kind::Cube) {
    std::string s = "{cube: [";
    for (std::size_t f = 0; f < p.files.size(); ++f) {
      if (f) s += ", ";
      s += p.files[f].empty() ? "null" : q(relative(p.files[f], outDir));
    }
    s += "]";
    if (p.horizonPitch != 0 || p.horizonRoll != 0)
      s += ", horizon: {pitch: " + fmt(p.horizonPitch) + ", roll: " + fmt(p.horizonRoll) + "}";
    return s + "}";
  }
  const std::string image = q(relative(p.files[0], outDir));
  if (!p.hfov && !p.vfov && p.horizonPitch == 0 && p.horizonRoll == 0) return image;
  std::string s = "{image: " + image;
  if (p.hfov) s += ", hfov: " + fmt(*p.hfov);
  if (p.vfov) s += ", vfov: " + fmt(*p.vfov);
  if (p.vOffset != 0) s += ", v_offset: " + fmt(p.vOffset);
  if (p.horizonPitch != 0 || p.horizonRoll != 0)
    s += ", horizon: {pitch: " + fmt(p.horizonPitch) + ", roll: " + fmt(p.horizonRoll) + "}";
  return s + "}";
}

// "{yaw: 1, fov: 2}" of the fields that are set (values already formatted), "" when none is.
std::string flow(std::initializer_list<std::pair<const char*, std::optional<std::string>>> fields) {
  std::string s;
  for (const auto& [key, value] : fields)
    if (value) s += (s.empty() ? "" : ", ") + std::string(key) + ": " + *value;
  return s.empty() ? s : "{" + s + "}";
}

std::optional<std::string> num(const std::optional<double>& v) {
  return v ? std::optional(fmt(*v)) : std::nullopt;
}

std::optional<std::string> range(const std::optional<std::pair<double, double>>& v) {
  return v ? std::optional(pair(*v)) : std::nullopt;
}

}  // namespace

std::string tourYaml(const ImportedTour& t, const std::string& outDirIn) {
  const fs::path outDir = fs::absolute(outDirIn).lexically_normal();
  std::ostringstream o;
  o << "# Imported by occ import " << t.source << " from "
    << relative(fs::absolute(t.configFile).lexically_normal().string(), outDir)
    << ".\n# Next: occ build tour.yaml (converts the photos into maps), then occ lint tour.yaml.\n";
  o << "occ_tour: 1\n";
  if (!t.title.empty()) o << "title: " << q(t.title) << "\n";
  o << "start: " << q(t.start) << "\n";
  o << "defaults:\n";
  if (t.fov) o << "  view: {fov: " << fmt(*t.fov) << "}\n";
  if (t.fovLimits) o << "  limits: {fov: " << pair(*t.fovLimits) << "}\n";
  o << "  transition: " << transition(t.transition) << "\n";
  if (t.autorotate) o << "  autorotate: " << autorotate(*t.autorotate) << "\n";
  o << "nodes:\n";
  for (const ImportedNode& n : t.nodes) {
    o << "  - id: " << q(n.id) << "\n";
    if (!n.title.empty()) o << "    title: " << q(n.title) << "\n";
    o << "    panorama: " << panorama(n, outDir) << "\n";
    if (n.north != 0) o << "    north: " << fmt(n.north) << "\n";
    if (const std::string v =
            flow({{"yaw", num(n.yaw)}, {"pitch", num(n.pitch)}, {"fov", num(n.fov)}});
        !v.empty())
      o << "    view: " << v << "\n";
    if (const std::string l = flow({{"yaw", range(n.yawLimits)},
                                    {"pitch", range(n.pitchLimits)},
                                    {"fov", range(n.fovLimits)}});
        !l.empty())
      o << "    limits: " << l << "\n";
    if (n.autorotate) o << "    autorotate: " << autorotate(*n.autorotate) << "\n";
    if (n.hotspots.empty()) continue;
    o << "    hotspots:\n";
    for (const ImportedHotspot& h : n.hotspots) {
      o << "      - {id: " << q(h.id);
      if (!h.title.empty()) o << ", title: " << q(h.title);
      if (!h.target.empty()) o << ", target: " << q(h.target);
      if (!h.text.empty()) o << ", text: " << q(h.text);
      if (!h.url.empty()) o << ", url: " << q(h.url);
      o << ", yaw: " << fmt(h.yaw) << ", pitch: " << fmt(h.pitch);
      const PartialView& v = h.targetView;
      if (const std::string tv =
              flow({{"yaw", num(v.yaw)}, {"pitch", num(v.pitch)}, {"fov", num(v.fov)}});
          !tv.empty())
        o << ", target_view: " << tv;
      if (h.transition) o << ", transition: " << transition(*h.transition);
      o << "}\n";
    }
  }
  return o.str();
}

}  // namespace occ
