// `autorvo run`: simulate a scene, check every step with Box2D, write outputs atomically.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "autorvo/registry.hpp"
#include "autorvo/safety_shield.hpp"
#include "engine/core/io.hpp"
#include "engine/data/run_folder.hpp"
#include "engine/eval/run_recorder.hpp"
#include "headless/cli.hpp"
#include "headless/frames.hpp"

namespace fs = std::filesystem;

namespace arvo::cli {

namespace {

std::string defaultOutDir(const Scene& scene) {
  const std::string stem = fs::path(scene.path).stem().string();
  return (fs::path("out") / (stem + "-" + scene.method)).string();
}

}  // namespace

int runCommand(const RunOptions& opt, const std::string& command_line) {
  std::vector<AgentType> base_types;
  const Scene scene = loadSceneWithOverrides(opt.scene, base_types);
  const std::string scene_text = readFile(scene.path);

  World world = makeWorld(scene, opt.scene.threads);
  world.setMethod(makeMethod(scene.method));
  // A start inside an inevitable collision is outside every method's reach (and AutoRVO's
  // guarantee): say so before the run, not only in its contacts.
  const int unsafe_start = autorvo::agentsOutsideGuarantee(world.snapshot());
  if (unsafe_start > 0 && !opt.quiet)
    std::fprintf(stderr,
                 "autorvo: warning: %d agents of %s start inside an inevitable collision (braking "
                 "at once they still meet another agent or an obstacle); no method can keep them "
                 "apart\n",
                 unsafe_start, scene.path.c_str());

  const std::int64_t steps =
      opt.scene.steps ? std::max<std::int64_t>(0, *opt.scene.steps)
                      : static_cast<std::int64_t>(std::llround(scene.duration / scene.dt));
  const std::string out_dir = opt.out_dir.empty() ? defaultOutDir(scene) : opt.out_dir;

  // Contact check, metrics and trajectory rows of every step (shared with the editor's export).
  RunRecorder recorder(world, opt.write_trajectories);
  // Frames only when asked for: a run without --frames/--video never creates a GL context.
  std::unique_ptr<RunFrames> frames;
  if (opt.frames.enabled()) {
    frames = std::make_unique<RunFrames>(opt.frames, world, scene, steps, false);
    frames->onStep(world, 0, true);
  }

  const bool progress = (!opt.quiet || opt.progress) && isatty(STDERR_FILENO);
  const auto wall0 = std::chrono::steady_clock::now();
  bool finite = true;
  for (std::int64_t k = 1; k <= steps; ++k) {
    world.step();
    recorder.afterStep(world, k, k % opt.record_every == 0 || k == steps);
    if (!allStatesFinite(world)) {
      finite = false;
      break;
    }
    if (frames) frames->onStep(world, k, k % opt.record_every == 0 || k == steps);
    if (progress && (k % 30 == 0 || k == steps)) {
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
      std::fprintf(stderr, "\rstep %lld/%lld  sim %.1f s  wall %.1f s  ETA %.1f s%s ",
                   static_cast<long long>(k), static_cast<long long>(steps), world.time(), el,
                   el / static_cast<double>(k) * static_cast<double>(steps - k),
                   frames ? frames->progressText().c_str() : "");
    }
  }
  if (progress) std::fprintf(stderr, "\n");
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

  const nlohmann::json m = recorder.metricsJson(world, wall_s, unsafe_start);

  RunMetadata meta;
  meta.scene = scene.path;
  meta.scene_sha256 = sha256Hex(scene_text);
  meta.scene_name = scene.name;
  meta.seed = scene.seed;
  meta.method = scene.method;
  meta.params = scene.params;
  meta.dt = scene.dt;
  meta.control_interval = scene.control_interval;
  meta.steps = world.stepCount();
  meta.duration = world.time();
  meta.threads = opt.scene.threads;
  meta.record_every = opt.record_every;
  meta.command = command_line;
  meta.assets = opt.scene.assets_dir.empty() ? "built-in" : opt.scene.assets_dir;

  RunFolder folder;
  folder.write_trajectories = opt.write_trajectories;
  folder.trajectories_csv = recorder.trajectoriesCsv();
  folder.compress = opt.compress;
  folder.run = runJson(meta);
  folder.metrics = m;
  writeRunFolder(out_dir, folder);

  if (!opt.quiet) {
    // With world.remove_at_goal the world ends with fewer agents than the scene had: the scene's
    // count, the agents at goal still in the world and those removed at their goal, apart.
    const std::size_t scene_agents = m.value("agents", std::size_t{0});
    const std::size_t present = world.agents().size();
    const std::size_t removed = scene_agents > present ? scene_agents - present : 0;
    std::size_t at_goal_present = 0;
    for (const Agent& a : world.agents())
      if (norm(footprintCentreOf(world.types()[a.type_index], a.state) - a.goal) <=
          a.goal_tolerance)
        ++at_goal_present;
    std::printf("%s: %s, %zu agents, %lld steps (%.1f s simulated) in %.2f s wall\n",
                scene.path.c_str(), scene.method.c_str(), scene_agents,
                static_cast<long long>(world.stepCount()), world.time(), wall_s);
    std::printf("  agents %zu: at goal %zu + removed at goal %zu + elsewhere %zu  "
                "reached_goal_ever %s/%zu\n",
                scene_agents, at_goal_present, removed, present - at_goal_present,
                m.value("reached_goal_ever", nlohmann::json()).dump().c_str(), scene_agents);
    std::printf("  collision_pairs %s  obstacle_collisions %s  "
                "kinematic_violations %s  min_separation_m %s  safety_brakes %llu\n",
                m.value("collision_pairs", nlohmann::json()).dump().c_str(),
                m.value("obstacle_collisions", nlohmann::json()).dump().c_str(),
                m.value("kinematic_violations", nlohmann::json()).dump().c_str(),
                m.value("min_separation_m", nlohmann::json()).dump().c_str(),
                static_cast<unsigned long long>(world.safetyBrakes()));
    std::printf("  outputs: %s/{%s,run.json,metrics.json}\n", out_dir.c_str(),
                opt.compress ? "trajectories.csv.gz" : "trajectories.csv");
  }
  if (frames) frames->finish(opt.quiet);
  if (!finite) {
    std::fprintf(stderr, "autorvo: a state became non-finite at t = %.3f s; outputs kept\n",
                 world.time());
    return kRuntimeFailure;
  }
  return kOk;
}

}  // namespace arvo::cli
