// AutoRVO, end of step 5, beyond the paper: backing out of a jam and head-on standoffs
// (docs/autorvo-method.md, "Backing out of a jam").
//
// [choice, beyond the paper] Backing out: the paper's cars never reverse, so a vehicle that
// stopped with its nose against a body (no reachable arc has reverse_trigger of free road) stays
// there for good. It reverses instead, steering against the goal side so the nose swings towards
// the goal, until some reachable arc has reverse_resume of free road.
//
// Head-on standoffs (two vehicles nose to nose) were a rule of their own here (reverse_yield,
// yield_range, yield_patience) until 2026-12-24 and backing away from a parked body
// (reverse_static) until 2026-12-25; the liveness mechanism resolves those jams now
// (autorvo/liveness.hpp; the ablation in docs/autorvo-method.md).
#include <algorithm>
#include <cmath>

#include "autorvo/autorvo_steps.hpp"
#include "engine/core/kinematics.hpp"

namespace arvo::autorvo {

BackingOut backOut(Decider& d, Preferred& pref) {
  const AutoRvoParams& p = d.p;
  BackingOut out;
  const bool vehicle_reverses = !d.ped && p.reverse && d.T.v_reverse > 0.0 && !d.at_goal;
  const bool stopped_or_backing = d.s0.v < 0.05;
  if (vehicle_reverses && !pref.waited && stopped_or_backing) out.reversing = boxedIn(d);
  if (out.reversing) {
    pref.reversing = true;
    pref.v = -p.reverse_speed_factor * d.T.v_reverse;
    pref.phi = -std::clamp(pref.goal_rel, -d.T.phi_max, d.T.phi_max);
    reverseUnwind(d, pref);
  }
  return out;
}

bool boxedIn(Decider& d) {
  const bool stopped = std::abs(d.s0.v) < 0.05;
  const Window sw = steeringWindow(d.T, d.s0.phi, d.tau);
  double room = 0.0;
  for (int k = 0; k < 5; ++k) room = std::max(room, arcFreeDistance(d, gridValue(sw, k, 5)));
  return room < (stopped ? d.p.reverse_trigger : d.p.reverse_resume);
}

// [choice, beyond the paper] Backing out at full lock into a walker or a wall behind, with the
// nose against a body, left every sample speed-limited to 0: a car stood 88 s at the
// bottleneck's wall end. Standing, the wheels may turn anywhere, so phi° becomes the steering
// nearest the goal's lock whose backward arc has room (else the roomiest); backing, the same
// keeps it off the lock that has none.
void reverseUnwind(Decider& d, Preferred& pref) {
  const AutoRvoParams& p = d.p;
  const AgentType& T = d.T;
  const double need = p.reverse_stop_margin + 0.2;
  if (!p.reverse_unwind || !(arcFreeDistance(d, pref.phi, -1.0) < need)) return;
  const int n_probe = std::max(2, p.grid_phi);
  double best_gap = kInf, best_room = arcFreeDistance(d, pref.phi, -1.0), roomiest = pref.phi;
  double nearest = kNaN;
  for (int j = 0; j < n_probe; ++j) {
    const double phi = -T.phi_max + 2.0 * T.phi_max * j / (n_probe - 1);
    const double room = arcFreeDistance(d, phi, -1.0);
    if (room >= need && std::abs(phi - pref.phi) < best_gap) {
      best_gap = std::abs(phi - pref.phi);
      nearest = phi;
    }
    if (room > best_room) {
      best_room = room;
      roomiest = phi;
    }
  }
  pref.phi = std::isnan(nearest) ? roomiest : nearest;
}

}  // namespace arvo::autorvo
