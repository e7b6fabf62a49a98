#include "autorvo/constant_velocity.hpp"

#include <algorithm>

namespace arvo {
namespace {

class ConstantVelocityMethod final : public Method {
 public:
  std::string name() const override { return "cv"; }

  Decision decide(const Snapshot& snap, std::size_t i, Inspection*) const override {
    const Agent& a = (*snap.agents)[i];
    Decision d;
    d.holonomic = true;
    // Forward speed only: a backward velocity would turn the agent round (stepHolonomic points
    // the heading along the command).
    d.command.velocity = std::max(0.0, a.state.v) * unitFromAngle(a.state.theta);
    d.behaviour = Behaviour::Ahead;
    return d;
  }
};

}  // namespace

std::unique_ptr<Method> makeConstantVelocity() { return std::make_unique<ConstantVelocityMethod>(); }

}  // namespace arvo
