// The generator's families: layouts, flows and walls drawn from the seed. Each builder sets the
// conflict zone first (the density counts agents per 100 m^2 of it), then places the agents and
// builds the walls round what they use. Conventions (docs/generator.md): right-hand traffic;
// every goal is a sink (world.remove_at_goal), agents leave the scene at their exit.
#include <algorithm>
#include <cmath>

#include "engine/scene_generator_build.hpp"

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
  b.setBounds({{-half, -half}, {half, half}}, 5.0);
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
  const double x0 = -hl - std::max(b.depthUsed(fe), 2.0 + b.goalDepthUsed(fw)) - 3.0;
  const double x1 = hl + std::max(b.depthUsed(fw), 2.0 + b.goalDepthUsed(fe)) + 3.0;
  for (const double sy : {-1.0, 1.0})
    b.addObstacle(rectangle({0.5 * (x0 + x1), sy * (hw + 0.5 * kWall)}, x1 - x0, kWall, 0.0));
  b.setBounds({{x0, -hw - kWall}, {x1, hw + kWall}}, 0.0);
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
    return t;
  }();
  return table;
}

}  // namespace arvo::gen
