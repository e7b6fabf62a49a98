// AutoRVO steps 8 and 9 (spec 3.6): the cost, the choice, the controls and the behaviour label,
// and the inspection record (docs/autorvo-method.md, "Step 8", "Step 9").
#include <algorithm>
#include <cmath>

#include "autorvo/autorvo_steps.hpp"
#include "engine/core/kinematics.hpp"

namespace arvo::autorvo {

// Cost terms at t = tau.
void costTerms(const Decider& d, const Preferred& pref, Candidate& c) {
  const AutoRvoParams& p = d.p;
  const Scratch& S = d.S;
  const double dsteer = d.ped ? wrapAngle(c.steer - pref.theta) : c.steer - pref.phi;
  const double dchange = d.ped ? wrapAngle(c.steer - d.s0.theta) : c.steer - d.s0.phi;
  c.f[0] = (c.v - pref.v) * (c.v - pref.v) + dsteer * dsteer;
  c.f[1] = std::abs(c.v - d.s0.v) + std::abs(dchange);
  double f3 = 0.0;
  for (std::size_t n = 0; n < d.nb.n_slots; ++n) {
    const Slot& sl = S.slots[n];
    if (!sl.neighbour) continue;
    double dist = sl.obstacle ? polygonSignedDistance(d.polygon(sl), c.pos_tau)
                              : norm(c.pos_tau - S.centre_tau[n]);
    if (p.cap_f3) dist = std::min(dist, d.ff.d_cap);
    f3 -= sl.weight * dist;
  }
  c.f[2] = f3;
  c.f[3] = -c.capped_sep_tau;
  // Backing out, the target behind is where the motion goes: f5 stays.
  const bool f5_off = pref.orbiting || (pref.turning_round && !pref.reversing);
  c.f[4] = f5_off ? 0.0 : norm(c.pos_tau - pref.target) + pref.path_remaining;  // path to goal
}

Normalisation normalisationOf(const std::vector<Candidate>& cands, const AutoRvoParams& p) {
  Normalisation n;
  double* lo = n.lo;
  double* spread = n.spread;
  for (int t = 0; t < 5; ++t) {
    double mn = kInf, mx = -kInf;
    for (const Candidate& c : cands) {
      if (!c.feasible) continue;
      mn = std::min(mn, c.f[t]);
      mx = std::max(mx, c.f[t]);
    }
    lo[t] = p.normalize ? mn : 0.0;
    spread[t] = p.normalize ? std::max(mx - mn, std::max(p.normalize_floor, 1e-12)) : 1.0;
  }
  return n;
}

double weighedCost(Candidate& c, const Normalisation& n, const AutoRvoParams& p) {
  const double w[5] = {p.a, p.b, p.c, p.d, p.e};
  double F = 0.0;
  for (int t = 0; t < 5; ++t) {
    c.f_norm[t] = (c.f[t] - n.lo[t]) / n.spread[t];
    F += w[t] * c.f_norm[t];
  }
  c.cost = F;
  return F;
}

int cheapestCandidate(std::vector<Candidate>& cands, const AutoRvoParams& p) {
  const Normalisation n = normalisationOf(cands, p);
  double best = kInf;
  int chosen = -1;
  for (std::size_t k = 0; k < cands.size(); ++k) {
    Candidate& c = cands[k];
    if (!c.feasible) continue;
    const double F = weighedCost(c, n, p);
    if (F < best) {  // strict: the lowest index wins ties
      best = F;
      chosen = static_cast<int>(k);
    }
  }
  return chosen;
}

Choice chooseByCost(Decider& d) {
  Choice choice;
  choice.chosen = cheapestCandidate(d.S.cands, d.p);
  choice.pick = d.S.cands[static_cast<std::size_t>(choice.chosen)];
  return choice;
}

// [choice, beyond the paper] Continuous choice: the grid quantises the chosen (v, phi) to its
// spacing, which the validation metric sees every frame as velocity noise. Each halving tries
// the 8 neighbours of the current pick at the halved spacing inside the windows; a candidate
// must pass the same filter pass (rollout and the speed limit of every grid column its
// steering lies between, the more conservative) and is scored against the sampled set's
// normalisation, so a refined pick is never worse by the sampled cost and never unfiltered.
void refineChoice(Decider& d, const Preferred& pref, const SamplingBox& box,
                  const FilterOutcome& filter, Choice& choice) {
  const AutoRvoParams& p = d.p;
  Scratch& S = d.S;
  if (p.refine <= 0 || choice.fallback || choice.chosen < 0 || !(choice.pick.v > 1e-9) ||
      filter.stepped_back)
    return;
  const Normalisation norm_of_samples = normalisationOf(S.cands, p);
  const int nv = std::max(1, box.nv), nc = std::max(1, box.nc);
  double dv = nv > 1 ? (box.speed.hi - box.speed.lo) / (nv - 1) : 0.0;
  double ds = nc > 1 ? (box.steer.hi - box.steer.lo) / (nc - 1) : 0.0;
  if (!(dv > 0.0) && !(ds > 0.0)) return;
  Candidate best = choice.pick;
  // The speed limit between grid columns: the lowest of the columns within one spacing.
  auto limitNear = [&](double steer, double spacing) {
    double lim = S.column_limit[static_cast<std::size_t>(best.column)];
    for (int col = 0; col < nc && nc > 1; ++col)
      if (std::abs(gridValue(box.steer, col, nc) - steer) <= spacing + 1e-12)
        lim = std::min(lim, S.column_limit[static_cast<std::size_t>(col)]);
    return lim;
  };
  for (int it = 0; it < p.refine; ++it) {
    dv *= 0.5;
    ds *= 0.5;
    const Candidate centre = best;
    for (int a = -1; a <= 1; ++a)
      for (int b = -1; b <= 1; ++b) {
        if (a == 0 && b == 0) continue;
        Candidate c = centre;
        c.v = std::clamp(centre.v + a * dv, std::max(0.0, box.speed.lo), box.speed.hi);
        c.steer = std::clamp(centre.steer + b * ds, box.steer.lo, box.steer.hi);
        if (c.v == centre.v && c.steer == centre.steer) continue;
        if (c.v > limitNear(c.steer, 2.0 * ds) + 1e-9 && c.v > box.speed.lo + 1e-12) continue;
        if (!filterCandidate(d, box, c)) continue;
        costTerms(d, pref, c);
        if (weighedCost(c, norm_of_samples, p) < best.cost - 1e-12) best = c;
      }
  }
  if (best.v == choice.pick.v && best.steer == choice.pick.steer) return;
  choice.pick = best;
  choice.refined = true;
}

// [choice, beyond the paper] Unwinding the wheels: standing still, a vehicle keeps its steering
// (f2), and with the wheels locked its only arcs may swing the body into the neighbour beside
// it: two vehicles stood 50 s that way on dense-200 with free road ahead. Standing, the
// footprint does not move whatever the wheels do, so it turns them towards the steering nearest
// phi° whose slow forward arc (the window's top speed, wheels already there) passes the last
// filter pass; the next decisions drive off once they are there.
void unwindWheels(Decider& d, const Preferred& pref, const SamplingBox& box, Choice& choice) {
  const AutoRvoParams& p = d.p;
  const AgentType& T = d.T;
  if (!p.stand_unwind || d.ped || choice.fallback || pref.reversing || d.at_goal ||
      !(pref.v > 0.0) || !(d.s0.v == 0.0) || !(choice.pick.v == 0.0) || !(box.speed.hi > 0.0))
    return;
  const int n_probe = std::max(2, p.grid_phi);
  double best_gap = kInf;
  double target = kNaN;
  for (int j = 0; j <= n_probe; ++j) {
    // The grid over the whole steering range, then phi° itself.
    const double phi = j < n_probe ? -T.phi_max + 2.0 * T.phi_max * j / (n_probe - 1)
                                   : std::clamp(pref.phi, -T.phi_max, T.phi_max);
    if (std::abs(phi - pref.phi) >= best_gap) continue;
    AgentState from = d.s0;
    from.phi = phi;
    Candidate probe;
    probe.v = box.speed.hi;
    probe.steer = phi;
    double unused = 0.0;
    if (rollout(d, probe, true, unused, &from)) {
      best_gap = std::abs(phi - pref.phi);
      target = phi;
    }
  }
  if (std::isnan(target) || target == d.s0.phi) return;
  choice.unwind_steer = target;
  choice.pick.steer = std::clamp(target, box.steer.lo, box.steer.hi);
}

// Only a turn begun standing is remembered: a moving vehicle's turn round stays at
// turn_round_angle (kept to 90 degrees, a car that had overshot the bottleneck's gap looped wide
// round the wall's end).
bool rememberTurnRound(const Decider& d, const Preferred& pref) {
  return pref.turning_round && pref.round_from_standing && !pref.reversing && d.s0.v > -0.05;
}

// Controls that reach the chosen (v, phi) over tau, and the behaviour label.
Decision decisionFor(const Decider& d, const Preferred& pref, const Choice& choice) {
  const Candidate& pick = choice.pick;
  Decision out;
  out.controls = controlsFor(d, pick);
  const double turn = d.ped ? wrapAngle(pref.theta - d.s0.theta) : pref.phi;
  out.memory = AgentMemory{};
  out.memory.turning_round = rememberTurnRound(d, pref);
  if (pref.waited)
    out.behaviour = Behaviour::Wait;
  else if (pref.reversing || pick.v < 0.0)
    out.behaviour = Behaviour::Reverse;
  else if (turn > d.p.turn_label_threshold)
    out.behaviour = Behaviour::Left;
  else if (turn < -d.p.turn_label_threshold)
    out.behaviour = Behaviour::Right;
  else
    out.behaviour = Behaviour::Ahead;
  return out;
}

void fillInspection(const Decider& d, const DecisionSteps& s, const Decision& out,
                    Inspection& r) {
  const Scratch& S = d.S;
  const Agent& A = d.A;
  r = Inspection{};
  r.agent = A.id;
  r.pedestrian = d.ped;
  r.neighbour_range = d.nb.range;
  for (const Slot& sl : S.slots) {
    if (!sl.neighbour) continue;
    InspectedNeighbour n;
    n.obstacle = sl.obstacle;
    n.index = sl.index;
    n.id = sl.obstacle ? -1 : d.agent(sl).id;
    n.gap = sl.gap;
    n.margin = sl.margin;
    n.buffer = sl.buffer_now + sl.buffer_tau;
    n.type_weight = sl.weight;
    r.neighbours.push_back(n);
  }
  r.fan = s.fan.fan;
  r.free_width = s.fan.free_width;
  r.occlusions = S.occ;
  r.gaps = S.gaps;
  r.goal_direction = wrapAngle(d.s0.theta + s.fan.goal_rel);
  r.target = s.pref.target;
  r.path_remaining = s.fan.wp.remaining;
  r.orbit_breaker = s.pref.orbiting;
  r.reversing = s.pref.reversing;
  r.stepped_back = s.filter.stepped_back;
  r.stuck = out.memory.since_progress > 0.0 && out.memory.waits_for >= 0;
  r.since_progress = out.memory.since_progress;
  r.waits_for = out.memory.waits_for;
  r.makes_way_for = out.memory.makes_way_for;
  r.boxed_in = out.memory.boxed_in;
  r.unwind_steer = s.choice.unwind_steer;
  r.goal_free_now = s.kappa.free_now;
  r.detour = s.fan.pd.detour && !d.at_goal;
  r.chosen_gap = s.fan.pd.gap;
  r.preferred_direction = s.fan.d_abs;
  r.preferred_steer = d.ped ? s.pref.theta : s.pref.phi;
  r.free_distance = s.bounds.l;
  r.free_distance_heading = s.bounds.l_heading;
  r.v_max1 = s.bounds.v_max1;
  r.v_max2 = s.bounds.v_max2;
  r.v_max3 = s.bounds.v_max3;
  r.v_max = s.pref.v_max;
  r.preferred_speed = s.pref.v;
  r.occlusions_later = S.occ_later;
  r.gaps_later = S.gaps_later;
  r.goal_free_later = s.kappa.free_later;
  r.waited = s.kappa.waited;
  r.fell_in_behind = s.kappa.fell_in_behind;
  r.sped_up = s.kappa.sped_up;
  r.escaped = s.box.escaped;
  r.speed_window = s.box.speed;
  r.steer_window = s.box.steer;
  r.horizon = d.nb.horizon;
  for (const Candidate& c : S.cands) {
    InspectedCandidate ic;
    ic.v = c.v;
    ic.steer = c.steer;
    ic.v_limit = c.v_limit;
    ic.feasible = c.feasible;
    ic.reason = c.reason;
    ic.min_clearance = c.min_clearance;
    ic.position_tau = c.pos_tau;
    for (int t = 0; t < 5; ++t) {
      ic.f[t] = c.feasible ? c.f[t] : kNaN;
      ic.f_norm[t] = c.feasible ? c.f_norm[t] : kNaN;
    }
    ic.cost = c.feasible ? c.cost : kNaN;
    r.candidates.push_back(ic);
  }
  r.feasible_count = s.filter.feasible_count;
  r.chosen = s.choice.chosen;
  r.fallback = s.choice.fallback;
  r.relaxed = s.filter.relaxed;
  r.controls = out.controls;
  r.behaviour = out.behaviour;
}

}  // namespace arvo::autorvo
