// Shared pieces of the `autorvo` command-line tool.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/core/scene.hpp"

#include <nlohmann/json_fwd.hpp>

namespace CLI {
class App;
}

namespace arvo::cli {

/// Exit codes of every subcommand.
enum ExitCode : int { kOk = 0, kRuntimeFailure = 1, kUsage = 2, kInvalidInput = 3 };

/// Options shared by commands that load and run a scene.
struct SceneOptions {
  std::string scene_path;
  std::string method;                 ///< "" = the scene's
  std::optional<double> duration;     ///< s
  std::optional<std::int64_t> steps;
  std::optional<std::uint64_t> seed;
  std::vector<std::string> sets;      ///< key=value
  std::string params_file;            ///< "" = none; JSON parameter file applied before --set
  std::string assets_dir;             ///< "" = built-in types
  int threads = 0;                    ///< 0 = all cores
};

/// Rendering options of `run` and `render` (validated in headless/frames.cpp).
struct FrameOptions {
  std::string frames_dir;             ///< "" = no PNG frames
  std::string video;                  ///< "" = no video (needs ffmpeg)
  int frame_every = 1;                ///< render every K-th step
  std::string size = "1280x720";      ///< WxH pixels
  std::string view;                   ///< "" = fit agents and goals, "scene", or x0,y0,x1,y1 (m)
  double trails = 0.0;                ///< s of past positions drawn; 0 = none
  std::string overlay;                ///< comma list: disks,links,ids,fans,samples
  bool enabled() const { return !frames_dir.empty() || !video.empty(); }
};

struct RunOptions {
  SceneOptions scene;
  FrameOptions frames;
  std::string out_dir;                ///< "" = out/<scene stem>-<method>
  int record_every = 1;               ///< write every K-th step to trajectories.csv
  bool write_trajectories = true;     ///< false: no trajectories.csv (the suite's rows, to save disk)
  bool compress = false;              ///< trajectories.csv.gz (zlib) instead of trajectories.csv
  bool quiet = false;
  bool progress = false;              ///< the step line on a terminal even when quiet (sweep/suite rows)
};

/// Loads the scene and applies --method/--seed/--set/--duration. Throws InputErrors (exit 3) or
/// UsageError (exit 2).
Scene loadSceneWithOverrides(const SceneOptions& opt, std::vector<AgentType>& base_types);

/// The scene a run's metadata (`run`, parsed from `run_json` in `run_dir`) names, loaded with the
/// run's assets into `base_types`: as recorded, else relative to the run folder's parents (a
/// relative path is relative to where the run was started). Missing: InputErrors on /scene.
/// Warns on stderr when the file changed since the run (SHA-256).
Scene loadRecordedScene(const nlohmann::json& run, const std::string& run_json,
                        const std::string& run_dir, std::vector<AgentType>& base_types);

/// `autorvo scene-from-run RUN_DIR --at T --out SCENE.json` (headless/scene_from_run_command.cpp).
struct SceneFromRunCommand {
  std::string run_dir;
  double at = 0.0;                    ///< s
  std::string out;
  std::optional<double> duration;     ///< s; default: the rest of the run
  bool quiet = false;
  CLI::App* cmd = nullptr;
  void add(CLI::App& app);
  int dispatch() const;               ///< -1 when not selected
};

/// `autorvo inspect SCENE --at T --agent ID` (headless/inspect_command.cpp).
struct InspectCommand {
  SceneOptions scene;
  double at = 0.0;                    ///< s
  AgentId agent = -1;
  bool candidates = false;            ///< print every candidate
  std::string json_out;               ///< "" = none
  bool quiet = false;
  CLI::App* cmd = nullptr;
  /// add_scene_options: main.cpp's scene options (scene, --method, --seed, --set, ...).
  void add(CLI::App& app, void (*add_scene_options)(CLI::App*, SceneOptions&));
  int dispatch() const;               ///< -1 when not selected
};

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

int runCommand(const RunOptions& opt, const std::string& command_line);
int validateCommand(const SceneOptions& opt);
int listMethodsCommand();
int listParamsCommand(bool json);
int schemaCommand();

/// Adds --frames, --frame-every, --size, --view, --trails, --video, --overlay to a subcommand.
void addFrameOptions(CLI::App* cmd, FrameOptions& o);

/// The rendering subcommands `render`, `bench-render` and `gl-info` (headless/render_command.cpp).
struct RenderCommands {
  struct Render {
    std::string run_dir;
    FrameOptions frames;
    bool quiet = false;
  } render;
  struct Bench {
    std::vector<int> agents{100, 1000};
    int frames = 120;
    std::string size = "1280x720";
    double trails = 2.0;
    std::string out_dir;              ///< "" = a temporary folder, removed afterwards
    bool no_png = false;
  } bench;
  CLI::App* render_cmd = nullptr;
  CLI::App* bench_cmd = nullptr;
  CLI::App* info_cmd = nullptr;
  void add(CLI::App& app);
  /// Runs the parsed subcommand; returns -1 when none of these was given.
  int dispatch() const;
};

/// The dataset subcommands `import` and `scene-from-tracks` (headless/import_command.cpp).
struct ImportCommands {
  struct Import {
    std::string dataset;              ///< sdd, citr, dut
    std::string src;
    std::string out;
    std::string clip;
    double scale = 0.0;               ///< m/px; 0 = from estimated_scales.yaml
    bool raw = false;
    double smooth = 0.2;              ///< s
    bool quiet = false;
  } import;
  struct Window {
    std::string tracks;
    std::string out;
    std::string meta;                 ///< "" = <tracks>.meta.json if present
    std::int64_t start = 0;
    int frames = 50;
    int goal_after = 100;
    double history = 2.0;             ///< s (WindowOptions::history_seconds)
    bool goal_at_last_seen = false;   ///< WindowOptions::goal_carries_on = false
    double margin = 5.0;              ///< m
    double goal_tolerance = 1.0;      ///< m
    double min_scale = 0.5;
    double fps = 0.0;                 ///< 0 = sidecar, else inferred
    bool velocity_from_positions = false;
    double smooth = 0.2;              ///< s
    std::string method = "autorvo";
    std::string name;
    bool quiet = false;
  } window;
  CLI::App* import_cmd = nullptr;
  CLI::App* window_cmd = nullptr;
  void add(CLI::App& app);
  /// Runs the parsed subcommand; returns -1 when none of these was given.
  int dispatch() const;
};

/// `autorvo figures`: the paper's figures from a manifest (headless/figures_command.cpp).
struct FigureCommands {
  struct Options {
    std::string manifest = "figures/manifest.json";
    std::string out = "out/figures";
    std::string only;                 ///< comma list of figure ids; "" = all
    std::string data;                 ///< real-data root; "" = the manifest's data_root
    int threads = 1;
    bool list = false;
    bool quiet = false;
  } opt;
  CLI::App* cmd = nullptr;
  void add(CLI::App& app);
  /// Runs the parsed subcommand; returns -1 when it was not given.
  int dispatch() const;
};

/// Prints every error of an InputErrors to stderr, one per line.
void printInputErrors(const InputErrors& e);

/// The CPU's model name from /proc/cpuinfo ("unknown" elsewhere), for reports of timings.
std::string cpuModel();
/// The 1-, 5- and 15-minute load averages from /proc/loadavg, as one string.
std::string loadAverage();

}  // namespace arvo::cli
