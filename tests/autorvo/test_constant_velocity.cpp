// The constant-velocity reference model: every agent keeps its speed and heading.
#include <doctest/doctest.h>

#include <cmath>

#include "autorvo/registry.hpp"
#include "engine/core/scene.hpp"
#include "engine/core/world.hpp"

using namespace arvo;

TEST_CASE("cv: a car and a walker keep speed and heading, nothing avoids anything") {
  registerAll();
  ParamSet params = ParamSet::defaults();
  World w(WorldConfig{}, builtinTypes(), params);
  AgentDef car;
  car.type = "car";
  car.position = {0.0, 0.0};
  car.heading = 0.5;  // rad
  car.speed = 3.0;
  car.goal = {-20.0, -20.0};  // behind it: cv ignores goals
  AgentDef walker;
  walker.type = "pedestrian";
  walker.position = {10.0, 0.0};
  walker.heading = kPi;  // walking towards the car's path
  walker.speed = 1.2;
  walker.goal = {20.0, 0.0};
  w.addAgent(car);
  w.addAgent(walker);
  const AgentState car0 = w.agents()[0].state, walker0 = w.agents()[1].state;
  std::unique_ptr<Method> m = makeMethod("cv");
  REQUIRE(m != nullptr);
  w.setMethod(std::move(m));
  const int steps = 60;  // 2 s at dt = 1/30
  for (int k = 0; k < steps; ++k) w.step();
  const double t = steps * w.config().dt;
  for (const auto& [now, start] : {std::pair{w.agents()[0].state, car0}, std::pair{w.agents()[1].state, walker0}}) {
    CHECK(now.v == doctest::Approx(start.v));
    CHECK(now.theta == doctest::Approx(start.theta));
    CHECK(now.p.x == doctest::Approx(start.p.x + start.v * t * std::cos(start.theta)).epsilon(1e-9));
    CHECK(now.p.y == doctest::Approx(start.p.y + start.v * t * std::sin(start.theta)).epsilon(1e-9));
  }
}
