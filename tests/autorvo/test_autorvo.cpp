#include <doctest/doctest.h>

#include "ensure_params.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "autorvo/autorvo.hpp"
#include "autorvo/inspection.hpp"
#include "autorvo/registry.hpp"
#include "autorvo/speed_bounds.hpp"
#include "engine/core/scene.hpp"
#include "engine/data/scene_generator.hpp"

using namespace arvo;

namespace {

// The autorvo.* entries must be in the table for ParamSet::defaults(); the registry may or may
// not add them yet, so add them only when missing (after registerAll, which would throw on a
// duplicate otherwise).
using arvo::test::ensureParams;

// Spec 2.3 car template.
AgentType carType() {
  AgentType t;
  t.name = "car";
  t.motion = MotionModel::Car;
  t.shape.circles = {{{0.10, 0}, 0.90},  {{2.80, 0}, 0.90},   {{3.50, 0.70}, 0.20},
                     {{3.50, -0.70}, 0.20}, {{-0.60, 0.70}, 0.20}, {{-0.60, -0.70}, 0.20}};
  t.shape.edges = {{0, 1}, {1, 2}, {1, 3}, {0, 4}, {0, 5}};
  t.wheelbase = 2.7;
  t.width = 1.8;
  t.body_x_min = -0.8;
  t.body_x_max = 3.7;
  t.v_max = 13.9;
  t.a_max = 2.5;
  t.b_max = 6.0;
  t.phi_max = 0.61;
  t.phi_rate_max = 0.6;
  t.type_code = 4;
  return t;
}

// A round walker (one circle): easy to reason about as an obstacle or a crosser.
AgentType pillarType(double r) {
  AgentType t;
  t.name = "pillar";
  t.motion = MotionModel::Pedestrian;
  t.shape.circles = {{{0, 0}, r}};
  t.width = 2 * r;
  t.body_x_min = -r;
  t.body_x_max = r;
  t.v_max = 2.5;
  t.a_max = 2.0;
  t.b_max = 2.0;
  t.type_code = 1;
  return t;
}

AgentType pedestrianType() {
  AgentType t;
  t.name = "pedestrian";
  t.motion = MotionModel::Pedestrian;
  t.shape.circles = {{{0, 0.10}, 0.15}, {{0, -0.10}, 0.15}};
  t.shape.edges = {{0, 1}};
  t.width = 0.5;
  t.body_x_min = -0.15;
  t.body_x_max = 0.15;
  t.v_max = 2.5;
  t.a_max = 2.0;
  t.b_max = 2.0;
  t.type_code = 1;
  return t;
}

constexpr int kCar = 0, kPillar = 1, kPed = 2;

// A hand-built snapshot (tau = 0.1 s, dt = 1/30 s).
struct Fixture {
  std::vector<AgentType> types;
  std::vector<Agent> agents;
  std::vector<PlacedShape> shapes;
  std::vector<Polygon> obstacles;
  SpatialIndex index;
  ParamSet params;

  Fixture() {
    ensureParams();
    params = ParamSet::defaults();
    types = {carType(), pillarType(0.5), pedestrianType()};
  }
  // origin = rear axle (cars) or centre (walkers).
  std::size_t add(int type, Vec2 origin, double theta, double v, Vec2 goal, double phi = 0.0) {
    Agent a;
    a.id = static_cast<AgentId>(agents.size());
    a.type_index = type;
    a.state.p = origin;
    a.state.theta = theta;
    a.state.v = v;
    a.state.phi = phi;
    a.goal = goal;
    agents.push_back(a);
    return agents.size() - 1;
  }
  void set(const std::string& name, double value) { REQUIRE_FALSE(params.set(name, value)); }
  Snapshot snap() {
    shapes.clear();
    std::vector<Circle> bounds;
    for (const Agent& a : agents) {
      shapes.push_back(placeShape(types[a.type_index].shape, poseOf(a.state)));
      bounds.push_back(shapes.back().bound);
    }
    index.build(bounds, 5.0);
    Snapshot s;
    s.dt = 1.0 / 30.0;
    s.control_interval = 0.1;
    s.types = &types;
    s.agents = &agents;
    s.shapes = &shapes;
    s.obstacles = &obstacles;
    s.index = &index;
    s.params = &params;
    return s;
  }
  Decision decide(std::size_t i, Inspection& ins) {
    std::unique_ptr<Method> m = makeAutoRvo();
    const Snapshot s = snap();
    m->prepare(s);
    return m->decide(s, i, &ins);
  }
};

/// A fresh AutoRVO's decision record for agent i of the world as it stands.
// A committed case of docs/cases/ (a knot cut out of a run with `autorvo scene-from-run`).
Scene loadCase(const std::string& name) {
  return loadScene(std::string(AUTORVO_SOURCE_DIR) + "/docs/cases/" + name + ".json", builtinTypes());
}

Inspection inspectAgent(const World& w, std::size_t i) {
  std::unique_ptr<Method> m = makeAutoRvo();
  const Snapshot snap = w.snapshot();
  m->prepare(snap);
  Inspection ins;
  m->decide(snap, i, &ins);
  return ins;
}

const InspectedCandidate& chosen(const Inspection& ins) {
  REQUIRE(ins.chosen >= 0);
  return ins.candidates[static_cast<std::size_t>(ins.chosen)];
}

}  // namespace

TEST_CASE("parameter table: every entry is autorvo.*, unique, in range, and read back") {
  const std::vector<ParamSpec> specs = autorvoParamSpecs();
  std::set<std::string> names;
  for (const ParamSpec& s : specs) {
    CAPTURE(s.name);
    CHECK(s.name.rfind("autorvo.", 0) == 0);
    CHECK(names.insert(s.name).second);
    CHECK_FALSE(s.doc.empty());
    CHECK(s.default_value >= s.min);
    CHECK(s.default_value <= s.max);
    if (s.kind == ParamKind::Choice) CHECK(s.choices.size() == static_cast<std::size_t>(s.max) + 1);
  }
  for (const char* n : {"autorvo.a", "autorvo.b", "autorvo.c", "autorvo.d", "autorvo.e",
                        "autorvo.normalize", "autorvo.sigma", "autorvo.kappa", "autorvo.mu",
                        "autorvo.reaction_time", "autorvo.pref_speed_factor",
                        "autorvo.grid_v", "autorvo.grid_phi", "autorvo.horizon",
                        "autorvo.check_step", "autorvo.margin_vehicle", "autorvo.margin_other",
                        "autorvo.k_max", "autorvo.d_cap_vehicle", "autorvo.d_cap_pedestrian",
                        "autorvo.clamp_type_weight", "autorvo.sampling_range",
                        "autorvo.steering_law", "autorvo.k_la", "autorvo.ped_heading_span",
                        "autorvo.speedup_rule"})
    CHECK(names.count(n) == 1);

  ensureParams();
  ParamSet ps = ParamSet::defaults();
  CHECK(AutoRvoParams::from(&ps).sigma == 1.5);
  CHECK(AutoRvoParams::from(&ps).c == 0.3);
  REQUIRE_FALSE(ps.setFromString("autorvo.sampling_range", "literal"));
  REQUIRE_FALSE(ps.setFromString("autorvo.steering_law", "proportional"));
  REQUIRE_FALSE(ps.set("autorvo.sigma", 2.0));
  const AutoRvoParams p = AutoRvoParams::from(&ps);
  CHECK(p.literal_window);
  CHECK(p.steering_law == 1);
  CHECK(p.sigma == 2.0);
  CHECK(AutoRvoParams::from(nullptr).grid_v == 10);
}

TEST_CASE("parameter table: each autorvo.* entry fills its own AutoRvoParams field, no other") {
  ensureParams();
  const ParamFields<AutoRvoParams>& fields = autorvoFields();
  const std::vector<ParamSpec> specs = fields.specs();
  const std::vector<double> defaults = fields.values(AutoRvoParams{});
  REQUIRE(defaults.size() == specs.size());
  for (std::size_t i = 0; i < specs.size(); ++i) {
    const ParamSpec& s = specs[i];
    CAPTURE(s.name);
    CHECK(defaults[i] == s.default_value);
    double v = s.default_value != s.max ? s.max : s.min;
    if (s.kind == ParamKind::Bool) v = 1.0 - s.default_value;
    ParamSet ps = ParamSet::defaults();
    REQUIRE_FALSE(ps.set(s.name, v));
    const std::vector<double> got = fields.values(fields.read(&ps));
    for (std::size_t j = 0; j < specs.size(); ++j) {
      CAPTURE(specs[j].name);
      CHECK(got[j] == (j == i ? v : defaults[j]));
    }
  }
}

TEST_CASE("pure pursuit law: hand values, saturation and a target behind") {
  SteeringQuery q;
  q.alpha = -0.386;
  q.wheelbase = 2.7;
  q.v = 0.0;
  q.lookahead_min = 5.4;
  CHECK(purePursuitLaw(q) == doctest::Approx(std::atan(std::sin(-0.386))));
  q.v = 10.0;  // l_d = 10 m
  CHECK(purePursuitLaw(q) == doctest::Approx(std::atan2(5.4 * std::sin(-0.386), 10.0)));
  q.alpha = 3.0;  // behind to the left: full lock left
  q.v = 0.0;
  CHECK(purePursuitLaw(q) == doctest::Approx(0.61));
  CHECK(proportionalLaw(q) == doctest::Approx(0.61));
  CHECK(steeringLaws().size() == 2);
  CHECK(std::string(steeringLaws()[0].name) == "pure_pursuit");
}

TEST_CASE("obstacle agent dead ahead: d° rotates into the right-hand gap at the stated angle") {
  // The paper's line passes the tangent point at half the car's width (detour_clearance 0);
  // the default adds the clearance to that half width.
  for (const double clearance : {0.0, 0.6}) {
  CAPTURE(clearance);
  Fixture f;
  f.set("autorvo.detour_clearance", clearance);
  // Car with p_f at the origin, heading +x; a 1 m disc 5 m ahead; goal far ahead.
  f.types[kPillar] = pillarType(1.0);
  const std::size_t car = f.add(kCar, {-2.7, 0}, 0.0, 0.0, {100, 0});
  f.add(kPillar, {5, 0}, 0.0, 0.0, {5, 0});
  Inspection ins;
  const Decision d = f.decide(car, ins);

  CHECK(ins.neighbour_range == doctest::Approx(10.0));
  REQUIRE(ins.neighbours.size() == 1);
  CHECK(ins.fan.apex.x == doctest::Approx(0.0));
  REQUIRE(ins.gaps.size() == 2);
  CHECK_FALSE(ins.goal_free_now);
  CHECK(ins.detour);
  CHECK(ins.chosen_gap == 0);
  // Never past the gap's bisector (at 0.6 m the bisector binds: 1.5 / sqrt(24) turns farther).
  const double bisector = 0.5 * (ins.gaps[0].lo + ins.gaps[0].hi);
  const double expected =
      std::max(-std::asin(0.2) - std::asin((0.9 + clearance) / std::sqrt(24.0)), bisector);
  CHECK((clearance == 0.0) == (expected > bisector));
  CHECK(ins.preferred_direction == doctest::Approx(expected));
  // phi° by pure pursuit with l_d = l_min = 2 L: atan(sin(alpha)).
  CHECK(ins.preferred_steer == doctest::Approx(std::atan(std::sin(expected))));
  CHECK(ins.behaviour == Behaviour::Right);
  CHECK(d.behaviour == Behaviour::Right);
  CHECK(d.controls.u_phi < 0.0);
  }
}

TEST_CASE("goal direction free: d° = h, nothing free: d° = h") {
  Fixture f;
  // h passes the disc 1.06 m off: room for half the car's width (the paper), not for the
  // default 0.6 m clearance on top (that case detours, see the test above).
  f.set("autorvo.detour_clearance", 0.0);
  f.types[kPillar] = pillarType(1.0);
  const Vec2 goal = unitFromAngle(0.4) * 80.0;  // direction 0.4 rad from the apex (origin)
  const std::size_t car = f.add(kCar, {-2.7, 0}, 0.0, 0.0, goal);
  f.add(kPillar, {5, 0}, 0.0, 0.0, {5, 0});
  Inspection ins;
  f.decide(car, ins);
  CHECK(ins.goal_free_now);
  CHECK_FALSE(ins.detour);
  CHECK(ins.preferred_direction == doctest::Approx(0.4));
  CHECK(ins.behaviour == Behaviour::Left);

  Fixture g;
  g.types[kPillar] = pillarType(1.0);
  g.set("autorvo.sigma", 10.0);  // 18 m needed: no gap is free
  const std::size_t car2 = g.add(kCar, {-2.7, 0}, 0.0, 0.0, {100, 0});
  g.add(kPillar, {5, 0}, 0.0, 0.0, {5, 0});
  Inspection ins2;
  g.decide(car2, ins2);
  for (const FanGap& gap : ins2.gaps) CHECK_FALSE(gap.free);
  CHECK_FALSE(ins2.detour);
  CHECK(ins2.preferred_direction == doctest::Approx(0.0));
  CHECK(ins2.behaviour == Behaviour::Ahead);
}

TEST_CASE("v_max2 from the free distance ahead, v° = v_max / 2") {
  Fixture f;
  f.set("autorvo.free_distance", 1);  // "heading": the paper's literal l
  // The car's front reaches x = 3.7 (rear axle at 0); a 0.5 m disc whose near side is 5 m ahead.
  const std::size_t car = f.add(kCar, {0, 0}, 0.0, 0.0, {100, 0});
  f.add(kPillar, {3.7 + 5.0 + 0.5, 0}, 0.0, 0.0, {0, 0});
  Inspection ins;
  f.decide(car, ins);
  CHECK(ins.free_distance == doctest::Approx(5.0).epsilon(1e-6));
  CHECK(std::abs(ins.v_max2 - 2.92) < 0.01);
  CHECK(ins.v_max3 == 13.9);
  const double v1 =
      centripetalSpeedLimit(2.7 / std::abs(std::tan(ins.preferred_steer)), 9.81, 0.7);
  CHECK(ins.v_max1 == doctest::Approx(v1));
  CHECK(ins.v_max == doctest::Approx(std::min({v1, ins.v_max2, 13.9})));
  CHECK(ins.preferred_speed == doctest::Approx(0.5 * ins.v_max));
  CHECK(ins.free_distance_heading == doctest::Approx(5.0).epsilon(1e-6));

  // Nothing ahead: l = D_n = 10 m, v_max2 = 5.30, straight so v_max1 = inf.
  Fixture g;
  const std::size_t lone = g.add(kCar, {0, 0}, 0.0, 0.0, {100, 0});
  Inspection ins2;
  g.decide(lone, ins2);
  CHECK(ins2.free_distance == doctest::Approx(10.0));
  CHECK(std::abs(ins2.v_max2 - 5.30) < 0.01);
  CHECK(std::isinf(ins2.v_max1));
  CHECK(ins2.preferred_speed == doctest::Approx(0.5 * ins2.v_max2));
  // A per-agent preferred speed caps v°.
  g.agents[lone].preferred_speed = 1.0;
  g.decide(lone, ins2);
  CHECK(ins2.preferred_speed == doctest::Approx(1.0));
}

TEST_CASE("arc free distance: conservative advancement matches a brute-force sweep") {
  for (Vec2 pillar : {Vec2{6.0, 0.0}, Vec2{8.0, 0.3}, Vec2{5.0, -0.2}}) {
    CAPTURE(pillar.x);
    Fixture f;
    const std::size_t car = f.add(kCar, {0, 0}, 0.0, 0.0, {100, 0});
    f.add(kPillar, pillar, 0.0, 0.0, pillar);
    Inspection ins;
    f.decide(car, ins);
    const double phi = ins.preferred_steer;
    REQUIRE(std::abs(phi) > 0.05);  // a detour: the arc differs from the heading ray
    // Sweep the rear axle along phi's arc in 1 mm steps until the shapes touch.
    double brute = ins.neighbour_range;
    for (double arc = 0.0; arc < ins.neighbour_range; arc += 1e-3) {
      const AgentState st = integrateArc(f.agents[car].state, 2.7, 1.0, phi, arc);
      if (shapeSeparation(placeShape(f.types[kCar].shape, poseOf(st)), f.shapes[1]) <= 0.0) {
        brute = arc;
        break;
      }
    }
    CHECK(ins.free_distance <= brute + 1e-3);   // never optimistic beyond the sweep resolution
    CHECK(ins.free_distance >= brute - 0.03);   // and within the 1 cm tolerance / 2 cm step
    CHECK(ins.v_max2 == doctest::Approx(brakingSpeedLimit(ins.free_distance, 1.5, 9.81, 0.7)));
  }
}

TEST_CASE("kappa rule: wait when h is blocked now but free after kappa") {
  Fixture f;
  // A walker crossing the car's path 8 m ahead at 2 m/s; after 1 s it has left the line.
  const std::size_t car = f.add(kCar, {0, 0}, 0.0, 0.0, {100, 0});
  f.add(kPillar, {8, 0}, kPi / 2, 2.0, {8, 50});
  Inspection ins;
  const Decision d = f.decide(car, ins);
  CHECK_FALSE(ins.goal_free_now);
  CHECK(ins.goal_free_later);
  CHECK(ins.waited);
  CHECK_FALSE(ins.sped_up);
  CHECK(ins.preferred_speed == 0.0);
  CHECK(d.behaviour == Behaviour::Wait);
  CHECK(chosen(ins).v == doctest::Approx(0.0));
}

TEST_CASE("kappa rule: speed up when h is free now but blocked after kappa") {
  // A walker 2.5 m right of the line, 8 m ahead, crossing at 2.5 m/s: on the line after 1 s.
  // Default rule window_top: v° = the top of the reachable window, v' + a_max tau = 0.25.
  {
    Fixture f;
    const std::size_t car = f.add(kCar, {0, 0}, 0.0, 0.0, {100, 0});
    f.add(kPillar, {8, -2.5}, kPi / 2, 2.5, {8, 50});
    Inspection ins;
    f.decide(car, ins);
    CHECK(ins.goal_free_now);
    CHECK_FALSE(ins.goal_free_later);
    CHECK(ins.sped_up);
    CHECK_FALSE(ins.waited);
    CHECK(ins.preferred_speed == doctest::Approx(0.25));
    CHECK(ins.speed_window.hi == doctest::Approx(0.25));
  }
  {
    // Rule vmax (the spec's proposal): v° = v_max(0) = v_max2(10 m) = 5.30, not halved.
    Fixture f;
    f.set("autorvo.speedup_rule", 0);
    const std::size_t car = f.add(kCar, {0, 0}, 0.0, 0.0, {100, 0});
    f.add(kPillar, {8, -2.5}, kPi / 2, 2.5, {8, 50});
    Inspection ins;
    f.decide(car, ins);
    CHECK(ins.sped_up);
    CHECK(std::abs(ins.preferred_speed - 5.30) < 0.01);
    // The preferred sample is clipped into the window: the top, v' + a_max tau = 0.25.
    const InspectedCandidate& pref = ins.candidates[ins.candidates.size() - 2];
    CHECK(pref.v == doctest::Approx(0.25));
  }

  Fixture g;
  g.set("autorvo.speedup_rule", 2);  // off
  const std::size_t car2 = g.add(kCar, {0, 0}, 0.0, 0.0, {100, 0});
  g.add(kPillar, {8, -2.5}, kPi / 2, 2.5, {8, 50});
  Inspection ins2;
  g.decide(car2, ins2);
  CHECK_FALSE(ins2.sped_up);
  CHECK(ins2.preferred_speed == doctest::Approx(0.5 * ins2.v_max));
}

TEST_CASE("sampling ranges at the limits: v' = 0, v' = v_max, phi' = +-phi_max") {
  auto windows = [](double v, double phi, Inspection& ins) {
    Fixture f;
    const std::size_t car = f.add(kCar, {0, 0}, 0.0, v, {1000, 0}, phi);
    f.decide(car, ins);
  };
  Inspection ins;
  windows(0.0, 0.61, ins);
  CHECK(ins.speed_window.lo == 0.0);
  CHECK(ins.speed_window.hi == doctest::Approx(0.25));
  CHECK(ins.steer_window.hi == doctest::Approx(0.61));
  CHECK(ins.steer_window.lo == doctest::Approx(0.55));
  REQUIRE(ins.candidates.size() == 102);
  double vmin = 1e9, vmax = -1e9, smin = 1e9, smax = -1e9;
  for (const InspectedCandidate& c : ins.candidates) {
    vmin = std::min(vmin, c.v);
    vmax = std::max(vmax, c.v);
    smin = std::min(smin, c.steer);
    smax = std::max(smax, c.steer);
  }
  CHECK(vmin == 0.0);
  CHECK(vmax == doctest::Approx(0.25));
  CHECK(smin == doctest::Approx(0.55));
  CHECK(smax == doctest::Approx(0.61));
  // The extra samples: (v°, phi°) clipped into the box, then (v_min, phi').
  CHECK(ins.candidates[101].v == 0.0);
  CHECK(ins.candidates[101].steer == doctest::Approx(0.61));

  windows(13.9, -0.61, ins);
  CHECK(ins.speed_window.lo == doctest::Approx(13.3));
  CHECK(ins.speed_window.hi == doctest::Approx(13.9));
  CHECK(ins.steer_window.lo == doctest::Approx(-0.61));
  CHECK(ins.steer_window.hi == doctest::Approx(-0.55));

  // Literal reading: T is centred on v° instead of v'.
  Fixture f;
  f.set("autorvo.sampling_range", 1);
  const std::size_t car = f.add(kCar, {0, 0}, 0.0, 10.0, {1000, 0});
  f.decide(car, ins);
  CHECK(ins.speed_window.lo == doctest::Approx(std::max(0.0, ins.preferred_speed - 0.6)));
  CHECK(ins.speed_window.hi == doctest::Approx(ins.preferred_speed + 0.25));

  // Pedestrians sample headings theta° +- pi/2.
  Fixture g;
  const std::size_t ped = g.add(kPed, {0, 0}, 0.0, 1.0, {0, 50});
  const Decision d = g.decide(ped, ins);
  CHECK(ins.preferred_steer == doctest::Approx(kPi / 2));
  CHECK(ins.steer_window.lo == doctest::Approx(0.0));
  CHECK(ins.steer_window.hi == doctest::Approx(kPi));
  CHECK(d.controls.heading == doctest::Approx(wrapAngle(chosen(ins).steer)));
}

TEST_CASE("filter rejects a known-colliding sample and keeps a known-safe one") {
  Fixture f;
  // Car at 5 m/s; a walker 2 m right of the line crosses at 2.5 m/s. Its near side is 2.4 m ahead
  // of the car's front. Full throttle then braking covers about 2.8 m (hits); full braking from
  // now covers about 2.1 m (stops short). The walker is off the heading ray: v_max2 does not act.
  const std::size_t car = f.add(kCar, {0, 0}, 0.0, 5.0, {100, 0});
  f.add(kPillar, {3.7 + 2.4 + 0.5, -2.0}, kPi / 2, 2.5, {6.6, 50});
  Inspection ins;
  f.decide(car, ins);
  REQUIRE(ins.candidates.size() == 102);
  // Grid index = iv * 10 + ic; iv = 9 is the top speed 5.25, iv = 0 the bottom 4.4.
  const InspectedCandidate& fast = ins.candidates[9 * 10 + 5];
  const InspectedCandidate& slow = ins.candidates[0 * 10 + 5];
  CHECK(fast.v == doctest::Approx(5.25));
  CHECK(slow.v == doctest::Approx(4.4));
  CHECK(fast.v_limit > 5.25);  // the speed filter lets it through
  CHECK_FALSE(fast.feasible);
  CHECK(fast.reason == RejectReason::Collision);
  CHECK(fast.min_clearance <= 0.0);
  CHECK(slow.feasible);
  CHECK(slow.reason == RejectReason::None);
  CHECK(slow.min_clearance > 0.0);
  CHECK_FALSE(ins.fallback);
  CHECK(chosen(ins).feasible);

  // Without braking after tau, the slow sample keeps going and collides too.
  Fixture g;
  g.set("autorvo.brake_after_tau", 0);
  const std::size_t car2 = g.add(kCar, {0, 0}, 0.0, 5.0, {100, 0});
  g.add(kPillar, {3.7 + 2.4 + 0.5, -2.0}, kPi / 2, 2.5, {6.6, 50});
  Inspection ins2;
  g.decide(car2, ins2);
  CHECK(ins2.candidates[5].reason == RejectReason::Collision);
}

TEST_CASE("the filter checks agents beyond the K neighbours") {
  Fixture f;
  f.set("autorvo.k_max", 1);
  // The crossing walker of the previous case, plus a parked disc beside the car that is nearer
  // and so takes the only neighbour slot.
  const std::size_t car = f.add(kCar, {0, 0}, 0.0, 5.0, {100, 0});
  f.add(kPillar, {3.7 + 2.4 + 0.5, -2.0}, kPi / 2, 2.5, {6.6, 50});
  f.add(kPillar, {1.5, 2.2}, 0.0, 0.0, {1.5, 2.2});
  Inspection ins;
  f.decide(car, ins);
  REQUIRE(ins.neighbours.size() == 1);
  CHECK(ins.neighbours[0].index == 2);
  CHECK(ins.candidates[9 * 10 + 5].reason == RejectReason::Collision);
  CHECK(ins.candidates[0 * 10 + 5].feasible);
}

TEST_CASE("kappa rule: an oncoming agent stops at contact instead of passing through") {
  Fixture f;
  // Standing car; an oncoming car at 13 m/s whose constant-speed extrapolation would end up
  // behind the first car's front axle after kappa (13 m, past the apex): the fan would look
  // clear and the car would Wait. Held at contact, it still blocks h: no Wait.
  const std::size_t car = f.add(kCar, {0, 0}, 0.0, 0.0, {100, 0});
  f.add(kCar, {14.0, 0.0}, kPi, 13.0, {-100, 0});
  Inspection ins;
  const Decision d = f.decide(car, ins);
  CHECK_FALSE(ins.goal_free_now);
  CHECK_FALSE(ins.goal_free_later);
  CHECK_FALSE(ins.waited);
  CHECK(d.behaviour != Behaviour::Wait);
}

TEST_CASE("speed filter drops v > v_max(phi) but keeps the strongest braking") {
  Fixture f;
  f.set("autorvo.free_distance", 1);  // "heading"
  // Car at 5 m/s with a disc 1 m ahead of its front: v_max2 = 0.65, below the whole window.
  const std::size_t car = f.add(kCar, {0, 0}, 0.0, 5.0, {100, 0});
  f.add(kPillar, {3.7 + 1.0 + 0.5, 0}, 0.0, 0.0, {0, 0});
  Inspection ins;
  const Decision d = f.decide(car, ins);
  CHECK(std::abs(ins.v_max2 - 0.65) < 0.01);
  for (const InspectedCandidate& c : ins.candidates) {
    if (c.v > ins.speed_window.lo + 1e-9) CHECK(c.reason == RejectReason::SpeedLimit);
  }
  // Braking from 5 m/s needs ~2.4 m: nothing is safe, so the fallback takes the safest
  // candidate, at the lowest speed.
  CHECK(ins.fallback);
  CHECK(chosen(ins).v == doctest::Approx(ins.speed_window.lo));
  CHECK(d.controls.u_t == doctest::Approx(-1.0));
}

TEST_CASE("cost terms on a tiny case: f1..f5 by hand, normalisation, argmin") {
  Fixture f;
  // Car at 2 m/s, goal straight ahead; a disc beside the path 2.4 m left of the axis.
  const std::size_t car = f.add(kCar, {0, 0}, 0.0, 2.0, {100, 0});
  f.add(kPillar, {1.5, 2.4}, 0.0, 0.0, {1.5, 2.4});
  Inspection ins;
  f.decide(car, ins);
  REQUIRE(ins.feasible_count == 102);
  CHECK(ins.preferred_steer == doctest::Approx(0.0));
  const double v_pref = ins.preferred_speed;
  const double centre_x = 1.45;  // footprint centre of the car at the start

  // The preferred sample (v° clipped to the top 2.25, phi° = 0) drives straight, accelerating
  // at a_max: x moves by (2 + 2.25)/2 * 0.1 = 0.2125 m.
  const InspectedCandidate& pref = ins.candidates[100];
  CHECK(pref.v == doctest::Approx(2.25));
  CHECK(pref.steer == 0.0);
  CHECK(pref.position_tau.x == doctest::Approx(centre_x + 0.2125));
  CHECK(pref.position_tau.y == doctest::Approx(0.0).epsilon(1e-12));
  CHECK(pref.f[0] == doctest::Approx((2.25 - v_pref) * (2.25 - v_pref)));
  CHECK(pref.f[1] == doctest::Approx(0.25));
  // f3: weight 1 + C_car - C_pillar = 4 times the centre distance.
  const Vec2 p = pref.position_tau;
  CHECK(pref.f[2] == doctest::Approx(-4.0 * norm(p - Vec2{1.5, 2.4})));
  // f4: the car's flat side (y = 0.9) is 2.4 - 0.5 - 0.9 = 1.0 m from the disc (< D_cap = 2).
  CHECK(pref.f[3] == doctest::Approx(-1.0));
  CHECK(pref.f[4] == doctest::Approx(100.0 - p.x));

  // Every candidate: f1, f2 by formula; F = sum of weights times normalised terms; argmin.
  const double w[5] = {1.0, 0.5, 0.3, 0.5, 1.0};
  double lo[5], hi[5];
  for (int t = 0; t < 5; ++t) {
    lo[t] = 1e300;
    hi[t] = -1e300;
    for (const InspectedCandidate& c : ins.candidates) {
      lo[t] = std::min(lo[t], c.f[t]);
      hi[t] = std::max(hi[t], c.f[t]);
    }
  }
  double best = 1e300;
  int best_k = -1;
  for (std::size_t k = 0; k < ins.candidates.size(); ++k) {
    const InspectedCandidate& c = ins.candidates[k];
    CHECK(c.f[0] == doctest::Approx((c.v - v_pref) * (c.v - v_pref) + c.steer * c.steer));
    CHECK(c.f[1] == doctest::Approx(std::abs(c.v - 2.0) + std::abs(c.steer)));
    double F = 0.0;
    for (int t = 0; t < 5; ++t)
      F += w[t] * (c.f[t] - lo[t]) / std::max(hi[t] - lo[t], AutoRvoParams{}.normalize_floor);
    CHECK(c.cost == doctest::Approx(F));
    if (F < best) {
      best = F;
      best_k = static_cast<int>(k);
    }
  }
  CHECK(ins.chosen == best_k);

  // f4 is capped at D_cap = 2 m once the disc is far enough.
  Fixture g;
  const std::size_t car2 = g.add(kCar, {0, 0}, 0.0, 2.0, {100, 0});
  g.add(kPillar, {1.5, 4.0}, 0.0, 0.0, {1.5, 4.0});
  g.decide(car2, ins);
  CHECK(ins.candidates[100].f[3] == doctest::Approx(-2.0));
  // An unclamped type weight would be negative for a walker next to a car.
  Fixture h;
  h.set("autorvo.clamp_type_weight", 0);
  h.add(kCar, {0, 0}, 0.0, 0.0, {100, 0});
  const std::size_t walker = h.add(kPillar, {1.5, 4.0}, 0.0, 0.0, {1.5, 40});
  h.decide(walker, ins);
  REQUIRE(ins.neighbours.size() == 1);
  CHECK(ins.neighbours[0].type_weight == doctest::Approx(-2.0));
}

TEST_CASE("decide is deterministic and matches the world's integration of its controls") {
  Fixture f;
  const std::size_t car = f.add(kCar, {0, 0}, 0.3, 4.0, {50, 20}, 0.1);
  f.add(kPillar, {9, 4}, 3.0, 1.0, {-10, 4});
  f.add(kPed, {6, -3}, 1.0, 1.2, {6, 30});
  Inspection a, b;
  const Decision d1 = f.decide(car, a);
  const Decision d2 = f.decide(car, b);
  CHECK(d1.controls.u_t == d2.controls.u_t);
  CHECK(d1.controls.u_phi == d2.controls.u_phi);
  CHECK(a.chosen == b.chosen);
  // The predicted footprint centre at tau is what three world steps produce.
  AgentState s = f.agents[car].state;
  for (int k = 0; k < 3; ++k) s = stepAgent(f.types[kCar], s, d1.controls, 1.0 / 30.0);
  const Vec2 c = footprintCentreOf(f.types[kCar], s);
  CHECK(norm(c - chosen(a).position_tau) < 1e-12);
  // Without an inspection record the decision is the same.
  std::unique_ptr<Method> m = makeAutoRvo();
  const Snapshot snap = f.snap();
  m->prepare(snap);
  const Decision d3 = m->decide(snap, car, nullptr);
  CHECK(d3.controls.u_t == d1.controls.u_t);
  CHECK(d3.controls.u_phi == d1.controls.u_phi);
}

namespace {

// The same controls and label, bit for bit.
bool sameDecision(const Decision& a, const Decision& b) {
  return a.controls.u_t == b.controls.u_t && a.controls.u_phi == b.controls.u_phi &&
         a.controls.heading == b.controls.heading && a.controls.reverse == b.controls.reverse &&
         a.behaviour == b.behaviour;
}

// One agent decided by a fresh method on the world's snapshot with an inspection record (every
// candidate rolled out in full) and without (the filter's shortcuts and the lazy pass).
struct BothWays {
  std::size_t agent = 0;
  Inspection ins;
  bool same = false;
};

std::vector<BothWays> decideBothWays(const World& w) {
  std::unique_ptr<Method> m = makeMethod("autorvo");
  const Snapshot snap = w.snapshot();
  m->prepare(snap);
  std::vector<BothWays> out(w.agents().size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i].agent = i;
    const Decision full = m->decide(snap, i, &out[i].ins);
    const Decision fast = m->decide(snap, i, nullptr);
    out[i].same = sameDecision(full, fast);
  }
  return out;
}

}  // namespace

TEST_CASE("the filter's shortcuts decide exactly as the full rollout on dense committed scenes") {
  // Without an inspection record the filter skips checks and exact separations it can prove
  // irrelevant (bounding circles, the post-tau arc bound); with one it computes everything.
  // Every agent's decision must be bit-identical either way, here in dense traffic, in a
  // bottleneck with walls and in a street with parked cars, at several instants.
  registerAll();
  struct Case {
    const char* scene;
    int steps_between, samples;
  };
  int decisions = 0, differing = 0;
  for (const Case& c : {Case{"dense-200", 60, 3}, Case{"bottleneck", 90, 4},
                        Case{"narrow-street", 90, 4}}) {
    const Scene scene = loadScene(std::string(AUTORVO_SOURCE_DIR) + "/scenes/" + c.scene + ".json",
                                  builtinTypes());
    World w = makeWorld(scene, 1);
    w.setMethod(makeMethod("autorvo"));
    for (int k = 0; k < c.samples; ++k) {
      for (int s = 0; s < c.steps_between; ++s) w.step();
      for (const BothWays& r : decideBothWays(w)) {
        ++decisions;
        differing += r.same ? 0 : 1;
        if (!r.same)
          MESSAGE(c.scene << " agent " << r.agent << ": fallback " << r.ins.fallback << ", relaxed "
                          << r.ins.relaxed << ", feasible " << r.ins.feasible_count);
      }
    }
  }
  CHECK(decisions > 500);
  CHECK(differing == 0);
}

namespace {

// Random autorvo.* settings as the parameter fuzz draws them (a range end, the default or a
// value inside), for `keys` random keys, on top of `params`.
ParamSet randomAutoRvoSettings(ParamSet params, std::mt19937_64& rng, int keys) {
  std::vector<const ParamSpec*> specs;
  for (const ParamSpec& s : ParamTable::instance().all())
    if (s.name.rfind("autorvo.", 0) == 0) specs.push_back(&s);
  const auto unit = [&rng] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  for (int k = 0; k < keys; ++k) {
    const ParamSpec& s = *specs[rng() % specs.size()];
    const double pick = unit();
    double v = s.default_value;
    switch (s.kind) {
      case ParamKind::Bool: v = pick < 0.5 ? 0.0 : 1.0; break;
      case ParamKind::Choice: v = static_cast<double>(rng() % s.choices.size()); break;
      case ParamKind::Int:
        v = pick < 0.3 ? s.min : pick < 0.6 ? s.max : std::round(s.min + unit() * (s.max - s.min));
        break;
      default:
        v = pick < 0.3 ? s.min : pick < 0.6 ? s.max : pick < 0.7 ? s.default_value
                                                    : s.min + unit() * (s.max - s.min);
    }
    const std::optional<std::string> err = params.set(s.name, v);
    REQUIRE_MESSAGE(!err.has_value(), s.name << " = " << v << ": " << err.value_or(""));
  }
  return params;
}

}  // namespace

TEST_CASE("the lazy filter pass decides exactly as the full pass on the suite's families at random settings") {
  // Outside an inspection a filter level rolls every candidate out only up to tau and finishes
  // the rollouts step 8 can need (autorvo_steps.hpp, filterCandidates); an inspection rolls
  // every candidate out in full. Every decision must be bit-identical: generated scenes of
  // every family at development seeds, the defaults and random settings (range ends included:
  // zero weights, normalisation off, the step back, the hold level). AUTORVO_PROPERTY_DECISIONS
  // raises the count (docs/performance.md reports a run of 100,000).
  registerAll();
  const char* env = std::getenv("AUTORVO_PROPERTY_DECISIONS");
  const long wanted = env != nullptr ? std::atol(env) : 3000;
  std::mt19937_64 rng{20261225};
  long decisions = 0, differing = 0, lazy_used = 0;
  for (int round = 0; decisions < wanted; ++round) {
    for (const GeneratorFamily& family : generatorFamilies()) {
      GeneratorRequest req;
      req.family = family.name;
      req.seed = static_cast<std::uint64_t>(1 + round % 50);
      req.density = round % 2 == 0 ? 3.0 : 6.0;
      const GeneratedScene g = generateScene(req);
      World w = makeWorld(g.scene, 1);
      if (round > 0) w.setParams(randomAutoRvoSettings(w.params(), rng, 6));
      w.setMethod(makeMethod("autorvo"));
      const int warm = 15 + static_cast<int>(rng() % 60);
      for (int instant = 0; instant < 3; ++instant) {
        for (int s = 0; s < (instant == 0 ? warm : 15); ++s) w.step();
        for (const BothWays& r : decideBothWays(w)) {
          ++decisions;
          lazy_used += r.ins.feasible_count > 1 ? 1 : 0;
          if (!r.same)
            MESSAGE(family.name << " seed " << req.seed << " round " << round << " agent "
                                << r.agent << ": fallback " << r.ins.fallback << ", relaxed "
                                << r.ins.relaxed << ", feasible " << r.ins.feasible_count);
          differing += r.same ? 0 : 1;
        }
      }
    }
  }
  MESSAGE(decisions << " decisions compared, " << lazy_used << " with more than one feasible candidate");
  CHECK(decisions >= wanted);
  CHECK(lazy_used > decisions / 4);
  CHECK(differing == 0);
}

namespace {

double minPairSeparation(const World& w) {
  double best = std::numeric_limits<double>::infinity();
  const auto& shapes = w.shapes();
  for (std::size_t i = 0; i < shapes.size(); ++i)
    for (std::size_t j = i + 1; j < shapes.size(); ++j)
      best = std::min(best, shapeSeparation(shapes[i], shapes[j]));
  return best;
}

}  // namespace

TEST_CASE("head-on cars both keep right, pass without contact and reach their goals") {
  ensureParams();
  WorldConfig cfg;
  World w(cfg, {carType()}, ParamSet::defaults());
  AgentDef a;
  a.type = "car";
  a.position = {0, 0};
  a.heading = 0.0;
  a.speed = 4.0;
  a.goal = {40, 0};
  AgentDef b = a;
  b.position = {40, 0};
  b.heading = kPi;
  b.goal = {0, 0};
  w.addAgent(a);
  w.addAgent(b);
  w.setMethod(makeAutoRvo());
  double min_sep = std::numeric_limits<double>::infinity();
  bool a_went_right = false, b_went_right = false;
  for (int k = 0; k < 30 * 40; ++k) {
    w.step();
    min_sep = std::min(min_sep, minPairSeparation(w));
    const Agent& A = w.agents()[0];
    const Agent& B = w.agents()[1];
    if (A.state.p.y < -0.3) a_went_right = true;  // A heads +x: right is -y
    if (B.state.p.y > 0.3) b_went_right = true;   // B heads -x: right is +y
  }
  CHECK(min_sep > 0.0);
  CHECK(a_went_right);
  CHECK(b_went_right);
  CHECK(w.agents()[0].reached_goal);
  CHECK(w.agents()[1].reached_goal);
}

TEST_CASE("mixed crossing: cars, a walker and a pillar obstacle stay collision-free") {
  ensureParams();
  WorldConfig cfg;
  World w(cfg, {carType(), pedestrianType(), pillarType(0.5)}, ParamSet::defaults());
  auto add = [&](const char* type, Vec2 pos, double heading, double speed, Vec2 goal) {
    AgentDef d;
    d.type = type;
    d.position = pos;
    d.heading = heading;
    d.speed = speed;
    d.goal = goal;
    w.addAgent(d);
  };
  add("car", {-20, 0}, 0.0, 3.0, {20, 0});
  add("car", {0, -20}, kPi / 2, 3.0, {0, 20});
  add("car", {20, 1.0}, kPi, 3.0, {-20, 1.0});
  add("pedestrian", {-3, 8}, -kPi / 2, 1.0, {-3, -10});
  Polygon box;
  box.vertices = {{6, -6}, {8, -6}, {8, -4}, {6, -4}};
  w.addObstacle(box);
  w.setMethod(makeAutoRvo());
  double min_sep = std::numeric_limits<double>::infinity();
  double min_obstacle = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 30 * 30; ++k) {
    w.step();
    min_sep = std::min(min_sep, minPairSeparation(w));
    for (const PlacedShape& s : w.shapes())
      min_obstacle = std::min(min_obstacle, shapePolygonSignedDistance(s, box));
  }
  CHECK(min_sep > 0.0);
  CHECK(min_obstacle > 0.0);
  int arrived = 0;
  for (const Agent& a : w.agents()) arrived += a.reached_goal ? 1 : 0;
  CHECK(arrived >= 3);
}

namespace {
// A car with its nose 0.3 m from a wall and its goal behind it on the left: forward, no arc has
// room, so only backing out can free it.
struct BoxedInCar {
  World world;
  Polygon wall;
  explicit BoxedInCar(bool reverse, double v_reverse)
      : world(WorldConfig{}, {withReverse(carType(), v_reverse)}, params(reverse)) {
    wall.vertices = {{4.0, -6.0}, {5.0, -6.0}, {5.0, 6.0}, {4.0, 6.0}};
    world.addObstacle(wall);
    AgentDef a;
    a.type = "car";
    a.position = {4.0 - 0.3 - 4.5 / 2, 0.0};  // footprint centre: body front 0.3 m off the wall
    a.heading = 0.0;
    a.speed = 0.0;
    a.goal = {-12.0, 8.0};
    world.addAgent(a);
    world.setMethod(makeAutoRvo());
  }
  static AgentType withReverse(AgentType t, double v) {
    t.v_reverse = v;
    return t;
  }
  static ParamSet params(bool reverse) {
    ensureParams();
    ParamSet p = ParamSet::defaults();
    REQUIRE_FALSE(p.set("autorvo.reverse", reverse ? 1.0 : 0.0));
    return p;
  }
};
}  // namespace

TEST_CASE("a car boxed in against a wall backs out and reaches its goal behind it") {
  BoxedInCar box(true, 2.0);
  double min_obstacle = std::numeric_limits<double>::infinity();
  double min_v = 0.0;
  bool labelled_reverse = false;
  for (int k = 0; k < 30 * 40 && !box.world.agents()[0].reached_goal; ++k) {
    box.world.step();
    const Agent& a = box.world.agents()[0];
    min_v = std::min(min_v, a.state.v);
    labelled_reverse = labelled_reverse || a.behaviour == Behaviour::Reverse;
    min_obstacle = std::min(min_obstacle, shapePolygonSignedDistance(box.world.shapes()[0], box.wall));
  }
  CHECK(min_v < -0.3);      // it really drove backwards
  CHECK(min_v >= -2.0);     // within the type's v_reverse
  CHECK(labelled_reverse);
  CHECK(min_obstacle > 0.0);
  CHECK(box.world.agents()[0].reached_goal);
}

TEST_CASE("without reverse (the paper's cars) the boxed-in car stays stuck") {
  for (const bool reverse : {false, true}) {
    BoxedInCar box(reverse, reverse ? 0.0 : 2.0);  // parameter off, or a type that cannot reverse
    for (int k = 0; k < 30 * 20; ++k) box.world.step();
    CHECK(box.world.agents()[0].state.v >= 0.0);
    CHECK_FALSE(box.world.agents()[0].reached_goal);
  }
}

namespace {
// A car parked bumper to bumper between two others, `gap` m from each (inside the 0.05 m
// vehicle margin when gap < 0.05), with its goal straight ahead beyond the front car.
struct ParkedInCar {
  World world;
  explicit ParkedInCar(double gap)
      : world(WorldConfig{}, {BoxedInCar::withReverse(carType(), 2.0)}, BoxedInCar::params(true)) {
    const double length = 3.7 + 0.8;
    for (const double x : {0.0, length + gap, -(length + gap)}) {
      AgentDef a;
      a.type = "car";
      a.position = {x, 0.0};
      a.heading = 0.0;
      a.goal = x == 0.0 ? Vec2{30.0, 0.0} : Vec2{x, 0.0};  // the parked ones hold their place
      world.addAgent(a);
    }
    world.setMethod(makeAutoRvo());
  }
  double separation(std::size_t other) const {
    return shapeSeparation(world.shapes()[0], world.shapes()[other]);
  }
};
}  // namespace

TEST_CASE("a car parked in inside the margin never gets closer to either neighbour") {
  // No sample keeps the margin here, so the hold level and the fallback decide. Before the
  // exact stop, the grid speed nearest zero (forward, then back) ratcheted such a car into its
  // neighbour; the roundabout scene measured 0.13 m over 35 s.
  ParkedInCar park(0.02);
  const double front0 = park.separation(1), rear0 = park.separation(2);
  REQUIRE(front0 == doctest::Approx(0.02).epsilon(1e-3));
  REQUIRE(rear0 == doctest::Approx(0.02).epsilon(1e-3));
  double front = front0, rear = rear0;
  for (int k = 0; k < 30 * 20; ++k) {
    park.world.step();
    front = std::min(front, park.separation(1));
    rear = std::min(rear, park.separation(2));
  }
  CHECK(front >= front0 - 1e-4);
  CHECK(rear >= rear0 - 1e-4);
}

TEST_CASE("a car backing out of a box stops short of the car parked behind it") {
  // Backing is checked like driving forward, with the reverse gear's slower stop (a_max, not
  // b_max) and reverse_margin on top of the vehicle margin.
  BoxedInCar box(true, 2.0);
  AgentDef parked;
  parked.type = "car";
  parked.position = {box.world.agents()[0].state.p.x + 1.45 - 4.5 - 2.0, 0.0};  // 2 m behind
  parked.heading = 0.0;
  parked.goal = parked.position;
  box.world.addAgent(parked);
  REQUIRE(shapeSeparation(box.world.shapes()[0], box.world.shapes()[1]) ==
          doctest::Approx(2.0).epsilon(1e-3));
  double closest = std::numeric_limits<double>::infinity();
  double min_v = 0.0;
  for (int k = 0; k < 30 * 20; ++k) {
    box.world.step();
    closest = std::min(closest, shapeSeparation(box.world.shapes()[0], box.world.shapes()[1]));
    min_v = std::min(min_v, box.world.agents()[0].state.v);
  }
  CHECK(min_v < -0.3);       // it did back up towards the parked car
  CHECK(closest > 0.05);     // and kept the vehicle margin
}

TEST_CASE("a car backing after a car that drives away stops short when that car stops") {
  // The soak's contacts: a backing vehicle follows a receding neighbour on its constant-speed
  // prediction and cannot stop (at the reverse gear's slower rate) when the neighbour brakes.
  // The backward v_max2 (autorvo.reverse_reaction_time) bounds |v| by the free road behind now.
  for (const double reaction : {0.25, 0.0}) {
    BoxedInCar box(true, 2.0);
    ParamSet params = box.world.params();
    REQUIRE_FALSE(params.set("autorvo.reverse_reaction_time", reaction));
    REQUIRE_FALSE(params.set("autorvo.predict_braking", 0.0));  // the rule alone
    box.world.setParams(params);
    AgentDef leaver;
    leaver.type = "car";
    leaver.heading = kPi;  // facing away from the boxed-in car's rear
    leaver.position = {box.world.agents()[0].state.p.x + 1.45 - 4.5 - 0.6, 0.0};
    leaver.goal = {leaver.position.x - 4.0, 0.0};  // drives off and stops 4 m on
    box.world.addAgent(leaver);
    const double start = shapeSeparation(box.world.shapes()[0], box.world.shapes()[1]);
    double closest = std::numeric_limits<double>::infinity();
    double min_v = 0.0;
    for (int k = 0; k < 30 * 15; ++k) {
      box.world.step();
      closest = std::min(closest, shapeSeparation(box.world.shapes()[0], box.world.shapes()[1]));
      min_v = std::min(min_v, box.world.agents()[0].state.v);
    }
    MESSAGE("reverse_reaction_time " << reaction << ": start " << start << " m, closest "
                                     << closest << " m, fastest backing " << min_v << " m/s");
    CHECK(min_v < -0.3);  // it did follow the leaving car
    if (reaction > 0.0)
      CHECK(closest > 0.05);  // keeps the vehicle margin
    else
      CHECK(closest < 0.05);  // the scenario is a real test: without the limit it closes in
  }
}

TEST_CASE("a car whose goal is inside its turning circle drives straight, then turns onto it") {
  // Without the orbit breaker the footprint centre circles such a goal for good.
  for (const bool breaker : {true, false}) {
    ensureParams();
    ParamSet params = ParamSet::defaults();
    REQUIRE_FALSE(params.set("autorvo.orbit_breaker", breaker ? 1.0 : 0.0));
    const AgentType car = carType();
    World w(WorldConfig{}, {car}, params);
    AgentDef a;
    a.type = "car";
    a.position = {0.0, 0.0};
    a.heading = 0.0;
    a.speed = 3.0;
    const double radius = car.wheelbase / std::tan(car.phi_max);
    a.goal = {car.footprintCentre().x, 0.8 * radius};  // well inside the left turning circle
    a.goal_tolerance = 0.5;
    w.addAgent(a);
    w.setMethod(makeAutoRvo());
    {
      const Inspection ins = inspectAgent(w, 0);
      CHECK(ins.orbit_breaker == breaker);
      if (breaker) CHECK(ins.preferred_steer == 0.0);
    }
    for (int k = 0; k < 30 * 40 && !w.agents()[0].reached_goal; ++k) w.step();
    CHECK(w.agents()[0].reached_goal == breaker);
  }
}

TEST_CASE("a car beside a wall with its goal behind it turns round instead of standing") {
  // Any forward motion first takes it farther from the goal, so the distance term f5 rated
  // standing still best (the bottleneck's bicycle stood beside the wall for 75 s).
  for (const double angle : {2.6179938779914944, kPi}) {  // the default, and never
    // Pure pursuit turns it right, into the wall; it must take the left lock round.
    ensureParams();
    ParamSet params = ParamSet::defaults();
    REQUIRE_FALSE(params.set("autorvo.turn_round_angle", angle));
    World w(WorldConfig{}, {carType()}, params);
    w.addObstacle(Polygon{{{1.6, -40}, {2.6, -40}, {2.6, 40}, {1.6, 40}}});  // on its right
    AgentDef a;
    a.type = "car";
    a.position = {0.0, 0.0};
    a.heading = 0.5 * kPi;  // north, parallel to the wall
    a.goal = {0.3, -25.0};  // behind it, a little to the wall's side
    a.goal_tolerance = 1.5;
    w.addAgent(a);
    w.setMethod(makeAutoRvo());
    for (int k = 0; k < 30 * 40 && !w.agents()[0].reached_goal; ++k) w.step();
    CHECK(w.agents()[0].reached_goal == (angle < kPi));
  }
}

TEST_CASE("roadmap: a walker whose goal is behind a wall goes round through the gap") {
  for (const bool roadmap : {true, false}) {
    ensureParams();
    ParamSet params = ParamSet::defaults();
    REQUIRE_FALSE(params.set("autorvo.roadmap", roadmap ? 1.0 : 0.0));
    World w(WorldConfig{}, {pedestrianType()}, params);
    w.addObstacle(Polygon{{{0, 1.5}, {1, 1.5}, {1, 20}, {0, 20}}});
    w.addObstacle(Polygon{{{0, -20}, {1, -20}, {1, -1.5}, {0, -1.5}}});
    AgentDef a;
    a.type = pedestrianType().name;
    a.position = {-3.0, 6.0};
    a.goal = {4.0, 6.0};
    a.goal_tolerance = 0.5;
    w.addAgent(a);
    w.setMethod(makeAutoRvo());
    {
      // The inspector shows where h aims: the gap's corner with the roadmap, the goal without.
      const Inspection ins = inspectAgent(w, 0);
      if (roadmap) {
        CHECK(ins.path_remaining > 1.0);
        CHECK(ins.target.x < 0.0);                 // a corner on the walker's side of the wall
        CHECK(std::abs(ins.target.y) < 2.0);       // beside the gap (|y| < 1.5 + clearance)
      } else {
        CHECK(ins.path_remaining == 0.0);
        CHECK(norm(ins.target - a.goal) < 1e-12);
      }
    }
    double closest_wall = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 30 * 40 && !w.agents()[0].reached_goal; ++k) {
      w.step();
      for (const Polygon& wall : w.obstacles())
        closest_wall = std::min(closest_wall, shapePolygonSignedDistance(w.shapes()[0], wall));
    }
    CHECK(closest_wall > 0.0);
    // The paper's local rule walks into the wall and stays there; the roadmap finds the gap.
    CHECK(w.agents()[0].reached_goal == roadmap);
  }
}

namespace {
// Two cars stopped nose to nose (0.3 m apart) in a corridor between two walls, each with its
// goal 20 m beyond the other: neither has a forward arc with reverse_trigger of free road.
struct NoseToNose {
  World world;
  std::vector<Polygon> walls;
  NoseToNose(bool live, double half_width)
      : world(WorldConfig{}, {BoxedInCar::withReverse(carType(), 2.0)}, params(live)) {
    for (const double side : {-1.0, 1.0}) {
      Polygon wall;
      const double y0 = side * half_width, y1 = side * (half_width + 1.0);
      wall.vertices = {{-30.0, std::min(y0, y1)}, {30.0, std::min(y0, y1)},
                       {30.0, std::max(y0, y1)}, {-30.0, std::max(y0, y1)}};
      world.addObstacle(wall);
      walls.push_back(wall);
    }
    for (const double dir : {1.0, -1.0}) {
      AgentDef a;
      a.type = "car";
      a.position = {-dir * (0.15 + 4.5 / 2), 0.0};  // footprint centres: noses 0.3 m apart
      a.heading = dir > 0.0 ? 0.0 : kPi;
      a.goal = {dir * 20.0, 0.0};
      a.goal_tolerance = 1.5;
      world.addAgent(a);
    }
    world.setMethod(makeAutoRvo());
  }
  static ParamSet params(bool live) {
    ParamSet p = BoxedInCar::params(true);
    REQUIRE_FALSE(p.set("autorvo.liveness", live ? 1.0 : 0.0));
    return p;
  }
};
}  // namespace

namespace {
struct NoseToNoseRun {
  bool both_backing = false;  // both backing (v < -0.05 m/s) in the same step, at some point
  bool backed[2] = {false, false};
  bool at_goal[2] = {false, false};
  double seconds = 0.0;       // until both were at their goals (or the 60 s limit)
  double min_sep = std::numeric_limits<double>::infinity();
  double min_obstacle = std::numeric_limits<double>::infinity();
};
NoseToNoseRun runNoseToNose(NoseToNose& nn) {
  NoseToNoseRun r;
  int k = 0;
  for (; k < 30 * 60; ++k) {
    nn.world.step();
    const auto& ag = nn.world.agents();
    const bool b0 = ag[0].state.v < -0.05, b1 = ag[1].state.v < -0.05;
    r.backed[0] = r.backed[0] || b0;
    r.backed[1] = r.backed[1] || b1;
    r.both_backing = r.both_backing || (b0 && b1);
    r.min_sep = std::min(r.min_sep, shapeSeparation(nn.world.shapes()[0], nn.world.shapes()[1]));
    for (std::size_t i = 0; i < 2; ++i)
      for (const Polygon& wall : nn.walls)
        r.min_obstacle =
            std::min(r.min_obstacle, shapePolygonSignedDistance(nn.world.shapes()[i], wall));
    if (ag[0].reached_goal && ag[1].reached_goal) break;
  }
  r.at_goal[0] = nn.world.agents()[0].reached_goal;
  r.at_goal[1] = nn.world.agents()[1].reached_goal;
  r.seconds = (k + 1) / 30.0;
  return r;
}
}  // namespace

TEST_CASE("two cars nose to nose in a corridor: with liveness they get through, without they back out together for good") {
  // The livelock of issue 3 in its simplest form: both back out at once, meet again and repeat.
  // The head-on yield rule that fixed it (reverse_yield) went on 2026-12-24: the liveness
  // mechanism's rank makes one of the stuck pair give way (docs/autorvo-method.md, "Liveness").
  for (const bool live : {true, false}) {
    NoseToNose nn(live, 4.0);  // an 8 m corridor
    const NoseToNoseRun r = runNoseToNose(nn);
    MESSAGE("liveness " << live << ": both backing " << r.both_backing << ", backed "
                        << r.backed[0] << r.backed[1] << ", at goal " << r.at_goal[0]
                        << r.at_goal[1] << " after " << r.seconds << " s");
    CHECK(r.min_sep > 0.05);
    CHECK(r.min_obstacle > 0.0);
    if (live) {
      CHECK(r.at_goal[0]);
      CHECK(r.at_goal[1]);
    } else {
      CHECK_FALSE((r.at_goal[0] && r.at_goal[1]));
    }
  }
}

TEST_CASE("a stopped car with its wheels locked towards a tricycle behind it unwinds them and drives off") {
  // The two-agent gridlock of dense-200 (t = 60 s at 6cd4cf9, states copied): the car stands at
  // right lock with the tricycle's nose at its right flank, so every arc it can reach within tau
  // swings the flank into the tricycle, and f2 keeps the wheels where they are; the tricycle
  // waits for the car. Both stood still for 50 s. Standing, the car turns its wheels towards a
  // clear arc (autorvo.stand_unwind) and drives off; the tricycle follows.
  ensureParams();
  for (const bool unwind : {true, false}) {
    WorldConfig cfg;
    cfg.bounds_min = {-60, -60};
    cfg.bounds_max = {60, 60};
    ParamSet params = ParamSet::defaults();
    REQUIRE_FALSE(params.set("autorvo.stand_unwind", unwind ? 1.0 : 0.0));
    World w(cfg, builtinTypes(), params);
    w.setMethod(makeAutoRvo());
    AgentDef car, trike;
    car.id = 10;
    car.type = "car";
    car.position = {20.0, -21.0};
    car.goal = {-10.428, 47.0};
    car.goal_tolerance = 1.5;
    trike.id = 101;
    trike.type = "tricycle";
    trike.position = {26.0, -22.0};
    trike.goal = {-47.0, -21.224};
    trike.goal_tolerance = 1.2;
    w.addAgent(car);
    w.addAgent(trike);
    AgentState sc{{21.3834, -22.6805}, 2.35945, 0.0, -0.550865};
    AgentState st{{23.8506, -22.2203}, 2.80303, 0.0, -0.334279};
    REQUIRE(w.setAgentDynamics(10, sc, Controls{}, false));
    REQUIRE(w.setAgentDynamics(101, st, Controls{}, false));
    const Inspection first = inspectAgent(w, 0);
    if (unwind) {
      // The car turns its wheels left of where they are, standing.
      CHECK(first.unwind_steer > sc.phi + 0.1);
      CHECK(chosen(first).v == 0.0);
      // The wheels are commanded left of where they are (u_phi is the steering over phi_max).
      double phi_max = 0.0;
      for (const AgentType& t : builtinTypes())
        if (t.name == "car") phi_max = t.phi_max;
      REQUIRE(phi_max > 0.0);
      CHECK(first.controls.u_phi * phi_max > sc.phi + 0.05);
    } else {
      CHECK(std::isnan(first.unwind_steer));
    }
    double moved_car = 0.0, moved_trike = 0.0;
    double min_sep = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 30 * 20; ++k) {
      w.step();
      const auto& ag = w.agents();
      moved_car = std::max(moved_car, norm(ag[0].state.p - sc.p));
      moved_trike = std::max(moved_trike, norm(ag[1].state.p - st.p));
      min_sep = std::min(min_sep, minPairSeparation(w));
    }
    MESSAGE("stand_unwind " << unwind << ": car moved " << moved_car << " m, tricycle "
                            << moved_trike << " m in 20 s, min separation " << min_sep);
    CHECK(min_sep > 0.0);
    if (unwind) {
      CHECK(moved_car > 20.0);
      CHECK(moved_trike > 20.0);
    } else {
      CHECK(moved_car < 0.5);
      CHECK(moved_trike < 0.5);
    }
  }
}

TEST_CASE("predict_braking only adds checks: on dense-200 it keeps a subset of the samples") {
  // The braking copies are filter-only slots: with them a sample is kept only if it is safe
  // against the held prediction too, so at the same filter level the kept set can only
  // shrink; the neighbours the fan spaces and costs see are the same.
  registerAll();
  const Scene scene =
      loadScene(std::string(AUTORVO_SOURCE_DIR) + "/scenes/dense-200.json", builtinTypes());
  World w = makeWorld(scene, 1);
  w.setMethod(makeMethod("autorvo"));
  int compared = 0, lost = 0;
  for (int k = 0; k < 3; ++k) {
    for (int s = 0; s < 60; ++s) w.step();
    ParamSet off = w.params();  // constant controls only
    REQUIRE_FALSE(off.set("autorvo.predict_braking", 0.0));
    ParamSet on = off;
    REQUIRE_FALSE(on.set("autorvo.predict_braking", 1.0));
    Snapshot snap = w.snapshot();
    snap.params = &off;
    std::unique_ptr<Method> held = makeMethod("autorvo");
    held->prepare(snap);
    Snapshot snap_on = snap;
    snap_on.params = &on;
    std::unique_ptr<Method> both = makeMethod("autorvo");
    both->prepare(snap_on);
    for (std::size_t i = 0; i < w.agents().size(); ++i) {
      Inspection a, b;
      held->decide(snap, i, &a);
      both->decide(snap_on, i, &b);
      REQUIRE(a.neighbours.size() == b.neighbours.size());
      REQUIRE(a.candidates.size() == b.candidates.size());
      if (a.relaxed != b.relaxed || a.fallback || b.fallback) continue;
      ++compared;
      for (std::size_t c = 0; c < a.candidates.size(); ++c) {
        if (b.candidates[c].feasible) CHECK(a.candidates[c].feasible);
        lost += a.candidates[c].feasible && !b.candidates[c].feasible;
      }
    }
  }
  MESSAGE(compared << " decisions compared, " << lost << " samples lost to the braking check");
  CHECK(compared > 300);
  CHECK(lost > 0);
}

TEST_CASE("detour_clearance: narrow-street's two-car standoff resolves, at half width it does not") {
  // docs/cases/narrow-street-standoff.json: two cars left nose to nose (1.3 m apart sideways)
  // in an otherwise empty street, cut from narrow-street at t = 64 s. At the paper's half width
  // d° grazes the other car, the filter keeps them apart and they follow each other back and
  // forth (88 s and more); 0.6 m more and both pass in about 18 s.
  registerAll();
  for (const double clearance : {0.0, 0.6}) {
    CAPTURE(clearance);
    Scene scene = loadCase("narrow-street-standoff");
    REQUIRE(scene.agents.size() == 2);
    REQUIRE_FALSE(scene.params.set("autorvo.detour_clearance", clearance));
    REQUIRE_FALSE(scene.params.set("autorvo.liveness", 0.0));  // the rule alone
    World w = makeWorld(scene, 1);
    w.setMethod(makeMethod("autorvo"));
    double closest = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 750 && !w.agents().empty(); ++k) {  // 25 s
      w.step();
      closest = std::min(closest, minPairSeparation(w));
    }
    CHECK(closest > 0.0);
    if (clearance > 0.0)
      CHECK(w.agents().empty());  // both at their goals (removed there)
    else
      CHECK(w.agents().size() == 2);
  }
}

TEST_CASE("contact escape: two cars 5 mm into each other side by side drive off") {
  // After an emergency (or in a scene authored so) two bodies can be a few mm inside each other
  // (dense-200: a tricycle and a car stood 72 s that way). The free distance l then was 0 in
  // every direction, every speed limit 0, and the only sample left was standing, for good. A
  // body in contact blocks only motions that close on it, and the filter still keeps every
  // separation (no parameter since 2026-12-25: it was a switch to freeze).
  ensureParams();
  {
    ParamSet p = ParamSet::defaults();
    World w(WorldConfig{}, {carType()}, p);
    for (const double y : {0.0, 1.795}) {  // widths 1.8 m: 5 mm overlap
      AgentDef a;
      a.type = "car";
      a.position = {0.0, y};
      a.heading = 0.0;
      a.goal = {40.0, y};
      w.addAgent(a);
    }
    w.setMethod(makeAutoRvo());
    const double sep0 = shapeSeparation(w.shapes()[0], w.shapes()[1]);
    REQUIRE(sep0 < 0.0);
    REQUIRE(sep0 > -0.01);
    double closest = sep0, travelled = 0.0;
    for (int k = 0; k < 30 * 10; ++k) {
      w.step();
      if (w.agents().size() < 2) break;
      closest = std::min(closest, shapeSeparation(w.shapes()[0], w.shapes()[1]));
      travelled = std::min(w.agents()[0].state.p.x, w.agents()[1].state.p.x);
    }
    CHECK(travelled > 10.0);         // both on their way
    CHECK(closest >= sep0 - 1e-3);  // and never deeper into each other
  }
}

TEST_CASE("bottleneck wall end: the walker steps back and all five get through, with liveness or without") {
  // docs/cases/bottleneck-wall-end.json: a car stopped with its nose at the wall end and its
  // wheels at full lock, a walker pinned behind it, three riders beside. The walker's +-90
  // degree window holds only the car and the riders; ped_step_back samples the whole circle, so
  // it steps back and the car can back out (reverse_unwind turns its wheels to a steering with
  // room behind). Liveness gets them through as well; without either three of the five stand.
  registerAll();
  struct Setting {
    bool liveness, step_back;
  };
  for (const Setting s : {Setting{true, true}, Setting{false, true}, Setting{true, false},
                          Setting{false, false}}) {
    CAPTURE(s.liveness);
    CAPTURE(s.step_back);
    Scene scene = loadCase("bottleneck-wall-end");
    REQUIRE(scene.agents.size() == 5);
    REQUIRE_FALSE(scene.params.set("autorvo.liveness", s.liveness ? 1.0 : 0.0));
    REQUIRE_FALSE(scene.params.set("autorvo.ped_step_back", s.step_back ? 1.0 : 0.0));
    World w = makeWorld(scene, 1);
    w.setMethod(makeMethod("autorvo"));
    double closest = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 30 * 60 && !w.agents().empty(); ++k) {
      w.step();
      closest = std::min(closest, minPairSeparation(w));
    }
    CHECK(closest > 0.0);
    if (s.liveness || s.step_back)
      CHECK(w.agents().empty());  // all at their goals (removed there)
    else
      CHECK(w.agents().size() >= 2);
  }
}

TEST_CASE("parked tricycle: a car nosed against a tricycle parked at its goal gets there, with liveness or without") {
  // docs/cases/parked-tricycle.json (cut from traffic-2): the car's goal is 95 degrees to its
  // left behind the parked tricycle. The forward arcs that have room lead away from the goal, so
  // the backing-out rule of "no roomy arc" never fires, and with f5 in the cost standing rates
  // best (the car stood 32 s). Liveness makes the tricycle make way (the car arrives at 44 s);
  // without it, turning round standing (turn_round_standing_angle) leaves f5 out, the car
  // moves, and backing out takes it from there (at 22 s). (A rule of its own for this picture,
  // reverse_static, went on 2026-12-25: the ablation in docs/autorvo-method.md.)
  registerAll();
  for (const bool liveness : {true, false}) {
    CAPTURE(liveness);
    Scene scene = loadCase("parked-tricycle");
    REQUIRE(scene.agents.size() == 2);
    REQUIRE_FALSE(scene.params.set("autorvo.liveness", liveness ? 1.0 : 0.0));
    World w = makeWorld(scene, 1);
    w.setMethod(makeMethod("autorvo"));
    double closest = std::numeric_limits<double>::infinity();
    bool car_arrived = false;
    for (int k = 0; k < 30 * 60; ++k) {
      w.step();
      closest = std::min(closest, minPairSeparation(w));
      car_arrived = car_arrived || w.agents()[0].reached_goal;
    }
    CHECK(closest > 0.0);
    CHECK(car_arrived);
  }
}

TEST_CASE("safety shield: two walkers stepping back face to face in the same instant stay apart") {
  // docs/cases/soak-walkers-turn.json (76 agents cut from the soak scene): walkers 7 and 57 both
  // step back at t = 1.73 s (the case cut at 1.7 s: in its next control step). Each checks its own turned shape against the other's shape as it
  // stands; before the safety shield the two turned shapes overlapped by 3.3 cm without
  // ped_turn_guard. The shield checks every pair's joint outcome, so neither the guard nor
  // predict_braking is needed for it.
  registerAll();
  for (const bool guard : {false, true})
    for (const bool braking : {false, true}) {
      CAPTURE(guard);
      CAPTURE(braking);
      // Cut at 1.7 s, so what the vehicles decide before it does not move the instant.
      Scene scene = loadCase("soak-walkers-turn-at-1.7s");
      REQUIRE_FALSE(scene.params.set("autorvo.ped_step_back", 1.0));
      REQUIRE_FALSE(scene.params.set("autorvo.ped_turn_guard", guard ? 1.0 : 0.0));
      REQUIRE_FALSE(scene.params.set("autorvo.predict_braking", braking ? 1.0 : 0.0));
      World w = makeWorld(scene, 1);
      w.setMethod(makeMethod("autorvo"));
      double closest = std::numeric_limits<double>::infinity();
      for (int k = 0; k < 30 * 3; ++k) {
        w.step();
        closest = std::min(closest, minPairSeparation(w));
      }
      CHECK(closest > 0.0);
      if (!guard) CHECK(w.safetyBrakes() > 0);  // the shield, not luck, kept them apart
    }
}

TEST_CASE("ped_fan_follows_goal: a walker facing away from its gap along a wall turns to it") {
  // bottleneck (d = 0.51): a walker pushed 8 m up the wall faced north with its route's corner
  // behind it; its fan about the heading saw only the way north, and it stood there for good.
  // "obstacles" (the default) and "always" turn it (the wall is within its range); "off" not.
  for (const int mode : {0, 1, 2}) {
    CAPTURE(mode);
    const bool follows = mode != 0;
    ensureParams();
    ParamSet params = ParamSet::defaults();
    REQUIRE_FALSE(params.set("autorvo.ped_fan_follows_goal", mode));
    World w(WorldConfig{}, {pedestrianType()}, params);
    w.addObstacle(Polygon{{{-0.5, 3}, {0.5, 3}, {0.5, 23}, {-0.5, 23}}});
    w.addObstacle(Polygon{{{-0.5, -23}, {0.5, -23}, {0.5, -3}, {-0.5, -3}}});
    AgentDef a;
    a.type = pedestrianType().name;
    a.position = {-1.9, 11.0};
    a.heading = 0.5 * kPi + 0.04;  // facing north, the gap 8 m south
    a.goal = {20.0, 4.3};
    a.goal_tolerance = 0.5;
    w.addAgent(a);
    w.setMethod(makeAutoRvo());
    const Inspection ins = inspectAgent(w, 0);
    REQUIRE(ins.target.y < 3.5);  // the roadmap aims at the gap's corner
    // d° points down the wall towards the corner, or up the wall away from it.
    CHECK((std::sin(ins.preferred_direction) < 0.0) == follows);
    for (int k = 0; k < 30 * 40 && !w.agents()[0].reached_goal; ++k) w.step();
    CHECK(w.agents()[0].reached_goal == follows);
  }
}

TEST_CASE("ped_fan_follows_goal obstacles: in open space a standing walker's fan stays about its heading") {
  // The validation clips have no obstacles: there only "always" turns a fan (it moved the
  // entropy off the real walkers, docs/validation.md).
  for (const int mode : {1, 2}) {
    CAPTURE(mode);
    ensureParams();
    ParamSet params = ParamSet::defaults();
    REQUIRE_FALSE(params.set("autorvo.ped_fan_follows_goal", mode));
    World w(WorldConfig{}, {pedestrianType()}, params);
    AgentDef a;
    a.type = pedestrianType().name;
    a.position = {0.0, 0.0};
    a.heading = 0.5 * kPi;  // north; the goal is 150 degrees to its left, beyond the fan
    a.goal = {10.0 * std::cos(0.5 * kPi + 2.618), 10.0 * std::sin(0.5 * kPi + 2.618)};
    w.addAgent(a);
    w.setMethod(makeAutoRvo());
    const Inspection ins = inspectAgent(w, 0);
    if (mode == 2)
      CHECK(std::abs(wrapAngle(ins.fan.heading - (0.5 * kPi + 2.618))) < 1e-6);
    else
      CHECK(ins.fan.heading == doctest::Approx(0.5 * kPi));
  }
}

TEST_CASE("kappa_follow: a car with a car ahead on its goal's side waits and turns in behind it") {
  // traffic-6: car 4's goal lay far to its left, past its steering range, and car 3 drove ahead
  // of it on that side at its speed. Held still for kappa = 1 s, car 4 still saw h blocked, so
  // it detoured the other way and was led 20 m off beside car 3. Here car 0's goal is 74
  // degrees left; car 1 is ahead on the left at the same 3 m/s.
  for (const double kf : {0.0, 3.0}) {
    CAPTURE(kf);
    ensureParams();
    ParamSet params = ParamSet::defaults();
    REQUIRE_FALSE(params.set("autorvo.kappa_follow", kf));
    World w(WorldConfig{}, {carType()}, params);
    AgentDef a;
    a.type = "car";
    a.position = {0.0, 0.0};
    a.heading = 0.0;
    a.speed = 3.0;
    a.goal = {10.0, 30.0};
    a.goal_tolerance = 1.5;
    w.addAgent(a);
    AgentDef b = a;
    b.position = {5.0, 2.6};
    b.goal = {80.0, 2.6};
    w.addAgent(b);
    w.setMethod(makeAutoRvo());
    const Inspection ins = inspectAgent(w, 0);
    CHECK_FALSE(ins.goal_free_now);
    CHECK_FALSE(ins.goal_free_later);  // at kappa car 1 still blocks the left
    CHECK(ins.fell_in_behind == (kf > 0.0));
    CHECK(ins.waited == (kf > 0.0));
    double east = -1e9, arrived = -1.0;
    double closest = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 30 * 30 && arrived < 0.0; ++k) {
      w.step();
      closest = std::min(closest, minPairSeparation(w));
      for (const Agent& g : w.agents())
        if (g.id == 0) {
          east = std::max(east, g.state.p.x);
          if (g.reached_goal) arrived = w.time();
        }
    }
    CHECK(closest > 0.0);
    REQUIRE(arrived > 0.0);
    if (kf > 0.0) {
      CHECK(east < 11.0);  // it turned in behind car 1
      CHECK(arrived < 16.0);
    } else {
      CHECK(east > 15.0);  // led past its goal's x beside car 1
      CHECK(arrived > 17.0);
    }
  }
}

TEST_CASE("turn_round_standing_angle: a standing car with its goal 130 degrees behind turns round") {
  // Standing, a car samples only [0, a_max tau]; every forward sample takes it away from a goal
  // behind, and f5's millimetres, normalised, outweigh f1's pull towards v° (traffic-1: a
  // tricycle stood 38 s). Below 150 degrees turn_round_angle did not apply.
  for (const double angle : {kPi / 2, kPi}) {
    CAPTURE(angle);
    ensureParams();
    ParamSet params = ParamSet::defaults();
    REQUIRE_FALSE(params.set("autorvo.turn_round_standing_angle", angle));
    World w(WorldConfig{}, {carType()}, params);
    AgentDef a;
    a.type = "car";
    a.position = {0.0, 0.0};
    a.heading = 0.5 * kPi;
    const double goal_dir = 0.5 * kPi + 130.0 * kPi / 180.0;
    a.goal = {12.0 * std::cos(goal_dir), 12.0 * std::sin(goal_dir)};
    a.goal_tolerance = 1.5;
    w.addAgent(a);
    w.setMethod(makeAutoRvo());
    for (int k = 0; k < 30 * 30 && !w.agents()[0].reached_goal; ++k) w.step();
    CHECK(w.agents()[0].reached_goal == (angle < kPi));
  }
}

TEST_CASE("profile paper turns every rule beyond the paper off, whatever its own setting") {
  ensureParams();
  ParamSet params = ParamSet::defaults();
  REQUIRE_FALSE(params.set("autorvo.reverse", 1.0));
  REQUIRE_FALSE(params.set("autorvo.liveness", 1.0));
  const AutoRvoParams def = AutoRvoParams::from(&params);
  CHECK_FALSE(def.paper_profile);
  CHECK(def.reverse);
  CHECK(def.liveness);
  CHECK(def.roadmap);
  CHECK(def.turn_in);
  REQUIRE_FALSE(params.set("autorvo.profile", 1.0));
  const AutoRvoParams paper = AutoRvoParams::from(&params);
  CHECK(paper.paper_profile);
  CHECK_FALSE(paper.reverse);
  CHECK_FALSE(paper.liveness);
  CHECK_FALSE(paper.roadmap);
  CHECK_FALSE(paper.hold_level);
  CHECK_FALSE(paper.ped_step_back);
  CHECK(paper.detour_clearance == 0.0);
  CHECK(paper.kappa_follow == 0.0);
  CHECK_FALSE(paper.predict_braking);
  CHECK_FALSE(paper.turn_in);
  CHECK(paper.turn_round_angle == doctest::Approx(kPi));
  // What the paper specifies is left as set.
  CHECK(paper.a == def.a);
  CHECK(paper.kappa == def.kappa);
  CHECK(paper.pref_speed_factor == def.pref_speed_factor);
  CHECK(paper.horizon == def.horizon);
}
