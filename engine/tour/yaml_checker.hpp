// The checks shared by the YAML loaders (tours, walkthrough scripts): a mapping's keys against
// the ones its context allows (unknown keys with a "did you mean", duplicates), and scalars read
// as numbers, ranges and strings. Every problem becomes a Diagnostic of the loaded file, with the
// line and column YAML gives, and parsing goes on, so that a file's problems come out together.
#pragma once

#include "engine/tour/diagnostic.hpp"

#include <yaml-cpp/yaml.h>

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace occ {

class YamlChecker {
 public:
  // One key of a mapping, in file order, with its value.
  struct Entry {
    std::string key;
    YAML::Node value;
    SourceMark keyMark;
  };

  explicit YamlChecker(std::string file) : file_(std::move(file)) {}

  std::vector<Diagnostic> diags;

  void error(SourceMark m, std::string code, std::string msg);
  void warning(SourceMark m, std::string code, std::string msg);

  // The entries of a mapping; unknown and duplicate keys are reported (and dropped).
  std::vector<Entry> entries(const YAML::Node& map, const std::vector<std::string>& allowed,
                             const std::string& where);

  bool expectMap(const YAML::Node& n, const std::string& what);
  std::optional<double> number(const YAML::Node& n, const std::string& what);
  // A number within [lo, hi] (open ends when the flags say so).
  std::optional<double> numberIn(const YAML::Node& n, const std::string& what, double lo,
                                 double hi, bool openLo = false, bool openHi = false);
  std::optional<std::string> string(const YAML::Node& n, const std::string& what);

  // The node's place in the file, 1-based (0 when YAML does not know it).
  static SourceMark markOf(const YAML::Node& n);
  // The node as a message names it: "'value'" (cut at 40 characters), "a list", "a mapping" or
  // "nothing".
  static std::string describe(const YAML::Node& n);
  static std::string fmtNum(double v);

 protected:
  std::string file_;
};

}  // namespace occ
