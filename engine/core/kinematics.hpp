// Simple-car kinematics (spec 3.5) and instant-turn pedestrians. Exact arc integration.
#pragma once
#include "engine/core/agent_type.hpp"
#include "engine/core/vec2.hpp"

namespace arvo {

/// Dynamic state of one agent. For cars p is the rear-axle midpoint p_r.
struct AgentState {
  Vec2 p;              ///< rear-axle midpoint (cars) or centre (pedestrians), metres
  double theta = 0.0;  ///< heading (rad), direction p_r -> p_f
  double v = 0.0;      ///< signed speed along the heading (m/s), in [-v_reverse, v_max]
  double phi = 0.0;    ///< steering angle (rad), |phi| <= phi_max; 0 for pedestrians
};

/// Normalised controls held over one integration step.
struct Controls {
  double u_t = 0.0;      ///< [-1, 1]: -1 full brake (-b_max) .. +1 full throttle (+a_max)
  double u_phi = 0.0;    ///< [-1, 1]: steering target in units of phi_max (cars)
  double heading = 0.0;  ///< heading command (rad), pedestrians only: they turn instantly
  /// Reverse gear (vehicles with v_reverse > 0): braking continues below zero down to
  /// -v_reverse and throttle slows the backward motion. Forward gear never goes below
  /// min(0, v): a car braking to a stop stays stopped.
  bool reverse = false;
};

/// Holonomic command used by the no-dynamics baselines (ORCA, CND): the agent takes this velocity
/// and its heading follows the velocity direction.
struct HolonomicCommand {
  Vec2 velocity;  ///< m/s, world frame
};

/// Exact pose after driving at constant (v, phi) for time T along an arc (car model).
AgentState integrateArc(const AgentState& s, double wheelbase, double v, double phi, double T);
/// integrateArc with tan(phi) given: rollouts that advance along one arc many times compute it
/// once. Bit-identical to integrateArc when tan_phi == std::tan(phi).
AgentState integrateArcTan(const AgentState& s, double wheelbase, double v, double phi,
                           double tan_phi, double T);
/// Signed arc curvature tan(phi)/L (1/m).
double curvature(double phi, double wheelbase);
/// Rear-axle turning radius L/|tan phi| (m); +infinity when phi == 0.
double turningRadius(double phi, double wheelbase);

/// Acceleration (m/s^2) a control u_t maps to.
double accelerationFor(const AgentType& type, double u_t);
/// The u_t that reaches speed v_target from v over time T (clamped to [-1, 1]).
double throttleFor(const AgentType& type, double v, double v_target, double T);
/// The u_phi that targets steering angle phi_target (clamped to [-1, 1]).
double steerFor(const AgentType& type, double phi_target);

/// One integration step of length dt under controls u. Speed changes linearly (clamped to
/// [0, v_max]); steering moves towards its target at <= phi_rate_max. The position follows the
/// exact arc with the step's mean speed and mean steering angle.
AgentState stepAgent(const AgentType& type, const AgentState& s, const Controls& u, double dt);
/// One step for a holonomic command: speed |v| (capped at v_max), heading = direction of v.
/// `heading`, when given, receives unitFromAngle of the result's theta (for placeShapeInto).
AgentState stepHolonomic(const AgentType& type, const AgentState& s, const HolonomicCommand& c,
                         double dt, Vec2* heading = nullptr);

/// World pose of the body frame (origin = p).
inline Pose poseOf(const AgentState& s) { return {s.p, s.theta}; }
/// Footprint centre in the world.
inline Vec2 footprintCentreOf(const AgentType& t, const AgentState& s) {
  const Vec2 c = t.footprintCentre();
  if (c.x == 0.0 && c.y == 0.0) return s.p;  // a disk or walker: no cos/sin per call
  return poseOf(s).apply(c);
}
/// Reference point p_f (cars) or centre (pedestrians) in the world.
inline Vec2 referencePointOf(const AgentType& t, const AgentState& s) {
  return poseOf(s).apply(t.referencePoint());
}

}  // namespace arvo
