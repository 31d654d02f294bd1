#include "engine/author/edit_model.hpp"

#include "engine/author/yaml_patch.hpp"
#include "engine/diag/format.hpp"
#include "engine/diag/suggest.hpp"
#include "engine/diag/yaml_checker.hpp"
#include "engine/io/atomic_write.hpp"
#include "engine/io/file_error.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#include <stdexcept>

namespace occ {

namespace {

using yaml_patch::Document;
using yaml_patch::Fields;

// k / 100 by a division, which rounds correctly: the same double as reading the "%.2f" text
// back (k * 0.01 would not be: 0.01 is not exact).
double roundAngle(double v) {
  return std::round(v * 100.0) / 100.0;
}
double roundYaw(double v) {
  return wrapDegrees(roundAngle(wrapDegrees(v)));
}

// "12.34", "-3", "0": hundredths, trailing zeros dropped.
std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  std::string s = b;
  while (s.back() == '0') s.pop_back();
  if (s.back() == '.') s.pop_back();
  return s == "-0" ? "0" : s;
}

std::string uniqueId(const TourNode& n, const std::string& base) {
  std::string id = base;
  for (int k = 2; n.findHotspot(id) >= 0; ++k) id = base + "-" + std::to_string(k);
  return id;
}

// An id from a title: lower-case letters and digits, other runs as '-', at most 24 characters.
std::string slug(const std::string& title) {
  std::string s;
  for (char c : title) {
    const bool keep = (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9');
    if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
    if (keep || (c >= 'a' && c <= 'z'))
      s += c;
    else if (!s.empty() && s.back() != '-')
      s += '-';
    if (s.size() >= 24) break;
  }
  while (!s.empty() && s.back() == '-') s.pop_back();
  return s.empty() ? "info" : s;
}

std::string readFile(const std::string& path) {
  std::vector<Diagnostic> diags;
  std::optional<std::string> text = readYamlFile(path, "tour", diags);
  if (!text) throw TourError(std::move(diags));
  return *text;
}

bool sameKind(const Hotspot& a, const Hotspot& b) {
  return a.id == b.id && a.target == b.target && a.title == b.title && a.text == b.text &&
         a.url == b.url;
}

Fields fieldsOf(const Hotspot& h) {
  Fields f{{"id", yaml_patch::quote(h.id)}};
  if (!h.title.empty()) f.emplace_back("title", yaml_patch::quote(h.title));
  if (h.isLink())
    f.emplace_back("target", yaml_patch::quote(h.target));
  else
    f.emplace_back("text", yaml_patch::quote(h.text));
  f.emplace_back("yaw", num(h.yaw));
  f.emplace_back("pitch", num(h.pitch));
  return f;
}

// What differs between the edited tour and the one its text loads as ("" when nothing).
std::string difference(const Tour& want, const Tour& got) {
  if (want.nodes.size() != got.nodes.size()) return "the number of nodes";
  for (std::size_t i = 0; i < want.nodes.size(); ++i) {
    const TourNode &a = want.nodes[i], &b = got.nodes[i];
    const std::string where = "node '" + a.id + "'";
    if (a.north != b.north) return where + ": north";
    if (a.view.yaw != b.view.yaw || a.view.pitch != b.view.pitch || a.view.fov != b.view.fov)
      return where + ": view";
    if (a.hotspots.size() != b.hotspots.size()) return where + ": the number of hotspots";
    for (std::size_t k = 0; k < a.hotspots.size(); ++k) {
      const Hotspot &h = a.hotspots[k], &g = b.hotspots[k];
      if (!sameKind(h, g) || h.targetIndex != g.targetIndex || h.yaw != g.yaw || h.pitch != g.pitch)
        return where + ", hotspot '" + h.id + "'";
    }
  }
  return "";
}

}  // namespace

double northFacing(double viewYaw) {
  return roundYaw(-viewYaw);
}

TourEditor::TourEditor(const std::string& path, const TourLoadOptions& options)
    : TourEditor(readFile(path), path, options) {}

TourEditor::TourEditor(std::string text, const std::string& path, const TourLoadOptions& options)
    : path_(path), options_(options) {
  adopt(std::move(text));
  tour_ = saved_;
}

void TourEditor::adopt(std::string text) {
  TourLoad l = parseTour(text, path_, options_);
  if (!l.ok()) {
    std::vector<Diagnostic> errors;
    for (auto& d : l.diagnostics)
      if (d.severity == Severity::Error) errors.push_back(d);
    throw TourError(std::move(errors));
  }
  saved_ = std::move(l.tour);
  text_ = std::move(text);
  // Which hotspots have their yaw in the file (the others' yaw comes from the positions).
  const Document doc(text_, path_);
  const YAML::Node nodes = Document::child(doc.root(), "nodes");
  yawWritten_.assign(saved_.nodes.size(), {});
  for (std::size_t i = 0; i < saved_.nodes.size() && i < nodes.size(); ++i) {
    const YAML::Node hs = Document::child(nodes[i], "hotspots");
    for (std::size_t k = 0; hs.IsSequence() && k < hs.size(); ++k)
      if (Document::child(hs[k], "yaw").IsDefined())
        yawWritten_[i].insert(Document::child(hs[k], "id").as<std::string>(""));
  }
}

// ---- Edits ------------------------------------------------------------------------------------

std::string TourEditor::checkNode(int node) const {
  if (node < 0 || node >= int(tour_.nodes.size())) return "no node " + std::to_string(node);
  return "";
}

std::string TourEditor::checkPlace(const TourNode& n, double yaw, double pitch) const {
  const ViewLimits& l = n.limits;
  if (pitch < l.pitchMin || pitch > l.pitchMax)
    return "pitch " + num(pitch) + " is outside node '" + n.id + "''s pitch limits [" +
           num(l.pitchMin) + ", " + num(l.pitchMax) + "]";
  if (l.yaw && !yawInArc(yaw, l.yaw->first, l.yaw->second))
    return "yaw " + num(yaw) + " is outside node '" + n.id + "''s yaw limits [" +
           num(l.yaw->first) + ", " + num(l.yaw->second) + "]";
  return "";
}

std::string TourEditor::commit(int node, TourNode after, std::string what, int hotspot,
                               bool merge) {
  Step* last = done_ > 0 ? &steps_[std::size_t(done_ - 1)] : nullptr;
  if (merge && hotspot >= 0 && last && last->node == node && last->hotspot == hotspot &&
      done_ == int(steps_.size()) && savedAt_ != done_) {
    last->after = after;
  } else {
    steps_.resize(std::size_t(done_));
    if (savedAt_ > done_) savedAt_ = -1;  // the saved state can no longer be reached
    steps_.push_back({node, tour_.nodes[std::size_t(node)], after, what, hotspot});
    ++done_;
  }
  tour_.nodes[std::size_t(node)] = std::move(after);
  lastAction_ = std::move(what);
  changedNode_ = node;
  return "";
}

std::string TourEditor::addLink(int node, double yaw, double pitch, const std::string& target) {
  if (auto e = checkNode(node); !e.empty()) return e;
  const TourNode& n = tour_.nodes[std::size_t(node)];
  const int t = tour_.find(target);
  if (t < 0) {
    std::vector<std::string> ids;
    for (const auto& o : tour_.nodes) ids.push_back(o.id);
    return "no node '" + target + "' to link to" + didYouMean(target, ids);
  }
  if (t == node) return "a link from '" + n.id + "' to itself";
  Hotspot h;
  h.id = uniqueId(n, "to-" + target);
  h.target = target;
  h.targetIndex = t;
  return add(node, std::move(h), yaw, pitch, "link");
}

std::string TourEditor::add(int node, Hotspot h, double yaw, double pitch, const char* kind) {
  const TourNode& n = tour_.nodes[std::size_t(node)];
  if (!std::isfinite(yaw) || !std::isfinite(pitch)) return "the direction is not a number";
  h.yaw = roundYaw(yaw), h.pitch = roundAngle(pitch);
  if (auto e = checkPlace(n, h.yaw, h.pitch); !e.empty()) return e;
  TourNode after = n;
  const std::string what = std::string("added ") + kind + " '" + h.id + "' to '" + n.id + "'";
  after.hotspots.push_back(std::move(h));
  lastHotspot_ = int(after.hotspots.size()) - 1;
  return commit(node, std::move(after), what, -1, false);
}

std::string TourEditor::addInfo(int node, double yaw, double pitch, const std::string& title,
                                const std::string& text) {
  if (auto e = checkNode(node); !e.empty()) return e;
  const TourNode& n = tour_.nodes[std::size_t(node)];
  if (text.empty()) return "an info hotspot needs a text";
  Hotspot h;
  h.id = uniqueId(n, slug(title));
  h.title = title;
  h.text = text;
  return add(node, std::move(h), yaw, pitch, "info");
}

std::string TourEditor::moveHotspot(int node, int hotspot, double yaw, double pitch, bool merge) {
  if (auto e = checkNode(node); !e.empty()) return e;
  const TourNode& n = tour_.nodes[std::size_t(node)];
  if (hotspot < 0 || hotspot >= int(n.hotspots.size()))
    return "node '" + n.id + "' has no hotspot " + std::to_string(hotspot);
  if (!std::isfinite(yaw) || !std::isfinite(pitch)) return "the direction is not a number";
  yaw = roundYaw(yaw), pitch = roundAngle(pitch);
  if (auto e = checkPlace(n, yaw, pitch); !e.empty()) return e;
  TourNode after = n;
  Hotspot& h = after.hotspots[std::size_t(hotspot)];
  h.yaw = yaw, h.pitch = pitch;
  h.autoDirection = false;
  lastHotspot_ = hotspot;
  return commit(node, std::move(after),
                "moved '" + h.id + "' to yaw " + num(yaw) + ", pitch " + num(pitch), hotspot,
                merge);
}

std::string TourEditor::deleteHotspot(int node, int hotspot) {
  if (auto e = checkNode(node); !e.empty()) return e;
  const TourNode& n = tour_.nodes[std::size_t(node)];
  if (hotspot < 0 || hotspot >= int(n.hotspots.size()))
    return "node '" + n.id + "' has no hotspot " + std::to_string(hotspot);
  TourNode after = n;
  const std::string id = n.hotspots[std::size_t(hotspot)].id;
  after.hotspots.erase(after.hotspots.begin() + hotspot);
  lastHotspot_ = -1;
  return commit(node, std::move(after), "deleted '" + id + "' of '" + n.id + "'", -1, false);
}

std::string TourEditor::setStartView(int node, const Camera& view) {
  if (auto e = checkNode(node); !e.empty()) return e;
  const TourNode& n = tour_.nodes[std::size_t(node)];
  if (!std::isfinite(view.yaw) || !std::isfinite(view.pitch) || !std::isfinite(view.fov))
    return "the view is not a number";
  Camera v{roundYaw(view.yaw), roundAngle(view.pitch), roundAngle(view.fov)};
  if (auto e = checkPlace(n, v.yaw, v.pitch); !e.empty()) return "the view's " + e;
  if (!(v.fov >= n.limits.fovMin && v.fov <= n.limits.fovMax))
    return "fov " + num(v.fov) + " is outside node '" + n.id + "''s fov limits [" +
           num(n.limits.fovMin) + ", " + num(n.limits.fovMax) + "]";
  TourNode after = n;
  after.view = v;
  lastHotspot_ = -1;
  return commit(node, std::move(after),
                "start view of '" + n.id + "': yaw " + num(v.yaw) + ", pitch " + num(v.pitch) +
                    ", fov " + num(v.fov),
                -1, false);
}

std::string TourEditor::setNorth(int node, double viewYaw) {
  if (auto e = checkNode(node); !e.empty()) return e;
  if (!std::isfinite(viewYaw)) return "the view's yaw is not a number";
  const TourNode& n = tour_.nodes[std::size_t(node)];
  TourNode after = n;
  after.north = northFacing(viewYaw);
  // Hotspots whose yaw comes from the positions turn with the panorama: as the loader computes.
  for (Hotspot& h : after.hotspots) {
    if (!h.autoDirection || yawWritten_[std::size_t(node)].count(h.id)) continue;
    if (h.targetIndex < 0 || !n.position || !tour_.nodes[std::size_t(h.targetIndex)].position)
      continue;
    if (auto d = worldDirection(*n.position, *tour_.nodes[std::size_t(h.targetIndex)].position))
      h.yaw = wrapDegrees(d->first - after.north);
  }
  lastHotspot_ = -1;
  return commit(node, std::move(after),
                "north of '" + n.id + "': " + num(after.north) + " (this view faces north)", -1,
                false);
}

bool TourEditor::undo() {
  if (!canUndo()) return false;
  const Step& s = steps_[std::size_t(--done_)];
  tour_.nodes[std::size_t(s.node)] = s.before;
  lastAction_ = "undid: " + s.what;
  changedNode_ = s.node;
  lastHotspot_ = -1;
  return true;
}

bool TourEditor::redo() {
  if (!canRedo()) return false;
  const Step& s = steps_[std::size_t(done_++)];
  tour_.nodes[std::size_t(s.node)] = s.after;
  lastAction_ = "redid: " + s.what;
  changedNode_ = s.node;
  lastHotspot_ = -1;
  return true;
}

// ---- Saving -----------------------------------------------------------------------------------

std::string TourEditor::patchedText() const {
  Document doc(text_, path_);
  const YAML::Node nodes = Document::child(doc.root(), "nodes");
  for (std::size_t i = 0; i < tour_.nodes.size(); ++i) {
    const TourNode &a = saved_.nodes[i], &b = tour_.nodes[i];
    const YAML::Node yn = nodes[i];
    if (a.north != b.north) doc.set(yn, "north", num(b.north), "hotspots");
    Fields view;
    if (a.view.yaw != b.view.yaw) view.emplace_back("yaw", num(b.view.yaw));
    if (a.view.pitch != b.view.pitch) view.emplace_back("pitch", num(b.view.pitch));
    if (a.view.fov != b.view.fov) view.emplace_back("fov", num(b.view.fov));
    if (const YAML::Node v = Document::child(yn, "view"); v.IsMap()) {
      for (const auto& [k, value] : view) doc.set(v, k, value);
    } else if (!view.empty()) {
      doc.set(yn, "view", yaml_patch::flowMapping(view), "hotspots");
    }
    // Hotspots: matched by id; a hotspot whose target, title or text changed is a new one.
    std::vector<bool> kept(b.hotspots.size(), false);
    std::vector<std::size_t> removed;
    const YAML::Node hs = Document::child(yn, "hotspots");
    for (std::size_t j = 0; j < a.hotspots.size(); ++j) {
      const Hotspot& h = a.hotspots[j];
      const int k = b.findHotspot(h.id);
      if (k < 0 || !sameKind(h, b.hotspots[std::size_t(k)])) {
        removed.push_back(j);
        continue;
      }
      kept[std::size_t(k)] = true;
      const Hotspot& g = b.hotspots[std::size_t(k)];
      if (g.autoDirection) continue;  // still from the positions
      if (h.autoDirection || h.yaw != g.yaw) doc.set(hs[j], "yaw", num(g.yaw));
      if (h.autoDirection || h.pitch != g.pitch) doc.set(hs[j], "pitch", num(g.pitch));
    }
    std::vector<Fields> added;
    for (std::size_t k = 0; k < b.hotspots.size(); ++k)
      if (!kept[k]) added.push_back(fieldsOf(b.hotspots[k]));
    if (removed.empty() && added.empty()) continue;
    if (hs.IsSequence())
      doc.editSequence(yn, "hotspots", removed, added);
    else
      doc.addSequence(yn, "hotspots", added);
  }
  std::string out = doc.apply();
  TourLoadOptions check = options_;
  check.checkMapFiles = false;
  const TourLoad l = parseTour(out, path_, check);
  std::string why = l.ok() ? difference(tour_, l.tour) : joinDiagnostics(l.diagnostics);
  if (!why.empty())
    throw std::runtime_error(path_ + ": the edited text would not load back as edited (" + why +
                             ")");
  return out;
}

TourEditor::SaveResult TourEditor::save(const LintOptions& lint) {
  SaveResult r;
  std::string text;
  try {
    text = patchedText();
    writeFileAtomically(path_, [&](const std::string& tmp) {
      std::ofstream o(tmp, std::ios::binary);
      o << text;
      o.close();
      if (!o) throw FileError(path_ + ": could not be written");
    });
  } catch (const std::exception& e) {
    r.error = e.what();
    return r;
  }
  r.saved = true;
  TourLoadOptions check = options_;
  options_.checkMapFiles = false;  // the text just loaded; missing maps are lint's to report
  adopt(std::move(text));
  options_ = check;
  savedAt_ = done_;
  const LintResult lr = lintTour(path_, lint);
  r.problems = lr.diagnostics;
  r.errors = lr.errors, r.warnings = lr.warnings;
  auto count = [](int n, const char* what) {
    return std::to_string(n) + " " + what + (n == 1 ? "" : "s");
  };
  lastAction_ =
      "saved " + path_ + ": " + count(r.errors, "error") + ", " + count(r.warnings, "warning");
  return r;
}

}  // namespace occ
