// Internals of the scene generator shared by engine/data/scene_generator.cpp (request checks,
// placement, validation, output) and engine/data/scene_generator_families.cpp (the layouts).
// Not a public API: tests use engine/data/scene_generator.hpp.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/roadmap.hpp"
#include "engine/data/scene_generator.hpp"

namespace arvo::gen {

/// splitmix64 with raw-bit mappings, so scenes are the same with any standard library.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : s_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (s_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  /// [0, 1) with 53 random bits.
  double unit() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * unit(); }
  /// 0 .. n-1 (n >= 1); the modulo bias is below 2^-40 for the small n used here.
  int below(int n) { return static_cast<int>(next() % static_cast<std::uint64_t>(n)); }
  bool chance(double p) { return unit() < p; }
  /// Standard normal (Box-Muller, one value per call).
  double normal();
  template <class T>
  void shuffle(std::vector<T>& v) {
    for (std::size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[static_cast<std::size_t>(below(static_cast<int>(i)))]);
  }

 private:
  std::uint64_t s_;
};

/// An oriented rectangle of points o + u d + perp(u) l, d in [d_lo, d_hi], l in [l_lo, l_hi]
/// (u a unit vector; perp(u) is u turned left).
struct Region {
  Vec2 o, u{1, 0};
  double d_lo = 0, d_hi = 0, l_lo = 0, l_hi = 0;
  Vec2 at(double d, double l) const { return o + u * d + perp(u) * l; }
};

/// The road users' classes a flow admits, by weight (0: never).
struct ClassWeights {
  double vehicle = 1.0;  ///< cars, tricycles, bicycles (car motion)
  double walker = 1.0;   ///< pedestrians
};

/// One origin-destination stream. Agents start in `start` (u points upstream, away from where
/// they go: d is the depth behind the mouth o; the region deepens when it is full) and get a goal
/// in `goal` (u points the way out).
struct Flow {
  std::string name;       ///< e.g. "west->east", for messages
  int entry = 0;          ///< queue the agent joins (agents per entry enter the duration rule)
  Region start, goal;
  ClassWeights weight;
  /// Heading along the first leg of the route (towards the goal on open ground) instead of
  /// along -start.u.
  bool face_goal = false;
  /// >= 0: the goal's lateral coordinate is the start's, projected on the goal region's lateral
  /// axis, +- this (m), clamped to the region (walkers crossing a road cross it, not along it).
  double goal_spread = -1;
  double jitter_deg = 2;  ///< heading jitter, uniform +-
  bool at_rest = false;   ///< starts standing (parked); else at start_speed x preferred speed
  double lookahead = -1;  ///< free road demanded ahead (m); < 0: the type's default
  bool grow = true;       ///< the start region deepens when the agents do not fit
  /// While placing: search the route round the obstacles (reachability, zone crossing, the
  /// heading of face_goal flows); or only check that the straight line meets the zone (the
  /// layout guarantees a route close to it); or nothing (the layout guarantees both). finish()
  /// checks every route anyway.
  enum class Route { Search, Straight, None } route = Route::Search;
};

/// One generation in progress: the request resolved, the RNG, the scene being built and the
/// facts the checks need. Families call, in order: setZone, agentCount, the obstacles they
/// need first, place(flows), then walls (addObstacle), setBounds, finish().
class Build {
 public:
  /// `mix` (normalised shares) and `knobs` (every knob's value) come from the checked request.
  Build(const GeneratorRequest& req, const GeneratorFamily& family,
        std::vector<std::pair<std::string, double>> mix,
        std::vector<std::pair<std::string, double>> knobs);

  Rng rng;
  Scene scene;
  const GeneratorFamily& family;

  double knob(const std::string& name) const;
  int knobInt(const std::string& name) const { return static_cast<int>(knob(name)); }

  /// The conflict zone as pieces that do not overlap; its area is theirs less that of the
  /// `holes` (obstacles inside the pieces).
  void setZone(std::vector<Polygon> pieces, const std::vector<Polygon>& holes = {});
  const std::vector<Polygon>& zone() const { return zone_; }
  double zoneArea() const { return zone_area_; }
  /// Agents to generate: the request's, or density x zone area, or the family default.
  int agentCount() const;
  /// The types of n agents by the mix (largest remainder), ordered for placement: larger
  /// bodies first, each type's run in request order.
  std::vector<int> agentTypes(int n) const;

  const AgentType& type(int index) const { return scene.types[static_cast<std::size_t>(index)]; }
  int typeIndex(const std::string& name) const;
  bool isWalker(int type_index) const;
  double share(const std::string& type_name) const;  ///< the mix share of a type (0..1)

  void addObstacle(Polygon poly);
  /// Is a disc of radius r at p clear of every obstacle by `margin`?
  bool clearOfObstacles(Vec2 p, double r, double margin) const;

  /// Registers a flow; returns its index.
  int addFlow(Flow flow);
  const Flow& flow(int f) const { return flows_[static_cast<std::size_t>(f)]; }
  int flowCount() const { return static_cast<int>(flows_.size()); }
  /// Assigns each agent to a flow (weighted by its class) and places it; a growing start region
  /// deepens until it fits. Throws InputErrors naming --agents/--density when agents do not fit.
  void place(const std::vector<int>& types);
  /// Places one agent in flow f (tries `tries` poses in its start region as it is); true on
  /// success.
  bool placeOne(int type_index, int f, int tries);
  /// Depth the agents of flow f reached behind its mouth (m; the start region's d_lo if none).
  double depthUsed(int f) const { return depth_used_[static_cast<std::size_t>(f)]; }
  /// Furthest goal depth a flow used (m).
  double goalDepthUsed(int f) const { return goal_depth_used_[static_cast<std::size_t>(f)]; }

  /// Bounds: the box of every start grown by `pad` (m, per axis), of every goal grown by at
  /// least 8 m along the axes with a pad (room to get past a crowd at the goal), and of the
  /// given extra points. finish() closes them with a frame when there are obstacles.
  void setBounds(const std::vector<Vec2>& extra, Vec2 pad);

  /// The final checks (bodies against every obstacle, routes within the bounds and through the
  /// zone), then clips the obstacles to the bounds grown by 0.5 m (walls may be built long),
  /// duration, name, description and parameters. Called after the family's builder.
  void finish();

  /// Preferred speed of a new agent of that type (m/s), from the family's speed context.
  double preferredSpeed(int type_index);
  /// Scales the preferred speeds of vehicles placed from now on (1; a car park's aisles 0.6).
  double vehicle_speed_scale = 1.0;

  /// Agents the request asked for (after resolving density), for messages.
  const GeneratorRequest& request() const { return req_; }

 private:
  struct Placed {
    PreparedShape body;
    PreparedShape road;  // the free road ahead of the body (one capsule)
    Vec2 dir;         // heading as a unit vector
    int entry = 0;
    std::vector<Vec2> path;          // its route when placing searched one
    std::size_t path_obstacles = 0;  // obstacles there were then
    // Its braking from the start (the safety shield's backup): type, start pose, speed.
    int type_index = 0;
    Pose pose;
    double speed = 0.0;
  };
  bool fits(const PreparedShape& body, const PreparedShape& road, Vec2 dir, bool moving) const;
  /// Braking from the start, both at once (straight, at b_max), the two bodies stay apart at
  /// every 1/30 s: the start is inside the shield's guarantee for this pair.
  bool brakingApart(int type_index, const Pose& pose, double speed, const Placed& o) const;
  const Roadmap& roadmapFor(int type_index);
  /// A moving vehicle can follow its route: the route's point 2 R + 2 m on lies on a forward
  /// arc no tighter than its turning radius R.
  bool canTurnOnto(int type_index, Vec2 centre, double heading, const std::vector<Vec2>& path) const;
  /// A vehicle at rest gets out: straight ahead 0-4 m, then a quarter turn at full lock either
  /// way, clear of the obstacles.
  bool canDriveOut(int type_index, Vec2 centre, double heading) const;
  /// Does a route start in the conflict zone or cross it (the density counts only such agents)?
  bool routeMeetsZone(const std::vector<Vec2>& path) const;
  /// How deep the start regions of an entry's growing flows reach (m; they grow together).
  double entryDepth(int entry) const;
  double& entryDepthRef(int entry);

  const GeneratorRequest& req_;
  std::vector<std::pair<std::string, double>> mix_;  // normalised shares, request order
  std::vector<std::pair<std::string, double>> knobs_;
  std::vector<Polygon> zone_;
  double zone_area_ = 0.0;
  std::vector<Placed> placed_;
  Placed pending_;  // the last pose that fitted, kept by placeOne
  std::vector<Flow> flows_;
  std::vector<double> depth_used_, goal_depth_used_;
  std::vector<int> roadmap_type_;      // type index -> roadmap slot, -1 none
  std::vector<Roadmap> roadmaps_;
  std::size_t roadmap_obstacles_ = 0;  // obstacles the roadmaps were built with
  std::vector<int> per_entry_;         // agents per entry
  std::vector<double> entry_depth_;    // start-region depth per entry (growing flows)
  std::vector<double> obstacle_r_;     // bounding radius of each obstacle about obstacle_c_
  std::vector<Vec2> obstacle_c_;
  std::vector<PreparedShape> obstacle_edges_;  // per obstacle, bound = its box's circle
  std::vector<PreparedShape> type_shapes_;     // per type, body frame
};

/// Polygon helpers (m).
/// The part of a polygon inside the box (Sutherland-Hodgman; exact for convex polygons and for
/// polygons that leave the box once).
Polygon clipToBox(const Polygon& p, Vec2 lo, Vec2 hi);
Polygon rectangle(Vec2 centre, double length, double width, double angle);
Polygon regularPolygon(Vec2 centre, double radius, int sides, double phase);
double polygonArea(const Polygon& p);  ///< absolute

/// The families' builders, in generatorFamilies() order (engine/data/scene_generator_families.cpp).
using FamilyBuilder = void (*)(Build&);
struct FamilyEntry {
  GeneratorFamily family;
  FamilyBuilder build;
};
const std::vector<FamilyEntry>& familyTable();

}  // namespace arvo::gen
