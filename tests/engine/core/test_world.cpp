// World: stable ids, two-phase step, determinism (golden hash and thread-count invariance).
#include <doctest/doctest.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <vector>
#include <string>

#include "autorvo/registry.hpp"
#include "engine/core/contact_check.hpp"
#include "engine/eval/metrics.hpp"
#include "engine/core/scene.hpp"
#include "engine/core/world.hpp"
#include "../counts_in_memory.hpp"

using namespace arvo;

namespace {

World denseMixWorld(const std::string& method, int threads) {
  registerAll();
  const Scene scene = loadScene(std::string(AUTORVO_SOURCE_DIR) + "/scenes/dense-mix.json",
                                builtinTypes());
  World w = makeWorld(scene, threads);
  w.setMethod(makeMethod(method));
  return w;
}

/// Accelerates an agent only while its lower-id neighbour is still slow: a sequential in-place
/// update would let agent 1 see agent 0's new speed within the same step.
class ReadsNeighbourSpeed final : public Method {
 public:
  std::string name() const override { return "reads-neighbour"; }
  Decision decide(const Snapshot& snap, std::size_t i, Inspection*) const override {
    Decision d;
    const auto& agents = *snap.agents;
    const double other = agents[i == 0 ? 1 : 0].state.v;
    d.controls.u_t = other < 1e-9 ? 1.0 : -1.0;
    return d;
  }
};

}  // namespace

TEST_CASE("Decision::memory is stored on the agent and seen at the next control step") {
  registerAll();
  WorldConfig cfg;  // dt 1/30 s, control interval 0.1 s: one decision every 3 steps
  World w(cfg, builtinTypes(), ParamSet::defaults());
  AgentDef def;
  def.type = "car";
  w.addAgent(def);
  w.setMethod(std::make_unique<testing::CountsInMemory>());
  CHECK(w.agents()[0].memory.yielded == 0.0);
  for (int k = 0; k < 30; ++k) w.step();  // 10 control steps
  CHECK(w.agents()[0].memory.yielded == doctest::Approx(10.0));
  // State estimators write members in with their own memory; the default resets it.
  const Agent a = w.agents()[0];
  AgentMemory m;
  m.yielded = 3.0;
  REQUIRE(w.setAgentDynamics(a.id, a.state, a.last_controls, false, m));
  CHECK(w.agents()[0].memory.yielded == 3.0);
  REQUIRE(w.setAgentDynamics(a.id, a.state, a.last_controls, false));
  CHECK(w.agents()[0].memory.yielded == 0.0);
}

TEST_CASE("ids stay valid when other agents are removed") {
  registerAll();
  World w(WorldConfig{}, builtinTypes(), ParamSet::defaults());
  AgentDef def;
  def.type = "pedestrian";
  const AgentId a = w.addAgent(def);
  def.position = {5, 0};
  const AgentId b = w.addAgent(def);
  def.position = {10, 0};
  const AgentId c = w.addAgent(def);
  CHECK(a != b);
  CHECK(b != c);
  REQUIRE(w.removeAgent(b));
  CHECK_FALSE(w.removeAgent(b));
  REQUIRE(w.find(a) != nullptr);
  REQUIRE(w.find(c) != nullptr);
  CHECK(w.find(b) == nullptr);
  CHECK(w.find(c)->state.p.x == doctest::Approx(10.0));
  // A new agent never reuses a removed id.
  def.position = {15, 0};
  const AgentId d = w.addAgent(def);
  CHECK(d > c);
  CHECK(w.agents().size() == 3);
}

TEST_CASE("addAgent rejects unknown types and duplicate ids") {
  registerAll();
  World w(WorldConfig{}, builtinTypes(), ParamSet::defaults());
  AgentDef def;
  def.id = 7;
  def.type = "car";
  w.addAgent(def);
  CHECK_THROWS_AS(w.addAgent(def), std::invalid_argument);
  def.id = 8;
  def.type = "hovercraft";
  CHECK_THROWS_AS(w.addAgent(def), std::invalid_argument);
}

TEST_CASE("positions are footprint centres, the state holds the rear axle") {
  registerAll();
  World w(WorldConfig{}, builtinTypes(), ParamSet::defaults());
  AgentDef def;
  def.type = "car";
  def.position = {10, 5};
  def.heading = kPi / 2;
  const AgentId id = w.addAgent(def);
  const Agent* a = w.find(id);
  const AgentType& car = w.types()[a->type_index];
  const Vec2 centre = footprintCentreOf(car, a->state);
  CHECK(centre.x == doctest::Approx(10.0));
  CHECK(centre.y == doctest::Approx(5.0));
  // The car's body spans [-0.8, 3.7] about the rear axle, so the axle sits 1.45 m behind.
  CHECK(a->state.p.y == doctest::Approx(5.0 - 1.45));
}

TEST_CASE("all agents decide from one snapshot before any integrates") {
  registerAll();
  World w(WorldConfig{}, builtinTypes(), ParamSet::defaults());
  AgentDef def;
  def.type = "pedestrian";
  w.addAgent(def);
  def.position = {5, 0};
  w.addAgent(def);
  w.setMethod(std::make_unique<ReadsNeighbourSpeed>());
  w.step();
  // Both saw the other at rest, so both accelerated (sequential updating would brake agent 1).
  CHECK(w.agents()[0].state.v > 0.0);
  CHECK(w.agents()[1].state.v > 0.0);
  CHECK(w.agents()[0].state.v == w.agents()[1].state.v);
}

TEST_CASE("controls are held for the control interval") {
  registerAll();
  WorldConfig cfg;
  cfg.dt = 0.02;
  cfg.control_interval = 0.1;
  World w(cfg, builtinTypes(), ParamSet::defaults());
  AgentDef def;
  def.type = "pedestrian";
  w.addAgent(def);
  def.position = {5, 0};
  w.addAgent(def);
  w.setMethod(std::make_unique<ReadsNeighbourSpeed>());
  for (int k = 0; k < 5; ++k) w.step();
  // Five steps of 0.02 s at full acceleration (2 m/s^2) before the next decision.
  CHECK(w.agents()[0].state.v == doctest::Approx(0.2));
  w.step();  // new decision: the neighbour moves now, so brake
  CHECK(w.agents()[0].state.v < 0.2);
}

TEST_CASE("control_interval must be a whole multiple of dt") {
  WorldConfig cfg;
  cfg.dt = 0.03;
  cfg.control_interval = 0.1;
  CHECK_THROWS_AS(World(cfg, {}, ParamSet::defaults()), std::invalid_argument);
}

TEST_CASE("golden hash: 300 steps of the dense mixed scene with direct") {
  World w = denseMixWorld("direct", 1);
  for (int k = 0; k < 300; ++k) w.step();
  char hex[32];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(w.stateHash()));
  // Changes only when the kinematics, the direct method or the scene change on purpose; then
  // update this value and say why in the commit.
  CHECK(std::string(hex) == "79368b2d0000c3af");
}

TEST_CASE("results do not depend on the thread count (autorvo, 1/2/4 threads)") {
  std::uint64_t hashes[3];
  const int threads[3] = {1, 2, 4};
  for (int t = 0; t < 3; ++t) {
    World w = denseMixWorld("autorvo", threads[t]);
    for (int k = 0; k < 30; ++k) w.step();
    hashes[t] = w.stateHash();
  }
  CHECK(hashes[0] == hashes[1]);
  CHECK(hashes[0] == hashes[2]);
}

TEST_CASE("two runs give the same hash") {
  World a = denseMixWorld("direct", 2), b = denseMixWorld("direct", 2);
  for (int k = 0; k < 100; ++k) {
    a.step();
    b.step();
  }
  CHECK(a.stateHash() == b.stateHash());
}

TEST_CASE("world.remove_at_goal: an agent leaves the step after it arrives, metrics still count it") {
  registerAll();
  for (const bool sink : {false, true}) {
    ParamSet params = ParamSet::defaults();
    REQUIRE_FALSE(params.set("world.remove_at_goal", sink ? 1.0 : 0.0));
    World w(WorldConfig{}, builtinTypes(), params);
    w.setMethod(makeMethod("direct"));
    AgentDef near, far;
    near.type = far.type = "pedestrian";
    near.position = {0, 0};
    near.goal = {1.5, 0};  // arrives within a few seconds
    near.goal_tolerance = 0.3;
    far.position = {0, 5};
    far.goal = {40, 5};  // still walking at the end
    const AgentId near_id = w.addAgent(near);
    const AgentId far_id = w.addAgent(far);
    MetricsRecorder metrics(w.params());
    metrics.begin(w);
    ContactChecker checker(w.obstacles());
    ContactReport report;
    long arrived_at = -1, gone_at = -1;
    for (long k = 1; k <= 30 * 8; ++k) {
      w.step();
      checker.check(w.shapes(), report, nullptr, 0.0);
      metrics.afterStep(w, report);
      const Agent* a = w.find(near_id);
      if (a != nullptr && a->reached_goal && arrived_at < 0) arrived_at = k;
      if (a == nullptr && gone_at < 0) gone_at = k;
      REQUIRE(w.find(far_id) != nullptr);
    }
    REQUIRE(arrived_at > 0);
    if (sink) {
      CHECK(gone_at == arrived_at + 1);
      CHECK(w.agents().size() == 1);
    } else {
      CHECK(gone_at < 0);
      CHECK(w.agents().size() == 2);
    }
    const nlohmann::json m = metrics.result();
    CHECK(m["agents"] == 2);
    CHECK(m["reached_goal"] == 1);
    CHECK(m["reached_goal_ever"] == 1);
    CHECK(m["gridlocked"] == 0);
  }
}

TEST_CASE("a snapshot between steps decides exactly as the next step does, after sinks removed agents") {
  // Inspectors (GUI, figures) decide on world.snapshot() between steps. Its neighbour index was
  // the one of the last decide, built before integration and before sinks removed agents, so
  // they found the wrong neighbours (dense-200 at 60 s: far agents instead of touching ones).
  World w = denseMixWorld("autorvo", 1);
  const std::size_t start = w.agents().size();
  auto pending = [&] {
    return std::any_of(w.agents().begin(), w.agents().end(), [](const Agent& a) { return a.reached_goal; });
  };
  int guard = 0;
  while (!(w.agents().size() + 3 <= start && w.stepCount() % 3 == 0 && !pending()) && guard++ < 30 * 120)
    w.step();
  REQUIRE(w.agents().size() + 3 <= start);
  REQUIRE(w.stepCount() % 3 == 0);
  std::unique_ptr<Method> fresh = makeMethod("autorvo");
  const Snapshot snap = w.snapshot();
  fresh->prepare(snap);
  std::vector<Decision> expected;
  for (std::size_t i = 0; i < w.agents().size(); ++i) expected.push_back(fresh->decide(snap, i, nullptr));
  w.step();
  REQUIRE(w.agents().size() == expected.size());
  int same = 0;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const Controls& got = w.agents()[i].last_controls;
    same += got.u_t == expected[i].controls.u_t && got.u_phi == expected[i].controls.u_phi &&
            got.heading == expected[i].controls.heading && got.reverse == expected[i].controls.reverse;
  }
  CHECK(same == static_cast<int>(expected.size()));
}
