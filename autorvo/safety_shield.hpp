// AutoRVO's safety shield: passive safety that no parameter can switch off
// (docs/autorvo-method.md, "The safety guarantee").
//
// Every agent's backup is to brake now as hard as its type allows, holding its steering (walkers:
// their heading). The shield keeps the backups of every pair apart at every world step: an agent
// keeps the controls its method chose for the coming control interval only if braking after
// them stays clear of every other agent's backup, whatever that agent does (it either keeps a
// choice checked against this one, or brakes), and of the static obstacles. Otherwise it brakes.
// Braking is always admissible, so if the backups are apart at one control step they are apart
// at the next: the guarantee holds by induction from a start whose backups are apart.
#pragma once
#include <cstdint>
#include <vector>

#include "engine/core/geometry.hpp"
#include "engine/core/world.hpp"

namespace arvo::autorvo {

/// m: separation the shield keeps between any two backups (and from obstacles); headroom for
/// rounding only, the method's own margins are far larger.
inline constexpr double kShieldClearance = 1e-3;
/// A backup longer than this many world steps is cut there and treated as at rest (a type
/// braking so weakly it needs longer; the guarantee then assumes it stops by the last step).
inline constexpr int kShieldMaxSteps = 20000;

/// Controls that bring the agent to rest as fast as its type allows: full brake forward, the
/// reverse gear's full throttle backward; steering (vehicles) or heading (walkers) held.
Controls brakingControls(const AgentType& type, const AgentState& s);

struct ShieldStats {
  int overridden = 0;      ///< decisions replaced by braking in this control step
  /// Agents found outside the guarantee: a backup from now that already meets another's or an
  /// obstacle. Looked for only where a choice came within the clearance, so with braking
  /// decisions (agentsOutsideGuarantee) it counts every such agent.
  int outside = 0;
  std::int64_t pairs = 0;  ///< agent pairs whose backups could meet (broad phase)
};

/// Applies the shield to one control step's decisions (indexed like snap.agents). type_shapes
/// are the agent types' body-frame shapes, obstacle_edges the obstacles' prepared edges in the
/// world frame (same order as snap.obstacles). Holonomic decisions are left as they are and
/// their agents take no part. Deterministic: the outcome depends only on the arguments (agents
/// are visited in index order, which is id order).
ShieldStats shieldDecisions(const Snapshot& snap, const std::vector<PreparedShape>& type_shapes,
                            const std::vector<PreparedShape>& obstacle_edges,
                            std::vector<Decision>& decisions);

/// The same, preparing the shapes from the snapshot first (one-off callers: tests, tools).
ShieldStats shieldDecisions(const Snapshot& snap, std::vector<Decision>& decisions);

/// Agents whose braking from now meets another agent's braking or an obstacle: the state is
/// outside the guarantee (a scene that starts so is inside an inevitable collision for them).
int agentsOutsideGuarantee(const Snapshot& snap);

}  // namespace arvo::autorvo
