// Shared by the AutoRVO tests: the methods registered and their parameters in the table, once.
#pragma once
#include "autorvo/autorvo.hpp"
#include "autorvo/registry.hpp"
#include "engine/core/params.hpp"

namespace arvo::test {

inline void ensureParams() {
  registerAll();
  if (ParamTable::instance().find("autorvo.a") == nullptr)
    ParamTable::instance().add(autorvoParamSpecs());
}

}  // namespace arvo::test
