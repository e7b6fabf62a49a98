#pragma once
// Visibility roadmap around the static obstacles (beyond the paper). AutoRVO is local: an agent
// whose goal lies behind a wall steers straight into it and stays there (the bottleneck scene:
// walkers and cars pressed against the wall beside the gap). A shortest path over the obstacles'
// corners, offset by a clearance, gives the next waypoint to steer for instead.
#include <cstddef>
#include <vector>

#include "engine/core/geometry.hpp"
#include "engine/core/vec2.hpp"

namespace arvo {

/// Where to head next on the way to a goal.
struct Waypoint {
  Vec2 point;              ///< the goal itself when it is in sight, else a roadmap corner (m)
  double remaining = 0.0;  ///< path length from `point` on to the goal (m); 0 when point = goal
  bool direct = true;      ///< the goal is in sight
};

/// The point at arc length `distance` (m) along a polyline (its last point when it is shorter).
Vec2 pointAlong(const std::vector<Vec2>& path, double distance);

class Roadmap {
 public:
  Roadmap() = default;
  /// Corners of every obstacle, offset outwards by `clearance` (m, > 0) along the miter of its
  /// two edges (at most 3 x clearance away); reflex corners are skipped. Corner-to-corner
  /// visibility is precomputed.
  Roadmap(const std::vector<Polygon>& obstacles, double clearance);

  /// Next waypoint from `from` to `goal`. A sight line must pass at least the clearance from
  /// every obstacle, relaxed near its ends to the room the point has (an agent pressed against
  /// a wall can still leave it). Unreachable or no obstacles: the goal, direct.
  Waypoint next(Vec2 from, Vec2 goal) const;
  /// The whole shortest path under the same rules: `from`, the corners, `goal`. Empty when the
  /// corners do not connect them (the goal is unreachable with this clearance).
  std::vector<Vec2> route(Vec2 from, Vec2 goal) const;

  double clearance() const { return clearance_; }
  std::size_t nodeCount() const { return nodes_.size(); }
  const std::vector<Vec2>& nodes() const { return nodes_; }

 private:
  double pointClearance(Vec2 x) const;
  bool outsideAll(Vec2 x) const;  ///< in no obstacle (pointInPolygon false for each)
  /// a_outside / b_outside: the point is known to lie outside every obstacle (no inside test).
  bool visible(Vec2 a, Vec2 b, double need, bool a_outside, bool b_outside) const;
  /// Dijkstra from `from` over the corners to `goal` (index nodes_.size()): fills the path
  /// lengths, the first corner and the predecessor of each node; false when the goal is in sight.
  bool search(Vec2 from, Vec2 goal, std::vector<double>& dist, std::vector<int>& first,
              std::vector<int>& prev) const;

  struct Box {
    Vec2 lo, hi;
  };
  std::vector<Polygon> obstacles_;
  std::vector<Box> boxes_;  // per obstacle, for a quick reject
  double clearance_ = 0.0;
  std::vector<Vec2> nodes_;
  std::vector<char> node_outside_;  // outsideAll(node), so sight lines skip the inside tests
  std::vector<double> edge_;  // nodes_.size()^2 path lengths, < 0 where not visible
};

}  // namespace arvo
