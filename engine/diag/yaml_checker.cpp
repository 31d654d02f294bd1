#include "engine/diag/yaml_checker.hpp"

#include "engine/diag/format.hpp"

#include <yaml-cpp/depthguard.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace occ {

void YamlChecker::error(SourceMark m, std::string code, std::string msg) {
  diags.push_back({file_, m.line, m.column, Severity::Error, std::move(msg), std::move(code)});
}

void YamlChecker::warning(SourceMark m, std::string code, std::string msg) {
  diags.push_back({file_, m.line, m.column, Severity::Warning, std::move(msg), std::move(code)});
}

std::optional<YAML::Node> YamlChecker::parse(const std::string& text) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    // yaml-cpp 0.7 stops runaway nesting with DeepRecursion but gives it the message "bad file".
    const bool deep = dynamic_cast<const YAML::DeepRecursion*>(&e) != nullptr;
    error(markOf(e.mark), "yaml",
          deep ? std::string("not valid YAML: nested too deeply") : "not valid YAML: " + e.msg);
    return std::nullopt;
  }
}

std::vector<YamlChecker::Entry> YamlChecker::entries(const YAML::Node& map,
                                                     const std::vector<std::string>& allowed,
                                                     const std::string& where) {
  std::vector<Entry> out;
  std::map<std::string, SourceMark> seen;
  for (auto it = map.begin(); it != map.end(); ++it) {
    const YAML::Node k = it->first;
    const SourceMark km = markOf(k);
    if (!k.IsScalar()) {
      error(km, "key-type", "keys of " + where + " must be plain words, got " + describe(k));
      continue;
    }
    const std::string key = k.Scalar();
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      // describe(k): at most 40 chars
      error(km, "unknown-key",
            "unknown key " + describe(k) + " in " + where + didYouMean(key, allowed));
      continue;
    }
    if (auto s = seen.find(key); s != seen.end()) {
      error(km, "duplicate-key",
            "duplicate key '" + key + "' in " + where + " (first at line " +
                std::to_string(s->second.line) + ")");
      continue;
    }
    seen[key] = km;
    out.push_back({key, it->second, km});
  }
  return out;
}

bool YamlChecker::expectMap(const YAML::Node& n, const std::string& what) {
  if (n.IsMap()) return true;
  error(markOf(n), "type", what + ": expected a mapping, got " + describe(n));
  return false;
}

std::optional<double> YamlChecker::number(const YAML::Node& n, const std::string& what) {
  if (n.IsScalar()) {
    try {
      const double v = n.as<double>();
      if (std::isfinite(v)) return v;
      error(markOf(n), "range", what + ": must be a finite number, got " + describe(n));
      return std::nullopt;
    } catch (const YAML::Exception&) {
    }
  }
  error(markOf(n), "type", what + ": expected a number, got " + describe(n));
  return std::nullopt;
}

std::optional<double> YamlChecker::numberIn(const YAML::Node& n, const std::string& what, double lo,
                                            double hi, bool openLo, bool openHi) {
  auto v = number(n, what);
  if (!v) return v;
  const bool below = openLo ? !(*v > lo) : !(*v >= lo);
  const bool above = openHi ? !(*v < hi) : !(*v <= hi);
  if (below || above) {
    error(markOf(n), "range",
          what + ": " + fmtNum(*v) + " is outside " + (openLo ? "(" : "[") + fmtNum(lo) + ", " +
              fmtNum(hi) + (openHi ? ")" : "]"));
    return std::nullopt;
  }
  return v;
}

std::optional<std::string> YamlChecker::string(const YAML::Node& n, const std::string& what) {
  if (n.IsScalar() && !n.Scalar().empty()) return n.Scalar();
  error(markOf(n), "type", what + ": expected a string, got " + describe(n));
  return std::nullopt;
}

std::optional<std::vector<double>> YamlChecker::numbers(const YAML::Node& n,
                                                        const std::string& what, std::size_t count,
                                                        const std::string& shape) {
  if (!n.IsSequence() || n.size() != count) {
    error(markOf(n), "type",
          what + ": expected " + shape + ", got " +
              (n.IsSequence() ? "a list of " + std::to_string(n.size()) : describe(n)));
    return std::nullopt;
  }
  std::vector<double> out;
  bool ok = true;
  for (std::size_t i = 0; i < count; ++i) {
    auto v = number(n[i], what);
    if (v)
      out.push_back(*v);
    else
      ok = false;
  }
  if (!ok) return std::nullopt;
  return out;
}

std::optional<std::string> YamlChecker::oneOf(const YAML::Node& n, const std::string& what,
                                              const std::string& noun,
                                              const std::vector<std::string>& options) {
  auto s = string(n, what);
  if (!s) return s;
  if (std::find(options.begin(), options.end(), *s) != options.end()) return s;
  std::string known;
  for (const auto& o : options) known += (known.empty() ? "" : ", ") + o;
  std::string msg = what + ": unknown " + noun + " '" + *s + "' (known: " + known + ")";
  const std::string near = nearestWord(*s, options);
  if (!near.empty()) msg += "; did you mean '" + near + "'?";
  error(markOf(n), "range", msg);
  return std::nullopt;
}

void YamlChecker::missing(SourceMark m, const std::string& where, const std::string& key) {
  error(m, "missing", where + ": missing required key '" + key + "'");
}

SourceMark YamlChecker::markOf(const YAML::Node& n) {
  return markOf(n.Mark());
}

SourceMark YamlChecker::markOf(const YAML::Mark& m) {
  if (m.is_null()) return {};
  return {m.line + 1, m.column + 1};
}

std::string YamlChecker::describe(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null:
      return "nothing";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Scalar: {
      std::string s = n.Scalar();
      if (s.size() > 40) s = s.substr(0, 37) + "...";
      return "'" + s + "'";
    }
    default:
      return "nothing";
  }
}

std::string YamlChecker::fmtNum(double v) {
  return formatNumber(v);
}

std::optional<std::string> readYamlFile(const std::string& path, std::string_view kind,
                                        std::vector<Diagnostic>& diags) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const std::string k(kind);
  if (fs::is_directory(path, ec)) {
    diags.push_back(
        {path, 0, 0, Severity::Error, "is a directory, expected a " + k + " file", "io"});
    return std::nullopt;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    diags.push_back({path, 0, 0, Severity::Error,
                     fs::exists(path, ec) ? "cannot be read (permission denied?)" : "no such file",
                     "io"});
    return std::nullopt;
  }
  std::ostringstream buf;
  buf << in.rdbuf();
  if (in.bad()) {
    diags.push_back({path, 0, 0, Severity::Error, "cannot be read", "io"});
    return std::nullopt;
  }
  std::string text = buf.str();
  // A binary file is not YAML: say so instead of letting the scanner report a stray byte.
  if (text.find('\0') != std::string::npos) {
    diags.push_back(
        {path, 1, 1, Severity::Error, "not a " + k + " (binary data; expected YAML text)", "yaml"});
    return std::nullopt;
  }
  return text;
}

}  // namespace occ
