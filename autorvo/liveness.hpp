// AutoRVO's liveness mechanism (beyond the paper; docs/autorvo-method.md, "Liveness").
//
// The paper's agents only ever wait or detour, so two cars nose to nose in a street, or a knot of
// cars in a square, each waiting for the others, stand for good (or creep forward and back in
// turns). One general rule replaces scene-specific ones:
//
//  * progress clock: an agent whose route to its goal has not shrunk by kProgressStep for
//    stuck_time is stuck;
//  * wait-for relation: a stuck agent publishes the agent in its way (AgentMemory::waits_for);
//  * priority with bounded yielding: of a stuck (or parked) agent and a stuck agent waiting for
//    it, the lower-ranked makes way (backs off or steps aside, off the other's line) until the
//    other has passed; an agent that has made way for yield_limit in all outranks those that have
//    not, so no agent yields for ever;
//  * boxed in: an agent asked to make way with no room in any direction says so, and the one
//    waiting for it makes way instead.
//
// Everything is read from the snapshot (the others' memory of the last control step), so the
// rule is deterministic and independent of agent order and thread count.
#pragma once
#include "engine/core/world.hpp"

namespace arvo::autorvo::liveness {

/// m: route progress that resets the progress clock.
inline constexpr double kProgressStep = 0.5;
/// m: an agent with less free road than this in every direction cannot make way (boxed in).
inline constexpr double kMinWayRoom = 0.3;

/// The progress clock after one control step of tau seconds at `route` metres from the goal
/// along its route (at_goal: the clock is reset).
struct Clock {
  double best_route = 0.0;
  double since_progress = 0.0;
};
Clock advanceClock(const AgentMemory& m, double route, double tau, bool at_goal);

/// Stuck: no route progress for stuck_time (agents at their goal are never stuck).
bool isStuck(const AgentMemory& m, double stuck_time);

/// True when agent a (memory ma, id a_id) has right of way over agent b. An agent that has made
/// way for yield_limit in all outranks one that has not; otherwise the lower id ranks higher.
/// Agents parked at their goal rank below every agent still travelling.
bool outranks(const AgentMemory& ma, AgentId a_id, bool a_parked, const AgentMemory& mb,
              AgentId b_id, bool b_parked, double yield_limit);

}  // namespace arvo::autorvo::liveness
