// The benchmark suite's core: seed ranges, variants, the plan, free-flow times, aggregation.
#include <doctest/doctest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "engine/core/scene.hpp"
#include "engine/eval/suite.hpp"

using namespace arvo;
using namespace arvo::suite;

namespace {

std::string errorOf(const std::string& seeds) {
  try {
    parseSeedRanges(seeds);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

RowOutcome makeRow(long row, const std::string& family, const std::string& label, std::int64_t agents,
                   std::int64_t at_goal) {
  RowOutcome r;
  r.row = row;
  r.family = family;
  r.label = label;
  r.ok = true;
  r.agents = agents;
  r.at_goal = at_goal;
  return r;
}

}  // namespace

TEST_CASE("suite: seed ranges parse in the order given") {
  CHECK(parseSeedRanges("1-3,7") == std::vector<std::uint64_t>{1, 2, 3, 7});
  CHECK(parseSeedRanges(" 1000 - 1002 , 5") == std::vector<std::uint64_t>{1000, 1001, 1002, 5});
  CHECK(parseSeedRanges("42") == std::vector<std::uint64_t>{42});
  CHECK(parseSeedRanges("9-9") == std::vector<std::uint64_t>{9});
}

TEST_CASE("suite: malformed seed ranges are refused with the reason") {
  CHECK(errorOf("").find("empty seed list") != std::string::npos);
  CHECK(errorOf("a").find("'a' is not a seed") != std::string::npos);
  CHECK(errorOf("1-x").find("'1-x' is not a seed") != std::string::npos);
  CHECK(errorOf("5-3").find("runs backwards") != std::string::npos);
  CHECK(errorOf("0-4").find("seeds start at 1") != std::string::npos);
  CHECK(errorOf("1-3,2").find("seed 2 appears twice") != std::string::npos);
  CHECK(errorOf("1,,2").find("empty entry") != std::string::npos);
  CHECK(errorOf("-5").find("is not a seed") != std::string::npos);
  CHECK(errorOf("1-").find("is not a seed") != std::string::npos);
  CHECK(errorOf("1--3").find("is not a seed") != std::string::npos);
  CHECK(errorOf("1-200000").find("more than 100000 seeds") != std::string::npos);
  CHECK(errorOf("99999999999999999999").find("is not a seed") != std::string::npos);
}

TEST_CASE("suite: seed lists print as compact ranges and have a policy") {
  CHECK(formatSeedRanges({7, 3, 1, 2}) == "1-3,7");
  CHECK(formatSeedRanges({1000, 1001, 1002}) == "1000-1002");
  CHECK(formatSeedRanges({}) == "");
  CHECK(seedPolicy({1, 999}) == SeedPolicy::Development);
  CHECK(seedPolicy({1000, 5000}) == SeedPolicy::Reporting);
  CHECK(seedPolicy({999, 1000}) == SeedPolicy::Mixed);
  CHECK(seedPolicy({}) == SeedPolicy::None);
  CHECK(std::string(seedPolicyName(SeedPolicy::Mixed)) == "mixed");
}

TEST_CASE("suite: a variant is a label, a method and overrides") {
  const Variant v = parseVariant("no-roadmap=autorvo,autorvo.roadmap=false,autorvo.kappa=2.5");
  CHECK(v.label == "no-roadmap");
  CHECK(v.method == "autorvo");
  CHECK(v.sets == std::vector<std::string>{"autorvo.roadmap=false", "autorvo.kappa=2.5"});
  CHECK(parseVariant("orca=orca").sets.empty());
  for (const char* bad : {"autorvo", "=autorvo", "a b=autorvo", "x=", "x=autorvo,kappa", "x=autorvo,=1"})
    CHECK_THROWS_AS(parseVariant(bad), std::invalid_argument);
}

TEST_CASE("suite: the plan is family x seed x variant, variants fastest") {
  PlanRequest req;
  req.families = {"open-square", "corridor"};
  req.seeds = {1, 2};
  req.variants = {{"autorvo", "autorvo", {}}, {"cnd", "cnd", {}}, {"no-x", "autorvo", {"a.b=1"}}};
  const std::vector<PlanRow> plan = buildPlan(req);
  REQUIRE(plan.size() == 12);
  for (std::size_t i = 0; i < plan.size(); ++i) CHECK(plan[i].row == static_cast<long>(i));
  CHECK(plan[0].family == "open-square");
  CHECK(plan[0].seed == 1);
  CHECK(plan[0].label == "autorvo");
  CHECK(plan[2].label == "no-x");
  CHECK(plan[2].method == "autorvo");
  CHECK(plan[2].sets == std::vector<std::string>{"a.b=1"});
  CHECK(plan[3].seed == 2);
  CHECK(plan[6].family == "corridor");
  CHECK(plan[11].seed == 2);
  CHECK(plan[11].label == "no-x");

  // Scene files after the families; without seeds each file runs at its own (seed 0).
  PlanRequest files;
  files.scene_files = {"a.json", "b.json"};
  files.variants = {{"orca", "orca", {}}};
  const std::vector<PlanRow> fp = buildPlan(files);
  REQUIRE(fp.size() == 2);
  CHECK(fp[1].family == kFilesFamily);
  CHECK(fp[1].scene == "b.json");
  CHECK(fp[1].seed == 0);
  files.seeds = {4, 5, 6};
  CHECK(buildPlan(files).size() == 6);

  PlanRequest dup = req;
  dup.variants.push_back({"cnd", "orca", {}});
  CHECK_THROWS_AS(buildPlan(dup), std::invalid_argument);
  PlanRequest twice = req;
  twice.families.push_back("corridor");
  CHECK_THROWS_AS(buildPlan(twice), std::invalid_argument);
  PlanRequest no_seeds = req;
  no_seeds.seeds.clear();
  CHECK_THROWS_AS(buildPlan(no_seeds), std::invalid_argument);
  PlanRequest nothing;
  nothing.variants = req.variants;
  CHECK_THROWS_AS(buildPlan(nothing), std::invalid_argument);
}

TEST_CASE("suite: free-flow time accelerates at a_max, then cruises") {
  // 1.25 m/s from rest at 2 m/s^2: 0.625 s and 0.390625 m to reach speed.
  CHECK(freeFlowTime(10.0, 0.0, 1.25, 2.0) == doctest::Approx(0.625 + (10.0 - 0.390625) / 1.25));
  // Too short to reach speed: d = a t^2 / 2.
  CHECK(freeFlowTime(0.25, 0.0, 1.25, 2.0) == doctest::Approx(0.5));
  // Already at (or above) the speed: distance / speed.
  CHECK(freeFlowTime(10.0, 1.25, 1.25, 2.0) == doctest::Approx(8.0));
  CHECK(freeFlowTime(10.0, 2.5, 1.25, 2.0) == doctest::Approx(4.0));
  CHECK(freeFlowTime(-1.0, 0.0, 1.25, 2.0) == 0.0);
}

TEST_CASE("suite: free-flow paths go round the obstacles with the agent's half width") {
  Scene scene;
  scene.types = builtinTypes();
  AgentDef walker;
  walker.id = 0;
  walker.type = "pedestrian";  // width 0.5, v_max 2.5, a_max 2
  walker.position = {-5, 0};
  walker.goal = {5, 0};
  walker.goal_tolerance = 1.0;
  scene.agents.push_back(walker);
  AgentDef car = walker;
  car.id = 1;
  car.type = "car";
  car.preferred_speed = 4.0;
  car.speed = 4.0;
  scene.agents.push_back(car);

  std::vector<FreeFlow> open = freeFlowTimes(scene);
  REQUIRE(open.size() == 2);
  CHECK(open[0].path_m == doctest::Approx(10.0));
  CHECK(open[0].speed_mps == doctest::Approx(1.25));  // 0.5 x v_max
  CHECK(open[0].time_s == doctest::Approx(freeFlowTime(9.0, 0.0, 1.25, 2.0)));
  CHECK(open[1].speed_mps == doctest::Approx(4.0));  // its preferred speed
  CHECK(open[1].time_s == doctest::Approx(9.0 / 4.0));

  // A 1 m x 10 m wall across the way: round its ends at the corners offset by the clearance
  // along the miter (0.25 x (1, 1) for the walker).
  scene.obstacles.push_back(Polygon{{{-0.5, -5}, {0.5, -5}, {0.5, 5}, {-0.5, 5}}});
  std::vector<FreeFlow> round = freeFlowTimes(scene);
  const double leg = std::hypot(4.25, 5.25);
  CHECK(round[0].path_m == doctest::Approx(2.0 * leg + 1.5).epsilon(1e-6));
  CHECK(round[0].time_s == doctest::Approx(freeFlowTime(2.0 * leg + 0.5, 0.0, 1.25, 2.0)));
  // The car is wider (1.8 m): its corners are 0.9 m out, so its path is longer.
  CHECK(round[1].path_m == doctest::Approx(2.0 * std::hypot(3.6, 5.9) + 2.8).epsilon(1e-6));

  // Ids as the world assigns them: the scene's, else the next after the largest so far.
  AgentDef third = walker;
  third.id = -1;
  scene.agents.push_back(third);
  scene.agents[0].id = 5;
  scene.agents[1].id = -1;
  const std::vector<FreeFlow> ids = freeFlowTimes(scene);
  World world = makeWorld(scene);
  std::vector<AgentId> world_ids;
  for (const Agent& a : world.agents()) world_ids.push_back(a.id);
  CHECK(ids[0].id == 5);
  CHECK(ids[1].id == 6);
  CHECK(ids[2].id == 7);
  CHECK(world_ids == std::vector<AgentId>{5, 6, 7});

  scene.agents[0].type = "hovercraft";
  CHECK_THROWS_AS(freeFlowTimes(scene), std::invalid_argument);
}

TEST_CASE("suite: spread uses linearly interpolated percentiles") {
  const Spread s = spread({4, 1, 3, 2, NAN});
  CHECK(s.n == 4);
  CHECK(s.min == 1);
  CHECK(s.max == 4);
  CHECK(s.median == doctest::Approx(2.5));
  CHECK(s.p25 == doctest::Approx(1.75));
  CHECK(s.p75 == doctest::Approx(3.25));
  CHECK(s.p90 == doctest::Approx(3.7));
  CHECK(s.mean == doctest::Approx(2.5));
  const Spread e = spread({});
  CHECK(e.n == 0);
  CHECK(std::isnan(e.median));
}

TEST_CASE("suite: aggregation of hand-made rows") {
  std::vector<RowOutcome> rows;
  RowOutcome a = makeRow(0, "square", "autorvo", 10, 10);
  a.agent_outcomes = {{10.0, 12.0}, {20.0, 30.0}};  // efficiency 42 / 30 = 1.4
  a.decisions = 1000;
  a.cpu_s = 2.0;
  rows.push_back(a);
  RowOutcome b = makeRow(1, "square", "autorvo", 20, 18);  // 90 %: below 95
  b.collision_pairs = 2;
  b.stalled = 1;
  b.agent_outcomes = {{10.0, 10.0}, {5.0, -1.0}, {0.0, 0.0}};  // 1.0; never-arrived and zero ignored
  b.decisions = 3000;
  b.cpu_s = 2.0;
  rows.push_back(b);
  RowOutcome c = makeRow(2, "square", "autorvo", 5, 0);
  c.ok = false;  // failed: counted, left out
  rows.push_back(c);
  RowOutcome d = makeRow(3, "street", "autorvo", 4, 4);
  d.has_obstacles = true;
  d.obstacle_collisions = 1;
  d.kinematic_violations = 7;
  d.agent_outcomes = {{10.0, 20.0}};  // 2.0
  rows.push_back(d);
  rows.push_back(makeRow(4, "square", "orca", 10, 5));

  const std::vector<GroupStats> g = aggregate(rows, {"square", "street"}, {"autorvo", "orca"});
  // 2 families x 2 labels, all x 2, obstacle-free x 2, with obstacles x 2.
  REQUIRE(g.size() == 10);
  const GroupStats& sq = g[0];
  CHECK(sq.group == "square");
  CHECK(sq.label == "autorvo");
  CHECK(sq.scenes == 2);
  CHECK(sq.failed == 1);
  CHECK(sq.agents == 30);
  CHECK(sq.at_goal == 28);
  CHECK(sq.at_goal_pct == doctest::Approx(100.0 * 28 / 30));
  CHECK(sq.scenes_95 == 1);
  CHECK(sq.scenes_95_pct == doctest::Approx(50.0));
  CHECK(sq.scene_at_goal_pct.median == doctest::Approx(95.0));
  CHECK(sq.collision_pairs == 2);
  CHECK(sq.stalled == 1);
  CHECK(sq.scenes_with_contact == 1);
  CHECK(sq.not_arrived == 2);
  CHECK(sq.scene_efficiency.n == 2);
  CHECK(sq.scene_efficiency.median == doctest::Approx(1.2));
  CHECK(sq.agent_efficiency.n == 3);  // 1.2, 1.5, 1.0
  CHECK(sq.agent_efficiency.median == doctest::Approx(1.2));
  CHECK(sq.decisions_per_cpu_s == doctest::Approx(1000.0));
  CHECK(g[1].label == "orca");
  CHECK(g[1].at_goal_pct == doctest::Approx(50.0));
  CHECK(g[2].group == "street");
  CHECK(g[2].obstacle_collisions == 1);
  CHECK(g[2].kinematic_violations == 7);
  CHECK(g[2].scenes_with_contact == 1);
  CHECK(g[3].scenes == 0);
  CHECK(std::isnan(g[3].at_goal_pct));
  const GroupStats& all = g[4];
  CHECK(all.group == "all");
  CHECK(all.scenes == 3);
  CHECK(all.agents == 34);
  CHECK(all.at_goal == 32);
  CHECK(all.scene_efficiency.median == doctest::Approx(1.4));
  CHECK(g[6].group == "obstacle-free");
  CHECK(g[6].scenes == 2);
  CHECK(g[8].group == "with obstacles");
  CHECK(g[8].scenes == 1);

  std::vector<const RowOutcome*> ptrs;
  for (const RowOutcome& r : rows) ptrs.push_back(&r);
  const std::vector<const RowOutcome*> worst = worstRows(ptrs, 10);
  REQUIRE(worst.size() == 4);
  CHECK(worst[0]->row == 2);  // failed first
  CHECK(worst[1]->row == 4);  // 50 %
  CHECK(worst[2]->row == 1);  // 90 %
  CHECK(worst[3]->row == 3);  // 100 % with an obstacle hit
  CHECK(worstRows(ptrs, 2).size() == 2);
}
