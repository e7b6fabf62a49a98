// Numerical soak (CTest label "soak", default preset only): a dense 200-agent mixed scene driven by
// AutoRVO for 10^6 agent-steps. Every state stays finite and resident memory stays flat after the
// warm-up (asserted); agent pairs deeper than metrics.collision_depth are counted and reported.
// AUTORVO_SOAK_STEPS overrides the step count (measurements); the default is 5000 x 200 agents.
#include <doctest/doctest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "autorvo/registry.hpp"
#include "engine/core/contact_check.hpp"
#include "engine/core/scene.hpp"

using namespace arvo;

namespace {

/// Resident set size (bytes) from /proc/self/statm.
double residentBytes() {
  std::ifstream in("/proc/self/statm");
  long long size = 0, resident = 0;
  in >> size >> resident;
  return static_cast<double>(resident) * static_cast<double>(::sysconf(_SC_PAGESIZE));
}

/// 200 agents of all five built-in types at rest on a jittered grid, spaced so no two bounding
/// disks touch (unlike scripts/gen_scenes.py's dense-200, whose start positions can overlap), each
/// heading for the point mirrored through the centre: every agent crosses the middle.
Scene soakScene(int agents, std::uint64_t seed) {
  Scene s;
  s.name = "soak-200";
  s.seed = seed;
  s.method = "autorvo";
  const std::vector<AgentType> types = builtinTypes();
  const char* kinds[] = {"car", "bicycle", "pedestrian", "tricycle", "golf_cart"};
  double max_r = 0.0;
  for (const AgentType& t : types) max_r = std::max(max_r, t.bounding_radius);
  const double spacing = 2.0 * max_r + 1.0;
  const int cols = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(agents))));
  const double half = 0.5 * spacing * (cols - 1);
  s.bounds_min = {-half - 20.0, -half - 20.0};
  s.bounds_max = {half + 20.0, half + 20.0};
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.25, 0.25);
  for (int i = 0; i < agents; ++i) {
    AgentDef a;
    a.id = i;
    a.type = kinds[i % 5];
    a.position = {-half + spacing * (i % cols) + jitter(rng), -half + spacing * (i / cols) + jitter(rng)};
    a.goal = {-a.position.x + jitter(rng), -a.position.y + jitter(rng)};
    a.heading = std::atan2(a.goal.y - a.position.y, a.goal.x - a.position.x);
    a.speed = 0.0;
    a.goal_tolerance = 1.5;
    s.agents.push_back(a);
  }
  // AUTORVO_SOAK_SCENE_OUT=FILE writes the scene, to study it with `autorvo run` (metrics.json
  // lists every colliding pair).
  if (const char* out = std::getenv("AUTORVO_SOAK_SCENE_OUT")) std::ofstream(out) << sceneToJson(s);
  // Through the loader: it rejects start overlaps and goals outside the bounds.
  return parseScene(sceneToJson(s), "soak-200.json", builtinTypes());
}

bool finiteAgent(const Agent& a) {
  const AgentState& s = a.state;
  return std::isfinite(s.p.x) && std::isfinite(s.p.y) && std::isfinite(s.theta) &&
         std::isfinite(s.v) && std::isfinite(s.phi) && std::isfinite(a.last_controls.u_t) &&
         std::isfinite(a.last_controls.u_phi) && std::isfinite(a.last_controls.heading);
}

}  // namespace

TEST_CASE("soak: 200 mixed agents, 10^6 agent-steps of AutoRVO stay finite, apart and flat in memory") {
  registerAll();
  const Scene scene = soakScene(200, 8);
  const char* env = std::getenv("AUTORVO_SOAK_STEPS");
  const long long steps = env ? std::atoll(env) : 5000;
  REQUIRE(steps > 0);
  const int threads = static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1u, 4u));
  World world = makeWorld(scene, threads);
  world.setMethod(makeMethod("autorvo"));
  const double depth_limit = world.params().get("metrics.collision_depth");
  ContactChecker checker(world.obstacles());
  ContactReport report;
  std::vector<std::int64_t> ids;
  for (const Agent& a : world.agents()) ids.push_back(a.id);

  long long non_finite = 0, penetrating_steps = 0, agent_steps = 0;
  double worst_depth = 0.0;
  std::string first_contact;
  std::vector<double> rss;  // at every tenth of the run
  const auto t0 = std::chrono::steady_clock::now();
  for (long long k = 1; k <= steps; ++k) {
    world.step();
    agent_steps += static_cast<long long>(world.agents().size());
    for (const Agent& a : world.agents())
      if (!finiteAgent(a)) ++non_finite;
    checker.check(world.shapes(), report, &ids, 0.0);
    bool penetrating = false;
    for (const PairContact& c : report.agent_pairs) {
      if (c.depth > depth_limit) {
        penetrating = true;
        if (first_contact.empty())
          first_contact = "step " + std::to_string(k) + ": agents " + std::to_string(c.id_a) +
                          " and " + std::to_string(c.id_b) + " depth " + std::to_string(c.depth);
      }
      worst_depth = std::max(worst_depth, c.depth);
    }
    penetrating_steps += penetrating ? 1 : 0;
    if (non_finite) break;
    if (k % std::max(1LL, steps / 10) == 0) rss.push_back(residentBytes());
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  int at_goal = 0;
  for (const Agent& a : world.agents()) at_goal += a.reached_goal ? 1 : 0;
  MESSAGE(agent_steps << " agent-steps with " << threads << " threads in " << wall << " s; "
          << at_goal << "/200 reached their goal; max depth " << worst_depth << " m; RSS "
          << (rss.empty() ? 0 : rss.front() / 1048576) << " -> " << (rss.empty() ? 0 : rss.back() / 1048576)
          << " MiB");
  CHECK(agent_steps == steps * 200);
  CHECK(non_finite == 0);
  // No penetration: every pair stays within metrics.collision_depth (the backward v_max2 of
  // docs/autorvo-method.md removed the last contacts, all of them from backing vehicles).
  CHECK_MESSAGE(penetrating_steps == 0, penetrating_steps << " steps with penetration; first " << first_contact);
  // Flat memory: after the first tenth (caches, neighbour lists at full size) the resident set
  // grows by less than 16 MiB over the remaining 9 * 10^5 agent-steps.
  if (steps < 10) return;  // AUTORVO_SOAK_STEPS too short to sample the resident set
  REQUIRE(rss.size() >= 2);
  const double growth = *std::max_element(rss.begin(), rss.end()) - rss.front();
  CHECK(growth < 16.0 * 1048576);
}
