// Playback scripts (docs/script-format.md): a tour walked headlessly, step by step, with
// expectations about what the viewer would see. Authors check their tours with them; the same
// scripts are the project's end-to-end tests.
//
// Loading validates like the tour loader (engine/tour/tour.hpp): every problem at once, each as
// `FILE:LINE:COLUMN: error: message`, unknown keys and step names with the nearest known one,
// malformed YAML a diagnostic like any other, never a crash. Node ids (goto, expect) are checked
// against the tour when the tour's graph loads; hotspot ids of `follow` are checked against every
// node (which node is current is only known while playing).
#pragma once

#include "engine/diag/diagnostic.hpp"

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace occ {

inline constexpr int kScriptFormatVersion = 1;

// ---- Steps --------------------------------------------------------------------------------
// Times are seconds of playback time, which advances only in fixed steps of 1 / fps, so a
// script gives the same frames on every machine.

// Animated over `duration` (0 jumps); the step lasts `duration` unless `async`, in which case
// the animation runs on under the following steps (a `record` or `wait` then shows it).
struct LookStep {
  std::optional<double> yaw, pitch;  // degrees, the current node's frame; missing: unchanged
  double duration = 0.0;
  bool async = false;
};
struct ZoomStep {
  double fov = 90.0;  // degrees, horizontal
  double duration = 0.0;
  bool async = false;
};
// A frame written to `path` (relative to the output folder): .png tone-mapped with the default
// tone map, .exr linear HDR.
struct SnapshotStep {
  std::string path;
};
// A click at pixel (x, y) of the script's size (origin top left, x right, y down), through the
// pixel's centre: follows the link hotspot under it or selects the info hotspot; nothing there
// is not a failure (expect what should have happened).
struct ClickStep {
  int x = 0, y = 0;
};
struct FollowStep {  // a link hotspot of the current node, by id; an unknown id fails the step
  std::string hotspot;
};
struct WaitStep {
  double seconds = 0.0;
};
struct GotoStep {  // a node by id, with its own transition and view
  std::string node;
};
// `duration` seconds of playback rendered frame by frame into a numbered sequence: `pattern` has
// one printf integer conversion (%d, %04d, ...), numbered from 0; .png or .exr.
struct RecordStep {
  double duration = 0.0;
  std::string pattern;
};
// Every field optional; all given ones must hold.
struct ExpectStep {
  std::optional<std::string> node;
  std::optional<std::pair<double, double>> yaw;  // an arc [from, to], rightwards, as in tours
  std::optional<std::pair<double, double>> pitch, fov;  // [min, max], degrees
  std::optional<bool> inTransition;
  // The selected info hotspot's id; "" means none selected.
  std::optional<std::string> selected;
  std::vector<std::string> visible;  // hotspots that must be on screen
};
// A pixel of the frame in linear HDR: every channel within `tolerance` (absolute) of `rgb`.
struct ExpectPixelStep {
  int x = 0, y = 0;
  std::array<double, 3> rgb{};
  double tolerance = 0.0;
};
// The frame against a golden EXR of the same size: the RMSE over every pixel and channel of the
// two images as shown (tone-mapped with the default tone map, values in [0, 1], not quantised),
// at most `maxRmse`. Tone-mapped rather than linear so that one HDR light (a sun of 1e5) does not
// outweigh the whole picture.
struct ExpectImageStep {
  std::string golden;           // resolved against the script's folder, lexically normal
  std::string goldenAsWritten;  // relative to the script's folder
  double maxRmse = 0.0;
};

using StepAction = std::variant<LookStep, ZoomStep, SnapshotStep, ClickStep, FollowStep, WaitStep,
                                GotoStep, RecordStep, ExpectStep, ExpectPixelStep, ExpectImageStep>;

struct Step {
  std::string name;  // the step's key as written: "look", "expect_pixel", ...
  SourceMark mark;   // of that key
  StepAction action;
};

// The step names, in StepAction's order.
const std::vector<std::string>& stepNames();

struct Script {
  std::string file;  // as given (diagnostics name it so)
  std::string dir;   // the script's folder, absolute
  // Resolved against the script's folder (relative to the working directory when the script's
  // path is relative, so messages stay short), lexically normal.
  std::string tour;
  std::string tourAsWritten;
  SourceMark tourMark;
  int width = 640, height = 360;
  double fps = 30.0;
  std::string quality = "balanced";  // a name for occ::qualityPreset
  std::vector<Step> steps;
};

struct ScriptLoad {
  Script script;  // complete only when ok()
  std::vector<Diagnostic> diagnostics;
  bool ok() const { return !hasErrors(diagnostics); }
};

// Reads and validates a script. Never throws for bad input: every problem is a diagnostic. The
// tour's graph is loaded (without map files) to check node and hotspot ids; a tour that does not
// load is not the script's error (playing it fails instead), so its ids are then not checked.
ScriptLoad loadScript(const std::string& path);
// The same from text, as if read from `path` (paths resolve against path's folder).
ScriptLoad parseScript(std::string_view text, const std::string& path);

// "FILE:LINE:COLUMN" of a step (the place failures are reported at).
std::string stepPlace(const Script& script, const Step& step);

}  // namespace occ
