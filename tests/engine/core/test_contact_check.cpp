// Box2D contact check vs the exact CTMAT geometry on random configurations.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <string>
#include <utility>

#include "engine/core/contact_check.hpp"

using namespace arvo;

namespace {

// Spec 2.3 templates (body frame, metres).
CtmatShape carShape() {
  CtmatShape s;
  s.circles = {{{0.10, 0}, 0.90},   {{2.80, 0}, 0.90},    {{3.50, 0.70}, 0.20},
               {{3.50, -0.70}, 0.20}, {{-0.60, 0.70}, 0.20}, {{-0.60, -0.70}, 0.20}};
  s.edges = {{0, 1}, {1, 2}, {1, 3}, {0, 4}, {0, 5}};
  return s;
}
CtmatShape tricycleShape() {
  CtmatShape s;
  s.circles = {{{0.0, 0}, 0.60}, {{0.60, 0}, 0.60}, {{1.90, 0}, 0.30}};
  s.edges = {{0, 1}, {1, 2}};
  return s;
}
CtmatShape bicycleShape() {
  CtmatShape s;
  s.circles = {{{-0.05, 0}, 0.30}, {{1.10, 0}, 0.30}};
  s.edges = {{0, 1}};
  return s;
}
CtmatShape pedestrianShape() {
  CtmatShape s;
  s.circles = {{{0, 0.10}, 0.15}, {{0, -0.10}, 0.15}};
  s.edges = {{0, 1}};
  return s;
}
const std::vector<CtmatShape>& templates() {
  static const std::vector<CtmatShape> t = {carShape(), tricycleShape(), bicycleShape(),
                                            pedestrianShape()};
  return t;
}

/// Exact signed distance: gap when apart, minus the penetration depth when overlapping.
double exactSigned(const PlacedShape& a, const PlacedShape& b) {
  const double sep = shapeSeparation(a, b);
  return sep > 0.0 ? sep : -shapePenetrationDepth(a, b);
}

/// Box2D signed separation of the single pair in a two-agent report (+inf if not seen).
double reportSigned(const ContactReport& r, bool* deep) {
  *deep = false;
  if (!r.agent_pairs.empty()) {
    *deep = r.agent_pairs[0].deep;
    return r.agent_pairs[0].separation;
  }
  return r.min_separation;
}

Polygon lShape(bool clockwise) {
  Polygon p;
  p.vertices = {{0, 0}, {10, 0}, {10, 3}, {3, 3}, {3, 10}, {0, 10}};
  if (clockwise) std::reverse(p.vertices.begin(), p.vertices.end());
  return p;
}

double triangleArea(const Polygon& poly, const std::array<int, 3>& t) {
  const Vec2 a = poly.vertices[t[0]], b = poly.vertices[t[1]], c = poly.vertices[t[2]];
  return 0.5 * cross(b - a, c - a);
}

}  // namespace

TEST_CASE("triangulation: L shape of either winding, collinear vertices dropped") {
  for (bool cw : {false, true}) {
    const Polygon l = lShape(cw);
    const auto tris = triangulatePolygon(l);
    REQUIRE(tris.size() == 4);
    double area = 0.0;
    for (const auto& t : tris) {
      CHECK(triangleArea(l, t) > 0.0);  // counter-clockwise
      area += triangleArea(l, t);
    }
    CHECK(area == doctest::Approx(51.0));  // 10*3 + 3*7
  }
  Polygon square;
  square.vertices = {{0, 0}, {1, 0}, {2, 0}, {2, 2}, {0, 2}};  // (1,0) lies on an edge
  const auto tris = triangulatePolygon(square);
  CHECK(tris.size() == 2);
  double area = 0.0;
  for (const auto& t : tris) area += triangleArea(square, t);
  CHECK(area == doctest::Approx(4.0));

  ContactChecker checker({lShape(false), lShape(true), square});
  CHECK(checker.obstacleCount() == 3);
  CHECK(checker.triangleCount() == 10);
}

TEST_CASE("agent pairs: Box2D separation matches the exact CTMAT distance on random poses") {
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  ContactChecker checker({});  // one checker for all: exercises MoveProxy
  int separated = 0, shallow = 0, deep = 0, mismatched_sets = 0;
  double worst = 0.0;
  const int kConfigs = 1500;
  for (int n = 0; n < kConfigs; ++n) {
    const CtmatShape& ta = templates()[n % 4];
    const CtmatShape& tb = templates()[(n / 4) % 4];
    const Pose pa{{-40.0 + 80.0 * unit(rng), -40.0 + 80.0 * unit(rng)}, kTwoPi * unit(rng)};
    const PlacedShape a = placeShape(ta, pa);
    const Circle ba = ta.boundingCircle(), bb = tb.boundingCircle();
    const double reach = (0.3 + 0.9 * unit(rng)) * (ba.r + bb.r);
    const double dir = kTwoPi * unit(rng);
    const double heading = kTwoPi * unit(rng);
    // Put B's bounding centre at distance `reach` from A's.
    const Vec2 b_centre = a.bound.c + reach * unitFromAngle(dir);
    const Pose pb{b_centre - rotate(bb.c, heading), heading};
    const PlacedShape b = placeShape(tb, pb);

    const double exact = exactSigned(a, b);
    const ContactReport r = checker.check({a, b});
    bool is_deep = false;
    const double box = reportSigned(r, &is_deep);
    if (exact < checker.margin()) REQUIRE(r.candidate_pairs == 1);
    if (r.candidate_pairs == 0) continue;

    // Beyond the margin the broad phase drops some tuple pairs, so only the near field is
    // compared (the closest tuple pair is always within it).
    if (exact >= checker.margin() - 0.1) continue;
    // The single-pair helper takes the same path without the broad phase.
    bool helper_deep = false;
    CHECK(ContactChecker::pairSeparation(a, b, &helper_deep) == doctest::Approx(box).epsilon(1e-12));
    CHECK(helper_deep == is_deep);

    const bool exact_pen = exact < 0.0;
    const bool box_pen = !r.agent_pairs.empty();
    if (exact_pen != box_pen) {
      ++mismatched_sets;
      CHECK(std::fabs(exact) < 0.02);
    }
    if (is_deep) {
      ++deep;
      // Box2D only bounds a deep overlap: the true depth is at least as large.
      CHECK(-exact >= -box - 0.005);
      CHECK(r.agent_pairs.size() == 1);
      CHECK(r.agent_pairs[0].depth == doctest::Approx(-exact));
    } else {
      if (exact > 0.0) ++separated; else ++shallow;
      worst = std::max(worst, std::fabs(box - exact));
      CHECK(std::fabs(box - exact) <= 0.02);
      if (box_pen) CHECK(r.agent_pairs[0].depth == doctest::Approx(-exact));
    }
  }
  MESSAGE("separated " << separated << ", shallow " << shallow << ", deep " << deep
                       << ", set mismatches " << mismatched_sets << ", worst |error| " << worst);
  CHECK(separated + shallow + deep >= 1000);
  CHECK(separated >= 200);
  CHECK(shallow >= 100);
  CHECK(deep >= 50);
  // Inscribed 48-gons lose at most 0.0021 R: far below the 2 cm the task allows.
  CHECK(worst < 0.005);
}

TEST_CASE("agent-obstacle: Box2D triangles match shapePolygonSignedDistance near an L shape") {
  for (bool cw : {false, true}) {
    const Polygon l = lShape(cw);
    ContactChecker checker({l});
    std::mt19937_64 rng(cw ? 7 : 8);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    int separated = 0, shallow = 0, deep = 0;
    double worst = 0.0;
    for (int n = 0; n < 2000; ++n) {
      const CtmatShape& t = templates()[n % 4];
      const Pose p{{-4.0 + 18.0 * unit(rng), -4.0 + 18.0 * unit(rng)}, kTwoPi * unit(rng)};
      const PlacedShape a = placeShape(t, p);
      const double exact = shapePolygonSignedDistance(a, l);
      bool is_deep = false;
      const double box = checker.obstacleSeparation(a, 0, &is_deep);
      const ContactReport r = checker.check({a});
      const bool box_pen = !r.obstacle_hits.empty();
      if (box_pen != (exact < 0.0)) CHECK(std::fabs(exact) < 0.02);
      if (box_pen) {
        CHECK(r.obstacle_hits[0].separation == doctest::Approx(box).epsilon(1e-12));
        CHECK(r.obstacle_hits[0].deep == is_deep);
        CHECK(r.obstacle_hits[0].depth == doctest::Approx(std::max(0.0, -exact)));
      } else if (box < checker.margin()) {
        CHECK(r.min_obstacle_separation == doctest::Approx(box).epsilon(1e-12));
      }
      if (is_deep) {
        ++deep;
        CHECK(exact < 0.0);
        continue;
      }
      // Shallow: the overlap does not reach an agent core, so the contact is with one edge (or
      // the reflex corner) and Box2D's per-triangle depth is the depth into the polygon.
      if (exact > 0.0) ++separated; else ++shallow;
      worst = std::max(worst, std::fabs(box - exact));
      CHECK(std::fabs(box - exact) <= 0.02);
    }
    MESSAGE("winding " << std::string(cw ? "cw" : "ccw") << ": separated " << separated << ", shallow "
                       << shallow << ", deep " << deep << ", worst |error| " << worst);
    CHECK(separated >= 200);
    CHECK(shallow >= 50);
    CHECK(deep >= 50);
  }
}

TEST_CASE("agent-obstacle: an agent entirely inside an obstacle is a deep hit") {
  const Polygon l = lShape(false);
  ContactChecker checker({l});
  // A car along the L's vertical arm (x in [0, 3]): body x in [0.6, 2.4], y in [3.45, 7.95].
  const PlacedShape inside = placeShape(carShape(), {{1.5, 4.25}, kPi / 2});
  const PlacedShape straddling = placeShape(carShape(), {{-0.5, 5.0}, kPi / 2});
  const PlacedShape outside = placeShape(carShape(), {{6.0, 6.0}, 0.0});
  const ContactReport r = checker.check({inside, straddling, outside}, nullptr, 0.0);
  REQUIRE(r.obstacle_hits.size() == 2);
  CHECK(r.obstacle_hits[0].agent == 0);
  CHECK(r.obstacle_hits[0].deep);
  CHECK(r.obstacle_hits[0].inside);
  CHECK(r.obstacle_hits[0].depth > 0.9);  // at least the car's half width
  CHECK(r.obstacle_hits[1].agent == 1);
  CHECK_FALSE(r.obstacle_hits[1].inside);
  CHECK(shapePolygonSignedDistance(inside, l) < -0.9);
  CHECK(r.min_obstacle_separation <= -0.9);
  // The car 3 m right of the vertical arm is clear of it (x >= 5.1, above the foot at y <= 3).
  bool deep = true;
  CHECK(checker.obstacleSeparation(outside, 0, &deep) ==
        doctest::Approx(shapePolygonSignedDistance(outside, l)).epsilon(0.005));
  CHECK_FALSE(deep);
}

TEST_CASE("threshold, ids and a pair overlapping by 0.3 m") {
  ContactChecker checker({});
  // Two cars side by side, 1.5 m apart laterally: widths 1.8 overlap by 0.3 m.
  const PlacedShape a = placeShape(carShape(), {{0, 0}, 0.0});
  const PlacedShape b = placeShape(carShape(), {{0, 1.5}, 0.0});
  const PlacedShape far = placeShape(pedestrianShape(), {{30, 30}, 0.0});
  const std::vector<std::int64_t> ids = {7, 3, 11};
  ContactReport r = checker.check({a, b, far}, &ids, 0.0);
  REQUIRE(r.agent_pairs.size() == 1);
  CHECK(r.agent_pairs[0].a == 0);
  CHECK(r.agent_pairs[0].b == 1);
  CHECK(r.agent_pairs[0].id_a == 7);
  CHECK(r.agent_pairs[0].id_b == 3);
  CHECK(r.agent_pairs[0].separation == doctest::Approx(-0.3).epsilon(1e-3));
  CHECK(r.agent_pairs[0].depth == doctest::Approx(0.3).epsilon(1e-6));
  CHECK_FALSE(r.agent_pairs[0].deep);
  CHECK(r.candidate_pairs == 1);  // the pedestrian is far outside the 2 m margin
  CHECK(r.min_separation == doctest::Approx(-0.3).epsilon(1e-3));
  CHECK(r.min_separation_a == 0);
  CHECK(r.min_separation_b == 1);
  CHECK(checker.check({a, b, far}, &ids, 0.29).agent_pairs.size() == 1);
  CHECK(checker.check({a, b, far}, &ids, 0.31).agent_pairs.empty());
  // Far from the origin float Box2D still resolves the pair: queries are relative to a tuple.
  const Vec2 shift{5000.0, -3000.0};
  const PlacedShape a_far = placeShape(carShape(), {shift, 0.0});
  const PlacedShape b_far = placeShape(carShape(), {shift + Vec2{0, 1.5}, 0.0});
  CHECK(ContactChecker::pairSeparation(a_far, b_far) ==
        doctest::Approx(r.agent_pairs[0].separation).epsilon(1e-4));
  // Fewer shapes than last time: surplus proxies go; more again: they come back.
  CHECK(checker.check({a}).candidate_pairs == 0);
  CHECK(checker.check({a, b, far}).agent_pairs.size() == 1);
}

TEST_CASE("many moving agents: reported pairs match brute-force exact geometry") {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int kAgents = 80;
  std::vector<int> kind(kAgents);
  std::vector<Pose> pose(kAgents);
  std::vector<Vec2> vel(kAgents);
  for (int i = 0; i < kAgents; ++i) {
    kind[i] = i % 4;
    pose[i] = {{30.0 * unit(rng), 30.0 * unit(rng)}, kTwoPi * unit(rng)};
    vel[i] = {-1.0 + 2.0 * unit(rng), -1.0 + 2.0 * unit(rng)};
  }
  ContactChecker checker({});
  int total_pen = 0;
  for (int step = 0; step < 20; ++step) {
    std::vector<PlacedShape> shapes;
    for (int i = 0; i < kAgents; ++i) {
      pose[i].p += vel[i] * 0.5;
      pose[i].theta += 0.05 * (i % 3 - 1);
      shapes.push_back(placeShape(templates()[kind[i]], pose[i]));
    }
    const ContactReport r = checker.check(shapes);
    std::set<std::pair<int, int>> reported;
    for (const PairContact& c : r.agent_pairs) reported.insert({c.a, c.b});
    CHECK(std::is_sorted(r.agent_pairs.begin(), r.agent_pairs.end(),
                         [](const PairContact& x, const PairContact& y) {
                           return std::make_pair(x.a, x.b) < std::make_pair(y.a, y.b);
                         }));
    double exact_min = std::numeric_limits<double>::infinity();
    for (int i = 0; i < kAgents; ++i)
      for (int j = i + 1; j < kAgents; ++j) {
        const double e = exactSigned(shapes[i], shapes[j]);
        exact_min = std::min(exact_min, e);
        const bool pen = e < 0.0;
        total_pen += pen ? 1 : 0;
        if (pen != (reported.count({i, j}) > 0)) CHECK(std::fabs(e) < 0.02);
      }
    // Deep overlaps use the exact depth, shallow ones Box2D's: within 2 cm either way.
    CHECK(std::fabs(r.min_separation - exact_min) < 0.02);
  }
  CHECK(total_pen > 20);
}
