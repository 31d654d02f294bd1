// JSON configs (Pannellum's config.json, Marzipano's data.js) read with yaml-cpp: JSON is YAML's
// flow syntax, so yaml-cpp parses it, with three gaps closed here before it sees the text: a
// UTF-16 surrogate pair written as two \u escapes (an emoji in a title), which yaml-cpp refuses
// as two invalid code points, becomes one \U escape; text after the value is an error (yaml-cpp
// ignores it); and `var data = {...};` around Marzipano's object is blanked out, keeping every
// line and column. Every value knows its JSON path ($.scenes.hall.hotSpots[2].pitch), and every
// problem names it.
#pragma once

#include "engine/diag/diagnostic.hpp"
#include "engine/diag/suggest.hpp"

#include <yaml-cpp/yaml.h>

#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace occ {

// A config that cannot be imported (not JSON, not the expected format, a value of the wrong
// type): one diagnostic, FILE:LINE:COLUMN: error: $.path: message. `occ import` exits 2.
struct ConfigError : std::runtime_error {
  explicit ConfigError(Diagnostic d) : std::runtime_error(d.str()), diagnostic(std::move(d)) {}
  Diagnostic diagnostic;
};

struct JsonDoc;

// One value of a JSON document and its path.
class Json {
 public:
  Json() = default;
  Json(YAML::Node node, std::string path, const JsonDoc* doc)
      : node_(std::move(node)), path_(std::move(path)), doc_(doc) {}
  Json(const Json&) = default;
  // Rebinds: YAML::Node's own assignment would write the value into the node it refers to,
  // changing the document.
  Json& operator=(const Json& other) {
    node_.reset(other.node_);
    path_ = other.path_;
    doc_ = other.doc_;
    return *this;
  }

  const std::string& path() const { return path_; }
  SourceMark mark() const;
  bool present() const { return node_.IsDefined(); }  // false for a missing member
  bool isNull() const { return present() && node_.IsNull(); }
  bool isObject() const { return present() && node_.IsMap(); }
  bool isArray() const { return present() && node_.IsSequence(); }
  bool isString() const;  // a quoted scalar
  bool isNumber() const;  // a finite JSON number
  bool isBool() const;

  // An object's members in file order; a key given twice counts once, with its last value (as
  // JavaScript's JSON.parse), and a warning.
  std::vector<std::pair<std::string, Json>> members() const;
  // A member (not present() when absent), an array's element.
  Json operator[](const std::string& key) const;
  Json operator[](std::size_t i) const;
  std::size_t size() const { return node_.IsSequence() ? node_.size() : 0; }

  // The value as that type, or ConfigError "$.path: expected a number, got a string".
  double number() const;
  std::string string() const;
  bool boolean() const;
  void expectObject() const;
  void expectArray() const;

  // "a string", "the number 3", "an object", "null", ...
  std::string describe() const;
  // Throws ConfigError naming this value.
  [[noreturn]] void fail(const std::string& message) const;
  // A warning naming this value.
  void warn(const std::string& message, const std::string& code = "not-carried-over") const;

 private:
  YAML::Node node_;
  std::string path_;
  const JsonDoc* doc_ = nullptr;
};

struct JsonDoc {
  std::string file;
  YAML::Node rootNode;
  mutable std::vector<Diagnostic> warnings;  // in the order found
  Json root() const { return Json(rootNode, "$", this); }
};

enum class JsonWrapper { None, JsVariable };

// Parses `text` (the contents of `file`): a UTF-8 byte-order mark is skipped; JsVariable accepts
// `var|let|const NAME = VALUE;` (or `window.NAME = VALUE`) with comments around. Throws
// ConfigError for anything that is not one JSON value.
std::unique_ptr<JsonDoc> parseJson(const std::string& text, const std::string& file,
                                   JsonWrapper wrapper = JsonWrapper::None);

// The file read and parsed; a file that cannot be read is a ConfigError too.
std::unique_ptr<JsonDoc> loadJson(const std::string& path, JsonWrapper wrapper = JsonWrapper::None);

}  // namespace occ
