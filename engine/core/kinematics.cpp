// Simple-car and pedestrian kinematics (spec 3.5). See docs/kinematics.md for the scheme.
#include "engine/core/kinematics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace arvo {
namespace {

// Below this |tan phi| the arc radius exceeds L * 1e9 and we drive straight (spec 3.5).
constexpr double kStraightTan = 1e-9;
// Below this |v| a holonomic command has no usable direction.
constexpr double kStillSpeed = 1e-9;

double clampUnit(double u) { return std::isfinite(u) ? std::clamp(u, -1.0, 1.0) : 0.0; }

// sin(x)/x, exact at 0 (sin is relatively accurate near 0, so no series is needed).
double sinc(double x) { return x == 0.0 ? 1.0 : std::sin(x) / x; }

// A quantity moving from x0 towards target at |rate| until it arrives, then holding there: the
// piecewise-linear profile used for both speed and steering angle.
struct RampResult {
  double end;   // value at the end of the step
  double mean;  // time average over the step (exact for the piecewise-linear profile)
};
RampResult ramp(double x0, double target, double rate, double dt) {
  const double gap = target - x0;
  const double reach = rate > 0.0 ? rate * dt : 0.0;
  if (std::abs(gap) <= reach) {
    if (reach == 0.0) return {x0, x0};
    // Arrives at t_hit <= dt, then holds: weighted average of the ramp and the hold parts.
    const double hit_fraction = std::abs(gap) / reach;
    const double mean = 0.5 * (x0 + target) * hit_fraction + target * (1.0 - hit_fraction);
    return {target, mean};
  }
  // Never overshoot the target through rounding.
  double end = x0 + std::copysign(reach, gap);
  end = gap > 0.0 ? std::min(end, target) : std::max(end, target);
  return {end, 0.5 * (x0 + end)};
}

bool finiteState(const AgentState& s) {
  return isFinite(s.p) && std::isfinite(s.theta) && std::isfinite(s.v) && std::isfinite(s.phi);
}

// Speed ramp. Forward gear: throttle ramps up towards v_max at a, braking down towards 0 (or
// holds a backward speed). Reverse gear: braking continues down to -v_reverse, throttle ramps the
// backward speed up towards 0. The speed stays in [-v_reverse, v_max]; pedestrians never reverse.
RampResult speedRamp(const AgentType& type, double v0, double u_t, bool reverse, double dt) {
  const double v_back = type.motion == MotionModel::Pedestrian ? 0.0 : type.v_reverse;
  const double v_start = std::clamp(v0, -v_back, type.v_max);
  const double a = accelerationFor(type, u_t);
  if (a == 0.0) return {v_start, v_start};
  double target;
  if (reverse && v_back > 0.0)
    target = a > 0.0 ? std::max(0.0, v_start) : -v_back;
  else
    target = a > 0.0 ? type.v_max : std::min(0.0, v_start);
  return ramp(v_start, target, std::abs(a), dt);
}

}  // namespace

double curvature(double phi, double wheelbase) { return std::tan(phi) / wheelbase; }

double turningRadius(double phi, double wheelbase) {
  const double t = std::abs(std::tan(phi));
  return t < kStraightTan ? std::numeric_limits<double>::infinity() : wheelbase / t;
}

AgentState integrateArc(const AgentState& s, double wheelbase, double v, double phi, double T) {
  return integrateArcTan(s, wheelbase, v, phi, std::tan(phi), T);
}

AgentState integrateArcTan(const AgentState& s, double wheelbase, double v, double phi,
                           double tan_phi, double T) {
  AgentState out = s;
  out.v = v;
  out.phi = phi;
  const double distance = v * T;
  if (std::abs(tan_phi) < kStraightTan) {
    out.p = s.p + distance * unitFromAngle(s.theta);
    out.theta = wrapAngle(s.theta);
    return out;
  }
  // Heading change d*tan(phi)/L. The chord form 2R sin(dθ/2) along θ + dθ/2 equals the spec's
  // x' = x + R(sin θ' − sin θ), y' = y − R(cos θ' − cos θ) but does not cancel when R is huge.
  const double dtheta = distance * tan_phi / wheelbase;
  const double half = 0.5 * dtheta;
  out.p = s.p + (distance * sinc(half)) * unitFromAngle(s.theta + half);
  out.theta = wrapAngle(s.theta + dtheta);
  return out;
}

double accelerationFor(const AgentType& type, double u_t) {
  const double u = clampUnit(u_t);
  return u >= 0.0 ? u * type.a_max : u * type.b_max;
}

double throttleFor(const AgentType& type, double v, double v_target, double T) {
  const double dv = v_target - v;
  if (!std::isfinite(dv)) return 0.0;
  // No time left: the strongest control in the needed direction.
  if (!(T > 0.0)) return dv > 0.0 ? 1.0 : (dv < 0.0 ? -1.0 : 0.0);
  const double a = dv / T;
  return clampUnit(a >= 0.0 ? a / type.a_max : a / type.b_max);
}

double steerFor(const AgentType& type, double phi_target) {
  return clampUnit(phi_target / type.phi_max);
}

AgentState stepAgent(const AgentType& type, const AgentState& s, const Controls& u, double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt) || !finiteState(s) || !std::isfinite(u.u_t)) return s;

  RampResult speed = speedRamp(type, s.v, u.u_t, u.reverse, dt);
  // Speeds this small are rest: snapping avoids denormals (slow, and noise in outputs).
  if (std::abs(speed.end) < 1e-9) speed.end = 0.0;
  if (type.motion == MotionModel::Pedestrian) {
    if (!std::isfinite(u.heading)) return s;
    AgentState out = s;
    out.theta = wrapAngle(u.heading);
    out.p = s.p + (speed.mean * dt) * unitFromAngle(out.theta);
    out.v = speed.end;
    out.phi = 0.0;
    return out;
  }

  if (!std::isfinite(u.u_phi)) return s;
  const double phi_start = std::clamp(s.phi, -type.phi_max, type.phi_max);
  const double phi_target = clampUnit(u.u_phi) * type.phi_max;
  const RampResult steer = ramp(phi_start, phi_target, type.phi_rate_max, dt);

  // Mean speed makes the arc length exact; mean steering keeps |curvature| <= tan(phi_max)/L.
  AgentState out = integrateArc(s, type.wheelbase, speed.mean, steer.mean, dt);
  out.v = speed.end;
  out.phi = std::clamp(steer.end, -type.phi_max, type.phi_max);
  return out;
}

AgentState stepHolonomic(const AgentType& type, const AgentState& s, const HolonomicCommand& c,
                         double dt, Vec2* heading) {
  if (!(dt > 0.0) || !std::isfinite(dt) || !finiteState(s) || !isFinite(c.velocity)) {
    if (heading != nullptr) *heading = unitFromAngle(s.theta);
    return s;
  }
  const double magnitude = norm(c.velocity);
  AgentState out = s;
  out.phi = 0.0;
  out.v = std::min(magnitude, type.v_max);
  // A (near-)zero command has no usable direction: keep the heading.
  if (magnitude > kStillSpeed) out.theta = angleOf(c.velocity);
  const Vec2 u = unitFromAngle(out.theta);
  out.p = s.p + (out.v * dt) * u;
  if (heading != nullptr) *heading = u;
  return out;
}

}  // namespace arvo
