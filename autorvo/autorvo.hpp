// AutoRVO (Ma, Manocha, Wang, CSCS 2018): per-agent sampling-based navigation with dynamic
// constraints and CTMAT shapes. Steps and every reading of the paper's ambiguities are in
// docs/autorvo-method.md; the spec is /work/shared/reference/autorvo-spec.md sections 3.6 and 4.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "engine/core/params.hpp"
#include "engine/core/world.hpp"

namespace arvo {

/// The "autorvo.*" entries of the parameter table (names, defaults, ranges, units, docs).
std::vector<ParamSpec> autorvoParamSpecs();
struct AutoRvoParams;
/// The autorvo.* declarations (name, range, doc and the AutoRvoParams field each fills).
const ParamFields<AutoRvoParams>& autorvoFields();

/// A new AutoRVO method instance (registered as "autorvo" by autorvo/registry.cpp).
std::unique_ptr<Method> makeAutoRvo();

/// Inputs of a preferred-steering law phi° = f(a, d°) (paper Eq. 1).
struct SteeringQuery {
  double alpha = 0.0;           ///< signed angle from the heading a to d° (rad), in (-pi, pi]
  double wheelbase = 2.7;       ///< L (m), > 0
  double v = 0.0;               ///< current speed v' (m/s), >= 0
  double phi_max = 0.61;        ///< steering limit (rad)
  double lookahead_gain = 1.0;  ///< k_la (s)
  double lookahead_min = 5.4;   ///< minimum look-ahead distance l_min (m), > 0
};
using SteeringLawFn = double (*)(const SteeringQuery&);

/// A named steering law; the "autorvo.steering_law" choice indexes steeringLaws().
struct SteeringLaw {
  const char* name;
  SteeringLawFn fn;
  const char* doc;
};
/// Available laws, in choice order: "pure_pursuit" (default), "proportional".
const std::vector<SteeringLaw>& steeringLaws();

/// Pure pursuit: l_d = max(l_min, k_la v'), phi° = atan2(2 L sin(alpha), l_d) clamped to
/// +-phi_max. |alpha| beyond pi/2 is treated as pi/2 (full lock towards that side, continuous).
double purePursuitLaw(const SteeringQuery& q);
/// Proportional: phi° = clamp(alpha, -phi_max, phi_max).
double proportionalLaw(const SteeringQuery& q);

/// What the "autorvo.speedup_rule" choice does when the goal direction is free now but blocked
/// after kappa (paper 4.1.3 "speed up within a reasonable range").
enum class SpeedupRule {
  VMax,       ///< "vmax": v° = v_max(phi°) (not halved), then capped by the sampling window
  WindowTop,  ///< "window_top": v° = top of the reachable window min(v_max3, v' + a_max tau)
  Off,        ///< "off": no speed-up
};

/// The "autorvo.ped_fan_follows_goal" choice: when a standing walker's fan is cast about its
/// target instead of its heading.
enum class PedFanFollows {
  Off,        ///< "off": never (the paper)
  Obstacles,  ///< "obstacles": only with a static obstacle among its neighbours
  Always,     ///< "always": wherever the target lies beyond the fan
};

/// Parameter values cached once per control step by prepare() (defaults = the table defaults).
struct AutoRvoParams {
  /// "autorvo.profile": default, or paper (every rule beyond the paper off; applyPaperProfile).
  bool paper_profile = false;
  // Cost weights (spec 4.2) and normalisation.
  double a = 1.0, b = 0.5, c = 0.3, d = 0.5, e = 1.0;  ///< weights of f1..f5, >= 0
  bool normalize = true;         ///< per-term min-max normalisation over the candidate set
  double normalize_floor = 1e-3; ///< spreads below this (term units) are not stretched
  // Fan spaces and prediction.
  double sigma = 1.5;            ///< free-space width factor (x agent width)
  double kappa = 1.0;            ///< s, look-ahead of the wait / speed-up rule
  /// s: a vehicle whose goal lies beyond its steering range, blocked now and after kappa, also
  /// waits when h is free with the vehicles ahead going its way extrapolated this far (it falls
  /// in behind instead of being led off beside them; 0 or <= kappa: off). 3 s since 2026-12-21.
  double kappa_follow = 3.0;
  double ped_fan_span = kPi / 2; ///< rad, pedestrians' fan half-angle
  /// A standing walker whose target lies beyond ped_fan_span of its heading casts its fan about
  /// the target's direction unless another walker is within 1 m (Off: about its heading, as the
  /// paper; Obstacles: only with a static obstacle among its neighbours).
  PedFanFollows ped_fan_follows_goal = PedFanFollows::Obstacles;
  double right_bias = 0.05;      ///< rad, a left detour gap must be this much nearer to win
  /// m: d° passes a gap's boundary point at half the agent's width plus this (0: the paper;
  /// 0.6 since 2026-12-20, docs/robustness.md)
  double detour_clearance = 0.6;
  bool wait_brake = true;        ///< Wait samples only the lowest reachable speed ("stop")
  bool turn_in = true;           ///< slow for the turn-in to the goal (beyond the paper)
  bool hold_level = true;        ///< inside a margin: allow samples that get no closer (beyond the paper)
  // Speed bounds.
  double mu = 0.7;               ///< friction coefficient
  double reaction_time = 1.5;    ///< s, t in v_max2
  double pref_speed_factor = 0.5;///< v° = factor * v_max(phi°)
  /// An agent with a preferred speed (AgentDef::preferred_speed > 0) drives at it where v_max
  /// allows ("track": v° = min(preferred, v_max)); "cap": v° = min(factor x v_max, preferred).
  /// "track" since 2026-12-24 (with predict_braking and liveness): development seeds 1-2, 89.8 ->
  /// 92.7 % at goal; the safety shield keeps the soak contact-free with them (it was 1.4 cm).
  bool track_preferred_speed = true;
  /// free_distance "arc": l for steering phi is the free length along phi's arc (vehicles);
  /// "heading": l along the current heading for every phi (the paper's literal wording).
  bool arc_free_distance = true;
  double arrival_decel = 0.5;    ///< fraction of b_max used to stop at the goal
  SpeedupRule speedup = SpeedupRule::WindowTop;  // docs/autorvo-method.md, step 5
  // Sampling.
  int grid_v = 10;               ///< speed samples
  int grid_phi = 10;             ///< steering (vehicles) or heading (pedestrians) samples
  bool literal_window = false;   ///< sampling_range "literal": T(v°, tau) instead of T(v', tau)
  double ped_heading_span = kPi / 2;  ///< rad, pedestrians sample theta° +- this
  /// m/s: a walker whose v_max(theta°) is below this takes the best sampled heading instead
  double ped_escape_speed = 0.1;
  /// A walker whose every moving sample fails the filter samples the whole circle, moving
  /// samples only (it steps back or aside; off: it stands within its +-ped_heading_span).
  /// On since 2026-12-21 (with ped_turn_guard; docs/robustness.md).
  bool ped_step_back = true;
  /// Stepping back, other walkers count as the discs their turns sweep (+0.10 m for the
  /// built-in walker): two walkers face to face may turn round in the same instant.
  bool ped_turn_guard = true;
  /// ped_turn "accel": a walker turns with at most its type's sideways acceleration a_turn
  /// (AgentType::turnAccel, a_max unless a_turn_max is set), so at speed v its headings span
  /// +-asin(a_turn tau / v) about the current one (it turns on the spot only below a_turn tau).
  /// "instant": the paper's walker, theta° +- ped_heading_span whatever its speed.
  /// docs/autorvo-method.md, "Walkers' dynamics".
  bool ped_turn_accel = false;
  /// s, [0, 10]: a walker's preferred velocity v° e(theta°) relaxes from its current one
  /// towards the fan's: each control step it moves 1 - exp(-tau / T) of the way (the
  /// relaxation time of the social-force model; 0: at once, the paper).
  double ped_relaxation_time = 0.0;
  // Backing out of a jam (beyond the paper; vehicles whose type has v_reverse > 0).
  bool reverse = true;              ///< a boxed-in vehicle may reverse
  double reverse_trigger = 0.6;     ///< m: stopped and no sampled arc has more free road: reverse
  double reverse_resume = 3.0;      ///< m: a reversing vehicle stops once an arc has this much
  double reverse_speed_factor = 0.5;  ///< v° = -factor x v_reverse while reversing
  double reverse_margin = 0.3;      ///< m: extra separation kept by backward samples
  /// s: a backward sample must be able to stop (at the reverse gear's rate) within the free road
  /// behind after this long; the backward counterpart of v_max2 (0 disables)
  double reverse_reaction_time = 0.25;
  double reverse_stop_margin = 0.1;   ///< m: the reverse limit stops this short of a body
  /// A stopped vehicle that cannot move at its present steering turns its wheels, standing,
  /// towards the steering nearest phi° whose slow forward arc passes the filter.
  bool stand_unwind = true;
  /// A vehicle backing out with no room behind at phi° takes the nearest steering whose
  /// backward arc has room as phi° (standing, it turns its wheels there; off: the goal's lock).
  bool reverse_unwind = true;
  /// The filter also checks each moving neighbour braking at its type's rate (off: the paper's
  /// constant controls only).
  bool predict_braking = true;  // on since 2026-12-24: safe at the preferred speeds (above)
  /// rad: a vehicle whose target is farther behind than this leaves f5 out (pi: never)
  double turn_round_angle = 2.6179938779914944;  // 150 degrees
  /// rad: the same for a standing vehicle (|v| < 0.05 m/s), and for one driving forward on a
  /// turn it began standing (AgentMemory::turning_round); the lower of the two applies.
  /// 90 degrees since 2026-12-21 (pi: as a moving one).
  double turn_round_standing_angle = kPi / 2;
  bool orbit_breaker = true;        ///< drive straight while the goal is inside the turning circle
  bool roadmap = true;              ///< steer for the next corner of a path round obstacles
  double roadmap_margin = 0.3;      ///< m: path clearance beyond half the agent's width
  // Liveness (beyond the paper; autorvo/liveness.hpp, docs/autorvo-method.md "Liveness").
  /// Stuck agents publish who is in their way; the lower-ranked of a stuck pair makes way.
  bool liveness = true;  // since 2026-12-24: see track_preferred_speed
  double stuck_time = 3.0;   ///< s without progress_step of route progress: stuck
  double yield_limit = 15.0; ///< s an agent makes way in all before it outranks the unyielded
  // Collision filter.
  double horizon = 1.0;          ///< s, H_c = max(tau, horizon)
  double check_step = 0.1;       ///< s, check spacing after tau
  bool brake_after_tau = true;   ///< roll out "sample for tau, then brake at b_max"
  double margin_vehicle = 0.05;  ///< m, required separation between two vehicles
  double margin_other = 0.02;    ///< m, any pair involving a pedestrian or an obstacle
  /// Scale of the per-neighbour buffer covering its possible re-plan within tau (0 disables).
  double prediction_buffer = 1.0;
  // Neighbours.
  int k_max = 10;                ///< nearest agents considered
  bool range_approach = true;    ///< add an approaching agent's travel over t to the range
  double range_pedestrian = 4.0, range_bicycle = 6.0, range_tricycle = 8.0, range_car = 10.0;
  // Cost details.
  double d_cap_vehicle = 2.0;    ///< m, per-neighbour cap in f4 (and f3 with cap_f3)
  double d_cap_pedestrian = 1.0; ///< m
  bool clamp_type_weight = true; ///< f3 weight max(0, 1 + C_A - C_n)
  bool cap_f3 = false;           ///< cap f3's centre distances at D_cap too
  // Steering.
  int steering_law = 0;          ///< index into steeringLaws()
  double k_la = 1.0;             ///< s, look-ahead gain
  double lookahead_min_wheelbases = 2.0;  ///< l_min = this * L (cars, tricycles)
  double lookahead_min_bicycle = 1.5;     ///< m, l_min of bicycles (type_code 2)
  double turn_label_threshold = 0.05;     ///< rad, |phi°| above it labels Left/Right
  /// Continuous choice: halvings of a local search about the best sample, among candidates that
  /// pass the same filter (0 = off: the grid's best, the paper).
  int refine = 0;

  /// Reads every "autorvo.*" value from `params` (missing entries keep their defaults).
  static AutoRvoParams from(const ParamSet* params);
};

/// Turns off every rule that is not in the paper (docs/autorvo-method.md, "Profiles"): the
/// paper's algorithm as written, with the spec's choices where the paper is silent.
void applyPaperProfile(AutoRvoParams& p);


}  // namespace arvo
