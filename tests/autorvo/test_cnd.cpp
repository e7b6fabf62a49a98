#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "autorvo/cnd.hpp"
#include "autorvo/orca.hpp"
#include "autorvo/registry.hpp"

using namespace arvo;
using doctest::Approx;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A 2 m x 1 m capsule along the body x axis, centred on the origin.
CtmatShape capsule() {
  CtmatShape s;
  s.circles = {Circle{{-0.5, 0.0}, 0.5}, Circle{{0.5, 0.0}, 0.5}};
  s.edges = {{0, 1}};
  return s;
}

// A car-like shape (spec 2.3 template) for the Minkowski-sum comparison.
CtmatShape carShape() {
  CtmatShape s;
  s.circles = {Circle{{0.10, 0}, 0.90}, Circle{{2.80, 0}, 0.90}, Circle{{3.50, 0.70}, 0.20},
               Circle{{3.50, -0.70}, 0.20}, Circle{{-0.60, 0.70}, 0.20},
               Circle{{-0.60, -0.70}, 0.20}};
  s.edges = {{0, 1}, {1, 2}, {1, 3}, {0, 4}, {0, 5}};
  return s;
}

// Independent check: march time in small steps and test the shapes' separation.
double marchedCollisionTime(const CtmatShape& shape, Vec2 p, double heading, Vec2 v,
                            const PlacedShape& other, Vec2 other_v, double horizon) {
  for (double t = 0.0; t <= horizon; t += 1e-3) {
    const PlacedShape a = placeShape(shape, Pose{p + t * v, heading});
    PlacedShape b = other;
    for (Tuple& tu : b.tuples) {
      tu.a.c += t * other_v;
      tu.b.c += t * other_v;
    }
    b.bound.c += t * other_v;
    if (shapeSeparation(a, b) <= 0.0) return t;
  }
  return kInf;
}

}  // namespace

TEST_CASE("minkowskiSumInto matches minkowskiSum") {
  const PlacedShape a = placeShape(carShape(), Pose{{1, 2}, 0.3});
  const PlacedShape b = placeShape(capsule(), Pose{{6, -1}, 2.0});
  const MinkowskiSum reference = minkowskiSum(a, b);
  MinkowskiSum reused;
  reused.pieces.resize(40);  // stale content must be replaced
  minkowskiSumInto(a, b, reused);
  REQUIRE(reused.pieces.size() == reference.pieces.size());
  for (std::size_t k = 0; k < reference.pieces.size(); ++k)
    for (std::size_t d = 0; d < 4; ++d) {
      CHECK(reused.pieces[k][d].c == reference.pieces[k][d].c);
      CHECK(reused.pieces[k][d].r == reference.pieces[k][d].r);
    }
  CHECK(originSignedDistance(reused) == Approx(shapeSeparation(a, b)).epsilon(1e-9));
}

TEST_CASE("cndTimeToCollision: head-on capsules (hand-computed)") {
  // A spans x in [-1, 1], B (turned around) spans [9, 11]: 8 m apart along x.
  const PlacedShape a = placeShape(capsule(), Pose{{0, 0}, 0.0});
  const PlacedShape b = placeShape(capsule(), Pose{{10, 0}, kPi});
  MinkowskiSum sum;
  minkowskiSumInto(a, b, sum);
  CHECK(cndTimeToCollision(sum, Vec2{4, 0}) == Approx(2.0));
  CHECK(cndTimeToCollision(sum, Vec2{1, 0}) == Approx(8.0));
  CHECK(cndTimeToCollision(sum, Vec2{-1, 0}) == kInf);
  CHECK(cndTimeToCollision(sum, Vec2{0, 3}) == kInf);
  // Aiming at B's edge: the 1 m-wide bodies touch when |y offset| <= 1 m at x distance 8.
  CHECK(cndTimeToCollision(sum, Vec2{4, 0.4}) < kInf);
  CHECK(cndTimeToCollision(sum, Vec2{4, 1.1}) == kInf);
}

TEST_CASE("cndVelocity: head-on pair rejects the colliding straight line, keeps safe ones") {
  const CtmatShape shape = capsule();
  // A at the origin heading +x at 2 m/s; B 12 m ahead heading -x at 2 m/s (gap 10 m).
  const PlacedShape b = placeShape(shape, Pose{{12, 0}, kPi});
  const CndBody body{&b, Vec2{-2, 0}, false};
  CndSettings settings;
  settings.time_horizon = 3.0;  // straight ahead at 2 m/s meets B after 10 / 4 = 2.5 s
  settings.max_speed = 2.0;
  settings.directions = 16;
  settings.speeds = 4;
  settings.ttc_weight = 0.0;
  settings.reciprocal = false;
  CndScratch scratch;
  CndTrace trace;
  const Vec2 chosen = cndVelocity(shape, Pose{{0, 0}, 0.0}, Vec2{2, 0}, Vec2{2, 0}, settings,
                                  &body, 1, scratch, &trace);

  // Candidate layout: zero, v_pref, then 16 headings x 4 speeds.
  REQUIRE(trace.candidates.size() == 2 + 16 * 4);
  const CndCandidate& still = trace.candidates[0];
  const CndCandidate& straight = trace.candidates[1];
  CHECK(still.velocity == Vec2{0, 0});
  CHECK(straight.velocity == Vec2{2, 0});
  // Known colliding: straight ahead at 2 m/s (TTC 2.5 s <= 3 s).
  CHECK(straight.min_ttc == Approx(2.5));
  CHECK_FALSE(straight.safe);
  // Standing still: B alone closes 10 m at 2 m/s, TTC 5 s > 3 s: safe.
  CHECK(still.min_ttc == Approx(5.0));
  CHECK(still.safe);
  // Known safe: straight up at 2 m/s (heading turns to +y; B passes far below).
  const CndCandidate& up = trace.candidates[2 + 4 * 4 + 3];  // heading index 4 = +90 deg
  CHECK(up.velocity.x == Approx(0.0).epsilon(1e-12));
  CHECK(up.velocity.y == Approx(2.0));
  CHECK(up.safe);
  // Beyond the horizon the bounding-circle bound stands in: gap 10 m / |w| = |(2, 2)|.
  CHECK(up.min_ttc == Approx(10.0 / std::sqrt(8.0)));

  // Every flag agrees with an independent time-marching check (away from the boundary).
  int compared = 0;
  for (const CndCandidate& c : trace.candidates) {
    const double heading = normSq(c.velocity) > 0.0 ? angleOf(c.velocity) : 0.0;
    const double t = marchedCollisionTime(shape, {0, 0}, heading, c.velocity, b, body.velocity,
                                          settings.time_horizon + 0.2);
    if (std::isfinite(c.min_ttc) && std::fabs(c.min_ttc - settings.time_horizon) < 0.05) continue;
    CAPTURE(c.velocity.x);
    CAPTURE(c.velocity.y);
    CHECK(c.safe == !(t <= settings.time_horizon));
    if (t < settings.time_horizon) CHECK(c.min_ttc == Approx(t).epsilon(0.01));
    ++compared;
  }
  CHECK(compared > 50);

  // The choice is the safe candidate closest to v_pref.
  REQUIRE(trace.chosen >= 0);
  CHECK_FALSE(trace.fallback);
  CHECK(trace.candidates[trace.chosen].safe);
  CHECK(chosen == trace.candidates[trace.chosen].velocity);
  for (const CndCandidate& c : trace.candidates)
    if (c.safe) CHECK(norm(c.velocity - Vec2{2, 0}) >= norm(chosen - Vec2{2, 0}) - 1e-12);
  CHECK(chosen != Vec2{2, 0});
}

TEST_CASE("cndVelocity: reciprocal mode tests 2v - v_A - v_B") {
  const CtmatShape shape = capsule();
  const PlacedShape b = placeShape(shape, Pose{{12, 0}, kPi});
  const CndBody body{&b, Vec2{-2, 0}, false};
  CndSettings settings;
  settings.time_horizon = 3.0;
  settings.max_speed = 2.0;
  settings.speeds = 4;
  settings.reciprocal = true;
  CndScratch scratch;
  CndTrace trace;
  cndVelocity(shape, Pose{{0, 0}, 0.0}, Vec2{2, 0}, Vec2{2, 0}, settings, &body, 1, scratch,
              &trace);
  // Standing still: w = -v_A - v_B = (0, 0): the reciprocal view expects no collision.
  CHECK(trace.candidates[0].min_ttc == kInf);
  // Straight ahead: w = 2(2,0) - (2,0) - (-2,0) = (4, 0): TTC 2.5 s, as without reciprocity.
  CHECK(trace.candidates[1].min_ttc == Approx(2.5));
  CHECK_FALSE(trace.candidates[1].safe);
}

TEST_CASE("cndVelocity: a wall ahead rejects velocities into it, keeps parallel ones") {
  const CtmatShape shape = capsule();
  // Wall face at x = 3, 2 m ahead of A's front (x = 1 at heading 0).
  const Polygon wall{{{3, -5}, {4, -5}, {4, 5}, {3, 5}}};
  PlacedShape wall_shape;
  REQUIRE(obstacleEdgesShape(wall, Vec2{0, 0}, 10.0, wall_shape));
  CHECK(wall_shape.tuples.size() == 4);
  const CndBody body{&wall_shape, Vec2{0, 0}, true};
  CndSettings settings;
  settings.obstacle_time_horizon = 1.5;
  settings.max_speed = 2.0;
  settings.speeds = 4;
  settings.ttc_weight = 0.0;
  CndScratch scratch;
  CndTrace trace;
  const Vec2 chosen = cndVelocity(shape, Pose{{0, 0}, 0.0}, Vec2{0, 0}, Vec2{2, 0}, settings,
                                  &body, 1, scratch, &trace);
  // Straight into the wall at 2 m/s: the capsule's front (x = 1) meets x = 3 after 1 s.
  CHECK(trace.candidates[1].min_ttc == Approx(1.0));
  CHECK_FALSE(trace.candidates[1].safe);
  // Grid speeds are quadratic: 2 * (m/4)^2 = 0.125, 0.5, 1.125, 2 m/s. At 1.125 m/s the same
  // 2 m gap takes 1.78 s > 1.5 s: kept.
  const CndCandidate& slow = trace.candidates[2 + 2];  // heading 0, third speed
  CHECK(slow.velocity == Vec2{1.125, 0});
  CHECK(slow.min_ttc == Approx(2.0 / 1.125));
  CHECK(slow.safe);
  // Parallel to the wall: never hits.
  const CndCandidate& along = trace.candidates[2 + 4 * 4 + 3];
  CHECK(along.safe);
  CHECK(chosen == Vec2{1.125, 0});  // the safe candidate closest to (2, 0)
}

TEST_CASE("cndVelocity: an existing overlap only accepts velocities that shrink it") {
  const CtmatShape shape = capsule();
  // B overlaps A's front by 0.5 m; both at rest, both heading +x.
  const PlacedShape b = placeShape(shape, Pose{{1.5, 0}, 0.0});
  const CndBody body{&b, Vec2{0, 0}, false};
  CndSettings settings;
  settings.max_speed = 1.0;
  settings.speeds = 2;
  settings.directions = 4;
  settings.reciprocal = false;
  settings.time_step = 0.1;
  CndScratch scratch;
  CndTrace trace;
  const Vec2 chosen = cndVelocity(shape, Pose{{0, 0}, 0.0}, Vec2{0, 0}, Vec2{1, 0}, settings,
                                  &body, 1, scratch, &trace);
  // Zero (no change) and v_pref (deeper) are rejected; backing away (-x) is accepted.
  CHECK_FALSE(trace.candidates[0].safe);
  CHECK_FALSE(trace.candidates[1].safe);
  bool found_back = false;
  for (const CndCandidate& c : trace.candidates)
    if (c.velocity.x < -0.9) {
      found_back = true;
      CHECK(c.safe);
    }
  CHECK(found_back);
  // Whatever wins never pushes further into B.
  REQUIRE(trace.chosen >= 0);
  CHECK(trace.candidates[trace.chosen].safe);
  CHECK(chosen.x <= 1e-12);
}

TEST_CASE("cndVelocity: with no safe candidate the least deepening one wins") {
  // Discs, so that turning changes nothing and only the motion counts.
  CtmatShape shape;
  shape.circles = {Circle{{0, 0}, 0.5}};
  // B overlaps A by 0.5 m and drives into A at 2 m/s; A can do at most 1 m/s.
  const PlacedShape b = placeShape(shape, Pose{{0.5, 0}, kPi});
  const CndBody body{&b, Vec2{-2, 0}, false};
  CndSettings settings;
  settings.max_speed = 1.0;
  settings.speeds = 2;
  settings.directions = 8;
  settings.reciprocal = false;
  CndScratch scratch;
  CndTrace trace;
  const Vec2 chosen = cndVelocity(shape, Pose{{0, 0}, 0.0}, Vec2{0, 0}, Vec2{1, 0}, settings,
                                  &body, 1, scratch, &trace);
  CHECK(trace.fallback);
  for (const CndCandidate& c : trace.candidates) CHECK_FALSE(c.safe);
  // Backing off at full speed loses the least depth.
  CHECK(chosen.x == Approx(-1.0));
  CHECK(chosen.y == Approx(0.0).epsilon(1e-9));
}

TEST_CASE("cndVelocity: a turn limit keeps every candidate within the heading window") {
  CndSettings settings;
  settings.max_speed = 2.0;
  settings.directions = 3;
  settings.speeds = 2;
  settings.max_turn = 0.1;
  CndScratch scratch;
  CndTrace trace;
  // The goal lies straight to the left; the agent faces +x.
  const Vec2 v = cndVelocity(capsule(), Pose{{0, 0}, 0.0}, Vec2{1, 0}, Vec2{0, 1}, settings,
                             nullptr, 0, scratch, &trace);
  // zero, clamped v_pref, then 3 headings x (creep + 2 speeds).
  REQUIRE(trace.candidates.size() == 2 + 3 * 3);
  const Vec2 clamped = trace.candidates[1].velocity;
  CHECK(norm(clamped) == Approx(1.0));
  CHECK(angleOf(clamped) == Approx(0.1));
  for (std::size_t k = 1; k < trace.candidates.size(); ++k)
    CHECK(std::fabs(angleOf(trace.candidates[k].velocity)) <= 0.1 + 1e-12);
  CHECK(norm(trace.candidates[2].velocity) == Approx(0.02));  // creep: 1 % of max speed
  CHECK(trace.candidates[2].velocity.y < 0.0);               // first heading: theta - 0.1
  // Nothing in the way, yet |v - (0, 1)| is smallest for the slowest speed at the left end of
  // the window: the agent creeps while turning towards its goal.
  CHECK(v == trace.candidates[2 + 2 * 3].velocity);
  CHECK(angleOf(v) == Approx(0.1));
  CHECK(norm(v) == Approx(0.02));
}

TEST_CASE("cndVelocity: no bodies -> v_pref, clipped to max speed") {
  CndSettings settings;
  settings.max_speed = 1.0;
  CndScratch scratch;
  CHECK(cndVelocity(capsule(), Pose{}, Vec2{}, Vec2{0.3, 0.4}, settings, nullptr, 0, scratch) ==
        Vec2{0.3, 0.4});
  const Vec2 v = cndVelocity(capsule(), Pose{}, Vec2{}, Vec2{3, 4}, settings, nullptr, 0, scratch);
  CHECK(v.x == Approx(0.6));
  CHECK(v.y == Approx(0.8));
}

namespace {

AgentType pedestrianType() {
  AgentType t;
  t.name = "pedestrian";
  t.motion = MotionModel::Pedestrian;
  t.shape.circles = {Circle{{0.0, 0.10}, 0.15}, Circle{{0.0, -0.10}, 0.15}};
  t.shape.edges = {{0, 1}};
  t.wheelbase = 0.0;
  t.width = 0.5;
  t.body_x_min = -0.15;
  t.body_x_max = 0.15;
  t.bounding_radius = 0.25;
  t.v_max = 2.5;
  t.type_code = 1;
  return t;
}

ParamSet methodParams() {
  registerAll();
  ParamTable& table = ParamTable::instance();
  if (table.find("orca.time_horizon") == nullptr) table.add(orcaParamSpecs());
  if (table.find("cnd.time_horizon") == nullptr) table.add(cndParamSpecs());
  return ParamSet::defaults();
}

// Two pedestrians swap places head-on under the given method; returns the smallest shape
// separation seen and whether both arrived.
std::pair<double, bool> headOnSwap(std::unique_ptr<Method> method) {
  WorldConfig cfg;
  World world(cfg, {pedestrianType()}, methodParams());
  world.setMethod(std::move(method));
  AgentDef a;
  a.type = "pedestrian";
  a.position = {-6, 0};
  a.goal = {6, 0};
  a.goal_tolerance = 0.3;
  AgentDef b = a;
  b.position = {6, 0.05};
  b.heading = kPi;
  b.goal = {-6, 0.05};
  world.addAgent(a);
  world.addAgent(b);
  double min_sep = kInf;
  for (int step = 0; step < 30 * 30; ++step) {
    world.step();
    min_sep = std::min(min_sep, shapeSeparation(world.shapes()[0], world.shapes()[1]));
  }
  return {min_sep, world.agents()[0].reached_goal && world.agents()[1].reached_goal};
}

}  // namespace

TEST_CASE("cnd and orca methods: two pedestrians swap head-on without contact") {
  const auto [cnd_sep, cnd_arrived] = headOnSwap(makeCnd());
  CHECK(cnd_arrived);
  CHECK(cnd_sep > 0.0);
  const auto [orca_sep, orca_arrived] = headOnSwap(makeOrca());
  CHECK(orca_arrived);
  CHECK(orca_sep > 0.0);
}
