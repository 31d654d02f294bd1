// The diagnostics base: how a diagnostic reads, the one "did you mean", the one number
// formatter, and the YAML file reading every loader shares.
#include "engine/diag/diagnostic.hpp"
#include "engine/diag/format.hpp"
#include "engine/diag/suggest.hpp"
#include "engine/diag/yaml_checker.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

namespace occ {
namespace {

namespace fs = std::filesystem;

TEST(Diagnostic, HowItReads) {
  Diagnostic d{"t.yaml", 3, 7, Severity::Warning, "careful", "x"};
  EXPECT_EQ(d.str(), "t.yaml:3:7: warning: careful");
  d.column = 0;
  EXPECT_EQ(d.str(), "t.yaml:3: warning: careful");
  d.line = 0;
  d.severity = Severity::Error;
  EXPECT_EQ(d.str(), "t.yaml: error: careful");
  EXPECT_EQ(placeText("s.yaml", {12, 5}), "s.yaml:12:5");
  EXPECT_EQ(joinDiagnostics({d, {"u.yaml", 1, 2, Severity::Error, "bad", "y"}}),
            "t.yaml: error: careful\nu.yaml:1:2: error: bad");
  EXPECT_TRUE(hasErrors({d}));
  d.severity = Severity::Warning;
  EXPECT_FALSE(hasErrors({d}));
}

TEST(Suggest, OneRuleForEveryLoader) {
  EXPECT_EQ(editDistance("kitchn", "kitchen"), 1);
  EXPECT_EQ(editDistance("titel", "title"), 1);  // a transposition is one edit
  EXPECT_EQ(editDistance("MIN", "min"), 0);      // case does not count
  EXPECT_EQ(nearestWord("positon", {"id", "map", "position"}), "position");
  EXPECT_EQ(nearestWord("zzz", {"id", "map", "position"}), "");
  EXPECT_EQ(nearestWord("id", {"map"}), "");  // short words: one edit at most
  EXPECT_EQ(didYouMean("minn", {"min", "max"}), " (did you mean 'min'?)");
  EXPECT_EQ(didYouMean("chequer", {"solid", "checker", "brick"}), " (did you mean 'checker'?)");
  EXPECT_EQ(didYouMean("zzzzzzzz", {"min", "max"}), "");
}

TEST(Format, OneNumberFormat) {
  EXPECT_EQ(formatNumber(0.5), "0.5");
  EXPECT_EQ(formatNumber(1e7), "1e+07");
  EXPECT_EQ(formatNumber(65504), "65504");
  EXPECT_EQ(formatNumber(-1), "-1");
  EXPECT_EQ(formatNumber(1.0 / 3.0), "0.333333");
  EXPECT_EQ(formatNumber(1.0 / 3.0, 4), "0.3333");
  EXPECT_EQ(formatNumber(130000.0, 4), "1.3e+05");
  EXPECT_EQ(formatNumber(std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_EQ(formatNumber(-std::numeric_limits<double>::infinity()), "-inf");
  EXPECT_EQ(formatFixed(75.0, 1), "75.0");
  EXPECT_EQ(formatFixed(-4.96, 1), "-5.0");
  EXPECT_EQ(formatFixed(1e300, 2).size(), 304u);  // 301 digits, the point, two decimals
}

TEST(YamlChecker, ParseReportsMalformedYamlAtItsPlace) {
  YamlChecker c("f.yaml");
  EXPECT_TRUE(c.parse("a: 1\n"));
  EXPECT_TRUE(c.diags.empty());
  EXPECT_FALSE(c.parse("a: [1, 2\nb: {\n"));
  ASSERT_EQ(c.diags.size(), 1u);
  EXPECT_EQ(c.diags[0].code, "yaml");
  EXPECT_GE(c.diags[0].line, 1);
  EXPECT_EQ(c.diags[0].message.rfind("not valid YAML: ", 0), 0u) << c.diags[0].message;
}

TEST(YamlChecker, UnknownAndDuplicateKeys) {
  YamlChecker c("f.yaml");
  const auto root = c.parse("minn: 1\nmax: 2\nmax: 3\n");
  ASSERT_TRUE(root);
  const auto e = c.entries(*root, {"min", "max"}, "the box");
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].key, "max");
  EXPECT_EQ(joinDiagnostics(c.diags),
            "f.yaml:1:1: error: unknown key 'minn' in the box (did you mean 'min'?)\n"
            "f.yaml:3:1: error: duplicate key 'max' in the box (first at line 2)");
}

TEST(YamlChecker, ReadYamlFile) {
  const fs::path dir = fs::path(OCC_TEST_TMP) / "diag";
  fs::create_directories(dir);
  std::vector<Diagnostic> d;
  const std::string good = (dir / "good.yaml").string(), bin = (dir / "bin.yaml").string();
  std::ofstream(good) << "a: 1\n";
  std::ofstream(bin, std::ios::binary) << std::string("a\0b", 3);
  EXPECT_EQ(readYamlFile(good, "scene", d), std::optional<std::string>("a: 1\n"));
  EXPECT_TRUE(d.empty());
  EXPECT_FALSE(readYamlFile(bin, "scene", d));
  EXPECT_FALSE(readYamlFile(dir.string(), "scene", d));
  EXPECT_FALSE(readYamlFile((dir / "missing.yaml").string(), "scene", d));
  EXPECT_EQ(joinDiagnostics(d),
            bin + ":1:1: error: not a scene (binary data; expected YAML text)\n" + dir.string() +
                ": error: is a directory, expected a scene file\n" +
                (dir / "missing.yaml").string() + ": error: no such file");
}

}  // namespace
}  // namespace occ
