// `autorvo import sdd|citr|dut SRC --out tracks.csv` and
// `autorvo scene-from-tracks tracks.csv --start F --frames 50 --goal-after 100 --out scene.json`.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <stdexcept>

#include "engine/data/import.hpp"
#include "engine/core/io.hpp"
#include "engine/data/tracks.hpp"
#include "headless/cli.hpp"

namespace arvo::cli {

namespace {

std::string typeCounts(const std::map<std::string, int>& counts) {
  std::string out;
  for (const auto& [type, n] : counts) out += (out.empty() ? "" : ", ") + std::to_string(n) + " " + type;
  return out.empty() ? "none" : out;
}

int importRun(const ImportCommands::Import& o) {
  ImportOptions opt;
  opt.clip = o.clip;
  opt.scale = o.scale;
  opt.raw = o.raw;
  opt.smooth_seconds = o.smooth;
  ImportedTracks tracks;
  try {
    tracks = importDataset(o.dataset, o.src, opt);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  if (tracks.tracks.empty()) {
    InputError err;
    err.file = o.src;
    err.message = "no tracks found";
    throw InputErrors({err});
  }
  writeImportedTracks(tracks, o.out);
  if (!o.quiet) {
    std::map<std::string, int> counts;
    std::int64_t first = tracks.tracks.front().samples.front().frame, last = first;
    std::size_t rows = 0;
    for (const Track& t : tracks.tracks) {
      ++counts[t.type];
      rows += t.samples.size();
      first = std::min(first, t.samples.front().frame);
      last = std::max(last, t.samples.back().frame);
    }
    std::printf("imported %s %s: %zu agents (%s), frames %lld..%lld at %.4g fps, %zu rows\n",
                tracks.meta.dataset.c_str(), tracks.meta.clip.c_str(), tracks.tracks.size(),
                typeCounts(counts).c_str(), static_cast<long long>(first),
                static_cast<long long>(last), tracks.meta.fps, rows);
    for (const std::string& note : tracks.notes) std::printf("note: %s\n", note.c_str());
    std::printf("wrote %s and %s\n", o.out.c_str(), tracksMetaPath(o.out).c_str());
  }
  return kOk;
}

int windowRun(const ImportCommands::Window& o) {
  if (!MethodRegistry::instance().find(o.method)) {
    std::string known;
    for (const auto& e : MethodRegistry::instance().all()) known += (known.empty() ? "" : ", ") + e.name;
    throw UsageError("unknown method '" + o.method + "' (registered: " + known + ")");
  }
  const std::vector<TrajectoryRow> rows = loadTrajectoryCsv(o.tracks);
  const std::vector<Track> tracks = groupTracks(rows, o.tracks);
  TracksMeta meta;
  std::string meta_path = o.meta;
  bool have_meta = false;
  if (meta_path.empty()) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(tracksMetaPath(o.tracks), ec)) meta_path = tracksMetaPath(o.tracks);
  }
  if (!meta_path.empty()) {
    meta = loadTracksMeta(meta_path);
    have_meta = true;
  }
  WindowOptions w;
  w.start = o.start;
  w.frames = o.frames;
  w.goal_after = o.goal_after;
  w.history_seconds = o.history;
  w.goal_carries_on = !o.goal_at_last_seen;
  w.margin = o.margin;
  w.goal_tolerance = o.goal_tolerance;
  w.min_scale = o.min_scale;
  w.fps = o.fps;
  w.velocity_from_positions = o.velocity_from_positions;
  w.smooth_seconds = o.smooth;
  w.method = o.method;
  w.name = o.name;
  SceneWindow window;
  try {
    window = sceneFromTracks(tracks, have_meta ? &meta : nullptr, w, builtinTypes(), o.tracks);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  WindowSource source;
  source.tracks_path = o.tracks;
  source.tracks_sha256 = sha256Hex(readFile(o.tracks));
  source.meta_path = have_meta ? meta_path : "";
  source.scene_path = o.out;
  writeFileAtomic(o.out, sceneToJson(window.scene));
  const std::string sidecar = windowSidecarPath(o.out);
  writeFileAtomic(sidecar, windowSidecarJson(window, have_meta ? &meta : nullptr, w, source));
  if (!o.quiet) {
    std::map<std::string, int> counts;
    for (const WindowAgent& a : window.agents) ++counts[a.def.type];
    std::printf("window frames %lld..%lld (%d frames, %.6g s at %.4g fps): %zu agents (%s)\n",
                static_cast<long long>(w.start), static_cast<long long>(window.last_frame),
                w.frames, window.scene.duration, window.fps, window.agents.size(),
                typeCounts(counts).c_str());
    std::printf("entering later (listed, not in the scene): %zu; dropped at start overlaps: %zu; "
                "shrunk to resolve overlaps: %d; speed clamped to [0, v_max]: %d\n",
                window.entering.size(), window.dropped.size(), window.shrunk, window.clamped);
    std::printf("wrote %s and %s\n", o.out.c_str(), sidecar.c_str());
  }
  return kOk;
}

}  // namespace

void ImportCommands::add(CLI::App& app) {
  import_cmd = app.add_subcommand(
      "import", "convert a drone dataset (sdd, citr, dut) into a trajectories CSV + .meta.json");
  import_cmd->add_option("dataset", import.dataset, "sdd, citr or dut")
      ->required()
      ->check(CLI::IsMember({"sdd", "citr", "dut"}));
  import_cmd->add_option("src", import.src,
                         "sdd: a video folder (.../deathCircle/video2) or its annotations.txt; "
                         "citr/dut: the dataset folder with --clip, or one of a clip's files")
      ->required();
  import_cmd->add_option("--out", import.out, "output trajectories CSV (the sidecar goes next to it)")
      ->required();
  import_cmd->add_option("--clip", import.clip,
                         "citr/dut: clip name, e.g. front_interaction_01 or intersection_07");
  import_cmd->add_option("--scale", import.scale,
                         "sdd: metres per pixel (default: from estimated_scales.yaml)")
      ->check(CLI::PositiveNumber);
  import_cmd->add_flag("--raw", import.raw, "dut: import the raw pixel tracks instead of the filtered metres");
  import_cmd->add_option("--smooth", import.smooth,
                         "half window of the smoothed finite differences (s)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  import_cmd->add_flag("--quiet,-q", import.quiet, "print nothing but errors");

  window_cmd = app.add_subcommand(
      "scene-from-tracks",
      "cut a window of real tracks into a scene (+ .window.json with the real-data reference)");
  window_cmd->add_option("tracks", window.tracks, "trajectories CSV (e.g. from `autorvo import`)")->required();
  window_cmd->add_option("--start", window.start, "first frame of the window (the CSV's frame column)")
      ->required();
  window_cmd->add_option("--frames", window.frames, "frames in the window")
      ->capture_default_str()
      ->check(CLI::Range(2, 1000000));
  window_cmd->add_option("--goal-after", window.goal_after,
                         "goal = position this many frames after the start, or where the agent disappears first (carried on, see --goal-at-last-seen)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  window_cmd->add_option("--history", window.history,
                         "s of each agent's observed motion before its first frame (never after) that "
                         "sets its preferred speed and steering; 0 = the paper (method defaults)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 60.0));
  window_cmd->add_flag("--goal-at-last-seen", window.goal_at_last_seen,
                       "an agent that disappears before --goal-after frames gets its last position "
                       "as its goal (the paper's rule; default: carried on at its last 0.5 s velocity)");
  window_cmd->add_option("--out", window.out, "output scene JSON")->required();
  window_cmd->add_option("--meta", window.meta, "tracks sidecar (default: <tracks>.meta.json if present)");
  window_cmd->add_option("--margin", window.margin, "bounds margin around the data extent (m)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  window_cmd->add_option("--goal-tolerance", window.goal_tolerance, "goal tolerance (m)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  window_cmd->add_option("--min-scale", window.min_scale,
                         "smallest shrink factor for agents overlapping at the start (else dropped)")
      ->capture_default_str()
      ->check(CLI::Range(0.01, 1.0));
  window_cmd->add_option("--fps", window.fps, "frame rate (default: the sidecar's, else from t)")
      ->check(CLI::PositiveNumber);
  window_cmd->add_flag("--velocity-from-positions", window.velocity_from_positions,
                       "initial heading and speed from smoothed finite differences, not the CSV columns");
  window_cmd->add_option("--smooth", window.smooth, "half window of those differences (s)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  window_cmd->add_option("--method", window.method, "navigation method written into the scene")
      ->capture_default_str();
  window_cmd->add_option("--name", window.name, "scene name (default: <dataset>-<clip>-f<start>)");
  window_cmd->add_flag("--quiet,-q", window.quiet, "print nothing but errors");
}

int ImportCommands::dispatch() const {
  if (import_cmd && *import_cmd) return importRun(import);
  if (window_cmd && *window_cmd) return windowRun(window);
  return -1;
}

}  // namespace arvo::cli
