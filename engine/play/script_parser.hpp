// The playback-script loader's checks (script.cpp), shared with the steps that read their own
// values (steps.cpp): the YAML checks every loader has (engine/diag/yaml_checker.hpp) and the
// script's own (durations, pixels of the script's size, output paths, frame patterns, ranges),
// and the node and hotspot ids steps use, checked against the tour once it is read. Internal to
// the play module.
#pragma once

#include "engine/diag/yaml_checker.hpp"
#include "engine/play/script.hpp"

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace occ::detail {

// Where a step uses a node or hotspot id, to check once the tour's graph is known.
struct IdUse {
  std::string id;
  SourceMark mark;
  std::string what;
};

class ScriptParser : public YamlChecker {
 public:
  explicit ScriptParser(std::string file) : YamlChecker(std::move(file)) {}

  // The whole script (its steps through the step table, steps.hpp).
  Script script(const YAML::Node& root, const std::filesystem::path& dir);

  // ---- Checks of values, for the steps ----
  // A path of the script, against the script's folder as the script's own path names it.
  std::string resolve(const std::string& p) const;
  // Seconds, not negative.
  std::optional<double> duration(const YAML::Node& n, const std::string& what);
  // A whole number in [lo, hi].
  std::optional<int> integer(const YAML::Node& n, const std::string& what, int lo, int hi);
  std::optional<bool> boolean(const YAML::Node& n, const std::string& what);
  // A pixel [x, y] inside the script's size.
  std::optional<std::pair<int, int>> pixel(const YAML::Node& n, const std::string& what);
  // An output path: relative, inside the output folder, .png or .exr.
  bool outputPath(const std::string& p, SourceMark m, const std::string& what);
  // Records that a step writes p (two steps writing one file is an error).
  void claimOutput(const std::string& p, SourceMark m, const std::string& what);
  // [min, max] with min <= max, or (arc) an arc [from, to] stored as tours store yaw limits.
  std::optional<std::pair<double, double>> range(const YAML::Node& n, const std::string& what,
                                                 bool arc);
  // One printf integer conversion (%d, %4d, %04d), any other '%' doubled.
  bool framePattern(const std::string& p, SourceMark m, const std::string& what);

  std::vector<IdUse> nodeUses, hotspotUses;

 private:
  Step step(const YAML::Node& n, const std::string& where);
  void checkIds(const Script& sc);

  int width_ = 640, height_ = 360;
  std::map<std::string, SourceMark> outputs_;
};

}  // namespace occ::detail
