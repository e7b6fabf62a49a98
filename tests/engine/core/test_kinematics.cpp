// Kinematics (spec 3.5): exact arcs vs Euler, stepAgent vs a fine Euler of the same piecewise
// model, limits under random controls, control mappings and guards.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "engine/core/kinematics.hpp"

using namespace arvo;

namespace {

// The four built-in parameter sets (spec 4.2), built directly so the test does not depend on
// asset loading.
AgentType makeVehicle(const char* name, double L, double a, double b, double phi_max,
                      double phi_rate, double v_max) {
  AgentType t;
  t.name = name;
  t.motion = MotionModel::Car;
  t.wheelbase = L;
  t.a_max = a;
  t.b_max = b;
  t.phi_max = phi_max;
  t.phi_rate_max = phi_rate;
  t.v_max = v_max;
  return t;
}
AgentType carType() { return makeVehicle("car", 2.7, 2.5, 6.0, 0.61, 0.6, 13.9); }
AgentType tricycleType() { return makeVehicle("tricycle", 1.9, 1.5, 4.0, 0.61, 0.8, 8.3); }
AgentType bicycleType() { return makeVehicle("bicycle", 1.05, 1.0, 3.0, 0.79, 1.5, 5.6); }
AgentType pedestrianType() {
  AgentType t;
  t.name = "pedestrian";
  t.motion = MotionModel::Pedestrian;
  t.a_max = 2.0;
  t.b_max = 2.0;
  t.v_max = 2.5;
  t.phi_max = 0.61;  // unused by the pedestrian model
  return t;
}
std::vector<AgentType> allTypes() {
  return {carType(), tricycleType(), bicycleType(), pedestrianType()};
}

double angleDiff(double a, double b) { return std::abs(wrapAngle(a - b)); }

// Explicit Euler of the ODE p' = v(cos th, sin th), th' = v tan(phi)/L for constant (v, phi).
AgentState eulerConstant(AgentState s, double L, double v, double phi, double T, int n) {
  const double h = T / n;
  const double omega = v * std::tan(phi) / L;
  for (int k = 0; k < n; ++k) {
    s.p += (v * h) * unitFromAngle(s.theta);
    s.theta += omega * h;
  }
  return s;
}

// Value of a quantity that starts at x0 and moves towards target at `rate`, t seconds in.
double rampAt(double x0, double target, double rate, double t) {
  const double reach = rate * t;
  return x0 + std::clamp(target - x0, -reach, reach);
}

// Fine explicit Euler of one stepAgent step, written from the model's definition (not from the
// implementation): speed changes at a = u_t * (a_max | b_max) clamped to [0, v_max], steering moves
// towards u_phi * phi_max at phi_rate_max, and p, theta follow the car ODE. The time-known v(t) and
// phi(t) are sampled at each substep's midpoint.
AgentState eulerStep(const AgentType& type, AgentState s, const Controls& u, double dt, int n) {
  const double ut = std::clamp(u.u_t, -1.0, 1.0);
  const double a = ut >= 0.0 ? ut * type.a_max : ut * type.b_max;
  const double v0 = s.v;
  const double h = dt / n;
  if (type.motion == MotionModel::Pedestrian) {
    s.theta = u.heading;
    for (int k = 0; k < n; ++k) {
      const double v = std::clamp(v0 + a * (k + 0.5) * h, 0.0, type.v_max);
      s.p += (v * h) * unitFromAngle(s.theta);
    }
    s.v = std::clamp(v0 + a * dt, 0.0, type.v_max);
    return s;
  }
  const double phi0 = s.phi;
  const double target = std::clamp(u.u_phi, -1.0, 1.0) * type.phi_max;
  for (int k = 0; k < n; ++k) {
    const double t = (k + 0.5) * h;
    const double v = std::clamp(v0 + a * t, 0.0, type.v_max);
    const double phi = rampAt(phi0, target, type.phi_rate_max, t);
    s.p += (v * h) * unitFromAngle(s.theta);
    s.theta += v * std::tan(phi) / type.wheelbase * h;
  }
  s.v = std::clamp(v0 + a * dt, 0.0, type.v_max);
  s.phi = rampAt(phi0, target, type.phi_rate_max, dt);
  return s;
}

}  // namespace

TEST_CASE("integrateArc matches a 1e5-step Euler run for constant (v, phi, T)") {
  std::mt19937_64 rng(20180917);
  std::uniform_real_distribution<double> speed(0.0, 14.0), steer(-0.8, 0.8), time(0.05, 3.0),
      wheelbase(1.0, 3.0), angle(-kPi, kPi), coord(-50.0, 50.0);
  constexpr int kEulerSteps = 100000;
  double worst_ratio = 0.0;
  for (int i = 0; i < 200; ++i) {
    AgentState s;
    s.p = {coord(rng), coord(rng)};
    s.theta = angle(rng);
    const double L = wheelbase(rng), v = speed(rng), phi = steer(rng), T = time(rng);
    const AgentState exact = integrateArc(s, L, v, phi, T);
    const AgentState euler = eulerConstant(s, L, v, phi, T, kEulerSteps);
    // Explicit Euler lags the heading by omega*h/2 on average, so its position error is at most
    // about distance * |dtheta| / (2N). Tolerance: twice that bound plus rounding.
    const double distance = v * T;
    const double dtheta = std::abs(v * std::tan(phi) / L * T);
    const double tolerance = distance * dtheta / kEulerSteps + 1e-9 * (1.0 + distance);
    const double error = norm(exact.p - euler.p);
    CHECK(error <= tolerance);
    CHECK(angleDiff(exact.theta, euler.theta) <= 1e-9 * (1.0 + dtheta));
    if (tolerance > 0.0) worst_ratio = std::max(worst_ratio, error / tolerance);
  }
  MESSAGE("worst Euler error / tolerance = " << worst_ratio);
}

TEST_CASE("integrateArc hand case: car L = 2.7, phi = 35 deg, v = 5, T = 1") {
  AgentState s;  // at the origin heading +x
  const double L = 2.7, phi = degToRad(35.0), v = 5.0, T = 1.0;
  const AgentState out = integrateArc(s, L, v, phi, T);
  // Closed form (spec 3.5): R = L / tan(phi), theta' = vT/R, x' = R sin(theta'),
  // y' = R (1 - cos(theta')).
  const double R = L / std::tan(phi);
  const double theta1 = v * T / R;
  CHECK(R == doctest::Approx(3.8559996182037097).epsilon(1e-13));
  CHECK(out.theta == doctest::Approx(theta1).epsilon(1e-13));
  CHECK(out.theta == doctest::Approx(1.2966806263142772).epsilon(1e-13));
  CHECK(out.p.x == doctest::Approx(R * std::sin(theta1)).epsilon(1e-12));
  CHECK(out.p.y == doctest::Approx(R * (1.0 - std::cos(theta1))).epsilon(1e-12));
  CHECK(out.p.x == doctest::Approx(3.7120356801264576).epsilon(1e-12));
  CHECK(out.p.y == doctest::Approx(2.8121968757972415).epsilon(1e-12));
  CHECK(out.v == 5.0);
  CHECK(out.phi == phi);
}

TEST_CASE("integrateArc keeps a constant distance |R| to the turning centre") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> steer(0.05, 0.8), angle(-kPi, kPi), coord(-100.0, 100.0),
      sign(-1.0, 1.0);
  for (int i = 0; i < 100; ++i) {
    AgentState s;
    s.p = {coord(rng), coord(rng)};
    s.theta = angle(rng);
    const double L = 2.7;
    const double phi = std::copysign(steer(rng), sign(rng));
    const double R = L / std::tan(phi);  // signed: > 0 turns left
    const Vec2 centre = s.p + R * Vec2{-std::sin(s.theta), std::cos(s.theta)};
    for (double t = 0.25; t <= 8.0; t += 0.25) {
      const AgentState out = integrateArc(s, L, 4.0, phi, t);
      CHECK(norm(out.p - centre) == doctest::Approx(std::abs(R)).epsilon(1e-10));
      // The heading stays tangent: the centre is always on the same side, at distance R.
      const Vec2 centre_now = out.p + R * Vec2{-std::sin(out.theta), std::cos(out.theta)};
      CHECK(norm(centre_now - centre) <= 1e-9 * (1.0 + std::abs(R)));
    }
  }
}

TEST_CASE("integrateArc drives straight below the tan threshold and handles tiny curvature") {
  AgentState s;
  s.p = {1.0, 2.0};
  s.theta = 0.5;
  const AgentState straight = integrateArc(s, 2.7, 3.0, 1e-12, 2.0);
  CHECK(straight.theta == doctest::Approx(0.5).epsilon(1e-15));
  CHECK(straight.p.x == doctest::Approx(1.0 + 6.0 * std::cos(0.5)).epsilon(1e-14));
  CHECK(straight.p.y == doctest::Approx(2.0 + 6.0 * std::sin(0.5)).epsilon(1e-14));
  // Just above the threshold the radius is ~1.35e9 m. The spec's R (sin th' - sin th) form would
  // cancel catastrophically here; the result must still match the arc to full precision.
  AgentState origin;
  const double L = 2.7, phi = 2e-9, d = 6.0;
  const AgentState nearly = integrateArc(origin, L, 3.0, phi, 2.0);
  const double R = L / std::tan(phi);
  const double dtheta = d / R;
  CHECK(nearly.theta == doctest::Approx(dtheta).epsilon(1e-14));
  CHECK(nearly.p.x == doctest::Approx(R * std::sin(dtheta)).epsilon(1e-14));
  // Lateral offset R (1 - cos dth) = 2 R sin^2(dth / 2), about 1.3e-8 m.
  CHECK(nearly.p.y == doctest::Approx(2.0 * R * std::sin(0.5 * dtheta) * std::sin(0.5 * dtheta))
                          .epsilon(1e-12));
  // Zero speed: no motion at any steering.
  const AgentState still = integrateArc(s, 2.7, 0.0, 0.5, 2.0);
  CHECK(still.p == s.p);
  CHECK(still.theta == doctest::Approx(0.5).epsilon(1e-15));
}

TEST_CASE("curvature and turningRadius") {
  CHECK(curvature(0.0, 2.7) == 0.0);
  CHECK(curvature(degToRad(35.0), 2.7) == doctest::Approx(std::tan(degToRad(35.0)) / 2.7));
  CHECK(curvature(-0.3, 1.05) == doctest::Approx(-std::tan(0.3) / 1.05));
  CHECK(std::isinf(turningRadius(0.0, 2.7)));
  CHECK(turningRadius(0.0, 2.7) > 0.0);
  CHECK(turningRadius(degToRad(45.0), 1.05) == doctest::Approx(1.05));
  CHECK(turningRadius(-0.61, 2.7) == doctest::Approx(2.7 / std::tan(0.61)));
  // Spec 4.1 check value: bicycle L = 1.05, phi = 45 deg -> r = 1.05.
  CHECK(turningRadius(0.79, 1.05) * curvature(0.79, 1.05) == doctest::Approx(1.0));
}

TEST_CASE("accelerationFor maps u_t to [-b_max, a_max] and clamps") {
  const AgentType car = carType();
  CHECK(accelerationFor(car, 1.0) == 2.5);
  CHECK(accelerationFor(car, 0.5) == 1.25);
  CHECK(accelerationFor(car, 0.0) == 0.0);
  CHECK(accelerationFor(car, -0.5) == -3.0);
  CHECK(accelerationFor(car, -1.0) == -6.0);
  CHECK(accelerationFor(car, 3.0) == 2.5);
  CHECK(accelerationFor(car, -7.0) == -6.0);
  CHECK(accelerationFor(car, std::numeric_limits<double>::quiet_NaN()) == 0.0);
}

TEST_CASE("throttleFor inverts accelerationFor and clamps") {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> speed(0.0, 14.0), time(0.05, 5.0);
  for (const AgentType& type : allTypes()) {
    for (int i = 0; i < 500; ++i) {
      const double v = speed(rng), target = speed(rng), T = time(rng);
      const double u = throttleFor(type, v, target, T);
      REQUIRE(u >= -1.0);
      REQUIRE(u <= 1.0);
      const double needed = (target - v) / T;
      if (needed <= type.a_max && needed >= -type.b_max) {
        CHECK(accelerationFor(type, u) * T == doctest::Approx(target - v).epsilon(1e-12));
      } else {
        CHECK(u == (needed > 0.0 ? 1.0 : -1.0));
      }
    }
    // And the other way round: u -> a -> u.
    for (double u = -1.0; u <= 1.0; u += 0.125) {
      const double a = accelerationFor(type, u);
      CHECK(throttleFor(type, 3.0, 3.0 + a * 0.7, 0.7) == doctest::Approx(u).epsilon(1e-12));
    }
  }
  const AgentType car = carType();
  CHECK(throttleFor(car, 2.0, 5.0, 0.0) == 1.0);
  CHECK(throttleFor(car, 5.0, 2.0, 0.0) == -1.0);
  CHECK(throttleFor(car, 5.0, 5.0, 0.0) == 0.0);
}

TEST_CASE("steerFor inverts the steering map and clamps") {
  for (const AgentType& type : allTypes()) {
    for (double u = -1.0; u <= 1.0; u += 0.0625) {
      CHECK(steerFor(type, u * type.phi_max) == doctest::Approx(u).epsilon(1e-14));
    }
    CHECK(steerFor(type, 2.0 * type.phi_max) == 1.0);
    CHECK(steerFor(type, -5.0) == -1.0);
  }
  // Round trip through stepAgent: with unlimited time the steering settles on the target.
  AgentType car = carType();
  AgentState s;
  Controls u;
  u.u_phi = steerFor(car, 0.3);
  for (int i = 0; i < 100; ++i) s = stepAgent(car, s, u, 0.1);
  CHECK(s.phi == doctest::Approx(0.3).epsilon(1e-12));
}

TEST_CASE("stepAgent arc length is exact for linear speed change, including stops") {
  const AgentType car = carType();
  AgentState s;
  s.v = 2.0;
  Controls u;
  u.u_t = 1.0;  // +2.5 m/s^2 for 1 s: 2 -> 4.5, distance 3.25
  AgentState out = stepAgent(car, s, u, 1.0);
  CHECK(out.v == doctest::Approx(4.5));
  CHECK(out.p.x == doctest::Approx(3.25).epsilon(1e-14));
  CHECK(out.p.y == 0.0);
  // Full brake from 3 m/s: stops after 0.5 s having covered 0.75 m, then stands for 0.5 s.
  s.v = 3.0;
  u.u_t = -1.0;
  out = stepAgent(car, s, u, 1.0);
  CHECK(out.v == 0.0);
  CHECK(out.p.x == doctest::Approx(0.75).epsilon(1e-14));
  // Reaching v_max mid-step: 13 -> 13.9 in 0.36 s, then constant.
  s.v = 13.0;
  u.u_t = 1.0;
  out = stepAgent(car, s, u, 1.0);
  CHECK(out.v == car.v_max);
  CHECK(out.p.x == doctest::Approx(0.36 * 13.45 + 0.64 * 13.9).epsilon(1e-13));
}

TEST_CASE("stepAgent agrees with a fine Euler of the same piecewise model") {
  constexpr int kSubsteps = 2000;
  std::mt19937_64 rng(4242);
  std::uniform_real_distribution<double> control(-1.0, 1.0), angle(-kPi, kPi);
  for (const AgentType& type : allTypes()) {
    for (const double dt : {1.0 / 30.0, 0.1}) {
      double worst = 0.0, worst_heading = 0.0;
      for (int run = 0; run < 10; ++run) {
        AgentState fast, fine;
        fast.theta = fine.theta = angle(rng);
        fast.v = fine.v = 0.5 * type.v_max * (1.0 + control(rng));
        const int steps = int(std::lround(10.0 / dt));  // 10 s of driving
        for (int k = 0; k < steps; ++k) {
          Controls u;
          u.u_t = control(rng);
          u.u_phi = control(rng);
          u.heading = fine.theta + 0.3 * control(rng);
          fast = stepAgent(type, fast, u, dt);
          fine = eulerStep(type, fine, u, dt, kSubsteps);
          REQUIRE(fast.v == doctest::Approx(fine.v).epsilon(1e-12));
          REQUIRE(fast.phi == doctest::Approx(fine.phi).epsilon(1e-12));
        }
        worst = std::max(worst, norm(fast.p - fine.p));
        worst_heading = std::max(worst_heading, angleDiff(fast.theta, fine.theta));
      }
      MESSAGE(type.name << " dt=" << dt << ": worst position gap " << worst
                        << " m, heading gap " << worst_heading << " rad after 10 s");
      // The gap is the mean-steering approximation (O(dt^3) per step from the speed-steering
      // covariance) plus the reference's own Euler error. Measured worst (docs/kinematics.md):
      // 2.8e-3 m / 1.8e-4 rad at dt = 1/30, 3.3e-2 m / 2.8e-3 rad at dt = 0.1 (bicycle).
      // Bounds have ~3x headroom.
      const bool frame_step = dt < 0.05;
      CHECK(worst < (frame_step ? 0.01 : 0.1));
      CHECK(worst_heading < (frame_step ? 6e-4 : 1e-2));
    }
  }
}

TEST_CASE("stepAgent never exceeds the type limits over 10,000 random control steps") {
  std::mt19937_64 rng(99);
  // Controls slightly outside [-1, 1] exercise the clamping too.
  std::uniform_real_distribution<double> control(-1.2, 1.2), angle(-kPi, kPi), step(0.005, 0.2),
      coin(0.0, 1.0);
  for (const AgentType& type : allTypes()) {
    CAPTURE(type.name);
    const bool car_like = type.motion == MotionModel::Car;
    const double max_curvature = std::tan(type.phi_max) / type.wheelbase;
    AgentState s;
    s.theta = angle(rng);
    for (int k = 0; k < 10000; ++k) {
      Controls u;
      // Mix full-scale bang-bang controls with random ones to hit the limits often.
      u.u_t = coin(rng) < 0.3 ? (coin(rng) < 0.5 ? -1.0 : 1.0) : control(rng);
      u.u_phi = coin(rng) < 0.3 ? (coin(rng) < 0.5 ? -1.0 : 1.0) : control(rng);
      u.heading = angle(rng);
      const double dt = step(rng);
      s.p = {0.0, 0.0};  // the model is translation-invariant; keeps chords free of rounding
      const AgentState out = stepAgent(type, s, u, dt);
      REQUIRE(isFinite(out.p));
      REQUIRE(std::isfinite(out.theta));
      CHECK(out.v >= 0.0);
      CHECK(out.v <= type.v_max);
      CHECK(std::abs(out.v - s.v) <= std::max(type.a_max, type.b_max) * dt + 1e-12);
      const double chord = norm(out.p - s.p);
      // The distance covered lies between the start and end speeds times dt.
      CHECK(chord <= std::max(s.v, out.v) * dt + 1e-12);
      if (car_like) {
        CHECK(std::abs(out.phi) <= type.phi_max);
        CHECK(std::abs(out.phi - s.phi) <= type.phi_rate_max * dt + 1e-12);
        // Arc length from the chord of a circular arc: s = chord * (dth/2) / sin(dth/2).
        const double dtheta = angleDiff(out.theta, s.theta);
        const double half = 0.5 * dtheta;
        const double arc = half > 0.0 ? chord * half / std::sin(half) : chord;
        CHECK(arc >= std::min(s.v, out.v) * dt - 1e-12);
        if (arc > 1e-5) CHECK(dtheta / arc <= max_curvature + 1e-9);
        if (arc <= 1e-5) CHECK(dtheta <= max_curvature * 1e-5 + 1e-12);
      } else {
        CHECK(out.phi == 0.0);
        CHECK(angleDiff(out.theta, u.heading) <= 1e-12);
        if (chord > 1e-6) {
          CHECK(angleDiff(angleOf(out.p - s.p), out.theta) <= 1e-9);
        }
      }
      s = out;
    }
  }
}

TEST_CASE("stepAgent pedestrians turn instantly and walk along the commanded heading") {
  const AgentType ped = pedestrianType();
  AgentState s;
  s.v = 1.0;
  s.theta = 0.0;
  Controls u;
  u.heading = kPi / 2.0 + kTwoPi;  // unwrapped command
  u.u_t = 0.5;                     // +1 m/s^2: 1 -> 1.5 over 0.5 s, distance 0.625
  const AgentState out = stepAgent(ped, s, u, 0.5);
  CHECK(out.theta == doctest::Approx(kPi / 2.0).epsilon(1e-14));
  CHECK(out.v == doctest::Approx(1.5));
  CHECK(out.p.x == doctest::Approx(0.0).epsilon(1e-14));
  CHECK(out.p.y == doctest::Approx(0.625).epsilon(1e-14));
  CHECK(out.phi == 0.0);
}

TEST_CASE("stepAgent guards dt <= 0 and non-finite inputs") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (const AgentType& type : allTypes()) {
    AgentState s;
    s.p = {3.0, -1.0};
    s.theta = 0.4;
    s.v = 2.0;
    s.phi = type.motion == MotionModel::Car ? 0.1 : 0.0;
    Controls u;
    u.u_t = 0.5;
    u.u_phi = 0.5;
    u.heading = 1.0;
    auto same = [&](const AgentState& o) {
      return o.p == s.p && o.theta == s.theta && o.v == s.v && o.phi == s.phi;
    };
    CHECK(same(stepAgent(type, s, u, 0.0)));
    CHECK(same(stepAgent(type, s, u, -0.1)));
    CHECK(same(stepAgent(type, s, u, nan)));
    CHECK(same(stepAgent(type, s, u, inf)));
    Controls bad = u;
    bad.u_t = nan;
    CHECK(same(stepAgent(type, s, bad, 0.1)));
    bad = u;
    if (type.motion == MotionModel::Car) bad.u_phi = inf; else bad.heading = nan;
    CHECK(same(stepAgent(type, s, bad, 0.1)));
    AgentState broken = s;
    broken.p.x = nan;
    const AgentState kept = stepAgent(type, broken, u, 0.1);
    CHECK(std::isnan(kept.p.x));  // returned unchanged, not "repaired" into garbage
    CHECK(kept.theta == s.theta);
    // A normal step does move.
    CHECK(!same(stepAgent(type, s, u, 0.1)));
  }
}

TEST_CASE("stepHolonomic follows the commanded velocity, capped at v_max") {
  const AgentType car = carType();
  AgentState s;
  s.theta = 1.0;
  s.phi = 0.3;
  HolonomicCommand c;
  c.velocity = {3.0, 4.0};
  AgentState out = stepHolonomic(car, s, c, 0.5);
  CHECK(out.v == doctest::Approx(5.0));
  CHECK(out.theta == doctest::Approx(std::atan2(4.0, 3.0)));
  CHECK(out.p.x == doctest::Approx(1.5));
  CHECK(out.p.y == doctest::Approx(2.0));
  CHECK(out.phi == 0.0);
  // Over the cap: speed limited, direction kept.
  c.velocity = {-30.0, 0.0};
  out = stepHolonomic(car, s, c, 1.0);
  CHECK(out.v == car.v_max);
  CHECK(out.p.x == doctest::Approx(-car.v_max));
  CHECK(out.p.y == doctest::Approx(0.0).epsilon(1e-12));
  CHECK(std::abs(wrapAngle(out.theta - kPi)) < 1e-12);
  // Zero command: stand still and keep the heading.
  c.velocity = {0.0, 0.0};
  out = stepHolonomic(car, s, c, 1.0);
  CHECK(out.v == 0.0);
  CHECK(out.theta == 1.0);
  CHECK(out.p == s.p);
  // Guards.
  c.velocity = {std::numeric_limits<double>::quiet_NaN(), 1.0};
  out = stepHolonomic(car, s, c, 1.0);
  CHECK(out.p == s.p);
  CHECK(out.theta == s.theta);
  c.velocity = {1.0, 1.0};
  out = stepHolonomic(car, s, c, 0.0);
  CHECK(out.p == s.p);
}

TEST_CASE("reverse gear: braking continues below zero down to -v_reverse, forward gear stops at 0") {
  AgentType car = carType();
  car.v_reverse = 2.0;
  AgentState s;
  s.v = 0.3;
  Controls brake;
  brake.u_t = -1.0;
  // Forward gear: b_max = 6 stops 0.3 m/s within the 0.1 s step and holds zero.
  AgentState f = stepAgent(car, s, brake, 0.1);
  CHECK(f.v == 0.0);
  f = stepAgent(car, f, brake, 0.1);
  CHECK(f.v == 0.0);
  CHECK(f.p.x == doctest::Approx(0.3 * 0.05 / 2.0).epsilon(1e-9));  // 0.3^2 / (2 * 6)
  // Reverse gear: through zero at b_max, then backwards, capped at -v_reverse.
  brake.reverse = true;
  AgentState r = stepAgent(car, s, brake, 0.1);
  CHECK(r.v == doctest::Approx(0.3 - 0.6));
  for (int k = 0; k < 20; ++k) r = stepAgent(car, r, brake, 0.1);
  CHECK(r.v == doctest::Approx(-2.0));
  CHECK(r.p.x < 0.0);  // it moved backwards along the heading
  // Throttle in reverse gear slows the backward motion towards 0 and no further.
  Controls gas;
  gas.u_t = 1.0;
  gas.reverse = true;
  for (int k = 0; k < 20; ++k) r = stepAgent(car, r, gas, 0.1);
  CHECK(r.v == 0.0);
  // A type without v_reverse never goes backwards, even in reverse gear.
  AgentState n = stepAgent(carType(), s, brake, 0.5);
  CHECK(n.v == 0.0);
}

TEST_CASE("reverse gear: steering while backing turns the heading the other way") {
  AgentType car = carType();
  car.v_reverse = 2.0;
  const AgentState s0 = integrateArc(AgentState{}, car.wheelbase, -1.0, 0.3, 1.0);
  CHECK(s0.theta < 0.0);  // backing with left steering swings the heading clockwise
  CHECK(s0.p.x < 0.0);
  // The exact arc keeps |R| to the turning centre for negative speed too.
  const double R = car.wheelbase / std::tan(0.3);
  const Vec2 centre{0.0, R};
  CHECK(norm(s0.p - centre) == doctest::Approx(R).epsilon(1e-12));
}
