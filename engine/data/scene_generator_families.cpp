// The generator's families: layouts, flows and walls drawn from the seed. Each builder sets the
// conflict zone first (the density counts agents per 100 m^2 of it), then places the agents and
// builds the walls round what they use. Conventions (docs/generator.md): right-hand traffic;
// every goal is a sink (world.remove_at_goal), agents leave the scene at their exit.
#include <algorithm>
#include <cmath>
#include <optional>

#include "engine/data/scene_generator_build.hpp"

namespace arvo::gen {
namespace {

constexpr double kWall = 1.0;  // wall thickness (m)
/// Clearance a start region keeps from a wall beyond the obstacle margin (m), so a body
/// turned by its heading jitter stays clear.
constexpr double kWallSlack = 0.15;

double r1(double v) { return std::round(v * 10.0) / 10.0; }  // layouts in decimetres

GeneratorKnob startSpeedKnob() {
  return {"start_speed", "1",
          "initial speed as a share of each moving agent's preferred speed (parked cars start at "
          "rest); every agent starts with free road ahead of at least its braking distance",
          0.5, 0.0, 1.0, false};
}

// ---------------------------------------------------------------------------------------------
// open-square: flows crossing an empty square from 2, 3 or 4 sides.

void openSquare(Build& b) {
  const double side = r1(b.rng.uniform(30.0, 50.0));
  const double half = 0.5 * side;
  const int directions = b.knobInt("directions");
  const double turn = b.knob("turn_share");
  b.setZone({rectangle({0, 0}, side, side, 0.0)});
  const int n = b.agentCount();
  // Sides by the direction traffic from them travels: 0 from the west (+x), 1 from the south,
  // 2 from the east, 3 from the north.
  std::vector<int> active{0, 1, 2, 3};
  if (directions == 3) active.erase(active.begin() + b.rng.below(4));
  if (directions == 2) {
    const int k = b.rng.below(4);  // two neighbouring sides: flows crossing at about 90 degrees
    active = {k, (k + 1) % 4};
  }
  auto inward = [](int k) { return unitFromAngle(k * 0.5 * kPi); };
  for (const int k : active) {
    // Each approach is skewed a little, so flows do not all meet at right angles.
    const Vec2 travel = rotate(inward(k), degToRad(b.rng.uniform(-12.0, 12.0)));
    Region start{inward(k) * -(half + 0.5), -travel, 0.0, 0.0, -(half - 2.0), half - 2.0};
    const int exits[3] = {k, (k + 1) % 4, (k + 3) % 4};  // straight on, turn left, turn right
    const double weights[3] = {1.0 - turn, 0.5 * turn, 0.5 * turn};
    for (int j = 0; j < 3; ++j) {
      if (weights[j] <= 0.0) continue;
      const Vec2 out = inward(exits[j]);
      Flow f;
      f.name = "side " + std::to_string(k) + " to " + std::to_string(exits[j]);
      f.entry = k;
      f.start = start;
      f.goal = {out * (half + 3.0), out, 0.0, 6.0, -(half - 3.0), half - 3.0};
      f.weight = {weights[j], weights[j]};
      f.face_goal = true;
      f.jitter_deg = 5.0;
      b.addFlow(f);
    }
  }
  b.place(b.agentTypes(n));
  b.setBounds({{-half - 5.0, -half - 5.0}, {half + 5.0, half + 5.0}}, {5.0, 5.0});
}

// ---------------------------------------------------------------------------------------------
// bidirectional-corridor: two opposing streams in a walled corridor.

void corridor(Build& b) {
  const double width = r1(b.rng.uniform(5.0, 10.0));
  const double length = r1(b.rng.uniform(30.0, 50.0));
  const double east = b.knob("eastbound_share");
  const double hw = 0.5 * width, hl = 0.5 * length;
  b.setZone({rectangle({0, 0}, length, width, 0.0)});
  const int n = b.agentCount();
  const double lane = hw - kGeneratorObstacleMargin - kWallSlack;
  // Agents spread over the whole width (lane-free counterflow); they leave 2-8 m past the zone.
  Flow eastbound;
  eastbound.name = "eastbound";
  eastbound.entry = 0;
  eastbound.start = {{-hl, 0}, {-1, 0}, 0.0, 0.0, -lane, lane};
  eastbound.goal = {{hl + 2.0, 0}, {1, 0}, 0.0, 6.0, -lane, lane};
  eastbound.weight = {east, east};
  Flow westbound = eastbound;
  westbound.name = "westbound";
  westbound.entry = 1;
  westbound.start = {{hl, 0}, {1, 0}, 0.0, 0.0, -lane, lane};
  westbound.goal = {{-hl - 2.0, 0}, {-1, 0}, 0.0, 6.0, -lane, lane};
  westbound.weight = {1.0 - east, 1.0 - east};
  const int fe = b.addFlow(eastbound), fw = b.addFlow(westbound);
  b.place(b.agentTypes(n));
  const double x0 = -hl - std::max(b.depthUsed(fe) + 3.0, 2.0 + b.goalDepthUsed(fw) + 8.0);
  const double x1 = hl + std::max(b.depthUsed(fw) + 3.0, 2.0 + b.goalDepthUsed(fe) + 8.0);
  for (const double sy : {-1.0, 1.0})
    b.addObstacle(rectangle({0.5 * (x0 + x1), sy * (hw + 0.5 * kWall)}, x1 - x0, kWall, 0.0));
  b.setBounds({{x0, -hw - kWall}, {x1, hw + kWall}}, {3.0, 0.0});
}


// ---------------------------------------------------------------------------------------------
// Shared geometry: roads as arms leaving a junction, the blocks between them, lanes.

constexpr double kFar = 400.0;    // walls and blocks are built this long, then trimmed to the bounds
constexpr double kZoneArm = 10.0; // a junction's conflict zone takes this much of every arm (m)
/// Lateral room a start or goal region keeps from a road's edge (m).
constexpr double kEdge = kGeneratorObstacleMargin + kWallSlack;

Vec2 lineIntersection(Vec2 p, Vec2 d, Vec2 q, Vec2 e) {  // p + t d = q + s e
  return p + d * (cross(q - p, e) / cross(d, e));
}

Polygon poly(std::vector<Vec2> vertices) {
  Polygon p;
  for (const Vec2 v : vertices) p.vertices.push_back({std::round(v.x * 1e3) / 1e3, std::round(v.y * 1e3) / 1e3});
  return p;
}

/// A road leaving a junction at `centre`: unit direction d (outwards) and half width h (m).
struct Arm {
  Vec2 d;
  double h = 4.0;
  double mouth = 0.0;  ///< distance from the centre where the arm's straight edges begin
  double end = 0.0;    ///< distance where the conflict zone ends on this arm
  double entry_weight = 1.0;
};

/// Keep right: inbound traffic (travelling -d) uses the right part of the arm, l > 0 in a
/// region with u = d; outbound traffic (travelling d) has its right at l < 0. Vehicles start
/// clear of a 1 m strip along the edge where walkers wait to cross.
Region inbound(const Arm& a, Vec2 centre, bool walker) {
  const double h = a.h - kEdge;
  return {centre + a.d * (a.mouth + 1.0), a.d, 0.0, 0.0, walker ? -h : -0.15 * a.h,
          walker ? h : h - 1.0};
}
Region outbound(const Arm& a, Vec2 centre, bool walker) {
  const double h = a.h - kEdge;
  return {centre + a.d * (a.end + 2.0), a.d, 0.0, 8.0, -h, walker ? h : 0.15 * a.h};
}

/// Block between arm a (its left edge) and the next arm b counter-clockwise (its right edge),
/// less than 180 degrees apart, with its corner cut back by `chamfer` along both edges.
Polygon cornerBlock(const Arm& a, const Arm& b, Vec2 centre, double chamfer, Vec2* corner) {
  const Vec2 c = lineIntersection(centre + perp(a.d) * a.h, a.d, centre - perp(b.d) * b.h, b.d);
  if (corner) *corner = c;
  return poly({c + a.d * chamfer, c + a.d * kFar, c + (a.d + b.d) * kFar, c + b.d * kFar,
               c + b.d * chamfer});
}

/// The movements of a junction: from every arm to every other, through / left / right by the
/// turn between the inbound and the outbound direction. Vehicles keep right; walkers use the
/// whole width, half of them crossing an arm near its mouth instead.
void junctionFlows(Build& b, const std::vector<Arm>& arms, Vec2 centre, double turn_share,
                   bool all_exits_equal) {
  for (std::size_t i = 0; i < arms.size(); ++i) {
    std::vector<std::pair<std::size_t, double>> exits;
    double total = 0.0;
    for (std::size_t j = 0; j < arms.size(); ++j) {
      if (j == i) continue;
      const double turn = radToDeg(std::atan2(cross(-arms[i].d, arms[j].d), dot(-arms[i].d, arms[j].d)));
      double w = all_exits_equal ? 1.0 : std::abs(turn) < 40.0 ? 1.0 - turn_share : 0.5 * turn_share;
      if (!all_exits_equal && std::abs(turn) >= 40.0) {
        // A side road's traffic has no straight-on exit: it turns either way.
        bool through_exists = false;
        for (std::size_t k = 0; k < arms.size(); ++k) {
          if (k == i) continue;
          const double t2 = radToDeg(std::atan2(cross(-arms[i].d, arms[k].d), dot(-arms[i].d, arms[k].d)));
          through_exists = through_exists || std::abs(t2) < 40.0;
        }
        if (!through_exists) w = 0.5;
      }
      if (w > 0.0) exits.emplace_back(j, w);
      total += w;
    }
    for (const auto& [j, w] : exits) {
      for (const bool walker : {false, true}) {
        Flow f;
        f.name = "arm " + std::to_string(i) + " to " + std::to_string(j) + (walker ? " (walking)" : "");
        // Walkers queue apart from the vehicles: they start near the junction, not behind the
        // vehicles' queue.
        f.entry = static_cast<int>(walker ? 2 * arms.size() + i : i);
        f.start = inbound(arms[i], centre, walker);
        f.goal = outbound(arms[j], centre, walker);
        const double share = arms[i].entry_weight * w / total;
        f.weight = walker ? ClassWeights{0.0, 0.5 * share} : ClassWeights{share, 0.0};
        f.jitter_deg = walker ? 8.0 : 2.0;
        f.route = walker ? Flow::Route::None : Flow::Route::Search;  // arms meet in the zone only
        b.addFlow(f);
      }
    }
    // Walkers crossing this arm between its mouth and the end of the zone, either way.
    const Arm& a = arms[i];
    const Vec2 mid = centre + a.d * (0.5 * (a.mouth + a.end));
    const double half_len = std::max(0.5, 0.5 * (a.end - a.mouth) - 1.0);
    for (const double side : {-1.0, 1.0}) {
      Flow f;
      f.name = "across arm " + std::to_string(i);
      f.entry = static_cast<int>(arms.size() + i);
      f.start = {mid, perp(a.d) * side, a.h - 1.3, a.h - 0.6, -half_len, half_len};
      f.goal = {mid, perp(a.d) * -side, a.h - 1.3, a.h - 0.6, -half_len, half_len};
      f.goal_spread = 2.0;
      f.weight = {0.0, 0.25 * arms[i].entry_weight};
      f.face_goal = true;
      f.jitter_deg = 8.0;
      f.grow = false;
      f.route = Flow::Route::None;
      b.addFlow(f);
    }
  }
}

/// Bounds round the agents, every arm's zone end and the given points.
void junctionBounds(Build& b, const std::vector<Arm>& arms, Vec2 centre, std::vector<Vec2> extra) {
  for (const Arm& a : arms) {
    extra.push_back(centre + a.d * (a.end + 10.0) + perp(a.d) * a.h);
    extra.push_back(centre + a.d * (a.end + 10.0) - perp(a.d) * a.h);
  }
  b.setBounds(extra, {3.0, 3.0});
}

/// Conflict zone of a junction whose arms (counter-clockwise) meet at the corners: the box
/// between them and the first metres of every arm (to Arm::end).
Polygon junctionZone(const std::vector<Arm>& arms, Vec2 centre, const std::vector<std::optional<Vec2>>& corner_before) {
  std::vector<Vec2> v;
  for (std::size_t k = 0; k < arms.size(); ++k) {
    if (corner_before[k]) v.push_back(*corner_before[k]);
    const Arm& a = arms[k];
    v.push_back(centre + a.d * a.end - perp(a.d) * a.h);
    v.push_back(centre + a.d * a.end + perp(a.d) * a.h);
  }
  return poly(v);
}

/// Sets each arm's mouth (past the chamfers of its corners) and zone end.
void armExtents(std::vector<Arm>& arms, Vec2 centre, const std::vector<std::optional<Vec2>>& corner_before,
                double chamfer) {
  const std::size_t n = arms.size();
  for (std::size_t k = 0; k < n; ++k) {
    double reach = 0.0;
    for (const auto& c : {corner_before[k], corner_before[(k + 1) % n]})
      if (c) reach = std::max(reach, dot(*c - centre, arms[k].d));
    arms[k].mouth = reach + chamfer;
    arms[k].end = arms[k].mouth + kZoneArm;
  }
}

// ---------------------------------------------------------------------------------------------
// t-junction and four-way-intersection

void junction(Build& b, bool four_way) {
  const double chamfer = r1(b.rng.uniform(3.0, 6.0));
  const double turn = b.knob("turn_share");
  std::vector<Arm> arms;
  if (four_way) {
    const double ha = 0.5 * r1(b.rng.uniform(8.0, 13.0)), hb = 0.5 * r1(b.rng.uniform(8.0, 13.0));
    const double beta = degToRad(b.rng.uniform(70.0, 110.0));
    const double rot = degToRad(b.rng.uniform(-20.0, 20.0));
    for (int k = 0; k < 4; ++k)
      arms.push_back({unitFromAngle(rot + (k % 2 ? beta : 0.0) + (k >= 2 ? kPi : 0.0)), k % 2 ? hb : ha});
  } else {
    const double hm = 0.5 * r1(b.rng.uniform(8.0, 13.0)), hs = 0.5 * r1(b.rng.uniform(7.0, 11.0));
    const double alpha = degToRad(b.rng.uniform(65.0, 115.0));
    arms = {{{1, 0}, hm}, {{-1, 0}, hm}, {unitFromAngle(-alpha), hs}};
    arms[2].entry_weight = 0.6;
  }
  const Vec2 centre{0, 0};
  const std::size_t n = arms.size();
  // Blocks between neighbouring arms; a straight gap (the T's far side) is one long wall.
  std::vector<std::optional<Vec2>> corner_before(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Arm& a = arms[k];
    const Arm& nxt = arms[(k + 1) % n];
    const double gap = std::atan2(cross(a.d, nxt.d), dot(a.d, nxt.d));
    if (gap > 0.0 && gap < kPi - 1e-6) {
      Vec2 c;
      b.addObstacle(cornerBlock(a, nxt, centre, chamfer, &c));
      corner_before[(k + 1) % n] = c;
    } else {
      const Vec2 side = perp(a.d);
      b.addObstacle(poly({centre + side * a.h + a.d * kFar, centre + side * a.h - a.d * kFar,
                          centre + side * (a.h + kFar) - a.d * kFar, centre + side * (a.h + kFar) + a.d * kFar}));
    }
  }
  armExtents(arms, centre, corner_before, chamfer);
  b.setZone({junctionZone(arms, centre, corner_before)});
  const int count = b.agentCount();
  junctionFlows(b, arms, centre, turn, false);
  b.place(b.agentTypes(count));
  junctionBounds(b, arms, centre, {});
}

void tJunction(Build& b) { junction(b, false); }
void fourWay(Build& b) { junction(b, true); }

// ---------------------------------------------------------------------------------------------
// roundabout

void roundabout(Build& b) {
  const int n = b.knobInt("arms");
  double island = r1(b.rng.uniform(4.0, 12.0));
  const double ring = r1(b.rng.uniform(6.5, 9.0));
  const double chamfer = r1(b.rng.uniform(1.5, 3.0));
  const double spacing = kTwoPi / n, phase = b.rng.uniform(0.0, kTwoPi);
  std::vector<Arm> arms;
  for (int k = 0; k < n; ++k)
    arms.push_back({unitFromAngle(phase + k * spacing + b.rng.uniform(-spacing / 6, spacing / 6)),
                    0.5 * r1(b.rng.uniform(7.0, 10.0))});
  // Neighbouring arms must leave a block between them at the ring: grow the island until they do.
  auto roomy = [&](double outer) {
    for (int k = 0; k < n; ++k) {
      const Arm& a = arms[static_cast<std::size_t>(k)];
      const Arm& c = arms[static_cast<std::size_t>((k + 1) % n)];
      const double gap = std::atan2(cross(a.d, c.d), dot(a.d, c.d));
      const double need = std::asin(std::min(1.0, a.h / outer)) + std::asin(std::min(1.0, c.h / outer)) +
                          2.0 * (chamfer + 2.0) / outer;
      if (gap < need) return false;
    }
    return true;
  };
  while (!roomy(island + ring)) island += 0.5;
  const double outer = island + ring;
  const Vec2 centre{0, 0};
  b.addObstacle(regularPolygon(centre, island, 16, 0.0));
  for (int k = 0; k < n; ++k) {
    const Arm& a = arms[static_cast<std::size_t>(k)];
    const Arm& c = arms[static_cast<std::size_t>((k + 1) % n)];
    // From a's left edge at the ring out, round the far side, back in along c's right edge, then
    // along the ring (its arc) back to a; corners cut by the chamfer.
    const Vec2 pa = a.d * std::sqrt(outer * outer - a.h * a.h) + perp(a.d) * a.h;
    const Vec2 pc = c.d * std::sqrt(outer * outer - c.h * c.h) - perp(c.d) * c.h;
    double t0 = angleOf(pa) + chamfer / outer, t1 = angleOf(pc) - chamfer / outer;
    while (t1 < t0) t1 += kTwoPi;
    std::vector<Vec2> v{pa + a.d * chamfer, pa + a.d * kFar, (a.d + c.d) * kFar, pc + c.d * kFar,
                        pc + c.d * chamfer};
    const int steps = std::max(2, static_cast<int>(std::ceil((t1 - t0) / degToRad(15.0))));
    for (int s = steps; s >= 0; --s) v.push_back(unitFromAngle(t0 + (t1 - t0) * s / steps) * outer);
    b.addObstacle(poly(v));
  }
  for (Arm& a : arms) {
    a.mouth = outer + chamfer;
    a.end = outer + kZoneArm;
  }
  // Zone: the ring (48 sectors) and the first 10 m of every arm beyond it.
  std::vector<Polygon> zone;
  for (int s = 0; s < 48; ++s) {
    const Vec2 u0 = unitFromAngle(kTwoPi * s / 48), u1 = unitFromAngle(kTwoPi * (s + 1) / 48);
    zone.push_back(poly({u0 * island, u0 * outer, u1 * outer, u1 * island}));
  }
  for (const Arm& a : arms)
    zone.push_back(poly({a.d * outer - perp(a.d) * a.h, a.d * a.end - perp(a.d) * a.h,
                         a.d * a.end + perp(a.d) * a.h, a.d * outer + perp(a.d) * a.h}));
  b.setZone(zone);
  const int count = b.agentCount();
  junctionFlows(b, arms, centre, 0.0, true);
  b.place(b.agentTypes(count));
  junctionBounds(b, arms, centre, {});
}

// ---------------------------------------------------------------------------------------------
// two-way-street: traffic both ways, walkers crossing from kerb to kerb, parked cars optional.

void street(Build& b) {
  const bool parked = b.knobInt("parked_cars") != 0;
  const double road = r1(b.rng.uniform(6.5, 10.0));           // moving traffic
  const double lane = parked ? r1(b.rng.uniform(2.1, 2.5)) : 0.0; // parking lane each side
  const double walk = r1(b.rng.uniform(2.5, 4.0));            // sidewalk each side
  const double length = r1(b.rng.uniform(30.0, 50.0));
  const double hr = 0.5 * road, kerb = hr + lane, wall = kerb + walk, hl = 0.5 * length;
  b.setZone({rectangle({0, 0}, length, 2.0 * kerb, 0.0)});
  const int count = b.agentCount();
  for (const double sy : {-1.0, 1.0})
    b.addObstacle(rectangle({0, sy * (wall + 0.5 * kWall)}, 2.0 * kFar, kWall, 0.0));
  if (parked) {
    // Rows of parked cars along both kerbs over the zone and a few metres beyond, with gaps and
    // empty spaces walkers cross through.
    for (const double sy : {-1.0, 1.0}) {
      double x = -hl - 6.0 + b.rng.uniform(0.0, 3.0), since_gap = 0.0;
      while (x < hl + 6.0) {
        // An empty space at random, and at least every 12 m: walkers need a way through.
        if (b.rng.chance(0.3) || since_gap > 12.0) {
          x += b.rng.uniform(3.0, 7.0);
          since_gap = 0.0;
          continue;
        }
        const double len = b.rng.uniform(4.2, 4.9), wid = b.rng.uniform(1.7, 1.9);
        const double y = sy * (hr + 0.5 * lane + b.rng.uniform(-0.05, 0.05));
        b.addObstacle(rectangle({x + 0.5 * len, y}, len, wid, degToRad(b.rng.uniform(-2.0, 2.0))));
        x += len + b.rng.uniform(0.6, 2.0);
        since_gap += len + 2.0;
      }
    }
  }
  const double m = hr - kEdge;
  for (const double dir : {1.0, -1.0}) {
    Flow f;
    f.name = dir > 0 ? "eastbound" : "westbound";
    f.entry = dir > 0 ? 0 : 1;
    // Keep right: eastbound traffic in the south part of the road, westbound in the north.
    f.start = {{-dir * hl, 0}, {-dir, 0}, 0.0, 0.0, -0.15 * hr, m};
    f.goal = {{dir * (hl + 3.0), 0}, {dir, 0}, 0.0, 8.0, -m, 0.15 * hr};
    f.weight = {1.0, 0.0};
    b.addFlow(f);
    Flow w;
    w.name = dir > 0 ? "crossing southwards" : "crossing northwards";
    w.entry = dir > 0 ? 2 : 3;
    const double depth_lo = 0.6, depth_hi = walk - kEdge - 0.3;
    w.start = {{0, dir * kerb}, {0, dir}, depth_lo, depth_hi, -(hl - 2.0), hl - 2.0};
    w.goal = {{0, -dir * kerb}, {0, -dir}, depth_lo, depth_hi, -(hl - 2.0), hl - 2.0};
    w.goal_spread = 6.0;
    w.weight = {0.0, 1.0};
    w.face_goal = true;
    w.jitter_deg = 8.0;
    w.grow = false;
    b.addFlow(w);
  }
  b.place(b.agentTypes(count));
  b.setBounds({{-hl - 10.0, -wall - kWall}, {hl + 10.0, wall + kWall}}, {3.0, 0.0});
}

// ---------------------------------------------------------------------------------------------
// funnel: a wide approach narrowing to a short channel (a merge), optional counterflow.

void funnel(Build& b) {
  const double wide = r1(b.rng.uniform(18.0, 28.0)), narrow = r1(b.rng.uniform(6.0, 9.0));
  const double taper = r1(b.rng.uniform(10.0, 25.0));
  // The channel's axis may sit anywhere across the approach: one side may run straight on.
  const double offset = r1(b.rng.uniform(-1.0, 1.0) * 0.5 * (wide - narrow));
  const double counter = b.knob("counterflow_share");
  const double hw = 0.5 * wide, hn = 0.5 * narrow;
  // Goals (sinks) over 10 m of the channel past the zone; it runs on 8 m beyond them.
  const double goals_from = taper + kZoneArm + 2.0, end = goals_from + 10.0;
  for (const double sy : {-1.0, 1.0}) {
    const double edge_wide = sy * hw, edge_narrow = offset + sy * hn, back = sy * (hw + kFar);
    b.addObstacle(poly({{-kFar, edge_wide}, {0, edge_wide}, {taper, edge_narrow},
                        {end + kFar, edge_narrow}, {end + kFar, back}, {-kFar, back}}));
  }
  const double zone_end = taper + kZoneArm;
  b.setZone({poly({{0, -hw}, {taper, offset - hn}, {zone_end, offset - hn}, {zone_end, offset + hn},
                   {taper, offset + hn}, {0, hw}})});
  const int count = b.agentCount();
  Flow merge;
  merge.name = "merging";
  merge.entry = 0;
  merge.start = {{-1.0, 0}, {-1, 0}, 0.0, 0.0, -(hw - kEdge), hw - kEdge};
  merge.goal = {{goals_from, offset}, {1, 0}, 0.0, 10.0, -(hn - kEdge), hn - kEdge};
  merge.weight = {1.0 - counter, 1.0 - counter};
  b.addFlow(merge);
  if (counter > 0.0) {
    Flow back;
    back.name = "against the merge";
    back.entry = 1;
    back.start = {{end + 8.0, offset}, {1, 0}, 0.0, 0.0, -(hn - kEdge), hn - kEdge};
    back.goal = {{-6.0, 0}, {-1, 0}, 0.0, 10.0, -(hw - kEdge), hw - kEdge};
    back.weight = {counter, counter};
    b.addFlow(back);
  }
  b.place(b.agentTypes(count));
  b.setBounds({{-1.0, -hw - 1.0}, {end + 8.0, hw + 1.0}}, {3.0, 0.0});
}

// ---------------------------------------------------------------------------------------------
// shared-space: an open plaza with random street furniture, crossed from its sides.

void sharedSpace(Build& b) {
  const double side = r1(b.rng.uniform(36.0, 56.0)), half = 0.5 * side;
  const int wanted = b.knobInt("obstacles");
  const int directions = b.knobInt("directions");
  std::vector<Polygon> furniture;
  auto gapOk = [&](const Polygon& p) {
    // 1.2 m between pieces: a walker passes anywhere, a car only where it is wider.
    for (const Polygon& q : furniture) {
      for (const Vec2 v : p.vertices)
        if (polygonSignedDistance(q, v) < 1.2) return false;
      for (const Vec2 v : q.vertices)
        if (polygonSignedDistance(p, v) < 1.2) return false;
    }
    return true;
  };
  for (int tries = 0; static_cast<int>(furniture.size()) < wanted && tries < 40 * wanted; ++tries) {
    const Vec2 c{b.rng.uniform(-half + 4.0, half - 4.0), b.rng.uniform(-half + 4.0, half - 4.0)};
    const double angle = b.rng.uniform(0.0, kPi);
    Polygon p;
    switch (b.rng.below(5)) {
      case 0: p = regularPolygon(c, b.rng.uniform(0.25, 0.4), 6, angle); break;       // bollard
      case 1: p = regularPolygon(c, b.rng.uniform(0.6, 1.5), 8, angle); break;        // tree, planter
      case 2: p = rectangle(c, b.rng.uniform(1.5, 4.0), b.rng.uniform(0.8, 2.0), angle); break;
      case 3: p = rectangle(c, b.rng.uniform(2.5, 5.0), b.rng.uniform(2.5, 4.0), angle); break;  // kiosk
      default: p = rectangle(c, b.rng.uniform(1.8, 2.4), b.rng.uniform(0.5, 0.7), angle); break; // bench
    }
    if (gapOk(p)) furniture.push_back(p);
  }
  for (const Polygon& p : furniture) b.addObstacle(p);
  b.setZone({rectangle({0, 0}, side, side, 0.0)}, furniture);
  const int count = b.agentCount();
  std::vector<int> active{0, 1, 2, 3};
  if (directions == 3) active.erase(active.begin() + b.rng.below(4));
  if (directions == 2) {
    const int k = b.rng.below(4);
    active = {k, (k + 1) % 4};
  }
  auto inward = [](int k) { return unitFromAngle(k * 0.5 * kPi); };
  for (const int k : active) {
    const Vec2 travel = rotate(inward(k), degToRad(b.rng.uniform(-12.0, 12.0)));
    const Region start{inward(k) * -(half + 0.5), -travel, 0.0, 0.0, -(half - 2.0), half - 2.0};
    for (int e = 0; e < 4; ++e) {
      if (e == (k + 2) % 4) continue;  // not back out of the side it came in by
      const Vec2 out = inward(e);
      Flow f;
      f.name = "side " + std::to_string(k) + " to " + std::to_string(e);
      f.entry = k;
      f.start = start;
      f.goal = {out * (half + 3.0), out, 0.0, 6.0, -(half - 3.0), half - 3.0};
      const double w = e == k ? 0.5 : 0.25;  // half straight across, half turning
      f.weight = {w, 0.0};
      f.face_goal = true;
      f.jitter_deg = 5.0;
      b.addFlow(f);
      // Walkers pass between any two pieces (>= 1.2 m apart): no route to search.
      f.weight = {0.0, w};
      f.route = Flow::Route::Straight;
      b.addFlow(f);
    }
  }
  b.place(b.agentTypes(count));
  b.setBounds({{-half - 5.0, -half - 5.0}, {half + 5.0, half + 5.0}}, {5.0, 5.0});
}

// ---------------------------------------------------------------------------------------------
// car-park: rows of bays on aisles, emptying through one exit into a two-way street.

void carPark(Build& b) {
  const int aisles = b.knobInt("aisles");
  const double occupancy = b.knob("occupancy");
  const double aisle = r1(b.rng.uniform(7.0, 8.0));  // room to turn out of a 90-degree bay
  const double bay_w = std::round(b.rng.uniform(2.4, 2.7) * 20.0) / 20.0, bay_d = 5.0;
  const double road = r1(b.rng.uniform(7.0, 10.0)), walk = r1(b.rng.uniform(2.0, 3.0));
  const double fence = 0.3;
  const double side = b.rng.chance(0.5) ? 1.0 : -1.0;  // bays east or west of the exit aisle
  const double street_zone = 15.0 + 0.5 * aisle;       // street length in the zone either side
  double leave_share = b.rng.uniform(0.3, 0.5);        // bays whose car leaves
  int columns = 6 + b.rng.below(6);
  // Rows from the north fence down: bays facing south, aisle, bays facing north, then the next
  // pair of rows back to back, ... Bays span x in side * [aisle/2, aisle/2 + columns bay_w].
  std::vector<double> aisle_top;  // y of each aisle's north edge
  double y = -fence;
  for (int k = 0; k < aisles; ++k) {
    y -= bay_d;
    aisle_top.push_back(y);
    y -= aisle + bay_d;
  }
  const double bottom = y;
  const double last_aisle_bottom = aisle_top.back() - aisle;
  auto spanX = [&](int cols) { return 0.5 * aisle + cols * bay_w; };
  auto zoneFor = [&](int cols) {
    std::vector<Polygon> z;
    const double x0 = side * 0.5 * aisle, x1 = side * spanX(cols);
    for (const double top : aisle_top)
      z.push_back(poly({{std::min(x0, x1), top - aisle}, {std::max(x0, x1), top - aisle},
                        {std::max(x0, x1), top}, {std::min(x0, x1), top}}));
    z.push_back(rectangle({0, 0.5 * (last_aisle_bottom - fence)}, aisle, -fence - last_aisle_bottom, 0.0));
    z.push_back(rectangle({0, -0.5 * fence}, aisle, fence, 0.0));
    z.push_back(rectangle({0, 0.5 * road}, 2.0 * street_zone, road, 0.0));
    return z;
  };
  // The zone grows with the bays and the agents with the zone (--density): enough bays for the
  // cars that leave, as leave_share allows (at most 0.9 of them), then more columns.
  const int car = b.typeIndex("car");
  std::vector<int> types;
  int leaving = 0;
  for (int iter = 0;; ++iter) {
    b.setZone(zoneFor(columns));
    types = b.agentTypes(b.agentCount());
    const int cars = static_cast<int>(std::count(types.begin(), types.end(), car));
    leaving = static_cast<int>(std::lround(0.7 * cars));
    const int bays = 2 * aisles * columns;
    if (leaving <= leave_share * bays) break;
    if (leave_share < 0.9) leave_share = std::min(0.9, static_cast<double>(leaving) / bays + 1e-9);
    else columns += 2;
    if (columns > 60 || iter > 40)
      throw InputErrors({{"generate", b.request().density > 0.0 ? "--density" : "--agents", 0, 0,
                          std::to_string(leaving) + " cars leaving need more than 60 columns of bays; ask for fewer"}});
  }
  const double x_far = side * (spanX(columns) + fence);  // outer face of the far fence
  const double x_near = -side * (0.5 * aisle);
  const double x_lo = std::min(x_far, x_near - side * fence), x_hi = std::max(x_far, x_near - side * fence);
  // Buildings west, east and south of the lot; its fence on the street with the exit opening.
  b.addObstacle(poly({{-kFar, -kFar}, {x_lo + fence, -kFar}, {x_lo + fence, 0}, {-kFar, 0}}));
  b.addObstacle(poly({{x_hi - fence, -kFar}, {kFar, -kFar}, {kFar, 0}, {x_hi - fence, 0}}));
  b.addObstacle(poly({{x_lo, -kFar}, {x_hi, -kFar}, {x_hi, bottom}, {x_lo, bottom}}));
  for (const auto& [x0, x1] : {std::pair{x_lo, -0.5 * aisle}, std::pair{0.5 * aisle, x_hi}})
    if (x1 - x0 > fence) b.addObstacle(poly({{x0, -fence}, {x1, -fence}, {x1, 0}, {x0, 0}}));
  b.addObstacle(rectangle({0, road + walk + 0.5 * kWall}, 2.0 * kFar, kWall, 0.0));
  // Bays: centre and the heading that faces the aisle.
  struct Bay {
    Vec2 centre;
    double heading;
    int state = 0;  // 0 empty, 1 parked, 2 leaving
  };
  std::vector<Bay> bays;
  for (int k = 0; k < aisles; ++k)
    for (int c = 0; c < columns; ++c) {
      const double x = side * (0.5 * aisle + (c + 0.5) * bay_w);
      bays.push_back({{x, aisle_top[static_cast<std::size_t>(k)] + 0.5 * bay_d}, -0.5 * kPi});
      bays.push_back({{x, aisle_top[static_cast<std::size_t>(k)] - aisle - 0.5 * bay_d}, 0.5 * kPi});
    }
  std::vector<int> order(bays.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  b.rng.shuffle(order);
  for (std::size_t i = 0; i < order.size(); ++i)
    bays[static_cast<std::size_t>(order[i])].state =
        static_cast<int>(i) < leaving ? 2 : b.rng.chance(occupancy) ? 1 : 0;
  for (const Bay& bay : bays)
    if (bay.state == 1)
      b.addObstacle(rectangle(bay.centre + Vec2{b.rng.uniform(-0.08, 0.08), 0.0},
                              b.rng.uniform(4.2, 4.8), b.rng.uniform(1.7, 1.85),
                              bay.heading + degToRad(b.rng.uniform(-1.5, 1.5))));
  // Street flows and goals: eastbound keeps to the south half, westbound to the north.
  const double hr = 0.5 * road, m = hr - kEdge;
  const Region east_goal{{street_zone + 3.0, hr}, {1, 0}, 0.0, 8.0, -m, 0.15 * hr};
  const Region west_goal{{-street_zone - 3.0, hr}, {-1, 0}, 0.0, 8.0, -m, 0.15 * hr};
  // Leaving cars stand in their bays, nose to the aisle, at rest; they would like about 12 km/h
  // (aisle speed), through traffic the street's.
  int placed = 0;
  b.vehicle_speed_scale = 0.6;
  for (const Bay& bay : bays) {
    if (bay.state != 2) continue;
    Flow f;
    f.name = "leaving a bay";
    f.entry = 2;
    f.start = {bay.centre, -unitFromAngle(bay.heading), 0.0, 0.0, 0.0, 0.0};
    f.goal = b.rng.chance(0.5) ? east_goal : west_goal;
    f.weight = {0.0, 0.0};
    f.at_rest = true;
    f.lookahead = 1.5;
    f.jitter_deg = 0.0;
    f.grow = false;
    if (b.placeOne(car, b.addFlow(f), 1)) ++placed;
  }
  b.vehicle_speed_scale = 1.0;
  std::vector<int> rest;
  int skipped = 0;
  for (const int t : types) {
    if (t == car && skipped < placed) {
      ++skipped;
      continue;
    }
    rest.push_back(t);
  }
  for (const double dir : {1.0, -1.0}) {
    Flow f;
    f.name = dir > 0 ? "eastbound" : "westbound";
    f.entry = dir > 0 ? 0 : 1;
    f.start = {{-dir * street_zone, hr}, {-dir, 0}, 0.0, 0.0, -0.15 * hr, m};
    f.goal = dir > 0 ? east_goal : west_goal;
    f.weight = {1.0, 0.0};
    b.addFlow(f);
  }
  // Walkers: from the aisles to the far sidewalk, and from the sidewalk to a car in an aisle.
  const double span = spanX(columns) - 0.5 * aisle;
  const Region sidewalk{{0, road}, {0, 1}, 0.6, walk - kEdge - 0.3, -street_zone, street_zone};
  for (const double top : aisle_top) {
    const Region in_aisle{{side * (0.5 * aisle + 0.5 * span), top - 0.5 * aisle}, {1, 0},
                          -0.5 * span + 1.0, 0.5 * span - 1.0, -0.5 * aisle + 0.6, 0.5 * aisle - 0.6};
    Flow out;
    out.name = "walking out";
    out.entry = 3;
    out.start = in_aisle;
    out.goal = sidewalk;
    out.weight = {0.0, 0.5 / aisles};
    out.face_goal = true;
    out.jitter_deg = 8.0;
    out.grow = false;
    out.route = Flow::Route::None;  // aisles, exit and street are one open space
    b.addFlow(out);
    Flow in = out;
    in.name = "walking in";
    in.entry = 4;
    in.start = sidewalk;
    in.goal = in_aisle;
    b.addFlow(in);
  }
  b.place(rest);
  b.setBounds({{x_lo, bottom - fence}, {x_hi, road + walk + kWall}}, {3.0, 0.0});
}

const std::vector<std::pair<std::string, double>> kMix = {
    {"car", 0.3}, {"tricycle", 0.2}, {"bicycle", 0.2}, {"pedestrian", 0.3}};

}  // namespace

const std::vector<FamilyEntry>& familyTable() {
  static const std::vector<FamilyEntry> table = [] {
    std::vector<FamilyEntry> t;
    t.push_back(
        {{"open-square",
          "An open square 30-50 m a side, no obstacles, crossed by flows from 2, 3 or 4 of its "
          "sides (each approach skewed up to 12 degrees); most agents leave by the opposite side, "
          "turn_share of them by a neighbouring one. Conflict zone: the square.",
          false,
          60,
          {{"directions", "sides", "sides traffic enters from (2: two neighbouring sides)", 4, 2,
            4, true},
           {"turn_share", "1", "share of agents leaving by a side next to their entry", 0.25, 0.0,
            1.0, false},
           startSpeedKnob()},
          kMix},
         openSquare});
    t.push_back(
        {{"two-way-street",
          "A straight two-way street (6.5-10 m of moving traffic, sidewalks 2.5-4 m, building "
          "lines), optionally with parked cars along both kerbs (gaps and empty spaces between "
          "them). Vehicles keep right; walkers cross from sidewalk to sidewalk anywhere in the "
          "middle 30-50 m. Conflict zone: the roadway (with its parking lanes) over those 30-50 m.",
          true,
          40,
          {{"parked_cars", "0/1", "parked cars along both kerbs over the zone and about 6 m beyond", 1,
            0, 1, true},
           startSpeedKnob()},
          {{"car", 0.35}, {"tricycle", 0.15}, {"bicycle", 0.2}, {"pedestrian", 0.3}}},
         street});
    t.push_back(
        {{"funnel",
          "A walled approach 18-28 m wide narrowing over 10-25 m to a channel 6-9 m wide (its "
          "axis anywhere across the approach) that everybody merges into and leaves by (goals "
          "over 10 m of it, past the zone); optionally a share coming the other way out of the "
          "channel. Conflict zone: the taper and the first 10 m of the channel.",
          true,
          60,
          {{"counterflow_share", "1", "share of agents coming out of the channel against the merge",
            0.0, 0.0, 0.5, false},
           startSpeedKnob()},
          kMix},
         funnel});
    t.push_back(
        {{"t-junction",
          "A main road (8-13 m) with a side road (7-11 m) joining it at 65-115 degrees between "
          "building blocks with cut corners (3-6 m); traffic from every arm to both others, keeping "
          "right, walkers along the arms and across them near the junction. Conflict zone: the "
          "junction box and the first 10 m of every arm.",
          true,
          48,
          {{"turn_share", "1", "share of main-road vehicles turning into the side road", 0.5, 0.0,
            1.0, false},
           startSpeedKnob()},
          kMix},
         tJunction});
    t.push_back(
        {{"four-way-intersection",
          "Two roads (8-13 m each) crossing at 70-110 degrees between four building blocks with "
          "cut corners (3-6 m), unsignalised; from every arm straight on, left and right, keeping "
          "right; walkers along and across the arms. Conflict zone: the junction box and the "
          "first 10 m of every arm.",
          true,
          60,
          {{"turn_share", "1", "share of vehicles turning left or right (half each)", 0.4, 0.0, 1.0,
            false},
           startSpeedKnob()},
          kMix},
         fourWay});
    t.push_back(
        {{"roundabout",
          "A roundabout: a central island (radius 4-12 m, larger when the arms need it), a ring "
          "6.5-9 m wide and 3-5 arms (7-10 m) at irregular angles between blocks; traffic from "
          "every arm to every other. Lane-free: agents take the shorter way round the island (the "
          "scene format has no lane rules). Conflict zone: the ring and the first 10 m of every "
          "arm.",
          true,
          60,
          {{"arms", "arms", "number of arms", 4, 3, 5, true}, startSpeedKnob()},
          kMix},
         roundabout});
    t.push_back(
        {{"shared-space",
          "An open plaza 36-56 m a side with random street furniture (bollards, trees, planters, "
          "kiosks, benches; at least 1.2 m apart), crossed from 2-4 of its sides; half go straight "
          "across, half turn. Conflict zone: the plaza less its furniture.",
          true,
          60,
          {{"obstacles", "pieces", "pieces of street furniture (fewer when they do not fit)", 12,
            0, 40, true},
           {"directions", "sides", "sides traffic enters from (2: two neighbouring sides)", 4, 2,
            4, true},
           startSpeedKnob()},
          kMix},
         sharedSpace});
    t.push_back(
        {{"bidirectional-corridor",
          "A walled corridor 5-10 m wide with two opposing streams spread over its width "
          "(walkers and cyclists by default; any type through the mix). Conflict zone: the middle "
          "30-50 m of the corridor, where the streams meet.",
          true,
          60,
          {{"eastbound_share", "1", "share of agents walking east (the rest go west)", 0.5, 0.0,
            1.0, false},
           startSpeedKnob()},
          {{"bicycle", 0.4}, {"pedestrian", 0.6}}},
         corridor});
    t.push_back(
        {{"car-park",
          "A car park of 1-3 aisles (7-8 m) between rows of 90-degree bays (2.4-2.7 x 5 m) and a "
          "connecting aisle to one exit onto a two-way street. Cars leave their bays (parked nose "
          "out, at rest) and turn into the street either way; other bays are parked or empty; "
          "through traffic on the street; walkers walk out to the far sidewalk or in to the "
          "aisles. Conflict zone: the aisles, the exit and 30 m of the street in front of it.",
          true,
          50,
          {{"aisles", "aisles", "aisles with a row of bays either side", 2, 1, 3, true},
           {"occupancy", "1", "share of the bays without a leaving car that hold a parked car", 0.6,
            0.0, 1.0, false},
           startSpeedKnob()},
          {{"car", 0.45}, {"tricycle", 0.1}, {"bicycle", 0.15}, {"pedestrian", 0.3}}},
         carPark});
    return t;
  }();
  return table;
}

}  // namespace arvo::gen
