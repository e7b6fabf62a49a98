// A test method that counts its own control steps in AgentMemory::held (reads the agent's
// memory, returns it + 1) and leaves every control at zero.
#pragma once

#include <string>

#include "engine/world.hpp"

namespace arvo::testing {

class CountsInMemory final : public Method {
 public:
  std::string name() const override { return "counts-in-memory"; }
  Decision decide(const Snapshot& snap, std::size_t i, Inspection*) const override {
    Decision d;
    d.memory.held = (*snap.agents)[i].memory.held + 1.0;
    return d;
  }
};

}  // namespace arvo::testing
