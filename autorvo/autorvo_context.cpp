// AutoRVO: what prepare() caches, the per-decision context, and the geometry and free-road
// queries several steps share (autorvo_steps.hpp).
#include <algorithm>
#include <cmath>

#include "autorvo/autorvo_steps.hpp"
#include "autorvo/speed_bounds.hpp"
#include "engine/core/kinematics.hpp"

namespace arvo::autorvo {

namespace {

Circle polygonBound(const Polygon& poly) {
  if (poly.vertices.empty()) return Circle{{0, 0}, 0.0};
  Vec2 lo = poly.vertices[0], hi = poly.vertices[0];
  for (const Vec2& v : poly.vertices) {
    lo = {std::min(lo.x, v.x), std::min(lo.y, v.y)};
    hi = {std::max(hi.x, v.x), std::max(hi.y, v.y)};
  }
  const Vec2 c = (lo + hi) * 0.5;
  double r = 0.0;
  for (const Vec2& v : poly.vertices) r = std::max(r, norm(v - c));
  return {c, r};
}

}  // namespace

double lookaheadMinFor(const AutoRvoParams& p, const AgentType& t) {
  return t.type_code == 2 ? p.lookahead_min_bicycle : p.lookahead_min_wheelbases * t.wheelbase;
}

void Prepared::update(const Snapshot& snap) {
  params = AutoRvoParams::from(snap.params);
  templates.clear();
  if (snap.types != nullptr)
    for (const AgentType& t : *snap.types) templates.push_back(prepareShape(t.shape));
  max_speed = 0.0;
  if (snap.agents != nullptr)
    for (const Agent& a : *snap.agents) max_speed = std::max(max_speed, std::abs(a.state.v));
  const std::size_t n = snap.obstacles != nullptr ? snap.obstacles->size() : 0;
  obstacle_edges.resize(n);
  obstacle_fast.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    polygonEdgesInto((*snap.obstacles)[k], obstacle_edges[k]);
    obstacle_fast[k] = preparePolygonEdges((*snap.obstacles)[k]);
  }
  // Roadmaps per type: rebuilt only when the obstacles or a clearance change (static worlds
  // build them once).
  if (!params.roadmap || n == 0 || snap.types == nullptr) {
    roadmaps.clear();
    roadmap_key.clear();
    return;
  }
  std::vector<double> key;
  for (const Polygon& poly : *snap.obstacles) {
    key.push_back(static_cast<double>(poly.vertices.size()));
    for (const Vec2 v : poly.vertices) {
      key.push_back(v.x);
      key.push_back(v.y);
    }
  }
  for (const AgentType& t : *snap.types) key.push_back(0.5 * t.width + params.roadmap_margin);
  if (key != roadmap_key) {
    roadmaps.clear();
    for (const AgentType& t : *snap.types)
      roadmaps.emplace_back(*snap.obstacles, 0.5 * t.width + params.roadmap_margin);
    roadmap_key = std::move(key);
  }
}

Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

Decider::Decider(const Prepared& pre, const Snapshot& snap_in, std::size_t index,
                 bool exact_clearance_in)
    : p(pre.params),
      snap(snap_in),
      S(scratch()),
      i(index),
      A((*snap_in.agents)[index]),
      T(snap_in.typeOf(A)),
      ped(T.motion == MotionModel::Pedestrian),
      s0(A.state),
      tau(snap_in.control_interval > 0.0 ? snap_in.control_interval : 0.1),
      // The rollout replays the world's own integration: n_sub steps of stepAgent per interval.
      n_sub(snap_in.dt > 0.0 ? std::max(1, static_cast<int>(std::lround(tau / snap_in.dt))) : 1),
      dt_sub(tau / n_sub),
      my_shape((*snap_in.shapes)[index]),
      apex(referencePointOf(T, s0)),
      centre(footprintCentreOf(T, s0)),
      oedges(&pre.obstacle_edges),
      ofast(&pre.obstacle_fast),
      templates(&pre.templates),
      my_template(nullptr),
      max_speed(pre.max_speed),
      roadmaps(&pre.roadmaps),
      exact_clearance(exact_clearance_in),
      at_goal(A.reached_goal) {
  // Caches built by prepare(); rebuilt per thread (slow path) if prepare() did not see them.
  const std::size_t n_obst = snap.obstacles != nullptr ? snap.obstacles->size() : 0;
  if (pre.obstacle_fast.size() != n_obst) {
    ensureShapes(S.obstacle_edges, n_obst);
    S.obstacle_fast.resize(n_obst);
    for (std::size_t k = 0; k < n_obst; ++k) {
      polygonEdgesInto((*snap.obstacles)[k], S.obstacle_edges[k]);
      S.obstacle_fast[k] = preparePolygonEdges((*snap.obstacles)[k]);
    }
    oedges = &S.obstacle_edges;
    ofast = &S.obstacle_fast;
  }
  if (pre.templates.size() != snap.types->size()) {
    S.templates.clear();
    for (const AgentType& t : *snap.types) S.templates.push_back(prepareShape(t.shape));
    templates = &S.templates;
  }
  my_template = &(*templates)[static_cast<std::size_t>(A.type_index)];
}

void polygonEdgesInto(const Polygon& poly, PlacedShape& out) {
  out.tuples.clear();
  const std::size_t n = poly.vertices.size();
  const std::size_t edges = n >= 3 ? n : (n == 2 ? 1 : 0);
  for (std::size_t k = 0; k < edges; ++k)
    out.tuples.push_back({{poly.vertices[k], 0.0}, {poly.vertices[(k + 1) % n], 0.0}});
  out.bound = polygonBound(poly);
}

// Ray entry into other (+) (-me).
double rayDistance(const PlacedShape& me, const PlacedShape& other, Vec2 dir, double best,
                   MinkowskiSum& mink) {
  const Vec2 o = other.bound.c - me.bound.c;
  const double reach = me.bound.r + other.bound.r;
  const double along = dot(o, dir);
  if (std::abs(cross(dir, o)) > reach || along < -reach || along - reach >= best) return kInf;
  mink.pieces.clear();
  for (const Tuple& p : me.tuples)
    for (const Tuple& q : other.tuples)
      mink.pieces.push_back({Circle{q.a.c - p.a.c, q.a.r + p.a.r},
                             Circle{q.b.c - p.a.c, q.b.r + p.a.r},
                             Circle{q.a.c - p.b.c, q.a.r + p.b.r},
                             Circle{q.b.c - p.b.c, q.b.r + p.b.r}});
  return rayEntryTime(mink, dir);
}

// Braking at its type's rate (backing: the reverse gear's throttle rate, engine/core/kinematics).
AgentState brakingPose(const Slot& sl, double tan_phi, double t) {
  const double v = std::abs(sl.state.v);
  const double b = sl.state.v < 0.0 ? sl.type->a_max : sl.type->b_max;
  if (b > 0.0) t = std::min(t, v / b);
  return integrateArcTan(sl.state, sl.type->wheelbase, 1.0, sl.state.phi, tan_phi,
                         std::copysign(v * t - 0.5 * b * t * t, sl.state.v));
}

// The disc of its farthest point, less the depth of that point inside the shape now (a walker
// 0.25 - 0.15 = 0.10 m).
double turnSweepGrowth(const AgentType& t) {
  double reach = 0.0, inner = 0.0;
  const std::vector<Circle>& cs = t.shape.circles;
  for (const Circle& c : cs) {
    reach = std::max(reach, norm(c.c) + c.r);
    inner = std::max(inner, c.r - norm(c.c));
  }
  for (const auto& [ia, ib] : t.shape.edges) {
    const Circle& a = cs[static_cast<std::size_t>(ia)];
    const Circle& b = cs[static_cast<std::size_t>(ib)];
    inner = std::max(inner, std::min(a.r, b.r) - pointSegmentDistance(Vec2{}, a.c, b.c));
  }
  return std::max(0.0, reach - inner);
}

// A rotated hull of discs stays within max_k |R c_k - c_k| <= 2 offset of itself; a centrally
// symmetric one (like the two-shoulder walker) is the same after a half turn, so no turn needs
// more than 90 degrees: sqrt(2) offset. Vehicles do not turn on the spot: 0.
double turnSweep(const AgentType& t) {
  if (t.motion != MotionModel::Pedestrian) return 0.0;
  double offset = 0.0;
  bool symmetric = true;
  for (const Circle& c : t.shape.circles) {
    offset = std::max(offset, norm(c.c));
    bool found = false;
    for (const Circle& d : t.shape.circles)
      found = found || (norm(d.c + c.c) < 1e-9 && std::abs(d.r - c.r) < 1e-9);
    symmetric = symmetric && found;
  }
  return (symmetric ? std::sqrt(2.0) : 2.0) * offset;
}

// Walkers: turning around (2 v tau), speeding up or braking (max(a, b) tau^2 / 2), and the
// instant rotation of a non-round shape (turnSweep, from the first step on). Vehicles: the speed
// change, plus the heading error of a steering change at the rate limit swinging the body (reach
// from the rear axle).
void predictionBuffer(const AgentType& t, const AgentState& s, double tau, double& now,
                      double& at_tau) {
  const double dv = 0.5 * std::max(t.a_max, t.b_max) * tau * tau;
  double reach = 0.0;
  for (const Circle& c : t.shape.circles) reach = std::max(reach, norm(c.c) + c.r);
  if (t.motion == MotionModel::Pedestrian) {
    now = turnSweep(t);
    at_tau = 2.0 * std::max(0.0, s.v) * tau + dv;
    return;
  }
  const double phi = std::clamp(s.phi, -t.phi_max, t.phi_max);
  const double step = t.phi_rate_max * tau;
  const double up = std::tan(std::min(t.phi_max, phi + step)) - std::tan(phi);
  const double down = std::tan(phi) - std::tan(std::max(-t.phi_max, phi - step));
  const double dkappa = std::max(std::abs(up), std::abs(down)) / t.wheelbase;
  const double speed = std::abs(s.v);  // reversing vehicles swing the same way
  const double dtheta = 0.5 * speed * tau * dkappa;
  now = 0.0;
  at_tau = dv + dtheta * (0.5 * speed * tau + reach);
}

double steeringLawPhi(const Decider& d, double alpha) {
  SteeringQuery q;
  q.alpha = alpha;
  q.wheelbase = d.T.wheelbase;
  q.v = d.s0.v;
  q.phi_max = d.T.phi_max;
  q.lookahead_gain = d.p.k_la;
  q.lookahead_min = lookaheadMinFor(d.p, d.T);
  return steeringLaws()[static_cast<std::size_t>(d.p.steering_law)].fn(q);
}

Controls controlsFor(const Decider& d, const Candidate& c) {
  Controls u;
  u.u_t = throttleFor(d.T, d.s0.v, c.v, d.tau);
  if (d.ped) {
    u.heading = wrapAngle(c.steer);
  } else {
    u.u_phi = steerFor(d.T, c.steer);
    u.heading = d.s0.theta;
    u.reverse = c.v < 0.0;
  }
  return u;
}

// ---------------------------------------------------------------------------------------------
// Free road. [choice, beyond the paper] Contact escape: a body within kContactRange now
// (touching, or a few mm inside after an emergency) gives l = 0 in every direction, so every
// speed limit is 0 and both stand for good (a tricycle and a car, 72 s on dense-200). Such a
// body blocks only motions that close on it; the filter still keeps every separation. (Always:
// the switch autorvo.contact_escape went on 2026-12-25, off it only froze agents in contact.)

namespace {
bool touching(const Slot& s) {
  return s.sep_now < kContactRange;
}
}  // namespace

double freeDistance(Decider& d, const PlacedShape& shape, Vec2 dir) {
  Scratch& S = d.S;
  double best = d.nb.range;
  bool shifted = false;  // S.shifted holds `shape` 1 cm along dir, made when first needed
  for (const Slot& s : S.slots) {
    const PlacedShape& other = d.placedNow(s);
    if (touching(s)) {
      if (!shifted) {
        shifted = true;
        S.shifted = shape;
        const Vec2 step = dir * 0.01;
        for (Tuple& t : S.shifted.tuples) {
          t.a.c = t.a.c + step;
          t.b.c = t.b.c + step;
        }
        S.shifted.bound.c = S.shifted.bound.c + step;
      }
      const double after = s.obstacle ? shapePolygonSignedDistance(S.shifted, d.polygon(s))
                                      : shapeSeparation(S.shifted, other);
      const double before = s.obstacle ? shapePolygonSignedDistance(shape, d.polygon(s))
                                       : shapeSeparation(shape, other);
      if (after >= before - 1e-6) continue;  // not closing on it (apart, or sliding along)
    }
    best = std::min(best, rayDistance(shape, other, dir, best, S.mink));
  }
  return best;
}

// The shape is translated as it stands: turning it first could touch a neighbour it is merely
// brushing and zero the limit of every heading; the filter checks the turned shape anyway.
double pedFreeDistance(Decider& d, double heading) {
  return freeDistance(d, d.my_shape, unitFromAngle(heading));
}

double forwardBrakingLimit(const Decider& d, double l) {
  return brakingSpeedLimit(l, d.p.reaction_time, kGravity, d.p.mu);
}

double freeDistanceAhead(Decider& d) {
  if (d.l_now < 0.0) d.l_now = freeDistance(d, d.my_shape, unitFromAngle(d.s0.theta));
  return d.l_now;
}

// Vehicles in "arc" mode: free length along the arc of steering phi (the rear axle travels s),
// by conservative advancement against the neighbours' current shapes. Stepping by clearance /
// the fastest body circle's speed (below) never skips a contact; 2 cm steps at least (backing
// off if one lands in contact), 1 cm tolerance, and at most 48 steps (then the distance
// reached, which is conservative).
//
// The body turns rigidly about the arc's centre, so its bound circle's distance to a body that
// stands still has a closed form in s. A body counts only from the first s where the two bound
// circles come within the tolerance (before it, its separation is larger still): the advance
// starts there and never steps past the next such entry. An arc nobody comes near costs one
// placement.
namespace {

// When a point starting at `from` and turning about `centre` by `rate` rad per metre of s is
// within `reach` of `target`: the first window [enter, leave] of s (enter = +inf: never within
// `limit`), repeating every `period` metres (+inf: once).
// `point_speed`: how far the point moves per metre of s (|rate| |from - centre|, finite also on a
// straight line, where the centre is at infinity).
NearWindow firstApproach(Vec2 from, Vec2 centre, double rate, double point_speed, Vec2 target,
                         double reach, double limit) {
  constexpr double kTwoPi = 2.0 * 3.14159265358979323846;
  NearWindow w;
  const double gap = norm(from - target) - reach;
  // Gentle arcs (radius beyond 1 km) would cancel digits below: the point's speed bounds the
  // approach instead.
  if (std::abs(rate) < 1e-3) {
    w.enter = gap <= 0.0 ? 0.0 : gap / std::max(point_speed, 1e-9);
    if (w.enter > limit) w.enter = kInf;
    return w;
  }
  const Vec2 u = from - centre, v = target - centre;
  const double ru = norm(u), rv = norm(v);
  if (std::abs(ru - rv) > reach) return w;  // the annulus it sweeps misses the reach disk
  // |Rot(a) u - v|^2 = ru^2 + rv^2 - 2 ru rv cos(a - between) <= reach^2
  const double c = (ru * ru + rv * rv - reach * reach) / (2.0 * ru * rv);
  if (c >= 1.0) return w;
  if (c <= -1.0) {  // within reach all the way round
    w.enter = 0.0;
    return w;
  }
  const double half = std::acos(c);  // half-width of the near window (rad)
  const double between = std::atan2(u.x * v.y - u.y * v.x, u.x * v.x + u.y * v.y);
  // Turning by a (signed) leaves the angle from u to v at between - a: the window is
  // |between - a| <= half, entered after turning `ahead` in the direction of motion.
  const double towards = rate > 0.0 ? between : -between;
  const double speed = std::abs(rate);
  w.period = kTwoPi / speed;
  if (gap <= 0.0 || (towards - half <= 0.0 && towards + half >= 0.0)) {  // in it now
    w.enter = 0.0;
    w.leave = std::max(0.0, towards + half) / speed;
    return w;
  }
  double ahead = towards - half;
  if (ahead < 0.0) ahead += kTwoPi;
  w.enter = ahead / speed;
  w.leave = (ahead + 2.0 * half) / speed;
  if (w.enter > limit) w.enter = w.leave = kInf;
  return w;
}

}  // namespace

double arcFreeDistanceUncached(Decider& d, double phi, double direction) {
  if (!d.p.arc_free_distance || std::abs(std::tan(phi)) < 1e-9) {
    if (direction > 0.0) return freeDistanceAhead(d);
    if (d.l_back_now < 0.0) d.l_back_now = freeDistance(d, d.my_shape, -unitFromAngle(d.s0.theta));
    return d.l_back_now;
  }
  Scratch& S = d.S;
  const double range = d.nb.range;
  const double tan_phi = std::tan(phi);
  // Per metre of s a body circle's centre c moves |kappa| |c - centre| = |(kappa c.x,
  // kappa c.y - 1)| (body frame, the centre at (0, 1/kappa)); a tuple's separation from a still
  // body changes no faster than its end circles' centres move (the speed is convex in the point).
  const double kappa = tan_phi / d.T.wheelbase;
  double growth = 0.0;
  for (const Circle& c : d.T.shape.circles)
    growth = std::max(growth, std::hypot(kappa * c.c.x, kappa * c.c.y - 1.0));
  constexpr double kTolerance = 0.01;  // m: done when this close
  // Where each body's bound circle first comes within the tolerance (+1 mm for rounding).
  placeFast(*d.my_template, poseOf(d.s0), S.probe);
  const double rate = direction * kappa;  // heading change per metre of s (rad/m)
  // The turning centre (unused on gentle arcs, where it may be at infinity) and the bound
  // circle's speed per metre of s, from its body-frame centre.
  const bool gentle = std::abs(rate) < 1e-3;
  const Vec2 centre = gentle ? d.s0.p
                             : d.s0.p + (d.T.wheelbase / tan_phi) *
                                            Vec2{-std::sin(d.s0.theta), std::cos(d.s0.theta)};
  const Vec2 bc = d.my_template->bound.c;
  const double bound_speed = std::hypot(kappa * bc.x, kappa * bc.y - 1.0);
  S.arc_near.assign(S.slots.size(), NearWindow{});
  double next_enter = kInf;
  for (std::size_t n = 0; n < S.slots.size(); ++n) {
    const Slot& sl = S.slots[n];
    const std::size_t k = static_cast<std::size_t>(sl.index);
    const FastShape& other = sl.obstacle ? (*d.ofast)[k] : S.future_fast[n * d.nb.stride];
    // A body in contact now counts by how much closer it gets (kContactRange to spare).
    const double offset = touching(sl) ? kContactRange - sl.sep_now : 0.0;
    const double reach = S.probe.bound.r + other.bound.r - offset + kTolerance + 1e-3;
    S.arc_near[n] =
        firstApproach(S.probe.bound.c, centre, rate, bound_speed, other.bound.c, reach, range);
    next_enter = std::min(next_enter, S.arc_near[n].enter);
  }
  if (next_enter >= range) return range;
  double s = next_enter, s_safe = next_enter;
  for (int it = 0; it < 48; ++it) {
    const AgentState st = integrateArcTan(d.s0, d.T.wheelbase, direction, phi, tan_phi, s);
    placeFast(*d.my_template, poseOf(st), S.probe);
    double clear = range;
    next_enter = kInf;
    for (std::size_t n = 0; n < S.slots.size(); ++n) {
      NearWindow& near = S.arc_near[n];
      while (s > near.leave) {  // past this window: the next turn's
        near.enter += near.period;
        near.leave += near.period;
      }
      if (near.enter > s) {
        next_enter = std::min(next_enter, near.enter);
        continue;
      }
      const Slot& sl = S.slots[n];
      const std::size_t k = static_cast<std::size_t>(sl.index);
      const FastShape& other = sl.obstacle ? (*d.ofast)[k] : S.future_fast[n * d.nb.stride];
      const double offset = touching(sl) ? kContactRange - sl.sep_now : 0.0;
      if (fastNorm(S.probe.bound.c - other.bound.c) - S.probe.bound.r - other.bound.r +
              offset >= clear)
        continue;
      // A lower bound beyond the clearance so far cannot shorten the step: it is not needed.
      clear = std::min(clear, offset + (sl.obstacle ? fastPolygonSeparation(
                                                          S.probe, other, (*d.snap.obstacles)[k], clear)
                                                    : fastSeparation(S.probe, other, clear)));
    }
    if (clear <= 0.0) return s_safe;  // a forced minimum step went in: back off
    if (clear <= kTolerance) return s;
    s_safe = s;
    s = std::min(s + std::max(clear / growth, 0.02), next_enter);
    if (s >= range) return range;
  }
  return s;
}

// The same arc is asked for several times per decision (the grid's columns, the back-out room,
// the preferred steering): each (phi, direction) is advanced once.
double arcFreeDistance(Decider& d, double phi, double direction) {
  for (std::size_t k = 0; k < d.arc_memo_size; ++k)
    if (d.arc_memo[k].phi == phi && d.arc_memo[k].direction == direction)
      return d.arc_memo[k].distance;
  const double dist = arcFreeDistanceUncached(d, phi, direction);
  if (d.arc_memo_size < d.arc_memo.size()) d.arc_memo[d.arc_memo_size++] = {phi, direction, dist};
  return dist;
}

}  // namespace arvo::autorvo
