#include "autorvo/cnd.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "autorvo/neighbours.hpp"
#include "autorvo/orca.hpp"

namespace arvo {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Creeping speed of turn-limited agents, as a fraction of their max speed.
constexpr double kCreepFraction = 0.01;

// Signed distance of the point x to the union of the sum's pieces (negative inside).
double pointSignedDistance(const MinkowskiSum& sum, Vec2 x) {
  double best = kInf;
  for (const auto& piece : sum.pieces)
    best = std::min(best, hullOfDiscsSignedDistance(piece.data(), piece.size(), x));
  return best;
}

double boundGap(const Circle& a, const Circle& b) { return norm(a.c - b.c) - a.r - b.r; }

// The candidate with per-body times already folded in.
struct Evaluated {
  /// Over bodies overlapped at the candidate's heading: the smallest gain in signed distance
  /// after one step (m); +inf when nothing overlaps. Ranks candidates when none is safe.
  double escape = kInf;
  double min_ttc = kInf;
  double urgency_ratio = kInf;  // min over bodies of TTC / horizon
  bool safe = true;
};

}  // namespace

void minkowskiSumInto(const PlacedShape& a, const PlacedShape& b, MinkowskiSum& out) {
  out.pieces.clear();
  for (const Tuple& p : a.tuples) {
    for (const Tuple& q : b.tuples) {
      out.pieces.push_back({Circle{q.a.c - p.a.c, q.a.r + p.a.r},
                            Circle{q.b.c - p.a.c, q.b.r + p.a.r},
                            Circle{q.a.c - p.b.c, q.a.r + p.b.r},
                            Circle{q.b.c - p.b.c, q.b.r + p.b.r}});
    }
  }
}

double cndTimeToCollision(const MinkowskiSum& sum, Vec2 w) { return rayEntryTime(sum, w); }

bool obstacleEdgesShape(const Polygon& poly, Vec2 centre, double range, PlacedShape& out) {
  out.tuples.clear();
  const std::size_t n = poly.vertices.size();
  if (n < 2) return false;
  Vec2 lo{kInf, kInf}, hi{-kInf, -kInf};
  // A two-vertex polygon is one segment, not a doubled edge.
  const std::size_t edges = n == 2 ? 1 : n;
  for (std::size_t k = 0; k < edges; ++k) {
    const Vec2 a = poly.vertices[k];
    const Vec2 b = poly.vertices[(k + 1) % n];
    if (pointSegmentDistance(centre, a, b) > range) continue;
    out.tuples.push_back(Tuple{Circle{a, 0.0}, Circle{b, 0.0}});
    lo = Vec2{std::min({lo.x, a.x, b.x}), std::min({lo.y, a.y, b.y})};
    hi = Vec2{std::max({hi.x, a.x, b.x}), std::max({hi.y, a.y, b.y})};
  }
  if (out.tuples.empty()) return false;
  out.bound.c = 0.5 * (lo + hi);
  out.bound.r = 0.0;
  for (const Tuple& t : out.tuples)
    out.bound.r = std::max({out.bound.r, norm(t.a.c - out.bound.c), norm(t.b.c - out.bound.c)});
  return true;
}

Vec2 cndVelocity(const CtmatShape& body_shape, const Pose& pose, Vec2 current_velocity,
                 Vec2 preferred_velocity, const CndSettings& settings, const CndBody* bodies,
                 std::size_t body_count, CndScratch& scratch, CndTrace* trace) {
  const double vmax = std::max(0.0, settings.max_speed);
  Vec2 v_pref = preferred_velocity;
  if (normSq(v_pref) > vmax * vmax) v_pref = normalized(v_pref) * vmax;
  const bool has_pref = normSq(v_pref) > 1e-18;
  const double base_angle = has_pref ? angleOf(v_pref) : pose.theta;
  const int directions = std::max(1, settings.directions);
  const int speeds = std::max(1, settings.speeds);

  if (scratch.sums.size() < body_count) scratch.sums.resize(body_count);
  scratch.origin_distance.resize(body_count);
  scratch.bound_gap.resize(body_count);
  scratch.overlapping_now.resize(body_count);
  scratch.distance_now.resize(body_count);
  if (trace != nullptr) {
    trace->candidates.clear();
    trace->chosen = -1;
    trace->fallback = false;
  }

  // Places the agent at a heading and builds its sums with every body.
  double placed_heading = kInf;
  const auto placeAt = [&](double heading) {
    if (heading == placed_heading) return;
    placed_heading = heading;
    placeShapeInto(body_shape, Pose{pose.p, heading}, scratch.placed);
    for (std::size_t n = 0; n < body_count; ++n) {
      minkowskiSumInto(scratch.placed, *bodies[n].shape, scratch.sums[n]);
      scratch.origin_distance[n] = originSignedDistance(scratch.sums[n]);
      scratch.bound_gap[n] = std::max(0.0, boundGap(scratch.placed.bound, bodies[n].shape->bound));
    }
  };

  const auto evaluate = [&](Vec2 v) {
    Evaluated e;
    for (std::size_t n = 0; n < body_count; ++n) {
      const CndBody& body = bodies[n];
      const double horizon = body.is_static ? settings.obstacle_time_horizon : settings.time_horizon;
      Vec2 w = v;
      if (!body.is_static)
        w = settings.reciprocal ? 2.0 * v - current_velocity - body.velocity : v - body.velocity;
      const double speed = norm(w);
      double ttc;
      if (scratch.origin_distance[n] <= 0.0) {
        // Overlapping at this heading. Acceptable only if the body overlaps already and, after
        // turning and one step, the overlap is shallower than it is now; turning into a new
        // overlap is never acceptable.
        const double later = pointSignedDistance(scratch.sums[n], settings.time_step * w);
        const double change = later - scratch.distance_now[n];
        e.escape = std::min(e.escape, change);
        ttc = scratch.overlapping_now[n] && change > 1e-9 ? kInf : 0.0;
      } else if (speed * horizon < scratch.bound_gap[n]) {
        // Bounding circles cannot meet within the horizon: gap / speed is a lower bound.
        ttc = speed > 0.0 ? scratch.bound_gap[n] / speed : kInf;
      } else {
        ttc = rayEntryTime(scratch.sums[n], w);
      }
      e.min_ttc = std::min(e.min_ttc, ttc);
      e.urgency_ratio = std::min(e.urgency_ratio, ttc / horizon);
      if (!(ttc > horizon)) e.safe = false;
    }
    return e;
  };

  Vec2 best_safe, best_fallback;
  double best_safe_cost = kInf;
  double best_fallback_escape = -kInf, best_fallback_ratio = -1.0, best_fallback_cost = kInf;
  bool any_safe = false;
  int index = 0, chosen_safe = -1, chosen_fallback = -1;
  const auto consider = [&](Vec2 v) {
    const Evaluated e = evaluate(v);
    const double cost = norm(v - v_pref) +
                        (e.min_ttc > 0.0 ? settings.ttc_weight / e.min_ttc
                                         : (settings.ttc_weight > 0.0 ? kInf : 0.0));
    if (e.safe && (!any_safe || cost < best_safe_cost)) {
      any_safe = true;
      best_safe = v;
      best_safe_cost = cost;
      chosen_safe = index;
    }
    if (!any_safe) {
      // Least bad: get out of overlaps first, then the most time before a contact, then cost.
      const double ratio = e.urgency_ratio;
      const bool better =
          e.escape != best_fallback_escape
              ? e.escape > best_fallback_escape
              : (ratio != best_fallback_ratio ? ratio > best_fallback_ratio
                                              : cost < best_fallback_cost);
      if (chosen_fallback < 0 || better) {
        best_fallback = v;
        best_fallback_escape = e.escape;
        best_fallback_ratio = ratio;
        best_fallback_cost = cost;
        chosen_fallback = index;
      }
    }
    if (trace != nullptr) trace->candidates.push_back({v, e.min_ttc, e.safe, cost});
    ++index;
  };

  // Quadratic spacing: fine steps at low speed, where creeping while turning matters.
  const auto gridSpeed = [&](int m) {
    const double f = static_cast<double>(m) / speeds;
    return vmax * f * f;
  };

  // Zero velocity keeps the current heading (the world does not turn a still agent); this
  // placement also tells which overlaps exist already and may only be escaped from.
  placeAt(pose.theta);
  for (std::size_t n = 0; n < body_count; ++n) {
    scratch.overlapping_now[n] = scratch.origin_distance[n] <= 0.0 ? 1 : 0;
    scratch.distance_now[n] = scratch.origin_distance[n];
  }
  consider(Vec2{0.0, 0.0});

  const bool limited = settings.max_turn >= 0.0 && settings.max_turn < kPi;
  if (!limited) {
    // Heading group 0 is the preferred direction: v_pref itself, then the grid speeds.
    for (int k = 0; k < directions; ++k) {
      const double heading = base_angle + kTwoPi * k / directions;
      placeAt(heading);
      const Vec2 dir = unitFromAngle(heading);
      if (k == 0 && has_pref) consider(v_pref);
      for (int m = 1; m <= speeds; ++m) consider(dir * gridSpeed(m));
    }
  } else {
    if (has_pref) {
      const double turn =
          std::clamp(wrapAngle(base_angle - pose.theta), -settings.max_turn, settings.max_turn);
      placeAt(pose.theta + turn);
      consider(unitFromAngle(pose.theta + turn) * norm(v_pref));
    }
    for (int k = 0; k < directions; ++k) {
      const double offset =
          directions == 1 ? 0.0 : settings.max_turn * (2.0 * k / (directions - 1) - 1.0);
      const double heading = pose.theta + offset;
      placeAt(heading);
      const Vec2 dir = unitFromAngle(heading);
      // A creeping speed lets a turn-limited agent turn almost in place when every real speed
      // is unsafe (otherwise a head-on pair that has stopped can never turn away).
      consider(dir * (kCreepFraction * vmax));
      for (int m = 1; m <= speeds; ++m) consider(dir * gridSpeed(m));
    }
  }

  if (trace != nullptr) {
    trace->chosen = any_safe ? chosen_safe : chosen_fallback;
    trace->fallback = !any_safe;
  }
  return any_safe ? best_safe : best_fallback;
}

namespace {

// "cnd.*", declared once with the field each fills (defaults: the initialisers).
struct CndParams {
  double time_horizon = 2.0;           ///< s, tau for agents
  double obstacle_time_horizon = 1.0;  ///< s, tau for static obstacles
  double neighbour_dist = 10.0;        ///< m, bounding-circle gap of a neighbour
  int max_neighbours = 10;             ///< nearest agents avoided
  double speed_factor = 0.5;           ///< preferred speed / v_max when the agent sets none
  double slowdown_distance = 2.0;      ///< m, the preferred speed falls to 0 over this
  int directions = 16;                 ///< sampled headings
  int speeds = 6;                      ///< sampled speeds per heading
  double ttc_weight = 0.1;             ///< m, weight of 1/TTC in the cost
  bool reciprocal = true;              ///< RVO's shared avoidance
  double vehicle_turn_rate = 1.0;      ///< rad/s, vehicles' heading rate; 0 = instantly
};

const ParamFields<CndParams>& cndFields() {
  using P = CndParams;
  static const ParamFields<CndParams> fields = ParamFields<CndParams>()
      .real("cnd.time_horizon", &P::time_horizon, 0.1, 20.0, "s",
            "velocities colliding with an agent within this time are rejected")
      .real("cnd.obstacle_time_horizon", &P::obstacle_time_horizon, 0.1, 20.0, "s",
            "velocities hitting a static obstacle within this time are rejected")
      .real("cnd.neighbour_dist", &P::neighbour_dist, 0.0, 100.0, "m",
            "agents whose bounding-circle gap is within this distance are neighbours")
      .integer("cnd.max_neighbours", &P::max_neighbours, 0, 100,
               "at most this many nearest agents are avoided")
      .real("cnd.speed_factor", &P::speed_factor, 0.0, 1.0, "1",
            "preferred speed as a fraction of the type's v_max (when the agent sets none)")
      .real("cnd.slowdown_distance", &P::slowdown_distance, 0.0, 50.0, "m",
            "the preferred speed falls linearly to zero over this last distance to the goal")
      .integer("cnd.directions", &P::directions, 1, 64,
               "sampled headings, evenly spaced starting at the preferred direction")
      .integer("cnd.speeds", &P::speeds, 1, 20,
               "sampled speeds per heading, v_max (k / speeds)^2 for k = 1..speeds")
      .real("cnd.ttc_weight", &P::ttc_weight, 0.0, 20.0, "m",
            "weight of 1/TTC in the candidate cost |v - v_pref| + weight / TTC")
      .flag("cnd.reciprocal", &P::reciprocal,
            "assume neighbours share the avoidance (RVO: test 2v - v_A - v_B)")
      .real("cnd.vehicle_turn_rate", &P::vehicle_turn_rate, 0.0, 20.0, "rad/s",
            "vehicles turn their velocity (and heading) at most this fast; 0 = instantly");
  return fields;
}

}  // namespace

std::vector<ParamSpec> cndParamSpecs() { return cndFields().specs(); }

namespace {

class CndMethod final : public Method {
 public:
  std::string name() const override { return "cnd"; }

  void prepare(const Snapshot& snap) override {
    const ParamSet& p = *snap.params;
    params_ = cndFields().read(&p);
    settings_.time_horizon = params_.time_horizon;
    settings_.obstacle_time_horizon = params_.obstacle_time_horizon;
    settings_.directions = params_.directions;
    settings_.speeds = params_.speeds;
    settings_.ttc_weight = params_.ttc_weight;
    settings_.reciprocal = params_.reciprocal;
  }

  Decision decide(const Snapshot& snap, std::size_t i, Inspection*) const override {
    const std::vector<Agent>& agents = *snap.agents;
    const Agent& a = agents[i];
    const AgentType& type = snap.typeOf(a);

    CndSettings settings = settings_;
    settings.time_step = snap.control_interval;
    settings.max_speed = type.v_max;
    // Pedestrians turn instantly (spec 2.6); vehicles at most vehicle_turn_rate.
    settings.max_turn = type.motion == MotionModel::Car && params_.vehicle_turn_rate > 0.0
                            ? params_.vehicle_turn_rate * snap.control_interval
                            : -1.0;

    // Farthest shape point from the pose origin: bounds the shape at every heading.
    double reach = 0.0;
    for (const Circle& c : type.shape.circles) reach = std::max(reach, norm(c.c) + c.r);
    const double obstacle_reach = settings.obstacle_time_horizon * type.v_max;

    thread_local std::vector<Neighbour> found;
    thread_local std::vector<CndBody> bodies;
    thread_local std::vector<PlacedShape> obstacle_shapes;
    thread_local CndScratch scratch;
    // Obstacle gaps are measured from the current bounding circle; widen by its offset so a
    // turned shape is still covered.
    double search = obstacle_reach;
    if (snap.shapes != nullptr && i < snap.shapes->size()) {
      const Circle& bound = (*snap.shapes)[i].bound;
      search += norm(bound.c - a.state.p) + reach - bound.r;
    }
    findNeighbours(snap, i, params_.neighbour_dist, params_.max_neighbours, std::max(0.0, search), found);

    std::size_t obstacle_count = 0;
    for (const Neighbour& n : found)
      if (n.kind == Neighbour::Kind::Obstacle) ++obstacle_count;
    if (obstacle_shapes.size() < obstacle_count) obstacle_shapes.resize(obstacle_count);

    bodies.clear();
    std::size_t used_obstacles = 0;
    for (const Neighbour& n : found) {
      if (n.kind == Neighbour::Kind::Agent) {
        const Agent& b = agents[n.index];
        bodies.push_back({&(*snap.shapes)[n.index], b.state.v * unitFromAngle(b.state.theta),
                          false});
      } else {
        PlacedShape& shape = obstacle_shapes[used_obstacles];
        if (obstacleEdgesShape((*snap.obstacles)[n.index], a.state.p, obstacle_reach + reach,
                               shape)) {
          bodies.push_back({&shape, Vec2{0.0, 0.0}, true});
          ++used_obstacles;
        }
      }
    }

    const Vec2 centre = footprintCentreOf(type, a.state);
    const double speed = a.preferred_speed > 0.0 ? std::min(a.preferred_speed, type.v_max)
                                                 : params_.speed_factor * type.v_max;
    // Within the goal tolerance the agent has arrived and stops.
    const Vec2 v_pref = norm(a.goal - centre) <= a.goal_tolerance
                            ? Vec2{0.0, 0.0}
                            : preferredVelocityToGoal(centre, a.goal, speed, params_.slowdown_distance);

    Decision d;
    d.holonomic = true;
    d.command.velocity = cndVelocity(type.shape, poseOf(a.state),
                                     a.state.v * unitFromAngle(a.state.theta), v_pref, settings,
                                     bodies.data(), bodies.size(), scratch);
    d.behaviour = Behaviour::None;
    return d;
  }

 private:
  CndParams params_;
  CndSettings settings_;
};

}  // namespace

std::unique_ptr<Method> makeCnd() { return std::make_unique<CndMethod>(); }

}  // namespace arvo
