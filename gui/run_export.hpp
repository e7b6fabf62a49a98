// File > Export run: the run the editor simulated, written as the run folder `autorvo run` writes
// (trajectories.csv or trajectories.csv.gz, run.json, metrics.json; engine/data/run_folder.hpp),
// so `autorvo render`, `autorvo scene-from-run` and every trajectory reader take it. The run is
// replayed from step 0 with its method and parameter changes (RunReplay: the same states the
// editor showed) through autorvo run's own per-step recording (engine/eval/run_recorder.hpp), so
// metrics.json is what `autorvo run SCENE --steps N` computes. Plain C++ (no GL, GLFW or ImGui);
// safe on a worker thread (it works on a RunHistory copy).
#pragma once
#include <cstdint>
#include <functional>
#include <string>

#include "gui/simulation.hpp"

namespace arvo::gui {

struct RunExportOptions {
  std::string dir;                 ///< the run folder (created with its parents)
  /// The scene's file as the editor knows it now ("" = history.scene.path): a scene saved after
  /// the run started has its file only here. Named in run.json only if it holds exactly the
  /// simulated scene.
  std::string scene_file;
  bool compress = false;           ///< trajectories.csv.gz (gzip) instead of trajectories.csv
  std::string binary = "autorvo";  ///< the program named in run.json's command line
  int threads = 0;                 ///< decide-phase threads of the replay; 0: all cores
};

struct RunExportResult {
  bool ok = false;                 ///< every file written and the run complete
  bool cancelled = false;          ///< the progress callback said stop: nothing written
  std::string message;             ///< what was written where, or what went wrong
  std::string scene;               ///< the scene file run.json names
  bool scene_copied = false;       ///< DIR/scene.json written: the scene had no file of its own
  std::uint64_t steps = 0;         ///< steps exported
  std::size_t live_changes = 0;    ///< method/parameter changes after step 0 (run.json "live_changes")
};

/// Called every few steps with (steps done, steps in all); return false to cancel.
using RunExportProgress = std::function<bool(std::uint64_t, std::uint64_t)>;

/// out/<stem>-<method>, as `autorvo run` picks without --out: the stem of the scene's file, else
/// its name, else "untitled".
std::string defaultExportDir(const Scene& scene, const std::string& method);

/// Writes the run of `history` (steps 0..history.steps) into options.dir. run.json names the
/// scene's file (options.scene_file) when that file holds exactly the simulated scene; otherwise
/// (unsaved or edited since) the scene goes to DIR/scene.json and run.json names that. Its method
/// and params are those of step 0; changes made while the run went on are listed under
/// "live_changes" (autorvo run cannot replay them). Never throws: a folder that cannot be
/// created or a file that cannot be written gives ok = false and the message; no file is ever
/// half-written (each is written atomically), and nothing at all when the folder cannot be made
/// or the export is cancelled (folders it created are removed again).
RunExportResult exportRun(const RunHistory& history, const RunExportOptions& options,
                          const RunExportProgress& progress = {});

}  // namespace arvo::gui
