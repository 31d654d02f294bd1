#include "engine/author/yaml_patch.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

namespace occ::yaml_patch {

namespace {

bool isFlow(const YAML::Node& n) {
  return n.Style() == YAML::EmitterStyle::Flow;
}

bool space(char c) {
  return c == ' ' || c == '\t';
}

}  // namespace

std::string quote(const std::string& s) {
  std::string o = "\"";
  for (std::size_t i = 0; i < s.size(); ++i) {
    const unsigned char c = s[i];
    char b[12];
    if (c == '"' || c == '\\') {
      o += '\\';
      o += char(c);
    } else if (c == '\n') {
      o += "\\n";
    } else if (c == '\t') {
      o += "\\t";
    } else if (c < 0x20 || c == 0x7f) {
      std::snprintf(b, sizeof b, "\\x%02x", c);
      o += b;
    } else if (c >= 0x80) {
      // Decode one UTF-8 sequence to look at its code point.
      const int n = c >= 0xF0 ? 4 : c >= 0xE0 ? 3 : c >= 0xC0 ? 2 : 1;
      unsigned cp = n == 1 ? 0xFFFD : c & (0x7F >> n);
      bool ok = n > 1 && i + n <= s.size();
      for (int k = 1; ok && k < n; ++k) {
        const unsigned char d = s[i + k];
        ok = (d & 0xC0) == 0x80;
        cp = (cp << 6) | (d & 0x3F);
      }
      if (!ok) {
        o += "\\uFFFD";  // not UTF-8: the replacement character
        continue;
      }
      if ((cp >= 0x80 && cp <= 0x9F) || cp == 0x2028 || cp == 0x2029 || cp == 0xFEFF) {
        std::snprintf(b, sizeof b, "\\u%04X", cp);
        o += b;
      } else {
        o.append(s, i, std::size_t(n));
      }
      i += std::size_t(n - 1);
    } else {
      o += char(c);
    }
  }
  return o + "\"";
}

std::string flowMapping(const Fields& fields) {
  std::string s = "{";
  for (const auto& [k, v] : fields) s += (s.size() > 1 ? ", " : "") + k + ": " + v;
  return s + "}";
}

Document::Document(std::string text, std::string file)
    : text_(std::move(text)), file_(std::move(file)) {
  root_ = YAML::Load(text_);
  lines_.push_back(0);
  for (std::size_t i = 0; i < text_.size(); ++i)
    if (text_[i] == '\n') lines_.push_back(i + 1);
}

YAML::Node Document::child(const YAML::Node& map, const std::string& key) {
  if (!map.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
  for (auto it = map.begin(); it != map.end(); ++it)
    if (it->first.IsScalar() && it->first.Scalar() == key) return it->second;
  return YAML::Node(YAML::NodeType::Undefined);
}

// ---- Places in the text ----------------------------------------------------------------------

std::size_t Document::lineStart(std::size_t line) const {
  return line < lines_.size() ? lines_[line] : text_.size();
}

std::size_t Document::lineEnd(std::size_t line) const {
  return lineStart(line + 1);
}

std::size_t Document::lineOf(std::size_t off) const {
  return std::size_t(std::upper_bound(lines_.begin(), lines_.end(), off) - lines_.begin()) - 1;
}

std::size_t Document::indent(std::size_t line) const {
  std::size_t i = lineStart(line);
  const std::size_t e = lineEnd(line);
  while (i < e && text_[i] == ' ') ++i;
  return i - lineStart(line);
}

bool Document::contentLine(std::size_t line) const {
  std::size_t i = lineStart(line);
  const std::size_t e = lineEnd(line);
  while (i < e && space(text_[i])) ++i;
  return i < e && text_[i] != '\n' && text_[i] != '\r' && text_[i] != '#';
}

bool Document::commentLine(std::size_t line) const {
  std::size_t i = lineStart(line);
  while (i < lineEnd(line) && space(text_[i])) ++i;
  return i < lineEnd(line) && text_[i] == '#';
}

std::size_t Document::offset(const YAML::Mark& m) const {
  if (m.is_null() || m.line < 0 || std::size_t(m.line) >= lines_.size())
    throw std::runtime_error(file_ + ": a YAML node without a place in the file");
  return lines_[std::size_t(m.line)] + std::size_t(m.column);
}

void Document::fail(const YAML::Node& n, const std::string& what) const {
  const YAML::Mark m = n.Mark();
  throw std::runtime_error(file_ + ":" + std::to_string(m.line + 1) + ":" +
                           std::to_string(m.column + 1) + ": cannot edit the text here: " + what);
}

std::size_t Document::begin(const YAML::Node& n) const {
  const std::size_t at = offset(n.Mark());
  if (at >= text_.size()) fail(n, "the node is past the end of the file");
  const char c = text_[at];
  bool ok = true;
  if (n.IsMap() || n.IsSequence())
    ok = isFlow(n) ? c == (n.IsMap() ? '{' : '[') : (n.IsSequence() ? c == '-' : c != '-');
  else if (n.IsScalar() && c != '"' && c != '\'')
    ok = text_.compare(at, n.Scalar().size(), n.Scalar()) == 0 || n.Scalar().empty();
  if (!ok) fail(n, "the text there is not the value read (multi-byte characters before it?)");
  return at;
}

std::size_t Document::scalarEnd(std::size_t at, bool inFlow) const {
  const char q = text_[at];
  if (q == '"' || q == '\'') {
    for (std::size_t i = at + 1; i < text_.size(); ++i) {
      if (q == '"' && text_[i] == '\\') {
        ++i;
      } else if (text_[i] == q) {
        if (q == '\'' && i + 1 < text_.size() && text_[i + 1] == '\'') {
          ++i;  // '' is a quote inside single quotes
          continue;
        }
        return i + 1;
      }
    }
    return text_.size();
  }
  std::size_t i = at, last = at;
  for (; i < text_.size(); ++i) {
    const char c = text_[i];
    if (c == '\n' || c == '\r') break;
    if (c == '#' && i > at && space(text_[i - 1])) break;
    if (inFlow && (c == ',' || c == '}' || c == ']')) break;
    if (c == ':' && (i + 1 >= text_.size() || space(text_[i + 1]) || text_[i + 1] == '\n' ||
                     text_[i + 1] == '\r'))
      break;  // the end of a key
    if (!space(c)) last = i + 1;
  }
  return last;
}

std::size_t Document::flowEnd(std::size_t at) const {
  int depth = 0;
  for (std::size_t i = at; i < text_.size(); ++i) {
    const char c = text_[i];
    if (c == '"' || c == '\'') {
      i = scalarEnd(i, true) - 1;
    } else if (c == '#' && (i == 0 || space(text_[i - 1]) || text_[i - 1] == '\n')) {
      while (i < text_.size() && text_[i] != '\n') ++i;
    } else if (c == '{' || c == '[') {
      ++depth;
    } else if (c == '}' || c == ']') {
      if (--depth == 0) return i + 1;
    }
  }
  return text_.size();
}

std::size_t Document::blockEnd(std::size_t at, bool sequence) const {
  // A block collection goes on while lines are indented more than its own column, or as much
  // (a mapping's next key; a sequence's next "- "); blank and comment lines after its last
  // content line are not its own.
  const std::size_t first = lineOf(at), column = at - lineStart(first);
  std::size_t last = first;
  for (std::size_t l = first + 1; l < lines_.size(); ++l) {
    if (!contentLine(l)) continue;
    const std::size_t in = indent(l);
    if (in < column) break;
    if (in == column && sequence) {
      const std::size_t p = lineStart(l) + in;
      const bool dash = text_[p] == '-' && (p + 1 >= text_.size() || space(text_[p + 1]) ||
                                            text_[p + 1] == '\n' || text_[p + 1] == '\r');
      if (!dash) break;
    }
    last = l;
  }
  return lineEnd(last);
}

std::size_t Document::end(const YAML::Node& n, bool inFlow) const {
  const std::size_t at = begin(n);
  if (n.IsMap() || n.IsSequence()) return isFlow(n) ? flowEnd(at) : blockEnd(at, n.IsSequence());
  return scalarEnd(at, inFlow);
}

std::size_t Document::dashOf(const YAML::Node& item) const {
  // Back from the item over blanks (and a line break, for "-" alone on its line).
  std::size_t d = begin(item);
  while (d > 0 && (space(text_[d - 1]) || text_[d - 1] == '\n' || text_[d - 1] == '\r')) --d;
  if (d == 0 || text_[d - 1] != '-') fail(item, "no '-' before the sequence item");
  return d - 1;
}

Document::Span Document::blockItem(const YAML::Node& seq, std::size_t index) const {
  const std::size_t first = lineOf(dashOf(seq[index]));
  const std::size_t stop = index + 1 < seq.size() ? lineOf(dashOf(seq[index + 1]))
                                                  : lineOf(blockEnd(begin(seq), true) - 1) + 1;
  std::size_t last = first;
  for (std::size_t l = first + 1; l < stop; ++l)
    if (contentLine(l)) last = l;
  return {lineStart(first), lineEnd(last)};
}

std::size_t Document::afterColon(const YAML::Node& key) const {
  std::size_t i = scalarEnd(begin(key), false);
  while (i < text_.size() && space(text_[i])) ++i;
  if (i >= text_.size() || text_[i] != ':') fail(key, "no ':' after the key");
  return i + 1;
}

std::size_t Document::insertionPoint(const YAML::Node& map, const std::string& before) const {
  const std::size_t at = begin(map), firstLine = lineOf(at);
  if (!before.empty()) {
    for (auto it = map.begin(); it != map.end(); ++it) {
      if (!it->first.IsScalar() || it->first.Scalar() != before) continue;
      std::size_t line = lineOf(begin(it->first));
      if (line == firstLine) break;
      // Above the comments that introduce it.
      while (line - 1 > firstLine && commentLine(line - 1)) --line;
      return lineStart(line);
    }
  }
  return blockEnd(at, false);
}

void Document::patch(std::size_t b, std::size_t e, std::string text) {
  patches_.push_back({b, e, std::move(text), int(patches_.size())});
}

// ---- Edits -----------------------------------------------------------------------------------

void Document::set(const YAML::Node& map, const std::string& key, const std::string& value,
                   const std::string& before) {
  if (!map.IsMap()) fail(map, "expected a mapping");
  for (auto it = map.begin(); it != map.end(); ++it) {
    if (!it->first.IsScalar() || it->first.Scalar() != key) continue;
    const YAML::Node v = it->second;
    if (v.IsNull()) {
      // "key:" with nothing after it (its mark is the next token's), or "key: ~".
      const std::size_t colon = afterColon(it->first);
      std::size_t p = colon;
      while (p < text_.size() && space(text_[p])) ++p;
      const char c = p < text_.size() ? text_[p] : '\n';
      if (c == '\n' || c == '\r' || c == '#' || c == ',' || c == '}')
        patch(colon, colon, " " + value);
      else
        patch(p, scalarEnd(p, isFlow(map)), value);
      return;
    }
    const std::size_t b = begin(v), e = end(v, isFlow(map));
    const bool block = (v.IsMap() || v.IsSequence()) && !isFlow(v);
    patch(b, e, block ? value + "\n" : value);
    return;
  }
  if (isFlow(map)) {
    std::size_t close = flowEnd(begin(map)) - 1, p = close;
    while (p > 0 && (space(text_[p - 1]) || text_[p - 1] == '\n' || text_[p - 1] == '\r')) --p;
    patch(p, p, (text_[p - 1] == '{' ? "" : ", ") + key + ": " + value);
    return;
  }
  const std::size_t at = insertionPoint(map, before);
  const std::size_t column = begin(map) - lineStart(lineOf(begin(map)));
  std::string line = std::string(column, ' ') + key + ": " + value + "\n";
  if (at > 0 && text_[at - 1] != '\n') line = "\n" + line;
  patch(at, at, line);
}

std::string Document::blockItems(const std::vector<Fields>& items, std::size_t dash,
                                 bool blockMappings) const {
  std::string s;
  for (const Fields& f : items) {
    if (!blockMappings || f.empty()) {
      s += std::string(dash, ' ') + "- " + flowMapping(f) + "\n";
      continue;
    }
    for (std::size_t k = 0; k < f.size(); ++k)
      s += std::string(k == 0 ? dash : dash + 2, ' ') + (k == 0 ? "- " : "") + f[k].first + ": " +
           f[k].second + "\n";
  }
  return s;
}

void Document::addSequence(const YAML::Node& map, const std::string& key,
                           const std::vector<Fields>& items, const std::string& before) {
  if (!map.IsMap()) fail(map, "expected a mapping");
  if (isFlow(map)) {
    std::string v = "[";
    for (const Fields& f : items) v += (v.size() > 1 ? ", " : "") + flowMapping(f);
    set(map, key, v + "]");
    return;
  }
  const std::size_t at = insertionPoint(map, before);
  const std::size_t column = begin(map) - lineStart(lineOf(begin(map)));
  std::string s = std::string(column, ' ') + key + ":\n" + blockItems(items, column + 2, false);
  if (at > 0 && text_[at - 1] != '\n') s = "\n" + s;
  patch(at, at, s);
}

void Document::editSequence(const YAML::Node& map, const std::string& key,
                            const std::vector<std::size_t>& indices,
                            const std::vector<Fields>& items) {
  const YAML::Node seq = child(map, key);
  if (!seq.IsSequence()) fail(map, "'" + key + "' is not a sequence");
  const std::size_t n = seq.size();
  std::vector<bool> gone(n, false);
  for (std::size_t i : indices)
    if (i < n) gone[i] = true;
  const std::size_t kept = std::size_t(std::count(gone.begin(), gone.end(), false));
  if (kept == 0 && items.empty() && n > 0) {
    // Nothing left: the value becomes [] (an empty block sequence is not valid YAML).
    if (isFlow(seq)) {
      patch(begin(seq), flowEnd(begin(seq)), "[]");
    } else {
      for (auto it = map.begin(); it != map.end(); ++it)
        if (it->first.IsScalar() && it->first.Scalar() == key)
          patch(afterColon(it->first), blockItem(seq, n - 1).end, " []\n");
    }
    return;
  }
  if (isFlow(seq)) {
    // Runs of removed items go with the separator after them (or before, at the end).
    std::vector<Span> item(n);
    for (std::size_t i = 0; i < n; ++i) item[i] = {begin(seq[i]), end(seq[i], true)};
    for (std::size_t i = 0; i < n;) {
      if (!gone[i]) {
        ++i;
        continue;
      }
      std::size_t j = i;
      while (j < n && gone[j]) ++j;
      if (j < n)
        patch(item[i].begin, item[j].begin, "");
      else if (i > 0)
        patch(item[i - 1].end, item[n - 1].end, "");
      else
        patch(item[0].begin, item[n - 1].end, "");
      i = j;
    }
    if (!items.empty()) {
      std::string s;
      for (const Fields& f : items) s += (s.empty() && kept == 0 ? "" : ", ") + flowMapping(f);
      const std::size_t close = flowEnd(begin(seq)) - 1;
      const std::size_t at = n > 0 ? item[n - 1].end : close;
      patch(at, at, s);
    }
    return;
  }
  for (std::size_t i = 0; i < n; ++i)
    if (gone[i]) {
      const Span s = blockItem(seq, i);
      patch(s.begin, s.end, "");
    }
  if (!items.empty()) {
    const Span last = blockItem(seq, n - 1);
    const std::size_t dash = begin(seq) - lineStart(lineOf(begin(seq)));
    const YAML::Node tail = seq[n - 1];
    std::string s = blockItems(items, dash, tail.IsMap() && !isFlow(tail));
    if (last.end > 0 && text_[last.end - 1] != '\n') s = "\n" + s;
    patch(last.end, last.end, s);
  }
}

std::string Document::apply() const {
  std::vector<Patch> ps = patches_;
  std::sort(ps.begin(), ps.end(), [](const Patch& a, const Patch& b) {
    // At one place, insertions before the replacement that starts there.
    if (a.begin != b.begin) return a.begin < b.begin;
    if ((a.end == a.begin) != (b.end == b.begin)) return a.end == a.begin;
    return a.order < b.order;
  });
  std::string out;
  std::size_t at = 0;
  for (const Patch& p : ps) {
    if (p.begin < at) throw std::logic_error(file_ + ": overlapping edits of the text");
    out.append(text_, at, p.begin - at);
    out += p.text;
    at = std::max(at, p.end);
  }
  out.append(text_, at, std::string::npos);
  return out;
}

}  // namespace occ::yaml_patch
