// A test method that counts its own control steps in AgentMemory::yielded (reads the agent's
// memory, returns it + 1), counts down in AgentMemory::best_route (+inf counts as 0), flips
// AgentMemory::turning_round and leaves every control at zero.
#pragma once

#include <cmath>
#include <string>

#include "engine/core/world.hpp"

namespace arvo::testing {

class CountsInMemory final : public Method {
 public:
  std::string name() const override { return "counts-in-memory"; }
  Decision decide(const Snapshot& snap, std::size_t i, Inspection*) const override {
    Decision d;
    const AgentMemory& m = (*snap.agents)[i].memory;
    d.memory.yielded = m.yielded + 1.0;
    d.memory.best_route = (std::isinf(m.best_route) ? 0.0 : m.best_route) - 1.0;
    d.memory.turning_round = !m.turning_round;
    return d;
  }
};

}  // namespace arvo::testing
