// Real trajectories as tracks: the sidecar an importer writes next to a trajectories CSV, smoothed
// finite differences, type scaling to measured sizes, and cutting a window of tracks into a scene
// (`autorvo scene-from-tracks`). See docs/datasets.md.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/agent_type.hpp"
#include "engine/core/scene.hpp"
#include "engine/data/trajectory_csv.hpp"
#include "engine/core/world.hpp"

namespace arvo {

/// Per-agent facts of an imported track that the trajectories CSV has no column for.
struct TrackAgentInfo {
  AgentId id = -1;
  std::string type;          ///< agent type written in the CSV
  std::string label;         ///< the dataset's own class label, e.g. "Biker", "veh"
  std::string source_id;     ///< the dataset's own track id, e.g. "veh 2"
  double length = 0.0;       ///< body length from the data (m); 0 = use the type default
  double width = 0.0;        ///< body width from the data (m); 0 = use the type default
  std::string size_source;   ///< where length and width come from; "" when they are 0
};

/// The sidecar `<tracks>.meta.json` of an imported tracks CSV.
struct TracksMeta {
  std::string dataset;               ///< "sdd", "citr" or "dut"
  std::string clip;                  ///< e.g. "deathCircle/video2", "intersection_07"
  std::vector<std::string> sources;  ///< files read, as given on the command line
  double fps = 0.0;                  ///< frames per second of the `frame` column, > 0
  std::string transform;             ///< how source coordinates became metres (text)
  std::string citation;
  std::string license;
  std::vector<TrackAgentInfo> agents;  ///< ascending id

  const TrackAgentInfo* find(AgentId id) const;
};

/// `tracks.csv` -> `tracks.meta.json` (any other name: `<name>.meta.json`).
std::string tracksMetaPath(const std::string& csv_path);
std::string tracksMetaToJson(const TracksMeta& meta);
/// Throws InputErrors naming the file and the JSON pointer of each problem.
TracksMeta parseTracksMeta(const std::string& text, const std::string& file);
TracksMeta loadTracksMeta(const std::string& path);

struct TrackSample {
  std::int64_t frame = 0;
  double t = 0.0;        ///< s
  Vec2 position;         ///< footprint centre (m)
  double heading = 0.0;  ///< rad
  double speed = 0.0;    ///< m/s, signed as in the CSV
};

/// One agent's samples, ascending and unique in frame. A frame step above 1 is a gap.
struct Track {
  AgentId id = -1;
  std::string type;
  std::vector<TrackSample> samples;
  /// Index of the sample at `frame`, or -1.
  long indexOf(std::int64_t frame) const;
  /// Last index of the gap-free run of frames that contains sample i.
  std::size_t runEnd(std::size_t i) const;
};

/// Groups CSV rows into tracks, ascending id. Throws InputErrors (file, "agent N") for a repeated
/// (id, frame) or an id that changes type.
std::vector<Track> groupTracks(const std::vector<TrajectoryRow>& rows, const std::string& file);
/// The rows of tracks, ascending (frame, id): the order the simulator writes.
std::vector<TrajectoryRow> tracksToRows(const std::vector<Track>& tracks);

/// Below this speed (m/s) headings from velocities are unreliable (annotation jitter points
/// anywhere): the importers and sceneFromTracks() hold the previous heading instead.
constexpr double kHeadingHoldSpeed = 0.1;

/// Smoothed finite differences: the velocity (m/s) of each sample is the slope of the
/// least-squares line through the positions within +-half_window frames of it, inside its
/// gap-free run (one-sided at the ends of a run; 0 for a run of one sample).
std::vector<Vec2> smoothedVelocities(const Track& track, double fps, int half_window);
/// Sets speed = |v| and heading = direction of v from smoothedVelocities(). Below
/// `hold_below` m/s the heading is unreliable: it keeps the previous sample's heading (samples
/// before the first fast one take that one's heading; a track that never moves gets 0).
void fillHeadingAndSpeed(Track& track, double fps, int half_window, double hold_below);
/// Heading hold of fillHeadingAndSpeed() applied to given per-sample velocities.
void headingsFromVelocities(const std::vector<Vec2>& velocity, double hold_below,
                            std::vector<double>& heading, std::vector<double>& speed);
/// Frames per second from the t column: the median of dframe / dt over consecutive samples.
/// 0 when no track has two samples.
double inferFps(const std::vector<Track>& tracks);

/// `type` stretched to `length` x `width` (m): shape centres, wheelbase and body x extent scale
/// by length / type.length() along x (about the body origin), y by width / type.width; circle
/// radii by the smaller factor so the shape stays inside the length x width box. The bounding
/// radius covers the body box and the shape. Name unchanged.
AgentType scaledType(const AgentType& type, double length, double width);

/// Options of sceneFromTracks(). Frame numbers are those of the tracks CSV.
struct WindowOptions {
  std::int64_t start = 0;        ///< first frame of the window
  int frames = 50;               ///< frames in the window (states start .. start+frames-1), >= 2
  int goal_after = 100;          ///< goal = position goal_after frames after start, unless the agent disappears first; >= 1
  /// An agent that disappears before start + goal_after (it leaves the view, or the clip ends):
  /// true: its goal is its last position carried on to that frame at its mean velocity over
  /// its last kGoalCarrySeconds (a walker leaving the view does not stop at its edge); false:
  /// its last position (the paper's rule). docs/validation.md, "Goals of agents that leave".
  bool goal_carries_on = true;
  double margin = 5.0;           ///< m added around the data extent for the bounds, >= 0
  double goal_tolerance = 1.0;   ///< m, > 0
  double min_scale = 0.5;        ///< smallest shrink factor tried for agents overlapping at the start, in (0, 1]
  double fps = 0.0;              ///< 0 = from the meta, else inferred from t
  /// Recompute heading and speed with smoothed finite differences instead of the CSV columns.
  bool velocity_from_positions = false;
  double smooth_seconds = 0.2;   ///< half window of those differences (s)
  /// s of each agent's observed motion up to its first frame (never after it) that sets its
  /// state beyond pose and speed: preferred speed = mean observed speed (when >= 0.2 m/s) and,
  /// for vehicles, steering from the yaw rate of the last 0.4 s. 0 = the paper: preferred speed
  /// left to the method's rule (v_max / 2 for AutoRVO), steering 0. docs/validation.md.
  double history_seconds = 2.0;
  std::string method = "autorvo";
  std::string name;              ///< scene name; "" = "<clip or tracks>-f<start>"
};

/// State from an agent's observed positions up to sample i, never after it
/// (WindowOptions::history_seconds).
struct MotionHistory {
  /// m/s: path length / time over the last `seconds`; 0 (the method's default) below 0.2 m/s.
  double preferred_speed = 0.0;
  /// rad, vehicles: atan(L yaw_rate / v), the yaw rate from the direction of travel in the last
  /// 0.2 s against the 0.2 s before; |steer| <= phi_max; 0 below 1 m/s or without those samples.
  double steer = 0.0;
};
constexpr double kGoalCarrySeconds = 0.5;    ///< s of travel whose mean velocity carries a goal on
/// The goal of an agent last seen at `last` (m) at `t_last` (s), `gap` s before the goal frame:
/// `last` + mean velocity between (`t_before`, `before`) and it, times `gap`; `last` when the
/// two times agree.
Vec2 carriedGoal(Vec2 before, double t_before, Vec2 last, double t_last, double gap);
constexpr double kHistoryMovingSpeed = 0.2;  ///< m/s: slower on average counts as standing
constexpr double kSteerYawSeconds = 0.4;     ///< s of travel that gives the yaw rate
constexpr double kSteerMinSpeed = 1.0;       ///< m/s: slower vehicles keep steering 0 (heading noise)
MotionHistory motionHistory(const Track& t, std::size_t i, double seconds, double fps,
                            const AgentType& type);

/// One agent of a window (in the scene, entering later, or dropped).
struct WindowAgent {
  AgentDef def;                  ///< id, base type, pose and speed at first_frame, goal
  std::int64_t first_frame = 0;  ///< window start, or the frame an entering agent appears
  std::int64_t goal_frame = 0;   ///< the frame whose position is the goal
  bool goal_at_disappearance = false;  ///< true: the agent leaves before start + goal_after
  bool goal_carried_on = false;        ///< its goal is carried on (WindowOptions::goal_carries_on)
  double length = 0.0;           ///< effective body length (m), after size data and shrinking
  double width = 0.0;            ///< effective width (m)
  double scale = 1.0;            ///< shrink factor applied to resolve a start overlap
  bool sized_from_data = false;  ///< length and width come from the tracks meta
  double data_speed = 0.0;       ///< speed in the data before clamping to [0, v_max] (m/s)
  bool speed_clamped = false;
  std::string note;              ///< why it was dropped, or ""
};

struct SceneWindow {
  Scene scene;                       ///< validated by parseScene
  double fps = 0.0;
  std::int64_t last_frame = 0;       ///< start + frames - 1
  std::vector<WindowAgent> agents;   ///< in the scene, ascending id
  std::vector<WindowAgent> entering; ///< appear after the first frame; not in the scene
  std::vector<WindowAgent> dropped;  ///< present at the start but removed (unresolvable overlap)
  int shrunk = 0;                    ///< scene agents with scale < 1
  int clamped = 0;                   ///< scene agents whose speed was clamped
};

/// Cuts the window [start, start+frames-1] out of the tracks: agents present at `start` become
/// scene agents, with pose and speed of that frame and the goal of the paper's rule. Agents
/// overlapping at the start are resolved in order of decreasing size: the later one shrinks
/// (down to min_scale), else it is dropped. Throws std::invalid_argument for a window outside the
/// data or bad options, InputErrors for unknown types. `tracks_file` names the source in errors.
SceneWindow sceneFromTracks(const std::vector<Track>& tracks, const TracksMeta* meta,
                            const WindowOptions& options, const std::vector<AgentType>& base_types,
                            const std::string& tracks_file);

/// Where to find the real data of a window, for evaluation.
struct WindowSource {
  std::string tracks_path;       ///< as given
  std::string tracks_sha256;
  std::string meta_path;         ///< "" when there was none
  std::string scene_path;
};
/// The window sidecar JSON (`<scene>.window.json`): source, frames, frame <-> step mapping, and
/// every agent with its goal rule, size and clamping, plus the entering and dropped agents.
std::string windowSidecarJson(const SceneWindow& window, const TracksMeta* meta,
                              const WindowOptions& options, const WindowSource& source);
/// `scene.json` -> `scene.window.json`.
std::string windowSidecarPath(const std::string& scene_path);

}  // namespace arvo
