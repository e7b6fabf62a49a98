// Trajectory rows of a world and the scene rebuilt from them (engine/data/trajectory_csv.hpp).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "autorvo/registry.hpp"
#include "engine/core/scene.hpp"
#include "engine/data/trajectory_csv.hpp"

using namespace arvo;

namespace {

Scene denseMix() {
  registerAll();
  return loadScene(std::string(AUTORVO_SOURCE_DIR) + "/scenes/dense-mix.json", builtinTypes());
}

}  // namespace

TEST_CASE("sceneFromState: a world rebuilt from its rows at a control step goes on as it went") {
  const Scene scene = denseMix();
  World a = makeWorld(scene, 1);
  a.setMethod(makeMethod("autorvo"));
  for (int k = 0; k < 150; ++k) a.step();  // 5 s, a control step boundary (3 steps per 0.1 s)
  const std::vector<TrajectoryRow> rows = trajectoryRows(a, 150);
  REQUIRE(rows.size() == a.agents().size());
  const Scene cut = sceneFromState(scene, rows, 7.5);
  CHECK(cut.duration == 7.5);
  CHECK(cut.obstacles.size() == scene.obstacles.size());
  CHECK(cut.params == scene.params);
  REQUIRE(cut.agents.size() == rows.size());
  int backing_or_steered = 0;
  for (const AgentDef& d : cut.agents) {
    const Agent* live = a.find(d.id);
    REQUIRE(live);
    CHECK(d.goal == live->goal);
    CHECK(d.speed == live->state.v);
    CHECK(d.steer == live->state.phi);
    if (d.speed < 0.0 || d.steer != 0.0) ++backing_or_steered;
  }
  CHECK(backing_or_steered > 0);  // the state is not one a scene could hold before steer_deg

  World b = makeWorld(cut, 1);
  b.setMethod(makeMethod("autorvo"));
  double worst = 0.0;
  for (int k = 0; k < 90; ++k) {
    a.step();
    b.step();
    REQUIRE(a.agents().size() == b.agents().size());
    for (std::size_t i = 0; i < a.agents().size(); ++i) {
      REQUIRE(a.agents()[i].id == b.agents()[i].id);
      worst = std::max({worst, norm(a.agents()[i].state.p - b.agents()[i].state.p),
                        std::abs(a.agents()[i].state.v - b.agents()[i].state.v)});
    }
  }
  CHECK(worst < 1e-9);  // ulps from the footprint-centre round trip, nothing more
}

TEST_CASE("sceneFromState: rows drop agents, a repeated or unknown id or a duration <= 0 is refused") {
  const Scene scene = denseMix();
  World w = makeWorld(scene, 1);
  std::vector<TrajectoryRow> rows = trajectoryRows(w, 0);
  rows.erase(rows.begin());  // e.g. removed at its goal
  CHECK(sceneFromState(scene, rows, 1.0).agents.size() == scene.agents.size() - 1);
  rows.push_back(rows.front());
  CHECK_THROWS_WITH_AS(sceneFromState(scene, rows, 1.0), doctest::Contains("two rows"),
                       std::invalid_argument);
  rows.pop_back();
  rows.front().id = 9999;
  CHECK_THROWS_WITH_AS(sceneFromState(scene, rows, 1.0), doctest::Contains("agent 9999"),
                       std::invalid_argument);
  CHECK_THROWS_AS(sceneFromState(scene, trajectoryRows(w, 0), 0.0), std::invalid_argument);
}
