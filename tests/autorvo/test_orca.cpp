#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "autorvo/orca.hpp"
#include "autorvo/registry.hpp"

using namespace arvo;
using doctest::Approx;

namespace {

double violation(const OrcaLine& l, Vec2 v) { return cross(l.direction, l.point - v); }

// Deterministic uniform numbers in [0, 1) (64-bit LCG, top bits).
struct Lcg {
  std::uint64_t s;
  double next() {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(s >> 11) * (1.0 / 9007199254740992.0);
  }
};

// Membership in the truncated VO: some t in [0, tau] has |t x - p| <= R.
bool inVo(Vec2 x, Vec2 p, double R, double tau) {
  const double xx = normSq(x);
  const double t = xx > 0.0 ? std::clamp(dot(x, p) / xx, 0.0, tau) : 0.0;
  return norm(t * x - p) <= R;
}

// Closest point to w on the boundary of the truncated VO, found by dense sampling of the
// boundary (two leg rays from the tangent points on the cut-off circle plus the cut-off arc).
Vec2 closestVoBoundaryPoint(Vec2 w, Vec2 p, double R, double tau) {
  double best = std::numeric_limits<double>::infinity();
  Vec2 best_x;
  const Vec2 c = p / tau;
  const double rc = R / tau;
  const int n = 200000;
  for (int k = 0; k < n; ++k) {
    const double a = kTwoPi * k / n;
    const Vec2 x = c + rc * unitFromAngle(a);
    // On the boundary iff points just outside the arc are outside the VO.
    if (inVo(x + 1e-9 * unitFromAngle(a), p, R, tau)) continue;
    if (norm(x - w) < best) best = norm(x - w), best_x = x;
  }
  const double leg = std::sqrt(normSq(p) - R * R);
  for (int side = -1; side <= 1; side += 2) {
    const Vec2 dir = rotate(normalized(p), side * std::asin(R / norm(p)));
    const Vec2 start = dir * (leg / tau);  // tangent point on the cut-off circle
    const double s = std::max(0.0, dot(w - start, dir));
    const Vec2 x = start + s * dir;
    if (norm(x - w) < best) best = norm(x - w), best_x = x;
  }
  return best_x;
}

}  // namespace

TEST_CASE("orcaAgentLine: head-on disks, leg branch (hand-computed)") {
  // A at the origin moving +x at 1 m/s, B 10 m ahead moving -x; radii 1, tau 10 s.
  const OrcaDisk a{{0, 0}, {1, 0}, 1.0};
  const OrcaDisk b{{10, 0}, {-1, 0}, 1.0};
  const OrcaLine la = orcaAgentLine(a, b, 10.0, 0.25);
  // w - p/tau = (1, 0) points towards B: legs. cross(p, w - p/tau) = 0 -> right leg.
  const double leg = std::sqrt(96.0);
  CHECK(la.direction.x == Approx(-leg / 10.0));
  CHECK(la.direction.y == Approx(0.2));
  // u = (w.d)d - w = (-0.08, -0.39192); point = v_A + u/2.
  CHECK(la.point.x == Approx(1.0 - 0.04));
  CHECK(la.point.y == Approx(-0.2 * 2.0 * leg / 10.0 / 2.0));
  // Inward normal (left of the direction) points to -y: A dodges to its right.
  const Vec2 inward = perp(la.direction);
  CHECK(inward.x == Approx(-0.2));
  CHECK(inward.y == Approx(-leg / 10.0));
  // The current velocity is forbidden, a velocity veering right by 0.5 m/s is allowed.
  CHECK(violation(la, a.velocity) > 0.0);
  CHECK(violation(la, Vec2{1.0, -0.5}) < 0.0);

  // B's line is A's rotated by 180 degrees: it also dodges to its own right (+y).
  const OrcaLine lb = orcaAgentLine(b, a, 10.0, 0.25);
  CHECK(lb.direction.x == Approx(leg / 10.0));
  CHECK(lb.direction.y == Approx(-0.2));
  CHECK(lb.point.x == Approx(-0.96));
  CHECK(lb.point.y == Approx(-la.point.y));
}

TEST_CASE("orcaAgentLine: cut-off branch (hand-computed)") {
  // Same pair with tau 2 s: w - p/tau = (-3, 0) lies in front of the cut-off disk.
  const OrcaDisk a{{0, 0}, {1, 0}, 1.0};
  const OrcaDisk b{{10, 0}, {-1, 0}, 1.0};
  const OrcaLine l = orcaAgentLine(a, b, 2.0, 0.25);
  // Closest VO point is (4, 0) on the cut-off circle; u = (2, 0); point = v_A + u/2 = (2, 0).
  CHECK(l.direction.x == Approx(0.0));
  CHECK(l.direction.y == Approx(1.0));
  CHECK(l.point.x == Approx(2.0));
  CHECK(l.point.y == Approx(0.0));
  // Permitted: vx <= 2 (A takes half of the 2 m/s of closing speed still safe for 2 s).
  CHECK(violation(l, Vec2{2.0 - 1e-9, 3.0}) < 0.0);
  CHECK(violation(l, Vec2{2.0 + 1e-6, 0.0}) > 0.0);
}

TEST_CASE("orcaAgentLine: overlapping branch uses the time step (hand-computed)") {
  // Centres 1 m apart, radii 1: overlap by 1 m. Both at rest, time step 0.5 s.
  const OrcaDisk a{{0, 0}, {0, 0}, 1.0};
  const OrcaDisk b{{1, 0}, {0, 0}, 1.0};
  const OrcaLine l = orcaAgentLine(a, b, 10.0, 0.5);
  // w = -p/dt = (-2, 0); u = (R/dt - |w|) w/|w| = (-2, 0); point = u/2 = (-1, 0).
  CHECK(l.direction.x == Approx(0.0));
  CHECK(l.direction.y == Approx(1.0));
  CHECK(l.point.x == Approx(-1.0));
  CHECK(l.point.y == Approx(0.0));
  // A must retreat at >= 1 m/s: with B doing the same they separate by 1 m in 0.5 s.
  CHECK(violation(l, Vec2{-1.0, 5.0}) == Approx(0.0));
  CHECK(violation(l, Vec2{-0.9, 0.0}) > 0.0);
}

TEST_CASE("orcaAgentLine: u is the shortest way out of / onto the VO boundary") {
  Lcg rng{12345};
  int checked = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const OrcaDisk a{{0, 0}, {4 * rng.next() - 2, 4 * rng.next() - 2}, 0.5 + rng.next()};
    const Vec2 pos{10 * rng.next() - 5, 10 * rng.next() - 5};
    const OrcaDisk b{pos, {4 * rng.next() - 2, 4 * rng.next() - 2}, 0.5 + rng.next()};
    const double R = a.radius + b.radius;
    if (norm(pos) <= R + 0.1) continue;
    const double tau = 0.5 + 4 * rng.next();
    const OrcaLine l = orcaAgentLine(a, b, tau, 0.1);
    const Vec2 w = a.velocity - b.velocity;
    const Vec2 u = 2.0 * (l.point - a.velocity);
    const Vec2 x = closestVoBoundaryPoint(w, pos, R, tau);
    CAPTURE(trial);
    CHECK(norm(w + u - x) < 1e-3);
    // u points out of the VO when w is inside it and into it when outside.
    const Vec2 n = perp(l.direction);  // permitted side, in relative-velocity terms
    CHECK(std::fabs(norm(u) - norm(x - w)) < 1e-3);
    if (inVo(w, pos, R, tau))
      CHECK(dot(u, n) >= -1e-9);
    else
      CHECK(dot(u, n) <= 1e-9);
    ++checked;
  }
  CHECK(checked > 20);
}

TEST_CASE("linearProgram2: feasible optimum on a boundary") {
  std::vector<OrcaLine> lines{
      {{1, 0}, {0, 1}},     // vx <= 1
      {{0, 0.2}, {-1, 0}},  // vy <= 0.2
  };
  Vec2 result;
  REQUIRE(linearProgram2(lines, 5.0, Vec2{2, 0.5}, false, result) == lines.size());
  CHECK(result.x == Approx(1.0));
  CHECK(result.y == Approx(0.2));

  // An inactive constraint leaves the preferred velocity untouched.
  std::vector<OrcaLine> loose{{{3, 0}, {0, 1}}};
  REQUIRE(linearProgram2(loose, 5.0, Vec2{2, 0.5}, false, result) == 1);
  CHECK(result == Vec2{2, 0.5});

  // The speed disk clips the preferred velocity, and bounds the 1-D search along a line.
  std::vector<OrcaLine> none;
  REQUIRE(linearProgram2(none, 1.0, Vec2{3, 4}, false, result) == 0);
  CHECK(result.x == Approx(0.6));
  CHECK(result.y == Approx(0.8));
  std::vector<OrcaLine> wall{{{0, 0}, {0, 1}}};  // vx <= 0
  REQUIRE(linearProgram2(wall, 1.0, Vec2{3, 4}, false, result) == 1);
  CHECK(result.x == Approx(0.0));
  CHECK(result.y == Approx(1.0));

  // Direction mode: the extreme feasible point along the direction.
  REQUIRE(linearProgram2(lines, 5.0, Vec2{0, -1}, true, result) == lines.size());
  CHECK(result.x == Approx(0.0));
  CHECK(result.y == Approx(-5.0));
}

TEST_CASE("linearProgram2 fails on contradictory lines, linearProgram3 minimises max violation") {
  SUBCASE("two opposite parallel lines") {
    std::vector<OrcaLine> lines{
        {{-1, 0}, {0, 1}},  // vx <= -1
        {{1, 0}, {0, -1}},  // vx >= 1
    };
    Vec2 result;
    const std::size_t failed = linearProgram2(lines, 3.0, Vec2{0, 0}, false, result);
    REQUIRE(failed == 1);
    CHECK(result.x == Approx(-1.0));  // satisfies the lines before the failure
    std::vector<OrcaLine> scratch;
    linearProgram3(lines, 0, failed, 3.0, result, scratch);
    CHECK(result.x == Approx(0.0));  // both violated by 1, the least possible
    CHECK(violation(lines[0], result) == Approx(1.0));
    CHECK(violation(lines[1], result) == Approx(1.0));
    CHECK(norm(result) <= 3.0 + 1e-9);
  }
  SUBCASE("triangle: equal violations at the minimax point") {
    const double s = std::sqrt(0.5);
    std::vector<OrcaLine> lines{
        {{-1, 0}, {0, 1}},     // vx <= -1
        {{0, -1}, {-1, 0}},    // vy <= -1
        {{0.5, 0.5}, {s, -s}}, // vx + vy >= 1
    };
    Vec2 result;
    const std::size_t failed = linearProgram2(lines, 10.0, Vec2{0, 0}, false, result);
    REQUIRE(failed == 2);
    std::vector<OrcaLine> scratch;
    linearProgram3(lines, 0, failed, 10.0, result, scratch);
    // min delta s.t. vx, vy <= -1 + delta, (vx + vy - 1)/sqrt2 >= -delta: delta = 3/(2+sqrt2).
    const double delta = 3.0 / (2.0 + std::sqrt(2.0));
    CHECK(result.x == Approx(-1.0 + delta));
    CHECK(result.y == Approx(-1.0 + delta));
    for (const OrcaLine& l : lines) CHECK(violation(l, result) == Approx(delta));
  }
  SUBCASE("obstacle lines stay hard") {
    std::vector<OrcaLine> lines{
        {{-1, 0}, {0, 1}},  // obstacle: vx <= -1
        {{1, 0}, {0, -1}},  // agent: vx >= 1
    };
    Vec2 result;
    const std::size_t failed = linearProgram2(lines, 3.0, Vec2{0, 0}, false, result);
    REQUIRE(failed == 1);
    std::vector<OrcaLine> scratch;
    linearProgram3(lines, 1, failed, 3.0, result, scratch);
    CHECK(result.x == Approx(-1.0));
    CHECK(violation(lines[0], result) <= 1e-9);
    CHECK(norm(result) <= 3.0 + 1e-9);
  }
}

TEST_CASE("appendObstacle: counter-clockwise chains with convexity") {
  std::vector<OrcaObstacleVertex> v;
  // Clockwise L-shape: re-ordered counter-clockwise, exactly one concave corner (1, 1).
  const Polygon ell{{{0, 0}, {0, 2}, {1, 2}, {1, 1}, {2, 1}, {2, 0}}};
  REQUIRE(appendObstacle(ell, v) == 0);
  REQUIRE(v.size() == 6);
  int concave = 0;
  for (const OrcaObstacleVertex& x : v) {
    if (!x.convex) {
      ++concave;
      CHECK(x.point == Vec2{1, 1});
    }
    CHECK(cross(v[x.next].point - x.point, v[v[x.next].next].point - v[x.next].point) != 0.0);
  }
  CHECK(concave == 1);
  double twice_area = 0.0;
  for (const OrcaObstacleVertex& x : v) twice_area += cross(x.point, v[x.next].point);
  CHECK(twice_area > 0.0);

  // A segment is two-sided with convex ends; a repeated vertex is dropped.
  const Polygon seg{{{5, 5}, {5, 5}, {6, 5}}};
  REQUIRE(appendObstacle(seg, v) == 6);
  REQUIRE(v.size() == 8);
  CHECK(v[6].convex);
  CHECK(v[7].convex);
  CHECK(v[6].next == 7);
  CHECK(v[7].next == 6);
  CHECK(v[7].unit_dir == Vec2{-1, 0});
  CHECK(appendObstacle(Polygon{{{1, 1}}}, v) == -1);
}

TEST_CASE("orcaObstacleLines: wall face ahead (hand-computed)") {
  for (bool clockwise : {false, true}) {
    CAPTURE(clockwise);
    Polygon square{{{3, -5}, {5, -5}, {5, 5}, {3, 5}}};
    if (clockwise) std::reverse(square.vertices.begin(), square.vertices.end());
    std::vector<OrcaObstacleVertex> v;
    appendObstacle(square, v);
    const OrcaDisk self{{0, 0}, {1, 0}, 1.0};
    std::vector<int> edges;
    collectObstacleEdges(self.position, 20.0, v, 0, 4, edges);
    // Only the face x = 3 (seen from outside) qualifies.
    REQUIRE(edges.size() == 1);
    CHECK(v[edges[0]].point == Vec2{3, 5});

    std::vector<OrcaLine> lines;
    REQUIRE(orcaObstacleLines(self, v, edges.data(), edges.size(), 1.0, lines) == 1);
    // Within 1 s the disk may close at most 3 - 1 = 2 m: vx <= 2.
    CHECK(lines[0].direction.x == Approx(0.0));
    CHECK(lines[0].direction.y == Approx(1.0));
    CHECK(lines[0].point.x == Approx(2.0));
    lines.clear();
    orcaObstacleLines(self, v, edges.data(), edges.size(), 2.0, lines);
    CHECK(lines[0].point.x == Approx(1.0));  // 2 s horizon: vx <= 1

    // Touching the face: any velocity with vx > 0 is forbidden, from the origin.
    const OrcaDisk touching{{2.5, 0}, {1, 0}, 1.0};
    lines.clear();
    edges.clear();
    collectObstacleEdges(touching.position, 20.0, v, 0, 4, edges);
    orcaObstacleLines(touching, v, edges.data(), edges.size(), 1.0, lines);
    REQUIRE(lines.size() == 1);
    CHECK(lines[0].point == Vec2{0, 0});
    CHECK(violation(lines[0], Vec2{0.1, 0}) > 0.0);
    CHECK(violation(lines[0], Vec2{-0.1, 3}) < 0.0);
  }
}

TEST_CASE("orcaVelocity: a disk slides around a square without entering it") {
  std::vector<OrcaObstacleVertex> v;
  appendObstacle(Polygon{{{-2, -2}, {2, -2}, {2, 2}, {-2, 2}}}, v);
  // The straight path crosses the square; the goal direction keeps a component along the faces.
  OrcaDisk self{{-10, -6}, {0, 0}, 0.5};
  const Vec2 goal{10, 6};
  OrcaSettings settings;
  settings.time_horizon = 5.0;
  settings.obstacle_time_horizon = 2.0;
  settings.time_step = 0.1;
  settings.max_speed = 1.0;
  OrcaScratch scratch;
  std::vector<int> edges;
  double min_clearance = std::numeric_limits<double>::infinity();
  bool reached = false;
  for (int step = 0; step < 1000 && !reached; ++step) {
    edges.clear();
    collectObstacleEdges(self.position, settings.obstacle_time_horizon * 1.0 + 0.5, v, 0, 4,
                         edges);
    const Vec2 pref = preferredVelocityToGoal(self.position, goal, 1.0, 1.0);
    self.velocity = orcaVelocity(self, pref, settings, nullptr, 0, v, edges.data(),
                                 edges.size(), scratch);
    CHECK(norm(self.velocity) <= settings.max_speed + 1e-9);
    self.position += settings.time_step * self.velocity;
    // Clearance between the disk and the square [-2, 2]^2.
    const double dx = std::max(0.0, std::fabs(self.position.x) - 2.0);
    const double dy = std::max(0.0, std::fabs(self.position.y) - 2.0);
    min_clearance = std::min(min_clearance, std::hypot(dx, dy) - self.radius);
    reached = norm(self.position - goal) < 0.1;
  }
  CHECK(reached);
  CHECK(min_clearance > -1e-6);
}

TEST_CASE("preferredVelocityToGoal: full speed far away, linear ramp to zero at the goal") {
  CHECK(preferredVelocityToGoal({0, 0}, {10, 0}, 2.0, 4.0) == Vec2{2, 0});
  const Vec2 near = preferredVelocityToGoal({0, 0}, {0, 1}, 2.0, 4.0);
  CHECK(near.x == Approx(0.0));
  CHECK(near.y == Approx(0.5));
  CHECK(preferredVelocityToGoal({1, 1}, {1, 1}, 2.0, 4.0) == Vec2{0, 0});
}

namespace {

struct CircleRun {
  double finish_time = -1.0;  ///< s, -1 if not all disks reached their goals
  double min_gap = std::numeric_limits<double>::infinity();  ///< smallest pair gap seen (m)
  double mean_final_speed = 0.0;                             ///< m/s
  double mean_final_radius = 0.0;  ///< mean distance of the disks from the centre (m)
};

// RVO2's Circle example on plain disks: n disks of radius 1.5 on a circle swap to the
// antipodal points. tau = tau_obst = 10 s, neighbour distance 15 m (centre to centre),
// 10 neighbours, time step 0.25 s, max speed 2 m/s, preferred velocity = goal vector clipped
// to length 1 plus RVO2's tiny random perturbation against symmetric deadlock.
CircleRun runCircle(int n, double circle_radius, int max_steps) {
  const double radius = 1.5, dt = 0.25, neighbour_dist = 15.0;
  const std::size_t max_neighbours = 10;
  std::vector<OrcaDisk> disks(n);
  std::vector<Vec2> goals(n);
  for (int i = 0; i < n; ++i) {
    const Vec2 p = circle_radius * unitFromAngle(kTwoPi * i / n);
    disks[i] = OrcaDisk{p, {0, 0}, radius};
    goals[i] = -p;
  }
  OrcaSettings settings;
  settings.time_horizon = 10.0;
  settings.obstacle_time_horizon = 10.0;
  settings.time_step = dt;
  settings.max_speed = 2.0;
  OrcaScratch scratch;
  std::vector<OrcaObstacleVertex> no_obstacles;
  std::vector<OrcaDisk> near;
  std::vector<std::pair<double, int>> order;
  std::vector<Vec2> next(n);
  Lcg rng{2024};

  CircleRun run;
  for (int step = 0; step < max_steps; ++step) {
    bool all_there = true;
    for (int i = 0; i < n; ++i)
      if (normSq(disks[i].position - goals[i]) > radius * radius) all_there = false;
    if (all_there) {
      run.finish_time = step * dt;
      break;
    }
    for (int i = 0; i < n; ++i) {
      order.clear();
      for (int j = 0; j < n; ++j) {
        const double d_sq = normSq(disks[j].position - disks[i].position);
        if (j != i && d_sq < neighbour_dist * neighbour_dist) order.push_back({d_sq, j});
      }
      std::sort(order.begin(), order.end());
      if (order.size() > max_neighbours) order.resize(max_neighbours);
      near.clear();
      for (const auto& o : order) near.push_back(disks[o.second]);

      Vec2 pref = goals[i] - disks[i].position;
      if (normSq(pref) > 1.0) pref = normalized(pref);
      const double angle = kTwoPi * rng.next();
      pref += 1e-4 * rng.next() * unitFromAngle(angle);
      next[i] = orcaVelocity(disks[i], pref, settings, near.data(), near.size(), no_obstacles,
                             nullptr, 0, scratch);
    }
    for (int i = 0; i < n; ++i) {
      disks[i].velocity = next[i];
      disks[i].position += dt * next[i];
    }
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j)
        run.min_gap = std::min(run.min_gap, norm(disks[i].position - disks[j].position) - 2 * radius);
  }
  for (const OrcaDisk& d : disks) {
    run.mean_final_speed += norm(d.velocity) / n;
    run.mean_final_radius += norm(d.position) / n;
  }
  return run;
}

}  // namespace

// 100 disks at RVO2's spacing (2 pi 80 / 100 = 2 pi 200 / 250 = 5.03 m between neighbours).
TEST_CASE("orcaVelocity: 100-disk circle reaches the antipodal goals") {
  const CircleRun run = runCircle(100, 80.0, 2000);
  MESSAGE("circle finished at t = " << run.finish_time << " s, min gap " << run.min_gap << " m");
  CHECK(run.finish_time > 0.0);
  // The straight-line time at the preferred 1 m/s is 160 s; allow the centre's congestion.
  CHECK(run.finish_time < 450.0);
  // In the crush at the centre LP2 is infeasible and LP3 spreads the violation: small overlaps
  // occur (RVO2 has the same semantics); broken half-planes would give overlaps of metres.
  CHECK(run.min_gap > -0.5);
}

// On a circle of radius 50 m the same 100 disks start 0.14 m apart and jam: the ring shrinks to
// its contact radius (100 * 3 m / 2 pi = 47.7 m) and stops, because each disk's two ring
// neighbours forbid every inward velocity. A genuine ORCA equilibrium (documented in
// docs/baselines.md), not a solver failure: the LP result is the closest permitted velocity.
TEST_CASE("orcaVelocity: a ring of touching disks jams (ORCA equilibrium)") {
  const CircleRun run = runCircle(100, 50.0, 400);
  CHECK(run.finish_time < 0.0);
  CHECK(run.mean_final_speed < 1e-3);
  CHECK(run.mean_final_radius == Approx(100 * 3.0 / kTwoPi).epsilon(0.01));
  CHECK(run.min_gap > -0.05);
}

namespace {

AgentType carType() {
  AgentType t;
  t.name = "car";
  t.motion = MotionModel::Car;
  t.shape.circles = {Circle{{0.10, 0}, 0.90},   Circle{{2.80, 0}, 0.90},
                     Circle{{3.50, 0.70}, 0.20}, Circle{{3.50, -0.70}, 0.20},
                     Circle{{-0.60, 0.70}, 0.20}, Circle{{-0.60, -0.70}, 0.20}};
  t.shape.edges = {{0, 1}, {1, 2}, {1, 3}, {0, 4}, {0, 5}};
  t.bounding_radius = 2.42;
  t.v_max = 13.9;
  return t;
}

// Two cars swap places head-on (slightly offset) under "orca" with the given disk centre.
// Returns the smallest shape separation seen and whether both arrived.
std::pair<double, bool> carsHeadOn(const char* disk_centre) {
  registerAll();
  ParamTable& table = ParamTable::instance();
  if (table.find("orca.time_horizon") == nullptr) table.add(orcaParamSpecs());
  ParamSet params = ParamSet::defaults();
  REQUIRE_FALSE(params.setFromString("orca.disk_centre", disk_centre).has_value());
  World world(WorldConfig{}, {carType()}, params);
  world.setMethod(makeOrca());
  AgentDef a;
  a.type = "car";
  a.position = {-25, 0};
  a.goal = {25, 0};
  AgentDef b = a;
  b.position = {25, 0.3};
  b.heading = kPi;
  b.goal = {-25, 0.3};
  world.addAgent(a);
  world.addAgent(b);
  double min_sep = std::numeric_limits<double>::infinity();
  for (int step = 0; step < 30 * 40; ++step) {
    world.step();
    min_sep = std::min(min_sep, shapeSeparation(world.shapes()[0], world.shapes()[1]));
  }
  return {min_sep, world.agents()[0].reached_goal && world.agents()[1].reached_goal};
}

}  // namespace

TEST_CASE("orca method: cars head-on, footprint and pivot disks") {
  const auto [pivot_sep, pivot_arrived] = carsHeadOn("pivot");
  CHECK(pivot_arrived);
  // A disk about the pose origin covers the car at every heading the world may turn it to.
  CHECK(pivot_sep > 0.0);
  const auto [footprint_sep, footprint_arrived] = carsHeadOn("footprint");
  CHECK(footprint_arrived);
  MESSAGE("head-on cars: min separation " << footprint_sep << " m (footprint disks), "
                                          << pivot_sep << " m (pivot disks)");
}

namespace {

// Every agent's ORCA decision on the prepared snapshot (the grid) against a snapshot prepare()
// did not see (the unprepared path: the world's spatial index, the same ranking).
void checkGridMatchesUnprepared(World& world, int control_steps) {
  for (int step = 0; step < control_steps; ++step) {
    for (int s = 0; s < 3; ++s) world.step();  // one control step: the index is current
    const Snapshot snap = world.snapshot();
    std::unique_ptr<Method> m = makeOrca();
    m->prepare(snap);
    Snapshot other = snap;
    other.time += 1.0;  // not the prepared snapshot: decide() takes the unprepared path
    for (std::size_t i = 0; i < world.agents().size(); ++i) {
      const Decision a = m->decide(snap, i, nullptr);
      const Decision b = m->decide(other, i, nullptr);
      CHECK(a.command.velocity.x == b.command.velocity.x);
      CHECK(a.command.velocity.y == b.command.velocity.y);
    }
  }
}

}  // namespace

TEST_CASE("orca method: the prepared neighbour grid decides exactly as the unprepared search") {
  registerAll();
  ParamTable& table = ParamTable::instance();
  if (table.find("orca.time_horizon") == nullptr) table.add(orcaParamSpecs());
  AgentType disk;
  disk.name = "disk";
  disk.motion = MotionModel::Pedestrian;
  disk.shape.circles = {Circle{{0, 0}, 0.5}};
  disk.bounding_radius = 0.5;
  disk.v_max = 2.0;
  AgentType big = disk;
  big.name = "big";
  big.shape.circles = {Circle{{0, 0}, 1.7}};
  big.bounding_radius = 1.7;
  for (int k_max : {1, 3, 10, 40}) {
    CAPTURE(k_max);
    ParamSet params = ParamSet::defaults();
    REQUIRE_FALSE(params.set("orca.max_neighbours", k_max).has_value());
    SUBCASE("an exact 3 m lattice (many equal gaps: ties broken by id) plus a few cars") {
      World world(WorldConfig{}, {carType(), disk}, params);
      world.setMethod(makeOrca());
      for (int k = 0; k < 120; ++k) {
        AgentDef a;
        a.type = k % 10 == 0 ? "car" : "disk";
        a.position = {3.0 * (k % 12) - 16.5 + (k % 10 == 0 ? 0.3 : 0.0), 3.0 * (k / 12) - 13.5};
        a.goal = {-a.position.x, -a.position.y};
        a.heading = std::atan2(a.goal.y - a.position.y, a.goal.x - a.position.x);
        world.addAgent(a);
      }
      checkGridMatchesUnprepared(world, 4);
    }
    SUBCASE("clusters far apart, mixed radii (cells sized to the mean spacing, rings cut early)") {
      World world(WorldConfig{}, {carType(), disk, big}, params);
      world.setMethod(makeOrca());
      std::mt19937_64 rng{42};
      const auto uniform = [&rng](double lo, double hi) {
        return lo + (hi - lo) * static_cast<double>(rng() >> 11) * 0x1.0p-53;
      };
      const Vec2 centres[] = {{-400, -300}, {0, 0}, {350, 420}, {-5, 600}};
      for (int k = 0; k < 160; ++k) {
        const Vec2 c = centres[k % 4];
        AgentDef a;
        a.type = k % 7 == 0 ? "big" : (k % 11 == 0 ? "car" : "disk");
        a.position = {c.x + uniform(-12.0, 12.0), c.y + uniform(-12.0, 12.0)};
        bool clear = true;
        for (const Agent& b : world.agents())
          clear = clear && norm(b.state.p - a.position) > 4.0;
        if (!clear) continue;
        a.goal = {c.x - (a.position.x - c.x), c.y - (a.position.y - c.y)};
        a.heading = std::atan2(a.goal.y - a.position.y, a.goal.x - a.position.x);
        world.addAgent(a);
      }
      REQUIRE(world.agents().size() > 60);
      checkGridMatchesUnprepared(world, 3);
    }
  }
}
