// Neighbour search shared by the navigation methods: the K nearest agents by bounding-circle gap
// plus the obstacle polygons within range. Deterministic (ties broken by id / index).
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/core/world.hpp"

namespace arvo {

/// One neighbour of an agent: another agent or a static obstacle polygon.
struct Neighbour {
  enum class Kind : std::uint8_t { Agent, Obstacle };
  Kind kind = Kind::Agent;
  /// Index into snap.agents (Kind::Agent) or snap.obstacles (Kind::Obstacle).
  int index = -1;
  /// Gap (m) from the agent's bounding circle: for agents between the two bounding circles,
  /// for obstacles to the polygon boundary (polygonSignedDistance of the centre minus the
  /// radius). Negative when the bounding circle overlaps the other agent's / the polygon.
  double gap = 0.0;
};

/// Finds the neighbours of agent i and writes them to `out` (cleared first):
///  * first the agents j != i whose bounding-circle gap is <= agent_range, nearest first, ties
///    by ascending agent id, at most k_max of them (k_max < 0: no limit, k_max == 0: none);
///  * then every obstacle polygon whose gap is <= obstacle_range, in ascending polygon index.
/// Bounding circles are snap.index->items() (the world's index over footprint bounding
/// circles); without an index, snap.shapes' bounds are scanned linearly. Pure function of the
/// snapshot; no allocation once `out` and the calling thread's scratch buffer are warm.
void findNeighbours(const Snapshot& snap, std::size_t i, double agent_range, int k_max,
                    double obstacle_range, std::vector<Neighbour>& out);

/// Same with one range (m) for agents and obstacles.
inline void findNeighbours(const Snapshot& snap, std::size_t i, double range, int k_max,
                           std::vector<Neighbour>& out) {
  findNeighbours(snap, i, range, k_max, range, out);
}

/// Number of leading agent entries in a findNeighbours() result (agents come first).
std::size_t countAgentNeighbours(const std::vector<Neighbour>& found);

}  // namespace arvo
