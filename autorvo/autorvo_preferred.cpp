// AutoRVO steps 2-5 (spec 3.6): fan spaces and d°, the preferred steering, the speed bounds and
// the kappa rule, ending in the preferred velocity (docs/autorvo-method.md, "Step 2" to "Step 5").
#include <algorithm>
#include <cmath>

#include "autorvo/autorvo_steps.hpp"
#include "engine/core/kinematics.hpp"

namespace arvo::autorvo {

namespace {

// The neighbours' occlusions: obstacles as they stand, agent slot k as shapeOf(k) (now, at
// kappa, or with the leaders at kappa_follow).
template <class ShapeOf>
void castOcclusions(const Decider& d, const FanFrame& fan, std::vector<Occlusion>& out,
                    ShapeOf&& shapeOf) {
  out.clear();
  const std::size_t n_slots = d.nb.n_slots;
  for (std::size_t k = 0; k < n_slots; ++k) {
    const Slot& s = d.S.slots[k];
    if (!s.neighbour) continue;
    if (s.obstacle)
      addPolygonOcclusions(fan, d.polygon(s), static_cast<int>(k), out);
    else
      addShapeOcclusions(fan, shapeOf(k), static_cast<int>(k), out);
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Step 2. The goal direction h points at the next waypoint round the obstacles (the goal when it
// is in sight).

FanView fanAndPreferredDirection(Decider& d) {
  const AutoRvoParams& p = d.p;
  const Agent& A = d.A;
  const AgentType& T = d.T;
  Scratch& S = d.S;
  FanView v;
  v.wp = Waypoint{A.goal, 0.0, true};
  if (p.roadmap && !d.at_goal && static_cast<std::size_t>(A.type_index) < d.roadmaps->size())
    v.wp = (*d.roadmaps)[static_cast<std::size_t>(A.type_index)].next(d.apex, A.goal);
  const Vec2 to_goal = v.wp.point - d.apex;
  v.goal_dist = norm(to_goal);
  v.goal_rel = v.goal_dist > 1e-9 ? wrapAngle(angleOf(to_goal) - d.s0.theta) : 0.0;
  v.fan.apex = d.apex;
  v.fan.heading = d.s0.theta;
  v.fan.span = d.ped ? p.ped_fan_span : std::clamp(T.phi_max, 1e-3, kPi / 2);
  if (fanFollowsTarget(d, v)) {
    v.fan.heading = wrapAngle(d.s0.theta + v.goal_rel);
    v.fan_turned = true;
  }
  // Angles in the fan's frame (bit for bit the body's when the fan is about the heading).
  v.fan_goal_rel =
      v.fan_turned ? wrapAngle(v.goal_rel + d.s0.theta - v.fan.heading) : v.goal_rel;
  v.fan.range = d.nb.range;
  v.fan.cut = v.goal_dist + v.wp.remaining;
  v.free_width = p.sigma * T.width;
  // [choice, beyond the paper] The paper's d° passes a boundary point at half the agent's width:
  // the body then grazes it, the filter keeps it off, and it creeps behind (narrow-street's
  // standoff, docs/robustness.md). detour_clearance widens that line for h and the detours.
  v.pass_width = T.width + 2.0 * p.detour_clearance;
  castOcclusions(d, v.fan, S.occ, [&](std::size_t k) -> const PlacedShape& {
    return (*d.snap.shapes)[static_cast<std::size_t>(S.slots[k].index)];
  });
  buildFanGaps(v.fan, S.occ, v.free_width, S.gaps);
  v.pd = choosePreferredDirection(v.fan, S.gaps, v.fan_goal_rel, v.pass_width, p.right_bias);
  // An agent at its goal holds its heading. d_rel is relative to the body's heading.
  v.d_rel = d.at_goal ? 0.0
            : v.fan_turned ? wrapAngle(v.fan.heading + v.pd.rel - d.s0.theta)
                           : v.pd.rel;
  v.d_abs = wrapAngle(d.s0.theta + v.d_rel);
  return v;
}

// [choice, beyond the paper] A walker turns on the spot, so its fan need not stay about the
// heading it last chose: with its target behind (beyond the fan) it saw only the way ahead,
// detoured along a wall away from the gap its path ran through, and f5 then held it still
// (bottleneck: walkers stood at the wall, 8 m from the gap, for good). A standing walker's fan
// is then cast about the target's direction; a moving one keeps its heading's (a walker that
// just stepped back from a body in its way would turn into it again), and so does one with
// another walker within 1 m (two face to face turned to and fro into each other, dense-200).
// "obstacles" (the default) applies it only with a static obstacle among the neighbours: that
// is where a fan about the heading misled walkers, and in open space (the validation clips
// have no obstacles) the rule moved AutoRVO's entropy off the real walkers (SDD video2 @381,
// 4.759 -> 5.222 nats with "always"; docs/validation.md).
bool fanFollowsTarget(const Decider& d, const FanView& v) {
  const AutoRvoParams& p = d.p;
  if (!d.ped || p.ped_fan_follows_goal == PedFanFollows::Off || d.at_goal ||
      !(std::abs(d.s0.v) < 0.05) || !(std::abs(v.goal_rel) > v.fan.span))
    return false;
  constexpr double kWalkerClear = 1.0;  // m
  bool walker_near = false;
  bool obstacle_near = false;
  for (std::size_t k = 0; k < d.nb.n_slots && !walker_near; ++k) {
    const Slot& sl = d.S.slots[k];
    if (sl.obstacle) {
      obstacle_near = obstacle_near || sl.neighbour;
      continue;
    }
    walker_near = sl.type->motion == MotionModel::Pedestrian && sl.sep_now < kWalkerClear;
  }
  const bool applies = p.ped_fan_follows_goal == PedFanFollows::Always || obstacle_near;
  return applies && !walker_near;
}

// ---------------------------------------------------------------------------------------------
// Step 3.

SteeringPreference preferredSteering(Decider& d, const FanView& v) {
  SteeringPreference sp;
  sp.theta = d.s0.theta;
  if (d.ped) {
    sp.theta = v.d_abs;
    return sp;
  }
  sp.phi = steeringLawPhi(d, wrapAngle(v.d_rel));
  if (orbitBreaker(d, v)) {
    sp.phi = 0.0;
    sp.orbiting = true;
  }
  turnRound(d, v, sp);
  if (sp.turning_lock && !sp.orbiting) turnRoundLock(d, v, sp);
  return sp;
}

// [choice, beyond the paper] A goal inside the tightest turning circle on its side cannot be
// reached by steering towards it: the footprint centre circles it for good (the roundabout's
// tricycle orbited its goal for 70 s). Drive straight until the goal is outside that circle by
// less than the goal tolerance, then turn in.
bool orbitBreaker(const Decider& d, const FanView& v) {
  const AgentType& T = d.T;
  if (!d.p.orbit_breaker || d.at_goal || !(v.wp.remaining <= 0.0) ||
      !(std::tan(T.phi_max) > 1e-9))
    return false;
  const double radius = T.wheelbase / std::tan(T.phi_max);
  const double side = v.goal_rel >= 0.0 ? 1.0 : -1.0;
  const Vec2 fc = T.footprintCentre();
  const Vec2 turn_centre = poseOf(d.s0).apply(Vec2{0.0, side * radius});
  const double traced = std::hypot(fc.x, fc.y - side * radius);
  return norm(d.A.goal - turn_centre) < traced - d.A.goal_tolerance;
}

// [choice, beyond the paper] With its target far behind, any forward motion of a vehicle first
// moves it away: the distance term f5 then rates standing still best and outweighs v° (the
// bottleneck's bicycle stood beside the wall for 75 s with v° = 0.7 m/s). f5 is left out until
// the target is within turn_round_angle of the heading.
// A standing vehicle has only [0, a_max tau] to choose from: f5's few millimetres, stretched by
// the normalisation, then beat v° already from 90 degrees (traffic-1's tricycle stood 38 s with
// its goal 137 degrees behind). Standing, turn_round_standing_angle applies, and while it drives
// forward it goes on applying (AgentMemory::turning_round) until the target is within it: with
// the wider angle back once it moved, f5 stopped it again, and it crept in pulses. (Rolling
// backwards f5 stays: it is what stops the roll.)
void turnRound(const Decider& d, const FanView& v, SteeringPreference& sp) {
  const AutoRvoParams& p = d.p;
  const bool standing = std::abs(d.s0.v) < 0.05;
  const bool kept = d.A.memory.turning_round && d.s0.v > -0.05;
  const double round_angle = standing || kept
                                 ? std::min(p.turn_round_angle, p.turn_round_standing_angle)
                                 : p.turn_round_angle;
  if (!d.at_goal && std::abs(v.goal_rel) > round_angle) sp.turning_round = true;
  sp.round_from_standing = standing || kept;
  sp.turning_lock = sp.turning_round && std::abs(v.goal_rel) > p.turn_round_angle;
}

// Turning round, either lock gets there: the lock on the target's side, or the other when its
// arc has more free road by a wheelbase. Not pure pursuit of d°: with the target's side of the
// fan blocked (a wall beside it), d° is a detour straight ahead, and a car followed it away
// from its target for 20 s (intersection). (Not for a target between the two angles: there
// the goal's side is the way, and a body on that side is for backing out, reverse_static.)
void turnRoundLock(Decider& d, const FanView& v, SteeringPreference& sp) {
  const AgentType& T = d.T;
  const double lock = v.goal_rel >= 0.0 ? T.phi_max : -T.phi_max;
  sp.phi = arcFreeDistance(d, -lock) > arcFreeDistance(d, lock) + T.wheelbase ? -lock : lock;
}

// ---------------------------------------------------------------------------------------------
// Step 4. l = free distance of the whole shape along phi°'s arc (vehicles) or theta° (walkers).

SpeedBounds speedBounds(Decider& d, const SteeringPreference& sp) {
  const AutoRvoParams& p = d.p;
  const AgentType& T = d.T;
  SpeedBounds b;
  b.l_heading = freeDistanceAhead(d);
  b.l = d.ped ? pedFreeDistance(d, sp.theta) : arcFreeDistance(d, sp.phi);
  b.v_max1 =
      d.ped ? kInf : centripetalSpeedLimit(turningRadius(sp.phi, T.wheelbase), kGravity, p.mu);
  b.v_max2 = forwardBrakingLimit(d, b.l);
  b.v_max3 = T.v_max;
  b.v_max = std::min({b.v_max1, b.v_max2, b.v_max3});
  b.v_pref = p.pref_speed_factor * b.v_max;
  if (d.A.preferred_speed > 0.0)
    b.v_pref = p.track_preferred_speed ? std::min(d.A.preferred_speed, b.v_max)
                                       : std::min(b.v_pref, d.A.preferred_speed);
  return b;
}

// ---------------------------------------------------------------------------------------------
// Step 5. Neighbours extrapolated at their current (v, phi), the agent held still.

KappaOutcome kappaPrediction(Decider& d, const FanView& v) {
  const AutoRvoParams& p = d.p;
  Scratch& S = d.S;
  const std::size_t n_slots = d.nb.n_slots;
  KappaOutcome k;
  k.free_now = v.pd.goal_free;
  ensureShapes(S.later, n_slots);
  for (std::size_t n = 0; n < n_slots; ++n) {
    const Slot& s = S.slots[n];
    if (!s.neighbour || s.obstacle) continue;
    // The agent stands still, so a neighbour heading into it stops at contact instead of
    // passing through (otherwise oncoming traffic always looks "gone after kappa").
    double travel = std::max(0.0, s.state.v) * p.kappa;
    if (travel > 0.0) {
      const PlacedShape& now_shape = (*d.snap.shapes)[static_cast<std::size_t>(s.index)];
      travel = std::min(travel, rayDistance(now_shape, d.my_shape, unitFromAngle(s.state.theta),
                                            travel, S.mink));
    }
    const AgentState st = integrateArc(s.state, s.type->wheelbase, 1.0, s.state.phi, travel);
    placeShapeInto(s.type->shape, poseOf(st), S.later[n]);
  }
  castOcclusions(d, v.fan, S.occ_later,
                 [&](std::size_t n) -> const PlacedShape& { return S.later[n]; });
  buildFanGaps(v.fan, S.occ_later, v.free_width, S.gaps_later);
  k.free_later = goalDirectionFree(v.fan, S.gaps_later, v.fan_goal_rel, v.pass_width);
  if (!k.free_now && !k.free_later) k.fell_in_behind = fallInBehind(d, v);
  const bool at_goal = d.at_goal;
  k.waited = !at_goal && !k.free_now && (k.free_later || k.fell_in_behind);
  k.sped_up = !at_goal && k.free_now && !k.free_later && p.speedup != SpeedupRule::Off;
  return k;
}

// [choice, beyond the paper] Falling in behind: a car whose goal lies beyond its steering range,
// with a vehicle ahead going its way on that side, sees h blocked now and after kappa (the other
// keeps pace while this one is held still for only kappa), so it detoured the other way and was
// led off beside it (traffic-6: car 4 drove 8 s beside car 3 and ended 20 m off its route). Such
// neighbours (moving, heading within 60 degrees, ahead) are also extrapolated kappa_follow ahead;
// if h is free then, the car waits and turns in behind. Called with h blocked now and at kappa.
bool fallInBehind(Decider& d, const FanView& v) {
  const AutoRvoParams& p = d.p;
  Scratch& S = d.S;
  if (d.ped || d.at_goal || !(p.kappa_follow > p.kappa) ||
      !(std::abs(v.goal_rel) > v.fan.span))
    return false;
  const std::size_t n_slots = d.nb.n_slots;
  const Vec2 u = unitFromAngle(d.s0.theta);
  bool any_leader = false;
  ensureShapes(S.follow, n_slots);
  S.leads.assign(n_slots, 0);
  for (std::size_t k = 0; k < n_slots; ++k) {
    const Slot& s = S.slots[k];
    if (!s.neighbour || s.obstacle) continue;
    if (s.type->motion != MotionModel::Car || !(s.state.v > 0.5) ||
        dot(u, unitFromAngle(s.state.theta)) <= 0.5 ||
        dot(u, footprintCentreOf(*s.type, s.state) - d.centre) <= 0.0)
      continue;
    any_leader = true;
    S.leads[k] = 1;
    const AgentState st =
        integrateArc(s.state, s.type->wheelbase, 1.0, s.state.phi, s.state.v * p.kappa_follow);
    placeShapeInto(s.type->shape, poseOf(st), S.follow[k]);
  }
  if (!any_leader) return false;
  castOcclusions(d, v.fan, S.occ_follow, [&](std::size_t k) -> const PlacedShape& {
    return S.leads[k] ? S.follow[k] : S.later[k];
  });
  buildFanGaps(v.fan, S.occ_follow, v.free_width, S.gaps_follow);
  return goalDirectionFree(v.fan, S.gaps_follow, v.fan_goal_rel, v.pass_width);
}

// Does the footprint centre pass within `within` of the goal if the vehicle keeps speed v and
// steers towards the goal by its steering law (pure pursuit by default), its wheels turning at
// most phi_rate_max? Rolled out for twice the goal distance.
bool reachesGoalAt(const Decider& d, double v, double within) {
  const AgentType& T = d.T;
  SteeringQuery q;  // the agent's own steering law, at speed v
  q.wheelbase = T.wheelbase;
  q.v = v;
  q.phi_max = T.phi_max;
  q.lookahead_gain = d.p.k_la;
  q.lookahead_min = lookaheadMinFor(d.p, T);
  const auto law = steeringLaws()[static_cast<std::size_t>(d.p.steering_law)].fn;
  const double travel = 2.0 * norm(d.A.goal - d.centre);
  // Steps of one control interval, or longer at a crawl: at most 40 steps for any speed.
  const double dt = std::max(d.tau, travel / (40.0 * v));
  const int steps = static_cast<int>(std::ceil(travel / (v * dt)));
  AgentState st = d.s0;
  for (int k = 0; k < steps; ++k) {
    const Vec2 fc = footprintCentreOf(T, st);
    const Vec2 to = d.A.goal - fc;
    if (norm(to) <= within) return true;
    q.alpha = wrapAngle(std::atan2(to.y, to.x) - st.theta);
    st.phi += std::clamp(law(q) - st.phi, -T.phi_rate_max * dt, T.phi_rate_max * dt);
    st = integrateArc(st, T.wheelbase, 1.0, st.phi, v * dt);
  }
  return norm(d.A.goal - footprintCentreOf(T, st)) <= within;
}

bool goalWithinReach(const Decider& d, double to_goal) {
  const double v = std::max(0.0, d.s0.v);
  return to_goal - d.A.goal_tolerance <= v * d.p.reaction_time + v * v / (2.0 * kGravity * d.p.mu);
}

// [choice, beyond the paper] The speed at which the turn-in to the goal still works: at the
// current speed the wheels may turn too slowly to bring the footprint centre into the goal zone
// (a car at 2.7 m/s turning right passed its goal 2 m off and looped round, intersection). Within
// the reach v_max2 reserves (v' t_r + v'^2 / 2 mu g): no cap if the pursuit roll-out enters the
// zone at the window's top speed; else the largest of v' and a few fractions of it at which it
// does caps v° (and so the samples, as the arrival cap); none: no cap (the orbit breaker's case).
double turnInCap(const Decider& d, const FanView& v) {
  const double v0 = d.s0.v;
  // (Below a crawl of 0.3 m/s the wheels reach any lock before the car moves far.)
  if (!d.p.turn_in || d.ped || d.at_goal || !(v.wp.remaining <= 0.0) || !(v0 > 0.3)) return kInf;
  if (!goalWithinReach(d, norm(d.A.goal - d.centre))) return kInf;
  const double within = 0.9 * d.A.goal_tolerance;
  // Faster than now only if the turn-in works at the window's top too: a car that slowed for
  // it would otherwise speed up again once it works at the crawl, and miss.
  const double top = std::min(d.T.v_max, v0 + d.T.a_max * d.tau);
  if (reachesGoalAt(d, top, within)) return kInf;
  for (const double f : {1.0, 0.7, 0.5, 0.35, 0.25})
    if (reachesGoalAt(d, f * v0, within)) return f * v0;
  return kInf;
}

void turnWalkerPreference(Decider& d, Preferred& pref, double theta) {
  if (theta == pref.theta) return;
  pref.theta = theta;
  pref.l = pedFreeDistance(d, theta);
  pref.v_max = std::min(forwardBrakingLimit(d, pref.l), d.T.v_max);
  pref.v = std::min(pref.v, pref.v_max);
}

// [choice, beyond the paper] Real walkers' velocities change smoothly; the paper's walker heads
// for its fan direction at once, every control step. Here the preferred velocity relaxes
// towards the fan's as in the social-force model (Helbing and Molnar 1995, relaxation time
// about 0.5 s): v°e(theta°) := v' e(theta') + k (v° e(theta°) - v' e(theta')), k = 1 - exp(-tau /
// T). Waiting, arriving and standing walkers are left alone (their rules decide the speed).
bool relaxWalkerPreference(Decider& d, Preferred& pref) {
  const double T = d.p.ped_relaxation_time;
  if (!d.ped || !(T > 0.0) || pref.waited || d.at_goal || !(pref.v > 1e-3)) return false;
  const double k = 1.0 - std::exp(-d.tau / T);
  const Vec2 now = unitFromAngle(d.s0.theta) * d.s0.v;
  const Vec2 want = unitFromAngle(pref.theta) * pref.v;
  const Vec2 relaxed = now + (want - now) * k;
  const double speed = norm(relaxed);
  if (!(speed > 1e-3)) return false;
  turnWalkerPreference(d, pref, angleOf(relaxed));
  pref.v = std::min(speed, pref.v_max);
  return true;
}

Preferred preferredVelocity(const Decider& d, const FanView& v, const SteeringPreference& sp,
                            const SpeedBounds& b, const KappaOutcome& k) {
  const AutoRvoParams& p = d.p;
  const AgentType& T = d.T;
  Preferred pref;
  pref.phi = sp.phi;
  pref.theta = sp.theta;
  pref.target = v.wp.point;
  pref.path_remaining = v.wp.remaining;
  pref.goal_rel = v.goal_rel;
  pref.v_max = b.v_max;
  pref.l = b.l;
  pref.waited = k.waited;
  pref.orbiting = sp.orbiting;
  pref.turning_round = sp.turning_round;
  pref.round_from_standing = sp.round_from_standing;
  pref.v = b.v_pref;
  if (k.waited) {
    pref.v = 0.0;
  } else if (k.sped_up) {
    pref.v = p.speedup == SpeedupRule::VMax ? b.v_max : std::min(b.v_max3, d.s0.v + T.a_max * d.tau);
  }
  // Arrive instead of overshooting: v° never exceeds the speed that stops inside the goal zone.
  const double centre_goal = norm(pref.target - d.centre) + v.wp.remaining;
  pref.arrival_cap = std::sqrt(2.0 * p.arrival_decel * T.b_max *
                               std::max(0.0, centre_goal - 0.5 * d.A.goal_tolerance));
  pref.arrival_cap = std::min(pref.arrival_cap, turnInCap(d, v));
  pref.v = std::min(pref.v, pref.arrival_cap);
  if (d.at_goal) pref.v = 0.0;
  return pref;
}

}  // namespace arvo::autorvo
