// Independent contact sanity check with Box2D 2.4.1: agents' tuples against each other and against
// static polygon obstacles, run after every step. It cross-checks the exact CTMAT geometry
// (engine/core/geometry.hpp) with a second, unrelated implementation (GJK on vertex clouds).
#pragma once
#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "engine/core/geometry.hpp"

namespace arvo {

/// One agent pair that penetrates by more than the check's threshold.
struct PairContact {
  int a = -1;                 ///< index into the checked shapes array, a < b
  int b = -1;
  std::int64_t id_a = -1;     ///< agent ids when check() was given ids, else -1
  std::int64_t id_b = -1;
  double separation = 0.0;    ///< Box2D estimate (m): min over tuple pairs; negative = penetration
  double depth = 0.0;         ///< exact CTMAT depth (m, >= 0): shapePenetrationDepth
  /// Some tuple pair's cores overlap: `separation` is then only the bound -(rA + rB) and the true
  /// depth is at least that large.
  bool deep = false;
};

/// One agent-obstacle pair that penetrates by more than the check's threshold.
struct ObstacleContact {
  int agent = -1;             ///< index into the checked shapes array
  int obstacle = -1;          ///< index into the obstacles the checker was built from
  std::int64_t agent_id = -1; ///< agent id when check() was given ids, else -1
  double separation = 0.0;    ///< Box2D estimate (m), min over the obstacle's triangles
  double depth = 0.0;         ///< exact depth (m, >= 0): max(0, -shapePolygonSignedDistance)
  bool deep = false;          ///< an agent core overlaps a triangle: separation is a bound
  bool inside = false;        ///< the whole agent lies inside the obstacle (exact test)
};

/// Result of one check (indices refer to the shapes passed to check()).
struct ContactReport {
  std::vector<PairContact> agent_pairs;      ///< ascending (a, b)
  std::vector<ObstacleContact> obstacle_hits;///< ascending (agent, obstacle)
  /// Smallest signed agent-agent separation (m) among the pairs the broad phase saw (tuple AABBs
  /// within the margin): Box2D's gap when apart, minus the depth when overlapping (deep overlaps
  /// use the exact CTMAT depth, Box2D only bounds them). +infinity when no pair was seen.
  double min_separation = std::numeric_limits<double>::infinity();
  int min_separation_a = -1;  ///< the pair attaining min_separation (-1 if none)
  int min_separation_b = -1;
  /// Same for agent-obstacle pairs (Box2D value, deep overlaps use the exact depth).
  double min_obstacle_separation = std::numeric_limits<double>::infinity();
  int candidate_pairs = 0;    ///< agent pairs the broad phase saw
  void clear();
};

/// Box2D-backed checker. Obstacles live in a b2World as static bodies (non-convex polygons are
/// ear-clipped into triangles); agents' tuples live in a b2DynamicTree whose proxies are created
/// once and moved every check. Narrow phase: b2Distance on vertex clouds, useRadii = false.
/// Not thread-safe (it owns mutable Box2D state); one checker per world.
class ContactChecker {
 public:
  /// margin: AABB fattening (m, >= 0) of the broad phase; pairs farther apart are not seen.
  explicit ContactChecker(const std::vector<Polygon>& obstacles, double margin = 2.0);
  ~ContactChecker();
  ContactChecker(const ContactChecker&) = delete;
  ContactChecker& operator=(const ContactChecker&) = delete;

  /// Replaces the static obstacles (rebuilds the b2World).
  void setObstacles(const std::vector<Polygon>& obstacles);

  /// Checks all agents against each other and the obstacles. Only pairs whose Box2D separation is
  /// below -threshold (m) are listed; ids (same order as shapes) may be null.
  void check(const std::vector<PlacedShape>& shapes, ContactReport& out,
             const std::vector<std::int64_t>* ids = nullptr, double threshold = 0.0);
  ContactReport check(const std::vector<PlacedShape>& shapes,
                      const std::vector<std::int64_t>* ids = nullptr, double threshold = 0.0);

  /// Box2D separation of two shapes, all tuple pairs, no broad phase (tests, diagnostics).
  static double pairSeparation(const PlacedShape& a, const PlacedShape& b, bool* deep = nullptr);
  /// Box2D separation of a shape and one obstacle, all of its triangles, no broad phase.
  double obstacleSeparation(const PlacedShape& a, int obstacle, bool* deep = nullptr) const;

  int obstacleCount() const;
  /// Triangles the obstacles were split into (degenerate slivers are dropped).
  int triangleCount() const;
  double margin() const { return margin_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  double margin_;
};

/// Ear-clipping triangulation of a simple polygon of either winding. Returns vertex index
/// triples, each counter-clockwise; collinear vertices produce no triangle.
std::vector<std::array<int, 3>> triangulatePolygon(const Polygon& poly);

}  // namespace arvo
