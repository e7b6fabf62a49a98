#include "gui/run_export.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <system_error>
#include <thread>
#include <vector>

#include "autorvo/registry.hpp"
#include "autorvo/safety_shield.hpp"
#include "engine/core/io.hpp"
#include "engine/data/run_folder.hpp"
#include "engine/eval/run_recorder.hpp"

namespace fs = std::filesystem;

namespace arvo::gui {

namespace {

/// `path` when that file parses to exactly the simulated scene (its bytes in `text`); else "".
std::string ownSceneFile(const std::string& path, const Scene& scene, std::string& text) {
  if (path.empty()) return "";
  try {
    text = readFile(path);
    const Scene on_disk = parseScene(text, path, builtinTypes());
    if (sceneToJson(on_disk) == sceneToJson(scene)) return path;
  } catch (const std::exception&) {
  }
  return "";
}

/// Removes the (empty) folders of `made`, innermost first: those an export created.
void removeMade(const std::vector<fs::path>& made) {
  std::error_code ec;
  for (const fs::path& p : made) fs::remove(p, ec);  // an empty folder only
}

/// The first problem the loader finds in a scene text, or "".
std::string loaderProblem(const std::string& text, const std::string& file) {
  try {
    (void)parseScene(text, file, builtinTypes());
  } catch (const InputErrors& e) {
    return e.errors().empty() ? std::string("refused") : e.errors().front().format();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

nlohmann::json liveChanges(const std::vector<RunChange>& changes, std::size_t first) {
  nlohmann::json out = nlohmann::json::array();
  for (std::size_t i = first; i < changes.size(); ++i) {
    const RunChange& before = changes[i - 1];
    const RunChange& c = changes[i];
    const nlohmann::json was = resolvedParamsJson(before.params);
    const nlohmann::json now = resolvedParamsJson(c.params);
    nlohmann::json set = nlohmann::json::object();
    for (auto it = now.begin(); it != now.end(); ++it)
      if (was.value(it.key(), nlohmann::json()) != it.value()) set[it.key()] = it.value();
    nlohmann::json entry{{"step", c.step}, {"set", set}};
    if (c.method != before.method) entry["method"] = c.method;
    out.push_back(entry);
  }
  return out;
}

}  // namespace

std::string defaultExportDir(const Scene& scene, const std::string& method) {
  std::string stem = fs::path(scene.path).stem().string();
  if (stem.empty()) stem = scene.name;
  std::replace(stem.begin(), stem.end(), '/', '_');
  if (stem.empty() || stem == "." || stem == "..") stem = "untitled";
  return (fs::path("out") / (stem + "-" + method)).string();
}

RunExportResult exportRun(const RunHistory& h, const RunExportOptions& o,
                          const RunExportProgress& progress) {
  RunExportResult r;
  r.steps = h.steps;
  if (o.dir.empty()) {
    r.message = "no folder given";
    return r;
  }
  if (h.changes.empty()) {
    r.message = "the run has no method";
    return r;
  }
  // The folder first: a path that cannot be a folder fails at once, before the replay.
  std::error_code ec;
  std::vector<fs::path> made;  // the folders this export creates, innermost first
  for (fs::path p = fs::absolute(o.dir, ec).lexically_normal(); !ec && p.has_relative_path();
       p = p.parent_path()) {
    std::error_code missing;
    if (fs::symlink_status(p, missing).type() != fs::file_type::not_found) break;  // a link too
    if (!p.filename().empty()) made.push_back(p);
  }
  ec.clear();
  fs::create_directories(o.dir, ec);
  if (ec || !fs::is_directory(o.dir)) {
    r.message = "cannot create the run folder '" + o.dir + "': " +
                (ec ? ec.message() : std::string("not a directory"));
    removeMade(made);
    return r;
  }

  try {
    const int threads =
        o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    RunReplay replay(h.scene, h.seed, h.changes, threads);
    replay.applyDue();  // changes made at t = 0, before the first step, are the run's settings
    World& world = replay.world();
    const std::size_t first_live = replay.applied();
    const RunChange& start = h.changes[first_live - 1];
    const int unsafe_start = autorvo::agentsOutsideGuarantee(world.snapshot());
    RunRecorder recorder(world, true);

    const auto wall0 = std::chrono::steady_clock::now();
    bool finite = true;
    for (std::uint64_t k = 1; k <= h.steps; ++k) {
      replay.step();
      recorder.afterStep(world, static_cast<std::int64_t>(k), true);
      if (!allStatesFinite(world)) {
        finite = false;
        break;
      }
      if (progress && (k % 30 == 0 || k == h.steps) && !progress(k, h.steps)) {
        r.cancelled = true;
        r.message = "export cancelled at step " + std::to_string(k) + " of " +
                    std::to_string(h.steps) + "; nothing written";
        removeMade(made);
        return r;
      }
    }
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

    RunFolder folder;
    std::string scene_text;
    r.scene = ownSceneFile(o.scene_file.empty() ? h.scene.path : o.scene_file, h.scene, scene_text);
    if (r.scene.empty()) {
      folder.scene_json = sceneToJson(h.scene);
      scene_text = folder.scene_json;
      r.scene = (fs::path(o.dir) / "scene.json").string();
      r.scene_copied = true;
    }
    r.live_changes = h.changes.size() - first_live;

    RunMetadata meta;
    meta.scene = r.scene;
    meta.scene_sha256 = sha256Hex(scene_text);
    meta.scene_name = h.scene.name;
    meta.seed = h.seed;
    meta.method = start.method;
    meta.params = start.params;
    meta.dt = h.scene.dt;
    meta.control_interval = h.scene.control_interval;
    meta.steps = world.stepCount();
    meta.duration = world.time();
    meta.threads = threads;
    meta.record_every = 1;
    meta.command = runCommandLine(o.binary, r.scene, start.method, h.seed, h.steps, start.params,
                                  h.scene.params) +
                   (h.steps == 0 ? " --steps 0" : "") + " --out " + o.dir +
                   (o.compress ? " --compress" : "");
    folder.trajectories_csv = recorder.trajectoriesCsv();
    folder.compress = o.compress;
    folder.run = runJson(meta);
    if (r.live_changes > 0) folder.run["live_changes"] = liveChanges(h.changes, first_live);
    folder.metrics = recorder.metricsJson(world, wall_s, unsafe_start);
    writeRunFolder(o.dir, folder);

    const std::string traj = o.compress ? "trajectories.csv.gz" : "trajectories.csv";
    char what[160];
    std::snprintf(what, sizeof what, "%llu steps (%.2f s)",
                  static_cast<unsigned long long>(world.stepCount()), world.time());
    r.message = "exported " + std::string(what) + " to " + o.dir + "/{" + traj +
                ",run.json,metrics.json" + (r.scene_copied ? ",scene.json" : "") + "}";
    if (r.scene_copied) {
      r.message += "; the scene has unsaved edits or no file: run.json names the copy " + r.scene;
      const std::string problem = loaderProblem(folder.scene_json, r.scene);
      if (!problem.empty())
        r.message += " (which the loader refuses, so render and scene-from-run cannot read it: " +
                     problem + ")";
    }
    if (r.live_changes > 0)
      r.message += "; " + std::to_string(r.live_changes) +
                   " method/parameter changes during the run are in run.json's live_changes "
                   "(autorvo run replays the run only up to the first)";
    if (!finite) {
      char t[64];
      std::snprintf(t, sizeof t, "%.3f", world.time());
      r.message = std::string("a state became non-finite at t = ") + t +
                  " s: the run folder holds the run up to there; " + r.message;
      return r;
    }
    r.ok = true;
  } catch (const std::exception& e) {
    r.message = std::string("export failed: ") + e.what();
  }
  return r;
}

}  // namespace arvo::gui
