#include "autorvo/speed_bounds.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace arvo {

double centripetalSpeedLimit(double radius, double gravity, double mu) {
  if (!(radius > 0.0)) return 0.0;
  if (std::isinf(radius)) return std::numeric_limits<double>::infinity();
  return std::sqrt(gravity * mu * radius);
}

double brakingSpeedLimit(double free_distance, double reaction_time, double gravity, double mu) {
  if (!(free_distance > 0.0)) return 0.0;
  if (std::isinf(free_distance)) return std::numeric_limits<double>::infinity();
  const double gm = gravity * mu;
  const double t = std::max(0.0, reaction_time);
  return gm * (-t + std::sqrt(t * t + 2.0 * free_distance / gm));
}

double stoppingDistance(double v, double reaction_time, double gravity, double mu) {
  const double s = std::max(0.0, v);
  return s * std::max(0.0, reaction_time) + s * s / (2.0 * gravity * mu);
}

Window speedWindow(const AgentType& type, double centre, double tau) {
  const double c = std::clamp(centre, 0.0, type.v_max);
  Window w;
  w.lo = std::max(0.0, c - type.b_max * tau);
  w.hi = std::min(type.v_max, c + type.a_max * tau);
  if (w.hi < w.lo) w.hi = w.lo;
  return w;
}

Window steeringWindow(const AgentType& type, double phi_current, double tau) {
  const double c = std::clamp(phi_current, -type.phi_max, type.phi_max);
  Window w;
  w.lo = std::max(-type.phi_max, c - type.phi_rate_max * tau);
  w.hi = std::min(type.phi_max, c + type.phi_rate_max * tau);
  return w;
}

double gridValue(const Window& w, int k, int n) {
  if (n <= 1) return w.lo;
  if (k <= 0) return w.lo;
  if (k >= n - 1) return w.hi;  // exact endpoint, no rounding
  return w.lo + (w.hi - w.lo) * (static_cast<double>(k) / static_cast<double>(n - 1));
}

}  // namespace arvo
