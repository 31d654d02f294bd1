// The script steps that check what the viewer would see (expect, expect_pixel, expect_image), one
// section each: how the step's value is read and how it runs (steps.hpp).
#include "engine/play/steps.hpp"

#include "engine/diag/format.hpp"
#include "engine/io/image.hpp"
#include "engine/io/path.hpp"
#include "engine/render/tonemap.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

namespace fs = std::filesystem;

namespace occ::detail {

namespace {

std::string fmtG(double v) {
  return formatNumber(v, 4);
}

std::string rgbText(const double* c) {
  // Appended piece by piece: `"[" + std::string` trips GCC 12's false -Wrestrict.
  std::string s(1, '[');
  for (int k = 0; k < 3; ++k) {
    if (k) s += ", ";
    s += fmtG(c[k]);
  }
  s += ']';
  return s;
}

std::optional<ExpectStep> parseExpect(ScriptParser& p, const StepInput& in) {
  ExpectStep x;
  bool ok = true;
  const std::string& w = in.where;
  for (const auto& e : in.entries) {
    const SourceMark m = YamlChecker::markOf(e.value);
    if (e.key == "node") {
      x.node = p.string(e.value, w + ".node");
      if (x.node)
        p.nodeUses.push_back({*x.node, m, w + ".node"});
      else
        ok = false;
    } else if (e.key == "yaw") {
      (x.yaw = p.range(e.value, w + ".yaw", true)) || (ok = false);
    } else if (e.key == "pitch") {
      (x.pitch = p.range(e.value, w + ".pitch", false)) || (ok = false);
    } else if (e.key == "fov") {
      (x.fov = p.range(e.value, w + ".fov", false)) || (ok = false);
    } else if (e.key == "in_transition") {
      (x.inTransition = p.boolean(e.value, w + ".in_transition")) || (ok = false);
    } else if (e.key == "selected") {
      // `selected: null` (or ~) asserts that nothing is selected.
      if (e.value.IsNull()) {
        x.selected = std::string();
      } else if (auto id = p.string(e.value, w + ".selected")) {
        x.selected = *id;
        p.hotspotUses.push_back({*id, m, w + ".selected"});
      } else {
        ok = false;
      }
    } else if (e.key == "visible") {
      if (!e.value.IsSequence()) {
        p.error(
            m, "type",
            w + ".visible: expected a list of hotspot ids, got " + YamlChecker::describe(e.value));
        ok = false;
        continue;
      }
      for (size_t i = 0; i < e.value.size(); ++i) {
        auto id = p.string(e.value[i], w + ".visible");
        if (!id) {
          ok = false;
          continue;
        }
        x.visible.push_back(*id);
        p.hotspotUses.push_back({*id, YamlChecker::markOf(e.value[i]), w + ".visible"});
      }
    }
  }
  if (in.entries.empty()) {
    p.error(YamlChecker::markOf(in.value), "missing",
            w + ": expects nothing (give node, yaw, pitch, fov, in_transition, selected or "
                "visible)");
    ok = false;
  }
  return ok ? std::optional(x) : std::nullopt;
}

void runExpect(StepRun& run, const ExpectStep& a) {
  Session& s = run.session();
  std::vector<std::string> bad;
  const Camera c = s.camera();
  constexpr double eps = 1e-9;  // a range's own ends hold despite rounding
  auto in = [](double v, const std::pair<double, double>& r) {
    return v >= r.first - eps && v <= r.second + eps;
  };
  auto range = [](const char* what, const std::pair<double, double>& r) {
    return std::string(what) + " in [" + fmtG(r.first) + ", " + fmtG(r.second) + "]";
  };
  if (a.node && s.node().id != *a.node) bad.push_back("node '" + *a.node + "'");
  if (a.yaw && !yawInArc(c.yaw, a.yaw->first - eps, a.yaw->second + eps))
    bad.push_back(range("yaw", *a.yaw));
  if (a.pitch && !in(c.pitch, *a.pitch)) bad.push_back(range("pitch", *a.pitch));
  if (a.fov && !in(c.fov, *a.fov)) bad.push_back(range("fov", *a.fov));
  if (a.inTransition && s.inTransition() != *a.inTransition)
    bad.push_back(*a.inTransition ? "in transition" : "not in transition");
  if (a.selected) {
    const int sel = s.selectedHotspot();
    const std::string now = sel >= 0 ? s.node().hotspots[sel].id : "";
    if (now != *a.selected)
      bad.push_back(a.selected->empty() ? "nothing selected" : "'" + *a.selected + "' selected");
  }
  if (!a.visible.empty()) {
    const auto on = s.hotspotsOnScreen();
    std::vector<std::string> missing;
    for (const auto& id : a.visible)
      if (std::none_of(on.begin(), on.end(), [&](const HotspotOnScreen& h) { return h.id == id; }))
        missing.push_back(id);
    if (!missing.empty()) {
      std::string list, seen;
      for (const auto& m : missing) list += (list.empty() ? "'" : ", '") + m + "'";
      for (const auto& h : on) seen += (seen.empty() ? "'" : ", '") + h.id + "'";
      bad.push_back("hotspot " + list + " on screen (on screen: " + (seen.empty() ? "none" : seen) +
                    ")");
    }
  }
  if (!bad.empty()) {
    std::string msg = "expected ";
    for (size_t k = 0; k < bad.size(); ++k) msg += (k ? ", " : "") + bad[k];
    run.result().ok = false;
    run.result().message = msg + "; saw " + run.stateLine();
  }
}

std::optional<ExpectPixelStep> parseExpectPixel(ScriptParser& p, const StepInput& in) {
  ExpectPixelStep x;
  bool ok = true, hasAt = false, hasRgb = false, hasTol = false;
  const std::string& w = in.where;
  for (const auto& e : in.entries) {
    if (e.key == "at") {
      hasAt = true;
      auto px = p.pixel(e.value, w + ".at");
      if (px) {
        x.x = px->first;
        x.y = px->second;
      } else {
        ok = false;
      }
    } else if (e.key == "rgb") {
      hasRgb = true;
      auto c = p.numbers(e.value, w + ".rgb", 3, "a colour [r, g, b] (linear)");
      if (c)
        x.rgb = {(*c)[0], (*c)[1], (*c)[2]};
      else
        ok = false;
    } else {
      hasTol = true;
      take(p.numberIn(e.value, w + ".tolerance", 0.0, 1e30), x.tolerance, ok);
    }
  }
  ok = need(p, in, hasAt, "at") && ok;
  ok = need(p, in, hasRgb, "rgb") && ok;
  ok = need(p, in, hasTol, "tolerance") && ok;
  return ok ? std::optional(x) : std::nullopt;
}

void runExpectPixel(StepRun& run, const ExpectPixelStep& a) {
  StepResult& r = run.result();
  if (!run.renderNow()) return;
  r.framesRendered = 1;
  const float* px = run.frame().pixel(a.x, a.y);
  const double seen[3] = {px[0], px[1], px[2]};
  double worst = 0.0;
  for (int c = 0; c < 3; ++c) {
    const double d = std::abs(seen[c] - a.rgb[c]);
    worst = std::isnan(d) ? INFINITY : std::max(worst, d);
  }
  if (!(worst <= a.tolerance)) {
    r.ok = false;
    r.message = "expected pixel (" + std::to_string(a.x) + ", " + std::to_string(a.y) +
                ") = " + rgbText(a.rgb.data()) + " +- " + fmtG(a.tolerance) + " (linear), saw " +
                rgbText(seen) + " (off by " + fmtG(worst) + "); " + run.stateLine();
  } else {
    r.message = "pixel " + rgbText(seen) + "; " + run.stateLine();
  }
}

std::optional<ExpectImageStep> parseExpectImage(ScriptParser& p, const StepInput& in) {
  ExpectImageStep x;
  bool ok = true, hasGolden = false, hasRmse = false;
  const std::string& w = in.where;
  for (const auto& e : in.entries) {
    if (e.key == "golden") {
      hasGolden = true;
      auto path = p.string(e.value, w + ".golden");
      if (!path) {
        ok = false;
        continue;
      }
      if (fs::path(*path).extension() != ".exr") {
        p.error(YamlChecker::markOf(e.value), "path",
                w + ".golden: '" + *path + "' must be an .exr (linear HDR)");
        ok = false;
        continue;
      }
      x.goldenAsWritten = *path;
      x.golden = p.resolve(*path);
    } else {
      hasRmse = true;
      take(p.numberIn(e.value, w + ".max_rmse", 0.0, 1.0), x.maxRmse, ok);
    }
  }
  ok = need(p, in, hasGolden, "golden") && ok;
  ok = need(p, in, hasRmse, "max_rmse") && ok;
  return ok ? std::optional(x) : std::nullopt;
}

// A linear RGB EXR as a frame; throws std::runtime_error naming the file.
Frame readGolden(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec))
    throw std::runtime_error(path + ": no such file (write it with tools/update_goldens.sh)");
  FloatImage img = readImage(path, 3);
  Frame f;
  f.width = img.width;
  f.height = img.height;
  f.rgb = std::move(img.pixels);
  return f;
}

void runExpectImage(StepRun& run, const ExpectImageStep& a) {
  StepResult& r = run.result();
  const Frame& frame = run.frame();
  Frame g;
  if (!run.options().updateGoldens) {
    // The golden first: a missing one fails without loading a map to render.
    try {
      g = readGolden(a.golden);
    } catch (const std::exception& e) {
      r.ok = false;
      r.message = e.what();
      return;
    }
  }
  if (!run.renderNow()) return;
  r.framesRendered = 1;
  if (run.options().updateGoldens) {
    createParentDirectories(a.golden);
    writeFrameExr(frame, 0.0, a.golden);
    r.written.push_back(a.golden);
    r.message = "wrote golden " + a.golden;
    return;
  }
  if (g.width != frame.width || g.height != frame.height) {
    r.ok = false;
    r.message = a.golden + " is " + std::to_string(g.width) + "x" + std::to_string(g.height) +
                ", the frame " + std::to_string(frame.width) + "x" + std::to_string(frame.height);
    return;
  }
  // RMSE of the two images as shown (see ExpectImageStep), and a difference image of the same
  // values (scaled 4x, so a 0.05 error is a visible grey).
  Frame diff;
  diff.width = g.width;
  diff.height = g.height;
  diff.rgb.resize(g.rgb.size());
  double sum = 0.0;
  for (size_t k = 0; k < g.rgb.size(); ++k) {
    const double d = double(toneMapValue(frame.rgb[k], kDefaultToneMap)) -
                     toneMapValue(g.rgb[k], kDefaultToneMap);
    sum += d * d;
    diff.rgb[k] = float(std::min(1.0, 4.0 * std::abs(d)));
  }
  const double rmse = std::sqrt(sum / double(std::max<size_t>(1, g.rgb.size())));
  r.rmse = rmse;
  if (!(rmse <= a.maxRmse)) {
    const std::string stem = fs::path(a.golden).stem().string();
    const std::string diffPath = run.outPath(stem + ".diff.png");
    const std::string actualPath = run.outPath(stem + ".actual.exr");
    createParentDirectories(diffPath);
    writeFramePng(diff, 0.0, ToneMap::Clamp, diffPath);
    writeFrameExr(frame, 0.0, actualPath);
    r.written.push_back(diffPath);
    r.written.push_back(actualPath);
    r.ok = false;
    r.message = "expected " + a.goldenAsWritten + " within RMSE " + fmtG(a.maxRmse) +
                ", saw RMSE " + fmtG(rmse) + " (difference image " + diffPath + ", frame " +
                actualPath + ")";
  } else {
    r.message = "RMSE " + fmtG(rmse) + " against " + a.goldenAsWritten + "; " + run.stateLine();
  }
}

}  // namespace

StepKind expectKind() {
  return kind<ExpectStep>("expect",
                          {"node", "yaw", "pitch", "fov", "in_transition", "selected", "visible"},
                          parseExpect, runExpect);
}
StepKind expectPixelKind() {
  return kind<ExpectPixelStep>("expect_pixel", {"at", "rgb", "tolerance"}, parseExpectPixel,
                               runExpectPixel);
}
StepKind expectImageKind() {
  return kind<ExpectImageStep>("expect_image", {"golden", "max_rmse"}, parseExpectImage,
                               runExpectImage);
}

}  // namespace occ::detail
