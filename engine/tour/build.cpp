// Staleness of the maps occ build makes (engine/tour/build.hpp): the stamp, its comparison with
// a map's header, the diagnostics the commands print, the plan and the job lines.
#include "engine/tour/build.hpp"

#include "engine/tour/lint.hpp"

#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

namespace fs = std::filesystem;

namespace occ {

namespace {

constexpr const char* kStampPrefix = "occ build 1";

// A path in double quotes with JSON's escapes, so that a stamp splits unambiguously on "; ".
std::string stampQuote(const std::string& s) {
  return std::string("\"").append(jsonEscape(s)).append("\"");
}

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

// A photo as the stamp records it: path relative to the map's folder, size in bytes, and the
// modification time in seconds.nanoseconds since 1970 (stat's st_mtim: the same on every
// machine that shares the folder, unlike std::filesystem's clock).
std::optional<std::string> photoStamp(const std::string& file, const std::string& mapDir) {
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return std::nullopt;
  std::string rel = fs::path(file).lexically_relative(mapDir).string();
  if (rel.empty()) rel = file;
  char b[64];
  std::snprintf(b, sizeof b, " %lld %lld.%09ld", (long long)st.st_size,
                (long long)st.st_mtim.tv_sec, long(st.st_mtim.tv_nsec));
  return stampQuote(rel) + b;
}

// The stamp's fields, split on "; " outside quotes.
std::vector<std::string> fields(const std::string& stamp) {
  std::vector<std::string> out(1);
  bool inQuote = false;
  for (std::size_t i = 0; i < stamp.size(); ++i) {
    const char c = stamp[i];
    if (inQuote && c == '\\' && i + 1 < stamp.size()) {
      out.back() += c;
      out.back() += stamp[++i];
      continue;
    }
    if (c == '"') inQuote = !inQuote;
    if (!inQuote && c == ';' && i + 1 < stamp.size() && stamp[i + 1] == ' ') {
      out.emplace_back();
      ++i;
      continue;
    }
    out.back() += c;
  }
  return out;
}

// The quoted parts of a field (its paths), quotes kept.
std::string quotedParts(const std::string& f) {
  std::string p;
  bool q = false;
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (f[i] == '"') {
      q = !q;
      p += '"';
    } else if (q) {
      p += f[i];
      if (f[i] == '\\' && i + 1 < f.size()) p += f[++i];
    }
  }
  return p;
}

// The first word of a field ("image", "layout", ...).
std::string fieldName(const std::string& f) {
  return f.substr(0, f.find(' '));
}

// Why a map with stamp `have` is not the one the tour asks for (`want`).
std::string staleReason(const TourNode& node, const std::string& have, const std::string& want) {
  const std::vector<std::string> h = fields(have), w = fields(want);
  if (h.empty() || h[0] != kStampPrefix)
    return "its occ:source ('" + have.substr(0, 60) + "') is not a stamp of occ build";
  for (const std::string& wf : w) {
    const std::string name = fieldName(wf);
    const std::string* hf = nullptr;
    for (const auto& x : h)
      if (fieldName(x) == name) hf = &x;
    if (hf && *hf == wf) continue;
    if (name == "image" || name == "cube") {
      if (!hf) return "it was built from another kind of panorama";
      // Same paths, other sizes or times: a photo changed; otherwise other photos.
      const auto& files = node.panorama->filesAsWritten;
      const std::string which = files.size() == 1 ? "photo " + files[0] : "a face of the cube";
      return quotedParts(*hf) == quotedParts(wf) ? which + " changed since the map was built"
                                                 : "it was built from other photos";
    }
    return "conversion options changed: " + wf + (hf ? " (was " + *hf + ")" : "");
  }
  return "its stamp differs";
}

// The header against the options, for a map whose stamp matches (a stamp copied onto another
// file, or a file edited since).
std::string headerMismatch(const TourNode& node, const MapHeader& h) {
  const ConvertSpec& c = node.convert;
  if (h.layout.kind() != c.layout)
    return "its header says layout " + std::string(h.layout.name()) + ", its stamp " +
           std::string(layoutName(c.layout));
  const std::optional<double> delta = c.width ? kTwoPi / *c.width : c.delta;
  if (delta && std::abs(h.layout.delta() - *delta) > 1e-9 * *delta)
    return "its header's delta " + num(h.layout.delta()) + " is not the stamp's";
  if (c.pixelType && h.meta.pixelType != *c.pixelType)
    return "its header's pixel type is not the stamp's";
  return "";
}

}  // namespace

std::optional<std::string> buildStamp(const TourNode& node, std::string* missing) {
  const PanoramaSource& p = *node.panorama;
  const std::string mapDir = fs::path(node.map).parent_path().string();
  std::string s = kStampPrefix;
  s += p.kind == PanoramaSource::Kind::Cube ? "; cube " : "; image ";
  for (std::size_t i = 0; i < p.files.size(); ++i) {
    if (i) s += ", ";
    if (p.files[i].empty()) {
      s += "-";
      continue;
    }
    const auto f = photoStamp(p.files[i], mapDir);
    if (!f) {
      if (missing) *missing = p.filesAsWritten[i];
      return std::nullopt;
    }
    s += *f;
  }
  if (p.hfov) s += "; hfov " + num(*p.hfov);
  if (p.vfov) s += "; vfov " + num(*p.vfov);
  if (p.vOffset != 0.0) s += "; v_offset " + num(p.vOffset);
  if (p.horizonPitch != 0.0 || p.horizonRoll != 0.0)
    s += "; horizon " + num(p.horizonPitch) + " " + num(p.horizonRoll);
  const ConvertSpec& c = node.convert;
  s += "; layout " + std::string(layoutName(c.layout));
  s += c.width   ? "; width " + std::to_string(*c.width)
       : c.delta ? "; delta " + num(*c.delta)
                 : std::string("; delta source");
  s += std::string("; pixel ") + (!c.pixelType                      ? "auto"
                                  : *c.pixelType == PixelType::Half ? "half"
                                                                    : "float");
  return s;
}

BuiltMapStatus builtMapStatus(const TourNode& node) {
  std::string missing;
  const auto want = buildStamp(node, &missing);
  if (!want) return {MapState::SourceMissing, "photo " + missing + " not found"};
  std::error_code ec;
  if (!fs::exists(node.map, ec)) return {MapState::Missing, "not built yet"};
  MapHeader h;
  try {
    h = readMapHeader(node.map);
  } catch (const std::exception& e) {
    return {MapState::Stale, std::string("the map does not load: ") + e.what()};
  }
  if (h.meta.source != *want) return {MapState::Stale, staleReason(node, h.meta.source, *want)};
  if (const std::string m = headerMismatch(node, h); !m.empty()) return {MapState::Stale, m};
  return {MapState::UpToDate, "up to date"};
}

std::vector<Diagnostic> builtMapDiagnostics(const Tour& tour, Severity severity, int onlyNode) {
  std::vector<Diagnostic> out;
  for (int i = 0; i < int(tour.nodes.size()); ++i) {
    const TourNode& n = tour.nodes[i];
    if ((onlyNode >= 0 && i != onlyNode) || !n.panorama || n.map.empty()) continue;
    const BuiltMapStatus s = builtMapStatus(n);
    if (s.upToDate()) continue;
    std::string msg = "node '" + n.id + "': map " + n.mapAsWritten + " is ";
    msg += s.state == MapState::Missing ? "not built yet"
           : s.state == MapState::Stale ? "out of date (" + s.reason + ")"
                                        : "built from a photo that is gone (" + s.reason + ")";
    msg += "; run 'occ build " + tour.file + "'";
    out.push_back({tour.file, n.mapMark.line, n.mapMark.column, severity, msg,
                   s.state == MapState::Missing ? "missing-map" : "stale-map"});
  }
  return out;
}

std::vector<BuildItem> planBuild(const Tour& tour, bool force) {
  std::vector<BuildItem> plan;
  for (int i = 0; i < int(tour.nodes.size()); ++i) {
    const TourNode& n = tour.nodes[i];
    if (!n.panorama || n.map.empty()) continue;
    BuildItem item;
    item.node = i;
    item.status = builtMapStatus(n);
    item.convert =
        item.status.state != MapState::SourceMissing && (force || !item.status.upToDate());
    plan.push_back(std::move(item));
  }
  return plan;
}

std::string shellQuote(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

std::string buildJobLine(const std::string& occBinary, const std::string& tourFile,
                         const TourNode& node, std::optional<double> maxMemoryGiB, bool force) {
  std::error_code ec;
  fs::path tour = fs::absolute(tourFile, ec);
  std::string line = shellQuote(fs::absolute(occBinary, ec).lexically_normal().string()) +
                     " build " + shellQuote(tour.lexically_normal().string()) + " --node " +
                     shellQuote(node.id);
  if (force) line += " --force";
  if (maxMemoryGiB) line += " --max-memory " + num(*maxMemoryGiB);
  return line;
}

}  // namespace occ
