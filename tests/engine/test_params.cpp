#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>

#include "engine/params.hpp"

using namespace arvo;

namespace {

// Test-only entries, one of each kind, registered once per process.
void registerTestParams() {
  static std::once_flag once;
  std::call_once(once, [] {
    registerEngineParams();
    ParamTable::instance().add({
        {"test.real", ParamKind::Real, 1.0, 0.0, 10.0, "m", "a real test value", {}},
        {"test.count", ParamKind::Int, 2.0, 1.0, 5.0, "1", "an integer test value", {}},
        {"test.flag", ParamKind::Bool, 0.0, 0.0, 1.0, "", "a boolean test value", {}},
        {"test.mode", ParamKind::Choice, 1.0, 0.0, 0.0, "", "a choice test value",
         {"fast", "exact", "off"}},
    });
  });
}

bool contains(const std::optional<std::string>& msg, const std::string& part) {
  return msg && msg->find(part) != std::string::npos;
}

}  // namespace

TEST_CASE("engine parameters are registered once with their documented defaults") {
  registerEngineParams();
  registerEngineParams();  // idempotent
  const ParamTable& t = ParamTable::instance();
  int count = 0;
  for (const ParamSpec& s : t.all()) count += s.name == "metrics.collision_depth" ? 1 : 0;
  CHECK(count == 1);
  const ParamSpec* depth = t.find("metrics.collision_depth");
  REQUIRE(depth);
  CHECK(depth->units == "m");
  CHECK(!depth->doc.empty());
  const ParamSet p = ParamSet::defaults();
  CHECK(p.get("metrics.collision_depth") == doctest::Approx(0.01));
  CHECK(p.get("metrics.kinematic_tolerance") == doctest::Approx(1e-6));
  CHECK(p.get("metrics.gridlock_time") == doctest::Approx(10.0));
  CHECK(p.get("world.neighbour_cell") > 0.0);
  CHECK(t.find("world.no_such_thing") == nullptr);
}

TEST_CASE("ParamSet::set checks the range and names parameter, value and range") {
  registerTestParams();
  ParamSet p = ParamSet::defaults();
  CHECK(p.get("test.real") == 1.0);
  CHECK_FALSE(p.set("test.real", 2.5));
  CHECK(p.get("test.real") == 2.5);
  CHECK_FALSE(p.set("test.real", 0.0));   // inclusive bounds
  CHECK_FALSE(p.set("test.real", 10.0));

  const auto err = p.set("test.real", 12.0);
  REQUIRE(err);
  CHECK(contains(err, "test.real"));
  CHECK(contains(err, "12"));
  CHECK(contains(err, "[0, 10]"));
  CHECK(contains(err, "m"));
  CHECK(p.get("test.real") == 10.0);  // unchanged by the failed set

  CHECK(contains(p.set("test.real", -0.001), "out of range"));
}

TEST_CASE("ParamSet::set rejects NaN and infinities") {
  registerTestParams();
  ParamSet p = ParamSet::defaults();
  CHECK(contains(p.set("test.real", std::nan("")), "not finite"));
  CHECK(contains(p.set("test.real", std::numeric_limits<double>::infinity()), "not finite"));
  CHECK(contains(p.set("test.count", -std::numeric_limits<double>::infinity()), "test.count"));
  CHECK(p.get("test.real") == 1.0);
  CHECK(p.get("test.count") == 2.0);
}

TEST_CASE("ParamSet::set checks the kind") {
  registerTestParams();
  ParamSet p = ParamSet::defaults();
  CHECK(contains(p.set("test.count", 2.5), "not an integer"));
  CHECK_FALSE(p.set("test.count", 4.0));
  CHECK(p.getInt("test.count") == 4);
  CHECK(contains(p.set("test.count", 6.0), "[1, 5]"));

  CHECK(contains(p.set("test.flag", 0.5), "boolean"));
  CHECK_FALSE(p.set("test.flag", 1.0));
  CHECK(p.getBool("test.flag"));

  CHECK(contains(p.set("test.mode", 3.0), "fast, exact, off"));
  CHECK(contains(p.set("test.mode", 0.5), "test.mode"));
  CHECK_FALSE(p.set("test.mode", 2.0));
  CHECK(p.getChoice("test.mode") == "off");
}

TEST_CASE("ParamSet::setFromString parses each kind") {
  registerTestParams();
  ParamSet p = ParamSet::defaults();
  CHECK_FALSE(p.setFromString("test.real", "0.5"));
  CHECK(p.get("test.real") == 0.5);
  CHECK_FALSE(p.setFromString("test.real", "+3"));
  CHECK(p.get("test.real") == 3.0);
  CHECK_FALSE(p.setFromString("test.real", "1e-1"));
  CHECK(p.get("test.real") == 0.1);
  CHECK(contains(p.setFromString("test.real", "abc"), "not a number"));
  CHECK(contains(p.setFromString("test.real", "0.5m"), "not a number"));
  CHECK(contains(p.setFromString("test.real", ""), "not a number"));
  CHECK(contains(p.setFromString("test.real", "nan"), "not finite"));
  CHECK(contains(p.setFromString("test.real", "inf"), "not finite"));
  CHECK(contains(p.setFromString("test.real", "11"), "out of range"));
  CHECK(p.get("test.real") == 0.1);

  CHECK_FALSE(p.setFromString("test.count", "5"));
  CHECK(p.getInt("test.count") == 5);
  CHECK(contains(p.setFromString("test.count", "1.5"), "integer"));

  CHECK_FALSE(p.setFromString("test.flag", "true"));
  CHECK(p.getBool("test.flag"));
  CHECK_FALSE(p.setFromString("test.flag", "0"));
  CHECK_FALSE(p.getBool("test.flag"));
  CHECK_FALSE(p.setFromString("test.flag", "1"));
  CHECK(p.getBool("test.flag"));
  CHECK_FALSE(p.setFromString("test.flag", "false"));
  CHECK_FALSE(p.getBool("test.flag"));
  CHECK(contains(p.setFromString("test.flag", "yes"), "true, false, 1 or 0"));

  CHECK_FALSE(p.setFromString("test.mode", "fast"));
  CHECK(p.getChoice("test.mode") == "fast");
  const auto err = p.setFromString("test.mode", "slow");
  CHECK(contains(err, "'slow'"));
  CHECK(contains(err, "fast, exact, off"));
}

TEST_CASE("unknown parameter names get the nearest registered name") {
  registerTestParams();
  ParamSet p = ParamSet::defaults();
  const auto err = p.set("metrics.colision_depth", 0.1);
  CHECK(contains(err, "unknown parameter 'metrics.colision_depth'"));
  CHECK(contains(err, "did you mean 'metrics.collision_depth'"));
  CHECK(contains(p.setFromString("test.rael", "1"), "did you mean 'test.real'"));
  // No suggestion for a name that is nothing like any entry.
  const auto far = p.set("completely.different", 1.0);
  CHECK(contains(far, "list-params"));
  CHECK_FALSE(contains(far, "did you mean"));
  CHECK(ParamTable::instance().nearest("world.neighbor_cell") == "world.neighbour_cell");
  CHECK(ParamTable::instance().nearest("test.real") == "test.real");
  CHECK_THROWS_AS(p.get("no.such.param"), std::out_of_range);
}

TEST_CASE("toString renders values that setFromString reads back exactly") {
  registerTestParams();
  ParamSet p = ParamSet::defaults();
  REQUIRE_FALSE(p.set("test.real", 0.1));
  REQUIRE_FALSE(p.set("test.flag", 1.0));
  REQUIRE_FALSE(p.set("test.mode", 2.0));
  CHECK(p.toString("test.real") == "0.1");
  CHECK(p.toString("test.count") == "2");
  CHECK(p.toString("test.flag") == "true");
  CHECK(p.toString("test.mode") == "off");
  CHECK(p.toString("metrics.kinematic_tolerance") == "1e-06");
  REQUIRE_FALSE(p.set("test.real", 1.0 / 3.0));
  for (const ParamSpec& s : ParamTable::instance().all()) {
    ParamSet q = ParamSet::defaults();
    CHECK_MESSAGE(!q.setFromString(s.name, p.toString(s.name)), s.name);
    CHECK_MESSAGE(q.get(s.name) == p.get(s.name), s.name);
  }
}

TEST_CASE("ParamTable::add rejects duplicates and defaults outside the range") {
  registerTestParams();
  ParamTable& t = ParamTable::instance();
  CHECK_THROWS_AS(t.add({{"test.real", ParamKind::Real, 1, 0, 2, "m", "dup", {}}}), std::logic_error);
  CHECK_THROWS_AS(t.add({{"test.bad_default", ParamKind::Real, 3, 0, 2, "m", "x", {}}}),
                  std::logic_error);
  CHECK_THROWS_AS(t.add({{"test.bad_choice", ParamKind::Choice, 2, 0, 0, "", "x", {"a", "b"}}}),
                  std::logic_error);
  CHECK(t.find("test.bad_default") == nullptr);
  CHECK(t.find("test.bad_choice") == nullptr);
}

TEST_CASE("ParamSet equality follows values") {
  registerTestParams();
  ParamSet a = ParamSet::defaults(), b = ParamSet::defaults();
  CHECK(a == b);
  REQUIRE_FALSE(a.set("test.real", 4.0));
  CHECK_FALSE(a == b);
  REQUIRE_FALSE(b.setFromString("test.real", "4"));
  CHECK(a == b);
}
