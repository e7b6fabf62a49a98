// Agent types as data (assets/types/*.json, overridable per scene). SI units inside.
#pragma once
#include <array>
#include <string>
#include <vector>

#include "engine/core/geometry.hpp"

namespace arvo {

/// How an agent moves: a simple car (rear-axle bicycle model) or a walker that turns instantly.
enum class MotionModel { Car, Pedestrian };

struct AgentType {
  std::string name;                 ///< unique type name, e.g. "car"
  MotionModel motion = MotionModel::Car;
  /// CTMAT in the body frame: x forward, y left; origin at the rear-axle midpoint for vehicles,
  /// at the middle of the shape for pedestrians.
  CtmatShape shape;
  double wheelbase = 2.7;           ///< L (m), > 0 for cars; reference point p_f = (L, 0)
  double width = 1.8;               ///< body width (m) used by the free-space test
  double body_x_min = -0.8;         ///< rear end of the body in the body frame (m)
  double body_x_max = 3.7;          ///< front end of the body in the body frame (m)
  double bounding_radius = 2.42;    ///< disk radius about the footprint centre, for ORCA (m)
  double v_max = 13.9;              ///< v_max3: type speed cap (m/s), > 0
  double a_max = 2.5;               ///< max acceleration (m/s^2), > 0
  double b_max = 6.0;               ///< max braking deceleration (m/s^2), > 0
  /// Max sideways (turning) acceleration of a walker (m/s^2), >= 0; 0 = a_max (turnAccel).
  /// With AutoRVO's ped_turn "accel" its heading changes by at most asin(a turn tau / v) per
  /// control step at speed v. Unused by cars (steering and friction bound their turns).
  double a_turn_max = 0.0;
  /// Max reverse speed (m/s), >= 0; 0 = cannot reverse (the paper's cars). Beyond the paper:
  /// lets a vehicle back out of a jam (docs/kinematics.md).
  double v_reverse = 0.0;
  double phi_max = 0.61;            ///< max steering angle (rad), (0, pi/2)
  double phi_rate_max = 0.6;        ///< max steering rate (rad/s), > 0
  int type_code = 4;                ///< C_type for the cost term f3 (pedestrian 1 .. car 4)
  std::array<float, 3> color{0.2f, 0.4f, 0.9f};  ///< RGB in [0, 1] for renderers

  /// A walker's largest sideways acceleration (m/s^2): a_turn_max, or a_max where it is 0.
  double turnAccel() const { return a_turn_max > 0.0 ? a_turn_max : a_max; }
  double length() const { return body_x_max - body_x_min; }
  /// Footprint centre in the body frame (positions in scenes and CSVs refer to it).
  Vec2 footprintCentre() const { return {0.5 * (body_x_min + body_x_max), 0.0}; }
  /// Reference point in the body frame: p_f for vehicles, the origin for pedestrians.
  Vec2 referencePoint() const {
    return motion == MotionModel::Car ? Vec2{wheelbase, 0.0} : Vec2{0.0, 0.0};
  }
};

}  // namespace arvo
