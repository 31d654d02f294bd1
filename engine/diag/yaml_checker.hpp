// The checks shared by the YAML loaders (tours, scenes, walkthrough scripts): reading the file
// and its YAML, a mapping's keys against the ones its context allows (unknown keys with a "did
// you mean", duplicates), and scalars read as numbers, ranges and strings. Every problem becomes
// a Diagnostic of the loaded file, with the line and column YAML gives, and parsing goes on, so
// that a file's problems come out together.
#pragma once

#include "engine/diag/diagnostic.hpp"
#include "engine/diag/suggest.hpp"

#include <yaml-cpp/yaml.h>

#include <optional>
#include <string>
#include <string_view>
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

  // The YAML document in `text`; nothing after an error "not valid YAML: ..." (code "yaml") at
  // the place yaml-cpp gives, also for runaway nesting.
  std::optional<YAML::Node> parse(const std::string& text);

  // The entries of a mapping; unknown and duplicate keys are reported (and dropped).
  std::vector<Entry> entries(const YAML::Node& map, const std::vector<std::string>& allowed,
                             const std::string& where);

  bool expectMap(const YAML::Node& n, const std::string& what);
  std::optional<double> number(const YAML::Node& n, const std::string& what);
  // A number within [lo, hi] (open ends when the flags say so).
  std::optional<double> numberIn(const YAML::Node& n, const std::string& what, double lo, double hi,
                                 bool openLo = false, bool openHi = false);
  std::optional<std::string> string(const YAML::Node& n, const std::string& what);
  // A list of exactly `count` numbers; `shape` says what was expected ("[width, height] in
  // pixels").
  std::optional<std::vector<double>> numbers(const YAML::Node& n, const std::string& what,
                                             std::size_t count, const std::string& shape);
  // A string among `options`: else "WHAT: unknown NOUN 'x' (known: a, b, c)", with "; did you
  // mean 'y'?" when one is close.
  std::optional<std::string> oneOf(const YAML::Node& n, const std::string& what,
                                   const std::string& noun,
                                   const std::vector<std::string>& options);
  // "WHERE: missing required key 'KEY'" at m.
  void missing(SourceMark m, const std::string& where, const std::string& key);

  // The node's place in the file, 1-based (0 when YAML does not know it).
  static SourceMark markOf(const YAML::Node& n);
  static SourceMark markOf(const YAML::Mark& m);
  // The node as a message names it: "'value'" (cut at 40 characters), "a list", "a mapping" or
  // "nothing".
  static std::string describe(const YAML::Node& n);
  static std::string fmtNum(double v);  // formatNumber (engine/diag/format.hpp)

 protected:
  std::string file_;
};

// The text of a YAML file a user wrote (`kind` names it in messages: "script", "scene"), or
// nothing with the problem added to `diags`: a directory ("is a directory, expected a script
// file"), a missing or unreadable file (code "io"), binary data (code "yaml").
std::optional<std::string> readYamlFile(const std::string& path, std::string_view kind,
                                        std::vector<Diagnostic>& diags);

}  // namespace occ
