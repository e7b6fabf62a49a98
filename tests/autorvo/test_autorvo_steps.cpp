// AutoRVO's steps (autorvo/autorvo_steps.hpp) one at a time, each on a small constructed
// situation: the built-in types, footprint centres as positions, tau = 0.1 s, dt = 1/30 s.
#include <doctest/doctest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <new>
#include <optional>
#include <random>
#include <string>

#include "autorvo/autorvo.hpp"
#include "autorvo/autorvo_steps.hpp"
#include "autorvo/registry.hpp"
#include "engine/core/scene.hpp"

using namespace arvo;
using namespace arvo::autorvo;

// Counts heap allocations while `counting` is set (this test executable only). GCC cannot see
// that the replaced operator new below is malloc, hence the pragma.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
// The nothrow forms too (std::stable_sort's buffer uses them): left to the sanitizer's, their
// memory came back through the free() below, an alloc-dealloc mismatch under ASan.
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace {

// A world of built-in types and a decision context for one of its agents.
struct Situation {
  World world;
  std::optional<Snapshot> snap;
  Prepared prepared;
  std::optional<Decider> decider;

  Situation() : world(WorldConfig{}, builtinTypes(), defaults()) {}
  explicit Situation(const std::vector<AgentType>& types) : world(WorldConfig{}, types, defaults()) {}
  static ParamSet defaults() {
    registerAll();
    return ParamSet::defaults();
  }
  void set(const std::string& name, double value) {
    ParamSet p = world.params();
    REQUIRE_FALSE(p.set(name, value));
    world.setParams(std::move(p));
  }
  std::size_t add(const std::string& type, Vec2 centre, double heading, double speed, Vec2 goal,
                  double steer = 0.0) {
    AgentDef a;
    a.type = type;
    a.position = centre;
    a.heading = heading;
    a.speed = speed;
    a.steer = steer;
    a.goal = goal;
    world.addAgent(a);
    return world.agents().size() - 1;
  }
  const AgentType& type(const std::string& name) const {
    return world.types()[static_cast<std::size_t>(world.typeIndex(name))];
  }
  // Step 1 done: the context of agent i with its neighbourhood.
  Decider& begin(std::size_t i) {
    snap = world.snapshot();
    prepared.update(*snap);
    decider.emplace(prepared, *snap, i, false);
    decider->nb = findNeighbourhood(*decider);
    return *decider;
  }
};

// A square obstacle of side 2 m whose left side lies at x = left.
Polygon squareAt(double left, double y = 0.0) {
  return Polygon{{{left, y - 1}, {left + 2, y - 1}, {left + 2, y + 1}, {left, y + 1}}};
}

const Slot* slotOf(const Decider& d, int agent_index) {
  for (const Slot& s : d.S.slots)
    if (!s.obstacle && !s.braking && s.index == agent_index) return &s;
  return nullptr;
}

}  // namespace

TEST_CASE("step 1: D_n, the K neighbours, the approach range and the filter-only safety set") {
  Situation s;
  const std::size_t car = s.add("car", {0, 0}, 0.0, 0.0, {100, 0});
  s.add("pedestrian", {6, 3}, 0.0, 0.0, {6, 3});         // 1: within D_n
  s.add("car", {26, 0}, kPi, 10.0, {-100, 0});           // 2: beyond D_n, closing at 10 m/s
  s.add("car", {26, 8}, 0.0, 10.0, {200, 8});            // 3: beyond D_n, driving away
  s.add("car", {16, 0}, kPi / 2, 12.0, {16, 100});       // 4: crossing, can reach within H_c
  s.add("pedestrian", {0, 40}, 0.0, 0.0, {0, 40});       // 5: far and still
  Decider& d = s.begin(car);
  // Standing: D_n = max(range_car, 0 + body length) = 10 m.
  CHECK(d.nb.range == doctest::Approx(10.0));
  CHECK(d.nb.horizon == doctest::Approx(1.0));
  // tau / dt = 3 integration steps, then every 0.1 s to 1 s: 3 + 9 checks.
  CHECK(d.nb.nt == 12);
  CHECK(d.nb.k_tau == 2);
  CHECK(d.nb.n_slots == d.S.slots.size());

  const Slot* walker = slotOf(d, 1);
  REQUIRE(walker != nullptr);
  CHECK(walker->neighbour);
  CHECK(walker->margin == doctest::Approx(d.p.margin_other));
  CHECK(walker->weight == doctest::Approx(1.0 + 4 - 1));  // f3 type weight 1 + C_car - C_walker
  const Slot* oncoming = slotOf(d, 2);
  REQUIRE(oncoming != nullptr);
  CHECK(oncoming->gap > d.nb.range);  // counted for its approach over the reaction time
  CHECK(oncoming->neighbour);
  CHECK(oncoming->margin == doctest::Approx(d.p.margin_vehicle));
  CHECK(slotOf(d, 3) == nullptr);     // can neither matter nor reach the agent
  const Slot* crossing = slotOf(d, 4);
  REQUIRE(crossing != nullptr);
  CHECK_FALSE(crossing->neighbour);   // not one of the K, but the filter rolls it out
  CHECK(slotOf(d, 5) == nullptr);

  // Without the approach range the oncoming car is not seen yet: it cannot reach the agent
  // within H_c either.
  Situation t;
  t.set("autorvo.range_approach", 0);
  const std::size_t car2 = t.add("car", {0, 0}, 0.0, 0.0, {100, 0});
  t.add("car", {26, 0}, kPi, 10.0, {-100, 0});
  Decider& d2 = t.begin(car2);
  CHECK(slotOf(d2, 1) == nullptr);
}

TEST_CASE("step 1 rule predict_braking: a braking copy of each moving agent, filter only") {
  Situation s;
  s.set("autorvo.predict_braking", 1);
  const std::size_t car = s.add("car", {0, 0}, 0.0, 0.0, {100, 0});
  s.add("car", {0, 6}, 0.0, 3.0, {100, 6});          // moving: copied
  s.add("pedestrian", {5, -3}, 0.0, 0.0, {5, -3});   // standing: not copied
  Decider& d = s.begin(car);
  int copies = 0;
  for (const Slot& sl : d.S.slots) {
    if (!sl.braking) continue;
    ++copies;
    CHECK(sl.index == 1);
    CHECK_FALSE(sl.neighbour);
  }
  CHECK(copies == 1);
}

TEST_CASE("step 2: a walker standing dead ahead blocks h and d° detours into the right-hand gap") {
  Situation s;
  const std::size_t car = s.add("car", {0, 0}, 0.0, 0.0, {50, 0});
  s.add("pedestrian", {6, 0}, 0.0, 0.0, {6, 0});
  Decider& d = s.begin(car);
  const FanView v = fanAndPreferredDirection(d);
  CHECK(v.goal_rel == doctest::Approx(0.0));
  CHECK(v.fan.span == doctest::Approx(d.T.phi_max));
  CHECK(v.fan.range == doctest::Approx(d.nb.range));
  CHECK(v.free_width == doctest::Approx(d.p.sigma * d.T.width));
  CHECK_FALSE(v.pd.goal_free);
  CHECK(v.pd.detour);
  CHECK(v.d_rel < 0.0);  // keep right
  CHECK(v.d_rel > -v.fan.span);
  REQUIRE(v.pd.gap >= 0);
  CHECK(d.S.gaps[static_cast<std::size_t>(v.pd.gap)].free);
  CHECK(v.d_abs == doctest::Approx(d.s0.theta + v.d_rel));

  // Open road: d° = h.
  Situation open;
  const std::size_t car2 = open.add("car", {0, 0}, 0.0, 0.0, {30, 10});
  Decider& d2 = open.begin(car2);
  const FanView v2 = fanAndPreferredDirection(d2);
  CHECK(v2.pd.goal_free);
  CHECK_FALSE(v2.pd.detour);
  CHECK(v2.d_rel == doctest::Approx(v2.goal_rel));
}

TEST_CASE("step 2 rule ped_fan_follows_goal: a standing walker by a wall casts its fan about its target") {
  // Target behind the walker, beyond its +-90 degree fan.
  auto fanOf = [](bool wall, int mode) {
    Situation s;
    s.set("autorvo.ped_fan_follows_goal", mode);
    if (wall) s.world.addObstacle(squareAt(1.0, 2.5));
    const std::size_t ped = s.add("pedestrian", {0, 0}, 0.0, 0.0, {-10, 0.5});
    Decider& d = s.begin(ped);
    return fanAndPreferredDirection(d);
  };
  const FanView by_wall = fanOf(true, 1);  // "obstacles", the default
  CHECK(by_wall.fan_turned);
  CHECK(by_wall.fan.heading == doctest::Approx(by_wall.goal_rel));  // heading 0: the target's angle
  CHECK(std::abs(by_wall.fan_goal_rel) < 1e-12);
  CHECK_FALSE(fanOf(false, 1).fan_turned);  // open space: about the heading
  CHECK(fanOf(false, 2).fan_turned);        // "always"
  CHECK_FALSE(fanOf(true, 0).fan_turned);   // "off": the paper
}

TEST_CASE("step 3: pure pursuit towards d°, the walker's heading, and the orbit breaker") {
  Situation s;
  const std::size_t car = s.add("car", {0, 0}, 0.0, 2.0, {100, 0});
  const std::size_t ped = s.add("pedestrian", {0, 20}, 0.0, 1.0, {0, 40});
  Decider& d = s.begin(car);
  FanView v;  // hand-made: d° 0.3 rad left of the heading, the goal far away
  v.goal_rel = 0.3;
  v.d_rel = 0.3;
  v.d_abs = 0.3;
  const SteeringPreference sp = preferredSteering(d, v);
  SteeringQuery q;
  q.alpha = 0.3;
  q.wheelbase = d.T.wheelbase;
  q.v = 2.0;
  q.phi_max = d.T.phi_max;
  q.lookahead_gain = d.p.k_la;
  q.lookahead_min = d.p.lookahead_min_wheelbases * d.T.wheelbase;
  CHECK(sp.phi == doctest::Approx(purePursuitLaw(q)).epsilon(1e-12));
  CHECK(sp.phi > 0.0);
  CHECK_FALSE(sp.orbiting);
  CHECK_FALSE(sp.turning_round);

  Decider& w = s.begin(ped);
  v.d_abs = 1.2;
  CHECK(preferredSteering(w, v).theta == doctest::Approx(1.2));

  // A goal at the centre of the car's tightest left turn: steering for it would circle it.
  auto orbit = [](bool breaker, SteeringPreference& out) {
    Situation o;
    o.set("autorvo.orbit_breaker", breaker ? 1 : 0);
    const AgentType& T = o.type("car");
    const double radius = T.wheelbase / std::tan(T.phi_max);
    const Vec2 fc = T.footprintCentre();  // rear axle at -fc when the centre is at the origin
    const std::size_t c = o.add("car", {0, 0}, 0.0, 3.0, {-fc.x, -fc.y + radius});
    Decider& dd = o.begin(c);
    out = preferredSteering(dd, fanAndPreferredDirection(dd));
  };
  SteeringPreference with, without;
  orbit(true, with);
  orbit(false, without);
  CHECK(with.orbiting);
  CHECK(with.phi == 0.0);
  CHECK_FALSE(without.orbiting);
  CHECK(without.phi > 0.3);
}

TEST_CASE("step 3 rule turn_round: a target behind leaves f5 out, standing from 90 degrees") {
  auto steer = [](double speed) {
    Situation s;
    const std::size_t car = s.add("car", {0, 0}, 0.0, speed, {-20, 40});  // ~117 degrees left
    Decider& d = s.begin(car);
    return preferredSteering(d, fanAndPreferredDirection(d));
  };
  const SteeringPreference standing = steer(0.0);
  CHECK(standing.turning_round);        // beyond turn_round_standing_angle (90)
  CHECK(standing.round_from_standing);
  CHECK_FALSE(standing.turning_lock);   // within turn_round_angle (150)
  const SteeringPreference moving = steer(3.0);
  CHECK_FALSE(moving.turning_round);
}

TEST_CASE("step 3 rule turn_round: a target far behind steers to a lock, not along a detour") {
  // A car's target 175 degrees behind on its left, a standing car ahead-left across the fan's
  // left half: d° is a detour ahead-right. Turning round, the steering is a lock (the target's
  // side here: the other has no wheelbase more free road), not pure pursuit of the detour,
  // which drove a car away from its target for 20 s on the committed intersection.
  auto turn = [](double side, SteeringPreference& sp, FanView& v, double& lock) {
    Situation s;
    const std::size_t car = s.add("car", {0, 0}, 0.0, 3.0, {-25, side * 1.0});
    s.add("car", {7, side * 1.6}, 0.0, 0.0, {7, side * 1.6});
    Decider& d = s.begin(car);
    v = fanAndPreferredDirection(d);
    sp = preferredSteering(d, v);
    lock = d.T.phi_max;
  };
  for (double side : {1.0, -1.0}) {
    SteeringPreference sp;
    FanView v;
    double lock = 0.0;
    turn(side, sp, v, lock);
    INFO("target side " << side);
    REQUIRE(side * v.goal_rel > 2.6);
    REQUIRE(v.pd.detour);
    CHECK(side * v.d_rel < 0.0);  // the detour is on the other side
    CHECK(sp.turning_lock);
    CHECK(sp.phi == doctest::Approx(side * lock));
  }
}

TEST_CASE("step 4: v_max2 from the free road to a wall, v_max1 of the turn, v° = v_max / 2") {
  Situation s;
  s.world.addObstacle(squareAt(2.25 + 5.0));  // 5 m beyond the car's front (half length 2.25)
  const std::size_t car = s.add("car", {0, 0}, 0.0, 0.0, {100, 0});
  Decider& d = s.begin(car);
  SteeringPreference straight;
  const SpeedBounds b = speedBounds(d, straight);
  const double g = kGravity, mu = d.p.mu, t = d.p.reaction_time;
  CHECK(b.l == doctest::Approx(5.0).epsilon(1e-9));
  CHECK(b.l_heading == doctest::Approx(5.0).epsilon(1e-9));
  CHECK(std::isinf(b.v_max1));
  CHECK(b.v_max2 == doctest::Approx(brakingSpeedLimit(5.0, t, g, mu)));
  CHECK(b.v_max3 == doctest::Approx(d.T.v_max));
  CHECK(b.v_max == doctest::Approx(b.v_max2));
  CHECK(b.v_pref == doctest::Approx(d.p.pref_speed_factor * b.v_max2));

  // Turning at 0.4 rad: the arc bends away from the wall, and v_max1 limits the speed.
  SteeringPreference turn;
  turn.phi = 0.4;
  const SpeedBounds bt = speedBounds(d, turn);
  CHECK(bt.l > 5.0);
  CHECK(bt.v_max1 == doctest::Approx(centripetalSpeedLimit(turningRadius(0.4, d.T.wheelbase), g, mu)));
  CHECK(bt.v_max == doctest::Approx(std::min({bt.v_max1, bt.v_max2, bt.v_max3})));
}

TEST_CASE("step 5: wait when h clears within kappa, speed up when it closes, and the arrival cap") {
  auto kappa = [](Vec2 walker, double speed, Preferred& pref) {
    Situation s;
    const std::size_t car = s.add("car", {0, 0}, 0.0, 0.0, {100, 0});
    s.add("pedestrian", walker, kPi / 2, speed, {walker.x, 50});
    Decider& d = s.begin(car);
    const FanView v = fanAndPreferredDirection(d);
    const SteeringPreference sp = preferredSteering(d, v);
    const SpeedBounds b = speedBounds(d, sp);
    const KappaOutcome k = kappaPrediction(d, v);
    pref = preferredVelocity(d, v, sp, b, k);
    return k;
  };
  Preferred pref;
  // A walker on the line 9 m ahead crossing at 2.5 m/s: gone after kappa = 1 s.
  const KappaOutcome wait = kappa({9, 0}, 2.5, pref);
  CHECK_FALSE(wait.free_now);
  CHECK(wait.free_later);
  CHECK(wait.waited);
  CHECK_FALSE(wait.sped_up);
  CHECK(pref.waited);
  CHECK(pref.v == 0.0);
  // A walker 2.5 m right of the line crossing onto it within kappa: speed up to the window top.
  const KappaOutcome up = kappa({9, -2.5}, 2.5, pref);
  CHECK(up.free_now);
  CHECK_FALSE(up.free_later);
  CHECK(up.sped_up);
  CHECK_FALSE(up.waited);
  CHECK(pref.v == doctest::Approx(0.25));  // v' + a_max tau

  // Arrival: 3 m from the goal, v° is capped so the car stops inside its goal zone.
  Situation s;
  const std::size_t car = s.add("car", {0, 0}, 0.0, 0.0, {3, 0});
  Decider& d = s.begin(car);
  const FanView v = fanAndPreferredDirection(d);
  const SteeringPreference sp = preferredSteering(d, v);
  const SpeedBounds b = speedBounds(d, sp);
  const Preferred arrive = preferredVelocity(d, v, sp, b, kappaPrediction(d, v));
  const double cap = std::sqrt(2.0 * d.p.arrival_decel * d.T.b_max * (3.0 - 0.5 * 1.0));
  CHECK(arrive.arrival_cap == doctest::Approx(cap));
  CHECK(arrive.v == doctest::Approx(std::min(b.v_pref, cap)));
}

TEST_CASE("step 5 rule backing out: a car nosed against a wall reverses with the opposite lock") {
  Situation s;
  s.world.addObstacle(squareAt(2.25 + 0.3));  // 0.3 m beyond the car's front
  const std::size_t car = s.add("car", {0, 0}, 0.0, 0.0, {-5, 30});
  Decider& d = s.begin(car);
  const FanView v = fanAndPreferredDirection(d);
  const SteeringPreference sp = preferredSteering(d, v);
  const SpeedBounds b = speedBounds(d, sp);
  Preferred pref = preferredVelocity(d, v, sp, b, kappaPrediction(d, v));
  CHECK(boxedIn(d));
  const BackingOut back = backOut(d, pref);
  CHECK(back.reversing);
  CHECK(pref.reversing);
  CHECK(pref.v == doctest::Approx(-d.p.reverse_speed_factor * d.T.v_reverse));
  CHECK(pref.phi < 0.0);  // goal to the left: back with the right lock, the nose swings left
}

TEST_CASE("step 6: the sampling box and the candidates at v' = 0, waiting, backing and arriving") {
  Situation s;
  const std::size_t car = s.add("car", {0, 0}, 0.0, 0.0, {100, 0}, 0.1);
  Decider& d = s.begin(car);
  Preferred pref;
  pref.v = 5.0;
  pref.phi = 0.3;
  const double tau = d.tau;
  const SamplingBox box = sampleCandidates(d, pref);
  CHECK(box.speed.lo == 0.0);
  CHECK(box.speed.hi == doctest::Approx(d.T.a_max * tau));
  CHECK(box.steer.lo == doctest::Approx(0.1 - d.T.phi_rate_max * tau));
  CHECK(box.steer.hi == doctest::Approx(0.1 + d.T.phi_rate_max * tau));
  REQUIRE(d.S.cands.size() == static_cast<std::size_t>(box.nv * box.nc + 2));
  CHECK(d.S.cands.front().v == 0.0);
  CHECK(d.S.cands.front().steer == doctest::Approx(box.steer.lo));  // right-hand side first
  const Candidate& preferred = d.S.cands[d.S.cands.size() - 2];
  CHECK(preferred.v == doctest::Approx(box.speed.hi));  // v° clipped into the box
  CHECK(preferred.steer == doctest::Approx(box.steer.hi));
  const Candidate& brake = d.S.cands.back();
  CHECK(brake.v == 0.0);
  CHECK(brake.steer == doctest::Approx(0.1));
  CHECK(d.S.column_limit.size() == static_cast<std::size_t>(box.nc + 2));

  Preferred waiting = pref;
  waiting.waited = true;
  const Window w = speedWindowFor(d, waiting);
  CHECK(w.hi == w.lo);  // Wait brakes

  Preferred backing = pref;
  backing.reversing = true;
  backing.v = -1.0;
  const Window r = speedWindowFor(d, backing);
  CHECK(r.lo == doctest::Approx(-d.T.b_max * tau));  // 0 - b_max tau, above -v_reverse
  CHECK(r.hi == doctest::Approx(d.T.a_max * tau));

  Preferred arriving = pref;
  arriving.arrival_cap = 0.1;
  CHECK(speedWindowFor(d, arriving).hi == doctest::Approx(0.1));
}

TEST_CASE("step 6 rule ped_turn: an accel walker at speed samples headings within asin(a_turn_max tau / v)") {
  Situation s;
  const std::size_t ped = s.add("pedestrian", {0, 0}, 0.3, 1.3, {20, 0});
  const std::size_t still = s.add("pedestrian", {0, 5}, 0.3, 0.0, {20, 5});
  Preferred pref;
  pref.v = 1.3;
  pref.theta = 0.3 + 1.0;  // the fan's direction, 57 degrees to the left
  pref.v_max = 2.5;        // open road (no escape)
  s.set("autorvo.ped_turn", 0.0);  // instant (the paper)
  {
    Decider& d = s.begin(ped);
    Preferred p = pref;
    const SamplingBox box = sampleCandidates(d, p);  // about theta°
    CHECK(box.steer.lo == doctest::Approx(1.3 - kPi / 2));
    CHECK(box.steer.hi == doctest::Approx(1.3 + kPi / 2));
    CHECK(p.theta == doctest::Approx(1.3));
  }
  s.set("autorvo.ped_turn", 1.0);  // accel
  Decider& d = s.begin(ped);
  REQUIRE(d.T.a_turn_max == 0.0);  // the built-in walker's: a_max
  const double half = std::asin(d.T.a_max * d.tau / 1.3);
  CHECK(walkerTurnLimit(d) == doctest::Approx(half));
  Preferred p = pref;
  const SamplingBox box = sampleCandidates(d, p);
  CHECK(box.steer.lo == doctest::Approx(0.3 - half));
  CHECK(box.steer.hi == doctest::Approx(0.3 + half));
  CHECK(p.theta == doctest::Approx(0.3 + half));  // the reachable heading nearest theta°
  CHECK(p.l == doctest::Approx(pedFreeDistance(d, p.theta)));  // l follows the heading
  for (const Candidate& c : d.S.cands)
    CHECK(std::abs(wrapAngle(c.steer - 0.3)) <= half + 1e-9);
  // Standing, the same walker turns anywhere within its span.
  Decider& ds = s.begin(still);
  CHECK(walkerTurnLimit(ds) == doctest::Approx(kPi / 2));
  Preferred ps = pref;
  sampleCandidates(ds, ps);
  CHECK(ps.theta == doctest::Approx(1.3));

  // A walker type that turns harder than it speeds up: the window follows its a_turn_max.
  std::vector<AgentType> types = builtinTypes();
  for (AgentType& t : types)
    if (t.name == "pedestrian") t.a_turn_max = 4.0;
  Situation agile(types);
  agile.set("autorvo.ped_turn", 1.0);
  const std::size_t fast = agile.add("pedestrian", {0, 0}, 0.3, 1.3, {20, 0});
  Decider& da = agile.begin(fast);
  const double wide = std::asin(4.0 * da.tau / 1.3);
  CHECK(wide > half);
  CHECK(walkerTurnLimit(da) == doctest::Approx(wide));
}

TEST_CASE("step 5 rule ped_relaxation_time: v° e(theta°) moves 1 - exp(-tau / T) of the way") {
  Situation s;
  const std::size_t ped = s.add("pedestrian", {0, 0}, 0.0, 1.0, {0, 20});
  Preferred pref;
  pref.v = 1.4;
  pref.theta = kPi / 2;
  pref.v_max = 2.5;
  {
    Decider& d = s.begin(ped);
    Preferred p = pref;
    CHECK_FALSE(relaxWalkerPreference(d, p));  // 0: at once (the paper)
    CHECK(p.theta == pref.theta);
  }
  s.set("autorvo.ped_relaxation_time", 0.5);
  Decider& d = s.begin(ped);
  const double k = 1.0 - std::exp(-d.tau / 0.5);
  Preferred p = pref;
  REQUIRE(relaxWalkerPreference(d, p));
  const Vec2 want = Vec2{1.0, 0.0} + (Vec2{0.0, 1.4} - Vec2{1.0, 0.0}) * k;
  CHECK(p.theta == doctest::Approx(angleOf(want)));
  CHECK(p.v == doctest::Approx(norm(want)));
  CHECK(p.l == doctest::Approx(pedFreeDistance(d, p.theta)));
  // A waiting walker's v° is the wait rule's.
  Preferred w = pref;
  w.waited = true;
  w.v = 0.0;
  CHECK_FALSE(relaxWalkerPreference(d, w));
  CHECK(w.v == 0.0);
}

TEST_CASE("turn_in: near the goal, too fast for the preferred arc, a vehicle brakes hardest") {
  Situation s;
  // The goal 8 m ahead: within the reach v_max2 reserves at 6 m/s (6 x 1.5 + 36 / 13.7 m).
  const std::size_t car = s.add("car", {0, 0}, 0.0, 6.0, {8, 0});
  Preferred pref;
  pref.v = 2.0;
  pref.phi = 0.3;
  {
    Decider& d = s.begin(car);
    pref.target = d.A.goal;
    const double lowest = 6.0 - d.T.b_max * d.tau;
    pref.v_max = lowest + 0.01;  // reachable within one interval: the cost chooses
    const Window reachable = speedWindowFor(d, pref);
    CHECK(reachable.lo == doctest::Approx(lowest));
    CHECK(reachable.hi > reachable.lo + 0.5);
    pref.v_max = lowest - 0.01;  // not reachable: brake hardest
    const Window braking = speedWindowFor(d, pref);
    CHECK(braking.lo == doctest::Approx(lowest));
    CHECK(braking.hi == braking.lo);
    // The same with the goal beyond the reach: the cost chooses.
    Preferred far = pref;
    far.path_remaining = 60.0;
    CHECK(speedWindowFor(d, far).hi > speedWindowFor(d, far).lo + 0.5);
  }
  s.set("autorvo.turn_in", 0.0);
  Decider& d = s.begin(car);
  CHECK(speedWindowFor(d, pref).hi > speedWindowFor(d, pref).lo + 0.5);
}

TEST_CASE("turn_in: v° is capped at a speed whose pursuit of the goal enters the goal zone") {
  Situation s;
  // A goal 4.5 m ahead and 4 m to the right of a car at 6 m/s with its wheels straight: at 6 m/s
  // the wheels (0.6 rad/s) turn too slowly to bring it into the zone; at 4.2 m/s they do.
  const std::size_t car = s.add("car", {0, 0}, 0.0, 6.0, {4.5, -4});
  Decider& d = s.begin(car);
  const FanView v = fanAndPreferredDirection(d);
  const double within = 0.9 * d.A.goal_tolerance;
  CHECK_FALSE(reachesGoalAt(d, 6.0, within));
  const double cap = turnInCap(d, v);
  CHECK(cap == doctest::Approx(0.7 * 6.0));  // the largest of the fractions that works
  CHECK(reachesGoalAt(d, cap, within));
  // A goal straight ahead needs no cap; nor one inside the turning circle (no speed helps:
  // the orbit breaker's case), nor any goal with the rule off.
  Situation ahead;
  Decider& da = ahead.begin(ahead.add("car", {0, 0}, 0.0, 6.0, {9, 0}));
  CHECK(turnInCap(da, fanAndPreferredDirection(da)) == kInf);
  Situation beside;
  Decider& db = beside.begin(beside.add("car", {0, 0}, 0.0, 3.0, {0, -3}));
  CHECK(turnInCap(db, fanAndPreferredDirection(db)) == kInf);
  s.set("autorvo.turn_in", 0.0);
  Decider& off = s.begin(car);
  CHECK(turnInCap(off, fanAndPreferredDirection(off)) == kInf);
}

TEST_CASE("step 7: the filter rejects driving into a standing car 1 m ahead and accepts braking") {
  Situation s;
  // Car at 3 m/s; a standing car 1 m beyond its front. Full braking stops in 3^2 / 12 = 0.75 m.
  const std::size_t car = s.add("car", {0, 0}, 0.0, 3.0, {100, 0});
  s.add("car", {4.5 + 1.0, 0}, 0.0, 0.0, {100, 0});
  Decider& d = s.begin(car);
  REQUIRE(d.T.b_max == doctest::Approx(6.0));
  Preferred pref;
  pref.v = 3.0;
  pref.target = d.A.goal;  // 100 m off: rule turn_in leaves the window alone
  const SamplingBox box = sampleCandidates(d, pref);
  prepareFilter(d, box);
  beginFilterPass(d, true, false);
  Candidate fast;
  fast.v = box.speed.hi;  // 3.25 m/s
  fast.column = box.nc + 1;
  Candidate braking = fast;
  braking.v = box.speed.lo;  // 2.4 m/s: full braking
  CHECK_FALSE(filterCandidate(d, box, fast));
  CHECK(fast.reason == RejectReason::SpeedLimit);  // v_max2 of 1 m is far below 3 m/s
  CHECK(filterCandidate(d, box, braking));          // the strongest braking is always allowed
  CHECK(braking.feasible);
  CHECK(braking.min_clearance > 0.0);
  CHECK(braking.pos_tau.x > 0.25);
  // Without the speed limit, the rollout itself rejects the fast one: it cannot stop in time.
  d.S.column_limit[static_cast<std::size_t>(fast.column)] = kInf;
  CHECK_FALSE(filterCandidate(d, box, fast));
  CHECK(fast.reason == RejectReason::Collision);
  CHECK(fast.min_clearance <= 0.0);
}

TEST_CASE("step 7 rule ped_step_back: a walker boxed in ahead samples the whole circle (with ped_turn accel only when slow enough to turn round)") {
  // A walker with a car across its whole forward half-plane, touching distance.
  const auto boxedIn = [](Situation& s, double speed) {
    const std::size_t ped = s.add("pedestrian", {0, 0}, 0.0, speed, {20, 0});
    s.add("car", {0.15 + 0.9 + 0.03, 0}, kPi / 2, 0.0, {0.9, 50});
    Decider& d = s.begin(ped);
    Preferred pref;
    pref.v = 0.5;
    pref.theta = 0.0;
    const SamplingBox box = sampleCandidates(d, pref);
    prepareFilter(d, box);
    return filterCandidates(d, pref, box);
  };
  {
    Situation s;
    const FilterOutcome out = boxedIn(s, 0.0);
    CHECK(out.stepped_back);
    CHECK(out.feasible_count > 0);
    bool moving_back = false;
    for (const Candidate& c : s.decider->S.cands)
      moving_back = moving_back || (c.feasible && c.v > 0.0 && std::cos(c.steer) < 0.0);
    CHECK(moving_back);
  }
  // Walking into the car at 1 m/s with ped_turn accel: it cannot turn round within a step.
  Situation s;
  s.set("autorvo.ped_turn", 1.0);
  const FilterOutcome out = boxedIn(s, 1.0);
  CHECK_FALSE(out.stepped_back);
  for (const Candidate& c : s.decider->S.cands)
    CHECK(std::abs(wrapAngle(c.steer)) <= walkerTurnLimit(*s.decider) + 1e-9);
}

TEST_CASE("step 8: cost terms of a candidate, normalisation, argmin with ties to the lowest index") {
  AutoRvoParams p;
  std::vector<Candidate> cands(4);
  // f1..f5 per candidate; candidate 2 is infeasible and would win.
  const double f[4][5] = {{1, 0, -3, -1, 10}, {0, 1, -3, -1, 9}, {0, 0, -9, -9, 0}, {0, 1, -3, -1, 9}};
  for (std::size_t k = 0; k < 4; ++k) {
    cands[k].feasible = k != 2;
    for (int t = 0; t < 5; ++t) cands[k].f[t] = f[k][t];
  }
  // Normalised: f1 spread 1, f2 spread 1, f3-f4 flat (floor), f5 spread 1.
  // F0 = a * 1 + e * 1 = 2, F1 = F3 = b * 1 = 0.5: candidate 1, the lower index of the tie.
  CHECK(cheapestCandidate(cands, p) == 1);
  CHECK(cands[0].cost == doctest::Approx(p.a + p.e));
  CHECK(cands[1].cost == doctest::Approx(p.b));
  CHECK(cands[1].f_norm[4] == doctest::Approx(0.0));
  CHECK(cands[0].f_norm[4] == doctest::Approx(1.0));
  p.normalize = false;  // raw: F0 = 1 - 0.9 - 0.5 + 10 = 9.6, F1 = 0.5 - 0.9 - 0.5 + 9 = 8.1
  CHECK(cheapestCandidate(cands, p) == 1);
  CHECK(cands[0].cost == doctest::Approx(9.6));
  for (Candidate& c : cands) c.feasible = false;
  CHECK(cheapestCandidate(cands, p) == -1);

  // The terms of a filtered candidate: car driving on, a walker beside its path.
  Situation s;
  const std::size_t car = s.add("car", {0, 0}, 0.0, 2.0, {30, 0});
  s.add("pedestrian", {5, 3}, 0.0, 0.0, {5, 3});
  Decider& d = s.begin(car);
  Preferred pref;
  pref.v = 2.5;
  pref.phi = 0.05;
  pref.target = {30, 0};
  pref.path_remaining = 2.0;
  const SamplingBox box = sampleCandidates(d, pref);
  prepareFilter(d, box);
  beginFilterPass(d, true, false);
  Candidate c = d.S.cands[5];
  REQUIRE(filterCandidate(d, box, c));
  costTerms(d, pref, c);
  CHECK(c.f[0] == doctest::Approx((c.v - 2.5) * (c.v - 2.5) + (c.steer - 0.05) * (c.steer - 0.05)));
  CHECK(c.f[1] == doctest::Approx(std::abs(c.v - 2.0) + std::abs(c.steer)));
  const Slot* walker = slotOf(d, 1);
  REQUIRE(walker != nullptr);
  CHECK(c.f[2] == doctest::Approx(-walker->weight * norm(c.pos_tau - d.S.centre_tau[0])));
  CHECK(c.f[3] == doctest::Approx(-std::min(d.p.d_cap_vehicle, 2.0)));  // capped at 2 m
  CHECK(c.f[4] == doctest::Approx(norm(c.pos_tau - pref.target) + 2.0));
  pref.orbiting = true;  // the orbit breaker leaves f5 out
  costTerms(d, pref, c);
  CHECK(c.f[4] == 0.0);
  pref.orbiting = false;
  pref.turning_round = true;
  costTerms(d, pref, c);
  CHECK(c.f[4] == 0.0);
  pref.reversing = true;  // backing out, the target behind is where the motion goes
  costTerms(d, pref, c);
  CHECK(c.f[4] > 0.0);
}

TEST_CASE("step 8 rule refine: the refined pick passes the filter and costs less than the grid's best") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(-12.0, 12.0), ang(-kPi, kPi), u01(0.0, 1.0);
  const char* types[] = {"car", "bicycle", "tricycle", "pedestrian"};
  int decisions = 0, refined = 0;
  for (int scene = 0; scene < 12; ++scene) {
    Situation s;
    s.set("autorvo.refine", 4);
    for (int k = 0; k < 14; ++k) {
      const std::string type = types[k % 4];
      const double speed = u01(rng) * (type == "pedestrian" ? 1.4 : 4.0);
      const Vec2 c{pos(rng) * 1.5, pos(rng) * 1.5};
      // Keep the random starts apart: a start inside a contact is not this test's case.
      bool clear = true;
      for (const Agent& a : s.world.agents())
        clear = clear && norm(footprintCentreOf(s.world.types()[static_cast<std::size_t>(a.type_index)], a.state) - c) > 6.0;
      if (!clear) continue;
      s.add(type, c, ang(rng), speed, {pos(rng) * 3.0, pos(rng) * 3.0});
    }
    for (std::size_t i = 0; i < s.world.agents().size(); ++i) {
      Decider& d = s.begin(i);
      FanView fan = fanAndPreferredDirection(d);
      const SteeringPreference steer = preferredSteering(d, fan);
      const SpeedBounds bounds = speedBounds(d, steer);
      const KappaOutcome kappa = kappaPrediction(d, fan);
      Preferred pref = preferredVelocity(d, fan, steer, bounds, kappa);
      backOut(d, pref);
      const SamplingBox box = sampleCandidates(d, pref);
      prepareFilter(d, box);
      const FilterOutcome filter = filterCandidates(d, pref, box);
      if (filter.feasible_count == 0) continue;
      Choice choice = chooseByCost(d);
      const Candidate grid_best = choice.pick;
      refineChoice(d, pref, box, filter, choice);
      ++decisions;
      if (!choice.refined) {
        CHECK(choice.pick.v == grid_best.v);
        CHECK(choice.pick.steer == grid_best.steer);
        continue;
      }
      ++refined;
      CHECK(choice.pick.cost < grid_best.cost);
      CHECK(choice.pick.v >= box.speed.lo - 1e-12);
      CHECK(choice.pick.v <= box.speed.hi + 1e-12);
      CHECK(choice.pick.steer >= box.steer.lo - 1e-12);
      CHECK(choice.pick.steer <= box.steer.hi + 1e-12);
      Candidate again = choice.pick;
      CHECK(filterCandidate(d, box, again));  // feasible under the filter that chose it
    }
  }
  MESSAGE(decisions << " decisions, " << refined << " refined");
  CHECK(decisions > 50);
  CHECK(refined > decisions / 4);
}

TEST_CASE("the steps in order give decide()'s decision") {
  Situation s;
  const std::size_t car = s.add("car", {0, 0}, 0.0, 4.0, {60, 5});
  s.add("car", {12, 1}, kPi, 3.0, {-60, 1});
  s.add("pedestrian", {8, -4}, kPi / 2, 1.2, {8, 20});
  s.add("bicycle", {3, 3}, 0.0, 2.0, {60, 3});
  Decider& d = s.begin(car);
  DecisionSteps st;
  st.fan = fanAndPreferredDirection(d);
  st.steer = preferredSteering(d, st.fan);
  st.bounds = speedBounds(d, st.steer);
  st.kappa = kappaPrediction(d, st.fan);
  st.pref = preferredVelocity(d, st.fan, st.steer, st.bounds, st.kappa);
  st.back = backOut(d, st.pref);
  st.box = sampleCandidates(d, st.pref);
  prepareFilter(d, st.box);
  st.filter = filterCandidates(d, st.pref, st.box);
  REQUIRE(st.filter.feasible_count > 0);
  st.choice = chooseByCost(d);
  refineChoice(d, st.pref, st.box, st.filter, st.choice);
  unwindWheels(d, st.pref, st.box, st.choice);
  const Decision by_steps = decisionFor(d, st.pref, st.choice);

  std::unique_ptr<Method> m = makeAutoRvo();
  m->prepare(*s.snap);
  const Decision direct = m->decide(*s.snap, car, nullptr);
  CHECK(by_steps.controls.u_t == direct.controls.u_t);
  CHECK(by_steps.controls.u_phi == direct.controls.u_phi);
  CHECK(by_steps.controls.reverse == direct.controls.reverse);
  CHECK(by_steps.behaviour == direct.behaviour);
}

TEST_CASE("decide() allocates nothing once its per-thread buffers are warm") {
  // Dense mixed traffic, walls with a roadmap, a street with parked cars: one pass over every
  // agent warms the scratch buffers, the second must not touch the heap.
  registerAll();
  for (const char* name : {"dense-200", "bottleneck", "narrow-street"}) {
    const Scene scene = loadScene(std::string(AUTORVO_SOURCE_DIR) + "/scenes/" + name + ".json",
                                  builtinTypes());
    World w = makeWorld(scene, 1);
    w.setMethod(makeMethod("autorvo"));
    for (int k = 0; k < 90; ++k) w.step();
    std::unique_ptr<Method> m = makeMethod("autorvo");
    const Snapshot snap = w.snapshot();
    m->prepare(snap);
    for (std::size_t i = 0; i < w.agents().size(); ++i) m->decide(snap, i, nullptr);
    allocations = 0;
    counting = true;
    for (std::size_t i = 0; i < w.agents().size(); ++i) m->decide(snap, i, nullptr);
    counting = false;
    INFO(name);
    CHECK(allocations.load() == 0);
    // The counter does see allocations: filling an inspection record makes some.
    Inspection ins;
    counting = true;
    m->decide(snap, 0, &ins);
    counting = false;
    CHECK(allocations.load() > 0);
  }
}

TEST_CASE("free road along an arc: never past the first contact, and within a few cm of it") {
  // Standing bodies and walls round a vehicle; each arc's free length against a brute-force scan
  // in 5 mm steps of the placed shapes (the exact separations, not the kernels the advance uses).
  std::mt19937 rng(2612);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const char* kinds[] = {"car", "tricycle", "bicycle", "pedestrian"};
  int arcs = 0, stopped_short = 0;
  for (int trial = 0; trial < 60; ++trial) {
    Situation s;
    const char* ego_kind = kinds[trial % 3];  // vehicles only: walkers use rays
    const std::size_t ego = s.add(ego_kind, {0, 0}, 6.28 * unit(rng), 3.0 * unit(rng), {80, 0});
    const PlacedShape ego_now = s.world.shapes()[ego];
    for (int k = 0, placed = 0; k < 40 && placed < 6; ++k) {
      const double r = 3.0 + 9.0 * unit(rng), a = 6.28 * unit(rng);
      const Vec2 at{r * std::cos(a), r * std::sin(a)};
      if (k % 7 == 6) {
        const Polygon box = squareAt(at.x, at.y);
        if (shapePolygonSignedDistance(ego_now, box) < 0.1) continue;
        s.world.addObstacle(box);
      } else {
        const std::size_t before = s.world.agents().size();
        s.add(kinds[k % 4], at, 6.28 * unit(rng), 0.0, at);
        const PlacedShape& other = s.world.shapes()[before];
        bool clear = shapeSeparation(ego_now, other) > 0.1;
        for (std::size_t j = 1; j < before && clear; ++j)
          clear = shapeSeparation(s.world.shapes()[j], other) > 0.05;
        if (!clear) {
          REQUIRE(s.world.removeAgent(s.world.agents()[before].id));
          continue;
        }
      }
      ++placed;
    }
    Decider& d = s.begin(ego);
    const double lock = d.T.phi_max;
    // 1e-6 rad: a radius of thousands of km (the advance bounds it without the closed form).
    for (double phi : {-lock, -0.5 * lock, 1e-6, 0.3 * lock, 0.8 * lock, lock}) {
      for (double direction : {1.0, -1.0}) {
        const double l = arcFreeDistanceUncached(d, phi, direction);
        REQUIRE(l >= 0.0);
        REQUIRE(l <= d.nb.range);
        // Separation of the body at arc length t of steering sphi from every body, or from the
        // walls only; and the first t of a 5 mm scan where it is <= 0 (the range if none).
        auto separationAt = [&](double sphi, double t) {
          const AgentState st =
              integrateArcTan(d.s0, d.T.wheelbase, direction, sphi, std::tan(sphi), t);
          const PlacedShape body = placeShape(d.T.shape, poseOf(st));
          double sep = kInf;
          for (const Slot& sl : d.S.slots) {
            if (sl.obstacle)
              sep = std::min(sep, shapePolygonSignedDistance(body, d.polygon(sl)));
            else
              sep = std::min(sep, shapeSeparation(body, d.placedNow(sl)));
          }
          return sep;
        };
        auto firstContact = [&](double sphi) {
          for (double t = 0.0; t <= d.nb.range; t += 0.005)
            if (separationAt(sphi, t) <= 0.0) return t;
          return d.nb.range;
        };
        const double contact = firstContact(phi);
        INFO("trial " << trial << " phi " << phi << " direction " << direction);
        CHECK(l <= contact + 1e-9);
        ++arcs;
        // Short of the range, the advance stops within its 1 cm tolerance of a body (a grazing
        // pass may get that close without touching), or within a 2 cm step of the contact.
        if (l < d.nb.range && separationAt(phi, l) > 0.0105 && contact - l > 0.03)
          ++stopped_short;
      }
    }
  }
  MESSAGE("arcs " << arcs << ", stopped short (48 steps used up) " << stopped_short);
  CHECK(arcs == 720);
  CHECK(stopped_short * 100 <= arcs);
}
