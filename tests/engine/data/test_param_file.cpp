// Parameter files (--params FILE): values, notes, and every error with file and JSON pointer.
#include <doctest/doctest.h>

#include <string>

#include "autorvo/registry.hpp"
#include "engine/data/param_file.hpp"

using namespace arvo;

namespace {

std::string allMessages(const InputErrors& e) {
  std::string s;
  for (const InputError& x : e.errors()) s += x.format() + "\n";
  return s;
}

}  // namespace

TEST_CASE("param file: every kind is applied and notes are ignored") {
  registerAll();
  ParamSet p = ParamSet::defaults();
  applyParamJson(R"({"$comment": "tuned", "autorvo.a": 2.5, "autorvo.k_max": 7,
                     "autorvo.normalize": false, "autorvo.free_distance": "heading"})",
                 "p.json", p);
  CHECK(p.get("autorvo.a") == 2.5);
  CHECK(p.getInt("autorvo.k_max") == 7);
  CHECK_FALSE(p.getBool("autorvo.normalize"));
  CHECK(p.getChoice("autorvo.free_distance") == "heading");
  CHECK(p.get("autorvo.b") == ParamSet::defaults().get("autorvo.b"));
}

TEST_CASE("param file: unknown keys, wrong kinds and out-of-range values name file and pointer") {
  registerAll();
  ParamSet p = ParamSet::defaults();
  const ParamSet before = p;
  try {
    applyParamJson(R"({"autorvo.aa": 1, "autorvo.b": 1000, "autorvo.normalize": 1,
                       "autorvo.k_max": 2.5, "autorvo.free_distance": "diagonal", "autorvo.c": "x"})",
                   "bad.json", p);
    FAIL("expected InputErrors");
  } catch (const InputErrors& e) {
    const std::string m = allMessages(e);
    CHECK(e.errors().size() == 6);
    CHECK(m.find("bad.json") != std::string::npos);
    CHECK(m.find("/autorvo.aa") != std::string::npos);
    CHECK(m.find("did you mean 'autorvo.a'") != std::string::npos);
    CHECK(m.find("/autorvo.b") != std::string::npos);
    CHECK(m.find("/autorvo.normalize") != std::string::npos);
    CHECK(m.find("whole number") != std::string::npos);
    CHECK(m.find("/autorvo.free_distance") != std::string::npos);
    CHECK(m.find("expected a number") != std::string::npos);
  }
  CHECK(p == before);  // nothing applied when any value is bad
}

TEST_CASE("param file: syntax errors carry a line and a non-object is refused") {
  registerAll();
  ParamSet p = ParamSet::defaults();
  try {
    applyParamJson("{\n  \"autorvo.a\": 1,\n  oops\n}", "syntax.json", p);
    FAIL("expected InputErrors");
  } catch (const InputErrors& e) {
    REQUIRE(e.errors().size() == 1);
    CHECK(e.errors()[0].line == 3);
  }
  CHECK_THROWS_AS(applyParamJson("[1, 2]", "list.json", p), InputErrors);
  CHECK_THROWS_AS(applyParamFile("/nonexistent/params.json", p), InputErrors);
}

TEST_CASE("param file: paramFileJson reads back to the same values") {
  registerAll();
  ParamSet p = ParamSet::defaults();
  p.set("autorvo.a", 0.123456789);
  p.set("autorvo.e", 3.0);
  p.setFromString("autorvo.free_distance", "heading");
  const std::string text = paramFileJson(p, {"autorvo.a", "autorvo.e", "autorvo.free_distance"}, "note");
  CHECK(text.find("$comment") != std::string::npos);
  ParamSet q = ParamSet::defaults();
  applyParamJson(text, "round.json", q);
  CHECK(q.get("autorvo.a") == p.get("autorvo.a"));
  CHECK(q.get("autorvo.e") == 3.0);
  CHECK(q.getChoice("autorvo.free_distance") == "heading");
  ParamSet all = ParamSet::defaults();
  applyParamJson(paramFileJson(p), "all.json", all);
  CHECK(all == p);
}
