#include "autorvo/registry.hpp"

#include <mutex>

#include "autorvo/autorvo.hpp"
#include "autorvo/cnd.hpp"
#include "autorvo/constant_velocity.hpp"
#include "autorvo/direct.hpp"
#include "autorvo/orca.hpp"

namespace arvo {

void registerAll() {
  static std::once_flag once;
  std::call_once(once, [] {
    registerEngineParams();
    ParamTable& table = ParamTable::instance();
    MethodRegistry& methods = MethodRegistry::instance();
    table.add(directParamSpecs());
    table.add(autorvoParamSpecs());
    table.add(cndParamSpecs());
    table.add(orcaParamSpecs());
    methods.add({"autorvo", "AutoRVO: CTMAT shapes, car-like dynamics, sampled (v, phi), cost a-e", &makeAutoRvo});
    methods.add({"cnd", "CND: CTMAT shapes and Minkowski-sum checks, no dynamics (holonomic)", &makeCnd});
    methods.add({"orca", "ORCA with bounding disks (holonomic, heading = velocity)", &makeOrca});
    methods.add({"direct", "pure pursuit to the goal, no avoidance (sanity baseline)", &makeDirect});
    methods.add({"cv", "constant velocity: every agent keeps its speed and heading, no avoidance "
                       "(reference model for the Entropy metric)", &makeConstantVelocity});
  });
}

std::unique_ptr<Method> makeMethod(const std::string& name) {
  registerAll();
  const MethodRegistry::Entry* e = MethodRegistry::instance().find(name);
  return e ? e->make() : nullptr;
}

}  // namespace arvo
