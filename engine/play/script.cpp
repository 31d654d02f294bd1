#include "engine/play/script.hpp"

#include "engine/io/path.hpp"
#include "engine/play/script_parser.hpp"
#include "engine/play/steps.hpp"
#include "engine/tour/tour.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>

namespace fs = std::filesystem;

namespace occ {

const std::vector<std::string>& stepNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const detail::StepKind& k : detail::stepKinds()) n.emplace_back(k.name);
    return n;
  }();
  return names;
}

std::string stepPlace(const Script& script, const Step& step) {
  return placeText(script.file, step.mark);
}

namespace detail {

namespace {

constexpr int kMaxSize = 16384;
const std::vector<std::string> kQualities{"fast", "balanced", "accurate"};

}  // namespace

// A path of the script, against the script's folder as the script's own path names it.
std::string ScriptParser::resolve(const std::string& p) const {
  fs::path path(p);
  if (path.is_relative()) path = fs::path(file_).parent_path() / path;
  return path.lexically_normal().string();
}

std::optional<double> ScriptParser::duration(const YAML::Node& n, const std::string& what) {
  auto d = number(n, what);
  if (d && *d < 0.0) {
    error(markOf(n), "range", what + ": " + fmtNum(*d) + " is negative (seconds)");
    return std::nullopt;
  }
  return d;
}

std::optional<int> ScriptParser::integer(const YAML::Node& n, const std::string& what, int lo,
                                         int hi) {
  auto v = number(n, what);
  if (!v) return std::nullopt;
  if (*v != std::floor(*v)) {
    error(markOf(n), "type", what + ": expected a whole number, got " + describe(n));
    return std::nullopt;
  }
  if (*v < lo || *v > hi) {
    error(markOf(n), "range",
          what + ": " + fmtNum(*v) + " is outside [" + std::to_string(lo) + ", " +
              std::to_string(hi) + "]");
    return std::nullopt;
  }
  return int(*v);
}

std::optional<bool> ScriptParser::boolean(const YAML::Node& n, const std::string& what) {
  if (n.IsScalar()) {
    try {
      return n.as<bool>();
    } catch (const YAML::Exception&) {
    }
  }
  error(markOf(n), "type", what + ": expected true or false, got " + describe(n));
  return std::nullopt;
}

// A pixel [x, y] inside the script's size.
std::optional<std::pair<int, int>> ScriptParser::pixel(const YAML::Node& n,
                                                       const std::string& what) {
  if (!n.IsSequence() || n.size() != 2) {
    error(markOf(n), "type",
          what + ": expected a pixel [x, y], got " +
              (n.IsSequence() ? "a list of " + std::to_string(n.size()) : describe(n)));
    return std::nullopt;
  }
  auto x = integer(n[0], what + " x", 0, width_ - 1);
  auto y = integer(n[1], what + " y", 0, height_ - 1);
  if (!x || !y) return std::nullopt;
  return std::make_pair(*x, *y);
}

// An output path: relative, inside the output folder, .png or .exr.
bool ScriptParser::outputPath(const std::string& p, SourceMark m, const std::string& what) {
  const fs::path path(p);
  if (path.is_absolute()) {
    error(m, "path", what + ": '" + p + "' is absolute; outputs are relative to --out");
    return false;
  }
  const fs::path norm = path.lexically_normal();
  if (!norm.empty() && *norm.begin() == "..") {
    error(m, "path", what + ": '" + p + "' leaves the output folder");
    return false;
  }
  const std::string ext = path.extension().string();
  if (ext != ".png" && ext != ".exr") {
    error(m, "path", what + ": '" + p + "' must end in .png (tone-mapped) or .exr (linear HDR)");
    return false;
  }
  return true;
}

void ScriptParser::claimOutput(const std::string& p, SourceMark m, const std::string& what) {
  const std::string key = fs::path(p).lexically_normal().string();
  if (auto it = outputs_.find(key); it != outputs_.end()) {
    error(m, "duplicate-output",
          what + ": '" + p + "' is also written by the step at line " +
              std::to_string(it->second.line));
    return;
  }
  outputs_[key] = m;
}

std::optional<std::pair<double, double>> ScriptParser::range(const YAML::Node& n,
                                                             const std::string& what, bool arc) {
  auto v = numbers(n, what, 2, arc ? "an arc [from, to]" : "a range [min, max]");
  if (!v) return std::nullopt;
  const double a = (*v)[0], b = (*v)[1];
  if (arc) {
    // Stored as in tours: from in (-180, 180] and to = from + the arc's length in [0, 360].
    const double span = b - a;
    if (span >= 360.0) return std::make_pair(-180.0, 180.0);
    double len = std::fmod(span, 360.0);
    if (len < 0.0) len += 360.0;
    const double from = wrapDegrees(a);
    return std::make_pair(from, from + len);
  }
  if (a > b) {
    error(markOf(n), "range", what + ": [" + fmtNum(a) + ", " + fmtNum(b) + "] has min > max");
    return std::nullopt;
  }
  return std::make_pair(a, b);
}

// One printf integer conversion (%d, %4d, %04d), any other '%' doubled.
bool ScriptParser::framePattern(const std::string& p, SourceMark m, const std::string& what) {
  int conversions = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    if (p[i] != '%') continue;
    if (i + 1 < p.size() && p[i + 1] == '%') {
      ++i;
      continue;
    }
    size_t j = i + 1;
    while (j < p.size() && std::isdigit((unsigned char)p[j])) ++j;
    if (j >= p.size() || p[j] != 'd' || j - i - 1 > 2) {
      error(m, "pattern", what + ": '" + p + "': only %d, %Nd or %0Nd (N < 100) may follow '%'");
      return false;
    }
    ++conversions;
    i = j;
  }
  if (conversions != 1) {
    error(m, "pattern",
          what + ": '" + p + "' needs exactly one frame number such as %04d, has " +
              std::to_string(conversions));
    return false;
  }
  return true;
}

Step ScriptParser::step(const YAML::Node& n, const std::string& where) {
  Step s;
  s.mark = markOf(n);
  if (!n.IsMap() || n.size() != 1) {
    if (n.IsMap() && n.size() > 1) {
      std::string keys;
      for (auto it = n.begin(); it != n.end(); ++it)
        keys += (keys.empty() ? "" : ", ") + (it->first.IsScalar() ? it->first.Scalar() : "?");
      error(s.mark, "step",
            where + ": a step has one action, got " + std::to_string(n.size()) + " (" + keys +
                "); write each as its own '- ' item");
    } else if (n.IsScalar() &&
               std::find(stepNames().begin(), stepNames().end(), n.Scalar()) != stepNames().end()) {
      error(s.mark, "step",
            where + ": '" + n.Scalar() + "' needs a value ('" + n.Scalar() + ": ...')");
    } else {
      error(s.mark, "step",
            where + ": expected a step such as 'look: {yaw: 90}', got " + describe(n));
    }
    s.name.clear();
    return s;
  }
  const auto it = n.begin();
  const YAML::Node key = it->first, v = it->second;
  s.mark = markOf(key);
  if (!key.IsScalar()) {
    error(s.mark, "step", where + ": a step's name must be a word, got " + describe(key));
    return s;
  }
  const std::string name = key.Scalar();
  const StepKind* kind = findStepKind(name);
  if (!kind) {
    error(s.mark, "unknown-step",
          where + ": unknown step '" + name + "'" + didYouMean(name, stepNames()));
    return s;
  }
  const std::string w = where + " (" + name + ")";
  // A step whose value is a mapping has its keys checked here, against its entry's.
  std::vector<Entry> entries;
  if (!kind->keys.empty()) {
    if (!expectMap(v, w)) return s;
    entries = this->entries(v, kind->keys, w);
  }
  std::optional<StepAction> action = kind->parse(*this, StepInput{v, entries, w});
  if (!action) return s;
  s.action = std::move(*action);
  s.name = name;
  return s;
}

Script ScriptParser::script(const YAML::Node& root, const fs::path& dir) {
  Script sc;
  sc.file = file_;
  sc.dir = dir.string();
  if (root.IsNull()) {
    error({1, 1}, "empty",
          "empty script (expected a mapping with 'occ_script', 'tour' and 'steps')");
    return sc;
  }
  if (!root.IsMap()) {
    error(markOf(root), "type",
          "a script is a mapping with 'occ_script', 'tour' and 'steps', got " + describe(root));
    return sc;
  }
  bool hasVersion = false, hasTour = false, hasSteps = false;
  YAML::Node steps;
  SourceMark stepsMark;
  // Size first: pixel coordinates in steps are checked against it.
  if (const YAML::Node size = root["size"]; size) {
    if (auto v = numbers(size, "size", 2, "[width, height] in pixels")) {
      auto w = integer(size[0], "size width", 1, kMaxSize);
      auto h = integer(size[1], "size height", 1, kMaxSize);
      if (w && h) sc.width = *w, sc.height = *h;
    }
  }
  width_ = sc.width;
  height_ = sc.height;
  for (const auto& e :
       entries(root, {"occ_script", "tour", "size", "fps", "quality", "steps"}, "the script")) {
    if (e.key == "occ_script") {
      hasVersion = true;
      auto v = number(e.value, "occ_script");
      if (v && *v != double(kScriptFormatVersion))
        error(markOf(e.value), "version",
              "occ_script: unsupported format version " + fmtNum(*v) + " (this occ reads " +
                  std::to_string(kScriptFormatVersion) + ")");
    } else if (e.key == "tour") {
      hasTour = true;
      sc.tourMark = markOf(e.value);
      if (auto s = string(e.value, "tour")) {
        sc.tourAsWritten = *s;
        sc.tour = resolve(*s);
      }
    } else if (e.key == "fps") {
      if (auto f = numberIn(e.value, "fps", 0.0, 1000.0, true)) sc.fps = *f;
    } else if (e.key == "quality") {
      if (auto q = oneOf(e.value, "quality", "quality", kQualities)) sc.quality = *q;
    } else if (e.key == "steps") {
      hasSteps = true;
      steps = e.value;
      stepsMark = markOf(e.value);
    }
  }
  if (!hasVersion)
    error(markOf(root), "missing", "missing required key 'occ_script' (the format version, 1)");
  if (!hasTour) error(markOf(root), "missing", "missing required key 'tour'");
  if (!hasSteps) {
    error(markOf(root), "missing", "missing required key 'steps'");
  } else if (!steps.IsSequence() || steps.size() == 0) {
    error(stepsMark, "type",
          "steps: expected a non-empty list of steps, got " +
              (steps.IsSequence() ? std::string("an empty list") : describe(steps)));
  } else {
    for (size_t i = 0; i < steps.size(); ++i) {
      Step s = step(steps[i], "steps[" + std::to_string(i) + "]");
      if (!s.name.empty()) sc.steps.push_back(std::move(s));
    }
  }
  checkIds(sc);
  return sc;
}

// Node and hotspot ids against the tour's graph (maps are not needed for that). A tour that
// does not load is reported when playing (exit 1), not here.
void ScriptParser::checkIds(const Script& sc) {
  if (sc.tour.empty()) return;
  TourLoadOptions o;
  o.checkMapFiles = false;
  const TourLoad t = loadTour(sc.tour, o);
  if (!t.ok()) return;
  std::vector<std::string> nodes, hotspots;
  for (const auto& n : t.tour.nodes) {
    nodes.push_back(n.id);
    for (const auto& h : n.hotspots)
      if (std::find(hotspots.begin(), hotspots.end(), h.id) == hotspots.end())
        hotspots.push_back(h.id);
  }
  auto check = [&](const IdUse& u, const std::vector<std::string>& ids, const char* phrase) {
    if (std::find(ids.begin(), ids.end(), u.id) != ids.end()) return;
    error(u.mark, "unknown-id", u.what + ": " + phrase + " '" + u.id + "'" + didYouMean(u.id, ids));
  };
  for (const auto& u : nodeUses) check(u, nodes, "the tour has no node");
  for (const auto& u : hotspotUses) check(u, hotspots, "no node of the tour has a hotspot");
}

}  // namespace detail

namespace {

fs::path absoluteDir(const std::string& path) {
  return fs::path(absoluteParentDir(path));
}

}  // namespace

ScriptLoad parseScript(std::string_view text, const std::string& path) {
  detail::ScriptParser p(path);
  ScriptLoad out;
  const std::optional<YAML::Node> root = p.parse(std::string(text));
  if (!root) {
    out.diagnostics = std::move(p.diags);
    return out;
  }
  try {
    out.script = p.script(*root, absoluteDir(path));
  } catch (const YAML::Exception& e) {
    // Defensive: yaml-cpp reports misuse as exceptions; never let one escape as a crash.
    p.error(YamlChecker::markOf(e.mark), "yaml", e.msg);
  }
  // In file order, so that a long list reads top to bottom like the script (checks of ids run
  // after the steps are read).
  std::stable_sort(p.diags.begin(), p.diags.end(), [](const Diagnostic& a, const Diagnostic& b) {
    return a.line != b.line ? a.line < b.line : a.column < b.column;
  });
  out.diagnostics = std::move(p.diags);
  return out;
}

ScriptLoad loadScript(const std::string& path) {
  ScriptLoad out;
  const std::optional<std::string> text = readYamlFile(path, "script", out.diagnostics);
  if (!text) return out;
  return parseScript(*text, path);
}

}  // namespace occ
