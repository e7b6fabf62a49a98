// AutoRVO liveness at the decision's seams (autorvo/liveness.hpp has the rule; docs/
// autorvo-method.md, "Liveness"): before step 2 whether this agent makes way and for whom, after
// step 2 its progress clock and the agent in its way, after step 5 the making-way velocity.
#include <algorithm>
#include <cmath>
#include <vector>

#include "autorvo/autorvo_steps.hpp"
#include "autorvo/liveness.hpp"
#include "engine/core/kinematics.hpp"

namespace arvo::autorvo {

namespace {

/// m: a stuck agent looks this far (bounding-circle gap) for the agent in its way.
constexpr double kBlockReach = 2.5;
/// m: it goes on making way while the one it makes way for is this near and has not passed.
constexpr double kWayReach = 5.0;
/// m: a making-way motion is scored at most this far along.
constexpr double kWayLook = 3.0;

Vec2 centreOf(const Slot& sl) { return footprintCentreOf(*sl.type, sl.state); }

// B's line: from its centre towards its goal.
Vec2 goalLine(const Agent& B, Vec2 b_centre) {
  const Vec2 g = B.goal - b_centre;
  const double n = norm(g);
  return n > 1e-9 ? g * (1.0 / n) : unitFromAngle(B.state.theta);
}

// This agent is in B's way: ahead of B on its goal line, within the two half widths + 0.5 m.
bool inWayOf(const Decider& d, const Slot& sl) {
  const Agent& B = d.agent(sl);
  const Vec2 cb = centreOf(sl);
  const Vec2 g = goalLine(B, cb);
  const Vec2 rel = d.centre - cb;
  return dot(rel, g) > 0.0 &&
         std::abs(cross(g, rel)) < 0.5 * (d.T.width + sl.type->width) + 0.5;
}

// Footprint centre after s metres (signed: < 0 backwards) along the arc of steering phi.
Vec2 alongArc(const Decider& d, double phi, double s) {
  AgentState st = d.s0;
  const double k = std::tan(phi) / d.T.wheelbase;
  const double th = st.theta + s * k;
  if (std::abs(k) < 1e-9) {
    st.p.x += s * std::cos(st.theta);
    st.p.y += s * std::sin(st.theta);
  } else {
    st.p.x += (std::sin(th) - std::sin(st.theta)) / k;
    st.p.y += (std::cos(st.theta) - std::cos(th)) / k;
  }
  st.theta = th;
  return footprintCentreOf(d.T, st);
}

}  // namespace

Liveness livenessBefore(Decider& d) {
  const AutoRvoParams& p = d.p;
  Liveness live;
  if (!p.liveness) return live;
  live.on = true;
  const AgentMemory& m = d.A.memory;
  live.yielded = m.yielded;
  const bool parked = d.A.reached_goal;
  const bool stuck = !parked && liveness::isStuck(m, p.stuck_time);
  const bool may_yield = parked || m.yielded < p.yield_limit;
  double best = kInf;
  for (std::size_t k = 0; k < d.nb.n_slots; ++k) {
    const Slot& sl = d.S.slots[k];
    if (sl.obstacle || !sl.neighbour) continue;
    const Agent& B = d.agent(sl);
    if (B.reached_goal) continue;
    const AgentMemory& mb = B.memory;
    const bool waits_on_me = mb.waits_for == d.A.id && liveness::isStuck(mb, p.stuck_time);
    const bool b_outranks =
        liveness::outranks(mb, B.id, false, m, d.A.id, parked, p.yield_limit);
    // Of two making way for each other (one boxed in turned it round), the higher rank stops.
    const bool mutual = mb.makes_way_for == d.A.id && !b_outranks;
    bool asked = waits_on_me && (stuck || parked) && b_outranks && !mutual;
    // Going on: the one it made way for is still near and this agent still in its way.
    asked = asked || (m.makes_way_for == B.id && may_yield && sl.gap < kWayReach &&
                      inWayOf(d, sl) && !mutual);
    // The one in its way could not make way for it: it makes way for that one instead.
    asked = asked || (stuck && may_yield && m.waits_for == B.id && mb.boxed_in && !mutual);
    if (!asked) continue;
    const double gap = sl.gap - (m.makes_way_for == B.id ? 1.0 : 0.0);  // keep the same one
    if (gap < best) {
      best = gap;
      live.way_for = static_cast<int>(k);
    }
  }
  live.making_way = live.way_for >= 0;
  // Parked but no longer on its goal (it made way): it drives back.
  if (live.making_way || (parked && norm(d.centre - d.A.goal) > d.A.goal_tolerance))
    d.at_goal = false;
  return live;
}

void livenessProgress(Decider& d, const FanView& v, Liveness& live) {
  if (!live.on) return;
  const AutoRvoParams& p = d.p;
  const double route = v.goal_dist + v.wp.remaining;
  live.clock = liveness::advanceClock(d.A.memory, route, d.tau, d.A.reached_goal);
  live.stuck = !d.A.reached_goal && live.clock.since_progress >= p.stuck_time;
  if (!live.stuck) return;
  // The agent in its way: the nearest agent ahead towards its target (or, for a vehicle, along
  // its heading), within the two half widths + 0.5 m of that line.
  Vec2 dirs[2] = {v.wp.point - d.centre, unitFromAngle(d.s0.theta)};
  const double n0 = norm(dirs[0]);
  dirs[0] = n0 > 1e-9 ? dirs[0] * (1.0 / n0) : dirs[1];
  const int n_dirs = d.ped ? 1 : 2;
  double best = kInf;
  for (std::size_t k = 0; k < d.nb.n_slots; ++k) {
    const Slot& sl = d.S.slots[k];
    if (sl.obstacle || !sl.neighbour || sl.gap > kBlockReach || !(sl.gap < best)) continue;
    const Vec2 rel = centreOf(sl) - d.centre;
    const double half = 0.5 * (d.T.width + sl.type->width) + 0.5;
    for (int j = 0; j < n_dirs; ++j) {
      if (dot(rel, dirs[j]) > 0.0 && std::abs(cross(dirs[j], rel)) < half) {
        best = sl.gap;
        live.waits_for = d.agent(sl).id;
        break;
      }
    }
  }
}

namespace {

// One way to make way: a heading (walkers) or a steering and direction (vehicles), its room and
// where it leads.
struct Way {
  double score = 0.0, steer = 0.0, dir = 1.0, free = 0.0;
  Vec2 end;
};

// Every way that helps (score above 0.05), best first (ties: the order tried), in a per-thread
// buffer (decide allocates nothing once warm).
const std::vector<Way>& waysToMake(Decider& d, const Liveness& live) {
  const AgentType& T = d.T;
  const Slot& sl = d.S.slots[static_cast<std::size_t>(live.way_for)];
  const Agent& B = d.agent(sl);
  const Vec2 cb = centreOf(sl);
  const Vec2 g = goalLine(B, cb);
  // Score a motion by how far it takes this agent off B's line and away from B.
  auto gain = [&](Vec2 end) {
    const double lat = std::abs(cross(g, end - cb)) - std::abs(cross(g, d.centre - cb));
    const double away = norm(end - cb) - norm(d.centre - cb);
    return lat + 0.3 * away;
  };
  thread_local std::vector<Way> ways;
  ways.clear();
  constexpr double kHelps = 0.05;
  if (d.ped) {
    constexpr int kHeadings = 16;
    for (int j = 0; j < kHeadings; ++j) {
      const double h = wrapAngle(d.s0.theta + 2.0 * kPi * j / kHeadings);
      const double free = pedFreeDistance(d, h);
      if (free < liveness::kMinWayRoom) continue;
      const Vec2 end = d.centre + unitFromAngle(h) * std::min(free, kWayLook);
      const double score = gain(end);
      if (score > kHelps) ways.push_back({score, h, 1.0, free, end});
    }
  } else {
    constexpr int kSteers = 5;
    const bool can_reverse = T.v_reverse > 0.0;
    for (int dir = 1; dir >= (can_reverse ? -1 : 1); dir -= 2) {
      for (int j = 0; j < kSteers; ++j) {
        const double phi = -T.phi_max + 2.0 * T.phi_max * j / (kSteers - 1);
        const double free = arcFreeDistance(d, phi, dir);
        if (free < liveness::kMinWayRoom) continue;
        const Vec2 end = alongArc(d, phi, dir * std::min(free, kWayLook));
        // Keep going the way it already moves (no forward-back dithering).
        const double keep = (dir > 0 ? d.s0.v > 0.05 : d.s0.v < -0.05) ? 0.3 : 0.0;
        const double score = gain(end) + keep;
        if (score > kHelps) ways.push_back({score, phi, static_cast<double>(dir), free, end});
      }
    }
  }
  std::stable_sort(ways.begin(), ways.end(),
                   [](const Way& x, const Way& y) { return x.score > y.score; });
  return ways;
}

void applyWay(Decider& d, const Way& w, Preferred& pref) {
  const AutoRvoParams& p = d.p;
  const AgentType& T = d.T;
  const double v_room = std::min(T.v_max, forwardBrakingLimit(d, w.free));
  pref.waited = false;
  pref.orbiting = false;
  pref.turning_round = false;
  pref.round_from_standing = false;
  pref.arrival_cap = kInf;
  pref.target = w.end;
  pref.path_remaining = 0.0;
  pref.goal_rel = wrapAngle(angleOf(w.end - d.centre) - d.s0.theta);
  if (d.ped) {
    pref.theta = w.steer;
    pref.v = std::max(0.3, p.pref_speed_factor) * v_room;
    pref.v_max = v_room;
    pref.l = w.free;
  } else {
    pref.phi = w.steer;
    pref.reversing = w.dir < 0.0;
    pref.v = pref.reversing ? -std::max(0.3, p.reverse_speed_factor) * T.v_reverse
                            : std::max(0.3, p.pref_speed_factor) * v_room;
    pref.l = pref.reversing ? arcFreeDistance(d, w.steer, 1.0) : w.free;
    pref.v_max = std::min(T.v_max, forwardBrakingLimit(d, pref.l));
  }
}

}  // namespace

void makeWay(Decider& d, Liveness& live, Preferred& pref) {
  if (!live.making_way) return;
  const std::vector<Way>& ways = waysToMake(d, live);
  if (ways.empty()) {  // no room that helps: it says so, the other makes way
    live.boxed_in = true;
    live.making_way = false;
    return;
  }
  if (!d.A.reached_goal) live.yielded += d.tau;
  applyWay(d, ways.front(), pref);
}

bool nextWay(Decider& d, const Liveness& live, int rank, Preferred& pref) {
  if (!live.making_way) return false;
  const std::vector<Way>& ways = waysToMake(d, live);
  if (rank >= static_cast<int>(ways.size())) return false;
  applyWay(d, ways[static_cast<std::size_t>(rank)], pref);
  return true;
}

void livenessMemory(const Decider& d, const Liveness& live, AgentMemory& m) {
  if (!live.on) return;
  m.best_route = live.clock.best_route;
  m.since_progress = live.clock.since_progress;
  m.waits_for = live.stuck ? live.waits_for : -1;
  m.makes_way_for =
      live.making_way ? d.agent(d.S.slots[static_cast<std::size_t>(live.way_for)]).id : -1;
  // Progress ends the episode: the yielding bound starts again.
  m.yielded = live.clock.since_progress > 0.0 ? live.yielded : 0.0;
  m.boxed_in = live.boxed_in;
}

}  // namespace arvo::autorvo
