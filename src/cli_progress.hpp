// A progress bar on stderr for every occ subcommand. Drawn only when stderr is a terminal and the
// work has lasted more than a second (short jobs and pipes/logs stay quiet); the engine reports
// progress through occ::ProgressFn and never prints (docs/architecture.md).
//
//   occ::cli::ProgressBar bar("converting");
//   occ::convert(src, layout, bar.fn());
//   bar.finish();  // also done by the destructor
#pragma once

#include "engine/maps/env_map.hpp"

#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>

namespace occ::cli {

class ProgressBar {
 public:
  // `enabled` defaults to stderrIsTerminal(); pass false to force quiet.
  explicit ProgressBar(std::string label);
  ProgressBar(std::string label, bool enabled);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  // Records the fraction done (clamped to [0, 1]); redraws at most every 100 ms, and only once
  // the bar has existed for more than a second. Safe to call from several threads.
  void update(double fraction);
  // The callback to hand to the engine. Valid while this ProgressBar lives.
  occ::ProgressFn fn();
  // The same for one stage of a longer job: its fraction f is drawn as from + (to - from) f.
  occ::ProgressFn stage(double from, double to);
  // Prints `text` on stdout without breaking the bar: the bar's line is cleared first and drawn
  // again after (when both are the terminal).
  void print(const std::string& text);
  // Draws 100 % and ends the line if anything was drawn; later updates are ignored.
  void finish();
  // True once something was drawn (for tests and for callers that print after the bar).
  bool drawn() const { return drawn_; }

 private:
  void draw(double fraction);

  std::string label_;
  bool enabled_;
  // The bar's own stream on the terminal stderr was at construction (a duplicate of descriptor
  // 2), so that it still draws while QuietStderr silences the libraries.
  std::FILE* out_ = nullptr;
  double last_ = 0;
  bool drawn_ = false;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_, lastDraw_;
  std::mutex mutex_;
};

// While it lives, stderr (file descriptor 2) goes to /dev/null: image libraries (libpng, libjpeg)
// print their own messages about a damaged file, and the command's one-line error says it all.
class QuietStderr {
 public:
  QuietStderr();
  ~QuietStderr();
  QuietStderr(const QuietStderr&) = delete;
  QuietStderr& operator=(const QuietStderr&) = delete;

 private:
  int saved_ = -1;
};

}  // namespace occ::cli
