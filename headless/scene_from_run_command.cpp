// `autorvo scene-from-run RUN_DIR --at T --out SCENE.json`: a scene that starts where a recorded
// run was at time T. Every agent's position, heading, speed and steering come from the run's
// trajectories.csv; goals, obstacles and types from its scene; method, seed and every parameter
// from its run.json. So a knot seen in a run can be replayed, shared and tried with other
// parameters without code. Not carried over (not in the CSV): AutoRVO's per-agent memory (the
// time waited in a head-on standoff) and the metrics' stall timers; docs/scene-format.md.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "engine/data/gzip.hpp"
#include "engine/core/io.hpp"
#include "engine/data/param_file.hpp"
#include "engine/data/trajectory_csv.hpp"
#include "headless/cli.hpp"

namespace fs = std::filesystem;

namespace arvo::cli {

namespace {

[[noreturn]] void inputError(const std::string& file, const std::string& pointer,
                             const std::string& message) {
  InputError e;
  e.file = file;
  e.pointer = pointer;
  e.message = message;
  throw InputErrors({e});
}

double requireNumber(const nlohmann::json& run, const char* key, const std::string& file) {
  if (!run.contains(key) || !run[key].is_number() || !std::isfinite(run[key].get<double>()) ||
      !(run[key].get<double>() > 0.0))
    inputError(file, std::string("/") + key,
               std::string("expected a number > 0 (the run's ") + key + ")");
  return run[key].get<double>();
}

int sceneFromRun(const SceneFromRunCommand& opt) {
  const fs::path run_dir = opt.run_dir;
  const std::string run_json = (run_dir / "run.json").string();
  // trajectories.csv, or trajectories.csv.gz of `run --compress`.
  const std::string csv_path = existingPlainOrGz((run_dir / "trajectories.csv").string());
  if (!std::isfinite(opt.at) || opt.at < 0.0) throw UsageError("--at must be a time >= 0 (s)");
  if (opt.duration && !(*opt.duration > 0.0)) throw UsageError("--duration must be > 0 (s)");

  nlohmann::json run;
  {
    std::string text;
    try {
      text = readFile(run_json);
    } catch (const std::exception& e) {
      inputError(run_json, "", std::string("cannot read the run's metadata: ") + e.what() +
                                   " (RUN_DIR must be a folder written by `autorvo run`)");
    }
    try {
      run = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
      inputError(run_json, "", std::string("not valid JSON: ") + e.what());
    }
  }
  if (!run.is_object()) inputError(run_json, "", "expected a JSON object");
  const double dt = requireNumber(run, "dt", run_json);
  const double control_interval = requireNumber(run, "control_interval", run_json);
  const double run_duration = requireNumber(run, "duration", run_json);
  const std::int64_t per_control = std::llround(control_interval / dt);
  if (per_control < 1 || std::abs(per_control * dt - control_interval) > 1e-9 * control_interval)
    inputError(run_json, "/control_interval", "expected a whole multiple of dt");
  std::vector<AgentType> base;
  const Scene original = loadRecordedScene(run, run_json, opt.run_dir, base);
  // The scene as it ran: the run's method, seed, time steps and every parameter value.
  Scene recorded = original;
  recorded.params = ParamSet::defaults();
  if (run.contains("params"))
    applyParamJson(run["params"].dump(), run_json + " (params)", recorded.params);
  if (run.contains("method") && run["method"].is_string()) recorded.method = run["method"].get<std::string>();
  if (run.contains("seed") && run["seed"].is_number_unsigned()) recorded.seed = run["seed"].get<std::uint64_t>();
  recorded.dt = dt;
  recorded.control_interval = control_interval;

  // The state after a control step's integration is where the next decision starts from: only
  // such frames continue the run the way it went on (decisions hold between control steps).
  const std::int64_t wanted = static_cast<std::int64_t>(std::floor(opt.at / dt + 1e-6));
  const std::vector<TrajectoryRow> rows = loadTrajectoryCsv(csv_path);
  std::int64_t frame = -1, last_frame = -1;
  for (const TrajectoryRow& r : rows) {
    last_frame = std::max(last_frame, r.frame);
    if (r.frame <= wanted && r.frame % per_control == 0) frame = std::max(frame, r.frame);
  }
  if (rows.empty()) inputError(csv_path, "", "holds no rows");
  if (frame < 0)
    throw UsageError("no recorded control step at or before t = " + std::to_string(opt.at) + " s in " +
                     csv_path + " (record with --record-every dividing " +
                     std::to_string(per_control) + ")");
  if (wanted > last_frame)
    std::cerr << "autorvo: note: the run ends at t = " << last_frame * dt
              << " s; taking its last recorded control step\n";

  std::vector<TrajectoryRow> state;
  for (const TrajectoryRow& r : rows)
    if (r.frame == frame) state.push_back(r);
  const double t0 = static_cast<double>(frame) * dt;
  const double duration = opt.duration ? *opt.duration : run_duration - t0;
  if (!(duration > 0.0))
    throw UsageError("the run ends at t = " + std::to_string(run_duration) +
                     " s: nothing is left after it (give --duration)");
  Scene out;
  try {
    out = sceneFromState(recorded, state, duration);
  } catch (const std::invalid_argument& e) {
    inputError(csv_path, "", std::string(e.what()) + " " + original.path);
  }
  char when[64];
  std::snprintf(when, sizeof when, "%.6g", t0);
  out.name = original.name + "-t" + when;
  out.description = "The state of the run " + opt.run_dir + " at t = " + when + " s (frame " +
                    std::to_string(frame) + ") of " + original.name +
                    " (autorvo scene-from-run). " + original.description;

  const std::string text = sceneToJson(out);
  // A state the loader refuses (e.g. a speed above a type's v_max after the assets changed) is
  // reported against the CSV it came from, before anything is written.
  parseScene(text, csv_path + " (frame " + std::to_string(frame) + " as a scene)", base);
  writeFileAtomic(opt.out, text);
  if (!opt.quiet)
    std::printf("scene-from-run: %s at t = %s s (frame %lld): %zu agents, %.6g s to run; wrote %s\n",
                original.name.c_str(), when, static_cast<long long>(frame), out.agents.size(),
                out.duration, opt.out.c_str());
  return kOk;
}

}  // namespace

void SceneFromRunCommand::add(CLI::App& app) {
  cmd = app.add_subcommand(
      "scene-from-run",
      "a scene starting where a recorded run was at time T (positions, headings, speeds, steering; "
      "same goals, method, seed and parameters)");
  cmd->add_option("run_dir", run_dir, "folder written by `autorvo run`")->required();
  cmd->add_option("--at", at, "time in the run (s): its last recorded control step at or before it")
      ->required();
  cmd->add_option("--out", out, "output scene JSON")->required();
  cmd->add_option("--duration", duration, "simulated seconds of the new scene (default: the rest of the run)");
  cmd->add_flag("--quiet,-q", quiet, "print nothing but errors");
}

int SceneFromRunCommand::dispatch() const {
  if (cmd == nullptr || !*cmd) return -1;
  return sceneFromRun(*this);
}

}  // namespace arvo::cli
