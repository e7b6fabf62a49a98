#include "autorvo/registry.hpp"

#include <mutex>

namespace arvo {

void registerAll() {
  static std::once_flag once;
  std::call_once(once, [] { registerEngineParams(); });
}

std::unique_ptr<Method> makeMethod(const std::string& name) {
  registerAll();
  const MethodRegistry::Entry* e = MethodRegistry::instance().find(name);
  return e ? e->make() : nullptr;
}

}  // namespace arvo
