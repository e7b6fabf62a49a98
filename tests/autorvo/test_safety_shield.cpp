// The safety shield (autorvo/safety_shield.hpp): its guarantee whatever the method chooses, and
// what happens in each case its assumptions exclude (docs/autorvo-method.md, "The safety
// guarantee").
#include <doctest/doctest.h>

#include "ensure_params.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "autorvo/autorvo.hpp"
#include "autorvo/registry.hpp"
#include "autorvo/safety_shield.hpp"
#include "engine/core/geometry.hpp"
#include "engine/core/scene.hpp"
#include "engine/data/scene_generator.hpp"

using namespace arvo;
using namespace arvo::autorvo;

namespace {

using arvo::test::ensureParams;

const AgentType& typeNamed(const std::vector<AgentType>& types, const char* name) {
  for (const AgentType& t : types)
    if (t.name == name) return t;
  FAIL("no type " << name);
  return types.front();
}

std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}
double unit(std::uint64_t h) { return static_cast<double>(h >> 11) * 0x1.0p-53; }

// An adversary: random throttle, brake, reverse gear and steering (walkers: heading) every
// control step, a function of (seed, step, id) only. With `shield` it runs AutoRVO's shield on
// its decisions, as AutoRVO does.
class RandomDriver final : public Method {
 public:
  explicit RandomDriver(bool shield) : shield_(shield) {}
  std::string name() const override { return "random-driver"; }
  Decision decide(const Snapshot& snap, std::size_t i, Inspection*) const override {
    const Agent& a = (*snap.agents)[i];
    const std::uint64_t h = mix(snap.seed ^ mix(snap.step * 7919u + static_cast<std::uint64_t>(a.id)));
    Decision d;
    d.controls.u_t = unit(h) < 0.8 ? 1.0 : 2.0 * unit(mix(h)) - 1.0;  // mostly full throttle
    d.controls.u_phi = 2.0 * unit(mix(h + 1)) - 1.0;
    d.controls.reverse = unit(mix(h + 2)) < 0.1;
    d.controls.heading = a.state.theta + (unit(mix(h + 3)) - 0.5);
    return d;
  }
  void resolve(const Snapshot& snap, std::vector<Decision>& decisions) override {
    if (!shield_) return;
    overridden += shieldDecisions(snap, decisions).overridden;
  }
  long overridden = 0;

 private:
  bool shield_;
};

// Everyone brakes: the backups themselves.
class BrakeAll final : public Method {
 public:
  std::string name() const override { return "brake-all"; }
  Decision decide(const Snapshot& snap, std::size_t i, Inspection*) const override {
    const Agent& a = (*snap.agents)[i];
    Decision d;
    d.controls = brakingControls(snap.typeOf(a), a.state);
    return d;
  }
};

Polygon box(double x0, double y0, double x1, double y1) {
  Polygon p;
  p.vertices = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  return p;
}

// Gap when apart, minus the penetration depth when overlapping.
double signedSeparation(const PlacedShape& a, const PlacedShape& b) {
  const double sep = shapeSeparation(a, b);
  return sep > 0.0 ? sep : -shapePenetrationDepth(a, b);
}

struct Closest {
  double agents = std::numeric_limits<double>::infinity();
  double obstacles = std::numeric_limits<double>::infinity();
};

void measure(const World& w, Closest& c) {
  const auto& shapes = w.shapes();
  for (std::size_t i = 0; i < shapes.size(); ++i) {
    for (std::size_t j = i + 1; j < shapes.size(); ++j)
      c.agents = std::min(c.agents, signedSeparation(shapes[i], shapes[j]));
    for (const Polygon& p : w.obstacles())
      c.obstacles = std::min(c.obstacles, shapePolygonSignedDistance(shapes[i], p));
  }
}

// A walled 26 m square with a pillar; 10 cars, 5 bicycles and 9 walkers at rest on a grid.
World arena(std::uint64_t seed) {
  ensureParams();
  WorldConfig cfg;
  cfg.seed = seed;
  World w(cfg, builtinTypes(), ParamSet::defaults());
  w.addObstacle(box(-14, -14, 14, -13));
  w.addObstacle(box(-14, 13, 14, 14));
  w.addObstacle(box(-14, -13, -13, 13));
  w.addObstacle(box(13, -13, 14, 13));
  w.addObstacle(box(-1, -1, 1, 1));
  // 5 m apart: no two overlap at any heading (a car's bounding disc is 2.4 m).
  int k = 0;
  for (int row = 0; row < 5; ++row)
    for (int col = 0; col < 5; ++col, ++k) {
      if (row == 2 && col == 2) continue;  // the pillar
      AgentDef a;
      a.type = k < 10 ? "car" : (k < 15 ? "bicycle" : "pedestrian");
      a.position = {-10.0 + 5.0 * col, -10.0 + 5.0 * row};
      a.heading = unit(mix(seed * 31 + static_cast<std::uint64_t>(k))) * 6.283;
      a.goal = {0, 0};
      w.addAgent(a);
    }
  return w;
}

}  // namespace

TEST_CASE("brakingControls: full brake forward, reverse-gear throttle backward, steering held") {
  const std::vector<AgentType> types = builtinTypes();
  const AgentType& car = typeNamed(types, "car");
  AgentState s;
  s.v = 5.0;
  s.phi = 0.5 * car.phi_max;
  Controls c = brakingControls(car, s);
  CHECK(c.u_t == -1.0);
  CHECK_FALSE(c.reverse);
  CHECK(c.u_phi == doctest::Approx(0.5));
  s.v = -1.0;
  c = brakingControls(car, s);
  CHECK(c.reverse);
  CHECK(c.u_t == 1.0);
  // Either way the world's integrator brings the car to rest and keeps it there.
  for (const double v0 : {5.0, -1.0}) {
    s.v = v0;
    c = brakingControls(car, s);
    AgentState t = s;
    for (int k = 0; k < 300; ++k) t = stepAgent(car, t, c, 1.0 / 30.0);
    CHECK(t.v == 0.0);
    CHECK(t.phi == doctest::Approx(s.phi));
  }
  const AgentType& walker = typeNamed(types, "pedestrian");
  AgentState p;
  p.v = 1.3;
  p.theta = 2.0;
  c = brakingControls(walker, p);
  CHECK(c.u_t == -1.0);
  CHECK(c.heading == 2.0);
}

TEST_CASE("the shield keeps a random driver collision-free, without it the same driver collides") {
  // The guarantee does not depend on the method's choice: an adversary that drives at random
  // into a walled arena of 24 agents never touches anyone or anything once shielded.
  for (const std::uint64_t seed : {1u, 2u}) {
    CAPTURE(seed);
    Closest shielded, bare;
    long overridden = 0;
    for (const bool shield : {true, false}) {
      World w = arena(seed);
      auto method = std::make_unique<RandomDriver>(shield);
      RandomDriver* driver = method.get();
      w.setMethod(std::move(method));
      Closest& c = shield ? shielded : bare;
      for (int k = 0; k < 30 * 40; ++k) {
        w.step();
        measure(w, c);
      }
      if (shield) overridden = driver->overridden;
      if (shield) CHECK(w.safetyBrakes() == static_cast<std::uint64_t>(driver->overridden));
    }
    CHECK(shielded.agents > 0.0);
    CHECK(shielded.obstacles > 0.0);
    CHECK(overridden > 0);
    CHECK(std::min(bare.agents, bare.obstacles) < -0.05);  // the test can fail
  }
}

namespace {
// The closest approaches over 8 s (240 steps) of AutoRVO on `scene`.
Closest closestOverEightSeconds(const Scene& scene) {
  World w = makeWorld(scene, 1);
  w.setMethod(makeMethod("autorvo"));
  Closest c;
  for (int k = 0; k < 30 * 8; ++k) {
    w.step();
    measure(w, c);
  }
  return c;
}
}  // namespace

TEST_CASE("AutoRVO at every weight at its range ends: the shield keeps dense-mix contact-free") {
  ensureParams();
  const Scene base =
      loadScene(std::string(AUTORVO_SOURCE_DIR) + "/scenes/dense-mix.json", builtinTypes());
  for (const char* weight : {"autorvo.a", "autorvo.b", "autorvo.c", "autorvo.d", "autorvo.e"})
    for (const double value : {0.0, 100.0}) {
      CAPTURE(weight);
      CAPTURE(value);
      Scene scene = base;
      REQUIRE_FALSE(scene.params.set(weight, value));
      const Closest c = closestOverEightSeconds(scene);
      CHECK(c.agents > 0.0);
      CHECK(c.obstacles > 0.0);
    }
}

TEST_CASE("AutoRVO with walkers' dynamics at their range ends: dense-mix stays contact-free") {
  ensureParams();
  const Scene base =
      loadScene(std::string(AUTORVO_SOURCE_DIR) + "/scenes/dense-mix.json", builtinTypes());
  // a_turn_max 0: ped_turn instant; otherwise accel with the walker's a_turn_max at its ends.
  for (const double a_turn : {0.0, 1e-3, 20.0})
    for (const double relaxation : {0.0, 10.0}) {
      CAPTURE(a_turn);
      CAPTURE(relaxation);
      Scene scene = base;
      REQUIRE_FALSE(scene.params.set("autorvo.ped_turn", a_turn > 0.0 ? 1.0 : 0.0));
      REQUIRE_FALSE(scene.params.set("autorvo.ped_relaxation_time", relaxation));
      for (AgentType& t : scene.types)
        if (t.motion == MotionModel::Pedestrian && a_turn > 0.0) t.a_turn_max = a_turn;
      const Closest c = closestOverEightSeconds(scene);
      CHECK(c.agents > 0.0);
      CHECK(c.obstacles > 0.0);
    }
}

// ---------------------------------------------------------------------------------------------
// Where the guarantee ends.

TEST_CASE("outside the guarantee: a start inside an inevitable collision gets no worse than braking") {
  // Two cars nose to nose at 8 m/s, footprint centres 10 m apart (about 5.5 m of road between
  // them): braking together they need 2 x 5.3 m. No control avoids contact; the shield lets
  // neither come closer than both braking would.
  ensureParams();
  auto run = [](bool all_brake) {
    World w(WorldConfig{}, builtinTypes(), ParamSet::defaults());
    AgentDef a;
    a.type = "car";
    a.position = {-5.0, 0};
    a.speed = 8.0;
    a.goal = {40, 0};
    w.addAgent(a);
    AgentDef b = a;
    b.position = {5.0, 0};
    b.heading = kPi;
    b.goal = {-40, 0};
    w.addAgent(b);
    if (all_brake)
      w.setMethod(std::make_unique<BrakeAll>());
    else
      w.setMethod(makeMethod("autorvo"));
    double closest = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 90; ++k) {
      w.step();
      closest = std::min(closest, signedSeparation(w.shapes()[0], w.shapes()[1]));
    }
    return closest;
  };
  const double braking = run(true);
  const double autorvo = run(false);
  CHECK(braking < 0.0);              // the start is inside an inevitable collision
  CHECK(autorvo < 0.0);              // and the shield cannot undo that
  CHECK(autorvo >= braking - 1e-9);  // but it is never worse than both braking
}

TEST_CASE("outside the guarantee: agents spawned into contact still move apart") {
  // Two walkers overlapping at the start: their backups meet at once. The shield holds them to
  // "no deeper than braking", so each may still step out of the other.
  ensureParams();
  World w(WorldConfig{}, builtinTypes(), ParamSet::defaults());
  AgentDef a;
  a.type = "pedestrian";
  a.position = {0, 0};
  a.heading = kPi;
  a.goal = {-10, 0};
  w.addAgent(a);
  AgentDef b = a;
  b.position = {0.15, 0};
  b.heading = 0.0;
  b.goal = {10, 0};
  w.addAgent(b);
  const double start = signedSeparation(w.shapes()[0], w.shapes()[1]);
  REQUIRE(start < 0.0);
  w.setMethod(makeMethod("autorvo"));
  double closest = start;
  for (int k = 0; k < 30 * 6; ++k) {
    w.step();
    closest = std::min(closest, signedSeparation(w.shapes()[0], w.shapes()[1]));
  }
  CHECK(closest >= start - 1e-9);
  CHECK(signedSeparation(w.shapes()[0], w.shapes()[1]) > 0.0);
}

TEST_CASE("outside the guarantee: a state written from outside (no method) can break it") {
  // setAgentDynamics (the Entropy ensemble, the editor) moves an agent without asking the
  // method: the shield sees the result only from the next control step on.
  ensureParams();
  WorldConfig cfg;
  World w(cfg, builtinTypes(), ParamSet::defaults());
  AgentDef a;
  a.type = "car";
  a.position = {0, 0};
  a.goal = {0, 0};
  w.addAgent(a);
  AgentDef b = a;
  b.position = {0, 10};
  b.goal = {0, 10};
  w.addAgent(b);
  w.setMethod(makeMethod("autorvo"));
  w.step();
  AgentState s = w.agents()[1].state;
  s.p = {0.5, 0.3};
  REQUIRE(w.setAgentDynamics(w.agents()[1].id, s, {}, false));
  w.step();
  CHECK(signedSeparation(w.shapes()[0], w.shapes()[1]) < 0.0);
}

TEST_CASE("generated scenes start inside the guarantee: braking together from the start, no pair meets") {
  // The generator checks each moving agent's braking from its start against every other's
  // (before, two shared-space scenes of the parameter fuzz started inside an inevitable
  // collision: 3 mm at t = 0.37 s at the defaults, 21.6 cm under other parameters).
  ensureParams();
  int scenes = 0, agents = 0;
  for (const GeneratorFamily& family : generatorFamilies())
    for (std::uint64_t seed = 1; seed <= 12; ++seed) {
      CAPTURE(family.name);
      CAPTURE(seed);
      GeneratorRequest req;
      req.family = family.name;
      req.seed = seed;
      req.density = 3.0;
      const GeneratedScene g = generateScene(req);
      World w = makeWorld(g.scene, 1);
      CHECK(agentsOutsideGuarantee(w.snapshot()) == 0);
      ++scenes;
      agents += static_cast<int>(w.agents().size());
    }
  CHECK(scenes == 12 * static_cast<int>(generatorFamilies().size()));
  CHECK(agents > 1000);
}

TEST_CASE("outside the guarantee: a body thinner than its step can cross another between steps") {
  // Assumption 3: contacts are judged at the world's steps. Two 5 cm needles at 30 m/s (1 m per
  // 1/30 s step) crossing at right angles pass through each other between two steps: no step
  // shows an overlap, so neither the contact check nor the shield sees one.
  ensureParams();
  std::vector<AgentType> types = builtinTypes();
  AgentType needle = typeNamed(types, "pedestrian");
  needle.name = "needle";
  needle.shape.circles = {Circle{{0.0, 0.0}, 0.05}};
  needle.shape.edges.clear();
  needle.width = 0.1;
  needle.body_x_min = -0.05;
  needle.body_x_max = 0.05;
  needle.v_max = 30.0;
  types.push_back(needle);
  World w(WorldConfig{}, types, ParamSet::defaults());
  AgentDef a;
  a.type = "needle";
  a.position = {-10.5, 0.0};
  a.heading = 0.0;
  a.speed = 30.0;
  a.goal = {100.0, 0.0};
  w.addAgent(a);
  AgentDef b = a;
  b.position = {0.0, -10.5};
  b.heading = 0.5 * kPi;
  b.goal = {0.0, 100.0};
  w.addAgent(b);
  {
    // The shield, asked about both holding their speed, sees no conflict at any step.
    const Snapshot snap = w.snapshot();
    std::vector<Decision> hold(2);
    for (std::size_t i = 0; i < 2; ++i) {
      hold[i].controls.u_t = 0.0;
      hold[i].controls.heading = (*snap.agents)[i].state.theta;
    }
    CHECK(shieldDecisions(snap, hold).overridden == 0);
  }
  // Braking (the shield's own backup) does not stop them before they cross.
  w.setMethod(std::make_unique<BrakeAll>());
  double at_steps = std::numeric_limits<double>::infinity();
  double between = std::numeric_limits<double>::infinity();
  Vec2 pa = w.agents()[0].state.p, pb = w.agents()[1].state.p;
  for (int k = 0; k < 30; ++k) {
    w.step();
    const Vec2 qa = w.agents()[0].state.p, qb = w.agents()[1].state.p;
    at_steps = std::min(at_steps, norm(qa - qb) - 0.1);
    // Closest approach of the two straight moves within the step (relative motion is linear).
    const Vec2 d0 = pa - pb, dd = (qa - qb) - d0;
    const double s = normSq(dd) > 0.0 ? std::clamp(-dot(d0, dd) / normSq(dd), 0.0, 1.0) : 0.0;
    between = std::min(between, norm(d0 + s * dd) - 0.1);
    pa = qa;
    pb = qb;
  }
  CHECK(at_steps > 0.0);   // every step: apart
  CHECK(between < 0.0);    // between two of them: through each other
}
