// The script steps that write frames (snapshot, record), one section each: how the step's value
// is read and how it runs (steps.hpp).
#include "engine/play/steps.hpp"

#include "engine/render/tonemap.hpp"

#include <algorithm>
#include <cctype>

namespace occ::detail {

namespace {

std::optional<SnapshotStep> parseSnapshot(ScriptParser& p, const StepInput& in) {
  auto path = p.string(in.value, in.where);
  const SourceMark m = YamlChecker::markOf(in.value);
  if (!path || !p.outputPath(*path, m, in.where)) return std::nullopt;
  p.claimOutput(*path, m, in.where);
  return SnapshotStep{*path};
}

void runSnapshot(StepRun& run, const SnapshotStep& a) {
  StepResult& r = run.result();
  if (!run.renderNow()) return;
  const std::string path = run.outPath(a.path);
  writeFrame(run.frame(), path);
  r.written.push_back(path);
  r.framesRendered = 1;
  SnapshotImage img;
  img.path = path;
  img.label = a.path + " (" + run.session().node().id + ")";
  img.width = run.frame().width;
  img.height = run.frame().height;
  toneMapToSrgb8(run.frame(), kDefaultExposureEv, kDefaultToneMap, img.rgb8);
  run.snapshots().push_back(std::move(img));
}

// The frame number put into a pattern the loader checked (one %d / %Nd / %0Nd, '%%' for '%').
std::string framePath(const std::string& pattern, int n) {
  std::string out;
  for (size_t i = 0; i < pattern.size(); ++i) {
    if (pattern[i] != '%') {
      out += pattern[i];
      continue;
    }
    if (pattern[i + 1] == '%') {
      out += '%';
      ++i;
      continue;
    }
    size_t j = i + 1;
    const bool zero = pattern[j] == '0';
    int width = 0;
    while (std::isdigit((unsigned char)pattern[j])) width = width * 10 + (pattern[j++] - '0');
    std::string num = std::to_string(n);
    if (int(num.size()) < width) num.insert(0, size_t(width) - num.size(), zero ? '0' : ' ');
    out += num;
    i = j;  // the 'd'
  }
  return out;
}

std::optional<RecordStep> parseRecord(ScriptParser& p, const StepInput& in) {
  RecordStep r;
  bool ok = true, hasDuration = false, hasTo = false;
  const std::string& w = in.where;
  for (const auto& e : in.entries) {
    if (e.key == "duration") {
      hasDuration = true;
      take(p.duration(e.value, w + ".duration"), r.duration, ok);
    }
    if (e.key == "to") {
      hasTo = true;
      const SourceMark m = YamlChecker::markOf(e.value);
      auto path = p.string(e.value, w + ".to");
      if (!path || !p.framePattern(*path, m, w + ".to") || !p.outputPath(*path, m, w + ".to")) {
        ok = false;
        continue;
      }
      p.claimOutput(*path, m, w + ".to");
      r.pattern = *path;
    }
  }
  ok = need(p, in, hasDuration, "duration") && ok;
  ok = need(p, in, hasTo, "to") && ok;
  return ok ? std::optional(r) : std::nullopt;
}

void runRecord(StepRun& run, const RecordStep& a) {
  run.framesTotal() = run.framesLeft() = run.framesFor(a.duration);
  run.frameNumber() = 0;
}

bool frameOfRecord(StepRun& run, const RecordStep& a) {
  StepResult& r = run.result();
  try {
    if (!run.renderNow()) return false;
    const std::string path = run.outPath(framePath(a.pattern, run.frameNumber()));
    writeFrame(run.frame(), path);
    r.written.push_back(path);
    ++r.framesRendered;
  } catch (const std::exception& e) {
    r.ok = false;
    r.fatal = true;
    r.message = e.what();
    return false;
  }
  ++run.frameNumber();
  if (run.progress()) run.progress()(double(run.frameNumber()) / std::max(1, run.framesTotal()));
  return true;
}

}  // namespace

StepKind snapshotKind() {
  return kind<SnapshotStep>("snapshot", {}, parseSnapshot, runSnapshot);
}
StepKind recordKind() {
  return kind<RecordStep>("record", {"duration", "to"}, parseRecord, runRecord, frameOfRecord);
}

}  // namespace occ::detail
