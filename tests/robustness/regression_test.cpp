// Every input kept in tests/fuzz/regressions/<target>/ (crashes the fuzzers found, once fixed,
// and the hostile seeds made for them) replayed through its loader: each must give a clean error
// (or load), the way the fuzz target judges it, never a crash or another exception.
#include "engine/maps/map_file.hpp"
#include "engine/play/script.hpp"
#include "engine/scene/scene.hpp"
#include "engine/tour/tour.hpp"
#include "tests/robustness/robustness_util.hpp"

#include <gtest/gtest.h>

using namespace occ;
using namespace occ::robustness;

namespace {

// A diagnostic of a failed load: names the file, with a place when the file could be read.
void expectCleanDiagnostics(const std::vector<Diagnostic>& ds, const std::string& path, bool ok) {
  if (!ok) {
    ASSERT_FALSE(ds.empty()) << path << " failed without a diagnostic";
    bool placed = false;
    for (const Diagnostic& d : ds) placed = placed || (d.severity == Severity::Error && d.line > 0 && d.column > 0);
    EXPECT_TRUE(placed) << path << ": no error has a line and column:\n" << joinDiagnostics(ds).substr(0, 1000);
  }
  for (const Diagnostic& d : ds) {
    EXPECT_FALSE(d.message.empty()) << path;
    EXPECT_LT(d.message.size(), 4096u) << path << ": " << d.message.substr(0, 200);
  }
}

// The kept inputs, copied to a scratch folder (so that relative paths inside them resolve there,
// never in the source tree).
std::vector<std::string> replayInputs(const std::string& target) {
  const std::vector<fs::path> kept = regressionInputs(target);
  const fs::path dir = scratchDir("regressions_" + target);
  std::vector<std::string> out;
  for (const fs::path& p : kept) {
    const fs::path copy = dir / p.filename();
    fs::copy_file(p, copy);
    out.push_back(copy.string());
  }
  return out;
}

}  // namespace

TEST(FuzzRegressions, TourInputs) {
  const std::vector<std::string> inputs = replayInputs("tour");
  ASSERT_GE(inputs.size(), 5u) << "tests/fuzz/regressions/tour holds the kept inputs";
  for (const std::string& path : inputs) {
    SCOPED_TRACE(path);
    TourLoadOptions options;
    options.checkMapFiles = false;
    TourLoad l;
    EXPECT_NO_THROW(l = loadTour(path, options));
    for (const Diagnostic& d : l.diagnostics) EXPECT_EQ(d.file, path);
    expectCleanDiagnostics(l.diagnostics, path, l.ok());
  }
}

TEST(FuzzRegressions, SceneInputs) {
  const std::vector<std::string> inputs = replayInputs("scene");
  ASSERT_GE(inputs.size(), 5u) << "tests/fuzz/regressions/scene holds the kept inputs";
  for (const std::string& path : inputs) {
    SCOPED_TRACE(path);
    try {
      (void)loadScene(path);
    } catch (const SceneError& e) {
      ASSERT_FALSE(e.problems().empty());
      for (const std::string& p : e.problems()) {
        EXPECT_EQ(p.rfind(path + ":", 0), 0u) << p.substr(0, 300);
        EXPECT_LT(p.size(), 4096u) << p.substr(0, 300);
      }
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not a SceneError: " << e.what();
    }
  }
}

TEST(FuzzRegressions, MapInputs) {
  const std::vector<std::string> inputs = replayInputs("map");
  ASSERT_GE(inputs.size(), 3u) << "tests/fuzz/regressions/map holds the kept inputs";
  for (const std::string& path : inputs) {
    SCOPED_TRACE(path);
    try {
      const EnvMap m = readMap(path, std::int64_t(64) << 20);
      EXPECT_EQ(m.rgb.size(), std::size_t(m.width()) * std::size_t(m.height()) * 3);
    } catch (const MapError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(path + ": ", 0), 0u) << e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not a MapError: " << e.what();
    }
  }
}

TEST(FuzzRegressions, ScriptInputs) {
  const std::vector<std::string> inputs = replayInputs("script");
  ASSERT_GE(inputs.size(), 5u) << "tests/fuzz/regressions/script holds the kept inputs";
  for (const std::string& path : inputs) {
    SCOPED_TRACE(path);
    ScriptLoad l;
    EXPECT_NO_THROW(l = loadScript(path));
    expectCleanDiagnostics(l.diagnostics, path, l.ok());
  }
}
