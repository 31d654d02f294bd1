// Editing a YAML file's text in place, so that a tool's edit changes only what it edits: comments,
// key order, quoting and layout elsewhere stay byte for byte. yaml-cpp parses the text and gives
// each node's start (YAML::Mark: line and column); the ends are found in the text (a scalar's
// quote or plain end, a flow collection's closing bracket, a block collection's last line by
// indentation). Edits are collected as replacements of byte ranges and applied together.
//
// Handled: block and flow mappings and sequences; single-line scalars (plain, single- or
// double-quoted). Values are given as YAML text (the caller formats and quotes them).
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace occ::yaml_patch {

// A YAML double-quoted scalar: printable UTF-8 as it is; quotes, backslashes, control characters,
// C1 controls, U+2028/2029 and U+FEFF escaped; bytes that are not UTF-8 become U+FFFD.
std::string quote(const std::string& s);

// A mapping's entries as YAML text, in order: {"id", "\"a\""}, {"yaw", "12.5"}.
using Fields = std::vector<std::pair<std::string, std::string>>;
// "{id: "a", yaw: 12.5}"
std::string flowMapping(const Fields& fields);

class Document {
 public:
  // Parses `text` (YAML::Exception when it does not parse). `file` names it in messages.
  Document(std::string text, std::string file);

  const std::string& text() const { return text_; }
  const YAML::Node& root() const { return root_; }

  // The value of `key` in a mapping (an invalid node when absent: check with IsDefined()).
  static YAML::Node child(const YAML::Node& map, const std::string& key);

  // Sets `key` of `map` to `value` (YAML text of a scalar or a flow collection): the value is
  // replaced where it stands, or the key is added at the end of the mapping (in a block mapping:
  // before the entry `before`, when it has one and it is not on the mapping's first line).
  void set(const YAML::Node& map, const std::string& key, const std::string& value,
           const std::string& before = "");
  // Adds `key` with a sequence of mappings as its value (block: one "- {...}" line each).
  void addSequence(const YAML::Node& map, const std::string& key, const std::vector<Fields>& items,
                   const std::string& before = "");
  // Removes the items at `indices` of a sequence and appends `items` (mappings) to it, in the
  // style of its items (a block sequence of block mappings gets block mappings, else one flow
  // mapping each). A sequence left with nothing becomes [].
  void editSequence(const YAML::Node& map, const std::string& key,
                    const std::vector<std::size_t>& indices, const std::vector<Fields>& items);

  // The text with every edit applied. Edits must not overlap (std::logic_error if they do).
  std::string apply() const;

 private:
  struct Patch {
    std::size_t begin = 0, end = 0;
    std::string text;
    int order = 0;
  };
  struct Span {
    std::size_t begin = 0, end = 0;
  };

  std::size_t offset(const YAML::Mark& m) const;
  std::size_t lineOf(std::size_t offset) const;
  std::size_t lineStart(std::size_t line) const;
  std::size_t lineEnd(std::size_t line) const;  // after its '\n' (or the end of the text)
  bool contentLine(std::size_t line) const;     // neither blank nor a comment only
  bool commentLine(std::size_t line) const;
  std::size_t indent(std::size_t line) const;
  // Where a node starts; checks that the text there is what yaml-cpp parsed.
  std::size_t begin(const YAML::Node& n) const;
  // Where a node ends: after a scalar's last character, a flow collection's bracket, or the
  // newline of a block collection's last content line.
  std::size_t end(const YAML::Node& n, bool inFlow) const;
  std::size_t scalarEnd(std::size_t at, bool inFlow) const;
  std::size_t flowEnd(std::size_t at) const;
  std::size_t blockEnd(std::size_t at, bool sequence) const;
  std::size_t dashOf(const YAML::Node& item) const;  // a block sequence item's '-'
  // A block sequence item's lines: from its dash's line to its last content line.
  Span blockItem(const YAML::Node& seq, std::size_t index) const;
  std::size_t afterColon(const YAML::Node& key) const;
  // Where a new entry of a block mapping goes.
  std::size_t insertionPoint(const YAML::Node& map, const std::string& before) const;
  [[noreturn]] void fail(const YAML::Node& n, const std::string& what) const;
  void patch(std::size_t b, std::size_t e, std::string text);
  std::string blockItems(const std::vector<Fields>& items, std::size_t dashColumn,
                         bool blockMappings) const;

  std::string text_, file_;
  YAML::Node root_;
  std::vector<std::size_t> lines_;  // offset of each line's start
  std::vector<Patch> patches_;
};

}  // namespace occ::yaml_patch
