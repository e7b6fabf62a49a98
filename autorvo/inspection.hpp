// What the GUI inspector shows for one agent's AutoRVO decision (engine/core/world.hpp forward-declares
// arvo::Inspection). AutoRVO's decide() fills it when given a non-null pointer; other methods may
// leave it untouched. Filling it allocates; the normal (null) path does not.
#pragma once
#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "autorvo/fan_space.hpp"
#include "autorvo/speed_bounds.hpp"
#include "engine/core/world.hpp"

namespace arvo {

/// Why a sampled candidate was dropped by the filter (spec 3.6 step 7).
enum class RejectReason : std::uint8_t {
  None = 0,    ///< kept
  SpeedLimit,  ///< v > v_max(phi) and not the strongest braking available
  Collision,   ///< separation <= margin at some check time against some neighbour or obstacle
};
const char* rejectReasonName(RejectReason r);

/// One neighbour the decision considered.
struct InspectedNeighbour {
  bool obstacle = false;  ///< true: snap.obstacles[index]; false: snap.agents[index]
  int index = -1;
  AgentId id = -1;        ///< agent id, -1 for obstacles
  double gap = 0.0;       ///< bounding-circle gap used to select it (m)
  double margin = 0.0;    ///< separation the filter requires (m), before the buffer
  double buffer = 0.0;    ///< prediction buffer added from t = tau on (m)
  double type_weight = 1.0;  ///< f3 weight (1 + C_A - C_n), clamped when clamp_type_weight
};

/// One sampled candidate (v, phi) for vehicles or (v, theta) for pedestrians.
struct InspectedCandidate {
  double v = 0.0;           ///< speed (m/s)
  double steer = 0.0;       ///< steering angle phi (rad, vehicles) or world heading theta (rad)
  double v_limit = 0.0;     ///< v_max(phi) (m/s) the speed filter used
  bool feasible = false;    ///< survived the filter
  RejectReason reason = RejectReason::None;
  /// Smallest (separation - margin) over the rollout's check times and neighbours (m), exact;
  /// +infinity with no neighbours; NaN when the rollout was not run (speed-limit reject); for a
  /// collision reject, the value up to the first violating check. In a fallback decision it is
  /// the value the safest-sample rule compared: exact where a separation is within the margin,
  /// a bounding-circle lower bound beyond it.
  double min_clearance = 0.0;
  Vec2 position_tau;        ///< predicted footprint centre at t = tau (m)
  std::array<double, 5> f{};       ///< raw cost terms f1..f5 (NaN when not feasible)
  std::array<double, 5> f_norm{};  ///< the terms as weighted (normalised when enabled)
  double cost = 0.0;        ///< F = a f1 + b f2 + c f3 + d f4 + e f5 (NaN when not feasible)
};

struct Inspection {
  AgentId agent = -1;
  bool pedestrian = false;

  // Step 1: neighbours.
  double neighbour_range = 0.0;  ///< D_n (m)
  std::vector<InspectedNeighbour> neighbours;

  // Step 2: fan spaces (angles relative to `heading`, counter-clockwise positive).
  FanFrame fan;                      ///< apex, heading, span, range, cut
  double free_width = 0.0;           ///< sigma * agent width (m)
  std::vector<Occlusion> occlusions; ///< merged occluded intervals now
  std::vector<FanGap> gaps;          ///< fan spaces now (width, free flag)
  double goal_direction = 0.0;       ///< world angle of h (towards the goal, rad)
  Vec2 target;                       ///< the point h aims at: the goal, or the next roadmap corner (m)
  double path_remaining = 0.0;       ///< roadmap path length beyond `target` (m); 0: target = goal
  bool orbit_breaker = false;        ///< goal inside the turning circle: phi° = 0 and f5 dropped
  bool reversing = false;            ///< backing out of a jam (v° < 0)
  // Liveness (docs/autorvo-method.md, "Liveness").
  bool stuck = false;                ///< no route progress for autorvo.stuck_time
  double since_progress = 0.0;       ///< s since the route last shrank by 0.5 m
  AgentId waits_for = -1;            ///< stuck: the agent in its way (-1: none)
  AgentId makes_way_for = -1;        ///< it makes way for this agent (-1: not)
  bool boxed_in = false;             ///< asked to make way, it has no room to
  /// Steering (rad) a stopped vehicle turns its wheels towards, standing (stand_unwind); NaN:
  /// none. The controls steer towards it; candidates[chosen] stays the cost's choice.
  double unwind_steer = std::numeric_limits<double>::quiet_NaN();
  bool goal_free_now = false;        ///< h lies in a free fan space
  bool detour = false;               ///< d° was rotated into another free space
  int chosen_gap = -1;               ///< index into gaps of d°'s space (-1: none)
  double preferred_direction = 0.0;  ///< world angle of d° (rad)

  // Step 3.
  double preferred_steer = 0.0;  ///< phi° (rad) for vehicles, theta° (world, rad) for pedestrians

  // Step 4.
  double free_distance = 0.0;  ///< l used for v° (m): along phi°'s arc, or theta° for pedestrians
  double free_distance_heading = 0.0;  ///< l along the current heading (m), capped at D_n
  double v_max1 = 0.0;         ///< centripetal limit at phi° (m/s; +inf straight, unused for peds)
  double v_max2 = 0.0;         ///< braking limit from l (m/s)
  double v_max3 = 0.0;         ///< type cap (m/s)
  double v_max = 0.0;          ///< min of the applicable limits (m/s)
  double preferred_speed = 0.0;  ///< v° after the kappa rule and the arrival cap (m/s)

  // Step 5: kappa prediction (neighbours extrapolated kappa ahead, agent held still).
  std::vector<Occlusion> occlusions_later;
  std::vector<FanGap> gaps_later;
  bool goal_free_later = false;
  bool waited = false;    ///< h blocked now, free after kappa: v° = 0
  bool sped_up = false;   ///< h free now, blocked after kappa: speed-up rule applied
  bool fell_in_behind = false;  ///< waited because h clears behind the vehicles ahead (kappa_follow)
  bool escaped = false;   ///< walker: theta° was blocked, the best sampled heading replaced it
  bool stepped_back = false;  ///< walker: no moving sample passed, the whole circle was sampled

  // Step 6: sampling box.
  Window speed_window;  ///< T (m/s)
  Window steer_window;  ///< S (rad): steering for vehicles, world heading range for pedestrians

  // Steps 7-8.
  double horizon = 0.0;  ///< H_c (s)
  std::vector<InspectedCandidate> candidates;  ///< grid first, then (v°, phi°), then (v_min, phi')
  int feasible_count = 0;
  int chosen = -1;        ///< index into candidates
  bool relaxed = false;   ///< nothing kept margin + buffer: filtered again with the margin only
  bool fallback = false;  ///< nothing kept even the margin: the safest candidate was taken

  // Step 9.
  Controls controls;
  Behaviour behaviour = Behaviour::None;
};

}  // namespace arvo
