// MetricsRecorder on small hand-built worlds driven by a fixed-decision test method.
#include <doctest/doctest.h>

#include <cmath>
#include <functional>
#include <map>
#include <set>
#include <string>

#include "engine/core/contact_check.hpp"
#include "engine/eval/metrics.hpp"
#include "engine/core/world.hpp"

using namespace arvo;

namespace {

AgentType carType() {
  AgentType t;  // defaults are the spec's car (v_max 13.9, a 2.5, b 6.0, phi 0.61, rate 0.6)
  t.name = "car";
  t.shape.circles = {{{0.10, 0}, 0.90},    {{2.80, 0}, 0.90},    {{3.50, 0.70}, 0.20},
                     {{3.50, -0.70}, 0.20}, {{-0.60, 0.70}, 0.20}, {{-0.60, -0.70}, 0.20}};
  t.shape.edges = {{0, 1}, {1, 2}, {1, 3}, {0, 4}, {0, 5}};
  return t;
}

AgentType pedestrianType() {
  AgentType t;
  t.name = "pedestrian";
  t.motion = MotionModel::Pedestrian;
  t.shape.circles = {{{0, 0.10}, 0.15}, {{0, -0.10}, 0.15}};
  t.shape.edges = {{0, 1}};
  t.wheelbase = 0.0;
  t.width = 0.5;
  t.body_x_min = -0.15;
  t.body_x_max = 0.15;
  t.bounding_radius = 0.25;
  t.v_max = 2.5;
  t.a_max = 2.0;
  t.b_max = 2.0;
  t.type_code = 1;
  return t;
}

/// Returns a decision chosen by a callback of (snapshot, agent); default: hold still.
class ScriptedMethod : public Method {
 public:
  using Rule = std::function<Decision(const Snapshot&, const Agent&)>;
  explicit ScriptedMethod(Rule rule) : rule_(std::move(rule)) {}
  std::string name() const override { return "scripted"; }
  Decision decide(const Snapshot& snap, std::size_t i, Inspection*) const override {
    return rule_(snap, (*snap.agents)[i]);
  }

 private:
  Rule rule_;
};

Decision holdStill(const Snapshot&, const Agent& a) {
  Decision d;
  d.controls.u_t = -1.0;
  d.controls.heading = a.state.theta;
  return d;
}

World makeTestWorld(ScriptedMethod::Rule rule = holdStill) {
  registerEngineParams();
  World w(WorldConfig{}, {carType(), pedestrianType()}, ParamSet::defaults());
  w.setMethod(std::make_unique<ScriptedMethod>(std::move(rule)));
  return w;
}

AgentDef def(const std::string& type, Vec2 pos, double heading, Vec2 goal, double speed = 0.0) {
  AgentDef d;
  d.type = type;
  d.position = pos;
  d.heading = heading;
  d.goal = goal;
  d.speed = speed;
  return d;
}

nlohmann::json run(World& w, int steps) {
  ContactChecker checker(w.obstacles());
  MetricsRecorder metrics(w.params());
  metrics.begin(w);
  ContactReport report;
  for (int k = 0; k < steps; ++k) {
    w.step();
    checker.check(w.shapes(), report);
    metrics.afterStep(w, report);
  }
  metrics.setWallSeconds(1.25);
  return metrics.result();
}

}  // namespace

TEST_CASE("metrics: result has exactly the documented keys") {
  World w = makeTestWorld();
  w.addAgent(def("car", {0, 0}, 0.0, {50, 0}));
  const nlohmann::json m = run(w, 3);
  std::set<std::string> keys;
  for (auto it = m.begin(); it != m.end(); ++it) keys.insert(it.key());
  const std::set<std::string> expected = {
      "agents", "steps", "sim_time_s", "wall_s", "collision_pairs", "obstacle_collisions",
      "max_penetration_m", "min_separation_m", "reached_goal", "kinematic_violations",
      "mean_update_us", "gridlocked", "stood_still", "stalled", "mean_speed_mps", "kinematic_violations_by_kind",
      "max_obstacle_penetration_m", "reached_goal_ever", "collisions", "obstacle_contacts",
      "decisions", "arrivals"};
  CHECK(keys == expected);
  std::set<std::string> kinds;
  for (auto it = m["kinematic_violations_by_kind"].begin();
       it != m["kinematic_violations_by_kind"].end(); ++it)
    kinds.insert(it.key());
  CHECK(kinds == std::set<std::string>{"speed", "accel", "brake", "steer", "steer_rate", "curvature"});
  CHECK(m["agents"] == 1);
  CHECK(m["steps"] == 3);
  CHECK(m["sim_time_s"].get<double>() == doctest::Approx(3.0 / 30.0));
  CHECK(m["wall_s"].get<double>() == 1.25);
  CHECK(m["min_separation_m"].is_null());  // a lone agent has no pairs
  CHECK(m["mean_update_us"].get<double>() >= 0.0);
}

TEST_CASE("metrics: two cars overlapping by 0.3 m are one collision pair") {
  World w = makeTestWorld();
  // Car bodies are 1.8 m wide: centres 1.5 m apart side by side overlap by 0.3 m.
  w.addAgent(def("car", {0, 0}, 0.0, {50, 0}));
  w.addAgent(def("car", {0, 1.5}, 0.0, {50, 1.5}));
  w.addAgent(def("car", {0, -6}, 0.0, {50, -6}));  // clear of both
  const nlohmann::json m = run(w, 10);
  CHECK(m["collision_pairs"] == 1);
  CHECK(m["obstacle_collisions"] == 0);
  CHECK(m["max_penetration_m"].get<double>() == doctest::Approx(0.3).epsilon(1e-3));
  CHECK(m["min_separation_m"].get<double>() == doctest::Approx(-0.3).epsilon(1e-2));
  CHECK(m["reached_goal"] == 0);
  CHECK(m["kinematic_violations"] == 0);
  CHECK(m["agents"] == 3);
  // The event list names the pair (lower id first), when it began and how deep it got.
  REQUIRE(m["collisions"].size() == 1);
  const nlohmann::json& e = m["collisions"][0];
  CHECK(e["a"].get<std::int64_t>() < e["b"].get<std::int64_t>());
  CHECK(e["first_t"].get<double>() == doctest::Approx(1.0 / 30.0));
  CHECK(e["max_depth_m"].get<double>() == doctest::Approx(0.3).epsilon(1e-3));
  CHECK(m["obstacle_contacts"].empty());
}

TEST_CASE("metrics: an overlap below metrics.collision_depth is no collision") {
  World w = makeTestWorld();
  w.addAgent(def("car", {0, 0}, 0.0, {50, 0}));
  w.addAgent(def("car", {0, 1.795}, 0.0, {50, 1.795}));  // 5 mm overlap < 1 cm
  const nlohmann::json m = run(w, 2);
  CHECK(m["collision_pairs"] == 0);
  CHECK(m["max_penetration_m"].get<double>() == doctest::Approx(0.005).epsilon(1e-2));
}

TEST_CASE("metrics: an agent overlapping an obstacle counts once per obstacle") {
  World w = makeTestWorld();
  w.addObstacle(Polygon{{{2, -1}, {6, -1}, {6, 3}, {2, 3}}});
  w.addObstacle(Polygon{{{20, 20}, {21, 20}, {21, 21}}});
  // Car footprint x in [-2.25, 2.25]: 0.25 m into the square.
  w.addAgent(def("car", {0, 0}, 0.0, {50, 0}));
  const nlohmann::json m = run(w, 5);
  CHECK(m["obstacle_collisions"] == 1);
  CHECK(m["collision_pairs"] == 0);
  CHECK(m["max_obstacle_penetration_m"].get<double>() == doctest::Approx(0.25).epsilon(1e-2));
  REQUIRE(m["obstacle_contacts"].size() == 1);
  CHECK(m["obstacle_contacts"][0]["obstacle"] == 0);
  CHECK(m["obstacle_contacts"][0]["max_depth_m"].get<double>() ==
        doctest::Approx(0.25).epsilon(1e-2));
}

TEST_CASE("metrics: reached_goal counts agents at their goal at the end, reached_goal_ever any time") {
  World w = makeTestWorld();
  // A pedestrian that starts inside its goal tolerance and walks out of it.
  AgentDef d = def("pedestrian", {0, 0}, 0.0, {0.2, 0});
  d.speed = 2.0;
  d.goal_tolerance = 0.5;
  w.addAgent(d);
  class Walk final : public Method {
   public:
    std::string name() const override { return "walk"; }
    Decision decide(const Snapshot&, std::size_t, Inspection*) const override {
      Decision dec;
      dec.controls.u_t = 1.0;
      dec.controls.heading = 0.0;
      return dec;
    }
  };
  w.setMethod(std::make_unique<Walk>());
  const nlohmann::json m = run(w, 60);
  CHECK(m["reached_goal"] == 0);
  CHECK(m["reached_goal_ever"] == 1);
}

TEST_CASE("metrics: arrivals give each agent's first time at its goal, null if never") {
  World w = makeTestWorld();
  // A walker 2 m short of its goal tolerance, walking towards it at 2 m/s from rest (a_max 2):
  // at the goal tolerance (0.5 m of 2.5 m) after 1 s of accelerating plus 0.5 s at full speed.
  AgentDef walker = def("pedestrian", {0, 0}, 0.0, {2.5, 0});
  walker.goal_tolerance = 0.5;
  w.addAgent(walker);
  w.addAgent(def("car", {0, 20}, 0.0, {50, 20}));  // stands still: never arrives
  w.setMethod(std::make_unique<ScriptedMethod>([](const Snapshot& snap, const Agent& a) {
    Decision d = holdStill(snap, a);
    if (snap.typeOf(a).motion == MotionModel::Pedestrian) {
      d.controls.u_t = 1.0;
      d.controls.heading = 0.0;
    }
    return d;
  }));
  const nlohmann::json m = run(w, 90);  // 3 s
  REQUIRE(m["arrivals"].size() == 2);
  const nlohmann::json& first = m["arrivals"][0];
  CHECK(first["id"] == 0);
  CHECK(first["type"] == "pedestrian");
  REQUIRE(first["t"].is_number());
  const double t = first["t"].get<double>();
  CHECK(t > 1.0);
  CHECK(t < 2.5);
  // Recorded on a step boundary.
  CHECK(std::fabs(t * 30.0 - std::round(t * 30.0)) < 1e-6);
  CHECK(m["arrivals"][1]["id"] == 1);
  CHECK(m["arrivals"][1]["type"] == "car");
  CHECK(m["arrivals"][1]["t"].is_null());
  // 90 steps at 3 steps per control interval: 30 control steps of 2 agents.
  CHECK(m["decisions"] == 60);
}

TEST_CASE("metrics: an agent at its goal is counted in reached_goal") {
  World w = makeTestWorld();
  w.addAgent(def("car", {5, 5}, 0.0, {5.2, 5}));       // 0.2 m from its goal (tolerance 1 m)
  w.addAgent(def("pedestrian", {-5, -5}, 0.0, {30, 30}));
  const nlohmann::json m = run(w, 4);
  CHECK(m["reached_goal"] == 1);
}

TEST_CASE("metrics: a holonomic command breaks the car's acceleration limit") {
  World w = makeTestWorld([](const Snapshot&, const Agent&) {
    Decision d;
    d.holonomic = true;
    d.command.velocity = {50.0, 20.0};  // above v_max: stepHolonomic caps it, but v jumps
    return d;
  });
  w.addAgent(def("car", {0, 0}, 0.0, {100, 0}));
  const nlohmann::json m = run(w, 6);
  CHECK(m["kinematic_violations"].get<int>() > 0);
  CHECK(m["kinematic_violations_by_kind"]["accel"].get<int>() >= 1);
  // Heading snaps to the command's direction without moving along an arc.
  CHECK(m["kinematic_violations_by_kind"]["curvature"].get<int>() >= 1);
}

TEST_CASE("metrics: full throttle, full lock and hard braking stay within the limits") {
  // Car-like controls through stepAgent must never be flagged (no false positives at the limits).
  World w = makeTestWorld([](const Snapshot& snap, const Agent& a) {
    Decision d;
    d.controls.heading = a.state.theta;
    if (snap.time < 3.0) {
      d.controls.u_t = 1.0;
      d.controls.u_phi = 1.0;
    } else {
      d.controls.u_t = -1.0;
      d.controls.u_phi = -1.0;
    }
    return d;
  });
  w.addAgent(def("car", {0, 0}, 0.3, {100, 0}, 6.0));
  w.addAgent(def("pedestrian", {0, 20}, 0.0, {100, 20}, 1.0));
  const nlohmann::json m = run(w, 240);
  CHECK(m["kinematic_violations"] == 0);
  CHECK(m["mean_speed_mps"].get<double>() > 0.5);
}

TEST_CASE("metrics: pedestrians may turn on the spot but not exceed their acceleration") {
  World sharp = makeTestWorld([](const Snapshot& snap, const Agent&) {
    Decision d;
    d.holonomic = true;
    // Constant 1 m/s, direction flipping every control step: no curvature check for walkers.
    const double dir = (snap.step / 3) % 2 == 0 ? 0.0 : 2.0;
    d.command.velocity = unitFromAngle(dir);
    return d;
  });
  sharp.addAgent(def("pedestrian", {0, 0}, 0.0, {100, 0}, 1.0));
  CHECK(run(sharp, 30)["kinematic_violations"] == 0);

  World jump = makeTestWorld([](const Snapshot&, const Agent&) {
    Decision d;
    d.holonomic = true;
    d.command.velocity = {2.4, 0.0};  // from rest in one step: 72 m/s^2 > a_max = 2
    return d;
  });
  jump.addAgent(def("pedestrian", {0, 0}, 0.0, {100, 0}));
  const nlohmann::json m = run(jump, 5);
  CHECK(m["kinematic_violations"] == 1);
  CHECK(m["kinematic_violations_by_kind"]["accel"] == 1);
}

TEST_CASE("metrics: standing still for more than metrics.gridlock_time is gridlock") {
  {
    World w = makeTestWorld();
    w.addAgent(def("car", {0, 0}, 0.0, {50, 0}));
    w.addAgent(def("car", {0, 10}, 0.0, {0.3, 10}));  // waits at its goal: not gridlocked
    CHECK(run(w, 330)["gridlocked"] == 1);           // 11 s at dt = 1/30
  }
  {
    World w = makeTestWorld();
    w.addAgent(def("car", {0, 0}, 0.0, {50, 0}));
    CHECK(run(w, 270)["gridlocked"] == 0);  // 9 s
  }
  {
    // Moving at 1 m/s resets the clock: still for 6 s, move, still for 6 s -> no gridlock.
    World w = makeTestWorld([](const Snapshot& snap, const Agent& a) {
      Decision d = holdStill(snap, a);
      if (snap.time > 6.0 && snap.time < 7.0) {
        d.holonomic = true;
        d.command.velocity = {1.0, 0.0};
      }
      return d;
    });
    w.addAgent(def("pedestrian", {0, 0}, 0.0, {50, 0}));
    CHECK(run(w, 390)["gridlocked"] == 0);
  }
}

TEST_CASE("metrics: waiting while a body covers the goal is not gridlock, but it is stood_still") {
  // A walker whose goal lies under a parked car: 12 s of standing is stood_still, not gridlock.
  {
    World w = makeTestWorld();
    w.addAgent(def("pedestrian", {0, 0}, 0.0, {5, 0}));
    w.addAgent(def("car", {4, 0}, 0.0, {4.2, 0}));  // at its goal, over the walker's
    const nlohmann::json m = run(w, 360);
    CHECK(m["gridlocked"] == 0);
    CHECK(m["stood_still"] == 1);
  }
  // Beside the goal (more than half the walker's width from it) the car leaves a way: gridlock.
  {
    World w = makeTestWorld();
    w.addAgent(def("pedestrian", {0, 0}, 0.0, {5, 0}));
    w.addAgent(def("car", {4, 1.5}, 0.0, {4.2, 1.5}));  // body edge 0.6 m from the goal point
    const nlohmann::json m = run(w, 360);
    CHECK(m["gridlocked"] == 1);
    CHECK(m["stood_still"] == 1);
  }
  // The car drives off at t = 6 s: the covered time is neither counted nor a reset, so the
  // walker is gridlocked once it has stood 10 s with the goal free (at 17 s, not at 15 s).
  auto car_leaves = [](const Snapshot& snap, const Agent& a) {
    Decision d = holdStill(snap, a);
    if (a.type_index == 0 && snap.time > 6.0) {
      d.holonomic = true;
      d.command.velocity = {0.0, 5.0};
    }
    return d;
  };
  for (const int steps : {450, 510}) {  // 15 s, 17 s
    World w = makeTestWorld(car_leaves);
    w.addAgent(def("pedestrian", {0, 0}, 0.0, {5, 0}));
    w.addAgent(def("car", {4, 0}, 0.0, {50, 0}));
    const nlohmann::json m = run(w, steps);
    CHECK(m["gridlocked"] == (steps > 480 ? 1 : 0));
    CHECK(m["stood_still"] == 1);
  }
}

TEST_CASE("metrics: moving to and fro without getting closer for metrics.stall_time is stalled") {
  // Walks 1.2 m towards the goal and back again every 2 s: always moving (never gridlocked),
  // never 1 m closer than its best, so stalled after 20 s (not yet after 18 s).
  auto shuttle = [](const Snapshot& snap, const Agent& a) {
    Decision d = holdStill(snap, a);
    d.holonomic = true;
    d.command.velocity = {std::fmod(snap.time, 2.0) < 1.0 ? 0.6 : -0.6, 0.0};
    return d;
  };
  for (const int steps : {540, 630}) {  // 18 s, 21 s
    World w = makeTestWorld(shuttle);
    w.addAgent(def("pedestrian", {0, 0}, 0.0, {50, 0}));
    const nlohmann::json m = run(w, steps);
    CHECK(m["gridlocked"] == 0);
    CHECK(m["stalled"] == (steps > 600 ? 1 : 0));
  }
  // Steady progress at 0.1 m/s (1 m per 10 s) is never stalled, though it is slow.
  World w = makeTestWorld([](const Snapshot& snap, const Agent& a) {
    Decision d = holdStill(snap, a);
    d.holonomic = true;
    d.command.velocity = {0.1, 0.0};
    return d;
  });
  w.addAgent(def("pedestrian", {0, 0}, 0.0, {50, 0}));
  CHECK(run(w, 900)["stalled"] == 0);  // 30 s
}
