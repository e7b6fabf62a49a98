#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>

#include "engine/core/params.hpp"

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

namespace {

enum class Shade { Light, Dark, Off };

// A settings struct declared through ParamFields, as the methods declare theirs.
struct ToySettings {
  double length = 1.5;
  int count = 3;
  bool enabled = true;
  Shade shade = Shade::Dark;
  bool exact = false;  ///< the choice {"fast", "exact"}
};

const ParamFields<ToySettings>& toyFields() {
  static const ParamFields<ToySettings> fields =
      ParamFields<ToySettings>()
          .real("fields.length", &ToySettings::length, 0.5, 4.0, "m", "a length")
          .integer("fields.count", &ToySettings::count, 1, 9, "a count")
          .flag("fields.enabled", &ToySettings::enabled, "a switch")
          .choice("fields.shade", &ToySettings::shade, {"light", "dark", "off"}, "an enum")
          .choice("fields.exact", &ToySettings::exact, {"fast", "exact"}, 1, "a two-way choice");
  static std::once_flag once;
  std::call_once(once, [] { ParamTable::instance().add(fields.specs()); });
  return fields;
}

}  // namespace

TEST_CASE("ParamFields: one declaration gives the table entry, its default and its field") {
  const ParamFields<ToySettings>& fields = toyFields();
  const std::vector<ParamSpec> specs = fields.specs();
  REQUIRE(specs.size() == 5);
  CHECK(specs[0].name == "fields.length");
  CHECK(specs[0].kind == ParamKind::Real);
  CHECK(specs[0].default_value == 1.5);  // the struct's initialiser
  CHECK(specs[0].min == 0.5);
  CHECK(specs[0].max == 4.0);
  CHECK(specs[0].units == "m");
  CHECK(specs[1].kind == ParamKind::Int);
  CHECK(specs[1].default_value == 3.0);
  CHECK(specs[2].kind == ParamKind::Bool);
  CHECK(specs[2].default_value == 1.0);
  CHECK(specs[3].kind == ParamKind::Choice);
  CHECK(specs[3].default_value == 1.0);  // Shade::Dark
  CHECK(specs[3].max == 2.0);
  CHECK(specs[4].default_value == 0.0);  // exact = false is "fast"

  const ToySettings def = fields.read(nullptr);
  CHECK(def.length == 1.5);
  CHECK(def.shade == Shade::Dark);

  ParamSet ps = ParamSet::defaults();
  REQUIRE_FALSE(ps.set("fields.length", 3.25));
  REQUIRE_FALSE(ps.set("fields.count", 7));
  REQUIRE_FALSE(ps.setFromString("fields.enabled", "false"));
  REQUIRE_FALSE(ps.setFromString("fields.shade", "off"));
  REQUIRE_FALSE(ps.setFromString("fields.exact", "exact"));
  const ToySettings s = fields.read(&ps);
  CHECK(s.length == 3.25);
  CHECK(s.count == 7);
  CHECK_FALSE(s.enabled);
  CHECK(s.shade == Shade::Off);
  CHECK(s.exact);
  CHECK(fields.values(s) == std::vector<double>{3.25, 7, 0, 2, 1});
  CHECK(fields.values(def) == std::vector<double>{1.5, 3, 1, 1, 0});
}

TEST_CASE("ParamFields: a set without an entry keeps that field's default") {
  const ParamFields<ToySettings>& fields = toyFields();
  const ParamSet empty;  // no values at all (a bare set in a unit test)
  const ToySettings s = fields.read(&empty);
  CHECK(s.length == 1.5);
  CHECK(s.count == 3);
  CHECK(s.enabled);
}

TEST_CASE("world.* and metrics.* fill WorldParams and MetricsParams") {
  registerTestParams();
  ParamSet ps = ParamSet::defaults();
  CHECK(WorldParams::from(ps).neighbour_cell == 5.0);
  CHECK_FALSE(WorldParams::from(ps).remove_at_goal);
  CHECK(MetricsParams::from(ps).collision_depth == 0.01);
  REQUIRE_FALSE(ps.set("world.neighbour_cell", 7.5));
  REQUIRE_FALSE(ps.setFromString("world.remove_at_goal", "true"));
  REQUIRE_FALSE(ps.set("metrics.collision_depth", 0.05));
  REQUIRE_FALSE(ps.set("metrics.kinematic_tolerance", 0.01));
  REQUIRE_FALSE(ps.set("metrics.gridlock_time", 11));
  REQUIRE_FALSE(ps.set("metrics.stall_time", 21));
  REQUIRE_FALSE(ps.set("metrics.stall_progress", 2));
  CHECK(WorldParams::from(ps).neighbour_cell == 7.5);
  CHECK(WorldParams::from(ps).remove_at_goal);
  const MetricsParams m = MetricsParams::from(ps);
  CHECK(m.collision_depth == 0.05);
  CHECK(m.kinematic_tolerance == 0.01);
  CHECK(m.gridlock_time == 11);
  CHECK(m.stall_time == 21);
  CHECK(m.stall_progress == 2);
}
