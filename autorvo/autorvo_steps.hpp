// AutoRVO's decision step by step (internal to autorvo/ and its tests). AutoRvoMethod::decide
// (autorvo.cpp) builds a Decider for one agent and calls the steps of spec 3.6 in order; each
// step is a function with its own input and output structs, so a test can run it alone on a
// constructed situation. docs/autorvo-method.md has a section per step and names the functions.
//
// The rules beyond the paper are each one function, called from the step they belong to (marked
// "rule" below): removing a rule is deleting its call and its function.
//
// Seams for mechanisms that change a decision from outside the paper's steps (liveness): the
// preferred velocity after step 5 (Preferred), the candidate set before step 7 (Scratch::cands)
// and the choice after step 8 (Choice). A candidate added at the second seam must lie inside
// SamplingBox::speed (prepareFilter bounds the filter's culling by it; widen the box first
// otherwise) and carry a column of Scratch::column_limit / column_back_limit.
//
// Files: autorvo_context.cpp (Prepared, Decider, shared geometry and free-road queries),
// autorvo_neighbourhood.cpp (step 1), autorvo_preferred.cpp (steps 2-5), autorvo_backing.cpp
// (backing out and head-on standoffs, end of step 5), autorvo_sampling.cpp (step 6),
// autorvo_filter.cpp (step 7 and its fallback), autorvo_choice.cpp (step 8, unwinding, step 9,
// the inspection record).
#pragma once
#include <array>
#include <cstddef>
#include <limits>
#include <vector>

#include "autorvo/autorvo.hpp"
#include "autorvo/fan_space.hpp"
#include "autorvo/inspection.hpp"
#include "autorvo/liveness.hpp"
#include "autorvo/neighbours.hpp"
#include "autorvo/speed_bounds.hpp"
#include "engine/core/geometry.hpp"
#include "engine/core/roadmap.hpp"
#include "engine/core/world.hpp"

namespace arvo::autorvo {

inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// m: "no closer than now" tolerates this much, so a still pose (same numbers) passes; small
/// enough that repeated holds cannot ratchet into contact (1e-6 m per control step).
inline constexpr double kHoldSlack = 1e-6;
/// m: a body this close now counts in the free distance only by how much closer a motion brings
/// it (contact escape, autorvo_context.cpp).
inline constexpr double kContactRange = 0.02;

// ---------------------------------------------------------------------------------------------
// Fast CTMAT kernels. The rollout evaluates thousands of tuple pairs per decision, so it uses the
// prepared form of the spec 2.5 closed forms (engine/core/geometry.hpp: per-tuple constants computed
// once per agent type and only rotated when a shape is placed, sqrt instead of hypot).

using FastShape = PreparedShape;

inline void placeFast(const FastShape& body, const Pose& pose, FastShape& out) {
  placePrepared(body, pose, out);
}
inline double fastNorm(Vec2 v) { return detail::sqrtNorm(v); }
inline double fastSeparation(const FastShape& a, const FastShape& b, double need) {
  return preparedShapeSeparation(a, b, need);
}
inline double fastPolygonSeparation(const FastShape& a, const FastShape& edges, const Polygon& poly,
                                    double need) {
  return preparedPolygonSeparation(a, edges, poly, need);
}

// ---------------------------------------------------------------------------------------------
// What prepare() caches once per control step.

struct Prepared {
  AutoRvoParams params;
  std::vector<FastShape> templates;         ///< per agent type, body frame
  std::vector<PlacedShape> obstacle_edges;  ///< polygon edges as zero-radius tuples (ray entries)
  std::vector<FastShape> obstacle_fast;     ///< the same for the separation kernels
  double max_speed = 0.0;  ///< fastest agent in the snapshot (m/s), bounds the approach range
  std::vector<Roadmap> roadmaps;    ///< per agent type (clearance = half width + roadmap_margin)
  std::vector<double> roadmap_key;  ///< obstacles and clearances the roadmaps were built for

  /// Reads the parameters and rebuilds the caches for `snap` (roadmaps only when the obstacles
  /// or a clearance changed).
  void update(const Snapshot& snap);
};

// ---------------------------------------------------------------------------------------------
// Per-thread buffers: decide() allocates nothing once they are warm.

/// A neighbour as the filter and the cost see it.
struct Slot {
  bool obstacle = false;
  int index = -1;                  ///< snap.agents or snap.obstacles index
  const AgentType* type = nullptr; ///< agents only
  AgentState state;                ///< agents only
  double gap = 0.0;                ///< bounding-circle gap from findNeighbours (m)
  bool neighbour = true;           ///< one of the K neighbours (fan, cost); else filter only
  double margin = 0.0;             ///< required separation (m)
  double buffer_now = 0.0;         ///< prediction buffer from the first check on (m)
  double buffer_tau = 0.0;         ///< further buffer reached linearly at t = tau (m)
  double buffer_cap = 1e300;       ///< the buffer never exceeds the current excess over margin (m)
  double sep_now = 1e300;          ///< current separation, exact below margin + buffers (m)
  double weight = 1.0;             ///< f3 type weight
  bool braking = false;            ///< filter-only copy of an agent slot predicted braking
};

/// One sampled (v, phi) for vehicles or (v, theta) for pedestrians.
struct Candidate {
  double v = 0.0;        ///< m/s
  double steer = 0.0;    ///< phi (rad, vehicles) or world heading (rad, pedestrians)
  int column = 0;        ///< steering column (shares the speed limit): grid, then nc, nc + 1
  double v_limit = 0.0;  ///< v_max of its column (m/s)
  bool feasible = false;
  RejectReason reason = RejectReason::None;
  double min_clearance = kNaN;            ///< min (separation - required) over the rollout (m)
  double min_clearance_obstacles = kNaN;  ///< the same over obstacles only (m)
  double capped_sep_tau = 0.0;  ///< sum of min(separation, D_cap) over the K neighbours at tau (m)
  Vec2 pos_tau;                 ///< footprint centre at tau (m)
  double f[5] = {0, 0, 0, 0, 0};       ///< raw cost terms f1..f5
  double f_norm[5] = {0, 0, 0, 0, 0};  ///< as weighted (normalised when enabled)
  double cost = kNaN;
};

/// A rollout stopped after the checks up to tau (the first n_sub of its check order), to be
/// finished later: what the checks after tau read from the part before.
struct RolloutCarry {
  const double* required_at = nullptr;  ///< the pass's requirements for the candidate's direction
  AgentState s;                         ///< state at the last integrated sub-step
  AgentState s_tau;                     ///< state at t = tau
  Vec2 centre_tau_bound, heading_tau;   ///< bounding-circle centre and heading at tau (culling)
  double half_turn_per_metre = 0.0;     ///< |h| per metre of arc after tau
  double tan_tau = 0.0;                 ///< tan of the steering angle held after tau
  bool tan_tau_known = false;
  double min_clear = kInf, min_clear_obst = kInf;
  bool ok = true;
};

/// Where a body's bound circle is near another's along an arc: the first window [enter, leave]
/// of arc length s (m; enter = +inf: never), repeating every `period` m (+inf: once).
struct NearWindow {
  double enter = kInf, leave = kInf, period = kInf;
};

struct Scratch {
  std::vector<Neighbour> found;
  std::vector<Slot> slots;
  std::vector<Occlusion> occ, occ_later, occ_follow;
  std::vector<FanGap> gaps, gaps_later, gaps_follow;
  std::vector<PlacedShape> follow;  // leading vehicles' slots at kappa_follow
  std::vector<char> leads;          // per slot: a leading vehicle (kappa_follow)
  std::vector<PlacedShape> later;   // agent slots at kappa
  std::vector<double> times;        // check times (s)
  std::vector<double> required;     // separation each slot must keep per check (m)
  std::vector<std::size_t> near;    // slots some candidate can come near in this pass
  std::vector<char> far;            // per slot: 1 when it is not in `near` (no candidate can)
  std::vector<Vec2> centre_tau;     // neighbours' footprint centres at tau
  std::vector<double> column_limit; // v_max per steering column
  std::vector<double> column_back_limit; // largest backward speed |v| per steering column
  std::vector<NearWindow> arc_near;     // per slot: where the body comes near it along an arc
  std::vector<Candidate> cands;
  std::vector<RolloutCarry> carry;     // per candidate: its rollout up to tau (lazy pass)
  std::vector<char> pending;           // per candidate: passed up to tau, the rest not yet checked
  std::vector<int> order;              // candidate indices, sorted by a term or the cost
  std::vector<Candidate> kept_cands;   // the walker's step back keeps the first set here
  std::vector<double> kept_limit;      // and its column limits
  std::vector<PlacedShape> obstacle_edges;    // used only without prepare()
  std::vector<FastShape> obstacle_fast;       // used only without prepare()
  std::vector<FastShape> templates;           // used only without prepare()
  std::vector<FastShape> future_fast;         // [slot * stride + 1 + k]; [slot * stride]: now
  FastShape me;       // the agent's body at the rollout's current check
  FastShape me_now;   // the agent's body as it stands
  FastShape probe;    // the agent's body along an arc (free distance)
  PlacedShape shifted;  // the agent's shape 1 cm along a direction (contact escape)
  MinkowskiSum mink;
};

/// The calling thread's buffers.
Scratch& scratch();

// ---------------------------------------------------------------------------------------------
// The per-decision context.

/// Step 1's output, read by every later step (the slots themselves are Scratch::slots).
struct Neighbourhood {
  double range = 0.0;       ///< D_n (m): fan radius, K-neighbour range, free-distance cap
  double horizon = 0.0;     ///< H_c = max(tau, autorvo.horizon) (s)
  std::size_t n_slots = 0;  ///< Scratch::slots.size(): K neighbours, safety set, braking copies
  std::size_t nt = 0;       ///< check times (Scratch::times)
  std::size_t k_tau = 0;    ///< index of t = tau in the check times
  std::size_t stride = 1;   ///< nt + 1: Scratch::future_fast entries per slot
};

/// Where the filter's culling bounds start (set by prepareFilter).
struct FilterFrame {
  double d_cap = 0.0;         ///< per-neighbour cap of f4 (m)
  double bound_offset = 0.0;  ///< |offset| of the body's bounding-circle centre (m)
  double v_bound = 0.0;       ///< largest |v| any candidate reaches (m/s)
  Vec2 start_bound_centre;    ///< bounding-circle centre as the agent stands (m)
  Vec2 start_offset;          ///< that centre minus the rear axle / centre p (m)
  bool guard_turns = false;   ///< ped_turn_guard: other walkers count as their turn sweeps
};

/// One decision's shared state: the agent, its world, the per-thread buffers, step 1's
/// neighbourhood and the memo of free-road queries. Built once per decide(); every step takes
/// it by reference.
struct Decider {
  Decider(const Prepared& pre, const Snapshot& snap, std::size_t i, bool exact_clearance);
  Decider(const Decider&) = delete;
  Decider& operator=(const Decider&) = delete;

  const AutoRvoParams& p;
  const Snapshot& snap;
  Scratch& S;
  std::size_t i;             ///< the agent's index in snap.agents
  const Agent& A;
  const AgentType& T;
  bool ped;                  ///< pedestrian motion model
  AgentState s0;             ///< state now
  double tau;                ///< control interval (s)
  int n_sub;                 ///< world integration steps per interval
  double dt_sub;             ///< tau / n_sub (s)
  const PlacedShape& my_shape;
  Vec2 apex;                 ///< reference point: p_f (vehicles) or the centre (pedestrians)
  Vec2 centre;               ///< footprint centre (m)
  const std::vector<PlacedShape>* oedges;
  const std::vector<FastShape>* ofast;
  const std::vector<FastShape>* templates;
  const FastShape* my_template;
  double max_speed;          ///< 0 without prepare(): no approach range
  const std::vector<Roadmap>* roadmaps;
  bool exact_clearance;      ///< an inspection asks for exact clearances
  /// The agent holds at its goal (Agent::reached_goal), unless liveness sends it to make way.
  bool at_goal = false;

  Neighbourhood nb;          ///< step 1
  FilterFrame ff;            ///< step 7 (prepareFilter)

  // Free-road memo (freeDistance, arcFreeDistance): -1 = not computed yet.
  struct ArcMemo {
    double phi, direction, distance;
  };
  double l_now = -1.0;       ///< along the heading
  double l_back_now = -1.0;  ///< along -heading
  std::array<ArcMemo, 48> arc_memo;
  std::size_t arc_memo_size = 0;

  const Agent& agent(const Slot& sl) const {
    return (*snap.agents)[static_cast<std::size_t>(sl.index)];
  }
  const Polygon& polygon(const Slot& sl) const {
    return (*snap.obstacles)[static_cast<std::size_t>(sl.index)];
  }
  /// The slot's body as it stands, for ray entries (obstacle edges, or the agent's shape).
  const PlacedShape& placedNow(const Slot& sl) const {
    return sl.obstacle ? (*oedges)[static_cast<std::size_t>(sl.index)]
                       : (*snap.shapes)[static_cast<std::size_t>(sl.index)];
  }
};

// ---------------------------------------------------------------------------------------------
// Shared geometry (autorvo_context.cpp).

/// Grows a vector of placed shapes without ever shrinking it, so inner buffers stay warm.
inline void ensureShapes(std::vector<PlacedShape>& v, std::size_t n) {
  if (v.size() < n) v.resize(n);
}

/// Polygon edges as zero-radius tuples, so the CTMAT Minkowski machinery gives exact ray entries.
void polygonEdgesInto(const Polygon& poly, PlacedShape& out);
/// Distance (m) `me` can translate along the unit direction `dir` before touching `other`;
/// +infinity if never, 0 if already touching. `best` lets far or lateral shapes be skipped.
double rayDistance(const PlacedShape& me, const PlacedShape& other, Vec2 dir, double best,
                   MinkowskiSum& mink);
/// Where slot sl's agent is t seconds on, braking along its arc from now until it stops.
AgentState brakingPose(const Slot& sl, double tan_phi, double t);
/// How far a walker's boundary can move when it turns on the spot (m); vehicles 0.
double turnSweep(const AgentType& t);
/// How much farther than its present shape a body reaches once turned about its reference
/// point (m).
double turnSweepGrowth(const AgentType& t);
/// How far neighbour B can end up from its constant-control prediction within tau if it
/// re-plans (m): `now` from the first check on, `at_tau` reached linearly at tau.
void predictionBuffer(const AgentType& t, const AgentState& s, double tau, double& now,
                      double& at_tau);
/// phi° of the steering law towards a target at angle alpha from the heading (rad).
double steeringLawPhi(const Decider& d, double alpha);
/// The controls that reach candidate c's (v, steer) over tau.
Controls controlsFor(const Decider& d, const Candidate& c);

// Free road (step 4; also used by steps 3, 5 and 6). Valid once step 1 has filled the slots.

/// Free length (m, <= D_n) `shape` can translate along unit `dir` against every slot as it stands.
double freeDistance(Decider& d, const PlacedShape& shape, Vec2 dir);
/// A walker's free distance along a heading (its shape translated as it stands).
double pedFreeDistance(Decider& d, double heading);
/// v_max2 of forward free road l (m/s). (Unbounded on road free to D_n was tried: contacts,
/// docs/autorvo-method.md "Liveness".)
double forwardBrakingLimit(const Decider& d, double l);
/// Free distance along the current heading (memoised).
double freeDistanceAhead(Decider& d);
/// Free arc length (m) of steering phi, forward (direction +1) or backward (-1), by
/// conservative advancement.
double arcFreeDistanceUncached(Decider& d, double phi, double direction);
/// The same against every slot, memoised per (phi, direction).
double arcFreeDistance(Decider& d, double phi, double direction = 1.0);

// ---------------------------------------------------------------------------------------------
// Step 1: neighbours (autorvo_neighbourhood.cpp).

/// D_n = max(D_type, v' t + v'^2 / (2 g mu) + body length) (m).
double neighbourRange(const Decider& d);
/// Fills Scratch::slots with the K neighbours and the safety set (every agent that could reach
/// the agent within H_c), their margins and prediction buffers, the rule's braking copies, the
/// check times, the current shapes and separations.
Neighbourhood findNeighbourhood(Decider& d);
/// Rule predict_braking: a filter-only copy of every moving agent slot, braking at full rate.
void addBrakingCopies(Decider& d);

// ---------------------------------------------------------------------------------------------
// Step 2: fan spaces and the preferred direction d° (autorvo_preferred.cpp).

struct FanView {
  Waypoint wp;                ///< what h aims at: the goal, or the next roadmap corner
  double goal_dist = 0.0;     ///< |wp.point - apex| (m)
  double goal_rel = 0.0;      ///< angle from the heading to h (rad)
  FanFrame fan;               ///< apex, heading (turned by ped_fan_follows_goal), span, D_n, cut
  bool fan_turned = false;    ///< the fan is cast about the target, not the heading
  double fan_goal_rel = 0.0;  ///< goal_rel in the fan's frame (rad)
  double free_width = 0.0;    ///< sigma x the agent's width (m): a free gap is wider
  double pass_width = 0.0;    ///< width + 2 detour_clearance (m): d° and h keep this room
  PreferredDirection pd;      ///< d° in the fan's frame; pd.goal_free: h free now
  double d_rel = 0.0;         ///< d° relative to the body's heading (rad)
  double d_abs = 0.0;         ///< d° as a world angle (rad)
};
/// Occlusions (S.occ), fan spaces (S.gaps) and d° from the neighbours as they stand.
FanView fanAndPreferredDirection(Decider& d);
/// Rule ped_fan_follows_goal: a standing walker's fan is cast about its target's direction.
bool fanFollowsTarget(const Decider& d, const FanView& v);

// ---------------------------------------------------------------------------------------------
// Step 3: preferred steering phi° / heading theta° (autorvo_preferred.cpp).

struct SteeringPreference {
  double phi = 0.0;            ///< phi° (rad, vehicles)
  double theta = 0.0;          ///< theta° (world rad, pedestrians)
  bool orbiting = false;       ///< orbit breaker: drive straight, f5 left out
  bool turning_round = false;  ///< target behind beyond the turn-round angle: f5 left out
  bool turning_lock = false;   ///< beyond turn_round_angle itself: either lock gets there
  bool round_from_standing = false;  ///< the turn round was begun standing (or goes on from it)
};
SteeringPreference preferredSteering(Decider& d, const FanView& v);
/// Rule orbit_breaker: the goal is inside the tightest turning circle on its side.
bool orbitBreaker(const Decider& d, const FanView& v);
/// Rule turn_round_angle / turn_round_standing_angle: sets turning_round, turning_lock and
/// round_from_standing.
void turnRound(const Decider& d, const FanView& v, SteeringPreference& sp);
/// Rule (turning round): the lock on the target's side, or the other when its arc has a
/// wheelbase more free road.
void turnRoundLock(Decider& d, const FanView& v, SteeringPreference& sp);

// ---------------------------------------------------------------------------------------------
// Step 4: speed bounds and v° (autorvo_preferred.cpp).

struct SpeedBounds {
  double l = 0.0;          ///< free distance along phi°'s arc / theta° (m)
  double l_heading = 0.0;  ///< free distance along the heading (m)
  double v_max1 = 0.0, v_max2 = 0.0, v_max3 = 0.0;  ///< m/s (v_max1 +inf for walkers)
  double v_max = 0.0;      ///< min of the three (m/s)
  double v_pref = 0.0;     ///< pref_speed_factor x v_max, capped by Agent::preferred_speed (m/s)
};
SpeedBounds speedBounds(Decider& d, const SteeringPreference& sp);

// ---------------------------------------------------------------------------------------------
// Step 5: kappa prediction, wait / speed up (autorvo_preferred.cpp).

struct KappaOutcome {
  bool free_now = false;        ///< h free in the fan now
  bool free_later = false;      ///< h free with the neighbours kappa on
  bool fell_in_behind = false;  ///< h free behind the vehicles ahead (kappa_follow)
  bool waited = false;          ///< Wait: v° = 0
  bool sped_up = false;         ///< the speed-up rule applies
};
/// Neighbours extrapolated kappa ahead (S.occ_later, S.gaps_later), the agent held still.
KappaOutcome kappaPrediction(Decider& d, const FanView& v);
/// Rule kappa_follow: true when h clears with the vehicles ahead going its way kappa_follow on.
bool fallInBehind(Decider& d, const FanView& v);

/// Pure pursuit's shortest look-ahead l_min for this type (m).
double lookaheadMinFor(const AutoRvoParams& p, const AgentType& t);
/// True when, keeping speed v (m/s) and steering towards the goal by the agent's steering law with
/// the wheels turning at <= phi_rate_max, the footprint centre comes within `within` (m) of it.
bool reachesGoalAt(const Decider& d, double v, double within);
/// Rule turn_in: the cap on v° (m/s) under which the turn-in to the goal works; +inf: none.
double turnInCap(const Decider& d, const FanView& v);
/// Rule turn_in acts only here: the goal zone, `to_goal` (m) away along the route, lies within
/// the distance v_max2 reserves at the current speed, v' t_r + v'^2 / (2 mu g).
bool goalWithinReach(const Decider& d, double to_goal);

/// The preferred velocity the sampling is centred on: the seam after step 5 (a mechanism
/// beyond the paper may change it before step 6).
struct Preferred {
  double v = 0.0;           ///< v° (m/s): < 0 backing out, 0 waiting or at the goal
  double phi = 0.0;         ///< phi° (rad, vehicles)
  double theta = 0.0;       ///< theta° (world rad, pedestrians)
  Vec2 target;              ///< the point f5 measures the way to (m)
  double path_remaining = 0.0;  ///< roadmap path beyond target, added to f5 (m)
  double goal_rel = 0.0;    ///< angle from the heading to h (rad)
  double v_max = 0.0;       ///< v_max at theta° / phi° of step 4 (m/s)
  double l = 0.0;           ///< free distance of step 4 (m): the preferred sample's column
  double arrival_cap = kInf;  ///< v° and the samples stop inside the goal zone (m/s)
  bool waited = false;
  bool reversing = false;
  bool orbiting = false;
  bool turning_round = false;
  bool round_from_standing = false;
};
/// v° after the wait / speed-up rule and the arrival cap.
Preferred preferredVelocity(const Decider& d, const FanView& v, const SteeringPreference& sp,
                            const SpeedBounds& b, const KappaOutcome& k);
/// Rule ped_relaxation_time: a walker's v° e(theta°) moves 1 - exp(-tau / T) of the way from its
/// current velocity; theta°'s free distance and v_max follow the new heading. Returns whether
/// it changed anything.
bool relaxWalkerPreference(Decider& d, Preferred& pref);
/// theta° := theta; its free distance l, v_max and v° <= v_max follow.
void turnWalkerPreference(Decider& d, Preferred& pref, double theta);

// ---------------------------------------------------------------------------------------------
// End of step 5, beyond the paper: backing out and head-on standoffs (autorvo_backing.cpp).

struct BackingOut {
  bool reversing = false;
};
/// May turn `pref` into a reverse (v° < 0, phi° the opposite lock).
BackingOut backOut(Decider& d, Preferred& pref);
/// Rule reverse: stopped with no reachable arc of reverse_trigger, or backing without one of
/// reverse_resume.
bool boxedIn(Decider& d);
/// Rule reverse_unwind: backing with no room behind at phi°, take the nearest steering with room.
void reverseUnwind(Decider& d, Preferred& pref);

// ---------------------------------------------------------------------------------------------
// Liveness, beyond the paper (autorvo_liveness.cpp; the rule: autorvo/liveness.hpp).

struct Liveness {
  bool on = false;             ///< autorvo.liveness
  liveness::Clock clock;       ///< the progress clock after this step
  bool stuck = false;          ///< no progress for stuck_time
  AgentId waits_for = -1;      ///< stuck: the agent in its way
  bool making_way = false;     ///< it makes way this step
  int way_for = -1;            ///< slot of the agent it makes way for
  bool boxed_in = false;       ///< asked to make way, no room in any direction
  double yielded = 0.0;        ///< s made way in this episode, this step included
};
/// Before step 2: whether this agent makes way, and for whom (from the others' memory). An agent
/// parked at its goal that makes way leaves it (d.at_goal = false).
Liveness livenessBefore(Decider& d);
/// After step 2: the progress clock and, when stuck, the agent in its way.
void livenessProgress(Decider& d, const FanView& v, Liveness& live);
/// At the seam after step 5: a making-way agent's preferred velocity (off the other's line and
/// away from it, the way with most room; backwards for vehicles that reverse), or boxed_in.
void makeWay(Decider& d, Liveness& live, Preferred& pref);
/// The rank-th best way (0 = makeWay's) applied to pref, which holds the preferred velocity
/// before makeWay; false when there is no such way or the agent does not make way.
bool nextWay(Decider& d, const Liveness& live, int rank, Preferred& pref);
/// The liveness fields of the memory the decision returns.
void livenessMemory(const Decider& d, const Liveness& live, AgentMemory& m);

// ---------------------------------------------------------------------------------------------
// Step 6: sampling (autorvo_sampling.cpp).

struct SamplingBox {
  Window speed;         ///< T (m/s)
  Window steer;         ///< S (rad): steering, or world headings for walkers
  int nv = 0, nc = 0;   ///< grid size
  bool escaped = false; ///< walker: theta° replaced by the best sampled heading
};
/// The windows, the candidates (S.cands: grid, (v°, phi°), (v_min, phi')) and the speed limit
/// per column (S.column_limit, S.column_back_limit). May lower pref.v (backward limit) and
/// replace a walker's theta° (escape).
SamplingBox sampleCandidates(Decider& d, Preferred& pref);
/// Rule ped_turn: the half-width of a walker's heading window (rad), ped_heading_span or, with
/// "accel" at speed v > a_max tau, asin(a_max tau / v) if smaller.
double walkerTurnLimit(const Decider& d);
/// T with the rules that bound it (wait brake, reverse window, arrival, goal).
Window speedWindowFor(const Decider& d, const Preferred& pref);
/// Rule reverse_reaction_time (the backward v_max2): backward speed limit per column.
void backwardSpeedLimits(Decider& d, const SamplingBox& box, Preferred& pref);
/// Rule ped_escape_speed: a walker whose theta° has no speed takes the best sampled heading.
bool walkerEscape(Decider& d, const SamplingBox& box, Preferred& pref);

// ---------------------------------------------------------------------------------------------
// Step 7: filter (autorvo_filter.cpp).

struct FilterOutcome {
  int feasible_count = 0;
  bool relaxed = false;       ///< level 2 or the hold level chose
  bool stepped_back = false;  ///< walker: the whole circle was sampled
};
/// The neighbours' shapes at the check times (shared by every candidate) and the culling frame.
void prepareFilter(Decider& d, const SamplingBox& box);
/// The requirements of one filter level (margin + buffer, margin, or hold) and the slots some
/// candidate can come near.
void beginFilterPass(Decider& d, bool use_buffer, bool hold);
/// Speed filter and rollout of one candidate against the current pass's requirements; sets
/// feasible, reason, v_limit, min_clearance, pos_tau, capped_sep_tau.
bool filterCandidate(Decider& d, const SamplingBox& box, Candidate& c);
/// Levels 1-3 over S.cands, the feasible ones scored with step 8's terms. Outside an
/// inspection a level rolls every candidate out only up to tau (where f4 and pos_tau are known)
/// and finishes the rollouts that can decide step 8: from each end of every term's order up to
/// the first feasible candidate (the normalisation's minimum and maximum), then in the order of
/// the cost up to the first feasible one (the argmin). Candidates left unfinished are marked
/// infeasible; the choice, the normalisation and whether any candidate passes are those of the
/// full pass (test: "the filter's shortcuts decide exactly as the full rollout").
FilterOutcome filterCandidates(Decider& d, const Preferred& pref, const SamplingBox& box);
/// Rule ped_step_back: no moving sample passed, a walker samples the whole circle.
bool stepBack(Decider& d, const Preferred& pref, const SamplingBox& box, FilterOutcome& out);
/// Rolls c out (tau under its controls, then braking); true when every check keeps its
/// requirement. `from` replaces the start state (same place, speed 0).
bool rollout(Decider& d, Candidate& c, bool early_exit, double& f4_sum,
             const AgentState* from = nullptr);

/// The candidate chosen, after step 8 (the seam for a mechanism that overrides the choice).
struct Choice {
  int chosen = -1;          ///< index into S.cands
  bool fallback = false;    ///< level 4: nothing passed, the safest sample
  Candidate pick;           ///< what the controls drive to (stand_unwind may turn its steer)
  bool refined = false;     ///< refineChoice moved the pick off the grid
  double unwind_steer = kNaN;  ///< stand_unwind's steering target (NaN: not applied)
};
/// Level 4 (fallback): the safest candidate, neighbours assumed braking.
Choice safestCandidate(Decider& d, const SamplingBox& box);

// ---------------------------------------------------------------------------------------------
// Step 8: cost (autorvo_choice.cpp).

/// Step 8's normalisation: per term the minimum and the spread over the feasible candidates.
struct Normalisation {
  double lo[5], spread[5];
};
Normalisation normalisationOf(const std::vector<Candidate>& cands, const AutoRvoParams& p);
/// F of c under n; writes c.f_norm and c.cost.
double weighedCost(Candidate& c, const Normalisation& n, const AutoRvoParams& p);
/// f1..f5 of a candidate that passed the filter (f4 from its rollout's capped separations).
void costTerms(const Decider& d, const Preferred& pref, Candidate& c);
/// Normalises the feasible candidates' terms, weighs them and returns the argmin (lowest
/// index on ties; -1 when none is feasible).
int cheapestCandidate(std::vector<Candidate>& cands, const AutoRvoParams& p);
/// Step 8's choice among the feasible candidates.
Choice chooseByCost(Decider& d);
/// Rule refine: a local search about the chosen sample (grid spacing halved autorvo.refine
/// times) among candidates that pass the last filter pass, scored with the sampled set's
/// normalisation; the pick moves only to a strictly cheaper feasible candidate.
/// Not from a standing pick (starting to move is the filter's choice) nor after a step back
/// (its pass has its own turn guard).
void refineChoice(Decider& d, const Preferred& pref, const SamplingBox& box,
                  const FilterOutcome& filter, Choice& choice);
/// Rule stand_unwind: a stopped vehicle turns its wheels, standing, towards the steering nearest
/// phi° whose slow forward arc passes the last filter pass.
void unwindWheels(Decider& d, const Preferred& pref, const SamplingBox& box, Choice& choice);

// ---------------------------------------------------------------------------------------------
// Step 9: controls and the behaviour label (autorvo_choice.cpp).

Decision decisionFor(const Decider& d, const Preferred& pref, const Choice& choice);
/// Rule turn_round_standing_angle: a turn round begun standing goes on while it drives forward.
bool rememberTurnRound(const Decider& d, const Preferred& pref);

/// Everything one decision computed, for the inspection record.
struct DecisionSteps {
  FanView fan;
  SteeringPreference steer;
  SpeedBounds bounds;
  KappaOutcome kappa;
  Preferred pref;
  BackingOut back;
  SamplingBox box;
  FilterOutcome filter;
  Choice choice;
};
void fillInspection(const Decider& d, const DecisionSteps& s, const Decision& out,
                    Inspection& r);

}  // namespace arvo::autorvo
