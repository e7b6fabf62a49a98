// AutoRVO step 6 (spec 3.6): the sampling box T x S, the candidates and their speed limits
// (docs/autorvo-method.md, "Step 6").
#include <algorithm>
#include <cmath>

#include "autorvo/autorvo_steps.hpp"

namespace arvo::autorvo {

namespace {

// Speed limit per steering column: v_max(phi) = min(v_max1(phi), v_max2, v_max3) for vehicles,
// min(v_max2(theta), v_max3) for pedestrians. Column nc is the preferred sample's (step 4's l).
void columnLimits(Decider& d, const SamplingBox& box, const Preferred& pref) {
  const AutoRvoParams& p = d.p;
  const AgentType& T = d.T;
  Scratch& S = d.S;
  const int nc = box.nc;
  S.column_limit.assign(static_cast<std::size_t>(nc + 2), 0.0);
  for (int col = 0; col < nc + 2; ++col) {
    const double steer = col < nc ? gridValue(box.steer, col, nc)
                                  : S.cands[S.cands.size() - 2 + (col - nc)].steer;
    double lim;
    if (d.ped) {
      const double l = col == nc ? pref.l : pedFreeDistance(d, steer);
      lim = std::min(forwardBrakingLimit(d, l), T.v_max);
    } else {
      const double v1 = centripetalSpeedLimit(turningRadius(steer, T.wheelbase), kGravity, p.mu);
      const double l = col == nc ? pref.l : arcFreeDistance(d, steer);
      lim = std::min({v1, forwardBrakingLimit(d, l), T.v_max});
    }
    S.column_limit[static_cast<std::size_t>(col)] = lim;
  }
}

}  // namespace

SamplingBox sampleCandidates(Decider& d, Preferred& pref) {
  const AutoRvoParams& p = d.p;
  Scratch& S = d.S;
  SamplingBox box;
  box.speed = speedWindowFor(d, pref);
  box.steer = d.ped ? Window{pref.theta - p.ped_heading_span, pref.theta + p.ped_heading_span}
                    : steeringWindow(d.T, d.s0.phi, d.tau);
  if (d.ped) {
    const double half = walkerTurnLimit(d);
    if (half < p.ped_heading_span) {
      // ped_turn accel: the headings about the current one; theta° the nearest of them.
      const double turn = std::clamp(wrapAngle(pref.theta - d.s0.theta), -half, half);
      turnWalkerPreference(d, pref, wrapAngle(d.s0.theta + turn));
      box.steer = Window{d.s0.theta - half, d.s0.theta + half};
    }
  }
  box.nv = p.grid_v;
  box.nc = p.grid_phi;
  const int nv = box.nv, nc = box.nc;
  // The grid (speed-major, steering ascending), then (v°, phi°) and (v_min, phi').
  S.cands.clear();
  for (int iv = 0; iv < nv; ++iv) {
    for (int ic = 0; ic < nc; ++ic) {
      Candidate c;
      c.v = gridValue(box.speed, iv, nv);
      c.steer = gridValue(box.steer, ic, nc);
      c.column = ic;
      S.cands.push_back(c);
    }
  }
  Candidate c;
  c.v = std::clamp(pref.v, box.speed.lo, box.speed.hi);
  c.steer = d.ped ? pref.theta : std::clamp(pref.phi, box.steer.lo, box.steer.hi);
  c.column = nc;
  S.cands.push_back(c);
  c.v = box.speed.lo;
  c.steer = d.ped ? d.s0.theta : std::clamp(d.s0.phi, box.steer.lo, box.steer.hi);
  c.column = nc + 1;
  S.cands.push_back(c);
  columnLimits(d, box, pref);
  backwardSpeedLimits(d, box, pref);
  box.escaped = walkerEscape(d, box, pref);
  return box;
}

double walkerTurnLimit(const Decider& d) {
  const double span = d.p.ped_heading_span;
  if (!d.p.ped_turn_accel) return span;
  // The largest sideways velocity change of one step (m/s).
  const double reach = d.T.turnAccel() * d.tau;
  if (!(d.s0.v > reach)) return span;
  return std::min(span, std::asin(reach / d.s0.v));
}

Window speedWindowFor(const Decider& d, const Preferred& pref) {
  const AutoRvoParams& p = d.p;
  const AgentType& T = d.T;
  const AgentState& s0 = d.s0;
  Window w = speedWindow(T, p.literal_window ? pref.v : s0.v, d.tau);
  // "It will choose to stop moving in the next state update" (paper 4.1.3).
  if (pref.waited && p.wait_brake) w.hi = w.lo;
  // Backward speeds: while reversing down to -v_reverse; after it, only the slowing backward
  // motion is reachable (the forward gear never speeds up a backward motion).
  if (!d.ped && (pref.reversing || s0.v < 0.0)) {
    const double v_back = pref.reversing ? -T.v_reverse : std::min(0.0, s0.v);
    w.lo = std::max(v_back, s0.v - T.b_max * d.tau);
    w.hi = std::max(w.lo, std::min(T.v_max, s0.v + T.a_max * d.tau));
    if (pref.waited && p.wait_brake) w.hi = std::max(w.lo, std::min(0.0, w.hi));
  }
  // The arrival cap bounds the samples too (not only v°): otherwise f5 pulls an agent into the
  // goal zone faster than it can stop inside it.
  if (!pref.reversing) w.hi = std::max(w.lo, std::min(w.hi, pref.arrival_cap));
  // [choice, beyond the paper] Rule turn_in: near the goal and too fast for the preferred arc
  // even at the strongest braking, brake so. The cost alone keeps speed (f2, f5) against v°: a
  // car kept 5 m/s past a goal beside a wall whose turn-in needed 2 m/s, then stood at the end
  // wall (funnel). Near: within the reach v_max2 reserves, v' t_r + v'^2 / 2 mu g (far from the
  // goal the same brake stopped queues behind moving leaders; docs/autorvo-method.md step 6).
  if (p.turn_in && !d.ped && !pref.reversing && w.lo > 0.0 && pref.v_max < w.lo &&
      goalWithinReach(d, norm(pref.target - d.centre) + pref.path_remaining))
    w.hi = w.lo;
  // At the goal: brake hard, so an agent entering the goal zone at the arrival cap stops within
  // a quarter of the tolerance instead of rolling out of it again.
  if (d.at_goal) {
    if (w.lo >= 0.0)
      w.hi = w.lo;
    else
      w.lo = w.hi = std::min(0.0, w.hi);
  }
  return w;
}

// [choice, beyond the paper] The backward v_max2: v_max2 keeps a forward motion able to stop
// short of what is ahead now; nothing did that for a backing vehicle, which then followed a
// receding neighbour on its prediction and hit it when it stopped (every soak contact). A
// backward sample's |v| may not exceed the speed that, held for reverse_reaction_time and then
// braked at the reverse gear's rate a_max, stops reverse_stop_margin short of the nearest body
// along its backward arc (measured against the bodies as they are now).
void backwardSpeedLimits(Decider& d, const SamplingBox& box, Preferred& pref) {
  const AutoRvoParams& p = d.p;
  Scratch& S = d.S;
  const int nc = box.nc;
  S.column_back_limit.assign(static_cast<std::size_t>(nc + 2), kInf);
  if (d.ped || !(box.speed.lo < 0.0) || !(p.reverse_reaction_time > 0.0)) return;
  for (int col = 0; col < nc + 2; ++col) {
    const double steer = col < nc ? gridValue(box.steer, col, nc)
                                  : S.cands[S.cands.size() - 2 + (col - nc)].steer;
    const double l = arcFreeDistance(d, steer, -1.0) - p.reverse_stop_margin;
    S.column_back_limit[static_cast<std::size_t>(col)] =
        brakingSpeedLimit(l, p.reverse_reaction_time, d.T.a_max, 1.0);
  }
  // The preferred sample backs no faster than its column allows.
  Candidate& preferred = S.cands[S.cands.size() - 2];
  const double back = S.column_back_limit[static_cast<std::size_t>(nc)];
  if (pref.v < -back) pref.v = -back;
  if (preferred.v < -back) preferred.v = std::min(box.speed.hi, -back);
}

// [choice] A walker pressed against a neighbour can find its fan-space direction blocked for its
// body (the fan is cast from a point): then v° ~ 0 and every term of the cost says "stay". Below
// ped_escape_speed it takes the sampled heading with the best speed limit weighted by
// (1 + cos(angle to the goal)) / 2 instead, so sideways still counts and only straight back
// counts nothing.
bool walkerEscape(Decider& d, const SamplingBox& box, Preferred& pref) {
  const AutoRvoParams& p = d.p;
  Scratch& S = d.S;
  if (!d.ped || !(p.ped_escape_speed > 0.0) || !(pref.v_max < p.ped_escape_speed) ||
      pref.waited || d.at_goal)
    return false;
  const int nc = box.nc;
  const double goal_abs = wrapAngle(d.s0.theta + pref.goal_rel);
  auto score = [&](double heading, double limit) {
    return limit * 0.5 * (1.0 + std::cos(wrapAngle(heading - goal_abs)));
  };
  double best = score(pref.theta, pref.v_max);
  int best_col = -1;
  for (int col = 0; col < nc; ++col) {
    const double sc =
        score(gridValue(box.steer, col, nc), S.column_limit[static_cast<std::size_t>(col)]);
    if (sc > best + 1e-9) {
      best = sc;
      best_col = col;
    }
  }
  if (best_col < 0) return false;
  pref.theta = gridValue(box.steer, best_col, nc);
  pref.v_max = S.column_limit[static_cast<std::size_t>(best_col)];
  pref.v = p.pref_speed_factor * pref.v_max;
  if (d.A.preferred_speed > 0.0) pref.v = std::min(pref.v, d.A.preferred_speed);
  pref.v = std::min(pref.v, pref.arrival_cap);
  Candidate& preferred = S.cands[S.cands.size() - 2];
  preferred.v = std::clamp(pref.v, box.speed.lo, box.speed.hi);
  preferred.steer = pref.theta;
  S.column_limit[static_cast<std::size_t>(nc)] = pref.v_max;
  return true;
}

}  // namespace arvo::autorvo
