// AutoRVO per-agent update (spec 3.6 steps 1-9). Index:
//   [SECTION] parameters      autorvoParamSpecs, AutoRvoParams::from
//   [SECTION] steering laws   pure pursuit, proportional
//   [SECTION] method          prepare, decide (the steps: autorvo_steps.hpp)
#include "autorvo/autorvo.hpp"

#include <algorithm>
#include <cmath>

#include "autorvo/autorvo_steps.hpp"
#include "autorvo/inspection.hpp"
#include "autorvo/safety_shield.hpp"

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
const std::vector<std::string> kPedFanFollows = {"off", "obstacles", "always"};
const std::vector<std::string> kProfiles = {"default", "paper"};
const std::vector<std::string> kPreferredSpeed = {"cap", "track"};

}  // namespace

std::vector<ParamSpec> autorvoParamSpecs() {
  const AutoRvoParams p;  // the struct's initialisers are the single source of the defaults
  std::vector<std::string> laws;
  for (const SteeringLaw& law : steeringLaws()) laws.push_back(law.name);
  return {
      choiceSpec("autorvo.profile", 0, kProfiles,
                 "default: the rules beyond the paper as set here; paper: every rule beyond the "
                 "paper off, whatever its own setting (the paper's algorithm as written)"),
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
      choiceSpec("autorvo.preferred_speed", p.track_preferred_speed ? 1 : 0, kPreferredSpeed,
                 "an agent's own preferred speed: caps v° = pref_speed_factor x v_max (cap), or "
                 "is v° wherever v_max allows it (track)"),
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
      boolSpec("autorvo.reverse_static", p.reverse_static,
               "a vehicle stopped (or backing) whose arc at phi° meets an obstacle or an agent "
               "parked at its goal within reverse_trigger (reverse_resume) backs out, even when "
               "another steering has room (beyond the paper)"),
      boolSpec("autorvo.liveness", p.liveness,
               "deadlock and livelock resolution: an agent without progress for stuck_time "
               "publishes the agent in its way; of two stuck agents, the lower-ranked makes way "
               "(backs off or steps aside) until the other moves on (beyond the paper)"),
      realSpec("autorvo.stuck_time", p.stuck_time, 0.5, 60, "s",
               "time without 0.5 m of progress along the route after which an agent is stuck"),
      realSpec("autorvo.yield_limit", p.yield_limit, 0, 300, "s",
               "time an agent makes way in all; after it, it outranks agents that have not "
               "yielded as long (bounded yielding)"),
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
  p.track_preferred_speed = getInt("autorvo.preferred_speed", p.track_preferred_speed ? 1 : 0) == 1;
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
  p.stand_unwind = getBool("autorvo.stand_unwind", p.stand_unwind);
  p.contact_escape = getBool("autorvo.contact_escape", p.contact_escape);
  p.reverse_unwind = getBool("autorvo.reverse_unwind", p.reverse_unwind);
  p.reverse_static = getBool("autorvo.reverse_static", p.reverse_static);
  p.ped_turn_guard = getBool("autorvo.ped_turn_guard", p.ped_turn_guard);
  p.predict_braking = getBool("autorvo.predict_braking", p.predict_braking);
  p.liveness = getBool("autorvo.liveness", p.liveness);
  p.stuck_time = std::max(0.1, get("autorvo.stuck_time", p.stuck_time));
  p.yield_limit = std::max(0.0, get("autorvo.yield_limit", p.yield_limit));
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
  p.paper_profile = getInt("autorvo.profile", 0) == 1;
  if (p.paper_profile) applyPaperProfile(p);
  return p;
}

void applyPaperProfile(AutoRvoParams& p) {
  p.paper_profile = true;
  p.kappa_follow = 0.0;
  p.detour_clearance = 0.0;
  p.right_bias = 0.0;
  p.roadmap = false;
  p.hold_level = false;
  p.ped_fan_follows_goal = PedFanFollows::Off;
  p.ped_escape_speed = 0.0;
  p.ped_step_back = false;
  p.ped_turn_guard = false;
  p.reverse = false;
  p.stand_unwind = false;
  p.contact_escape = false;
  p.reverse_unwind = false;
  p.reverse_static = false;
  p.predict_braking = false;
  p.orbit_breaker = false;
  p.turn_round_angle = kPi;
  p.turn_round_standing_angle = kPi;
  p.liveness = false;
  p.track_preferred_speed = false;  // the paper's v° = v_max / 2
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
// [SECTION] method

class AutoRvoMethod final : public Method {
 public:
  std::string name() const override { return "autorvo"; }
  void prepare(const Snapshot& snap) override { prepared_.update(snap); }
  Decision decide(const Snapshot& snap, std::size_t i, Inspection* ins) const override;
  // The safety shield: not a parameter, so no setting can switch it off.
  void resolve(const Snapshot& snap, std::vector<Decision>& decisions) override {
    autorvo::shieldDecisions(snap, prepared_.templates, prepared_.obstacle_fast, decisions);
  }

 private:
  autorvo::Prepared prepared_;
};

// One decision, top to bottom (spec 3.6 steps 1-9; autorvo/autorvo_steps.hpp). The scratch
// buffers are per thread, so decide() is thread-safe and allocates nothing once warm (filling
// an inspection record does).
Decision AutoRvoMethod::decide(const Snapshot& snap, std::size_t i, Inspection* ins) const {
  using namespace autorvo;
  Decider d(prepared_, snap, i, /*exact_clearance=*/ins != nullptr);
  DecisionSteps s;
  d.nb = findNeighbourhood(d);                                        // 1. neighbours
  Liveness live = livenessBefore(d);                                  //    makes way?
  s.fan = fanAndPreferredDirection(d);                                // 2. fan spaces, d°
  livenessProgress(d, s.fan, live);                                   //    progress, blocker
  s.steer = preferredSteering(d, s.fan);                              // 3. phi° / theta°
  s.bounds = speedBounds(d, s.steer);                                 // 4. v_max, v°
  s.kappa = kappaPrediction(d, s.fan);                                // 5. wait / speed up
  s.pref = preferredVelocity(d, s.fan, s.steer, s.bounds, s.kappa);
  s.back = backOut(d, s.pref);                                        //    backing out
  makeWay(d, live, s.pref);                                           //    liveness
  // Seam: s.pref, the preferred velocity the sampling is centred on.
  s.box = sampleCandidates(d, s.pref);                                // 6. T x S, candidates
  // Seam: d.S.cands, the candidate set.
  prepareFilter(d, s.box);
  s.filter = filterCandidates(d, s.pref, s.box);                      // 7. filter (+ 8's terms)
  s.choice = s.filter.feasible_count > 0 ? chooseByCost(d)            // 8. argmin of F
                                         : safestCandidate(d, s.box); //    or the fallback
  unwindWheels(d, s.pref, s.box, s.choice);
  // Seam: s.choice, what the controls drive to.
  Decision out = decisionFor(d, s.pref, s.back, s.choice);            // 9. controls, label
  livenessMemory(d, live, out.memory);
  if (ins != nullptr) fillInspection(d, s, out, *ins);
  return out;
}

}  // namespace

std::unique_ptr<Method> makeAutoRvo() { return std::make_unique<AutoRvoMethod>(); }

}  // namespace arvo
