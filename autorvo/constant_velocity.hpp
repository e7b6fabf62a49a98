// "cv": every agent keeps its current velocity (speed along its heading), no avoidance. The
// reference model of trajectory prediction: `autorvo evaluate --method autorvo,cv` separates
// what a method explains about the interactions from what smooth motion alone gives the
// Entropy metric (docs/validation.md).
#pragma once
#include <memory>

#include "engine/core/world.hpp"

namespace arvo {

std::unique_ptr<Method> makeConstantVelocity();

}  // namespace arvo
