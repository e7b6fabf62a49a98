// ORCA with bounding disks (van den Berg et al. 2011; RVO2 semantics, spec 3.1-3.3).
// The core is a set of free functions over plain disks so tests can run it without a World;
// the "orca" Method wraps it: one disk per agent about the footprint centre.
#pragma once
#include <cstddef>
#include <memory>
#include <vector>

#include "engine/core/params.hpp"
#include "engine/core/world.hpp"

namespace arvo {

/// A directed line in velocity space. The permitted half-plane lies on its left:
/// cross(direction, v - point) >= 0.
struct OrcaLine {
  Vec2 point;      ///< m/s
  Vec2 direction;  ///< unit vector
};

/// A disk agent as ORCA sees it.
struct OrcaDisk {
  Vec2 position;        ///< centre (m)
  Vec2 velocity;        ///< current velocity (m/s)
  double radius = 0.0;  ///< m, >= 0
};

/// One vertex of a static obstacle, RVO2-style: obstacles are closed chains of vertices in
/// counter-clockwise order (the obstacle lies to the left of each edge). Edge k runs from
/// vertex k to vertex `next`.
struct OrcaObstacleVertex {
  Vec2 point;          ///< m
  Vec2 unit_dir;       ///< unit direction of the edge from this vertex to `next`
  bool convex = true;  ///< the chain turns left (or goes straight) at this vertex
  int next = -1;       ///< index of the next vertex in the same flat array
  int prev = -1;       ///< index of the previous vertex
};

/// Appends the polygon's vertices to `out` as one closed chain, re-ordered counter-clockwise
/// (polygons may come in either winding). Two-vertex polygons become a two-sided segment;
/// polygons with fewer than two vertices are skipped. Returns the index of its first vertex
/// (or -1 if skipped).
int appendObstacle(const Polygon& poly, std::vector<OrcaObstacleVertex>& out);

/// The ORCA half-plane of `self` induced by `other` (spec 3.1): takes half the responsibility
/// (point = v_A + u/2). time_horizon tau (s) > 0; time_step (s) > 0 replaces tau when the disks
/// already overlap.
OrcaLine orcaAgentLine(const OrcaDisk& self, const OrcaDisk& other, double time_horizon,
                       double time_step);

/// The RVO2 velocity-obstacle half-planes for static obstacle edges. `edges` lists the first
/// vertices of candidate edges, in the order they should be considered (nearest first);
/// lines are appended to `lines`. An edge whose VO is already covered by an earlier obstacle
/// line, or that is seen from the obstacle side, adds nothing. Returns the number of lines added.
std::size_t orcaObstacleLines(const OrcaDisk& self, const std::vector<OrcaObstacleVertex>& vertices,
                              const int* edges, std::size_t edge_count,
                              double obstacle_time_horizon, std::vector<OrcaLine>& lines);

/// Candidate obstacle edges near a disk, RVO2's rule: the agent sees the edge's outer side and
/// its distance to the segment is below `range`. Appends the edge start indices of the vertices
/// [first, first + count) to `edges`, nearest first, ties by index.
void collectObstacleEdges(Vec2 position, double range,
                          const std::vector<OrcaObstacleVertex>& vertices, int first, int count,
                          std::vector<int>& edges);

/// 1-D LP along line `line_no` against lines [0, line_no) inside the speed disk (spec 3.2 LP1).
/// direction_opt: opt is a unit direction and the extreme point along it is sought.
bool linearProgram1(const std::vector<OrcaLine>& lines, std::size_t line_no, double max_speed,
                    Vec2 opt, bool direction_opt, Vec2& result);
/// Incremental 2-D LP (spec 3.2 LP2). Returns lines.size() on success, otherwise the index of
/// the line where it failed; `result` then holds the best point for the lines before it.
std::size_t linearProgram2(const std::vector<OrcaLine>& lines, double max_speed, Vec2 opt,
                           bool direction_opt, Vec2& result);
/// Fallback (spec 3.2 LP3): minimises the largest violation of the agent lines
/// [obstacle_lines, end) while obstacle lines [0, obstacle_lines) stay hard. `scratch` holds the
/// projected lines (reused to avoid allocation).
void linearProgram3(const std::vector<OrcaLine>& lines, std::size_t obstacle_lines,
                    std::size_t begin_line, double max_speed, Vec2& result,
                    std::vector<OrcaLine>& scratch);

/// Reusable buffers for orcaVelocity.
struct OrcaScratch {
  std::vector<OrcaLine> lines;
  std::vector<OrcaLine> projected;
};

/// Everything ORCA needs for one agent besides its neighbours.
struct OrcaSettings {
  double time_horizon = 2.0;           ///< tau for agent pairs (s), > 0
  double obstacle_time_horizon = 1.0;  ///< tau for obstacles (s), > 0
  double time_step = 0.1;              ///< time the velocity is held (s), > 0
  double max_speed = 2.0;              ///< radius of the speed disk (m/s), >= 0
};

/// ORCA's new velocity for `self`: obstacle lines first (RVO2 order), then one line per agent
/// neighbour, then LP2 towards `preferred_velocity`, falling back to LP3.
Vec2 orcaVelocity(const OrcaDisk& self, Vec2 preferred_velocity, const OrcaSettings& settings,
                  const OrcaDisk* neighbours, std::size_t neighbour_count,
                  const std::vector<OrcaObstacleVertex>& obstacle_vertices, const int* edges,
                  std::size_t edge_count, OrcaScratch& scratch);

/// Preferred velocity towards the goal at `speed` (m/s), slowing down linearly over the last
/// `slowdown_distance` metres so it is zero at the goal (shared by ORCA and CND).
Vec2 preferredVelocityToGoal(Vec2 position, Vec2 goal, double speed, double slowdown_distance);
/// The same for `to_goal` = goal - position whose length `dist` (m) the caller has.
Vec2 preferredVelocityAlong(Vec2 to_goal, double dist, double speed, double slowdown_distance);

/// Parameter table entries "orca.*".
std::vector<ParamSpec> orcaParamSpecs();
/// The "orca" method: holonomic velocities from ORCA over bounding disks.
std::unique_ptr<Method> makeOrca();

}  // namespace arvo
