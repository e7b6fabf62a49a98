// Run metrics (metrics.json): collisions from the contact check, goal arrival, kinematic limit
// violations, gridlock and timing. The recorder keeps each agent's previous state itself.
#pragma once
#include <cstdint>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <utility>

#include "engine/core/contact_check.hpp"
#include "engine/core/params.hpp"
#include "engine/core/world.hpp"

namespace arvo {

/// Agent-steps that broke one limit; one agent-step can break several.
struct KinematicViolationCounts {
  std::int64_t speed = 0;       ///< v > v_max
  std::int64_t accel = 0;       ///< dv/dt > a_max
  std::int64_t brake = 0;       ///< -dv/dt > b_max
  std::int64_t steer = 0;       ///< |phi| > phi_max (cars)
  std::int64_t steer_rate = 0;  ///< |dphi/dt| > phi_rate_max (cars)
  std::int64_t curvature = 0;   ///< rear-axle path curvature > tan(phi_max)/L (cars)
};

/// Collects metrics over a run: begin() once, afterStep() after every World::step() with that
/// step's ContactReport (indices into now.shapes()), then result().
///
/// Definitions:
/// * collision_pairs / obstacle_collisions: distinct agent-agent id pairs / agent-obstacle pairs
///   whose exact CTMAT depth ever exceeded metrics.collision_depth (m).
/// * max_penetration_m: largest exact agent-agent depth seen (0 if none); the obstacle figure is
///   the extra max_obstacle_penetration_m.
/// * min_separation_m: smallest ContactReport::min_separation (null when no pair was ever within
///   the broad-phase margin).
/// * reached_goal: agents whose footprint centre is within goal_tolerance at the end of the run.
/// * reached_goal_ever: distinct agents that were ever at their goal, i.e. World's latched
///   Agent::reached_goal OR within goal_tolerance in some recorded state (including the initial
///   and final ones). Agents removed later still count.
/// * kinematic_violations: agent-steps breaking a limit by more than
///   metrics.kinematic_tolerance (relative, and absolute below 1). Rates use consecutive recorded
///   states and the world's dt. Curvature is 2 sin(|dtheta|/2) / chord, exact for an arc.
///   Pedestrians are checked for speed, acceleration and braking only.
/// * gridlocked: distinct agents that stood still (v < 0.05 m/s) for more than
///   metrics.gridlock_time (s) without having reached their goal while a way to it was open.
///   Steps in which another agent's body covers the goal point (lies within half the agent's
///   width of it: the agent cannot stand there) neither add to nor reset that clock: waiting for
///   a car parked on one's goal is not gridlock (the "while a free path exists").
/// * stood_still: the same count without that exemption (every standstill of more than
///   metrics.gridlock_time in a row before the goal); stood_still >= gridlocked.
/// * stalled: distinct agents, not at their goal, whose straight-line distance to it did not
///   fall metrics.stall_progress (m) below its best so far for more than metrics.stall_time (s),
///   moving or not: a livelock (backing out and creeping in again) counts, gridlock too.
/// * collisions / obstacle_contacts: one entry per colliding pair (ids, first time, deepest
///   depth), so a user can find the moment in trajectories.csv.
/// * mean_update_us: mean of World::lastMeanDecisionMicros() over control steps with agents.
/// * decisions: agent decisions made (agents present at each control step, summed).
/// * arrivals: one entry per agent in id order: id, type name and t, the time (s since begin)
///   of the first observed state counted by reached_goal_ever (null if never).
class MetricsRecorder {
 public:
  /// Reads metrics.collision_depth, metrics.kinematic_tolerance and metrics.gridlock_time
  /// (falling back to the defaults 0.01 m, 1e-6, 10 s when they are not registered).
  explicit MetricsRecorder(const ParamSet& params);

  void begin(const World& world);
  void afterStep(const World& now, const ContactReport& report);
  /// Wall time of the run (s), reported as wall_s (the caller measures it).
  void setWallSeconds(double seconds) { wall_s_ = seconds; }

  nlohmann::json result() const;

  const KinematicViolationCounts& violationsByKind() const { return by_kind_; }
  double collisionDepth() const { return limits_.collision_depth; }
  double gridlockTime() const { return limits_.gridlock_time; }

 private:
  struct Track {
    AgentState prev;
    bool has_prev = false;
    std::uint64_t still_steps = 0;        ///< standing while the goal point is free
    std::uint64_t still_steps_any = 0;    ///< standing, whatever covers the goal
    bool stood_still = false;
    bool reached = false;
    bool at_goal = false;  ///< within tolerance in the latest observed state
    bool gridlocked = false;
    double best_goal_dist = 0.0;          ///< m, smallest distance to the goal at the last reset
    bool has_best = false;
    std::uint64_t steps_without_progress = 0;
    bool stalled = false;
    std::string type;                     ///< type name, for the arrivals list
    double arrival_t = -1.0;              ///< s since begin when first reached; < 0: never
  };
  /// Returns true when the agent-step broke any limit.
  bool checkKinematics(const AgentType& type, const Track& track, const AgentState& now,
                       double dt);
  void observe(const World& world, bool advance);
  /// True when another agent's body lies within half of agent i's width of its goal point.
  static bool goalCovered(const World& world, std::size_t i);

  MetricsParams limits_;
  static constexpr double kStillSpeed = 0.05;  ///< m/s, "stood still" threshold

  std::map<AgentId, Track> tracks_;  ///< ordered: deterministic iteration
  /// First time (s since begin) and deepest penetration (m) of one colliding pair.
  struct ContactEvent {
    double first_t = 0.0;
    double max_depth = 0.0;
  };
  std::map<std::pair<AgentId, AgentId>, ContactEvent> collision_pairs_;
  std::map<std::pair<AgentId, int>, ContactEvent> obstacle_collisions_;
  KinematicViolationCounts by_kind_;
  std::int64_t violating_agent_steps_ = 0;
  std::int64_t steps_ = 0;
  double start_time_ = 0.0;
  double sim_time_ = 0.0;
  double wall_s_ = 0.0;
  double max_penetration_ = 0.0;
  double max_obstacle_penetration_ = 0.0;
  double min_separation_ = std::numeric_limits<double>::infinity();
  double speed_sum_ = 0.0;
  std::int64_t speed_samples_ = 0;
  double update_us_sum_ = 0.0;
  std::int64_t control_steps_ = 0;
  std::int64_t decisions_ = 0;
};

}  // namespace arvo
