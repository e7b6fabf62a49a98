#include <doctest/doctest.h>

#include <vector>

#include "autorvo/neighbours.hpp"

using namespace arvo;

namespace {

// A hand-built snapshot: agents with the given bounding circles and ids, optionally indexed.
struct Fixture {
  std::vector<Agent> agents;
  std::vector<PlacedShape> shapes;
  std::vector<Polygon> obstacles;
  SpatialIndex index;

  void add(AgentId id, Vec2 c, double r) {
    Agent a;
    a.id = id;
    agents.push_back(a);
    PlacedShape s;
    s.bound = Circle{c, r};
    shapes.push_back(s);
  }
  Snapshot snapshot(bool with_index) {
    std::vector<Circle> bounds;
    for (const PlacedShape& s : shapes) bounds.push_back(s.bound);
    index.build(bounds, 3.0);
    Snapshot snap;
    snap.agents = &agents;
    snap.shapes = &shapes;
    snap.obstacles = &obstacles;
    snap.index = with_index ? &index : nullptr;
    return snap;
  }
};

std::vector<int> indices(const std::vector<Neighbour>& found, Neighbour::Kind kind) {
  std::vector<int> out;
  for (const Neighbour& n : found)
    if (n.kind == kind) out.push_back(n.index);
  return out;
}

}  // namespace

TEST_CASE("findNeighbours: nearest K by bounding-circle gap, ties by id, self excluded") {
  Fixture f;
  f.add(10, {0, 0}, 1.0);    // 0: the querying agent
  f.add(11, {5, 0}, 1.0);    // 1: gap 3
  f.add(12, {0, 4}, 0.5);    // 2: gap 2.5
  f.add(3, {-4.5, 0}, 1.5);  // 3: gap 2 (id 3)
  f.add(2, {0, -4}, 1.0);    // 4: gap 2 (id 2, wins the tie against id 3)
  f.add(13, {30, 0}, 1.0);   // 5: gap 28, out of range
  f.add(14, {1, 0}, 1.0);    // 6: overlapping bounds, gap -1

  for (bool with_index : {true, false}) {
    CAPTURE(with_index);
    std::vector<Neighbour> found;
    const Snapshot snap = f.snapshot(with_index);
    findNeighbours(snap, 0, 10.0, 4, found);
    REQUIRE(found.size() == 4);
    CHECK(indices(found, Neighbour::Kind::Agent) == std::vector<int>{6, 4, 3, 2});
    CHECK(found[0].gap == doctest::Approx(-1.0));
    CHECK(found[1].gap == doctest::Approx(2.0));
    CHECK(found[3].gap == doctest::Approx(2.5));
    CHECK(countAgentNeighbours(found) == 4);

    findNeighbours(snap, 0, 10.0, -1, found);  // no limit: everything within 10 m of gap
    CHECK(indices(found, Neighbour::Kind::Agent) == std::vector<int>{6, 4, 3, 2, 1});

    findNeighbours(snap, 0, 2.2, 10, found);  // range cuts at the gap, not the centre distance
    CHECK(indices(found, Neighbour::Kind::Agent) == std::vector<int>{6, 4, 3});

    findNeighbours(snap, 0, 10.0, 0, found);
    CHECK(found.empty());
  }
}

TEST_CASE("findNeighbours: obstacles within range come after the agents, by index") {
  Fixture f;
  f.add(0, {0, 0}, 1.0);
  f.add(1, {3, 0}, 1.0);
  // Square 1 m thick wall whose near face is at x = -4 (gap 3 from the bounding circle).
  f.obstacles.push_back(Polygon{{{-5, -5}, {-4, -5}, {-4, 5}, {-5, 5}}});
  // Far square: near face at y = 20 (gap 19).
  f.obstacles.push_back(Polygon{{{-1, 20}, {1, 20}, {1, 22}, {-1, 22}}});
  // Clockwise triangle containing the agent's centre (negative gap).
  f.obstacles.push_back(Polygon{{{0, 2}, {2, -2}, {-2, -2}}});

  std::vector<Neighbour> found;
  const Snapshot snap = f.snapshot(true);
  findNeighbours(snap, 0, 5.0, 10, found);
  REQUIRE(found.size() == 3);
  CHECK(found[0].kind == Neighbour::Kind::Agent);
  CHECK(found[0].index == 1);
  CHECK(indices(found, Neighbour::Kind::Obstacle) == std::vector<int>{0, 2});
  CHECK(found[1].gap == doctest::Approx(3.0));
  CHECK(found[2].gap < 0.0);
  CHECK(countAgentNeighbours(found) == 1);

  // Separate ranges: no agents within 0.5 m, but the far obstacle within 25 m.
  findNeighbours(snap, 0, 0.5, 10, 25.0, found);
  CHECK(countAgentNeighbours(found) == 0);
  CHECK(indices(found, Neighbour::Kind::Obstacle) == std::vector<int>{0, 1, 2});
}

TEST_CASE("findNeighbours: out-of-range agent index yields nothing") {
  Fixture f;
  f.add(0, {0, 0}, 1.0);
  std::vector<Neighbour> found{{Neighbour::Kind::Agent, 5, 1.0}};
  const Snapshot snap = f.snapshot(true);
  findNeighbours(snap, 7, 10.0, 10, found);
  CHECK(found.empty());
  findNeighbours(snap, 0, 10.0, 10, found);  // alone
  CHECK(found.empty());
}
