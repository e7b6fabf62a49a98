// AutoRVO step 7 (spec 3.6): the collision filter, its levels and its fallback
// (docs/autorvo-method.md, "Step 7").
#include <algorithm>
#include <cmath>

#include "autorvo/autorvo_steps.hpp"
#include "engine/core/kinematics.hpp"

namespace arvo::autorvo {

namespace {

constexpr double kCullSlack = 1e-6;  // m: far above the rounding of the poses compared

// Separation slot sl must keep at check k (m).
double requiredFor(const Decider& d, const Slot& sl, std::size_t k, bool backward,
                   bool use_buffer, bool hold) {
  const AutoRvoParams& p = d.p;
  const double ramp = std::min(1.0, d.S.times[k] / d.tau);
  // Backing up keeps reverse_margin more (never more than the room it has now): two agents may
  // start backing towards each other in the same instant.
  const double back = backward ? p.reverse_margin : 0.0;
  // Set while a walker steps back: a walker beside it may turn in the same instant, and its
  // turned shape is not the one checked (two walkers face to face turned into each other,
  // 3.3 cm, in the soak scene). Such a neighbour is then kept apart as the disc its turns sweep.
  const double turn = d.ff.guard_turns && !sl.obstacle &&
                              sl.type->motion == MotionModel::Pedestrian
                          ? turnSweepGrowth(*sl.type)
                          : 0.0;
  // hold: inside the margin already, only "never closer than now" is asked.
  return turn + (hold ? std::min(sl.margin, sl.sep_now - kHoldSlack)
                      : sl.margin + std::min((use_buffer ? sl.buffer_now + ramp * sl.buffer_tau
                                                         : 0.0) +
                                                 back,
                                             use_buffer || back > 0.0 ? sl.buffer_cap : 0.0));
}

// Requirements of one filter pass, [(backward * nt + k) * n_slots + n]: every candidate asks the
// same ones.
void fillRequired(Decider& d, bool use_buffer, bool hold) {
  Scratch& S = d.S;
  const std::size_t nt = d.nb.nt, n_slots = d.nb.n_slots;
  for (int backward = 0; backward < 2; ++backward)
    for (std::size_t k = 0; k < nt; ++k)
      for (std::size_t n = 0; n < n_slots; ++n)
        S.required[(static_cast<std::size_t>(backward) * nt + k) * n_slots + n] =
            requiredFor(d, S.slots[n], k, backward == 1, use_buffer, hold);
}

// Slots no candidate can come near in a pass: at every check their bounding circle is farther
// from the start's than any requirement plus the farthest the agent's can have moved by then
// (|v| <= the largest speed of the window or now, |curvature| <= tan(phi_max) / L; a walker's
// body may have turned anyway). Such a slot can neither reject a candidate nor lower f4 below its
// cap, so an early-exit pass leaves it out.
void findNearSlots(Decider& d) {
  Scratch& S = d.S;
  const AgentType& T = d.T;
  const FilterFrame& ff = d.ff;
  const FastShape& my_template = *d.my_template;
  const std::size_t nt = d.nb.nt, n_slots = d.nb.n_slots, stride = d.nb.stride;
  S.near.clear();
  S.far.assign(n_slots, 0);
  for (std::size_t n = 0; n < n_slots; ++n) {
    const Slot& sl = S.slots[n];
    bool far = !d.exact_clearance;
    for (std::size_t k = 0; k < nt && far; ++k) {
      const FastShape& other = sl.obstacle ? (*d.ofast)[static_cast<std::size_t>(sl.index)]
                                           : S.future_fast[n * stride + 1 + k];
      const double path = ff.v_bound * S.times[k];
      const double turn = d.ped ? 2.0 * ff.bound_offset
                                : ff.bound_offset *
                                      std::min(2.0, path * std::tan(T.phi_max) / T.wheelbase);
      double need = std::max(S.required[k * n_slots + n], S.required[(nt + k) * n_slots + n]);
      if (k == d.nb.k_tau && sl.neighbour) need = std::max(need, ff.d_cap);
      const double lim = need + my_template.bound.r + other.bound.r + path + turn + kCullSlack;
      const Vec2 dv = ff.start_bound_centre - other.bound.c;
      far = lim <= 0.0 || dot(dv, dv) > lim * lim;
    }
    S.far[n] = far ? 1 : 0;
    if (!far) S.near.push_back(n);
  }
}

// True when the body's bounding circle, somewhere within `drift` of `centre` at check k, keeps
// every near slot farther than its requirement: the check cannot reject the candidate.
inline bool nearSlotsClear(const Decider& d, std::size_t k, const double* required_at,
                           Vec2 centre, double drift) {
  const Scratch& S = d.S;
  const std::size_t n_slots = d.nb.n_slots, stride = d.nb.stride;
  const double* required = required_at + k * n_slots;
  const double my_r = d.my_template->bound.r;
  for (const std::size_t n : S.near) {
    const Slot& sl = S.slots[n];
    const FastShape& other = sl.obstacle ? (*d.ofast)[static_cast<std::size_t>(sl.index)]
                                         : S.future_fast[n * stride + 1 + k];
    // |centre - other| - radii - drift > required, squared.
    const double lim = required[n] + my_r + other.bound.r + drift;
    const Vec2 dv = centre - other.bound.c;
    if (!(lim <= 0.0 || dot(dv, dv) > lim * lim)) return false;
  }
  return true;
}

}  // namespace

// Neighbours roll along their current arcs; their shapes at the check times are shared by every
// candidate.
void prepareFilter(Decider& d, const SamplingBox& box) {
  Scratch& S = d.S;
  const std::size_t n_slots = d.nb.n_slots, nt = d.nb.nt, stride = d.nb.stride;
  S.centre_tau.resize(n_slots);
  for (std::size_t s = 0; s < n_slots; ++s) {
    const Slot& sl = S.slots[s];
    if (sl.obstacle) continue;
    const FastShape& tpl = (*d.templates)[static_cast<std::size_t>(d.agent(sl).type_index)];
    const double tan_phi = std::tan(sl.state.phi);
    for (std::size_t k = 0; k < nt; ++k) {
      const AgentState st =
          sl.braking ? brakingPose(sl, tan_phi, S.times[k])
                     : integrateArcTan(sl.state, sl.type->wheelbase, sl.state.v, sl.state.phi,
                                       tan_phi, S.times[k]);
      placeFast(tpl, poseOf(st), S.future_fast[s * stride + 1 + k]);
      if (k == d.nb.k_tau) S.centre_tau[s] = footprintCentreOf(*sl.type, st);
    }
  }
  FilterFrame& ff = d.ff;
  ff.d_cap = d.ped ? d.p.d_cap_pedestrian : d.p.d_cap_vehicle;
  // After tau the body moves along one arc: arc length dist, heading change 2h = dist tan(phi)
  // / L. Its bounding-circle centre is then within |dist| (|h| + h^2 / 6) + 2 |o| |h| of
  // c_tau + dist u_tau (c_tau the centre and u_tau the heading at tau, o the centre's offset in
  // the body: the chord turns by h and shortens by sinc(h), the offset turns by 2h). A check
  // whose every slot is farther than its requirement from that disc cannot reject the
  // candidate, so the filter skips it without integrating or placing the body.
  ff.bound_offset = norm(d.my_template->bound.c);
  S.required.resize(2 * nt * n_slots);
  ff.v_bound = std::max({std::abs(d.s0.v), std::abs(box.speed.lo), std::abs(box.speed.hi)}) *
               (1.0 + 1e-9);
  ff.start_bound_centre = poseOf(d.s0).apply(d.my_template->bound.c);
  ff.start_offset = ff.start_bound_centre - d.s0.p;
  ff.guard_turns = false;
}

void beginFilterPass(Decider& d, bool use_buffer, bool hold) {
  fillRequired(d, use_buffer, hold);
  findNearSlots(d);
}

namespace {

RolloutCarry startRollout(const Decider& d, const Candidate& c, const AgentState* from) {
  RolloutCarry r;
  r.required_at = d.S.required.data() + (c.v < 0.0 ? d.nb.nt * d.nb.n_slots : 0);
  r.s = from != nullptr ? *from : d.s0;
  r.s_tau = r.s;
  return r;
}

// Checks [first, last) of a rollout's order: the n_sub sub-steps up to tau in time order, then
// the checks after tau (an early-exit pass takes them from the horizon backwards, where a
// candidate that will collide usually does; any order gives the same verdict). Returns false
// at the first violation when early_exit (the clearances in r are then partial). f4_sum gains
// the capped separations at tau.
bool rolloutChecks(Decider& d, const Candidate& c, RolloutCarry& r, std::size_t first,
                   std::size_t last, bool early_exit, double& f4_sum) {
  const AutoRvoParams& p = d.p;
  Scratch& S = d.S;
  const AgentType& T = d.T;
  const AgentState& s0 = d.s0;
  const FilterFrame& ff = d.ff;
  const FastShape& my_template = *d.my_template;
  const std::size_t nt = d.nb.nt, n_slots = d.nb.n_slots, stride = d.nb.stride;
  const std::size_t k_tau = d.nb.k_tau;
  const int n_sub = d.n_sub;
  const double tau = d.tau, d_cap = ff.d_cap, bound_offset = ff.bound_offset;
  const bool exact_clearance = d.exact_clearance;
  const double* required_at = r.required_at;
  // Only an early-exit pass can skip work: it needs feasibility and f4, not the clearances.
  const bool cull = early_exit && !exact_clearance;
  const std::size_t n_before = static_cast<std::size_t>(n_sub);
  Controls u;
  if (first < n_before) u = controlsFor(d, c);
  for (std::size_t step = first; step < last; ++step) {
    const std::size_t k = step < n_before || !cull ? step : nt - 1 - (step - n_before);
    AgentState st;
    if (k < static_cast<std::size_t>(n_sub)) {
      r.s = stepAgent(T, r.s, u, d.dt_sub);
      st = r.s;
      if (k == k_tau) r.s_tau = r.s;
      // Before tau the pose is known; the body's bounding-circle centre is then within
      // |o| |turn| of p + (its offset at the start).
      if (cull && k != k_tau) {
        const double drift =
            bound_offset * std::min(2.0, std::abs(wrapAngle(r.s.theta - s0.theta))) + kCullSlack;
        if (nearSlotsClear(d, k, required_at, r.s.p + ff.start_offset, drift)) continue;
      }
    } else {
      const AgentState& s_tau = r.s_tau;
      const double dt = S.times[k] - tau;
      double dist;  // signed arc length from the pose at tau (m)
      if (p.brake_after_tau) {
        // A backward motion slows at the reverse gear's throttle rate (engine/core/kinematics).
        const double speed = std::abs(s_tau.v);
        const double decel = s_tau.v < 0.0 ? T.a_max : T.b_max;
        const double tt = std::min(dt, speed / decel);
        dist = std::copysign(speed * tt - 0.5 * decel * tt * tt, s_tau.v);
      } else {
        dist = s_tau.v * dt;
      }
      if (cull) {
        const double h = std::abs(dist) * r.half_turn_per_metre;
        const double drift =
            std::abs(dist) * (h + h * h / 6.0) + 2.0 * bound_offset * h + kCullSlack;
        if (nearSlotsClear(d, k, required_at, r.centre_tau_bound + dist * r.heading_tau, drift))
          continue;
      }
      if (!r.tan_tau_known) {
        r.tan_tau = std::tan(s_tau.phi);
        r.tan_tau_known = true;
      }
      st = p.brake_after_tau ? integrateArcTan(s_tau, T.wheelbase, 1.0, s_tau.phi, r.tan_tau, dist)
                             : integrateArcTan(s_tau, T.wheelbase, s_tau.v, s_tau.phi, r.tan_tau, dt);
    }
    placeFast(my_template, poseOf(st), S.me);
    if (k == k_tau && cull) {
      r.centre_tau_bound = S.me.bound.c;
      r.heading_tau = unitFromAngle(r.s_tau.theta);
      r.tan_tau = std::tan(r.s_tau.phi);
      r.tan_tau_known = true;
      r.half_turn_per_metre = 0.5 * std::abs(r.tan_tau) / T.wheelbase;
    }
    // An early-exit pass visits only the slots some candidate can come near, except at tau,
    // where f4 adds d_cap for the others in slot order, as the full loop would.
    const bool all_slots = !cull || k == k_tau;
    const std::size_t visits = all_slots ? n_slots : S.near.size();
    for (std::size_t a = 0; a < visits; ++a) {
      const std::size_t n = all_slots ? a : S.near[a];
      const Slot& sl = S.slots[n];
      const double required = required_at[k * n_slots + n];
      const FastShape& other = sl.obstacle ? (*d.ofast)[static_cast<std::size_t>(sl.index)]
                                           : S.future_fast[n * stride + 1 + k];
      const bool f4_term = k == k_tau && sl.neighbour;
      if (cull && S.far[n]) {
        if (f4_term) f4_sum += d_cap;
        continue;
      }
      if (cull) {
        // Bounding circles apart by more than `need` (below): that is all the pass needs to
        // know. Squared, with 1 nm to spare over the rounding of the form below.
        const double lim = (f4_term ? std::max(d_cap, required) : required) + S.me.bound.r +
                           other.bound.r + 1e-9;
        const Vec2 dv = S.me.bound.c - other.bound.c;
        if (lim <= 0.0 || dot(dv, dv) > lim * lim) {
          if (f4_term) f4_sum += d_cap;
          continue;
        }
      }
      const double lower = fastNorm(S.me.bound.c - other.bound.c) - S.me.bound.r - other.bound.r;
      // Values above `need` only have to be known as "above": the margin for the filter, the cap
      // at tau for f4. An inspection asks for exact clearances in the filter pass; the fallback
      // compares clearances beyond the margin as these bounds in either case, so the inspector
      // shows the choice the simulation makes.
      const double need = exact_clearance && early_exit ? kInf
                          : f4_term                      ? std::max(d_cap, required)
                                                         : required;
      double sep = lower;
      if (lower <= need) {
        sep = sl.obstacle ? fastPolygonSeparation(S.me, other, d.polygon(sl), need)
                          : fastSeparation(S.me, other, need);
      }
      if (f4_term) f4_sum += std::min(sep, d_cap);
      r.min_clear = std::min(r.min_clear, sep - required);
      if (sl.obstacle) r.min_clear_obst = std::min(r.min_clear_obst, sep - required);
      if (sep <= required) {
        r.ok = false;
        if (early_exit) return false;
      }
    }
  }
  return true;
}

void storeClearances(const RolloutCarry& r, Candidate& c) {
  c.min_clearance = r.min_clear;
  c.min_clearance_obstacles = r.min_clear_obst;
}

}  // namespace

// Rolls candidate c out: tau under its controls (the world's integrator), then maximum braking
// along the arc reached (or holding it, brake_after_tau off). Returns true when every check
// keeps separation > required; fills min_clearance, pos_tau and the f4 sum. early_exit stops at
// the first violation (min_clearance is then partial).
bool rollout(Decider& d, Candidate& c, bool early_exit, double& f4_sum, const AgentState* from) {
  RolloutCarry r = startRollout(d, c, from);
  f4_sum = 0.0;
  const bool passed = rolloutChecks(d, c, r, 0, d.nb.nt, early_exit, f4_sum);
  storeClearances(r, c);
  if (!passed) return false;
  c.pos_tau = footprintCentreOf(d.T, r.s_tau);
  return r.ok;
}

namespace {

// The speed filter: false (reason SpeedLimit) when c is faster than its column allows.
bool passesSpeedLimits(const Decider& d, const SamplingBox& box, Candidate& c) {
  const Scratch& S = d.S;
  c.feasible = false;
  c.reason = RejectReason::None;
  c.min_clearance = kNaN;
  c.v_limit = S.column_limit[static_cast<std::size_t>(c.column)];
  // The strongest braking available is always allowed: it is the only way down to v_max.
  if (c.v > c.v_limit + 1e-9 && c.v > box.speed.lo + 1e-12) {
    c.reason = RejectReason::SpeedLimit;
    return false;
  }
  // Backward: the slowest backward speed reachable (speed.hi) is always allowed.
  if (c.v < -S.column_back_limit[static_cast<std::size_t>(c.column)] - 1e-9 &&
      c.v < box.speed.hi - 1e-12) {
    c.reason = RejectReason::SpeedLimit;
    return false;
  }
  return true;
}

}  // namespace

bool filterCandidate(Decider& d, const SamplingBox& box, Candidate& c) {
  if (!passesSpeedLimits(d, box, c)) return false;
  double f4_sum = 0.0;
  if (!rollout(d, c, true, f4_sum)) {
    c.reason = RejectReason::Collision;
    return false;
  }
  c.feasible = true;
  c.capped_sep_tau = f4_sum;
  return true;
}

namespace {

// Finishes the rollout the lazy pass stopped at tau; true when candidate k is feasible.
bool finishCandidate(Decider& d, std::size_t k) {
  Scratch& S = d.S;
  Candidate& c = S.cands[k];
  if (!S.pending[k]) return c.feasible;
  S.pending[k] = 0;
  RolloutCarry& r = S.carry[k];
  double f4_after_tau = 0.0;  // f4 is complete at tau
  const bool passed = rolloutChecks(d, c, r, static_cast<std::size_t>(d.n_sub), d.nb.nt, true,
                                    f4_after_tau);
  storeClearances(r, c);
  if (!passed) {
    c.reason = RejectReason::Collision;
    return false;
  }
  c.feasible = true;
  return true;
}

void finishAllPending(Decider& d) {
  for (std::size_t k = 0; k < d.S.pending.size(); ++k) finishCandidate(d, k);
}

// Among the candidates that passed up to tau and are not known to fail (S.order), the one
// with the smallest key (the largest when `largest`; the lowest index on ties) that is
// feasible, finishing rollouts until one is; -1 when none is. A linear scan per rollout
// finished: cheaper than sorting when few are needed, and the rollouts dominate when many are.
template <class Key>
int extremeFeasible(Decider& d, bool largest, Key key) {
  const Scratch& S = d.S;
  for (;;) {
    int best = -1;
    double best_key = 0.0;
    for (const int k : S.order) {
      const std::size_t i = static_cast<std::size_t>(k);
      if (!S.pending[i] && !S.cands[i].feasible) continue;  // known to fail
      const double v = key(S.cands[i]);
      if (best < 0 || (largest ? v > best_key : v < best_key)) {
        best = k;
        best_key = v;
      }
    }
    if (best < 0 || finishCandidate(d, static_cast<std::size_t>(best))) return best;
  }
}

// One filter level over S.cands with every rollout stopped at tau, then finished only where
// step 8 can tell (autorvo_steps.hpp, filterCandidates). Returns the feasible candidates known.
int lazyPass(Decider& d, const Preferred& pref, const SamplingBox& box) {
  Scratch& S = d.S;
  const AutoRvoParams& p = d.p;
  const std::size_t n = S.cands.size();
  const std::size_t n_before = static_cast<std::size_t>(d.n_sub);
  S.carry.resize(n);
  S.order.clear();
  bool finite = true;
  for (std::size_t k = 0; k < n; ++k) {
    Candidate& c = S.cands[k];
    if (!passesSpeedLimits(d, box, c)) continue;
    RolloutCarry& r = S.carry[k] = startRollout(d, c, nullptr);
    double f4_sum = 0.0;
    if (!rolloutChecks(d, c, r, 0, n_before, true, f4_sum)) {
      storeClearances(r, c);
      c.reason = RejectReason::Collision;
      continue;
    }
    c.capped_sep_tau = f4_sum;
    c.pos_tau = footprintCentreOf(d.T, r.s_tau);
    costTerms(d, pref, c);
    for (double f : c.f) finite = finite && std::isfinite(f);
    S.pending[k] = 1;
    S.order.push_back(static_cast<int>(k));
  }
  const auto countFeasible = [&S] {
    int count = 0;
    for (const Candidate& c : S.cands) count += c.feasible ? 1 : 0;
    return count;
  };
  // Orders over non-finite terms are not orders: decide as the full pass.
  if (!finite) {
    finishAllPending(d);
    return countFeasible();
  }
  // The normalisation's minimum and maximum of each weighted term over the feasible set.
  const double w[5] = {p.a, p.b, p.c, p.d, p.e};
  for (int t = 0; t < 5 && p.normalize; ++t) {
    if (w[t] == 0.0) continue;  // its normalised value is multiplied by 0 whatever it is
    const auto term = [t](const Candidate& c) { return c.f[t]; };
    if (extremeFeasible(d, false, term) < 0) return 0;  // every rollout finished: none passes
    extremeFeasible(d, true, term);
  }
  // The argmin of F, lowest index on ties (as cheapestCandidate).
  const Normalisation norm = normalisationOf(S.cands, p);
  for (const int k : S.order) weighedCost(S.cands[static_cast<std::size_t>(k)], norm, p);
  extremeFeasible(d, false, [](const Candidate& c) { return c.cost; });
  return countFeasible();
}

// Levels 1-3 over the current S.cands (Level 1: margin plus prediction buffer. Level 2, relaxed:
// the margin only, so the buffer stays a soft requirement. Level 2b, hold: an agent already
// inside some margin keeps every separation at least where it is, and the cost still chooses;
// this lets it slide or back away instead of freezing.)
int filterLevels(Decider& d, const Preferred& pref, const SamplingBox& box, bool& relaxed_out) {
  Scratch& S = d.S;
  // An inspection shows every candidate's verdict: it rolls all of them out in full.
  const bool lazy = !d.exact_clearance;
  auto pass = [&](bool use_buffer, bool hold) {
    beginFilterPass(d, use_buffer, hold);
    S.pending.assign(S.cands.size(), 0);
    if (lazy) return lazyPass(d, pref, box);
    int count = 0;
    for (Candidate& c : S.cands) {
      if (!filterCandidate(d, box, c)) continue;
      ++count;
      costTerms(d, pref, c);
    }
    return count;
  };
  relaxed_out = false;
  int count = pass(true, false);
  if (count == 0 && d.p.prediction_buffer > 0.0) {
    relaxed_out = true;
    count = pass(false, false);
  }
  if (count == 0 && d.p.hold_level) {
    relaxed_out = true;
    count = pass(false, true);
  }
  return count;
}

}  // namespace

FilterOutcome filterCandidates(Decider& d, const Preferred& pref, const SamplingBox& box) {
  FilterOutcome out;
  out.feasible_count = filterLevels(d, pref, box, out.relaxed);
  stepBack(d, pref, box, out);
  return out;
}

// [choice, beyond the paper] Stepping back: the walker's window is theta° +- 90 degrees, so one
// pinned against a car across it (a wall or another agent beside) can only stand, and the car
// boxed in behind it waits for it: both stood 80 s at the bottleneck's wall end. When no moving
// sample passes, the walker samples the whole circle (moving samples only, the grid turned by
// half a column off theta°) and keeps the result if one of them passes.
bool stepBack(Decider& d, const Preferred& pref, const SamplingBox& box, FilterOutcome& out) {
  const AutoRvoParams& p = d.p;
  Scratch& S = d.S;
  if (!d.ped || !p.ped_step_back || pref.waited || d.at_goal || !(pref.v > 0.0) ||
      !(box.speed.hi > 0.0) || walkerTurnLimit(d) < p.ped_heading_span)
    return false;  // (ped_turn accel at speed: the whole circle is not reachable)
  finishAllPending(d);  // which moving samples pass, all of them
  for (const Candidate& c : S.cands)
    if (c.feasible && c.v > 1e-9) return false;  // a moving sample passed
  const int nv = box.nv, nc = box.nc;
  std::swap(S.cands, S.kept_cands);
  S.kept_limit = S.column_limit;
  const FilterOutcome kept = out;
  S.cands.clear();
  for (int iv = 0; iv < nv; ++iv) {
    const double v = gridValue(box.speed, iv, nv);
    if (!(v > 1e-9)) continue;
    for (int ic = 0; ic < nc; ++ic) {
      Candidate c;
      c.v = v;
      c.steer = wrapAngle(pref.theta + 2.0 * kPi * (ic + 0.5) / nc - kPi);
      c.column = ic;
      S.cands.push_back(c);
    }
  }
  for (int col = 0; col < nc; ++col) {
    const double heading = wrapAngle(pref.theta + 2.0 * kPi * (col + 0.5) / nc - kPi);
    S.column_limit[static_cast<std::size_t>(col)] = std::min(
        forwardBrakingLimit(d, pedFreeDistance(d, heading)),
        d.T.v_max);
  }
  d.ff.guard_turns = p.ped_turn_guard;
  out.feasible_count = filterLevels(d, pref, box, out.relaxed);
  d.ff.guard_turns = false;
  if (out.feasible_count > 0) {
    out.stepped_back = true;
    return true;
  }
  std::swap(S.cands, S.kept_cands);
  std::swap(S.column_limit, S.kept_limit);
  out = kept;
  return false;
}

// Nothing keeps the margin: take the safest candidate over the whole horizon (margin only,
// neighbours braking). Static obstacles come first: candidates that stay off every obstacle beat
// the others, and among those overlapping one, less overlap wins. Then the largest minimum
// clearance; within 1 cm of the best, the slowest (hardest braking), then the lowest index.
Choice safestCandidate(Decider& d, const SamplingBox& box) {
  Scratch& S = d.S;
  const std::size_t n_slots = d.nb.n_slots, nt = d.nb.nt, stride = d.nb.stride;
  Choice choice;
  choice.fallback = true;
  // In an emergency the neighbours are assumed to brake too (each agent without a safe sample
  // brakes; holding speed into a conflict is the unlikely case), so fleeing forward from a
  // neighbour behind is not mistaken for safety.
  for (std::size_t sl_i = 0; sl_i < n_slots; ++sl_i) {
    const Slot& sl = S.slots[sl_i];
    if (sl.obstacle) continue;
    const FastShape& tpl = (*d.templates)[static_cast<std::size_t>(d.agent(sl).type_index)];
    const double tan_phi = std::tan(sl.state.phi);
    for (std::size_t k = 0; k < nt; ++k)
      placeFast(tpl, poseOf(brakingPose(sl, tan_phi, S.times[k])),
                S.future_fast[sl_i * stride + 1 + k]);
  }
  // A window that spans both directions (backing, or just out of reverse) holds no exact stop on
  // the grid. Without it a boxed-in vehicle takes the grid speed nearest zero, forward then
  // back, and the unequal steps ratchet it into a neighbour (0.13 m in 35 s on the roundabout).
  // Only the emergency gets it: as an ordinary sample it wins on f2 and stalls manoeuvres.
  if (box.speed.lo < 0.0 && box.speed.hi > 0.0) {
    Candidate c;
    c.v = 0.0;
    c.steer = d.ped ? d.s0.theta : std::clamp(d.s0.phi, box.steer.lo, box.steer.hi);
    c.column = box.nc + 1;
    c.v_limit = S.column_limit[static_cast<std::size_t>(c.column)];
    S.cands.push_back(c);
  }
  double best_obst = -kInf;
  fillRequired(d, false, false);
  for (Candidate& c : S.cands) {
    double unused = 0.0;
    rollout(d, c, false, unused);
    best_obst = std::max(best_obst, std::min(0.0, c.min_clearance_obstacles));
  }
  double best = -kInf;
  for (const Candidate& c : S.cands)
    if (std::min(0.0, c.min_clearance_obstacles) >= best_obst - 1e-9)
      best = std::max(best, c.min_clearance);
  int chosen = -1;
  for (std::size_t k = 0; k < S.cands.size(); ++k) {
    const Candidate& c = S.cands[k];
    if (std::min(0.0, c.min_clearance_obstacles) < best_obst - 1e-9) continue;
    if (c.min_clearance < best - 0.01) continue;
    if (chosen < 0 || std::abs(c.v) < std::abs(S.cands[static_cast<std::size_t>(chosen)].v))
      chosen = static_cast<int>(k);
  }
  choice.chosen = chosen;
  choice.pick = S.cands[static_cast<std::size_t>(chosen)];
  return choice;
}

}  // namespace arvo::autorvo
