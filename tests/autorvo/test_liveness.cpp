#include <doctest/doctest.h>

#include "ensure_params.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "autorvo/autorvo.hpp"
#include "autorvo/liveness.hpp"
#include "autorvo/registry.hpp"
#include "engine/core/geometry.hpp"
#include "engine/core/scene.hpp"

using namespace arvo;
using namespace arvo::autorvo;

namespace {

using arvo::test::ensureParams;

ParamSet paramsWith(bool live) {
  ensureParams();
  ParamSet p = ParamSet::defaults();
  REQUIRE_FALSE(p.set("autorvo.liveness", live ? 1.0 : 0.0));
  return p;
}

struct Outcome {
  int at_goal = 0;
  double seconds = 0.0;  // until every agent was at its goal, or the limit
  double min_sep = std::numeric_limits<double>::infinity();
  double min_obstacle = std::numeric_limits<double>::infinity();
};

Outcome runUntilAllAtGoal(World& w, const std::vector<Polygon>& walls, double limit_s) {
  Outcome o;
  const int steps = static_cast<int>(limit_s * 30.0);
  int k = 0;
  for (; k < steps; ++k) {
    w.step();
    const auto& shapes = w.shapes();
    for (std::size_t i = 0; i < shapes.size(); ++i) {
      for (std::size_t j = i + 1; j < shapes.size(); ++j)
        o.min_sep = std::min(o.min_sep, shapeSeparation(shapes[i], shapes[j]));
      for (const Polygon& wall : walls)
        o.min_obstacle = std::min(o.min_obstacle, shapePolygonSignedDistance(shapes[i], wall));
    }
    if (std::all_of(w.agents().begin(), w.agents().end(),
                    [](const Agent& a) { return a.reached_goal; }))
      break;
  }
  for (const Agent& a : w.agents()) o.at_goal += a.reached_goal ? 1 : 0;
  o.seconds = (k + 1) / 30.0;
  return o;
}

Polygon box(double x0, double y0, double x1, double y1) {
  Polygon p;
  p.vertices = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  return p;
}

}  // namespace

TEST_CASE("progress clock: reset by half a metre of route progress, never by making way") {
  AgentMemory m;
  liveness::Clock c = liveness::advanceClock(m, 20.0, 0.1, false);
  CHECK(c.best_route == 20.0);
  CHECK(c.since_progress == 0.0);
  m.best_route = 20.0;
  m.since_progress = 2.0;
  c = liveness::advanceClock(m, 19.7, 0.1, false);  // 0.3 m: not yet progress
  CHECK(c.best_route == 20.0);
  CHECK(c.since_progress == doctest::Approx(2.1));
  c = liveness::advanceClock(m, 25.0, 0.1, false);  // backed away: the best stays
  CHECK(c.best_route == 20.0);
  CHECK(c.since_progress == doctest::Approx(2.1));
  c = liveness::advanceClock(m, 19.4, 0.1, false);
  CHECK(c.best_route == 19.4);
  CHECK(c.since_progress == 0.0);
  c = liveness::advanceClock(m, 25.0, 0.1, true);  // at the goal: never stuck
  CHECK(c.since_progress == 0.0);
  m.since_progress = 3.0;
  CHECK(liveness::isStuck(m, 3.0));
  CHECK_FALSE(liveness::isStuck(m, 3.1));
}

TEST_CASE("rank: travelling over parked, paid-up yielders over the rest, then the lower id") {
  AgentMemory a, b;
  CHECK(liveness::outranks(a, 1, false, b, 2, false, 15.0));
  CHECK_FALSE(liveness::outranks(b, 2, false, a, 1, false, 15.0));
  CHECK(liveness::outranks(b, 2, false, a, 1, true, 15.0));  // 1 is parked at its goal
  b.yielded = 15.0;                                          // 2 has made way long enough
  CHECK(liveness::outranks(b, 2, false, a, 1, false, 15.0));
  CHECK_FALSE(liveness::outranks(a, 1, false, b, 2, false, 15.0));
  a.yielded = 20.0;  // both paid: the id decides again
  CHECK(liveness::outranks(a, 1, false, b, 2, false, 15.0));
}

TEST_CASE("memory travels whole: store and load give the same liveness state") {
  AgentMemory m;
  m.turning_round = true;
  m.best_route = 12.5;
  m.since_progress = 4.2;
  m.waits_for = 17;
  m.makes_way_for = 3;
  m.yielded = 2.5;
  m.boxed_in = true;
  double buf[AgentMemory::kDoubles];
  m.store(buf);
  const AgentMemory r = AgentMemory::load(buf);
  CHECK(r.turning_round);
  CHECK(r.best_route == m.best_route);
  CHECK(r.since_progress == m.since_progress);
  CHECK(r.waits_for == 17);
  CHECK(r.makes_way_for == 3);
  CHECK(r.yielded == m.yielded);
  CHECK(r.boxed_in);
  AgentMemory{}.store(buf);
  CHECK(std::isinf(AgentMemory::load(buf).best_route));
  CHECK(AgentMemory::load(buf).waits_for == -1);
}

TEST_CASE("a knot of six cars in an empty square loosens with liveness") {
  // Six cars on a 9 m circle, each heading for the point opposite: they meet in the middle and,
  // each waiting for the others, knot (the open-square standoff of issue 20).
  int arrived[2] = {0, 0};
  for (const bool live : {true, false}) {
    WorldConfig cfg;
    cfg.bounds_min = {-40, -40};
    cfg.bounds_max = {40, 40};
    World w(cfg, builtinTypes(), paramsWith(live));
    w.setMethod(makeAutoRvo());
    for (int k = 0; k < 6; ++k) {
      const double ang = 2.0 * kPi * k / 6.0;
      AgentDef a;
      a.type = "car";
      a.position = {9.0 * std::cos(ang), 9.0 * std::sin(ang)};
      a.heading = ang + kPi;
      a.goal = {-18.0 * std::cos(ang), -18.0 * std::sin(ang)};
      a.goal_tolerance = 1.5;
      w.addAgent(a);
    }
    const Outcome o = runUntilAllAtGoal(w, {}, 90.0);
    MESSAGE("liveness " << live << ": " << o.at_goal << "/6 at goal after " << o.seconds
                        << " s, min separation " << o.min_sep << " m");
    CHECK(o.min_sep > 0.0);
    arrived[live ? 0 : 1] = o.at_goal;
  }
  CHECK(arrived[0] == 6);
  CHECK(arrived[1] <= arrived[0]);
}

TEST_CASE("four cars meeting in the middle of a symmetric square all get through") {
  WorldConfig cfg;
  cfg.bounds_min = {-40, -40};
  cfg.bounds_max = {40, 40};
  World w(cfg, builtinTypes(), paramsWith(true));
  w.setMethod(makeAutoRvo());
  for (int k = 0; k < 4; ++k) {
    const double ang = 0.5 * kPi * k;
    AgentDef a;
    a.type = "car";
    a.position = {8.0 * std::cos(ang), 8.0 * std::sin(ang)};
    a.heading = ang + kPi;
    a.goal = {-20.0 * std::cos(ang), -20.0 * std::sin(ang)};
    a.goal_tolerance = 1.5;
    w.addAgent(a);
  }
  const Outcome o = runUntilAllAtGoal(w, {}, 90.0);
  MESSAGE(o.at_goal << "/4 at goal after " << o.seconds << " s");
  CHECK(o.min_sep > 0.0);
  CHECK(o.at_goal == 4);
}

TEST_CASE("a car parked at its goal in a one-lane street makes way for the one behind it") {
  // A 4 m street: a car parked on its goal blocks it. Without liveness the other never passes;
  // with it the parked car is asked to make way, drives on out of the street's end and aside,
  // lets the other through and comes back.
  int arrived[2] = {0, 0};
  for (const bool live : {true, false}) {
    WorldConfig cfg;
    cfg.bounds_min = {-40, -30};
    cfg.bounds_max = {40, 30};
    World w(cfg, builtinTypes(), paramsWith(live));
    const std::vector<Polygon> walls = {box(-30, 2.0, 8, 3.0), box(-30, -3.0, 8, -2.0)};
    for (const Polygon& wall : walls) w.addObstacle(wall);
    w.setMethod(makeAutoRvo());
    AgentDef parked, mover;
    parked.type = "car";
    parked.position = {0.0, 0.0};
    parked.goal = {0.0, 0.0};
    parked.goal_tolerance = 1.5;
    mover.type = "car";
    mover.position = {-20.0, 0.0};
    mover.goal = {22.0, 0.0};
    mover.goal_tolerance = 1.5;
    w.addAgent(parked);
    w.addAgent(mover);
    Outcome o;
    bool mover_arrived = false;
    for (int k = 0; k < 30 * 120 && !mover_arrived; ++k) {
      w.step();
      o.min_sep = std::min(o.min_sep, shapeSeparation(w.shapes()[0], w.shapes()[1]));
      for (std::size_t i = 0; i < 2; ++i)
        for (const Polygon& wall : walls)
          o.min_obstacle = std::min(o.min_obstacle, shapePolygonSignedDistance(w.shapes()[i], wall));
      mover_arrived = w.agents()[1].reached_goal;
      o.seconds = (k + 1) / 30.0;
    }
    MESSAGE("liveness " << live << ": mover at goal " << mover_arrived << " after " << o.seconds
                        << " s");
    CHECK(o.min_sep > 0.0);
    CHECK(o.min_obstacle > 0.0);
    arrived[live ? 0 : 1] = mover_arrived ? 1 : 0;
  }
  CHECK(arrived[0] == 1);
  CHECK(arrived[1] == 0);
}

TEST_CASE("two cars nose to nose in a one-lane corridor with a bay: one makes way, both pass") {
  // A 4 m corridor 60 m long (no room to pass) with a 10 m x 5 m bay on one side half way. The
  // rule is the same for every pair: the lower-ranked makes way (backs into room off the other's
  // line).
  WorldConfig cfg;
  cfg.bounds_min = {-40, -30};
  cfg.bounds_max = {40, 30};
  World w(cfg, builtinTypes(), paramsWith(true));
  const std::vector<Polygon> walls = {box(-30, 2.0, -6, 3.0), box(6, 2.0, 30, 3.0),
                                      box(-7, 2.0, -6, 8.0), box(6, 2.0, 7, 8.0),
                                      box(-7, 7.0, 7, 8.0),  box(-30, -3.0, 30, -2.0)};
  for (const Polygon& wall : walls) w.addObstacle(wall);
  w.setMethod(makeAutoRvo());
  for (const double dir : {1.0, -1.0}) {
    AgentDef a;
    a.type = "car";
    a.position = {-dir * 8.0, 0.0};
    a.heading = dir > 0.0 ? 0.0 : kPi;
    a.goal = {dir * 35.0, 0.0};
    a.goal_tolerance = 1.5;
    w.addAgent(a);
  }
  const Outcome o = runUntilAllAtGoal(w, walls, 120.0);
  MESSAGE(o.at_goal << "/2 at goal after " << o.seconds << " s");
  CHECK(o.min_sep > 0.0);
  CHECK(o.min_obstacle > 0.0);
  CHECK(o.at_goal == 2);
}

TEST_CASE("a car making way whose best way the filter refuses takes the next one") {
  // tests/data/liveness/narrow-street-way-refused.json: cars 0 and 9 nose to nose in the
  // narrow street, car 3 behind car 0. The car making way picked the forward arc that cleared
  // the other car's corner at full lock; the filter let no moving candidate along it pass, so
  // it stood for the whole yield_limit, then the other did the same: 1 of 4 at goal in 30 s,
  // cars 0 and 9 never moved. A way the filter refuses (nothing passes, or the choice stands)
  // is now no way: the next best is tried in the same decision.
  ensureParams();
  const Scene scene = loadScene(std::string(AUTORVO_SOURCE_DIR) +
                                    "/tests/data/liveness/narrow-street-way-refused.json",
                                builtinTypes());
  World w = makeWorld(scene, 1);
  w.setMethod(makeAutoRvo());
  std::vector<Vec2> start;
  for (const Agent& a : w.agents()) start.push_back(a.state.p);
  double moved_9 = 0.0;
  int arrived = 0;
  double min_sep = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 30 * 30; ++k) {
    w.step();
    const auto& shapes = w.shapes();
    for (std::size_t i = 0; i < shapes.size(); ++i)
      for (std::size_t j = i + 1; j < shapes.size(); ++j)
        min_sep = std::min(min_sep, shapeSeparation(shapes[i], shapes[j]));
    for (std::size_t i = 0; i < w.agents().size(); ++i)
      if (w.agents()[i].id == 9) moved_9 = std::max(moved_9, norm(w.agents()[i].state.p - start[3]));
  }
  for (const Agent& a : w.agents()) arrived += a.reached_goal ? 1 : 0;
  // Sinks (world.remove_at_goal): agents that arrived have left the world.
  arrived += static_cast<int>(scene.agents.size() - w.agents().size());
  MESSAGE(arrived << "/4 at goal in 30 s, car 9 moved up to " << moved_9 << " m");
  CHECK(min_sep > 0.0);
  CHECK(moved_9 > 2.0);
  CHECK(arrived >= 3);
}
