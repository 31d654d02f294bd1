#include "src/cli_progress.hpp"

#include "src/cli.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <fcntl.h>
#include <unistd.h>

namespace occ::cli {

namespace {
constexpr auto kQuietFor = std::chrono::seconds(1);  // work shorter than this draws nothing
constexpr auto kRedrawEvery = std::chrono::milliseconds(100);
constexpr int kBarWidth = 40;
}  // namespace

ProgressBar::ProgressBar(std::string label) : ProgressBar(std::move(label), stderrIsTerminal()) {}

ProgressBar::ProgressBar(std::string label, bool enabled)
    : label_(std::move(label)), enabled_(enabled), start_(std::chrono::steady_clock::now()) {
  if (!enabled_) return;
  std::fflush(stderr);
  const int fd = ::dup(2);
  if (fd >= 0 && !(out_ = ::fdopen(fd, "w"))) ::close(fd);
}

ProgressBar::~ProgressBar() {
  finish();
  if (out_) std::fclose(out_);
}

occ::ProgressFn ProgressBar::fn() {
  return [this](double f) { update(f); };
}

occ::ProgressFn ProgressBar::stage(double from, double to) {
  return [this, from, to](double f) { update(from + (to - from) * (std::isfinite(f) ? std::clamp(f, 0.0, 1.0) : 0.0)); };
}

void ProgressBar::print(const std::string& text) {
  std::lock_guard lock(mutex_);
  std::FILE* o = out_ ? out_ : stderr;
  const bool redraw = drawn_ && !finished_;
  if (redraw) {
    std::fputs("\r\x1b[K", o);
    std::fflush(o);
  }
  std::fputs(text.c_str(), stdout);
  std::fflush(stdout);
  if (redraw) draw(last_);
}

void ProgressBar::update(double fraction) {
  if (!enabled_) return;
  std::lock_guard lock(mutex_);
  if (finished_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - start_ < kQuietFor) return;
  if (drawn_ && now - lastDraw_ < kRedrawEvery) return;
  lastDraw_ = now;
  last_ = std::isfinite(fraction) ? std::clamp(fraction, 0.0, 1.0) : 0.0;
  draw(last_);
}

void ProgressBar::finish() {
  std::lock_guard lock(mutex_);
  if (finished_) return;
  finished_ = true;
  if (!drawn_) return;
  draw(1.0);
  std::FILE* o = out_ ? out_ : stderr;
  std::fputc('\n', o);
  std::fflush(o);
}

void ProgressBar::draw(double f) {
  const int filled = int(std::lround(f * kBarWidth));
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  std::string bar(std::size_t(filled), '#');
  bar.append(std::size_t(kBarWidth - filled), '.');
  // \r and erase-to-end-of-line: redraw in place.
  std::FILE* o = out_ ? out_ : stderr;
  std::fprintf(o, "\r%s [%s] %3d%% %5.1fs\x1b[K", label_.c_str(), bar.c_str(), int(std::lround(f * 100.0)),
               elapsed);
  std::fflush(o);
  drawn_ = true;
}

QuietStderr::QuietStderr() {
  std::fflush(stderr);
  const int null = ::open("/dev/null", O_WRONLY);
  if (null < 0) return;
  saved_ = ::dup(2);
  if (saved_ >= 0) ::dup2(null, 2);
  ::close(null);
}

QuietStderr::~QuietStderr() {
  if (saved_ < 0) return;
  std::fflush(stderr);
  ::dup2(saved_, 2);
  ::close(saved_);
}

}  // namespace occ::cli
