// AutoRVO's safety shield (autorvo/safety_shield.hpp; docs/autorvo-method.md, "The safety
// guarantee").
#include "autorvo/safety_shield.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/core/kinematics.hpp"

namespace arvo::autorvo {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// One backup at the world's steps: poses[0] is now, poses[k] after k steps; after the last the
// agent is at rest there. centres: the body's bounding-disc centre at each pose.
struct Track {
  std::vector<Pose> poses;
  std::vector<Vec2> centres;
  Vec2 lo, hi;  // bounding box of every bounding disc along the track
  std::size_t steps() const { return poses.size() - 1; }
  std::size_t at(std::size_t k) const { return std::min(k, poses.size() - 1); }
};

void record(const PreparedShape& body, const AgentState& s, Track& t) {
  const Pose pose = poseOf(s);
  const Vec2 c = pose.apply(body.bound.c);
  t.poses.push_back(pose);
  t.centres.push_back(c);
  const double r = body.bound.r;
  t.lo = {std::min(t.lo.x, c.x - r), std::min(t.lo.y, c.y - r)};
  t.hi = {std::max(t.hi.x, c.x + r), std::max(t.hi.y, c.y + r)};
}

// The world's own integrator, step by step, so the backup is exactly what the world will do:
// `first` for `first_steps` steps (none for the backup from now), then braking to rest.
void rollBackup(const AgentType& type, const PreparedShape& body, AgentState s,
                const Controls* first, int first_steps, double dt, Track& t) {
  t.poses.clear();
  t.centres.clear();
  t.lo = {kInfinity, kInfinity};
  t.hi = {-kInfinity, -kInfinity};
  record(body, s, t);
  int steps = 0;
  if (first != nullptr) {
    for (; steps < first_steps; ++steps) {
      s = stepAgent(type, s, *first, dt);
      record(body, s, t);
    }
  }
  const Controls brake = brakingControls(type, s);
  while (s.v != 0.0 && steps < kShieldMaxSteps) {
    const AgentState next = stepAgent(type, s, brake, dt);
    if (next.v == s.v && next.p.x == s.p.x && next.p.y == s.p.y) break;  // cannot slow (bad type)
    s = next;
    record(body, s, t);
    ++steps;
  }
}

bool boxesMeet(const Track& a, const Track& b, double slack) {
  return a.lo.x <= b.hi.x + slack && b.lo.x <= a.hi.x + slack && a.lo.y <= b.hi.y + slack &&
         b.lo.y <= a.hi.y + slack;
}

struct Scratch {
  std::vector<Track> now, chosen;    // per agent: backup from now, backup after its choice
  std::vector<char> active, kept;    // takes part / keeps its choice
  std::vector<std::size_t> order;    // agents by their tracks' lower x (broad phase)
  std::vector<std::vector<std::size_t>> near;  // per agent: agents whose tracks may meet
  PreparedShape a, b;
};

// Overlaps as minus the penetration depth (the prepared kernels only say "<= 0"): a pair that
// already overlaps is compared by how deep it goes.
struct Depth {
  const CtmatShape* a = nullptr;  // set: overlaps are measured by depth
  const CtmatShape* b = nullptr;
};

// Smallest separation of two tracks over the world steps 1.. (now is given), as far as it is
// at or below `need`; returns some value > need otherwise. Stops early below `stop`.
double trackSeparation(Scratch& S, const Track& ta, const PreparedShape& body_a, const Track& tb,
                       const PreparedShape& body_b, double need, double stop,
                       Depth depth = {}) {
  // Two agents at rest still have the step after this one (their poses now).
  const std::size_t n = std::max<std::size_t>({1, ta.steps(), tb.steps()});
  const double radii = body_a.bound.r + body_b.bound.r;
  double best = kInfinity;
  for (std::size_t k = 1; k <= n; ++k) {
    const std::size_t ka = ta.at(k), kb = tb.at(k);
    const Vec2 dc = ta.centres[ka] - tb.centres[kb];
    const double lim = need + radii;
    if (lim < 0.0 || dot(dc, dc) > lim * lim) {
      best = std::min(best, need + 1.0);  // "above need" is all that is asked
      continue;
    }
    placePrepared(body_a, ta.poses[ka], S.a);
    placePrepared(body_b, tb.poses[kb], S.b);
    double sep = preparedShapeSeparation(S.a, S.b, need);
    if (sep <= 0.0 && depth.a != nullptr)
      sep = -shapePenetrationDepth(placeShape(*depth.a, ta.poses[ka]),
                                   placeShape(*depth.b, tb.poses[kb]));
    best = std::min(best, sep);
    if (best < stop) return best;
  }
  return best;
}

double obstacleSeparation(Scratch& S, const Track& t, const PreparedShape& body,
                          const PreparedShape& edges, const Polygon& poly, double need,
                          double stop, const CtmatShape* depth = nullptr) {
  double best = kInfinity;
  for (std::size_t k = 1; k <= std::max<std::size_t>(1, t.steps()); ++k) {
    const std::size_t kt = t.at(k);
    const Vec2 dc = t.centres[kt] - edges.bound.c;
    const double lim = need + body.bound.r + edges.bound.r;
    if (lim < 0.0 || dot(dc, dc) > lim * lim) {
      best = std::min(best, need + 1.0);
      continue;
    }
    placePrepared(body, t.poses[kt], S.a);
    double sep = preparedPolygonSeparation(S.a, edges, poly, need);
    if (sep <= 0.0 && depth != nullptr)
      sep = std::min(0.0, shapePolygonSignedDistance(placeShape(*depth, t.poses[kt]), poly));
    best = std::min(best, sep);
    if (best < stop) return best;
  }
  return best;
}

}  // namespace

Controls brakingControls(const AgentType& type, const AgentState& s) {
  Controls c;
  if (type.motion == MotionModel::Pedestrian) {
    c.u_t = -1.0;
    c.heading = s.theta;
    return c;
  }
  // Forward gear never goes below zero under the brake; backward, the reverse gear's throttle
  // slows the motion and stops at zero (engine/core/kinematics).
  c.reverse = s.v < 0.0;
  c.u_t = c.reverse ? 1.0 : -1.0;
  c.u_phi = type.phi_max > 0.0 ? std::clamp(s.phi / type.phi_max, -1.0, 1.0) : 0.0;
  c.heading = s.theta;
  return c;
}

ShieldStats shieldDecisions(const Snapshot& snap, const std::vector<PreparedShape>& type_shapes,
                            const std::vector<PreparedShape>& obstacle_edges,
                            std::vector<Decision>& decisions) {
  static thread_local Scratch S;
  ShieldStats stats;
  const std::vector<Agent>& agents = *snap.agents;
  const std::size_t n = agents.size();
  const int first_steps =
      std::max(1, static_cast<int>(std::lround(snap.control_interval / snap.dt)));
  S.now.resize(n);
  S.chosen.resize(n);
  S.active.assign(n, 0);
  S.kept.assign(n, 1);
  S.order.clear();
  for (std::size_t i = 0; i < n && i < decisions.size(); ++i) {
    if (decisions[i].holonomic) continue;
    const Agent& a = agents[i];
    const AgentType& type = snap.typeOf(a);
    const PreparedShape& body = type_shapes[static_cast<std::size_t>(a.type_index)];
    rollBackup(type, body, a.state, nullptr, 0, snap.dt, S.now[i]);
    rollBackup(type, body, a.state, &decisions[i].controls, first_steps, snap.dt, S.chosen[i]);
    S.active[i] = 1;
    S.order.push_back(i);
  }
  // Broad phase: sort and sweep the union boxes of both tracks along x.
  auto lowX = [&](std::size_t i) { return std::min(S.now[i].lo.x, S.chosen[i].lo.x); };
  auto highX = [&](std::size_t i) { return std::max(S.now[i].hi.x, S.chosen[i].hi.x); };
  std::sort(S.order.begin(), S.order.end(), [&](std::size_t p, std::size_t q) {
    const double lp = lowX(p), lq = lowX(q);
    return lp < lq || (lp == lq && p < q);
  });
  if (S.near.size() < n) S.near.resize(n);
  for (std::size_t i = 0; i < n; ++i) S.near[i].clear();
  const double slack = kShieldClearance;
  for (std::size_t u = 0; u < S.order.size(); ++u) {
    const std::size_t i = S.order[u];
    const double hi = highX(i) + slack;
    for (std::size_t w = u + 1; w < S.order.size() && lowX(S.order[w]) <= hi; ++w) {
      const std::size_t j = S.order[w];
      const bool meet = boxesMeet(S.now[i], S.now[j], slack) ||
                        boxesMeet(S.now[i], S.chosen[j], slack) ||
                        boxesMeet(S.chosen[i], S.now[j], slack) ||
                        boxesMeet(S.chosen[i], S.chosen[j], slack);
      if (!meet) continue;
      S.near[i].push_back(j);
      S.near[j].push_back(i);
      ++stats.pairs;
    }
  }
  for (std::size_t i = 0; i < n; ++i) std::sort(S.near[i].begin(), S.near[i].end());

  const std::vector<Polygon>& obstacles = *snap.obstacles;
  for (std::size_t i = 0; i < n; ++i) {
    if (!S.active[i]) continue;
    const Agent& a = agents[i];
    const PreparedShape& body = type_shapes[static_cast<std::size_t>(a.type_index)];
    const Track& mine = S.chosen[i];
    bool ok = true;
    bool outside = false;
    // Obstacles: never closer than braking now would come (the guarantee: kShieldClearance).
    for (std::size_t o = 0; o < obstacles.size() && ok; ++o) {
      const PreparedShape& edges = obstacle_edges[o];
      if (mine.hi.x + slack < edges.bound.c.x - edges.bound.r ||
          mine.lo.x - slack > edges.bound.c.x + edges.bound.r ||
          mine.hi.y + slack < edges.bound.c.y - edges.bound.r ||
          mine.lo.y - slack > edges.bound.c.y + edges.bound.r)
        continue;
      if (obstacleSeparation(S, mine, body, edges, obstacles[o], slack, slack) >= slack) continue;
      const CtmatShape* shape = &snap.typeOf(a).shape;
      const double base =
          obstacleSeparation(S, S.now[i], body, edges, obstacles[o], slack, -kInfinity, shape);
      if (base < slack) outside = true;
      const double need = std::min(slack, base);
      ok = obstacleSeparation(S, mine, body, edges, obstacles[o], need, need, shape) >= need;
    }
    // Agents: a lower index has settled (its final backup is known), a higher one may still
    // brake, so this choice must clear its backup from now; it checks against this one later.
    for (const std::size_t j : S.near[i]) {
      if (!ok) break;
      if (!S.active[j]) continue;
      const PreparedShape& other = type_shapes[static_cast<std::size_t>(agents[j].type_index)];
      const Track& theirs = j < i && S.kept[j] ? S.chosen[j] : S.now[j];
      if (trackSeparation(S, mine, body, theirs, other, slack, slack) >= slack) continue;
      // Closer than the guarantee's clearance: allowed only where braking, both of them, would
      // come as close (a pair already outside the guarantee may not get worse than braking).
      const Depth depth{&snap.typeOf(a).shape, &snap.typeOf(agents[j]).shape};
      const double base =
          trackSeparation(S, S.now[i], body, S.now[j], other, slack, -kInfinity, depth);
      if (base < slack) outside = true;
      const double need = std::min(slack, base);
      ok = trackSeparation(S, mine, body, theirs, other, need, need, depth) >= need;
    }
    if (outside) ++stats.outside;
    if (ok) continue;
    S.kept[i] = 0;
    ++stats.overridden;
    Decision& d = decisions[i];
    d.controls = brakingControls(snap.typeOf(a), a.state);
    d.behaviour = Behaviour::Wait;
    d.safety_brake = true;
  }
  return stats;
}

ShieldStats shieldDecisions(const Snapshot& snap, std::vector<Decision>& decisions) {
  std::vector<PreparedShape> bodies, edges;
  for (const AgentType& t : *snap.types) bodies.push_back(prepareShape(t.shape));
  for (const Polygon& p : *snap.obstacles) edges.push_back(preparePolygonEdges(p));
  return shieldDecisions(snap, bodies, edges, decisions);
}

int agentsOutsideGuarantee(const Snapshot& snap) {
  std::vector<Decision> brake(snap.agents->size());
  for (std::size_t i = 0; i < brake.size(); ++i)
    brake[i].controls = brakingControls(snap.typeOf((*snap.agents)[i]), (*snap.agents)[i].state);
  return shieldDecisions(snap, brake).outside;
}

}  // namespace arvo::autorvo
