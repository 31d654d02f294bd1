// The step table (engine/play/steps.hpp): one entry per StepAction alternative, in its order,
// under the names scripts use; every entry's keys are what the loader accepts for that step, and
// anything else is an unknown key with the tours' suggestion.
#include "engine/play/steps.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>
#include <variant>

namespace {

using occ::detail::StepKind;
using occ::detail::stepKinds;

TEST(StepTable, OneEntryPerStepInStepActionsOrder) {
  const auto& kinds = stepKinds();
  ASSERT_EQ(kinds.size(), std::variant_size_v<occ::StepAction>);
  std::set<std::string> names;
  for (std::size_t i = 0; i < kinds.size(); ++i) {
    EXPECT_EQ(kinds[i].index, i) << kinds[i].name;
    EXPECT_TRUE(kinds[i].parse && kinds[i].run) << kinds[i].name;
    EXPECT_TRUE(names.insert(std::string(kinds[i].name)).second) << kinds[i].name;
    EXPECT_EQ(occ::stepNames()[i], kinds[i].name);
    EXPECT_EQ(occ::detail::findStepKind(kinds[i].name), &kinds[i]);
  }
  EXPECT_EQ(occ::detail::findStepKind("lookk"), nullptr);
  // Only a recording does work on each of its frames.
  for (const StepKind& k : kinds) EXPECT_EQ(bool(k.frame), k.name == "record") << k.name;
  EXPECT_EQ(occ::stepNames(),
            (std::vector<std::string>{"look", "zoom", "snapshot", "click", "follow", "wait",
                                      "goto", "record", "expect", "expect_pixel",
                                      "expect_image"}));
}

// For every step whose value is a mapping: a misspelt key of the entry is reported at its place
// with the entry's key as the suggestion, and a value that is not a mapping is reported too.
TEST(StepTable, EachEntrysKeysAreTheOnesTheLoaderAccepts) {
  for (const StepKind& k : stepKinds()) {
    if (k.keys.empty()) continue;
    const std::string key = k.keys.front();
    const std::string typo = key.substr(0, key.size() - 1) + "x" + key.back();  // "yawx"->...
    const std::string name(k.name);
    const auto l = occ::parseScript("occ_script: 1\ntour: t.yaml\nsteps:\n  - " + name + ": {" +
                                        typo + ": 1}\n  - " + name + ": 3\n",
                                    "s.yaml");
    const std::string all = occ::joinDiagnostics(l.diagnostics);
    EXPECT_NE(all.find("s.yaml:4:" + std::to_string(8 + name.size()) +
                       ": error: unknown key '" + typo + "' in steps[0] (" + name +
                       ") (did you mean '" + key + "'?)"),
              std::string::npos)
        << all;
    EXPECT_NE(all.find("s.yaml:5:" + std::to_string(7 + name.size()) + ": error: steps[1] (" +
                       name + "): expected a mapping, got '3'"),
              std::string::npos)
        << all;
    EXPECT_TRUE(l.script.steps.empty()) << name;
  }
}

}  // namespace
