// AutoRVO per-agent update (spec 3.6 steps 1-9). Index:
//   [SECTION] parameters      autorvoParamSpecs, AutoRvoParams::from
//   [SECTION] steering laws   pure pursuit, proportional
//   [SECTION] scratch         per-thread buffers (decide() allocates nothing once warm)
//   [SECTION] method          prepare, decide
#include "autorvo/autorvo.hpp"
#include "engine/roadmap.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>

#include "autorvo/fan_space.hpp"
#include "autorvo/inspection.hpp"
#include "autorvo/neighbours.hpp"
#include "autorvo/speed_bounds.hpp"
#include "engine/kinematics.hpp"

namespace arvo {

const char* rejectReasonName(RejectReason r) {
  switch (r) {
    case RejectReason::None: return "none";
    case RejectReason::SpeedLimit: return "speed_limit";
    case RejectReason::Collision: return "collision";
  }
  return "none";
}

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// m: "no closer than now" tolerates this much, so a still pose (same numbers) passes; small
/// enough that repeated holds cannot ratchet into contact (1e-6 m per control step).
constexpr double kHoldSlack = 1e-6;

// ---------------------------------------------------------------------------------------------
// [SECTION] parameters

ParamSpec realSpec(const char* name, double def, double lo, double hi, const char* units,
                   const char* doc) {
  return {name, ParamKind::Real, def, lo, hi, units, doc, {}};
}
ParamSpec intSpec(const char* name, int def, int lo, int hi, const char* doc) {
  return {name, ParamKind::Int, static_cast<double>(def), static_cast<double>(lo),
          static_cast<double>(hi), "1", doc, {}};
}
ParamSpec boolSpec(const char* name, bool def, const char* doc) {
  return {name, ParamKind::Bool, def ? 1.0 : 0.0, 0.0, 1.0, "1", doc, {}};
}
ParamSpec choiceSpec(const char* name, int def, std::vector<std::string> choices,
                     const char* doc) {
  const double last = static_cast<double>(choices.size()) - 1.0;
  return {name, ParamKind::Choice, static_cast<double>(def), 0.0, last, "", doc,
          std::move(choices)};
}

const std::vector<std::string> kSamplingRanges = {"current", "literal"};
const std::vector<std::string> kSpeedupRules = {"vmax", "window_top", "off"};
const std::vector<std::string> kFreeDistances = {"arc", "heading"};
const std::vector<std::string> kPredictDecel = {"off", "soft", "hard"};
const std::vector<std::string> kPedFanFollows = {"off", "obstacles", "always"};

}  // namespace

std::vector<ParamSpec> autorvoParamSpecs() {
  const AutoRvoParams p;  // the struct's initialisers are the single source of the defaults
  std::vector<std::string> laws;
  for (const SteeringLaw& law : steeringLaws()) laws.push_back(law.name);
  return {
      realSpec("autorvo.a", p.a, 0, 100, "1", "weight of f1 (distance to the preferred v°, phi°)"),
      realSpec("autorvo.b", p.b, 0, 100, "1", "weight of f2 (change from the current v', phi')"),
      realSpec("autorvo.c", p.c, 0, 100, "1", "weight of f3 (type-weighted distance to neighbours)"),
      realSpec("autorvo.d", p.d, 0, 100, "1", "weight of f4 (capped separation from neighbours)"),
      realSpec("autorvo.e", p.e, 0, 100, "1", "weight of f5 (distance to the goal at t = tau)"),
      boolSpec("autorvo.normalize", p.normalize,
               "min-max normalise each cost term over the surviving candidates"),
      realSpec("autorvo.normalize_floor", p.normalize_floor, 0, 10, "1",
               "normalisation never stretches a term whose spread is below this"),
      realSpec("autorvo.sigma", p.sigma, 0.1, 10, "1",
               "a fan space is free when wider than sigma x the agent's width"),
      realSpec("autorvo.kappa", p.kappa, 0, 10, "s",
               "look-ahead of the wait / speed-up prediction"),
      realSpec("autorvo.kappa_follow", p.kappa_follow, 0, 10, "s",
               "a vehicle with its goal beyond its steering range, blocked now and after kappa, "
               "waits if h clears with the vehicles ahead going its way this far on (0: off)"),
      realSpec("autorvo.detour_clearance", p.detour_clearance, 0, 5, "m",
               "d° passes a fan space's boundary point at half the agent's width plus this "
               "(0: the paper's half width)"),
      realSpec("autorvo.right_bias", p.right_bias, 0, 1, "rad",
               "keep-right bias: a detour gap left of the goal must be this much nearer to win"),
      boolSpec("autorvo.roadmap", p.roadmap,
               "steer for the next corner of a shortest path round the static obstacles when they "
               "hide the goal (beyond the paper; off: straight for the goal)"),
      realSpec("autorvo.roadmap_margin", p.roadmap_margin, 0, 5, "m",
               "clearance of that path beyond half the agent's width"),
      boolSpec("autorvo.hold_level", p.hold_level,
               "no sample keeps the margin: allow those that never get closer than now to any body "
               "(off: the safest sample)"),
      boolSpec("autorvo.wait_brake", p.wait_brake,
               "Wait brakes: only the lowest reachable speed is sampled (off: v° = 0 only)"),
      choiceSpec("autorvo.free_distance", p.arc_free_distance ? 0 : 1, kFreeDistances,
                 "free distance l of v_max2: along each steering's arc, or the current heading"),
      realSpec("autorvo.mu", p.mu, 0.05, 2, "1", "friction coefficient in v_max1 and v_max2"),
      realSpec("autorvo.reaction_time", p.reaction_time, 0, 5, "s",
               "t in v_max2: reaction / braking build-up time"),
      realSpec("autorvo.gravity", p.gravity, 1, 20, "m/s^2", "g in v_max1 and v_max2"),
      realSpec("autorvo.pref_speed_factor", p.pref_speed_factor, 0, 1, "1",
               "v° = factor x v_max(phi°) (the paper uses 1/2)"),
      realSpec("autorvo.arrival_decel", p.arrival_decel, 0.01, 1, "1",
               "deceleration (fraction of b_max) that caps v° so the agent stops at its goal"),
      choiceSpec("autorvo.speedup_rule", static_cast<int>(p.speedup), kSpeedupRules,
                 "speed-up when the goal direction closes within kappa: v° = v_max(phi°), the "
                 "window top, or off"),
      intSpec("autorvo.grid_v", p.grid_v, 1, 50, "speed samples in the window T"),
      intSpec("autorvo.grid_phi", p.grid_phi, 1, 50,
              "steering (vehicles) or heading (pedestrians) samples in the window S"),
      choiceSpec("autorvo.sampling_range", p.literal_window ? 1 : 0, kSamplingRanges,
                 "speed window centred on the current speed v' or, literally, on v°"),
      realSpec("autorvo.ped_heading_span", p.ped_heading_span, 0.05, kPi, "rad",
               "pedestrians sample headings theta° +- this"),
      realSpec("autorvo.ped_fan_span", p.ped_fan_span, 0.05, kPi / 2, "rad",
               "half-angle of a pedestrian's fan spaces about its heading"),
      choiceSpec("autorvo.ped_fan_follows_goal", static_cast<int>(p.ped_fan_follows_goal),
                 kPedFanFollows,
                 "a standing walker whose target lies beyond its fan casts the fan about the "
                 "target's direction instead of its heading, unless another walker is within 1 m: "
                 "never, only with a static obstacle in its neighbour range, or always (it turns "
                 "on the spot; beyond the paper)"),
      realSpec("autorvo.ped_escape_speed", p.ped_escape_speed, 0, 2.5, "m/s",
               "a walker whose preferred heading allows less takes the best sampled heading"),
      boolSpec("autorvo.ped_step_back", p.ped_step_back,
               "a walker none of whose moving samples passes the filter samples the whole "
               "circle, moving only: it steps back or aside (off: it stands; beyond the paper)"),
      boolSpec("autorvo.ped_turn_guard", p.ped_turn_guard,
               "a walker stepping back keeps other walkers apart as the discs their turns sweep: "
               "they may turn in the same instant (beyond the paper)"),
      boolSpec("autorvo.reverse", p.reverse,
               "a boxed-in vehicle backs out (types with v_reverse > 0; beyond the paper)"),
      realSpec("autorvo.reverse_trigger", p.reverse_trigger, 0, 10, "m",
               "a stopped vehicle reverses when no reachable arc has this much free road"),
      realSpec("autorvo.reverse_resume", p.reverse_resume, 0, 20, "m",
               "a reversing vehicle stops reversing once a reachable arc has this much free road"),
      realSpec("autorvo.reverse_speed_factor", p.reverse_speed_factor, 0, 1, "1",
               "preferred reverse speed as a fraction of the type's v_reverse"),
      realSpec("autorvo.reverse_margin", p.reverse_margin, 0, 2, "m",
               "extra separation a backing vehicle keeps (capped at the room it has now)"),
      boolSpec("autorvo.orbit_breaker", p.orbit_breaker,
               "a vehicle whose goal lies inside its tightest turning circle drives straight "
               "until it can turn onto it (beyond the paper)"),
      realSpec("autorvo.turn_round_angle", p.turn_round_angle, 0, kPi, "rad",
               "a vehicle whose target is farther behind than this leaves f5 out (pi: never; "
               "beyond the paper)"),
      realSpec("autorvo.turn_round_standing_angle", p.turn_round_standing_angle, 0, kPi, "rad",
               "the same for a vehicle that begins its turn standing, until the target is "
               "within it (the lower of the two applies; pi: as moving)"),
      realSpec("autorvo.reverse_reaction_time", p.reverse_reaction_time, 0, 5, "s",
               "a backward sample stops within the free road behind after this long at the "
               "reverse gear's rate (the backward v_max2; 0 disables)"),
      realSpec("autorvo.reverse_stop_margin", p.reverse_stop_margin, 0, 2, "m",
               "the backward speed limit stops this short of the nearest body behind"),
      boolSpec("autorvo.reverse_yield", p.reverse_yield,
               "of two reversible vehicles stopped nose to nose only the higher id starts backing "
               "out; of two backing, the lower id stops (beyond the paper)"),
      realSpec("autorvo.yield_range", p.yield_range, 0, 10, "m",
               "a stopped or backing vehicle facing this one in its path within this separation "
               "is its head-on opponent"),
      realSpec("autorvo.yield_patience", p.yield_patience, 0, 60, "s",
               "the lower id waits at most this long for its opponent to back out first"),
      realSpec("autorvo.yield_pass_range", p.yield_pass_range, 0, 20, "m",
               "a vehicle facing one that backs out for it within this separation steers for a "
               "point beside it (keep right) instead of following it (0: off)"),
      choiceSpec("autorvo.predict_decel", static_cast<int>(p.predict_decel), kPredictDecel,
                 "a vehicle braking now is also checked braking on at its present rate until it "
                 "stops: off (constant controls only), soft (at the first filter level only), "
                 "hard (at every level; beyond the paper)"),
      boolSpec("autorvo.predict_braking", p.predict_braking,
               "the filter also checks every moving neighbour braking at its type's rate "
               "(safe whether it holds its controls or brakes; beyond the paper)"),
      boolSpec("autorvo.stand_unwind", p.stand_unwind,
               "a stopped vehicle that cannot move at its steering turns its wheels, standing, "
               "towards the nearest steering whose slow forward arc is clear (beyond the paper)"),
      boolSpec("autorvo.contact_escape", p.contact_escape,
               "a body within 2 cm blocks the free distance l only along motions that close on "
               "it (off: it zeroes l in every direction, so agents in contact freeze; beyond the "
               "paper)"),
      boolSpec("autorvo.reverse_unwind", p.reverse_unwind,
               "a stopped vehicle backing out with no room behind at phi° turns its wheels, "
               "standing, towards the nearest steering whose backward arc has room (beyond the "
               "paper)"),
      boolSpec("autorvo.rollback_brake", p.rollback_brake,
               "a vehicle still moving backwards after the backing-out rule has ended slows as "
               "fast as its gear allows (off: the cost may keep it rolling back; beyond the paper)"),
      boolSpec("autorvo.speedup_turn_cap", p.speedup_turn_cap,
               "the speed-up never raises v° above v_max1 of phi° (the turn's centripetal "
               "limit) or the current speed, whichever is higher (beyond the paper)"),
      boolSpec("autorvo.reverse_static", p.reverse_static,
               "a vehicle stopped (or backing) whose arc at phi° meets an obstacle or an agent "
               "parked at its goal within reverse_trigger (reverse_resume) backs out, even when "
               "another steering has room (beyond the paper)"),
      realSpec("autorvo.horizon", p.horizon, 0, 10, "s",
               "collision-check horizon; effective H_c = max(tau, horizon)"),
      realSpec("autorvo.check_step", p.check_step, 0.01, 1, "s",
               "spacing of the collision checks after tau"),
      boolSpec("autorvo.brake_after_tau", p.brake_after_tau,
               "check each sample as 'drive it for tau, then brake at b_max' (off: hold it)"),
      realSpec("autorvo.margin_vehicle", p.margin_vehicle, 0, 2, "m",
               "separation required between two vehicles"),
      realSpec("autorvo.margin_other", p.margin_other, 0, 2, "m",
               "separation required when a pedestrian or an obstacle is involved"),
      realSpec("autorvo.prediction_buffer", p.prediction_buffer, 0, 2, "1",
               "scale of the extra separation covering a neighbour's possible re-plan within tau"),
      intSpec("autorvo.k_max", p.k_max, 0, 64, "nearest neighbouring agents considered"),
      boolSpec("autorvo.range_approach", p.range_approach,
               "extend the neighbour range by an approaching agent's travel over reaction_time"),
      realSpec("autorvo.range_pedestrian", p.range_pedestrian, 0.5, 100, "m",
               "base neighbour range D_type of pedestrians"),
      realSpec("autorvo.range_bicycle", p.range_bicycle, 0.5, 100, "m",
               "base neighbour range of vehicles with type_code <= 2"),
      realSpec("autorvo.range_tricycle", p.range_tricycle, 0.5, 100, "m",
               "base neighbour range of vehicles with type_code 3"),
      realSpec("autorvo.range_car", p.range_car, 0.5, 100, "m",
               "base neighbour range of vehicles with type_code >= 4"),
      realSpec("autorvo.d_cap_vehicle", p.d_cap_vehicle, 0.01, 100, "m",
               "per-neighbour cap of the separation in f4, vehicles"),
      realSpec("autorvo.d_cap_pedestrian", p.d_cap_pedestrian, 0.01, 100, "m",
               "per-neighbour cap of the separation in f4, pedestrians"),
      boolSpec("autorvo.clamp_type_weight", p.clamp_type_weight,
               "clamp f3's type weight 1 + C_A - C_n at 0 (no attraction to larger agents)"),
      boolSpec("autorvo.cap_f3", p.cap_f3, "cap f3's centre distances at the f4 cap D_cap too"),
      choiceSpec("autorvo.steering_law", p.steering_law, laws,
                 "law phi° = f(a, d°) for the preferred steering"),
      realSpec("autorvo.k_la", p.k_la, 0, 10, "s", "pure-pursuit look-ahead gain (l_d = k_la v')"),
      realSpec("autorvo.lookahead_min_wheelbases", p.lookahead_min_wheelbases, 0.1, 10, "1",
               "minimum look-ahead in wheelbases (cars, tricycles)"),
      realSpec("autorvo.lookahead_min_bicycle", p.lookahead_min_bicycle, 0.1, 20, "m",
               "minimum look-ahead of bicycles (type_code 2)"),
      realSpec("autorvo.turn_label_threshold", p.turn_label_threshold, 0, 1, "rad",
               "|phi°| above this labels the step Left / Right"),
  };
}

AutoRvoParams AutoRvoParams::from(const ParamSet* params) {
  AutoRvoParams p;
  if (params == nullptr) return p;
  const auto& values = params->values();
  auto get = [&values](const char* name, double fallback) {
    const auto it = values.find(name);
    return it != values.end() ? it->second : fallback;
  };
  auto getInt = [&](const char* name, int fallback) {
    return static_cast<int>(std::lround(get(name, fallback)));
  };
  auto getBool = [&](const char* name, bool fallback) {
    return get(name, fallback ? 1.0 : 0.0) != 0.0;
  };
  p.a = get("autorvo.a", p.a);
  p.b = get("autorvo.b", p.b);
  p.c = get("autorvo.c", p.c);
  p.d = get("autorvo.d", p.d);
  p.e = get("autorvo.e", p.e);
  p.normalize = getBool("autorvo.normalize", p.normalize);
  p.normalize_floor = get("autorvo.normalize_floor", p.normalize_floor);
  p.sigma = get("autorvo.sigma", p.sigma);
  p.kappa = get("autorvo.kappa", p.kappa);
  p.kappa_follow = get("autorvo.kappa_follow", p.kappa_follow);
  p.right_bias = get("autorvo.right_bias", p.right_bias);
  p.detour_clearance = get("autorvo.detour_clearance", p.detour_clearance);
  p.wait_brake = getBool("autorvo.wait_brake", p.wait_brake);
  p.hold_level = getBool("autorvo.hold_level", p.hold_level);
  p.roadmap = getBool("autorvo.roadmap", p.roadmap);
  p.roadmap_margin = get("autorvo.roadmap_margin", p.roadmap_margin);
  p.arc_free_distance = getInt("autorvo.free_distance", p.arc_free_distance ? 0 : 1) == 0;
  p.mu = get("autorvo.mu", p.mu);
  p.reaction_time = get("autorvo.reaction_time", p.reaction_time);
  p.gravity = get("autorvo.gravity", p.gravity);
  p.pref_speed_factor = get("autorvo.pref_speed_factor", p.pref_speed_factor);
  p.arrival_decel = get("autorvo.arrival_decel", p.arrival_decel);
  const int rule = getInt("autorvo.speedup_rule", static_cast<int>(p.speedup));
  p.speedup = rule == 1 ? SpeedupRule::WindowTop : (rule == 2 ? SpeedupRule::Off : SpeedupRule::VMax);
  p.grid_v = std::max(1, getInt("autorvo.grid_v", p.grid_v));
  p.grid_phi = std::max(1, getInt("autorvo.grid_phi", p.grid_phi));
  p.literal_window = getInt("autorvo.sampling_range", p.literal_window ? 1 : 0) == 1;
  p.ped_heading_span = get("autorvo.ped_heading_span", p.ped_heading_span);
  p.ped_fan_span = std::clamp(get("autorvo.ped_fan_span", p.ped_fan_span), 1e-3, kPi / 2);
  p.ped_fan_follows_goal = static_cast<PedFanFollows>(
      std::clamp(getInt("autorvo.ped_fan_follows_goal", static_cast<int>(p.ped_fan_follows_goal)), 0, 2));
  p.ped_escape_speed = get("autorvo.ped_escape_speed", p.ped_escape_speed);
  p.ped_step_back = getBool("autorvo.ped_step_back", p.ped_step_back);
  p.reverse = getBool("autorvo.reverse", p.reverse);
  p.reverse_trigger = get("autorvo.reverse_trigger", p.reverse_trigger);
  p.reverse_resume = get("autorvo.reverse_resume", p.reverse_resume);
  p.reverse_speed_factor = get("autorvo.reverse_speed_factor", p.reverse_speed_factor);
  p.reverse_margin = get("autorvo.reverse_margin", p.reverse_margin);
  p.turn_round_angle = get("autorvo.turn_round_angle", p.turn_round_angle);
  p.turn_round_standing_angle = get("autorvo.turn_round_standing_angle", p.turn_round_standing_angle);
  p.orbit_breaker = getBool("autorvo.orbit_breaker", p.orbit_breaker);
  p.reverse_reaction_time = get("autorvo.reverse_reaction_time", p.reverse_reaction_time);
  p.reverse_stop_margin = get("autorvo.reverse_stop_margin", p.reverse_stop_margin);
  p.reverse_yield = getBool("autorvo.reverse_yield", p.reverse_yield);
  p.yield_range = get("autorvo.yield_range", p.yield_range);
  p.yield_patience = get("autorvo.yield_patience", p.yield_patience);
  p.yield_pass_range = get("autorvo.yield_pass_range", p.yield_pass_range);
  p.stand_unwind = getBool("autorvo.stand_unwind", p.stand_unwind);
  p.contact_escape = getBool("autorvo.contact_escape", p.contact_escape);
  p.reverse_unwind = getBool("autorvo.reverse_unwind", p.reverse_unwind);
  p.reverse_static = getBool("autorvo.reverse_static", p.reverse_static);
  p.rollback_brake = getBool("autorvo.rollback_brake", p.rollback_brake);
  p.speedup_turn_cap = getBool("autorvo.speedup_turn_cap", p.speedup_turn_cap);
  p.ped_turn_guard = getBool("autorvo.ped_turn_guard", p.ped_turn_guard);
  p.predict_braking = getBool("autorvo.predict_braking", p.predict_braking);
  const int decel = getInt("autorvo.predict_decel", static_cast<int>(p.predict_decel));
  p.predict_decel = decel == 0 ? PredictDecel::Off
                               : (decel == 2 ? PredictDecel::Hard : PredictDecel::Soft);
  p.horizon = get("autorvo.horizon", p.horizon);
  p.check_step = std::max(1e-3, get("autorvo.check_step", p.check_step));
  p.brake_after_tau = getBool("autorvo.brake_after_tau", p.brake_after_tau);
  p.margin_vehicle = get("autorvo.margin_vehicle", p.margin_vehicle);
  p.margin_other = get("autorvo.margin_other", p.margin_other);
  p.prediction_buffer = get("autorvo.prediction_buffer", p.prediction_buffer);
  p.k_max = std::max(0, getInt("autorvo.k_max", p.k_max));
  p.range_approach = getBool("autorvo.range_approach", p.range_approach);
  p.range_pedestrian = get("autorvo.range_pedestrian", p.range_pedestrian);
  p.range_bicycle = get("autorvo.range_bicycle", p.range_bicycle);
  p.range_tricycle = get("autorvo.range_tricycle", p.range_tricycle);
  p.range_car = get("autorvo.range_car", p.range_car);
  p.d_cap_vehicle = get("autorvo.d_cap_vehicle", p.d_cap_vehicle);
  p.d_cap_pedestrian = get("autorvo.d_cap_pedestrian", p.d_cap_pedestrian);
  p.clamp_type_weight = getBool("autorvo.clamp_type_weight", p.clamp_type_weight);
  p.cap_f3 = getBool("autorvo.cap_f3", p.cap_f3);
  const int laws = static_cast<int>(steeringLaws().size());
  p.steering_law = std::clamp(getInt("autorvo.steering_law", p.steering_law), 0, laws - 1);
  p.k_la = get("autorvo.k_la", p.k_la);
  p.lookahead_min_wheelbases = get("autorvo.lookahead_min_wheelbases", p.lookahead_min_wheelbases);
  p.lookahead_min_bicycle = get("autorvo.lookahead_min_bicycle", p.lookahead_min_bicycle);
  p.turn_label_threshold = get("autorvo.turn_label_threshold", p.turn_label_threshold);
  return p;
}

// ---------------------------------------------------------------------------------------------
// [SECTION] steering laws

double purePursuitLaw(const SteeringQuery& q) {
  // Beyond +-pi/2 the target is behind: full lock towards its side (sin saturates at +-1).
  const double alpha = std::clamp(q.alpha, -0.5 * kPi, 0.5 * kPi);
  const double lookahead = std::max(q.lookahead_min, q.lookahead_gain * std::max(0.0, q.v));
  const double phi = std::atan2(2.0 * q.wheelbase * std::sin(alpha), lookahead);
  return std::clamp(phi, -q.phi_max, q.phi_max);
}

double proportionalLaw(const SteeringQuery& q) { return std::clamp(q.alpha, -q.phi_max, q.phi_max); }

const std::vector<SteeringLaw>& steeringLaws() {
  static const std::vector<SteeringLaw> laws = {
      {"pure_pursuit", &purePursuitLaw,
       "atan2(2 L sin(alpha), max(l_min, k_la v')) (spec 3.6 step 3)"},
      {"proportional", &proportionalLaw, "phi° = alpha clamped to +-phi_max"},
  };
  return laws;
}

namespace {

// ---------------------------------------------------------------------------------------------
// [SECTION] fast CTMAT kernels
// The rollout evaluates thousands of tuple pairs per decision, so it uses the prepared form of the
// spec 2.5 closed forms (engine/geometry.hpp: per-tuple constants computed once per agent type and
// only rotated when a shape is placed, sqrt instead of hypot). Local names for readability.

using FastTuple = PreparedTuple;
using FastShape = PreparedShape;

inline FastShape makeTemplate(const CtmatShape& shape) { return prepareShape(shape); }
inline FastShape makeEdges(const Polygon& poly) { return preparePolygonEdges(poly); }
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
// [SECTION] scratch

// A neighbour as the rollout sees it.
struct Slot {
  bool obstacle = false;
  int index = -1;                  // snap.agents or snap.obstacles index
  const AgentType* type = nullptr; // agents only
  AgentState state;                // agents only
  double gap = 0.0;                // bounding-circle gap from findNeighbours (m)
  bool neighbour = true;           // one of the K neighbours (fan, cost); else filter only
  double margin = 0.0;             // required separation (m)
  double buffer_now = 0.0;         // prediction buffer from the first check on (m)
  double buffer_tau = 0.0;         // further buffer reached linearly at t = tau (m)
  double buffer_cap = 1e300;       // the buffer never exceeds the current excess over margin
  double sep_now = 1e300;          // current separation, exact below margin + buffers (m)
  double weight = 1.0;             // f3 type weight
  bool braking = false;            // filter-only copy of an agent slot predicted braking
  double brake_rate = 0.0;         // m/s^2 of that braking (0: the type's full rate)
};

// Where slot sl's agent is t seconds on, braking along its arc from now at its type's rate
// (backing: the reverse gear's throttle rate, engine/kinematics) until it stops.
AgentState brakingPose(const Slot& sl, double tan_phi, double t) {
  const double v = std::abs(sl.state.v);
  const double b = sl.brake_rate > 0.0 ? sl.brake_rate
                                       : (sl.state.v < 0.0 ? sl.type->a_max : sl.type->b_max);
  if (b > 0.0) t = std::min(t, v / b);
  return integrateArcTan(sl.state, sl.type->wheelbase, 1.0, sl.state.phi, tan_phi,
                         std::copysign(v * t - 0.5 * b * t * t, sl.state.v));
}

// How much farther than its present shape a body reaches once turned about its reference point
// (m): the disc of its farthest point, less the depth of that point inside the shape now (a
// walker 0.25 - 0.15 = 0.10 m).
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

struct Candidate {
  double v = 0.0;
  double steer = 0.0;    // phi (vehicles) or world heading (pedestrians)
  int column = 0;        // steering column (shares the speed limit)
  double v_limit = 0.0;
  bool feasible = false;
  RejectReason reason = RejectReason::None;
  double min_clearance = kNaN;
  double min_clearance_obstacles = kNaN;  // the same over obstacles only
  Vec2 pos_tau;
  double f[5] = {0, 0, 0, 0, 0};
  double f_norm[5] = {0, 0, 0, 0, 0};
  double cost = kNaN;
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
  std::vector<Candidate> cands;
  std::vector<PlacedShape> obstacle_edges;    // used only without prepare()
  std::vector<FastShape> obstacle_fast;       // used only without prepare()
  std::vector<FastShape> templates;           // used only without prepare()
  std::vector<FastShape> future_fast;         // [slot * times.size() + k]
  FastShape me;
  FastShape probe;
  MinkowskiSum mink;
};

Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

// Grows a vector of placed shapes without ever shrinking it, so inner buffers stay warm.
void ensureShapes(std::vector<PlacedShape>& v, std::size_t n) {
  if (v.size() < n) v.resize(n);
}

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

// Polygon edges as zero-radius tuples, so the CTMAT Minkowski machinery gives exact ray entries.
void polygonEdgesInto(const Polygon& poly, PlacedShape& out) {
  out.tuples.clear();
  const std::size_t n = poly.vertices.size();
  const std::size_t edges = n >= 3 ? n : (n == 2 ? 1 : 0);
  for (std::size_t k = 0; k < edges; ++k)
    out.tuples.push_back({{poly.vertices[k], 0.0}, {poly.vertices[(k + 1) % n], 0.0}});
  out.bound = polygonBound(poly);
}

// Distance (m) `me` can translate along the unit direction `dir` before touching `other`
// (ray entry into other (+) (-me)); +infinity if never, 0 if already touching. `best` lets far
// or lateral shapes be skipped by their bounding circles.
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

// How far a walker's boundary can move when it turns on the spot (m). A rotated hull of discs
// stays within max_k |R c_k - c_k| <= 2 offset of itself; a centrally symmetric one (like the
// two-shoulder walker) is the same after a half turn, so no turn needs more than 90 degrees:
// sqrt(2) offset. Vehicles do not turn on the spot: 0.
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

// How far neighbour B can end up from its constant-control prediction within one control
// interval tau if it picks any other admissible control (it re-plans at the same instant).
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

double neighbourRangeFor(const AutoRvoParams& p, const AgentType& t) {
  if (t.motion == MotionModel::Pedestrian) return p.range_pedestrian;
  if (t.type_code <= 2) return p.range_bicycle;
  if (t.type_code == 3) return p.range_tricycle;
  return p.range_car;
}

double lookaheadMinFor(const AutoRvoParams& p, const AgentType& t) {
  return t.type_code == 2 ? p.lookahead_min_bicycle : p.lookahead_min_wheelbases * t.wheelbase;
}

// ---------------------------------------------------------------------------------------------
// [SECTION] method

class AutoRvoMethod final : public Method {
 public:
  std::string name() const override { return "autorvo"; }

  void prepare(const Snapshot& snap) override {
    p_ = AutoRvoParams::from(snap.params);
    templates_.clear();
    if (snap.types != nullptr)
      for (const AgentType& t : *snap.types) templates_.push_back(makeTemplate(t.shape));
    max_speed_ = 0.0;
    if (snap.agents != nullptr)
      for (const Agent& a : *snap.agents) max_speed_ = std::max(max_speed_, std::abs(a.state.v));
    const std::size_t n = snap.obstacles != nullptr ? snap.obstacles->size() : 0;
    obstacle_edges_.resize(n);
    obstacle_fast_.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      polygonEdgesInto((*snap.obstacles)[k], obstacle_edges_[k]);
      obstacle_fast_[k] = makeEdges((*snap.obstacles)[k]);
    }
    // Roadmaps per type: rebuilt only when the obstacles or a clearance change (static worlds
    // build them once).
    if (!p_.roadmap || n == 0 || snap.types == nullptr) {
      roadmaps_.clear();
      roadmap_key_.clear();
    } else {
      std::vector<double> key;
      for (const Polygon& poly : *snap.obstacles) {
        key.push_back(static_cast<double>(poly.vertices.size()));
        for (const Vec2 v : poly.vertices) {
          key.push_back(v.x);
          key.push_back(v.y);
        }
      }
      for (const AgentType& t : *snap.types) key.push_back(0.5 * t.width + p_.roadmap_margin);
      if (key != roadmap_key_) {
        roadmaps_.clear();
        for (const AgentType& t : *snap.types)
          roadmaps_.emplace_back(*snap.obstacles, 0.5 * t.width + p_.roadmap_margin);
        roadmap_key_ = std::move(key);
      }
    }
  }

  Decision decide(const Snapshot& snap, std::size_t i, Inspection* ins) const override;

 private:
  AutoRvoParams p_;
  std::vector<FastShape> templates_;       // per agent type, body frame
  std::vector<PlacedShape> obstacle_edges_; // polygon edges for ray entries
  std::vector<FastShape> obstacle_fast_;    // the same for the separation kernels
  double max_speed_ = 0.0;  // fastest agent in the snapshot (m/s), bounds the approach range
  std::vector<Roadmap> roadmaps_;    // per agent type (clearance = half width + roadmap_margin)
  std::vector<double> roadmap_key_;  // obstacles and clearances the roadmaps were built for
};

Decision AutoRvoMethod::decide(const Snapshot& snap, std::size_t i, Inspection* ins) const {
  const AutoRvoParams& p = p_;
  Scratch& S = scratch();
  const Agent& A = (*snap.agents)[i];
  const AgentType& T = snap.typeOf(A);
  const bool ped = T.motion == MotionModel::Pedestrian;
  const AgentState s0 = A.state;
  const double tau = snap.control_interval > 0.0 ? snap.control_interval : 0.1;
  // The rollout replays the world's own integration: n_sub steps of stepAgent per interval.
  const int n_sub =
      snap.dt > 0.0 ? std::max(1, static_cast<int>(std::lround(tau / snap.dt))) : 1;
  const double dt_sub = tau / n_sub;
  const PlacedShape& my_shape = (*snap.shapes)[i];
  const Vec2 apex = referencePointOf(T, s0);
  const Vec2 centre = footprintCentreOf(T, s0);

  // Caches built by prepare(); rebuilt per thread (slow path) if prepare() did not see them.
  const std::size_t n_obst = snap.obstacles != nullptr ? snap.obstacles->size() : 0;
  const std::vector<PlacedShape>* oedges = &obstacle_edges_;
  const std::vector<FastShape>* ofast = &obstacle_fast_;
  const std::vector<FastShape>* templates = &templates_;
  if (obstacle_fast_.size() != n_obst) {
    ensureShapes(S.obstacle_edges, n_obst);
    S.obstacle_fast.resize(n_obst);
    for (std::size_t k = 0; k < n_obst; ++k) {
      polygonEdgesInto((*snap.obstacles)[k], S.obstacle_edges[k]);
      S.obstacle_fast[k] = makeEdges((*snap.obstacles)[k]);
    }
    oedges = &S.obstacle_edges;
    ofast = &S.obstacle_fast;
  }
  if (templates_.size() != snap.types->size()) {
    S.templates.clear();
    for (const AgentType& t : *snap.types) S.templates.push_back(makeTemplate(t.shape));
    templates = &S.templates;
  }
  const FastShape& my_template = (*templates)[static_cast<std::size_t>(A.type_index)];

  // ---- 1. Neighbours: range grows with the stopping distance plus the body length.
  const double range =
      std::max(neighbourRangeFor(p, T),
               stoppingDistance(s0.v, p.reaction_time, p.gravity, p.mu) + T.length());
  // Neighbours approaching the agent count from farther away: their own approach over the
  // reaction time is added to the range (head-on traffic closes at the sum of the speeds).
  // Besides these K neighbours (fan spaces and cost), every agent that could reach the agent
  // within the check horizon is rolled out by the filter: safety never depends on K.
  const double approach_cap = p.range_approach ? p.reaction_time * max_speed_ : 0.0;
  const double horizon = std::max(tau, p.horizon);
  const double my_reach = (std::abs(s0.v) + std::max(T.a_max, T.b_max) * tau) * horizon;
  const double query =
      std::max(range + approach_cap, my_reach + max_speed_ * horizon + 0.5);
  findNeighbours(snap, i, query, -1, range, S.found);
  // A walker keeps room to turn on the spot (part of the soft buffer).
  const double own_room = p.prediction_buffer * turnSweep(T);
  S.slots.clear();
  std::size_t agents_kept = 0;
  for (const Neighbour& n : S.found) {
    bool neighbour = true;
    if (n.kind == Neighbour::Kind::Agent) {
      const Agent& B = (*snap.agents)[static_cast<std::size_t>(n.index)];
      const double reach = my_reach + std::abs(B.state.v) * horizon + 0.5;
      neighbour = agents_kept < static_cast<std::size_t>(p.k_max) && n.gap <= range;
      if (!neighbour && agents_kept < static_cast<std::size_t>(p.k_max) && p.range_approach) {
        const Vec2 away = normalized(footprintCentreOf(snap.typeOf(B), B.state) - centre);
        const double closing =
            std::max(0.0, -B.state.v * dot(unitFromAngle(B.state.theta), away));
        neighbour = n.gap <= range + p.reaction_time * closing;
      }
      if (!neighbour && n.gap > reach) continue;  // can neither matter nor reach the agent
      if (neighbour) ++agents_kept;
    }
    Slot s;
    s.neighbour = neighbour;
    s.obstacle = n.kind == Neighbour::Kind::Obstacle;
    s.index = n.index;
    s.gap = n.gap;
    s.buffer_now = own_room;
    if (s.obstacle) {
      s.margin = p.margin_other;
      s.weight = 1.0;
    } else {
      const Agent& B = (*snap.agents)[static_cast<std::size_t>(n.index)];
      s.type = &snap.typeOf(B);
      s.state = B.state;
      const bool vehicles = !ped && s.type->motion == MotionModel::Car;
      s.margin = vehicles ? p.margin_vehicle : p.margin_other;
      double now = 0.0, at_tau = 0.0;
      predictionBuffer(*s.type, s.state, tau, now, at_tau);
      s.buffer_now += p.prediction_buffer * now;
      s.buffer_tau = p.prediction_buffer * at_tau;
      s.weight = 1.0 + T.type_code - s.type->type_code;
      if (p.clamp_type_weight) s.weight = std::max(0.0, s.weight);
    }
    S.slots.push_back(s);
  }
  // [choice, beyond the paper] predict_braking: every moving agent is also checked as braking
  // at its type's rate (a filter-only copy of its slot), so a sample must be safe whether the
  // neighbour holds its controls or brakes. The fallback ranks samples against braking
  // neighbours; without this, the filter before it never considers that case.
  if (p.predict_braking) {
    const std::size_t original = S.slots.size();
    for (std::size_t k = 0; k < original; ++k) {
      const Slot& sl = S.slots[k];
      if (sl.obstacle || sl.state.v == 0.0) continue;
      Slot b = sl;
      b.neighbour = false;
      b.braking = true;
      S.slots.push_back(b);
    }
  } else if (p.predict_decel != PredictDecel::Off) {
    // [choice, beyond the paper] predict_decel: a vehicle braking now is also checked going on
    // braking at its present rate until it stops. Held at constant speed it looks as if it
    // clears the way it is about to stop in (docs/autorvo-method.md, 2026-12-21).
    const std::size_t original = S.slots.size();
    for (std::size_t k = 0; k < original; ++k) {
      const Slot& sl = S.slots[k];
      if (sl.obstacle || sl.type->motion != MotionModel::Car || !(sl.state.v > 0.05)) continue;
      const Controls& u = (*snap.agents)[static_cast<std::size_t>(sl.index)].last_controls;
      if (u.reverse || !(u.u_t < -1e-3)) continue;
      Slot b = sl;
      b.neighbour = false;
      b.braking = true;
      b.brake_rate = -u.u_t * sl.type->b_max;
      S.slots.push_back(b);
    }
  }
  const std::size_t n_slots = S.slots.size();

  // Check times of the filter: the world's integration steps over tau, then every check_step up
  // to H_c = max(tau, horizon). Slot s's shape at check k will be future_fast[s * stride + 1 + k];
  // entry s * stride is its current shape.
  S.times.clear();
  for (int k = 1; k <= n_sub; ++k) S.times.push_back(dt_sub * k);
  for (int j = 1;; ++j) {
    const double t = tau + p.check_step * j;
    if (t > horizon + 1e-9) break;
    S.times.push_back(t);
  }
  if (S.times.back() < horizon - 1e-9) S.times.push_back(horizon);
  const std::size_t nt = S.times.size();
  const std::size_t k_tau = static_cast<std::size_t>(n_sub - 1);
  const std::size_t stride = nt + 1;
  if (S.future_fast.size() < n_slots * stride) S.future_fast.resize(n_slots * stride);
  for (std::size_t k = 0; k < n_slots; ++k) {
    const Slot& sl = S.slots[k];
    if (sl.obstacle) continue;
    const std::size_t j = static_cast<std::size_t>(sl.index);
    placeFast((*templates)[static_cast<std::size_t>((*snap.agents)[j].type_index)],
              poseOf(sl.state), S.future_fast[k * stride]);
  }
  // An agent already inside a neighbour's buffer zone is not asked to jump out of it at once,
  // only not to get closer (5 mm slack): the buffer is capped at the current excess over the
  // margin. Otherwise standing still is the only candidate that passes, and it passes forever.
  placeFast(my_template, poseOf(s0), S.me);
  for (std::size_t k = 0; k < n_slots; ++k) {
    Slot& sl = S.slots[k];
    const double full = sl.margin + sl.buffer_now + sl.buffer_tau;
    const FastShape& other = sl.obstacle ? (*ofast)[static_cast<std::size_t>(sl.index)]
                                         : S.future_fast[k * stride];
    const double sep_now =
        sl.obstacle
            ? fastPolygonSeparation(S.me, other, (*snap.obstacles)[static_cast<std::size_t>(sl.index)],
                                    full)
            : fastSeparation(S.me, other, full);
    sl.buffer_cap = std::max(0.0, sep_now - sl.margin - 0.005);
    sl.sep_now = sep_now;
  }

  // ---- 2. Fan spaces from the reference point and the preferred direction d°. The goal
  // direction h points at the next waypoint round the obstacles (the goal when it is in sight).
  Waypoint wp{A.goal, 0.0, true};
  if (p.roadmap && !A.reached_goal && static_cast<std::size_t>(A.type_index) < roadmaps_.size())
    wp = roadmaps_[static_cast<std::size_t>(A.type_index)].next(apex, A.goal);
  Vec2 target = wp.point;  // the passing rule (below) may aim f5 beside a head-on opponent
  const Vec2 to_goal = target - apex;
  const double goal_dist = norm(to_goal);
  const double goal_rel = goal_dist > 1e-9 ? wrapAngle(angleOf(to_goal) - s0.theta) : 0.0;
  FanFrame fan;
  fan.apex = apex;
  fan.heading = s0.theta;
  fan.span = ped ? p.ped_fan_span : std::clamp(T.phi_max, 1e-3, kPi / 2);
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
  bool fan_turned = false;  // the fan is about the target, not the heading
  if (ped && p.ped_fan_follows_goal != PedFanFollows::Off && !A.reached_goal &&
      std::abs(s0.v) < 0.05 && std::abs(goal_rel) > fan.span) {
    constexpr double kWalkerClear = 1.0;  // m
    bool walker_near = false;
    bool obstacle_near = false;
    for (std::size_t k = 0; k < n_slots && !walker_near; ++k) {
      const Slot& sl = S.slots[k];
      if (sl.obstacle) {
        obstacle_near = obstacle_near || sl.neighbour;
        continue;
      }
      walker_near = sl.type->motion == MotionModel::Pedestrian && sl.sep_now < kWalkerClear;
    }
    const bool applies = p.ped_fan_follows_goal == PedFanFollows::Always || obstacle_near;
    if (applies && !walker_near) {
      fan.heading = wrapAngle(s0.theta + goal_rel);
      fan_turned = true;
    }
  }
  // Angles in the fan's frame (bit for bit the body's when the fan is about the heading).
  const double fan_goal_rel = fan_turned ? wrapAngle(goal_rel + s0.theta - fan.heading) : goal_rel;
  fan.range = range;
  fan.cut = goal_dist + wp.remaining;
  const double free_width = p.sigma * T.width;
  // [choice, beyond the paper] The paper's d° passes a boundary point at half the agent's width:
  // the body then grazes it, the filter keeps it off, and it creeps behind (narrow-street's
  // standoff, docs/robustness.md). detour_clearance widens that line for h and the detours.
  const double pass_width = T.width + 2.0 * p.detour_clearance;
  // The neighbours' occlusions: obstacles as they stand, agent slot k as shapeOf(k) (now, at
  // kappa, or with the leaders at kappa_follow).
  auto castOcclusions = [&](std::vector<Occlusion>& out, auto&& shapeOf) {
    out.clear();
    for (std::size_t k = 0; k < n_slots; ++k) {
      const Slot& s = S.slots[k];
      if (!s.neighbour) continue;
      if (s.obstacle)
        addPolygonOcclusions(fan, (*snap.obstacles)[static_cast<std::size_t>(s.index)],
                             static_cast<int>(k), out);
      else
        addShapeOcclusions(fan, shapeOf(k), static_cast<int>(k), out);
    }
  };
  castOcclusions(S.occ, [&](std::size_t k) -> const PlacedShape& {
    return (*snap.shapes)[static_cast<std::size_t>(S.slots[k].index)];
  });
  buildFanGaps(fan, S.occ, free_width, S.gaps);
  const PreferredDirection pd =
      choosePreferredDirection(fan, S.gaps, fan_goal_rel, pass_width, p.right_bias);
  const bool free_now = pd.goal_free;
  // An agent at its goal holds its heading. d_rel is relative to the body's heading.
  const double d_rel = A.reached_goal ? 0.0
                       : fan_turned     ? wrapAngle(fan.heading + pd.rel - s0.theta)
                                        : pd.rel;
  const double d_abs = wrapAngle(s0.theta + d_rel);

  // ---- 3. Preferred steering phi° (vehicles) or heading theta° (pedestrians).
  double phi_pref = 0.0;
  double theta_pref = s0.theta;
  bool orbiting = false;  // the orbit breaker drives straight: f5 would pull it back in
  bool turning_round = false;  // target behind beyond turn_round_angle: f5 left out
  bool turning_lock = false;   // beyond turn_round_angle itself: either lock gets there
  bool round_from_standing = false;  // the turn round was begun standing (or goes on from it)
  if (ped) {
    theta_pref = d_abs;
  } else {
    SteeringQuery q;
    q.alpha = wrapAngle(d_rel);
    q.wheelbase = T.wheelbase;
    q.v = s0.v;
    q.phi_max = T.phi_max;
    q.lookahead_gain = p.k_la;
    q.lookahead_min = lookaheadMinFor(p, T);
    phi_pref = steeringLaws()[static_cast<std::size_t>(p.steering_law)].fn(q);
    // [choice, beyond the paper] A goal inside the tightest turning circle on its side cannot be
    // reached by steering towards it: the footprint centre circles it for good (the roundabout's
    // tricycle orbited its goal for 70 s). Drive straight until the goal is outside that circle
    // by less than the goal tolerance, then turn in.
    if (p.orbit_breaker && !A.reached_goal && wp.remaining <= 0.0 && std::tan(T.phi_max) > 1e-9) {
      const double radius = T.wheelbase / std::tan(T.phi_max);
      const double side = goal_rel >= 0.0 ? 1.0 : -1.0;
      const Vec2 fc = T.footprintCentre();
      const Vec2 turn_centre = poseOf(s0).apply(Vec2{0.0, side * radius});
      const double traced = std::hypot(fc.x, fc.y - side * radius);
      if (norm(A.goal - turn_centre) < traced - A.goal_tolerance) {
        phi_pref = 0.0;
        orbiting = true;
      }
    }
    // [choice, beyond the paper] With its target far behind, any forward motion of a vehicle
    // first moves it away: the distance term f5 then rates standing still best and outweighs v°
    // (the bottleneck's bicycle stood beside the wall for 75 s with v° = 0.7 m/s). f5 is left out
    // until the target is within turn_round_angle of the heading.
    // A standing vehicle has only [0, a_max tau] to choose from: f5's few millimetres, stretched
    // by the normalisation, then beat v° already from 90 degrees (traffic-1's tricycle stood
    // 38 s with its goal 137 degrees behind). Standing, turn_round_standing_angle applies, and
    // while it drives forward it goes on applying (AgentMemory::turning_round) until the target
    // is within it: with the wider angle back once it moved, f5 stopped it again, and it crept
    // in pulses. (Rolling backwards f5 stays: it is what stops the roll.)
    const bool standing = std::abs(s0.v) < 0.05;
    const bool kept = A.memory.turning_round && s0.v > -0.05;
    const double round_angle = standing || kept
                                   ? std::min(p.turn_round_angle, p.turn_round_standing_angle)
                                   : p.turn_round_angle;
    if (!A.reached_goal && std::abs(goal_rel) > round_angle) turning_round = true;
    round_from_standing = standing || kept;
    turning_lock = turning_round && std::abs(goal_rel) > p.turn_round_angle;
  }

  // ---- 4. Speed bounds. l = free distance of the whole shape along a direction.
  // [choice, beyond the paper] Contact escape: a body within kContactRange now (touching, or
  // a few mm inside after an emergency) gives l = 0 in every direction, so every speed limit is
  // 0 and both stand for good (a tricycle and a car, 72 s on dense-200). With contact_escape
  // such a body blocks only motions that close on it; the filter still keeps every separation.
  constexpr double kContactRange = 0.02;  // m
  auto touching = [&](const Slot& s) { return p.contact_escape && s.sep_now < kContactRange; };
  auto freeDistance = [&](const PlacedShape& shape, Vec2 dir) {
    double best = range;
    std::optional<PlacedShape> shifted;  // `shape` 1 cm along dir, made when first needed
    for (const Slot& s : S.slots) {
      const PlacedShape& other = s.obstacle ? (*oedges)[static_cast<std::size_t>(s.index)]
                                            : (*snap.shapes)[static_cast<std::size_t>(s.index)];
      if (touching(s)) {
        if (!shifted) {
          shifted = shape;
          const Vec2 step = dir * 0.01;
          for (Tuple& t : shifted->tuples) {
            t.a.c = t.a.c + step;
            t.b.c = t.b.c + step;
          }
          shifted->bound.c = shifted->bound.c + step;
        }
        const double after =
            s.obstacle ? shapePolygonSignedDistance(*shifted, (*snap.obstacles)[static_cast<std::size_t>(s.index)])
                       : shapeSeparation(*shifted, other);
        const double before =
            s.obstacle ? shapePolygonSignedDistance(shape, (*snap.obstacles)[static_cast<std::size_t>(s.index)])
                       : shapeSeparation(shape, other);
        if (after >= before - 1e-6) continue;  // not closing on it (apart, or sliding along)
      }
      best = std::min(best, rayDistance(shape, other, dir, best, S.mink));
    }
    return best;
  };
  // Pedestrians turn on the spot, so their free distance is taken along each sampled heading.
  // The shape is translated as it stands: turning it first could touch a neighbour it is merely
  // brushing and zero the limit of every heading; the filter checks the turned shape anyway.
  auto pedFreeDistance = [&](double heading) {
    return freeDistance(my_shape, unitFromAngle(heading));
  };
  // Vehicles in "arc" mode: free length along the arc of steering phi (the rear axle travels s),
  // by conservative advancement against the neighbours' current shapes. No body point moves
  // farther than s (1 + |kappa| reach), so stepping by clearance / that factor never skips a
  // contact; 2 cm steps at least (backing off if one lands in contact), 1 cm tolerance, and at
  // most 48 steps (then the distance reached, which is conservative).
  double body_reach = 0.0;
  for (const Circle& c : T.shape.circles) body_reach = std::max(body_reach, norm(c.c) + c.r);
  const double l_now = freeDistance(my_shape, unitFromAngle(s0.theta));
  double l_back_now = -1.0;  // along -heading, computed when a backward motion needs it
  // direction +1: forward along the arc, -1: backward.
  // The same arc is asked for several times per decision (the grid's columns, the back-out room,
  // the preferred steering): each (phi, direction) is advanced once.
  struct ArcMemo {
    double phi, direction, distance;
  };
  std::array<ArcMemo, 48> arc_memo;
  std::size_t arc_memo_size = 0;
  // static_only: count only bodies that will not move (obstacles, agents parked at their goal).
  auto isStatic = [&](const Slot& sl) {
    if (sl.obstacle) return true;
    const Agent& B = (*snap.agents)[static_cast<std::size_t>(sl.index)];
    return B.reached_goal && std::abs(sl.state.v) < 0.05;
  };
  auto arcFreeDistanceUncached = [&](double phi, double direction, bool static_only = false) {
    if (!static_only && (!p.arc_free_distance || std::abs(std::tan(phi)) < 1e-9)) {
      if (direction > 0.0) return l_now;
      if (l_back_now < 0.0) l_back_now = freeDistance(my_shape, -unitFromAngle(s0.theta));
      return l_back_now;
    }
    const double tan_phi = std::tan(phi);
    const double growth = 1.0 + std::abs(tan_phi) / T.wheelbase * body_reach;
    double s = 0.0, s_safe = 0.0;
    for (int it = 0; it < 48; ++it) {
      const AgentState st = integrateArcTan(s0, T.wheelbase, direction, phi, tan_phi, s);
      placeFast(my_template, poseOf(st), S.probe);
      double clear = range;
      for (std::size_t n = 0; n < S.slots.size(); ++n) {
        const Slot& sl = S.slots[n];
        if (static_only && !isStatic(sl)) continue;
        const std::size_t k = static_cast<std::size_t>(sl.index);
        const FastShape& other = sl.obstacle ? (*ofast)[k] : S.future_fast[n * stride];
        // A body in contact now counts by how much closer it gets (kContactRange to spare).
        const double offset = touching(sl) ? kContactRange - sl.sep_now : 0.0;
        if (fastNorm(S.probe.bound.c - other.bound.c) - S.probe.bound.r - other.bound.r +
                offset >= clear)
          continue;
        // A lower bound beyond 1 m only shortens the step: still conservative.
        clear = std::min(clear, offset + (sl.obstacle ? fastPolygonSeparation(
                                                            S.probe, other, (*snap.obstacles)[k], 1.0)
                                                      : fastSeparation(S.probe, other, 1.0)));
      }
      if (clear <= 0.0) return s_safe;  // a forced minimum step went in: back off
      if (clear <= 0.01) return s;
      s_safe = s;
      s += std::max(clear / growth, 0.02);
      if (s >= range) return range;
    }
    return s;
  };
  auto arcFreeDistance = [&](double phi, double direction = 1.0) {
    for (std::size_t k = 0; k < arc_memo_size; ++k)
      if (arc_memo[k].phi == phi && arc_memo[k].direction == direction)
        return arc_memo[k].distance;
    const double d = arcFreeDistanceUncached(phi, direction);
    if (arc_memo_size < arc_memo.size()) arc_memo[arc_memo_size++] = {phi, direction, d};
    return d;
  };
  // Turning round, either lock gets there; pure pursuit's side (the sign of the angle) may face
  // a wall. Take the other lock when its arc has more free road by a wheelbase. (Not for a
  // target between the two angles: there the goal's side is the way, and a body on that side
  // is for backing out, reverse_static.)
  if (turning_lock) {
    const double lock = phi_pref >= 0.0 ? T.phi_max : -T.phi_max;
    if (arcFreeDistance(-lock) > arcFreeDistance(lock) + T.wheelbase) phi_pref = -lock;
  }
  const double l_pref = ped ? pedFreeDistance(theta_pref) : arcFreeDistance(phi_pref);
  const double v_max1 =
      ped ? kInf : centripetalSpeedLimit(turningRadius(phi_pref, T.wheelbase), p.gravity, p.mu);
  const double v_max2 = brakingSpeedLimit(l_pref, p.reaction_time, p.gravity, p.mu);
  const double v_max3 = T.v_max;
  double v_max_pref = std::min({v_max1, v_max2, v_max3});
  double v_pref = p.pref_speed_factor * v_max_pref;
  if (A.preferred_speed > 0.0) v_pref = std::min(v_pref, A.preferred_speed);

  // ---- 5. kappa-prediction: neighbours extrapolated at their current (v, phi), agent still.
  ensureShapes(S.later, n_slots);
  for (std::size_t k = 0; k < n_slots; ++k) {
    const Slot& s = S.slots[k];
    if (!s.neighbour || s.obstacle) continue;
    // The agent stands still, so a neighbour heading into it stops at contact instead of
    // passing through (otherwise oncoming traffic always looks "gone after kappa").
    double travel = std::max(0.0, s.state.v) * p.kappa;
    if (travel > 0.0) {
      const PlacedShape& now_shape = (*snap.shapes)[static_cast<std::size_t>(s.index)];
      travel = std::min(travel, rayDistance(now_shape, my_shape, unitFromAngle(s.state.theta),
                                            travel, S.mink));
    }
    const AgentState st = integrateArc(s.state, s.type->wheelbase, 1.0, s.state.phi, travel);
    placeShapeInto(s.type->shape, poseOf(st), S.later[k]);
  }
  castOcclusions(S.occ_later, [&](std::size_t k) -> const PlacedShape& { return S.later[k]; });
  buildFanGaps(fan, S.occ_later, free_width, S.gaps_later);
  const bool free_later = goalDirectionFree(fan, S.gaps_later, fan_goal_rel, pass_width);
  // [choice, beyond the paper] Falling in behind: a car whose goal lies beyond its steering
  // range, with a vehicle ahead going its way on that side, sees h blocked now and after kappa
  // (the other keeps pace while this one is held still for only kappa), so it detoured the other
  // way and was led off beside it (traffic-6: car 4 drove 8 s beside car 3 and ended 20 m off
  // its route). Such neighbours (moving, heading within 60 degrees, ahead) are also
  // extrapolated kappa_follow ahead; if h is free then, the car waits and turns in behind.
  bool fell_in_behind = false;
  if (!ped && !A.reached_goal && !free_now && !free_later && p.kappa_follow > p.kappa &&
      std::abs(goal_rel) > fan.span) {
    const Vec2 u = unitFromAngle(s0.theta);
    bool any_leader = false;
    ensureShapes(S.follow, n_slots);
    S.leads.assign(n_slots, 0);
    for (std::size_t k = 0; k < n_slots; ++k) {
      const Slot& s = S.slots[k];
      if (!s.neighbour || s.obstacle) continue;
      if (s.type->motion != MotionModel::Car || !(s.state.v > 0.5) ||
          dot(u, unitFromAngle(s.state.theta)) <= 0.5 ||
          dot(u, footprintCentreOf(*s.type, s.state) - centre) <= 0.0)
        continue;
      any_leader = true;
      S.leads[k] = 1;
      const AgentState st =
          integrateArc(s.state, s.type->wheelbase, 1.0, s.state.phi, s.state.v * p.kappa_follow);
      placeShapeInto(s.type->shape, poseOf(st), S.follow[k]);
    }
    if (any_leader) {
      castOcclusions(S.occ_follow, [&](std::size_t k) -> const PlacedShape& {
        return S.leads[k] ? S.follow[k] : S.later[k];
      });
      buildFanGaps(fan, S.occ_follow, free_width, S.gaps_follow);
      fell_in_behind = goalDirectionFree(fan, S.gaps_follow, fan_goal_rel, pass_width);
    }
  }
  const bool waited = !A.reached_goal && !free_now && (free_later || fell_in_behind);
  const bool sped_up = !A.reached_goal && free_now && !free_later && p.speedup != SpeedupRule::Off;
  if (waited) {
    v_pref = 0.0;
  } else if (sped_up) {
    v_pref = p.speedup == SpeedupRule::VMax ? v_max_pref
                                            : std::min(v_max3, s0.v + T.a_max * tau);
    // [choice, beyond the paper] Speeding up never beyond the speed at which phi°'s turn can
    // be driven (v_max1): a car at 6.4 m/s, wheels still left, phi° at full right lock, sped up
    // to 7.1 m/s towards a parked car and stopped 5.6 cm into it (traffic-2, 350-run ensemble).
    if (p.speedup_turn_cap) v_pref = std::min(v_pref, std::max(v_max1, s0.v));
  }
  // Arrive instead of overshooting: v° never exceeds the speed that stops inside the goal zone.
  const double centre_goal = norm(target - centre) + wp.remaining;
  const double arrival_cap = std::sqrt(2.0 * p.arrival_decel * T.b_max *
                                       std::max(0.0, centre_goal - 0.5 * A.goal_tolerance));
  v_pref = std::min(v_pref, arrival_cap);
  if (A.reached_goal) v_pref = 0.0;

  // [choice, beyond the paper] Backing out: the paper's cars never reverse, so a vehicle that
  // stopped with its nose against a body (no reachable arc has reverse_trigger of free road)
  // stays there for good. It reverses instead, steering against the goal side so the nose swings
  // towards the goal, until some reachable arc has reverse_resume of free road.
  //
  // [choice, beyond the paper] Head-on standoffs: two vehicles stopped nose to nose used to back
  // out both at once, meet again and repeat (narrow street: a car backed 23 m with the oncoming
  // car following it). Of two reversible vehicles stopped or backing nose to nose, only the
  // higher id starts backing out; the lower id waits up to yield_patience for it (then backs
  // too: the other may be boxed in behind). Of two backing nose to nose the lower id stops.
  // The time waited is carried in A.memory.held.
  AgentMemory next;
  AgentId yields_to = -1;  // the head-on opponent this one lets back out first (inspection)
  bool reversing = false;
  const bool vehicle_reverses = !ped && p.reverse && T.v_reverse > 0.0 && !A.reached_goal;
  // The head-on opponent (index into snap.agents, -1: none): the nearest reversible vehicle
  // within yield_range that is stopped or backing, whose heading is more than 120 degrees from
  // this one's, each ahead of the other, lateral offset at most the half widths plus 0.5 m.
  // pass: the nearest such vehicle backing out within yield_pass_range (slot index, -1: none).
  int opp = -1;
  int pass = -1;
  if (vehicle_reverses && p.reverse_yield) {
    const Vec2 u = unitFromAngle(s0.theta);
    double best = kInf, best_pass = kInf;
    const double reach = std::max(p.yield_range, p.yield_pass_range);
    for (std::size_t k = 0; k < n_slots; ++k) {
      const Slot& sl = S.slots[k];
      if (sl.obstacle || sl.gap > reach) continue;
      if (sl.type->motion != MotionModel::Car || !(sl.type->v_reverse > 0.0)) continue;
      const Agent& B = (*snap.agents)[static_cast<std::size_t>(sl.index)];
      if (B.reached_goal || sl.state.v >= 0.05) continue;
      const Vec2 ub = unitFromAngle(sl.state.theta);
      const Vec2 d = footprintCentreOf(*sl.type, sl.state) - centre;
      if (dot(u, ub) >= -0.5 || dot(u, d) <= 0.0 || dot(ub, d) >= 0.0) continue;
      if (std::abs(cross(u, d)) > 0.5 * (T.width + sl.type->width) + 0.5) continue;
      const double sep = fastSeparation(S.me, S.future_fast[k * stride], reach);
      if (p.yield_pass_range > 0.0 && sl.state.v <= -0.05 && s0.v > -0.05 &&
          sep <= p.yield_pass_range && sep < best_pass) {
        best_pass = sep;
        pass = static_cast<int>(k);
      }
      if (sep > p.yield_range) continue;
      if (sep < best ||
          (sep == best && B.id < (*snap.agents)[static_cast<std::size_t>(opp)].id)) {
        best = sep;
        opp = sl.index;
      }
    }
  }
  // Passing: a vehicle whose opponent backs out for it does not follow it straight (their goals
  // lie behind each other, so d° points through it); phi° and the target of f5 become a point
  // beside it, on its right (keep right) or, when the free road sideways does not fit the pass
  // on the right and the left has more to spare, on its left.
  bool pass_right = true;
  if (pass >= 0 && !waited) {
    const Slot& sl = S.slots[static_cast<std::size_t>(pass)];
    // Sides in the opponent's frame (fixed while this one moves): its left is this one's right.
    const Vec2 b_left = unitFromAngle(sl.state.theta + 0.5 * kPi);
    // Free road beside the opponent, against everything but the two of them.
    auto beside = [&](Vec2 dir) {
      const PlacedShape& shape = (*snap.shapes)[static_cast<std::size_t>(sl.index)];
      double best = range;
      for (std::size_t n = 0; n < n_slots; ++n) {
        if (n == static_cast<std::size_t>(pass)) continue;
        const Slot& o = S.slots[n];
        const PlacedShape& other = o.obstacle ? (*oedges)[static_cast<std::size_t>(o.index)]
                                              : (*snap.shapes)[static_cast<std::size_t>(o.index)];
        best = std::min(best, rayDistance(shape, other, dir, best, S.mink));
      }
      return best;
    };
    const double need = T.width + 2.0 * p.margin_vehicle + 0.2;
    const double room_right = beside(b_left), room_left = beside(-b_left);  // this one's sides
    pass_right = room_right + 1e-9 >= std::min(room_left, need);
    if (std::max(room_right, room_left) < need) pass = -1;  // no room to pass on either side
  }
  if (pass >= 0 && !waited) {
    const Slot& sl = S.slots[static_cast<std::size_t>(pass)];
    const Vec2 cb = footprintCentreOf(*sl.type, sl.state);
    const Vec2 b_left = unitFromAngle(sl.state.theta + 0.5 * kPi);
    const double offset = 0.5 * (T.width + sl.type->width) + p.margin_vehicle + 0.5;
    const Vec2 side = pass_right ? b_left : -b_left;
    const Vec2 aim = cb + side * offset;  // beside it, on this one's right or left
    SteeringQuery q;
    q.alpha = wrapAngle(angleOf(aim - apex) - s0.theta);
    q.wheelbase = T.wheelbase;
    q.v = s0.v;
    q.phi_max = T.phi_max;
    q.lookahead_gain = p.k_la;
    q.lookahead_min = lookaheadMinFor(p, T);
    phi_pref = steeringLaws()[static_cast<std::size_t>(p.steering_law)].fn(q);
    target = aim;  // f5 measures the way to the passing point
  }
  if (vehicle_reverses && !waited) {
    const bool stopped = std::abs(s0.v) < 0.05;
    const bool backing = s0.v <= -0.05;
    if (stopped || backing) {
      const Window sw = steeringWindow(T, s0.phi, tau);
      double room = 0.0;
      for (int k = 0; k < 5; ++k) room = std::max(room, arcFreeDistance(gridValue(sw, k, 5)));
      reversing = room < (stopped ? p.reverse_trigger : p.reverse_resume);
      // [choice, beyond the paper] Nose against a body that never moves: another steering
      // with room keeps the rule above from firing, yet the cost rates standing best when
      // every such arc leads away from the goal (traffic-2: a car stood 32 s against a
      // tricycle parked at its goal). The arc of phi° counted against obstacles and parked
      // agents only decides; backing goes on until that arc has reverse_resume of road.
      // While backing, the steering that started it is the one checked (phi° itself may flip
      // between the goal and a detour as the pose changes).
      if (p.reverse_static) {
        const bool remembered = backing && !std::isnan(A.memory.back_steer);
        const double steer = remembered ? A.memory.back_steer : phi_pref;
        if (remembered || (stopped && !reversing)) {
          if (arcFreeDistanceUncached(steer, 1.0, true) <
              (stopped ? p.reverse_trigger : p.reverse_resume)) {
            reversing = true;
            next.back_steer = steer;
          }
        }
      }
      const Agent* B = opp >= 0 ? &(*snap.agents)[static_cast<std::size_t>(opp)] : nullptr;
      if (B != nullptr && A.id < B->id) {
        next.held = A.memory.held + tau;  // time spent in this standoff
        if (reversing && stopped && A.memory.held < p.yield_patience) {
          reversing = false;  // the opponent backs out first
          yields_to = B->id;
        } else if (reversing && backing && B->state.v <= -0.05) {
          reversing = false;  // both backing: this one stops
          yields_to = B->id;
        }
      }
      if (!reversing) next.back_steer = kNaN;
    }
  }
  // Only a turn begun standing is remembered: a moving vehicle's turn round stays at
  // turn_round_angle (kept to 90 degrees, a car that had overshot the bottleneck's gap looped
  // wide round the wall's end).
  next.turning_round = turning_round && round_from_standing && !reversing && s0.v > -0.05;
  if (reversing) {
    v_pref = -p.reverse_speed_factor * T.v_reverse;
    phi_pref = -std::clamp(goal_rel, -T.phi_max, T.phi_max);
    // [choice, beyond the paper] Backing out at full lock into a walker or a wall behind, with
    // the nose against a body, left every sample speed-limited to 0: a car stood 88 s at the
    // bottleneck's wall end. Standing, the wheels may turn anywhere, so phi° becomes the
    // steering nearest the goal's lock whose backward arc has room (else the roomiest); backing,
    // the same keeps it off the lock that has none.
    const double need = p.reverse_stop_margin + 0.2;
    if (p.reverse_unwind && arcFreeDistance(phi_pref, -1.0) < need) {
      const int n_probe = std::max(2, p.grid_phi);
      double best_gap = kInf, best_room = arcFreeDistance(phi_pref, -1.0), roomiest = phi_pref;
      double nearest = kNaN;
      for (int j = 0; j < n_probe; ++j) {
        const double phi = -T.phi_max + 2.0 * T.phi_max * j / (n_probe - 1);
        const double room = arcFreeDistance(phi, -1.0);
        if (room >= need && std::abs(phi - phi_pref) < best_gap) {
          best_gap = std::abs(phi - phi_pref);
          nearest = phi;
        }
        if (room > best_room) {
          best_room = room;
          roomiest = phi;
        }
      }
      phi_pref = std::isnan(nearest) ? roomiest : nearest;
    }
  }

  // ---- 6. Sampling box T x S, the grid, (v°, phi°) and (v_min, phi').
  Window speed_w = speedWindow(T, p.literal_window ? v_pref : s0.v, tau);
  // "It will choose to stop moving in the next state update" (paper 4.1.3).
  if (waited && p.wait_brake) speed_w.hi = speed_w.lo;
  // Backward speeds: while reversing down to -v_reverse; after it, only the slowing backward
  // motion is reachable (the forward gear never speeds up a backward motion).
  if (!ped && (reversing || s0.v < 0.0)) {
    const double v_back = reversing ? -T.v_reverse : std::min(0.0, s0.v);
    speed_w.lo = std::max(v_back, s0.v - T.b_max * tau);
    speed_w.hi = std::max(speed_w.lo, std::min(T.v_max, s0.v + T.a_max * tau));
    if (waited && p.wait_brake) speed_w.hi = std::max(speed_w.lo, std::min(0.0, speed_w.hi));
    // [choice, beyond the paper] Once the backing-out rule has ended, f5 could still rate rolling
    // on backwards best when the goal lies behind (traffic-6: a car rolled back 16 s at a steady
    // 0.28 m/s beside a parked car). Without the rule a backward motion is only slowed, as fast
    // as the gear allows, and a stop is the lowest speed once the window reaches forward.
    if (!reversing && p.rollback_brake) speed_w.lo = std::min(speed_w.hi, 0.0);
  }
  // The arrival cap bounds the samples too (not only v°): otherwise f5 pulls an agent into the
  // goal zone faster than it can stop inside it.
  if (!reversing) speed_w.hi = std::max(speed_w.lo, std::min(speed_w.hi, arrival_cap));
  // At the goal: brake hard, so an agent entering the goal zone at the arrival cap stops within
  // a quarter of the tolerance instead of rolling out of it again.
  if (A.reached_goal) {
    if (speed_w.lo >= 0.0)
      speed_w.hi = speed_w.lo;
    else
      speed_w.lo = speed_w.hi = std::min(0.0, speed_w.hi);
  }
  Window steer_w;
  if (ped) {
    steer_w = {theta_pref - p.ped_heading_span, theta_pref + p.ped_heading_span};
  } else {
    steer_w = steeringWindow(T, s0.phi, tau);
  }
  const int nv = p.grid_v, nc = p.grid_phi;
  S.cands.clear();
  for (int iv = 0; iv < nv; ++iv) {
    for (int ic = 0; ic < nc; ++ic) {
      Candidate c;
      c.v = gridValue(speed_w, iv, nv);
      c.steer = gridValue(steer_w, ic, nc);
      c.column = ic;
      S.cands.push_back(c);
    }
  }
  {
    Candidate c;
    c.v = std::clamp(v_pref, speed_w.lo, speed_w.hi);
    c.steer = ped ? theta_pref : std::clamp(phi_pref, steer_w.lo, steer_w.hi);
    c.column = nc;
    S.cands.push_back(c);
    c.v = speed_w.lo;
    c.steer = ped ? s0.theta : std::clamp(s0.phi, steer_w.lo, steer_w.hi);
    c.column = nc + 1;
    S.cands.push_back(c);
  }
  // Speed limit per steering column: v_max(phi) = min(v_max1(phi), v_max2, v_max3) for vehicles,
  // min(v_max2(theta), v_max3) for pedestrians.
  S.column_limit.assign(static_cast<std::size_t>(nc + 2), 0.0);
  for (int col = 0; col < nc + 2; ++col) {
    const double steer = col < nc ? gridValue(steer_w, col, nc)
                                  : S.cands[S.cands.size() - 2 + (col - nc)].steer;
    double lim;
    if (ped) {
      const double l = col == nc ? l_pref : pedFreeDistance(steer);
      lim = std::min(brakingSpeedLimit(l, p.reaction_time, p.gravity, p.mu), v_max3);
    } else {
      const double v1 = centripetalSpeedLimit(turningRadius(steer, T.wheelbase), p.gravity, p.mu);
      const double l = col == nc ? l_pref : arcFreeDistance(steer);
      lim = std::min({v1, brakingSpeedLimit(l, p.reaction_time, p.gravity, p.mu), v_max3});
    }
    S.column_limit[static_cast<std::size_t>(col)] = lim;
  }
  // [choice, beyond the paper] The backward v_max2: v_max2 keeps a forward motion able to stop
  // short of what is ahead now; nothing did that for a backing vehicle, which then followed a
  // receding neighbour on its prediction and hit it when it stopped (every soak contact). A
  // backward sample's |v| may not exceed the speed that, held for reverse_reaction_time and then
  // braked at the reverse gear's rate a_max, stops reverse_stop_margin short of the nearest body
  // along its backward arc (measured against the bodies as they are now).
  S.column_back_limit.assign(static_cast<std::size_t>(nc + 2), kInf);
  if (!ped && speed_w.lo < 0.0 && p.reverse_reaction_time > 0.0) {
    for (int col = 0; col < nc + 2; ++col) {
      const double steer = col < nc ? gridValue(steer_w, col, nc)
                                    : S.cands[S.cands.size() - 2 + (col - nc)].steer;
      const double l = arcFreeDistance(steer, -1.0) - p.reverse_stop_margin;
      S.column_back_limit[static_cast<std::size_t>(col)] =
          brakingSpeedLimit(l, p.reverse_reaction_time, T.a_max, 1.0);
    }
    // The preferred sample backs no faster than its column allows.
    Candidate& pref = S.cands[S.cands.size() - 2];
    const double back = S.column_back_limit[static_cast<std::size_t>(nc)];
    if (v_pref < -back) v_pref = -back;
    if (pref.v < -back) pref.v = std::min(speed_w.hi, -back);
  }

  // [choice] A walker pressed against a neighbour can find its fan-space direction blocked for
  // its body (the fan is cast from a point): then v° ~ 0 and every term of the cost says "stay".
  // Below ped_escape_speed it takes the sampled heading with the best speed limit weighted by
  // (1 + cos(angle to the goal)) / 2 instead, so sideways still counts and only straight back
  // counts nothing.
  bool escaped = false;
  if (ped && p.ped_escape_speed > 0.0 && v_max_pref < p.ped_escape_speed && !waited &&
      !A.reached_goal) {
    const double goal_abs = wrapAngle(s0.theta + goal_rel);
    auto score = [&](double heading, double limit) {
      return limit * 0.5 * (1.0 + std::cos(wrapAngle(heading - goal_abs)));
    };
    double best = score(theta_pref, v_max_pref);
    int best_col = -1;
    for (int col = 0; col < nc; ++col) {
      const double sc = score(gridValue(steer_w, col, nc), S.column_limit[static_cast<std::size_t>(col)]);
      if (sc > best + 1e-9) {
        best = sc;
        best_col = col;
      }
    }
    if (best_col >= 0) {
      escaped = true;
      theta_pref = gridValue(steer_w, best_col, nc);
      v_max_pref = S.column_limit[static_cast<std::size_t>(best_col)];
      v_pref = p.pref_speed_factor * v_max_pref;
      if (A.preferred_speed > 0.0) v_pref = std::min(v_pref, A.preferred_speed);
      v_pref = std::min(v_pref, arrival_cap);
      Candidate& pref = S.cands[S.cands.size() - 2];
      pref.v = std::clamp(v_pref, speed_w.lo, speed_w.hi);
      pref.steer = theta_pref;
      S.column_limit[static_cast<std::size_t>(nc)] = v_max_pref;
    }
  }

  // ---- 7. Filter. Neighbours roll along their current arcs; their shapes at the check times
  // are shared by every candidate.
  S.centre_tau.resize(n_slots);
  for (std::size_t s = 0; s < n_slots; ++s) {
    const Slot& sl = S.slots[s];
    if (sl.obstacle) continue;
    const FastShape& tpl = (*templates)[static_cast<std::size_t>(
        (*snap.agents)[static_cast<std::size_t>(sl.index)].type_index)];
    const double tan_phi = std::tan(sl.state.phi);
    for (std::size_t k = 0; k < nt; ++k) {
      const AgentState st =
          sl.braking ? brakingPose(sl, tan_phi, S.times[k])
                     : integrateArcTan(sl.state, sl.type->wheelbase, sl.state.v, sl.state.phi,
                                       tan_phi, S.times[k]);
      placeFast(tpl, poseOf(st), S.future_fast[s * stride + 1 + k]);
      if (k == k_tau) S.centre_tau[s] = footprintCentreOf(*sl.type, st);
    }
  }
  const double d_cap = ped ? p.d_cap_pedestrian : p.d_cap_vehicle;
  const bool exact_clearance = ins != nullptr;

  auto controlsFor = [&](const Candidate& c) {
    Controls u;
    u.u_t = throttleFor(T, s0.v, c.v, tau);
    if (ped) {
      u.heading = wrapAngle(c.steer);
    } else {
      u.u_phi = steerFor(T, c.steer);
      u.heading = s0.theta;
      u.reverse = c.v < 0.0;
    }
    return u;
  };

  // Rolls candidate c out: tau under its controls (the world's integrator), then maximum braking
  // along the arc reached (or holding it, brake_after_tau off). Returns true when every check
  // keeps separation > margin; fills min_clearance, pos_tau and the f4 sum. early_exit stops at
  // the first violation (min_clearance is then partial).
  // Separation slot n must keep at check k (m).
  // Set while a walker steps back: a walker beside it may turn in the same instant, and its
  // turned shape is not the one checked (two walkers face to face turned into each other,
  // 3.3 cm, in the soak scene). Such a neighbour is then kept apart as the disc its turns sweep.
  bool guard_turns = false;
  auto requiredFor = [&](const Slot& sl, std::size_t k, bool backward, bool use_buffer,
                         bool hold) {
    const double ramp = std::min(1.0, S.times[k] / tau);
    // Backing up keeps reverse_margin more (never more than the room it has now): two
    // agents may start backing towards each other in the same instant.
    const double back = backward ? p.reverse_margin : 0.0;
    // A soft deceleration copy asks for separation only at the first level (with the buffer).
    if (sl.brake_rate > 0.0 && !use_buffer && p.predict_decel == PredictDecel::Soft) return -kInf;
    const double turn = guard_turns && !sl.obstacle && sl.type->motion == MotionModel::Pedestrian
                            ? turnSweepGrowth(*sl.type)
                            : 0.0;
    // hold: inside the margin already, only "never closer than now" is asked.
    return turn + (hold ? std::min(sl.margin, sl.sep_now - kHoldSlack)
                        : sl.margin + std::min((use_buffer ? sl.buffer_now + ramp * sl.buffer_tau
                                                           : 0.0) +
                                                   back,
                                               use_buffer || back > 0.0 ? sl.buffer_cap : 0.0));
  };
  // After tau the body moves along one arc: arc length d, heading change 2h = d tan(phi) / L.
  // Its bounding-circle centre is then within |d| (|h| + h^2 / 6) + 2 |o| |h| of c_tau + d u_tau
  // (c_tau the centre and u_tau the heading at tau, o the centre's offset in the body: the chord
  // turns by h and shortens by sinc(h), the offset turns by 2h). A check whose every slot is
  // farther than its requirement from that disc cannot reject the candidate, so the filter skips
  // it without integrating or placing the body.
  const double bound_offset = norm(my_template.bound.c);
  constexpr double kCullSlack = 1e-6;  // m: far above the rounding of the poses compared
  // Requirements of one filter pass, [(backward * nt + k) * n_slots + n]: every candidate asks
  // the same ones.
  S.required.resize(2 * nt * n_slots);
  auto fillRequired = [&](bool use_buffer, bool hold) {
    for (int backward = 0; backward < 2; ++backward)
      for (std::size_t k = 0; k < nt; ++k)
        for (std::size_t n = 0; n < n_slots; ++n)
          S.required[(static_cast<std::size_t>(backward) * nt + k) * n_slots + n] =
              requiredFor(S.slots[n], k, backward == 1, use_buffer, hold);
  };

  // Slots no candidate can come near in a pass: at every check their bounding circle is farther
  // from the start's than any requirement plus the farthest the agent's can have moved by then
  // (|v| <= the largest speed of the window or now, |curvature| <= tan(phi_max) / L; a walker's
  // body may have turned anyway). Such a slot can neither reject a candidate nor lower f4 below
  // its cap, so an early-exit pass leaves it out.
  const double v_bound =
      std::max({std::abs(s0.v), std::abs(speed_w.lo), std::abs(speed_w.hi)}) * (1.0 + 1e-9);
  const Vec2 start_bound_centre = poseOf(s0).apply(my_template.bound.c);
  const Vec2 start_offset = start_bound_centre - s0.p;
  auto findNearSlots = [&] {
    S.near.clear();
    S.far.assign(n_slots, 0);
    for (std::size_t n = 0; n < n_slots; ++n) {
      const Slot& sl = S.slots[n];
      bool far = !exact_clearance;
      for (std::size_t k = 0; k < nt && far; ++k) {
        const FastShape& other = sl.obstacle ? (*ofast)[static_cast<std::size_t>(sl.index)]
                                             : S.future_fast[n * stride + 1 + k];
        const double path = v_bound * S.times[k];
        const double turn = ped ? 2.0 * bound_offset
                                : bound_offset * std::min(2.0, path * std::tan(T.phi_max) /
                                                                   T.wheelbase);
        double need = std::max(S.required[k * n_slots + n], S.required[(nt + k) * n_slots + n]);
        if (k == k_tau && sl.neighbour) need = std::max(need, d_cap);
        const double lim =
            need + my_template.bound.r + other.bound.r + path + turn + kCullSlack;
        const Vec2 d = start_bound_centre - other.bound.c;
        far = lim <= 0.0 || dot(d, d) > lim * lim;
      }
      S.far[n] = far ? 1 : 0;
      if (!far) S.near.push_back(n);
    }
  };

  // True when the body's bounding circle, somewhere within `drift` of `centre` at check k, keeps
  // every near slot farther than its requirement: the check cannot reject the candidate.
  auto nearSlotsClear = [&](std::size_t k, const double* required_at, Vec2 centre, double drift) {
    const double* required = required_at + k * n_slots;
    for (const std::size_t n : S.near) {
      const Slot& sl = S.slots[n];
      const FastShape& other = sl.obstacle ? (*ofast)[static_cast<std::size_t>(sl.index)]
                                           : S.future_fast[n * stride + 1 + k];
      // |centre - other| - radii - drift > required, squared.
      const double lim = required[n] + my_template.bound.r + other.bound.r + drift;
      const Vec2 d = centre - other.bound.c;
      if (!(lim <= 0.0 || dot(d, d) > lim * lim)) return false;
    }
    return true;
  };

  // `from` replaces the start state (the unwinding probe: s0 with other wheels; same place,
  // speed 0, so the pass's culling bounds hold for it).
  auto rollout = [&](Candidate& c, bool early_exit, double& f4_sum,
                     const AgentState* from = nullptr) {
    const Controls u = controlsFor(c);
    const double* required_at = S.required.data() + (c.v < 0.0 ? nt * n_slots : 0);
    // Only an early-exit pass can skip work: it needs feasibility and f4, not the clearances.
    const bool cull = early_exit && !exact_clearance;
    AgentState s = from != nullptr ? *from : s0;
    AgentState s_tau = s;
    Vec2 centre_tau_bound, heading_tau;
    double half_turn_per_metre = 0.0;  // |h| per metre of arc after tau
    double tan_tau = 0.0;              // tan of the steering angle held after tau
    bool tan_tau_known = false;
    double min_clear = kInf;
    double min_clear_obst = kInf;
    bool ok = true;
    f4_sum = 0.0;
    const std::size_t n_before = static_cast<std::size_t>(n_sub);
    for (std::size_t step = 0; step < nt; ++step) {
      // The checks after tau all start from the pose at tau; an early-exit pass takes the
      // latest first, where a candidate that will collide usually does (any order gives the
      // same verdict).
      const std::size_t k = step < n_before || !cull ? step : nt - 1 - (step - n_before);
      AgentState st;
      if (k < static_cast<std::size_t>(n_sub)) {
        s = stepAgent(T, s, u, dt_sub);
        st = s;
        if (k == k_tau) s_tau = s;
        // Before tau the pose is known; the body's bounding-circle centre is then within
        // |o| |turn| of p + (its offset at the start).
        if (cull && k != k_tau) {
          const double drift =
              bound_offset * std::min(2.0, std::abs(wrapAngle(s.theta - s0.theta))) + kCullSlack;
          if (nearSlotsClear(k, required_at, s.p + start_offset, drift)) continue;
        }
      } else {
        const double dt = S.times[k] - tau;
        double dist;  // signed arc length from the pose at tau (m)
        if (p.brake_after_tau) {
          // A backward motion slows at the reverse gear's throttle rate (engine/kinematics).
          const double speed = std::abs(s_tau.v);
          const double decel = s_tau.v < 0.0 ? T.a_max : T.b_max;
          const double tt = std::min(dt, speed / decel);
          dist = std::copysign(speed * tt - 0.5 * decel * tt * tt, s_tau.v);
        } else {
          dist = s_tau.v * dt;
        }
        if (cull) {
          const double h = std::abs(dist) * half_turn_per_metre;
          const double drift =
              std::abs(dist) * (h + h * h / 6.0) + 2.0 * bound_offset * h + kCullSlack;
          if (nearSlotsClear(k, required_at, centre_tau_bound + dist * heading_tau, drift)) continue;
        }
        if (!tan_tau_known) {
          tan_tau = std::tan(s_tau.phi);
          tan_tau_known = true;
        }
        st = p.brake_after_tau
                 ? integrateArcTan(s_tau, T.wheelbase, 1.0, s_tau.phi, tan_tau, dist)
                 : integrateArcTan(s_tau, T.wheelbase, s_tau.v, s_tau.phi, tan_tau, dt);
      }
      placeFast(my_template, poseOf(st), S.me);
      if (k == k_tau && cull) {
        centre_tau_bound = S.me.bound.c;
        heading_tau = unitFromAngle(s_tau.theta);
        tan_tau = std::tan(s_tau.phi);
        tan_tau_known = true;
        half_turn_per_metre = 0.5 * std::abs(tan_tau) / T.wheelbase;
      }
      // An early-exit pass visits only the slots some candidate can come near, except at tau,
      // where f4 adds d_cap for the others in slot order, as the full loop would.
      const bool all_slots = !cull || k == k_tau;
      const std::size_t visits = all_slots ? n_slots : S.near.size();
      for (std::size_t a = 0; a < visits; ++a) {
        const std::size_t n = all_slots ? a : S.near[a];
        const Slot& sl = S.slots[n];
        const double required = required_at[k * n_slots + n];
        const FastShape& other = sl.obstacle ? (*ofast)[static_cast<std::size_t>(sl.index)]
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
          const Vec2 d = S.me.bound.c - other.bound.c;
          if (lim <= 0.0 || dot(d, d) > lim * lim) {
            if (f4_term) f4_sum += d_cap;
            continue;
          }
        }
        const double lower =
            fastNorm(S.me.bound.c - other.bound.c) - S.me.bound.r - other.bound.r;
        // Values above `need` only have to be known as "above": the margin for the filter, the
        // cap at tau for f4. An inspection asks for exact clearances in the filter pass; the
        // fallback compares clearances beyond the margin as these bounds in either case, so the
        // inspector shows the choice the simulation makes.
        const double need = exact_clearance && early_exit ? kInf
                            : f4_term                      ? std::max(d_cap, required)
                                                           : required;
        double sep = lower;
        if (lower <= need) {
          sep = sl.obstacle
                    ? fastPolygonSeparation(
                          S.me, other, (*snap.obstacles)[static_cast<std::size_t>(sl.index)], need)
                    : fastSeparation(S.me, other, need);
        }
        if (f4_term) f4_sum += std::min(sep, d_cap);
        min_clear = std::min(min_clear, sep - required);
        if (sl.obstacle) min_clear_obst = std::min(min_clear_obst, sep - required);
        if (sep <= required) {
          ok = false;
          if (early_exit) {
            c.min_clearance = min_clear;
            c.min_clearance_obstacles = min_clear_obst;
            return false;
          }
        }
      }
    }
    c.min_clearance = min_clear;
    c.min_clearance_obstacles = min_clear_obst;
    c.pos_tau = footprintCentreOf(T, s_tau);
    return ok;
  };

  // Filters every candidate and scores the survivors; returns how many survived.
  auto filterAndScore = [&](bool use_buffer, bool hold) {
    fillRequired(use_buffer, hold);
    findNearSlots();
    int count = 0;
    for (Candidate& c : S.cands) {
      c.feasible = false;
      c.reason = RejectReason::None;
      c.min_clearance = kNaN;
      c.v_limit = S.column_limit[static_cast<std::size_t>(c.column)];
      // The strongest braking available is always allowed: it is the only way down to v_max.
      if (c.v > c.v_limit + 1e-9 && c.v > speed_w.lo + 1e-12) {
        c.reason = RejectReason::SpeedLimit;
        continue;
      }
      // Backward: the slowest backward speed reachable (speed_w.hi) is always allowed.
      if (c.v < -S.column_back_limit[static_cast<std::size_t>(c.column)] - 1e-9 &&
          c.v < speed_w.hi - 1e-12) {
        c.reason = RejectReason::SpeedLimit;
        continue;
      }
      double f4_sum = 0.0;
      if (!rollout(c, true, f4_sum)) {
        c.reason = RejectReason::Collision;
        continue;
      }
      c.feasible = true;
      ++count;
      // ---- 8. Cost terms at t = tau.
      const double dsteer = ped ? wrapAngle(c.steer - theta_pref) : c.steer - phi_pref;
      const double dchange = ped ? wrapAngle(c.steer - s0.theta) : c.steer - s0.phi;
      c.f[0] = (c.v - v_pref) * (c.v - v_pref) + dsteer * dsteer;
      c.f[1] = std::abs(c.v - s0.v) + std::abs(dchange);
      double f3 = 0.0;
      for (std::size_t n = 0; n < n_slots; ++n) {
        const Slot& sl = S.slots[n];
        if (!sl.neighbour) continue;
        double dist =
            sl.obstacle
                ? polygonSignedDistance((*snap.obstacles)[static_cast<std::size_t>(sl.index)],
                                        c.pos_tau)
                : norm(c.pos_tau - S.centre_tau[n]);
        if (p.cap_f3) dist = std::min(dist, d_cap);
        f3 -= sl.weight * dist;
      }
      c.f[2] = f3;
      c.f[3] = -f4_sum;
      // Backing out, the target behind is where the motion goes: f5 stays.
      const bool f5_off = orbiting || (turning_round && !reversing);
      c.f[4] = f5_off ? 0.0 : norm(c.pos_tau - target) + wp.remaining;  // path to the goal
    }
    return count;
  };

  // Level 1: margin plus prediction buffer. Level 2 (relaxed): the margin only, so the buffer
  // stays a soft requirement. Level 2b (hold): an agent already inside some margin keeps every
  // separation at least where it is, and the cost still chooses; this lets it slide or back
  // away instead of freezing. Level 3 (fallback, below): the safest sample.
  auto filterLevels = [&](bool& relaxed_out) {
    relaxed_out = false;
    int count = filterAndScore(true, false);
    if (count == 0 && p.prediction_buffer > 0.0) {
      relaxed_out = true;
      count = filterAndScore(false, false);
    }
    if (count == 0 && p.hold_level) {
      relaxed_out = true;
      count = filterAndScore(false, true);
    }
    return count;
  };
  bool relaxed = false;
  int feasible_count = filterLevels(relaxed);

  // [choice, beyond the paper] Stepping back: the walker's window is theta° +- 90 degrees, so
  // one pinned against a car across it (a wall or another agent beside) can only stand, and
  // the car boxed in behind it waits for it: both stood 80 s at the bottleneck's wall end. When
  // no moving sample passes, the walker samples the whole circle (moving samples only, the grid
  // turned by half a column off theta°) and keeps the result if one of them passes.
  bool stepped_back = false;
  auto movingFeasible = [&] {
    for (const Candidate& c : S.cands)
      if (c.feasible && c.v > 1e-9) return true;
    return false;
  };
  if (ped && p.ped_step_back && !waited && !A.reached_goal && v_pref > 0.0 && speed_w.hi > 0.0 &&
      !movingFeasible()) {
    const std::vector<Candidate> kept = S.cands;
    const std::vector<double> kept_limit = S.column_limit;
    const bool kept_relaxed = relaxed;
    const int kept_count = feasible_count;
    S.cands.clear();
    for (int iv = 0; iv < nv; ++iv) {
      const double v = gridValue(speed_w, iv, nv);
      if (!(v > 1e-9)) continue;
      for (int ic = 0; ic < nc; ++ic) {
        Candidate c;
        c.v = v;
        c.steer = wrapAngle(theta_pref + 2.0 * kPi * (ic + 0.5) / nc - kPi);
        c.column = ic;
        S.cands.push_back(c);
      }
    }
    for (int col = 0; col < nc; ++col) {
      const double heading = wrapAngle(theta_pref + 2.0 * kPi * (col + 0.5) / nc - kPi);
      S.column_limit[static_cast<std::size_t>(col)] = std::min(
          brakingSpeedLimit(pedFreeDistance(heading), p.reaction_time, p.gravity, p.mu), v_max3);
    }
    guard_turns = p.ped_turn_guard;
    feasible_count = filterLevels(relaxed);
    guard_turns = false;
    if (feasible_count > 0) {
      stepped_back = true;
    } else {
      S.cands = kept;
      S.column_limit = kept_limit;
      relaxed = kept_relaxed;
      feasible_count = kept_count;
    }
  }

  int chosen = -1;
  bool fallback = false;
  if (feasible_count > 0) {
    double lo[5], spread[5];
    for (int t = 0; t < 5; ++t) {
      double mn = kInf, mx = -kInf;
      for (const Candidate& c : S.cands) {
        if (!c.feasible) continue;
        mn = std::min(mn, c.f[t]);
        mx = std::max(mx, c.f[t]);
      }
      lo[t] = p.normalize ? mn : 0.0;
      spread[t] = p.normalize ? std::max(mx - mn, std::max(p.normalize_floor, 1e-12)) : 1.0;
    }
    const double w[5] = {p.a, p.b, p.c, p.d, p.e};
    double best = kInf;
    for (std::size_t k = 0; k < S.cands.size(); ++k) {
      Candidate& c = S.cands[k];
      if (!c.feasible) continue;
      double F = 0.0;
      for (int t = 0; t < 5; ++t) {
        c.f_norm[t] = (c.f[t] - lo[t]) / spread[t];
        F += w[t] * c.f_norm[t];
      }
      c.cost = F;
      if (F < best) {  // strict: the lowest index wins ties
        best = F;
        chosen = static_cast<int>(k);
      }
    }
  } else {
    // Nothing keeps the margin: take the safest candidate over the whole horizon (margin only,
    // neighbours braking). Static obstacles come first: candidates that stay off every obstacle beat the others, and
    // among those overlapping one, less overlap wins. Then the largest minimum clearance; within
    // 1 cm of the best, the slowest (hardest braking), then the lowest index.
    fallback = true;
    // In an emergency the neighbours are assumed to brake too (each agent without a safe sample
    // brakes; holding speed into a conflict is the unlikely case), so fleeing forward from a
    // neighbour behind is not mistaken for safety.
    for (std::size_t sl_i = 0; sl_i < n_slots; ++sl_i) {
      const Slot& sl = S.slots[sl_i];
      if (sl.obstacle) continue;
      const FastShape& tpl = (*templates)[static_cast<std::size_t>(
          (*snap.agents)[static_cast<std::size_t>(sl.index)].type_index)];
      const double tan_phi = std::tan(sl.state.phi);
      for (std::size_t k = 0; k < nt; ++k)
        placeFast(tpl, poseOf(brakingPose(sl, tan_phi, S.times[k])),
                  S.future_fast[sl_i * stride + 1 + k]);
    }
    // A window that spans both directions (backing, or just out of reverse) holds no exact stop
    // on the grid. Without it a boxed-in vehicle takes the grid speed nearest zero, forward then
    // back, and the unequal steps ratchet it into a neighbour (0.13 m in 35 s on the roundabout).
    // Only the emergency gets it: as an ordinary sample it wins on f2 and stalls manoeuvres.
    if (speed_w.lo < 0.0 && speed_w.hi > 0.0) {
      Candidate c;
      c.v = 0.0;
      c.steer = ped ? s0.theta : std::clamp(s0.phi, steer_w.lo, steer_w.hi);
      c.column = nc + 1;
      c.v_limit = S.column_limit[static_cast<std::size_t>(c.column)];
      S.cands.push_back(c);
    }
    double best_obst = -kInf;
    fillRequired(false, false);
    for (Candidate& c : S.cands) {
      double unused = 0.0;
      rollout(c, false, unused);
      best_obst = std::max(best_obst, std::min(0.0, c.min_clearance_obstacles));
    }
    double best = -kInf;
    for (const Candidate& c : S.cands)
      if (std::min(0.0, c.min_clearance_obstacles) >= best_obst - 1e-9)
        best = std::max(best, c.min_clearance);
    for (std::size_t k = 0; k < S.cands.size(); ++k) {
      const Candidate& c = S.cands[k];
      if (std::min(0.0, c.min_clearance_obstacles) < best_obst - 1e-9) continue;
      if (c.min_clearance < best - 0.01) continue;
      if (chosen < 0 || std::abs(c.v) < std::abs(S.cands[static_cast<std::size_t>(chosen)].v))
        chosen = static_cast<int>(k);
    }
  }

  // [choice, beyond the paper] Unwinding the wheels: standing still, a vehicle keeps its
  // steering (f2), and with the wheels locked its only arcs may swing the body into the
  // neighbour beside it: two vehicles stood 50 s that way on dense-200 with free road ahead.
  // Standing, the footprint does not move whatever the wheels do, so it turns them towards the
  // steering nearest phi° whose slow forward arc (the window's top speed, wheels already
  // there) passes this pass's filter; the next decisions drive off once they are there.
  double unwind_target = kNaN;
  Candidate unwind_pick;
  const Candidate* pick_ptr = &S.cands[static_cast<std::size_t>(chosen)];
  if (p.stand_unwind && !ped && !fallback && !reversing && !A.reached_goal && v_pref > 0.0 &&
      s0.v == 0.0 && pick_ptr->v == 0.0 && speed_w.hi > 0.0) {
    const int n_probe = std::max(2, p.grid_phi);
    double best_gap = kInf;
    for (int j = 0; j <= n_probe; ++j) {
      // The grid over the whole steering range, then phi° itself.
      const double phi = j < n_probe ? -T.phi_max + 2.0 * T.phi_max * j / (n_probe - 1)
                                     : std::clamp(phi_pref, -T.phi_max, T.phi_max);
      if (std::abs(phi - phi_pref) >= best_gap) continue;
      AgentState from = s0;
      from.phi = phi;
      Candidate probe;
      probe.v = speed_w.hi;
      probe.steer = phi;
      double unused = 0.0;
      if (rollout(probe, true, unused, &from)) {
        best_gap = std::abs(phi - phi_pref);
        unwind_target = phi;
      }
    }
    if (!std::isnan(unwind_target) && unwind_target != s0.phi) {
      unwind_pick = *pick_ptr;
      unwind_pick.steer = std::clamp(unwind_target, steer_w.lo, steer_w.hi);
      pick_ptr = &unwind_pick;
    } else {
      unwind_target = kNaN;
    }
  }

  // ---- 9. Controls that reach the chosen (v, phi) over tau, and the behaviour label.
  const Candidate& pick = *pick_ptr;
  Decision out;
  out.controls = controlsFor(pick);
  const double turn = ped ? wrapAngle(theta_pref - s0.theta) : phi_pref;
  out.memory = next;
  if (waited)
    out.behaviour = Behaviour::Wait;
  else if (reversing || pick.v < 0.0)
    out.behaviour = Behaviour::Reverse;
  else if (turn > p.turn_label_threshold)
    out.behaviour = Behaviour::Left;
  else if (turn < -p.turn_label_threshold)
    out.behaviour = Behaviour::Right;
  else
    out.behaviour = Behaviour::Ahead;

  if (ins != nullptr) {
    Inspection& r = *ins;
    r = Inspection{};
    r.agent = A.id;
    r.pedestrian = ped;
    r.neighbour_range = range;
    for (const Slot& s : S.slots) {
      if (!s.neighbour) continue;
      InspectedNeighbour n;
      n.obstacle = s.obstacle;
      n.index = s.index;
      n.id = s.obstacle ? -1 : (*snap.agents)[static_cast<std::size_t>(s.index)].id;
      n.gap = s.gap;
      n.margin = s.margin;
      n.buffer = s.buffer_now + s.buffer_tau;
      n.type_weight = s.weight;
      r.neighbours.push_back(n);
    }
    r.fan = fan;
    r.free_width = free_width;
    r.occlusions = S.occ;
    r.gaps = S.gaps;
    r.goal_direction = wrapAngle(s0.theta + goal_rel);
    r.target = target;
    r.path_remaining = wp.remaining;
    r.orbit_breaker = orbiting;
    r.reversing = reversing;
    r.stepped_back = stepped_back;
    r.yields_to = yields_to;
    r.standoff_held = next.held;
    r.unwind_steer = unwind_target;
    r.back_steer = next.back_steer;
    r.goal_free_now = free_now;
    r.detour = pd.detour && !A.reached_goal;
    r.chosen_gap = pd.gap;
    r.preferred_direction = d_abs;
    r.preferred_steer = ped ? theta_pref : phi_pref;
    r.free_distance = l_pref;
    r.free_distance_heading = l_now;
    r.v_max1 = v_max1;
    r.v_max2 = v_max2;
    r.v_max3 = v_max3;
    r.v_max = v_max_pref;
    r.preferred_speed = v_pref;
    r.occlusions_later = S.occ_later;
    r.gaps_later = S.gaps_later;
    r.goal_free_later = free_later;
    r.waited = waited;
    r.fell_in_behind = fell_in_behind;
    r.sped_up = sped_up;
    r.escaped = escaped;
    r.speed_window = speed_w;
    r.steer_window = steer_w;
    r.horizon = horizon;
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
    r.feasible_count = feasible_count;
    r.chosen = chosen;
    r.fallback = fallback;
    r.relaxed = relaxed;
    r.controls = out.controls;
    r.behaviour = out.behaviour;
  }
  return out;
}

}  // namespace

std::unique_ptr<Method> makeAutoRvo() { return std::make_unique<AutoRvoMethod>(); }

}  // namespace arvo
