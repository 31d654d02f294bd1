// Plays a script (engine/play/script.hpp) in a tour session: the step runner shared by `occ play`
// (headless, step by step) and `occ view --script` (one frame at a time, in a window). What each
// step does is its entry in the step table (engine/play/steps.hpp).
//
// Deterministic: playback time advances only in fixed steps of 1 / fps (Session::advance), and
// before every render the player waits for every map on screen, so a frame never depends on how
// fast a background load was. The engine prints nothing: each step's outcome is a StepResult,
// the caller reports it.
#pragma once

#include "engine/maps/env_map.hpp"
#include "engine/play/script.hpp"
#include "engine/render/raycaster.hpp"
#include "engine/tour/node_cache.hpp"
#include "engine/tour/session.hpp"
#include "engine/tour/tour.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace occ {

namespace detail {
class StepRun;  // steps.hpp: what a running step works on
}

// Playing cannot start: the tour or one of its maps does not load. The message names the file
// (and line) concerned, one problem a line.
struct PlayError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct PlayOptions {
  std::string outDir;                  // snapshots and recordings; empty: the script's folder
  std::optional<std::string> quality;  // overrides the script's (occ::qualityPreset names)
  int threads = 0;                     // render threads, 0 = all cores
  // expect_image writes the frame as its golden (EXR) instead of comparing
  // (tools/update_goldens.sh).
  bool updateGoldens = false;
};

struct StepResult {
  int index = -1;  // into Script::steps
  bool ok = true;
  // Playback cannot go on after this step (a failed action such as following an unknown
  // hotspot, a map that failed to load, a file that could not be written). A failed expectation
  // is not fatal: expectations change nothing, so later steps still mean what they say.
  bool fatal = false;
  // ok: the state after the step ("hall yaw 75.0 pitch -5.0 fov 60.0"); failed: what was
  // expected and what was seen, one line.
  std::string message;
  std::vector<std::string> written;  // files written by the step (frames, snapshots, diffs)
  std::optional<double> rmse;        // expect_image
  int framesRendered = 0;
  // Wall-clock seconds spent in Session::render for this step (map loads and file writes not
  // included): the playback speed is framesRendered / renderSeconds.
  double renderSeconds = 0.0;
  // CPU seconds of the whole process over the same renders (all threads): on a machine shared
  // with other work, frames per CPU-second still measures the renderer.
  double renderCpuSeconds = 0.0;
  double time = 0.0;  // playback time when the step ended
  // Tiles read for this step's frames and the seconds spent waiting for them (0 when streaming:
  // the frames never wait).
  std::int64_t tilesRead = 0;
  double tileWaitSeconds = 0.0;
  // Streaming: tiles that failed to decode (drawn coarser), each reported once.
  std::vector<std::string> warnings;
};

// A snapshot kept for a contact sheet: tone-mapped 8-bit sRGB, as the PNG would show it.
struct SnapshotImage {
  std::string path;   // the file written
  std::string label;  // "hall-door.png (hall)"
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb8;
};

// The tour, tile cache, node cache and session a script plays in.
struct Playback {
  std::shared_ptr<const Tour> tour;
  std::unique_ptr<TileCache> tiles;
  std::unique_ptr<NodeCache> cache;
  std::unique_ptr<Session> session;
};
struct PlaybackOptions {
  std::int64_t memoryBytes = kDefaultCacheBytes;  // the tile cache's budget (and the node cache's)
  // Negative: every frame waits for its tiles (deterministic, the default). N >= 0: frames never
  // wait, and at most N tile reads complete after each, in a fixed order (reproducible).
  int streamTiles = -1;
};
// Loads the script's tour, checks every map's header (so a missing or corrupt map fails before
// the first step) and starts a session of the script's size. The cache has no background
// thread: maps open when first shown. Throws PlayError.
std::unique_ptr<Playback> openPlayback(const Script& script, const PlaybackOptions& options = {});

class Player {
 public:
  // `script`, `session` and `cache` (the session's node cache) must outlive the player. The
  // session should be fresh (at the tour's start); the player resizes it to the script's size.
  Player(const Script& script, Session& session, NodeCache& cache, PlayOptions options = {});
  // The same in a Playback from openPlayback().
  Player(const Script& script, Playback& playback, PlayOptions options = {})
      : Player(script, *playback.session, *playback.cache, std::move(options)) {}

  const Script& script() const { return script_; }
  bool done() const;
  int nextStep() const { return current_; }  // index of the step to run (or running)
  double time() const { return session_.time(); }
  const RenderOptions& renderOptions() const { return render_; }

  // Runs the next step to its end: a timed step (look, zoom, wait, record) advances playback
  // frame by frame for its duration rounded to whole frames. `progress` gets the fraction done
  // of a recording. Call only when !done().
  StepResult runStep(const ProgressFn& progress = {});

  // At most one frame (1 / fps) of playback, for a viewer that shows every frame: runs steps that
  // take no time at once, then one frame of the current timed step. Returns the steps that
  // finished in this call (possibly none).
  std::vector<StepResult> advanceFrame();

  // The last frame the player rendered (snapshot, record, expect_pixel, expect_image), linear
  // HDR; empty before the first.
  const Frame& frame() const { return frame_; }
  const std::vector<SnapshotImage>& snapshots() const { return snapshots_; }

 private:
  friend class detail::StepRun;
  void begin();
  void frameOfStep();
  StepResult finish();
  bool renderNow(StepResult& r);
  std::string outPath(const std::string& relative) const;
  std::string stateLine() const;
  int framesFor(double seconds) const;

  const Script& script_;
  Session& session_;
  NodeCache& cache_;
  PlayOptions options_;
  RenderOptions render_;
  Frame frame_;
  std::vector<SnapshotImage> snapshots_;
  int current_ = 0;
  bool started_ = false;  // the current step has begun
  int framesLeft_ = 0;    // of the current timed step
  int frameNumber_ = 0;   // of the current recording
  int framesTotal_ = 0;
  bool stopped_ = false;  // after a fatal step
  StepResult pending_;    // the current step's result while it runs
  ProgressFn progress_;
  // Set by a step to run when its frames are done: a blocking look or zoom lands exactly on its
  // goal.
  std::function<void()> landing_;
};

}  // namespace occ
