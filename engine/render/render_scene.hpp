// What the renderer draws, as plain data (no GL): agents' placed CTMAT tuples, goals, trails,
// obstacles, optional overlays and the clock. Built from a World or from trajectory CSV rows;
// both builders take the same inputs (footprint centre + heading per agent), so a re-render from
// a recorded CSV reproduces the frame rendered during the run bit for bit.
#pragma once
#include <array>
#include <cstdint>
#include <map>
#include <deque>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "engine/core/agent_type.hpp"
#include "engine/core/geometry.hpp"
#include "engine/core/world.hpp"

namespace arvo::render {

/// Linear RGBA, each channel in [0, 1].
struct Rgba {
  float r = 0, g = 0, b = 0, a = 1;
};

/// Axis-aligned world rectangle (m).
struct ViewRect {
  Vec2 min{-50, -50};
  Vec2 max{50, 50};
  double width() const { return max.x - min.x; }
  double height() const { return max.y - min.y; }
  bool valid() const { return max.x > min.x && max.y > min.y; }
};

/// World -> image mapping: the view rectangle is fitted (uniform scale, centred) into the image.
/// Image pixel coordinates have their origin at the top-left corner, y pointing down.
struct Camera {
  int width = 1280;                ///< image width (px), > 0
  int height = 720;                ///< image height (px), > 0
  Vec2 centre;                     ///< world point at the image centre (m)
  double pixels_per_metre = 10.0;  ///< uniform scale (px/m), > 0

  /// Fits `view` into a w x h image, leaving `margin_px` on every side.
  static Camera fit(const ViewRect& view, int w, int h, double margin_px = 8.0);
  /// World point (m) -> image pixel (px, y down).
  std::array<double, 2> toPixel(Vec2 p) const {
    return {0.5 * width + (p.x - centre.x) * pixels_per_metre,
            0.5 * height - (p.y - centre.y) * pixels_per_metre};
  }
};

/// Agent type as drawn: name (legend) and fill colour.
struct RenderType {
  std::string name;
  Rgba colour;
};

/// Fill colour of a type: AgentType::color. The built-in assets carry the paper's palette
/// (pedestrian green, bicycle pink, tricycle yellow, car blue), and scenes may override it.
Rgba typeColour(const AgentType& type);

struct RenderAgent {
  AgentId id = -1;
  int type_index = 0;           ///< into RenderScene::types
  Vec2 centre;                  ///< footprint centre (m)
  double heading = 0.0;         ///< rad, 0 = +x
  Vec2 nose;                    ///< end of the heading mark (m): the front of the shape
  std::uint32_t first_tuple = 0;  ///< range into RenderScene::tuples
  std::uint32_t tuple_count = 0;
  bool has_goal = false;        ///< false when unknown or already within goal tolerance
  Vec2 goal;                    ///< m
};

/// A past-position polyline of one agent, oldest point first.
struct RenderTrail {
  int type_index = 0;
  std::uint32_t first_point = 0;  ///< range into RenderScene::trail_points
  std::uint32_t point_count = 0;
};

struct TrailPoint {
  Vec2 p;           ///< m
  float age = 0.f;  ///< in [0, 1]: 0 = now, 1 = the oldest the trail keeps
};

/// Optional overlay primitives (GUI inspector, figures). All coordinates in metres.
struct OverlayDisk {
  Circle circle;
  Rgba colour;
  bool filled = false;  ///< false: a ring of ring_px
  float ring_px = 1.5f; ///< ring width (px), > 0
};
struct OverlayLine {
  Vec2 a, b;
  Rgba colour;
  float width_px = 1.0f;
};
/// A filled convex or simple polygon (fan spaces, free space); triangulated by the renderer.
struct OverlayPolygon {
  std::vector<Vec2> vertices;
  Rgba colour;
};
struct OverlayPoint {
  Vec2 p;
  Rgba colour;
  float radius_px = 2.0f;
};
struct OverlayLabel {
  Vec2 p;               ///< anchor (m): the label's top-left corner
  std::string text;
  Rgba colour;
  float scale = 0.f;    ///< stb_easy_font scale; 0 = one step below the HUD text
};

struct RenderScene {
  double time = 0.0;                  ///< s, shown by the clock
  std::string caption;                ///< top-right text ("" = none), e.g. scene and method
  std::optional<ViewRect> bounds;     ///< scene rectangle, drawn white on the grey background
  std::vector<RenderType> types;
  std::vector<bool> type_present;     ///< same size as types: listed in the legend
  std::vector<RenderAgent> agents;
  std::vector<Tuple> tuples;          ///< all agents' world tuples
  std::vector<Polygon> obstacles;
  std::vector<std::array<Vec2, 3>> obstacle_triangles;
  std::vector<RenderTrail> trails;
  std::vector<TrailPoint> trail_points;
  // Overlays (empty unless requested): drawn under the agents except labels and points.
  std::vector<OverlayPolygon> overlay_polygons;
  std::vector<OverlayDisk> overlay_disks;
  std::vector<OverlayLine> overlay_lines;
  std::vector<OverlayPoint> overlay_points;
  std::vector<OverlayLabel> overlay_labels;
  // Drawn over the agents (tyres, figure arrows): polygons first, then lines.
  std::vector<OverlayPolygon> overlay_polygons_top;
  std::vector<OverlayLine> overlay_lines_top;

  /// Empties the per-frame parts, keeping types, obstacles, bounds and storage.
  void clearFrame();
};

/// Which optional overlays a builder adds.
struct OverlayOptions {
  bool bounding_disks = false;  ///< AgentType::bounding_radius about each footprint centre
  bool neighbour_links = false; ///< lines between agents whose bounding circles are within range
  double link_range = 5.0;      ///< m: gap between bounding circles for a neighbour link
  bool ids = false;             ///< agent id labels
  bool fans = false;            ///< fan spaces (hook: filled by methods' inspectors later)
  bool samples = false;         ///< sampled candidates (hook, as above)

  /// Parses "disks,links,ids,fans,samples" ("" or "none" = nothing). Returns an error message
  /// naming the bad item, or "" on success.
  std::string parse(const std::string& list);
};

/// Past positions of every agent over a sliding time window. Fed with exactly the samples the
/// trajectories CSV holds, so runs and re-renders draw identical trails.
class TrailHistory {
 public:
  explicit TrailHistory(double window_s = 0.0) : window_(window_s) {}
  double window() const { return window_; }
  void add(AgentId id, int type_index, double t, Vec2 p);
  /// Drops samples older than t - window.
  void prune(double t);
  /// Appends one RenderTrail per agent with at least two samples to the scene.
  void appendTo(double t, RenderScene& scene) const;

 private:
  struct Sample {
    double t;
    Vec2 p;
  };
  struct Track {
    int type_index = 0;
    std::deque<Sample> samples;
  };
  double window_;
  std::map<AgentId, Track> tracks_;
};

/// Starts a scene: types (with colours), obstacles (triangulated once) and the scene rectangle.
void beginScene(RenderScene& scene, const std::vector<AgentType>& types,
                const std::vector<Polygon>& obstacles, const std::optional<ViewRect>& bounds);

/// Adds one agent given its footprint centre and heading (the values the CSV records).
void addAgent(RenderScene& scene, const AgentType& type, int type_index, AgentId id,
              Vec2 centre, double heading, const std::optional<Vec2>& goal,
              double goal_tolerance);

/// Adds the overlays that only need the agents already in the scene (disks, links, ids).
void addAgentOverlays(RenderScene& scene, const std::vector<AgentType>& types,
                      const OverlayOptions& overlays);

/// The world's current frame: clears the per-frame parts of `scene` (call beginScene once
/// first) and adds every agent, the trails and the overlays.
void buildFrame(const World& world, const TrailHistory* trails, const OverlayOptions& overlays,
                RenderScene& scene);

/// Where a vehicle type's tyres sit, in its body frame (x forward, y left; m). Layout by type
/// name: "bicycle" two in line, "tricycle" one front and two rear, any other vehicle two axles of
/// two; pedestrians none. Axles: rear at x = 0, front at x = wheelbase. Sizes scale with the
/// wheelbase (length clamp(0.25 L, 0.35, 0.7) m, width clamp(0.3 length, 0.08, 0.22) m).
struct Tyre {
  Vec2 centre;          ///< body frame (m)
  double length = 0.0;  ///< along the wheel's heading (m)
  double width = 0.0;   ///< m
  bool steered = false; ///< front tyres turn with the steering angle
};
std::vector<Tyre> tyreLayout(const AgentType& type);

/// Tyres of an agent given its footprint centre, heading and steering angle (rad), as filled
/// rectangles in overlay_polygons_top (drawn over the body).
void addTyres(RenderScene& scene, const AgentType& type, Vec2 centre, double heading, double steer,
              const Rgba& colour);

/// An arrow from `from` to `to` (m): shaft plus two head strokes of head_m metres at +-28 deg.
/// top = drawn over the agents.
void addArrow(RenderScene& scene, Vec2 from, Vec2 to, const Rgba& colour, float width_px,
              double head_m, bool top = false);

/// A polyline through `points` (m), as round-capped segments of width_px.
void addPolyline(RenderScene& scene, const std::vector<Vec2>& points, const Rgba& colour,
                 float width_px, bool top = false);

/// Index pairs (i < j) of scene agents whose bounding disks (types[].bounding_radius about the
/// footprint centres) overlap: centre distance < r_i + r_j.
std::vector<std::pair<int, int>> overlappingDisks(const RenderScene& scene,
                                                  const std::vector<AgentType>& types);

/// A stable default view: every agent's start position and goal plus the obstacles, padded by
/// the largest bounding radius and 5 % of the extent. Falls back to `fallback` when empty.
ViewRect fitAgentsAndGoals(const World& world, const ViewRect& fallback);

/// Parses "x0,y0,x1,y1" (m). Returns an error message or "" on success.
std::string parseViewRect(const std::string& text, ViewRect& out);
/// Parses "WxH" (px, each in [16, 16384]). Returns an error message or "" on success.
std::string parseImageSize(const std::string& text, int& width, int& height);

}  // namespace arvo::render
