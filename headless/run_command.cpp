// `autorvo run`: simulate a scene, check every step with Box2D, write outputs atomically.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "engine/core/build_info.hpp"
#include "autorvo/registry.hpp"
#include "autorvo/safety_shield.hpp"
#include "engine/core/contact_check.hpp"
#include "engine/data/gzip.hpp"
#include "engine/core/io.hpp"
#include "engine/eval/metrics.hpp"
#include "engine/data/trajectory_csv.hpp"
#include "headless/cli.hpp"
#include "headless/frames.hpp"

namespace fs = std::filesystem;

namespace arvo::cli {

namespace {

std::string defaultOutDir(const Scene& scene) {
  const std::string stem = fs::path(scene.path).stem().string();
  return (fs::path("out") / (stem + "-" + scene.method)).string();
}

nlohmann::json resolvedParams(const ParamSet& params) {
  nlohmann::json j = nlohmann::json::object();
  for (const ParamSpec& s : ParamTable::instance().all()) {
    switch (s.kind) {
      case ParamKind::Real: j[s.name] = params.get(s.name); break;
      case ParamKind::Int: j[s.name] = params.getInt(s.name); break;
      case ParamKind::Bool: j[s.name] = params.getBool(s.name); break;
      case ParamKind::Choice: j[s.name] = params.getChoice(s.name); break;
    }
  }
  return j;
}

bool allFinite(const World& world) {
  for (const Agent& a : world.agents()) {
    const AgentState& s = a.state;
    if (!isFinite(s.p) || !std::isfinite(s.theta) || !std::isfinite(s.v) || !std::isfinite(s.phi))
      return false;
  }
  return true;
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

  ContactChecker checker(world.obstacles());
  ContactReport report;
  std::vector<std::int64_t> ids;
  for (const Agent& a : world.agents()) ids.push_back(a.id);

  MetricsRecorder metrics(world.params());
  metrics.begin(world);

  std::string csv = trajectoryCsvHeader(true) + "\n";
  if (opt.write_trajectories) appendTrajectoryRows(world, 0, true, csv);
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
    if (ids.size() != world.agents().size()) {  // world.remove_at_goal took some out
      ids.clear();
      for (const Agent& a : world.agents()) ids.push_back(a.id);
    }
    checker.check(world.shapes(), report, &ids, 0.0);
    metrics.afterStep(world, report);
    if (opt.write_trajectories && (k % opt.record_every == 0 || k == steps))
      appendTrajectoryRows(world, k, true, csv);
    if (!allFinite(world)) {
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

  nlohmann::json m = metrics.result();
  m["wall_s"] = wall_s;
  // Decisions the method's safety shield replaced by braking (AutoRVO; 0 for the baselines).
  m["safety_brakes"] = world.safetyBrakes();
  m["start_outside_guarantee"] = unsafe_start;

  nlohmann::json run{
      {"seed", scene.seed},
      {"scene", scene.path},
      {"scene_sha256", sha256Hex(scene_text)},
      {"scene_name", scene.name},
      {"method", scene.method},
      {"params", resolvedParams(scene.params)},
      {"dt", scene.dt},
      {"control_interval", scene.control_interval},
      {"steps", world.stepCount()},
      {"duration", world.time()},
      {"threads", opt.scene.threads},
      {"record_every", opt.record_every},
      {"version", buildVersion()},
      {"build_type", buildType()},
      {"command", command_line},
      {"assets", opt.scene.assets_dir.empty() ? "built-in" : opt.scene.assets_dir},
  };

  fs::create_directories(out_dir);
  if (opt.write_trajectories) {
    const fs::path plain = fs::path(out_dir) / "trajectories.csv";
    const fs::path gz = fs::path(out_dir) / "trajectories.csv.gz";
    writeFileAtomic((opt.compress ? gz : plain).string(), opt.compress ? gzipCompress(csv) : csv);
    // Readers take the plain file when both exist: a previous run's other form must not remain.
    std::error_code ec;
    fs::remove(opt.compress ? plain : gz, ec);
  }
  writeFileAtomic((fs::path(out_dir) / "run.json").string(), run.dump(2) + "\n");
  writeFileAtomic((fs::path(out_dir) / "metrics.json").string(), m.dump(2) + "\n");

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
