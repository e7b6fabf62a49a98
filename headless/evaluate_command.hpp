// `autorvo evaluate`: a Table-1-style report (Entropy per method, collisions, open-loop ADE/FDE)
// on windows of real tracks, and the pieces `calibrate` and `sweep` reuse. See docs/validation.md.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "engine/eval/entropy.hpp"
#include "engine/eval/open_loop_diagnosis.hpp"
#include "engine/core/params.hpp"
#include "engine/data/tracks.hpp"

namespace CLI {
class App;
}

namespace arvo::cli {

/// A tracks CSV with its sidecar, loaded once for several windows.
struct LoadedTracks {
  std::string path;
  std::vector<TrajectoryRow> rows;
  std::vector<Track> tracks;
  TracksMeta meta;
  bool have_meta = false;
  std::int64_t first_frame = 0, last_frame = 0;
  /// "<dataset> <clip>" from the sidecar, else the file stem.
  std::string scenario() const;
};
/// Throws InputErrors (file, line) for a missing or malformed CSV or sidecar.
LoadedTracks loadTracks(const std::string& path);

struct WindowRef {
  std::int64_t start = 0;  ///< first frame (the CSV's frame column)
  int frames = 50;
};

/// Window SPEC (docs/validation.md):
///   START[:FRAMES][,START[:FRAMES]...]   explicit first frames (FRAMES defaults to default_frames)
///   auto:N[:FRAMES]                      N windows with start frames evenly spaced over the clip
///                                        (first .. last - FRAMES + 1), non-overlapping when the
///                                        clip is long enough
/// Throws InputErrors naming `where` (e.g. "--windows") and the item for a malformed SPEC, a
/// window outside the clip or FRAMES < 2.
std::vector<WindowRef> parseWindowSpec(const std::string& spec, const LoadedTracks& tracks,
                                       int default_frames, const std::string& where);

/// `TRACKS.csv@SPEC` (calibrate's --train/--test, sweep grids): splits at the last '@'.
/// Throws InputErrors naming `where` when there is no '@'.
void splitTracksSpec(const std::string& item, const std::string& where, std::string& tracks,
                     std::string& spec);

/// Metric settings of one evaluation (defaults = the metric's defaults, docs/entropy.md).
struct EvalSettings {
  int ensemble = 100;        ///< m
  int iterations = 15;       ///< EM iteration cap
  EntropyMode mode = EntropyMode::Joint;
  /// Gaspari-Cohn is the metric's default; per-agent keeps P_zz positive definite with the
  /// small ensembles a shared machine affords (docs/validation.md).
  Localisation localisation = Localisation::GaspariCohn;
  int error_dim = 4;         ///< d
  std::uint64_t seed = 1;
  int threads = 0;           ///< 0 = all cores; results do not depend on it
  int goal_after = 100;      ///< frames (paper's goal rule)
  /// s of observed motion before each agent's first frame that sets its preferred speed and
  /// steering (WindowOptions::history_seconds); 0 = the paper (method defaults, steering 0).
  double history_seconds = 2.0;
  /// WindowOptions::goal_carries_on (false: --goal-at-last-seen, the paper's rule)
  bool goal_carries_on = true;
  bool entropy = true;       ///< the EnKS-EM entropy (the expensive part)
  bool open_loop = true;     ///< open-loop mode B: ADE/FDE and H_B
  bool diagnose = false;     ///< label every open-loop error (open_loop_diagnosis.hpp)
  bool collisions = true;    ///< free run of the window scene with the contact check
};

/// One method on one window.
struct MethodScore {
  std::string method;
  bool has_entropy = false;
  double entropy = 0.0;        ///< nats per agent and frame (EvalSettings::mode)
  int em_iterations = 0;
  bool converged = false;
  bool hit_floor = false;
  /// The estimated one-frame error covariance Q (d x d, row-major; d = error_dim: x, y (m) and
  /// vx, vy (m/s)) and each agent's own entropy (nats, AgentEntropy): where a model loses.
  std::vector<double> q;
  std::vector<AgentEntropy> per_agent;
  bool has_open_loop = false;
  double open_loop_entropy = 0.0;  ///< H_B, nats, d = 2
  double ade = 0.0, fde = 0.0;     ///< m
  bool has_collisions = false;
  int collision_pairs = 0;         ///< distinct agent pairs that ever penetrated > collision_depth
  int obstacle_collisions = 0;
  int reached_goal_ever = 0;       ///< scene agents ever within goal tolerance
  int gridlocked = 0;
  int scene_agents = 0;            ///< agents of the free run (present at the window start)
  double seconds = 0.0;            ///< wall time of this method on this window
  std::string error;               ///< why a metric failed ("" = none); the report goes on
  /// evaluate --diagnose: the open-loop error by type, speed, interaction and horizon.
  std::vector<DiagnosisCell> diagnosis;
};

struct WindowResult {
  std::string scenario;   ///< e.g. "dut intersection_07"
  std::string dataset, clip, tracks_path;
  WindowRef window;
  int agents = 0;         ///< agents observed in the window (incl. entering)
  int vehicles = 0;       ///< of them, not pedestrians
  int pedestrians = 0;
  std::string types;      ///< distinct types, e.g. "bicycle, golf_cart, pedestrian"
  int entering = 0;       ///< agents that appear after the first frame
  std::vector<MethodScore> methods;
};

/// Scores `methods` on one window with `params` (every method reads its own keys).
/// Throws InputErrors (tracks file, "--windows START:FRAMES") when the window cannot be cut.
WindowResult evaluateWindow(const LoadedTracks& tracks, const WindowRef& window,
                            const std::vector<std::string>& methods, const ParamSet& params,
                            const EvalSettings& settings);

/// Parameters = table defaults, then --params FILE (if not ""), then --set key=value in order.
/// Throws InputErrors naming the file/pointer or the --set item.
ParamSet resolveParams(const std::string& params_file, const std::vector<std::string>& sets);
/// "gaspari-cohn" | "per-agent" | "none" (CLI11 checks the spelling first).
Localisation parseLocalisation(const std::string& s);
/// Splits "a,b,c" and checks each against the method registry (InputErrors naming `where`).
std::vector<std::string> parseMethodList(const std::string& list, const std::string& where);

/// The report files: Markdown (Table 1 + collisions/ADE/FDE), CSV (one row per window x
/// method) and JSON (everything, with `settings` and `params`).
std::string evaluationMarkdown(const std::vector<WindowResult>& results,
                               const std::vector<std::string>& methods, const EvalSettings& s,
                               const std::string& title);
std::string evaluationCsv(const std::vector<WindowResult>& results);
std::string evaluationJson(const std::vector<WindowResult>& results,
                           const std::vector<std::string>& methods, const EvalSettings& s,
                           const ParamSet& params, const std::string& command_line);

/// The `evaluate` subcommand.
struct EvaluateCommands {
  struct Options {
    std::vector<std::string> tracks;  ///< one or more tracks CSVs; --windows applies to each
    std::string windows = "auto:3";
    std::string methods = "autorvo,cnd,orca";
    std::string out;                  ///< "" = print the Markdown only
    std::string params_file;
    std::vector<std::string> sets;
    int frames = 50;
    int ensemble = 100;
    int iterations = 15;
    std::string mode = "joint";
    std::string localisation = "gaspari-cohn";
    int error_dim = 4;
    std::uint64_t seed = 1;
    int threads = 0;
    int goal_after = 100;
    double history = 2.0;
    bool goal_at_last_seen = false;
    bool no_entropy = false;
    bool diagnose = false;
    bool quiet = false;
    bool progress = false;  ///< the progress line on a terminal even when quiet (sweep rows)
  } opt;
  std::string command_line;
  CLI::App* cmd = nullptr;
  void add(CLI::App& app, const std::string& command_line);
  /// Runs the parsed subcommand; returns -1 when it was not given.
  int dispatch() const;
};

/// `evaluate` with these options (also run by `sweep run`). Returns the exit code.
int evaluateRun(const EvaluateCommands::Options& opt, const std::string& command_line);

}  // namespace arvo::cli
