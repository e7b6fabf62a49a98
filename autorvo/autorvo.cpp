// AutoRVO per-agent update (spec 3.6 steps 1-9). Index:
//   [SECTION] parameters      autorvoFields (one declaration each), AutoRvoParams::from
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

std::vector<std::string> steeringLawNames() {
  std::vector<std::string> names;
  for (const SteeringLaw& law : steeringLaws()) names.push_back(law.name);
  return names;
}

}  // namespace

// Every autorvo.* parameter, declared once with the field it fills; the defaults are
// AutoRvoParams' own initialisers.
const ParamFields<AutoRvoParams>& autorvoFields() {
  using P = AutoRvoParams;
  static const ParamFields<AutoRvoParams> fields = ParamFields<AutoRvoParams>()
      .choice("autorvo.profile", &P::paper_profile, {"default", "paper"}, 1,
              "default: the rules beyond the paper as set here; paper: every rule beyond the "
              "paper off, whatever its own setting (the paper's algorithm as written)")
      .real("autorvo.a", &P::a, 0, 100, "1", "weight of f1 (distance to the preferred v°, phi°)")
      .real("autorvo.b", &P::b, 0, 100, "1", "weight of f2 (change from the current v', phi')")
      .real("autorvo.c", &P::c, 0, 100, "1", "weight of f3 (type-weighted distance to neighbours)")
      .real("autorvo.d", &P::d, 0, 100, "1", "weight of f4 (capped separation from neighbours)")
      .real("autorvo.e", &P::e, 0, 100, "1", "weight of f5 (distance to the goal at t = tau)")
      .flag("autorvo.normalize", &P::normalize,
              "min-max normalise each cost term over the surviving candidates")
      .real("autorvo.normalize_floor", &P::normalize_floor, 0, 10, "1",
              "normalisation never stretches a term whose spread is below this")
      .real("autorvo.sigma", &P::sigma, 0.1, 10, "1",
              "a fan space is free when wider than sigma x the agent's width")
      .real("autorvo.kappa", &P::kappa, 0, 10, "s",
              "look-ahead of the wait / speed-up prediction")
      .real("autorvo.kappa_follow", &P::kappa_follow, 0, 10, "s",
              "a vehicle with its goal beyond its steering range, blocked now and after kappa, "
              "waits if h clears with the vehicles ahead going its way this far on (0: off)")
      .real("autorvo.detour_clearance", &P::detour_clearance, 0, 5, "m",
              "d° passes a fan space's boundary point at half the agent's width plus this "
              "(0: the paper's half width)")
      .real("autorvo.right_bias", &P::right_bias, 0, 1, "rad",
              "keep-right bias: a detour gap left of the goal must be this much nearer to win")
      .flag("autorvo.roadmap", &P::roadmap,
              "steer for the next corner of a shortest path round the static obstacles when they "
              "hide the goal (beyond the paper; off: straight for the goal)")
      .real("autorvo.roadmap_margin", &P::roadmap_margin, 0, 5, "m",
              "clearance of that path beyond half the agent's width")
      .flag("autorvo.hold_level", &P::hold_level,
              "no sample keeps the margin: allow those that never get closer than now to any body "
              "(off: the safest sample)")
      .flag("autorvo.wait_brake", &P::wait_brake,
              "Wait brakes: only the lowest reachable speed is sampled (off: v° = 0 only)")
      .flag("autorvo.turn_in", &P::turn_in,
              "slow for the turn-in to the goal: near it, v° is capped at a speed whose pursuit "
              "of the goal enters the goal zone, and a vehicle that cannot slow to v_max of its "
              "preferred arc within one interval brakes hardest (beyond the paper)")
      .choice("autorvo.free_distance", &P::arc_free_distance, {"arc", "heading"}, 0,
              "free distance l of v_max2: along each steering's arc, or the current heading")
      .real("autorvo.mu", &P::mu, 0.05, 2, "1", "friction coefficient in v_max1 and v_max2")
      .real("autorvo.reaction_time", &P::reaction_time, 0, 5, "s",
              "t in v_max2: reaction / braking build-up time")
      .real("autorvo.pref_speed_factor", &P::pref_speed_factor, 0, 1, "1",
              "v° = factor x v_max(phi°) (the paper uses 1/2)")
      .choice("autorvo.preferred_speed", &P::track_preferred_speed, {"cap", "track"}, 1,
              "an agent's own preferred speed: caps v° = pref_speed_factor x v_max (cap), or "
              "is v° wherever v_max allows it (track)")
      .real("autorvo.arrival_decel", &P::arrival_decel, 0.01, 1, "1",
              "deceleration (fraction of b_max) that caps v° so the agent stops at its goal")
      .choice("autorvo.speedup_rule", &P::speedup, {"vmax", "window_top", "off"},
              "speed-up when the goal direction closes within kappa: v° = v_max(phi°), the "
              "window top, or off")
      .integer("autorvo.grid_v", &P::grid_v, 1, 50, "speed samples in the window T")
      .integer("autorvo.grid_phi", &P::grid_phi, 1, 50,
              "steering (vehicles) or heading (pedestrians) samples in the window S")
      .choice("autorvo.sampling_range", &P::literal_window, {"current", "literal"}, 1,
              "speed window centred on the current speed v' or, literally, on v°")
      .real("autorvo.ped_heading_span", &P::ped_heading_span, 0.05, kPi, "rad",
              "pedestrians sample headings theta° +- this")
      .real("autorvo.ped_fan_span", &P::ped_fan_span, 0.05, kPi / 2, "rad",
              "half-angle of a pedestrian's fan spaces about its heading")
      .choice("autorvo.ped_fan_follows_goal", &P::ped_fan_follows_goal,
              {"off", "obstacles", "always"},
              "a standing walker whose target lies beyond its fan casts the fan about the "
              "target's direction instead of its heading, unless another walker is within 1 m: "
              "never, only with a static obstacle in its neighbour range, or always (it turns "
              "on the spot; beyond the paper)")
      .real("autorvo.ped_escape_speed", &P::ped_escape_speed, 0, 2.5, "m/s",
              "a walker whose preferred heading allows less takes the best sampled heading")
      .flag("autorvo.ped_step_back", &P::ped_step_back,
              "a walker none of whose moving samples passes the filter samples the whole "
              "circle, moving only: it steps back or aside (off: it stands; beyond the paper)")
      .flag("autorvo.ped_turn_guard", &P::ped_turn_guard,
              "a walker stepping back keeps other walkers apart as the discs their turns sweep: "
              "they may turn in the same instant (beyond the paper)")
      .choice("autorvo.ped_turn", &P::ped_turn_accel, {"instant", "accel"}, 1,
              "a walker turns at once to any sampled heading (instant, the paper), or it turns "
              "with at most its type's a_turn_max (a_max where 0; accel: at speed v, within "
              "+-asin(a_turn_max tau / v) per step)")
      .real("autorvo.ped_relaxation_time", &P::ped_relaxation_time, 0, 10, "s",
            "a walker's preferred velocity moves 1 - exp(-tau / T) of the way from its current "
            "velocity to the fan's each step (0: at once, the paper)")
      .flag("autorvo.reverse", &P::reverse,
              "a boxed-in vehicle backs out (types with v_reverse > 0; beyond the paper)")
      .real("autorvo.reverse_trigger", &P::reverse_trigger, 0, 10, "m",
              "a stopped vehicle reverses when no reachable arc has this much free road")
      .real("autorvo.reverse_resume", &P::reverse_resume, 0, 20, "m",
              "a reversing vehicle stops reversing once a reachable arc has this much free road")
      .real("autorvo.reverse_speed_factor", &P::reverse_speed_factor, 0, 1, "1",
              "preferred reverse speed as a fraction of the type's v_reverse")
      .real("autorvo.reverse_margin", &P::reverse_margin, 0, 2, "m",
              "extra separation a backing vehicle keeps (capped at the room it has now)")
      .flag("autorvo.orbit_breaker", &P::orbit_breaker,
              "a vehicle whose goal lies inside its tightest turning circle drives straight "
              "until it can turn onto it (beyond the paper)")
      .real("autorvo.turn_round_angle", &P::turn_round_angle, 0, kPi, "rad",
              "a vehicle whose target is farther behind than this leaves f5 out and steers to "
              "a lock (pi: never; beyond the paper)")
      .real("autorvo.turn_round_standing_angle", &P::turn_round_standing_angle, 0, kPi, "rad",
              "the same for a vehicle that begins its turn standing, until the target is "
              "within it (the lower of the two applies; pi: as moving)")
      .real("autorvo.reverse_reaction_time", &P::reverse_reaction_time, 0, 5, "s",
              "a backward sample stops within the free road behind after this long at the "
              "reverse gear's rate (the backward v_max2; 0 disables)")
      .real("autorvo.reverse_stop_margin", &P::reverse_stop_margin, 0, 2, "m",
              "the backward speed limit stops this short of the nearest body behind")
      .flag("autorvo.predict_braking", &P::predict_braking,
              "the filter also checks every moving neighbour braking at its type's rate "
              "(safe whether it holds its controls or brakes; beyond the paper)")
      .flag("autorvo.stand_unwind", &P::stand_unwind,
              "a stopped vehicle that cannot move at its steering turns its wheels, standing, "
              "towards the nearest steering whose slow forward arc is clear (beyond the paper)")
      .flag("autorvo.reverse_unwind", &P::reverse_unwind,
              "a stopped vehicle backing out with no room behind at phi° turns its wheels, "
              "standing, towards the nearest steering whose backward arc has room (beyond the "
              "paper)")
      .flag("autorvo.liveness", &P::liveness,
              "deadlock and livelock resolution: an agent without progress for stuck_time "
              "publishes the agent in its way; of two stuck agents, the lower-ranked makes way "
              "(backs off or steps aside) until the other moves on (beyond the paper)")
      .real("autorvo.stuck_time", &P::stuck_time, 0.5, 60, "s",
              "time without 0.5 m of progress along the route after which an agent is stuck")
      .real("autorvo.yield_limit", &P::yield_limit, 0, 300, "s",
              "time an agent makes way in all; after it, it outranks agents that have not "
              "yielded as long (bounded yielding)")
      .real("autorvo.horizon", &P::horizon, 0, 10, "s",
              "collision-check horizon of the filter; effective H_c = max(tau, horizon). Safety "
              "does not depend on it: the safety shield checks every choice to a full stop")
      .real("autorvo.check_step", &P::check_step, 0.01, 1, "s",
              "spacing of the collision checks after tau")
      .flag("autorvo.brake_after_tau", &P::brake_after_tau,
              "check each sample as 'drive it for tau, then brake at b_max' (off: hold it)")
      .real("autorvo.margin_vehicle", &P::margin_vehicle, 0, 2, "m",
              "separation required between two vehicles")
      .real("autorvo.margin_other", &P::margin_other, 0, 2, "m",
              "separation required when a pedestrian or an obstacle is involved")
      .real("autorvo.prediction_buffer", &P::prediction_buffer, 0, 2, "1",
              "scale of the extra separation covering a neighbour's possible re-plan within tau")
      .integer("autorvo.k_max", &P::k_max, 0, 64, "nearest neighbouring agents considered")
      .flag("autorvo.range_approach", &P::range_approach,
              "extend the neighbour range by an approaching agent's travel over reaction_time")
      .real("autorvo.range_pedestrian", &P::range_pedestrian, 0.5, 100, "m",
              "base neighbour range D_type of pedestrians")
      .real("autorvo.range_bicycle", &P::range_bicycle, 0.5, 100, "m",
              "base neighbour range of vehicles with type_code <= 2")
      .real("autorvo.range_tricycle", &P::range_tricycle, 0.5, 100, "m",
              "base neighbour range of vehicles with type_code 3")
      .real("autorvo.range_car", &P::range_car, 0.5, 100, "m",
              "base neighbour range of vehicles with type_code >= 4")
      .real("autorvo.d_cap_vehicle", &P::d_cap_vehicle, 0.01, 100, "m",
              "per-neighbour cap of the separation in f4, vehicles")
      .real("autorvo.d_cap_pedestrian", &P::d_cap_pedestrian, 0.01, 100, "m",
              "per-neighbour cap of the separation in f4, pedestrians")
      .flag("autorvo.clamp_type_weight", &P::clamp_type_weight,
              "clamp f3's type weight 1 + C_A - C_n at 0 (no attraction to larger agents)")
      .flag("autorvo.cap_f3", &P::cap_f3, "cap f3's centre distances at the f4 cap D_cap too")
      .choice("autorvo.steering_law", &P::steering_law, steeringLawNames(),
              "law phi° = f(a, d°) for the preferred steering")
      .real("autorvo.k_la", &P::k_la, 0, 10, "s", "pure-pursuit look-ahead gain (l_d = k_la v')")
      .real("autorvo.lookahead_min_wheelbases", &P::lookahead_min_wheelbases, 0.1, 10, "1",
              "minimum look-ahead in wheelbases (cars, tricycles)")
      .real("autorvo.lookahead_min_bicycle", &P::lookahead_min_bicycle, 0.1, 20, "m",
              "minimum look-ahead of bicycles (type_code 2)")
      .integer("autorvo.refine", &P::refine, 0, 8,
               "continuous choice: this many halvings of a local search about the best sample "
               "(its 8 neighbours at half the grid spacing, then a quarter, ...), each candidate "
               "through the same filter and the same normalised cost (0: the grid's best)")
      .real("autorvo.turn_label_threshold", &P::turn_label_threshold, 0, 1, "rad",
              "|phi°| above this labels the step Left / Right");
  return fields;
}

std::vector<ParamSpec> autorvoParamSpecs() { return autorvoFields().specs(); }

AutoRvoParams AutoRvoParams::from(const ParamSet* params) {
  AutoRvoParams p = autorvoFields().read(params);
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
  p.turn_in = false;
  p.ped_fan_follows_goal = PedFanFollows::Off;
  p.ped_escape_speed = 0.0;
  p.ped_step_back = false;
  p.ped_turn_guard = false;
  p.ped_turn_accel = false;
  p.ped_relaxation_time = 0.0;
  p.reverse = false;
  p.stand_unwind = false;
  p.reverse_unwind = false;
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

// Ways to make way tried per decision at most (autorvo/liveness.hpp): each costs steps 6-8 again.
constexpr int kWaysTried = 4;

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
  relaxWalkerPreference(d, s.pref);                                  //    walker's v° relaxes
  s.back = backOut(d, s.pref);                                        //    backing out
  const Preferred before_way = s.pref;
  makeWay(d, live, s.pref);                                           //    liveness
  // Steps 6-8 for the preferred velocity in s.pref.
  const auto sampleFilterChoose = [&] {
    // Seam: s.pref, the preferred velocity the sampling is centred on.
    s.box = sampleCandidates(d, s.pref);                              // 6. T x S, candidates
    // Seam: d.S.cands, the candidate set.
    prepareFilter(d, s.box);
    s.filter = filterCandidates(d, s.pref, s.box);                    // 7. filter (+ 8's terms)
    s.choice = s.filter.feasible_count > 0 ? chooseByCost(d)          // 8. argmin of F
                                           : safestCandidate(d, s.box); //  or the fallback
  };
  sampleFilterChoose();
  // Liveness: a way the filter lets it not take (nothing passes, or it stands) is no way; the
  // next best is tried, a few at most.
  for (int rank = 1; rank < kWaysTried && live.making_way &&
                     (s.choice.fallback || s.choice.pick.v == 0.0);
       ++rank) {
    Preferred next = before_way;
    if (!nextWay(d, live, rank, next)) break;
    s.pref = next;
    sampleFilterChoose();
  }
  refineChoice(d, s.pref, s.box, s.filter, s.choice);                 //    continuous choice
  unwindWheels(d, s.pref, s.box, s.choice);
  // Seam: s.choice, what the controls drive to.
  Decision out = decisionFor(d, s.pref, s.choice);                    // 9. controls, label
  livenessMemory(d, live, out.memory);
  if (ins != nullptr) fillInspection(d, s, out, *ins);
  return out;
}

}  // namespace

std::unique_ptr<Method> makeAutoRvo() { return std::make_unique<AutoRvoMethod>(); }

}  // namespace arvo
