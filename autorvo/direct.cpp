#include "autorvo/direct.hpp"

#include <algorithm>
#include <cmath>

namespace arvo {

double purePursuitSteer(Vec2 rear_axle, double theta, Vec2 target, double wheelbase, double v,
                        double lookahead_gain, double min_lookahead, double phi_max) {
  const Vec2 to = target - rear_axle;
  if (normSq(to) < 1e-18) return 0.0;
  const double alpha = wrapAngle(angleOf(to) - theta);
  const double lookahead = std::max(min_lookahead, lookahead_gain * v);
  // A target behind the car asks for full lock towards its side.
  const double phi = std::atan2(2.0 * wheelbase * std::sin(alpha), lookahead);
  return std::clamp(phi, -phi_max, phi_max);
}

double arrivalSpeed(double distance, double decel) {
  return std::sqrt(2.0 * std::max(0.0, decel) * std::max(0.0, distance));
}

namespace {

// "direct.*", declared once with the field each fills (defaults: the initialisers).
struct DirectParams {
  double speed_factor = 0.5;    ///< preferred speed / v_max when the agent sets none
  double lookahead_gain = 1.0;  ///< s, pure-pursuit lookahead per unit speed
  double arrival_decel = 0.5;   ///< fraction of b_max used to stop at the goal
};

const ParamFields<DirectParams>& directFields() {
  using P = DirectParams;
  static const ParamFields<DirectParams> fields = ParamFields<DirectParams>()
      .real("direct.speed_factor", &P::speed_factor, 0.0, 1.0, "1",
            "preferred speed as a fraction of the type's v_max (when the agent sets none)")
      .real("direct.lookahead_gain", &P::lookahead_gain, 0.0, 10.0, "s",
            "pure-pursuit lookahead per unit speed")
      .real("direct.arrival_decel", &P::arrival_decel, 0.01, 1.0, "1",
            "deceleration used to arrive at the goal, as a fraction of b_max");
  return fields;
}

}  // namespace

std::vector<ParamSpec> directParamSpecs() { return directFields().specs(); }

namespace {

class DirectMethod final : public Method {
 public:
  std::string name() const override { return "direct"; }

  void prepare(const Snapshot& snap) override {
    params_ = directFields().read(snap.params);
  }

  Decision decide(const Snapshot& snap, std::size_t i, Inspection*) const override {
    const Agent& a = (*snap.agents)[i];
    const AgentType& type = snap.typeOf(a);
    const Vec2 centre = footprintCentreOf(type, a.state);
    const double dist = norm(a.goal - centre);
    const double v_pref = a.preferred_speed > 0.0 ? std::min(a.preferred_speed, type.v_max)
                                                  : params_.speed_factor * type.v_max;
    double v_target = std::min(v_pref, arrivalSpeed(dist - 0.5 * a.goal_tolerance,
                                                    params_.arrival_decel * type.b_max));
    Decision d;
    d.behaviour = Behaviour::Ahead;
    if (type.motion == MotionModel::Pedestrian) {
      d.controls.heading = dist > 1e-9 ? angleOf(a.goal - centre) : a.state.theta;
    } else {
      const double min_lookahead = std::max(1.5, 2.0 * type.wheelbase);
      const double phi = purePursuitSteer(a.state.p, a.state.theta, a.goal, type.wheelbase,
                                          a.state.v, params_.lookahead_gain, min_lookahead,
                                          type.phi_max);
      d.controls.u_phi = steerFor(type, phi);
      // Slow down in tight turns so the turn stays within the centripetal bound.
      const double radius = turningRadius(phi, type.wheelbase);
      if (std::isfinite(radius)) v_target = std::min(v_target, std::sqrt(0.7 * 9.81 * radius));
    }
    d.controls.u_t = throttleFor(type, a.state.v, v_target, snap.control_interval);
    return d;
  }

 private:
  DirectParams params_;
};

}  // namespace

std::unique_ptr<Method> makeDirect() { return std::make_unique<DirectMethod>(); }

}  // namespace arvo
