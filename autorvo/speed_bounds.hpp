// AutoRVO speed bounds (paper Eqs. 2-4, spec 3.6 step 4) and the sampling windows T and S
// (spec 3.6 step 6). Pure functions of their arguments.
#pragma once
#include "engine/core/agent_type.hpp"

namespace arvo {

/// g (m/s^2). Only g mu enters the limits, so friction is the parameter (autorvo.mu).
inline constexpr double kGravity = 9.81;

/// v_max1 = sqrt(g mu r) (m/s): the centripetal limit on a circle of radius r (m).
/// r = +infinity (straight ahead) gives +infinity; r <= 0 gives 0.
double centripetalSpeedLimit(double radius, double gravity, double mu);

/// v_max2 (m/s): the positive root of l = v t + v^2 / (2 g mu), i.e. the speed whose reaction plus
/// braking distance equals the free distance l (m). t = reaction / brake build-up time (s).
/// v = g mu (-t + sqrt(t^2 + 2 l / (g mu))); l <= 0 gives 0, l = +infinity gives +infinity.
double brakingSpeedLimit(double free_distance, double reaction_time, double gravity, double mu);

/// Reaction plus braking distance v t + v^2 / (2 g mu) (m) at speed v (m/s); the inverse of
/// brakingSpeedLimit.
double stoppingDistance(double v, double reaction_time, double gravity, double mu);

/// A closed interval [lo, hi], lo <= hi (units of the quantity).
struct Window {
  double lo = 0.0;
  double hi = 0.0;
};

/// How the speed window T is centred (spec 5 item 2).
enum class SpeedWindowMode {
  Current,  ///< [v' - b_max tau, v' + a_max tau]: reachable from the current speed v' (default)
  Literal,  ///< [v_pref - b_max tau, v_pref + a_max tau]: the paper's T(v°, tau) read literally
};

/// Speed window T over one control interval tau (s): [centre - b_max tau, centre + a_max tau]
/// intersected with [0, v_max3]. `centre` is v' (SpeedWindowMode::Current) or v° (Literal).
/// Always lo <= hi.
Window speedWindow(const AgentType& type, double centre, double tau);

/// Steering window S = [phi' - phi_rate_max tau, phi' + phi_rate_max tau] intersected with
/// [-phi_max, phi_max] (rad).
Window steeringWindow(const AgentType& type, double phi_current, double tau);

/// The k-th of n evenly spaced values in w, endpoints included (k = 0 -> lo, k = n-1 -> hi);
/// n == 1 gives lo.
double gridValue(const Window& w, int k, int n);

}  // namespace arvo
