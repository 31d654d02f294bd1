// JSON through yaml-cpp (engine/author/json.hpp): the edge cases real configs have, each checked
// to the byte, and every error one line with its place.
#include "engine/author/json.hpp"

#include <gtest/gtest.h>

namespace occ {
namespace {

std::string bytes(const std::string& s) {
  std::string o;
  for (unsigned char c : s) {
    char b[4];
    std::snprintf(b, sizeof b, "%02x", c);
    o += b;
  }
  return o;
}

std::string errorOf(const std::string& text, JsonWrapper w = JsonWrapper::None) {
  try {
    parseJson(text, "c.json", w);
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    return e.what();
  }
  return "no error";
}

TEST(Json, ByteOrderMarkAndEscapes) {
  const auto d = parseJson(
      "\xEF\xBB\xBF{\"s\": \"caf\\u00e9 \\/ \\\"q\\\" \\\\ \\t\", \"n\": -1.5e2}", "c.json");
  EXPECT_EQ(d->root()["s"].string(), "caf\xc3\xa9 / \"q\" \\ \t");
  EXPECT_EQ(d->root()["n"].number(), -150.0);
  EXPECT_TRUE(d->warnings.empty());
}

TEST(Json, SurrogatePairsBecomeOneCharacterAndColumnsStay) {
  // yaml-cpp alone refuses this ("invalid unicode: 55357").
  const auto d = parseJson("{\"t\": \"a\\ud83d\\ude00b\", \"after\": 7}", "c.json");
  EXPECT_EQ(bytes(d->root()["t"].string()), "61f09f988062");  // a, U+1F600, b
  EXPECT_EQ(d->root()["after"].mark().column, 34);            // where it is in the file
  EXPECT_EQ(d->root()["after"].number(), 7);
  const auto lone = parseJson("{\"t\": \"x\\ud800y\"}", "c.json");
  EXPECT_EQ(bytes(lone->root()["t"].string()), "78efbfbd79");  // x, U+FFFD, y
  ASSERT_EQ(lone->warnings.size(), 1u);
  EXPECT_EQ(lone->warnings[0].str(),
            "c.json:1:9: warning: a lone UTF-16 surrogate (\\ud800) is not a character: replaced "
            "by U+FFFD");
  // An escaped backslash before "u" is not an escape.
  EXPECT_EQ(parseJson("{\"t\": \"\\\\ud83d\"}", "c.json")->root()["t"].string(), "\\ud83d");
}

TEST(Json, DuplicateKeysTakeTheLastValueAsJavaScriptDoes) {
  const auto d = parseJson("{\"a\": 1,\n \"a\": 2}", "c.json");
  EXPECT_EQ(d->root()["a"].number(), 2);
  const auto m = d->root().members();
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].second.number(), 2);
  ASSERT_EQ(d->warnings.size(), 1u);
  EXPECT_EQ(
      d->warnings[0].str(),
      "c.json:2:7: warning: $.a: the key is given twice; the last value counts, as in JavaScript");
}

TEST(Json, PathsTypesAndTheirErrors) {
  const auto d = parseJson(
      "{\"scenes\": {\"my hall\": {\"hotSpots\": [{\"pitch\": \"up\"}, {\"yaw\": 1e400}]}}}",
      "c.json");
  const Json h = d->root()["scenes"]["my hall"]["hotSpots"];
  EXPECT_EQ(h.path(), "$.scenes[\"my hall\"].hotSpots");
  EXPECT_EQ(h.size(), 2u);
  try {
    h[0]["pitch"].number();
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(),
                 "c.json:1:48: error: $.scenes[\"my hall\"].hotSpots[0].pitch: expected a number, "
                 "got the string \"up\"");
  }
  EXPECT_FALSE(h[1]["yaw"].isNumber());  // not finite
  EXPECT_FALSE(h[1]["pitch"].present());
  EXPECT_EQ(h[1]["pitch"].path(), "$.scenes[\"my hall\"].hotSpots[1].pitch");
  EXPECT_TRUE(
      parseJson("{\"b\": true, \"n\": null, \"q\": \"true\"}", "c.json")->root()["b"].boolean());
  const auto t = parseJson("{\"b\": true, \"n\": null, \"q\": \"true\", \"x\": 10}", "c.json");
  EXPECT_TRUE(t->root()["n"].isNull());
  EXPECT_FALSE(t->root()["q"].isBool());    // a string, though it reads "true"
  EXPECT_FALSE(t->root()["x"].isString());  // a number is not a string
}

TEST(Json, EveryBrokenFileIsOneLineWithItsPlace) {
  EXPECT_EQ(errorOf("{\"a\": 1} trailing"), "c.json:1:10: error: text after the JSON value");
  EXPECT_EQ(errorOf(""), "c.json:1:1: error: no JSON value (an empty file?)");
  EXPECT_EQ(errorOf("\n  [1, 2"),
            "c.json:2:8: error: the JSON value is not closed (a '}' or ']' missing)");
  EXPECT_EQ(errorOf("{\"a\": \"open}"), "c.json:1:13: error: a string is not closed");
  EXPECT_EQ(errorOf("nonsense"), "c.json:1:1: error: expected a JSON object");
  EXPECT_NE(errorOf("{\"a\": [1, }").find("c.json:1:"), std::string::npos);
  EXPECT_EQ(errorOf(std::string("{\"a\": \"\0\"}", 10)),
            "c.json:1:8: error: binary data, not JSON text");
}

TEST(Json, MarzipanosVariableIsUnwrappedWithLinesKept) {
  const auto d =
      parseJson("/* licence\n   text */\nvar data = {\n  \"scenes\": [1, 2]\n};\n// end\n",
                "data.js", JsonWrapper::JsVariable);
  EXPECT_EQ(d->root()["scenes"].size(), 2u);
  EXPECT_EQ(d->root()["scenes"].mark().line, 4);
  EXPECT_EQ(d->root()["scenes"].mark().column, 13);
  EXPECT_EQ(parseJson("window.APP_DATA = {\"a\": 1}", "d.js", JsonWrapper::JsVariable)
                ->root()["a"]
                .number(),
            1);
  EXPECT_EQ(errorOf("data = 5;", JsonWrapper::JsVariable),
            "c.json:1:8: error: expected a JSON object");
  EXPECT_EQ(errorOf("function f() {}", JsonWrapper::JsVariable),
            "c.json:1:1: error: expected 'var data = {...};' (a Marzipano data.js)");
  EXPECT_EQ(errorOf("var data = {};\nvar more = 1;", JsonWrapper::JsVariable),
            "c.json:2:1: error: text after the JSON value");
}

}  // namespace
}  // namespace occ
