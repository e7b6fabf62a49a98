// Roadmap: corner nodes at the clearance, sight lines, shortest paths round walls.
#include <doctest/doctest.h>

#include <cmath>

#include "engine/core/roadmap.hpp"

using namespace arvo;

namespace {
Polygon box(double x0, double y0, double x1, double y1) {
  return Polygon{{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}};
}
}  // namespace

TEST_CASE("roadmap: a square's corners are offset along the miter by the clearance") {
  for (const bool clockwise : {false, true}) {
    Polygon sq = box(0, 0, 2, 2);
    if (clockwise) std::swap(sq.vertices[1], sq.vertices[3]);
    const Roadmap map({sq}, 0.5);
    REQUIRE(map.nodeCount() == 4);
    for (const Vec2 n : map.nodes()) {
      // Each node is 0.5 m from both edges of its corner: (-0.5, -0.5), (2.5, -0.5), ...
      CHECK(std::abs(std::abs(n.x - 1.0) - 1.5) < 1e-12);
      CHECK(std::abs(std::abs(n.y - 1.0) - 1.5) < 1e-12);
      CHECK(polygonSignedDistance(sq, n) == doctest::Approx(0.5 * std::sqrt(2.0)));
    }
  }
}

TEST_CASE("roadmap: no obstacles, or the goal in sight, is direct") {
  const Roadmap empty({}, 0.5);
  const Waypoint a = empty.next({0, 0}, {10, 0});
  CHECK(a.direct);
  CHECK(a.point.x == 10.0);
  CHECK(a.remaining == 0.0);
  const Roadmap map({box(4, 2, 6, 4)}, 0.5);  // beside the line, 2 m off it
  const Waypoint b = map.next({0, 0}, {10, 0});
  CHECK(b.direct);
  CHECK(b.point.x == 10.0);
}

TEST_CASE("roadmap: a wall with a gap is passed through the gap by the shortest way") {
  // Wall x in [0, 1]; a gap y in [-1.5, 1.5] between its two halves.
  const std::vector<Polygon> walls = {box(0, 1.5, 1, 20), box(0, -20, 1, -1.5)};
  const double c = 0.5;
  const Roadmap map(walls, c);
  // From beside the upper half, the goal mirrored beyond the wall.
  const Vec2 from{-3, 6}, goal{4, 6};
  const Waypoint w = map.next(from, goal);
  REQUIRE_FALSE(w.direct);
  // First corner: the upper wall's lower-left corner (0, 1.5) offset to (-0.5, 1.0).
  CHECK(w.point.x == doctest::Approx(-0.5));
  CHECK(w.point.y == doctest::Approx(1.0));
  // Then its lower-right corner (1.5, 1.0), then the goal.
  CHECK(w.remaining == doctest::Approx(2.0 + std::hypot(4 - 1.5, 6 - 1.0)));
  // Walking on, at the second corner's sight line the goal is next after it.
  const Waypoint w2 = map.next({-0.5, 1.0}, goal);
  CHECK(w2.point.x == doctest::Approx(1.5));
  CHECK(w2.point.y == doctest::Approx(1.0));
  // In the gap a goal straight ahead is in sight; one up beside the wall is not yet (the line
  // would graze the corner (1, 1.5) at 0.32 m < 0.5 m).
  CHECK(map.next({0.5, 0.0}, {4, 0}).direct);
  CHECK_FALSE(map.next({0.5, 0.0}, goal).direct);
}

TEST_CASE("roadmap: an agent pressed against the wall still gets a path out") {
  const Roadmap map({box(0, 1.5, 1, 20), box(0, -20, 1, -1.5)}, 0.5);
  const Waypoint w = map.next({-0.05, 6}, {4, 6});  // 5 cm from the wall, well inside 0.5 m
  REQUIRE_FALSE(w.direct);
  CHECK(w.point.x == doctest::Approx(-0.5));
  CHECK(w.point.y == doctest::Approx(1.0));
}

TEST_CASE("roadmap: a gap narrower than twice the clearance is no way through") {
  // Gap of 0.8 m, clearance 0.5 m: the corners' nodes sit inside each other's clearance.
  const Roadmap map({box(0, 0.4, 1, 20), box(0, -20, 1, -0.4)}, 0.5);
  const Waypoint w = map.next({-3, 6}, {4, 6});
  REQUIRE_FALSE(w.direct);
  CHECK(w.point.y > 19.0);  // round the wall's upper end: no sight line through the gap
}

TEST_CASE("roadmap: route gives the whole path through the gap, and nothing when walled off") {
  const std::vector<Polygon> walls = {box(0, 1.5, 1, 20), box(0, -20, 1, -1.5)};
  const Roadmap map(walls, 0.5);
  const Vec2 from{-3, 6}, goal{4, 6};
  const std::vector<Vec2> path = map.route(from, goal);
  REQUIRE(path.size() == 4);
  CHECK(path.front() == from);
  CHECK(path.back() == goal);
  CHECK(path[1].x == doctest::Approx(-0.5));
  CHECK(path[2].x == doctest::Approx(1.5));
  double length = 0.0;
  for (std::size_t k = 1; k < path.size(); ++k) length += norm(path[k] - path[k - 1]);
  const Waypoint w = map.next(from, goal);
  CHECK(length == doctest::Approx(norm(w.point - from) + w.remaining));
  // In sight: just the two ends.
  CHECK(map.route({-3, 6}, {-3, -6}).size() == 2);
  // The gap (3 m) is narrower than twice a clearance of 1.6 m: the route goes round the wall.
  const std::vector<Vec2> round = Roadmap(walls, 1.6).route(from, goal);
  REQUIRE(round.size() >= 3);
  CHECK(round[1].y > 20.0);
  // A goal inside a closed room: no route.
  const std::vector<Polygon> room = {box(2, 3, 8, 3.5), box(2, 8.5, 8, 9), box(2, 3, 2.5, 9),
                                     box(7.5, 3, 8, 9)};
  CHECK(Roadmap(room, 0.5).route(from, {5, 6}).empty());
}

TEST_CASE("roadmap: pointAlong walks a polyline by arc length") {
  const std::vector<Vec2> path{{0, 0}, {3, 0}, {3, 4}};
  CHECK(pointAlong(path, 0.0) == Vec2{0, 0});
  CHECK(pointAlong(path, 2.0) == Vec2{2, 0});
  CHECK(pointAlong(path, 5.0) == Vec2{3, 2});
  CHECK(pointAlong(path, 99.0) == Vec2{3, 4});
  CHECK(pointAlong({{1, 1}}, 2.0) == Vec2{1, 1});
}
