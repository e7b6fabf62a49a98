// The run folder: what `autorvo run` writes and the editor's File > Export run writes the same way
// (trajectories.csv or trajectories.csv.gz, run.json, metrics.json), read back by
// `autorvo render`, `autorvo scene-from-run`, `autorvo sweep collect` and the trajectory reader.
// One writer, so the two front ends cannot drift apart. The metrics come in as JSON: they are
// engine/eval's (MetricsRecorder, RunRecorder), a layer above this one.
#pragma once
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "engine/core/params.hpp"

namespace arvo {

/// What run.json records about a run.
struct RunMetadata {
  std::string scene;          ///< the scene file as given (relative to where the run started)
  std::string scene_sha256;   ///< SHA-256 of that file's bytes
  std::string scene_name;
  std::uint64_t seed = 1;
  std::string method;
  ParamSet params;            ///< every parameter as the run used it
  double dt = 0.0;            ///< s
  double control_interval = 0.0;  ///< s
  std::uint64_t steps = 0;    ///< steps simulated
  double duration = 0.0;      ///< simulated time (s)
  int threads = 1;            ///< decide-phase threads (results do not depend on it)
  int record_every = 1;       ///< every K-th step in the trajectories
  std::string command;        ///< the command line
  std::string assets = "built-in";  ///< agent types: "built-in" or the --assets folder
};

/// Every entry of the parameter table with its value in `params`, by name (run.json's "params").
nlohmann::json resolvedParamsJson(const ParamSet& params);

/// run.json's object: the metadata plus "version" (git describe of the build) and "build_type".
nlohmann::json runJson(const RunMetadata& meta);

/// The files of one run folder.
struct RunFolder {
  bool write_trajectories = true;  ///< false: no trajectories file at all (the suite's rows)
  std::string trajectories_csv;    ///< the whole CSV, header and rows (engine/data/trajectory_csv.hpp)
  bool compress = false;           ///< trajectories.csv.gz (gzip) instead of trajectories.csv
  nlohmann::json run;              ///< run.json (runJson)
  nlohmann::json metrics;          ///< metrics.json
  /// Non-empty: written first, as DIR/scene.json (a scene the run names there, e.g. the editor's
  /// export of a scene with unsaved edits).
  std::string scene_json;
};

/// Creates `dir` (and its parents) and writes DIR/{scene.json,} trajectories.csv or
/// trajectories.csv.gz, run.json, metrics.json in that order, each atomically (writeFileAtomic:
/// a temporary file + rename, so every file there is complete; metrics.json last). The other form
/// of the trajectories left by an earlier run is removed: readers take the plain file when both
/// exist. Throws std::runtime_error naming the folder or file that cannot be written.
void writeRunFolder(const std::string& dir, const RunFolder& folder);

}  // namespace arvo
