// The script steps as one table (stepKinds, steps.cpp): each entry is a step's name, the keys its
// mapping allows, how its value is read and how it runs, made by the step's own function
// (lookKind(), ...: steps.cpp, steps_output.cpp, steps_expect.cpp). The loader (script.cpp) and
// the player (player.cpp) know no step by name. Adding a step: its struct and StepAction
// alternative (script.hpp), its section with its kind function, and its row in the table.
// Internal to the play module.
#pragma once

#include "engine/diag/yaml_checker.hpp"
#include "engine/play/player.hpp"
#include "engine/play/script.hpp"
#include "engine/play/script_parser.hpp"

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace occ::detail {

// A step's value as the loader hands it to the step's parse: the node, its entries (for a step
// whose value is a mapping: checked against the entry's keys) and the name messages give it
// ("steps[3] (look)").
struct StepInput {
  const YAML::Node& value;
  const std::vector<YamlChecker::Entry>& entries;
  const std::string& where;
};

// What a running step works on: the player's session, cache, options, frame and the result of
// the step being played (the player's state, through Player's friendship).
class StepRun {
 public:
  explicit StepRun(Player& p) : p_(p) {}

  Session& session() { return p_.session_; }
  const Script& script() const { return p_.script_; }
  const PlayOptions& options() const { return p_.options_; }
  Frame& frame() { return p_.frame_; }
  std::vector<SnapshotImage>& snapshots() { return p_.snapshots_; }
  StepResult& result() { return p_.pending_; }
  // Frames the step still lasts: a timed step sets them when it starts.
  int& framesLeft() { return p_.framesLeft_; }
  int& frameNumber() { return p_.frameNumber_; }  // of a recording
  int& framesTotal() { return p_.framesTotal_; }
  const ProgressFn& progress() const { return p_.progress_; }
  // Called when the step's frames are done (and it has not failed): a blocking look or zoom
  // lands exactly on its goal there.
  void landWith(std::function<void()> land) { p_.landing_ = std::move(land); }

  // Waits for every map on screen, then renders the frame; false (result failed, fatal) when a
  // map is missing.
  bool renderNow() { return p_.renderNow(p_.pending_); }
  std::string outPath(const std::string& relative) const { return p_.outPath(relative); }
  std::string stateLine() const { return p_.stateLine(); }
  int framesFor(double seconds) const { return p_.framesFor(seconds); }

 private:
  Player& p_;
};

struct StepKind {
  std::string_view name;
  // The keys of the step's mapping; empty: its value is a scalar or a list ("snapshot: a.png").
  std::vector<std::string> keys;
  // Reads the value; nullopt after reporting its problems (the step is then dropped).
  std::function<std::optional<StepAction>(ScriptParser&, const StepInput&)> parse;
  // Starts the step; may set framesLeft, then the player advances that many frames.
  std::function<void(StepRun&, const StepAction&)> run;
  // Each frame of a timed step before playback advances (a recording writes it), or empty.
  // False ends the step at once (it failed).
  std::function<bool(StepRun&, const StepAction&)> frame;
  std::size_t index = 0;  // of its StepAction alternative
};

// An entry from a step's typed functions: parse returns the step's struct, run and frame take it.
template <class T>
StepKind kind(std::string_view name, std::vector<std::string> keys,
              std::optional<T> (*parse)(ScriptParser&, const StepInput&),
              void (*run)(StepRun&, const T&), bool (*frame)(StepRun&, const T&) = nullptr) {
  StepKind k;
  k.name = name;
  k.keys = std::move(keys);
  k.parse = [parse](ScriptParser& p, const StepInput& in) -> std::optional<StepAction> {
    if (auto v = parse(p, in)) return StepAction(std::move(*v));
    return std::nullopt;
  };
  k.run = [run](StepRun& r, const StepAction& a) { run(r, std::get<T>(a)); };
  if (frame)
    k.frame = [frame](StepRun& r, const StepAction& a) { return frame(r, std::get<T>(a)); };
  k.index = StepAction(T{}).index();
  return k;
}

// Stores a value read into `field`, or (nothing read: its problem is reported) marks the step bad.
template <class T, class U>
void take(const std::optional<T>& value, U& field, bool& ok) {
  if (value)
    field = *value;
  else
    ok = false;
}

// Reports "WHERE: missing required key 'KEY'" at the step's value unless `has`; returns has.
bool need(ScriptParser& p, const StepInput& in, bool has, const std::string& key);
// A frame to path, creating its folder: .exr linear HDR, else a PNG with the default tone map.
void writeFrame(const Frame& f, const std::string& path);

// The entries.
StepKind lookKind();  // steps.cpp
StepKind zoomKind();
StepKind clickKind();
StepKind followKind();
StepKind waitKind();
StepKind gotoKind();
StepKind snapshotKind();  // steps_output.cpp
StepKind recordKind();
StepKind expectKind();  // steps_expect.cpp
StepKind expectPixelKind();
StepKind expectImageKind();

// The table, in StepAction's order: stepKinds()[step.action.index()] is a step's entry.
const std::vector<StepKind>& stepKinds();
// The entry of a step name, or null.
const StepKind* findStepKind(std::string_view name);

}  // namespace occ::detail
