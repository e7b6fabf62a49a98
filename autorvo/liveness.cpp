#include "autorvo/liveness.hpp"

#include <cmath>

namespace arvo::autorvo::liveness {

Clock advanceClock(const AgentMemory& m, double route, double tau, bool at_goal) {
  Clock c{m.best_route, m.since_progress + tau};
  if (at_goal || !std::isfinite(route)) return {route, 0.0};
  if (!(route <= m.best_route - kProgressStep) && std::isfinite(m.best_route)) {
    // No new progress; a route that grew (the agent made way) keeps the old best.
    return c;
  }
  return {route, 0.0};
}

bool isStuck(const AgentMemory& m, double stuck_time) { return m.since_progress >= stuck_time; }

bool outranks(const AgentMemory& ma, AgentId a_id, bool a_parked, const AgentMemory& mb,
              AgentId b_id, bool b_parked, double yield_limit) {
  if (a_parked != b_parked) return b_parked;
  const bool a_paid = ma.yielded >= yield_limit, b_paid = mb.yielded >= yield_limit;
  if (a_paid != b_paid) return a_paid;
  return a_id < b_id;
}

}  // namespace arvo::autorvo::liveness
