#include "autorvo/registry.hpp"

#include <mutex>

#include "autorvo/direct.hpp"

namespace arvo {

void registerAll() {
  static std::once_flag once;
  std::call_once(once, [] {
    registerEngineParams();
    ParamTable& table = ParamTable::instance();
    MethodRegistry& methods = MethodRegistry::instance();
    table.add(directParamSpecs());
    methods.add({"direct", "pure pursuit to the goal, no avoidance (sanity baseline)", &makeDirect});
  });
}

std::unique_ptr<Method> makeMethod(const std::string& name) {
  registerAll();
  const MethodRegistry::Entry* e = MethodRegistry::instance().find(name);
  return e ? e->make() : nullptr;
}

}  // namespace arvo
