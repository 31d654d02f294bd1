#include "engine/author/json.hpp"

#include <yaml-cpp/depthguard.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

namespace occ {

namespace {

bool identifierKey(const std::string& k) {
  if (k.empty() || !(std::isalpha((unsigned char)k[0]) || k[0] == '_' || k[0] == '$')) return false;
  for (char c : k)
    if (!(std::isalnum((unsigned char)c) || c == '_' || c == '$')) return false;
  return true;
}

std::string memberPath(const std::string& parent, const std::string& key) {
  if (identifierKey(key)) return parent + "." + key;
  std::string q = "[\"";
  for (char c : key) q += c == '"' ? std::string("\\\"") : std::string(1, c);
  return parent + q + "\"]";
}

SourceMark markOf(const YAML::Mark& m) {
  return m.is_null() ? SourceMark{} : SourceMark{m.line + 1, m.column + 1};
}

// Where the scanner is in the text, for its messages.
SourceMark markAt(const std::string& text, std::size_t pos) {
  SourceMark m{1, 1};
  for (std::size_t i = 0; i < pos && i < text.size(); ++i) {
    if (text[i] == '\n')
      m.line++, m.column = 1;
    else if ((text[i] & 0xC0) != 0x80)
      m.column++;  // count characters, not UTF-8 bytes
  }
  return m;
}

[[noreturn]] void syntaxError(const std::string& file, const std::string& text, std::size_t pos,
                              const std::string& message) {
  const SourceMark m = markAt(text, pos);
  throw ConfigError({file, m.line, m.column, Severity::Error, message, "json"});
}

int hexValue(const std::string& s, std::size_t at) {
  if (at + 4 > s.size()) return -1;
  int v = 0;
  for (std::size_t i = at; i < at + 4; ++i) {
    const char c = s[i];
    const int d = c >= '0' && c <= '9'   ? c - '0'
                  : c >= 'a' && c <= 'f' ? c - 'a' + 10
                  : c >= 'A' && c <= 'F' ? c - 'A' + 10
                                         : -1;
    if (d < 0) return -1;
    v = v * 16 + d;
  }
  return v;
}

// Skips whitespace and JavaScript comments from pos; returns the new position.
std::size_t skipSpace(const std::string& t, std::size_t pos) {
  while (pos < t.size()) {
    if (std::isspace((unsigned char)t[pos])) {
      ++pos;
    } else if (t.compare(pos, 2, "//") == 0) {
      while (pos < t.size() && t[pos] != '\n') ++pos;
    } else if (t.compare(pos, 2, "/*") == 0) {
      const std::size_t end = t.find("*/", pos + 2);
      pos = end == std::string::npos ? t.size() : end + 2;
    } else {
      break;
    }
  }
  return pos;
}

// Blanks [from, to) with spaces, keeping newlines (so lines and columns stay).
void blank(std::string& t, std::size_t from, std::size_t to) {
  for (std::size_t i = from; i < to && i < t.size(); ++i)
    if (t[i] != '\n') t[i] = ' ';
}

// The JavaScript around Marzipano's object: `var data = ` before, `;` after.
std::size_t unwrapVariable(std::string& t, const std::string& file) {
  std::size_t pos = skipSpace(t, 0);
  static const std::regex head(
      R"(^(?:(?:var|let|const)\s+)?[A-Za-z_$][\w$]*(?:\.[A-Za-z_$][\w$]*)*\s*=\s*)");
  std::smatch m;
  const std::string rest = t.substr(pos, 200);
  if (!std::regex_search(rest, m, head))
    syntaxError(file, t, pos, "expected 'var data = {...};' (a Marzipano data.js)");
  blank(t, 0, pos + std::size_t(m.length(0)));
  return pos + std::size_t(m.length(0));
}

// Scans the one JSON value starting at `start`: rewrites surrogate pairs (in place, padded so
// that later columns keep their place), blanks a trailing `;` and comments when `js`, and fails
// on anything else after the value.
void scanValue(std::string& t, std::size_t start, const std::string& file, bool js,
               std::vector<Diagnostic>& warnings) {
  std::size_t pos = skipSpace(t, start);
  if (pos >= t.size()) syntaxError(file, t, pos, "no JSON value (an empty file?)");
  if (t[pos] != '{' && t[pos] != '[') syntaxError(file, t, pos, "expected a JSON object");
  int depth = 0;
  std::size_t i = pos;
  for (; i < t.size(); ++i) {
    const char c = t[i];
    if (c == '"') {
      std::size_t pad = 0;
      for (++i; i < t.size() && t[i] != '"'; ++i) {
        if (t[i] != '\\') continue;
        if (i + 1 < t.size() && t[i + 1] == 'u') {
          const int hi = hexValue(t, i + 2);
          if (hi >= 0xD800 && hi <= 0xDBFF && t.compare(i + 6, 2, "\\u") == 0) {
            const int lo = hexValue(t, i + 8);
            if (lo >= 0xDC00 && lo <= 0xDFFF) {
              char u[16];
              std::snprintf(u, sizeof u, "\\U%08X",
                            0x10000 + ((hi - 0xD800) << 10) + (lo - 0xDC00));
              t.replace(i, 12, u);  // 12 characters become 10
              pad += 2;
              i += 9;
              continue;
            }
          }
          if (hi >= 0xD800 && hi <= 0xDFFF) {
            const SourceMark m = markAt(t, i);
            warnings.push_back({file, m.line, m.column, Severity::Warning,
                                "a lone UTF-16 surrogate (\\u" + t.substr(i + 2, 4) +
                                    ") is not a character: replaced by U+FFFD",
                                "json"});
            t.replace(i, 6, "\\uFFFD");
            i += 5;
            continue;
          }
        }
        ++i;  // any other escape: skip the escaped character
      }
      if (i >= t.size()) syntaxError(file, t, t.size(), "a string is not closed");
      if (pad) t.insert(i + 1, pad, ' ');
      i += pad;
      continue;
    }
    if (c == '{' || c == '[') ++depth;
    if (c == '}' || c == ']') {
      if (--depth == 0) break;
    }
  }
  if (depth != 0 || i >= t.size())
    syntaxError(file, t, t.size(), "the JSON value is not closed (a '}' or ']' missing)");
  std::size_t after = i + 1;
  if (js) {
    after = skipSpace(t, after);
    if (after < t.size() && t[after] == ';') ++after;
  }
  const std::size_t end = skipSpace(t, after);
  if (end < t.size()) syntaxError(file, t, end, "text after the JSON value");
  blank(t, i + 1, t.size());
}

}  // namespace

SourceMark Json::mark() const {
  return present() ? markOf(node_.Mark()) : SourceMark{};
}

bool Json::isString() const {
  return present() && node_.IsScalar() && node_.Tag() == "!";
}

bool Json::isNumber() const {
  if (!present() || !node_.IsScalar() || node_.Tag() == "!") return false;
  static const std::regex number(R"(^-?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)?$)");
  if (!std::regex_match(node_.Scalar(), number)) return false;
  return std::isfinite(std::strtod(node_.Scalar().c_str(), nullptr));
}

bool Json::isBool() const {
  return present() && node_.IsScalar() && node_.Tag() != "!" &&
         (node_.Scalar() == "true" || node_.Scalar() == "false");
}

std::vector<std::pair<std::string, Json>> Json::members() const {
  std::vector<std::pair<std::string, Json>> out;
  if (!isObject()) return out;
  std::map<std::string, std::size_t> at;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const std::string key = it->first.IsScalar() ? it->first.Scalar() : std::string();
    Json value(it->second, memberPath(path_, key), doc_);
    if (auto a = at.find(key); a != at.end()) {
      value.warn("the key is given twice; the last value counts, as in JavaScript",
                 "duplicate-key");
      out[a->second].second = value;
      continue;
    }
    at[key] = out.size();
    out.emplace_back(key, value);
  }
  return out;
}

Json Json::operator[](const std::string& key) const {
  Json found(YAML::Node(YAML::NodeType::Undefined), memberPath(path_, key), doc_);
  if (!isObject()) return found;
  for (auto it = node_.begin(); it != node_.end(); ++it)
    if (it->first.IsScalar() && it->first.Scalar() == key)
      found = Json(it->second, found.path_, doc_);
  return found;  // the last of duplicates, as members()
}

Json Json::operator[](std::size_t i) const {
  const std::string p = path_ + "[" + std::to_string(i) + "]";
  if (!isArray() || i >= node_.size()) return Json(YAML::Node(YAML::NodeType::Undefined), p, doc_);
  return Json(node_[i], p, doc_);
}

std::string Json::describe() const {
  if (!present()) return "nothing";
  if (node_.IsNull()) return "null";
  if (node_.IsMap()) return "an object";
  if (node_.IsSequence()) return "an array of " + std::to_string(node_.size());
  std::string s = node_.Scalar();
  if (s.size() > 40) s = s.substr(0, 37) + "...";
  if (isString()) return "the string \"" + s + "\"";
  if (isNumber()) return "the number " + s;
  if (isBool()) return s;
  return "'" + s + "' (not JSON)";
}

void Json::fail(const std::string& message) const {
  const SourceMark m = mark();
  throw ConfigError({doc_ ? doc_->file : std::string(), m.line, m.column, Severity::Error,
                     path_ + ": " + message, "config"});
}

void Json::warn(const std::string& message, const std::string& code) const {
  if (!doc_) return;
  const SourceMark m = mark();
  doc_->warnings.push_back(
      {doc_->file, m.line, m.column, Severity::Warning, path_ + ": " + message, code});
}

double Json::number() const {
  if (!isNumber()) fail("expected a number, got " + describe());
  return std::strtod(node_.Scalar().c_str(), nullptr);
}

std::string Json::string() const {
  if (!isString()) fail("expected a string, got " + describe());
  return node_.Scalar();
}

bool Json::boolean() const {
  if (!isBool()) fail("expected true or false, got " + describe());
  return node_.Scalar() == "true";
}

void Json::expectObject() const {
  if (!isObject()) fail("expected an object, got " + describe());
}

void Json::expectArray() const {
  if (!isArray()) fail("expected an array, got " + describe());
}

std::unique_ptr<JsonDoc> parseJson(const std::string& input, const std::string& file,
                                   JsonWrapper wrapper) {
  std::string t = input;
  if (t.compare(0, 3, "\xEF\xBB\xBF") == 0) t.replace(0, 3, " ");  // the mark, as one column
  if (t.find('\0') != std::string::npos)
    syntaxError(file, t, t.find('\0'), "binary data, not JSON text");
  const bool js = wrapper == JsonWrapper::JsVariable;
  auto doc = std::make_unique<JsonDoc>();
  doc->file = file;
  scanValue(t, js ? unwrapVariable(t, file) : 0, file, js, doc->warnings);
  try {
    doc->rootNode = YAML::Load(t);
  } catch (const YAML::Exception& e) {
    const bool deep = dynamic_cast<const YAML::DeepRecursion*>(&e) != nullptr;
    const SourceMark m = markOf(e.mark);
    throw ConfigError(
        {file, m.line, m.column, Severity::Error,
         deep ? std::string("not valid JSON: nested too deeply") : "not valid JSON: " + e.msg,
         "json"});
  }
  return doc;
}

std::unique_ptr<JsonDoc> loadJson(const std::string& path, JsonWrapper wrapper) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError({path, 0, 0, Severity::Error, "cannot be read (no such file?)", "io"});
  std::ostringstream buf;
  buf << in.rdbuf();
  return parseJson(buf.str(), path, wrapper);
}

}  // namespace occ
