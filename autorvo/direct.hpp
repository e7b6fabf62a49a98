// "direct": pure pursuit to the goal at the preferred speed, no avoidance. A baseline that must
// collide in head-on scenes (it proves the contact check sees collisions).
#pragma once
#include <memory>
#include <vector>

#include "engine/core/params.hpp"
#include "engine/core/world.hpp"

namespace arvo {

std::vector<ParamSpec> directParamSpecs();
std::unique_ptr<Method> makeDirect();

/// Pure-pursuit steering angle (rad) that points a car with wheelbase L from heading theta at
/// rear axle p towards target; lookahead = max(min_lookahead, gain * v). Clamped to +-phi_max.
double purePursuitSteer(Vec2 rear_axle, double theta, Vec2 target, double wheelbase, double v,
                        double lookahead_gain, double min_lookahead, double phi_max);

/// Speed (m/s) that lets an agent braking at `decel` stop within `distance`.
double arrivalSpeed(double distance, double decel);

}  // namespace arvo
