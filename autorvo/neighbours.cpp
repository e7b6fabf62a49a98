#include "autorvo/neighbours.hpp"

#include <algorithm>

namespace arvo {

namespace {

// Bounding circle of agent j as the spatial index sees it (falls back to the placed shape).
Circle boundOf(const Snapshot& snap, std::size_t j) {
  if (snap.index != nullptr && j < snap.index->items().size()) return snap.index->items()[j];
  if (snap.shapes != nullptr && j < snap.shapes->size()) return (*snap.shapes)[j].bound;
  return Circle{};
}

}  // namespace

void findNeighbours(const Snapshot& snap, std::size_t i, double agent_range, int k_max,
                    double obstacle_range, std::vector<Neighbour>& out) {
  out.clear();
  if (snap.agents == nullptr || i >= snap.agents->size()) return;
  const std::vector<Agent>& agents = *snap.agents;
  const Circle self = boundOf(snap, i);

  if (k_max != 0 && agent_range >= 0.0) {
    // Per-thread candidate buffer: decide() runs concurrently, and this keeps the hot path free
    // of allocation once warm.
    thread_local std::vector<int> candidates;
    candidates.clear();
    const bool use_index = snap.index != nullptr && snap.index->items().size() == agents.size();
    if (use_index) {
      // The index reports circles within `radius` of the centre, i.e. gap <= agent_range.
      snap.index->query(self.c, agent_range + self.r, candidates);
    } else {
      for (std::size_t j = 0; j < agents.size(); ++j) candidates.push_back(static_cast<int>(j));
    }
    for (int j : candidates) {
      if (j < 0 || static_cast<std::size_t>(j) == i ||
          static_cast<std::size_t>(j) >= agents.size())
        continue;
      const Circle other = boundOf(snap, static_cast<std::size_t>(j));
      const double gap = norm(other.c - self.c) - self.r - other.r;
      if (gap > agent_range) continue;
      out.push_back({Neighbour::Kind::Agent, j, gap});
    }
    const auto nearer = [&agents](const Neighbour& a, const Neighbour& b) {
      if (a.gap != b.gap) return a.gap < b.gap;
      return agents[a.index].id < agents[b.index].id;
    };
    if (k_max > 0 && out.size() > static_cast<std::size_t>(k_max)) {
      std::nth_element(out.begin(), out.begin() + (k_max - 1), out.end(), nearer);
      out.resize(static_cast<std::size_t>(k_max));
    }
    std::sort(out.begin(), out.end(), nearer);
  }

  if (snap.obstacles != nullptr && obstacle_range >= 0.0) {
    const std::vector<Polygon>& polys = *snap.obstacles;
    for (std::size_t k = 0; k < polys.size(); ++k) {
      if (polys[k].vertices.empty()) continue;
      const double gap = polygonSignedDistance(polys[k], self.c) - self.r;
      if (gap <= obstacle_range) out.push_back({Neighbour::Kind::Obstacle, static_cast<int>(k), gap});
    }
  }
}

std::size_t countAgentNeighbours(const std::vector<Neighbour>& found) {
  std::size_t n = 0;
  while (n < found.size() && found[n].kind == Neighbour::Kind::Agent) ++n;
  return n;
}

}  // namespace arvo
