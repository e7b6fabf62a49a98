// Registers the built-in navigation methods and their parameters.
#pragma once
#include <memory>
#include <string>

#include "engine/core/world.hpp"

namespace arvo {

/// Registers every built-in method (direct, autorvo, cnd, orca) and every parameter table entry
/// (engine + methods). Idempotent.
void registerAll();

/// Creates a registered method by name; nullptr if unknown.
std::unique_ptr<Method> makeMethod(const std::string& name);

}  // namespace arvo
