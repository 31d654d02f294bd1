#include "engine/tour/yaml_checker.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

namespace occ {

void YamlChecker::error(SourceMark m, std::string code, std::string msg) {
  diags.push_back({file_, m.line, m.column, Severity::Error, std::move(msg), std::move(code)});
}

void YamlChecker::warning(SourceMark m, std::string code, std::string msg) {
  diags.push_back({file_, m.line, m.column, Severity::Warning, std::move(msg), std::move(code)});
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
      std::string msg = "unknown key " + describe(k) + " in " + where;
      const std::string near = nearestWord(key, allowed);
      if (!near.empty()) msg += " (did you mean '" + near + "'?)";
      error(km, "unknown-key", msg);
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

std::optional<double> YamlChecker::numberIn(const YAML::Node& n, const std::string& what,
                                            double lo, double hi, bool openLo, bool openHi) {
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

SourceMark YamlChecker::markOf(const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  if (m.is_null()) return {};
  return {m.line + 1, m.column + 1};
}

std::string YamlChecker::describe(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null: return "nothing";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Map: return "a mapping";
    case YAML::NodeType::Scalar: {
      std::string s = n.Scalar();
      if (s.size() > 40) s = s.substr(0, 37) + "...";
      return "'" + s + "'";
    }
    default: return "nothing";
  }
}

std::string YamlChecker::fmtNum(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

}  // namespace occ
