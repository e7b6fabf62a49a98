#include <doctest/doctest.h>

#include <cmath>
#include <limits>

#include "autorvo/speed_bounds.hpp"

using namespace arvo;

namespace {
constexpr double kG = 9.81;
constexpr double kMu = 0.7;
constexpr double kT = 1.5;

AgentType car() {
  AgentType t;  // the header defaults are the spec's car: a 2.5, b 6.0, phi_max 0.61, rate 0.6
  t.v_max = 13.9;
  return t;
}
}  // namespace

TEST_CASE("v_max1 = sqrt(g mu r) matches the spec 4.1 table") {
  const double r[] = {2, 5, 10, 20};
  const double expected[] = {3.71, 5.86, 8.29, 11.72};
  for (int k = 0; k < 4; ++k) {
    CAPTURE(r[k]);
    CHECK(std::abs(centripetalSpeedLimit(r[k], kG, kMu) - expected[k]) < 0.01);
  }
  // Car at phi = 35 deg (r = L / tan phi = 3.86 m) and bicycle at 45 deg (r = 1.05 m).
  CHECK(std::abs(centripetalSpeedLimit(2.7 / std::tan(35.0 * kPi / 180.0), kG, kMu) - 5.15) < 0.01);
  CHECK(std::abs(centripetalSpeedLimit(1.05 / std::tan(45.0 * kPi / 180.0), kG, kMu) - 2.69) < 0.01);
  CHECK(std::isinf(centripetalSpeedLimit(std::numeric_limits<double>::infinity(), kG, kMu)));
  CHECK(centripetalSpeedLimit(0.0, kG, kMu) == 0.0);
}

TEST_CASE("v_max2 solves l = v t + v^2/(2 g mu) and matches the spec 4.1 table") {
  const double l[] = {0.5, 1, 2, 5, 10, 20};
  const double expected[] = {0.33, 0.65, 1.26, 2.92, 5.30, 9.21};
  for (int k = 0; k < 6; ++k) {
    CAPTURE(l[k]);
    const double v = brakingSpeedLimit(l[k], kT, kG, kMu);
    CHECK(std::abs(v - expected[k]) < 0.01);
    // It is the inverse of the stopping distance.
    CHECK(stoppingDistance(v, kT, kG, kMu) == doctest::Approx(l[k]).epsilon(1e-12));
  }
  CHECK(brakingSpeedLimit(0.0, kT, kG, kMu) == 0.0);
  CHECK(brakingSpeedLimit(-1.0, kT, kG, kMu) == 0.0);
  // Without reaction time it is the pure braking limit sqrt(2 g mu l).
  CHECK(brakingSpeedLimit(7.0, 0.0, kG, kMu) == doctest::Approx(std::sqrt(2 * kG * kMu * 7.0)));
}

TEST_CASE("speed window T at its limits: standing still and at v_max3") {
  const AgentType t = car();
  const double tau = 0.1;
  Window w = speedWindow(t, 0.0, tau);
  CHECK(w.lo == 0.0);
  CHECK(w.hi == doctest::Approx(0.25));
  w = speedWindow(t, t.v_max, tau);
  CHECK(w.lo == doctest::Approx(13.3));
  CHECK(w.hi == t.v_max);
  w = speedWindow(t, 5.0, tau);
  CHECK(w.lo == doctest::Approx(4.4));
  CHECK(w.hi == doctest::Approx(5.25));
  w = speedWindow(t, 0.3, tau);  // braking cannot go below 0
  CHECK(w.lo == 0.0);
  CHECK(w.hi == doctest::Approx(0.55));
}

TEST_CASE("steering window S at its limits: +-phi_max") {
  const AgentType t = car();
  const double tau = 0.1;
  Window w = steeringWindow(t, t.phi_max, tau);
  CHECK(w.hi == t.phi_max);
  CHECK(w.lo == doctest::Approx(t.phi_max - 0.06));
  w = steeringWindow(t, -t.phi_max, tau);
  CHECK(w.lo == -t.phi_max);
  CHECK(w.hi == doctest::Approx(-t.phi_max + 0.06));
  w = steeringWindow(t, 0.0, tau);
  CHECK(w.lo == doctest::Approx(-0.06));
  CHECK(w.hi == doctest::Approx(0.06));
}

TEST_CASE("grid values include both endpoints exactly") {
  const Window w{0.2, 1.1};
  CHECK(gridValue(w, 0, 10) == 0.2);
  CHECK(gridValue(w, 9, 10) == 1.1);
  CHECK(gridValue(w, 3, 10) == doctest::Approx(0.5));
  CHECK(gridValue(w, 0, 1) == 0.2);
}
