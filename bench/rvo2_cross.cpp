// RVO2 on autorvo's ORCA cross scenario, for scripts/rvo2_side_by_side (docs/performance.md).
// Not part of the CMake build: the script compiles it against RVO2's public sources fetched
// into a scratch folder outside this repository (RVO2 is never copied into it).
//
//   rvo2_cross SCENE.json STEPS   -> one line: agents steps cpu_us_per_agent_step
//
// The scene comes from `autorvo bench --orca-scenes DIR` (the same starts and goals the bench
// runs); the settings are the bench's: RVO2 Circle's radius 1.5 m, neighbour distance 15 m,
// 10 neighbours, horizons 10 s, max speed 2 m/s, time step = the scene's dt, and the bench's
// preferred velocity 2 m/s towards the goal, falling linearly to 0 over the last metre. Timed:
// every step's preferred velocities and doStep(), thread CPU time.
#include <time.h>

#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <vector>

#include "RVO.h"

namespace {

double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: rvo2_cross SCENE.json STEPS\n");
    return 2;
  }
  std::ifstream in(argv[1]);
  if (!in) {
    std::fprintf(stderr, "rvo2_cross: cannot read %s\n", argv[1]);
    return 3;
  }
  const nlohmann::json scene = nlohmann::json::parse(in);
  const int steps = std::atoi(argv[2]);
  const float dt = scene.value("dt", 0.25f);
  const float speed = 2.0f, slowdown = 1.0f;
  RVO::RVOSimulator sim;
  sim.setTimeStep(dt);
  sim.setAgentDefaults(15.0f, 10, 10.0f, 10.0f, 1.5f, speed);
  std::vector<RVO::Vector2> goals;
  for (const auto& a : scene["agents"]) {
    sim.addAgent(RVO::Vector2(a["position"][0].get<float>(), a["position"][1].get<float>()));
    goals.emplace_back(a["goal"][0].get<float>(), a["goal"][1].get<float>());
  }
  const std::size_t n = sim.getNumAgents();
  const double t0 = threadCpuSeconds();
  for (int s = 0; s < steps; ++s) {
    for (std::size_t i = 0; i < n; ++i) {
      const RVO::Vector2 to_goal = goals[i] - sim.getAgentPosition(i);
      const float dist = RVO::abs(to_goal);
      float v = speed;
      if (dist < slowdown) v *= dist / slowdown;
      sim.setAgentPrefVelocity(i, dist > 0.0f ? to_goal * (v / dist) : RVO::Vector2());
    }
    sim.doStep();
  }
  const double us = 1e6 * (threadCpuSeconds() - t0) / (static_cast<double>(steps) * static_cast<double>(n));
  std::printf("%zu %d %.4f\n", n, steps, us);
  // RVO2_POSITIONS=FILE: the positions after the last step (one "x y" line per agent), for the
  // script's check that both simulators ran the same scenario.
  if (const char* out = std::getenv("RVO2_POSITIONS")) {
    std::FILE* f = std::fopen(out, "w");
    if (f == nullptr) return 3;
    for (std::size_t i = 0; i < n; ++i)
      std::fprintf(f, "%.9g %.9g\n", sim.getAgentPosition(i).x(), sim.getAgentPosition(i).y());
    std::fclose(f);
  }
  return 0;
}
