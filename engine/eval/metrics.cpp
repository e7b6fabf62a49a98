#include "engine/eval/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace arvo {
namespace {

/// Chords shorter than this (m) are too short for a meaningful curvature ratio.
constexpr double kMinChord = 1e-6;

}  // namespace

MetricsRecorder::MetricsRecorder(const ParamSet& params)
    : limits_(MetricsParams::from(params)) {}

void MetricsRecorder::begin(const World& world) {
  tracks_.clear();
  collision_pairs_.clear();
  obstacle_collisions_.clear();
  by_kind_ = {};
  violating_agent_steps_ = 0;
  steps_ = 0;
  start_time_ = world.time();
  sim_time_ = 0.0;
  max_penetration_ = 0.0;
  max_obstacle_penetration_ = 0.0;
  min_separation_ = std::numeric_limits<double>::infinity();
  speed_sum_ = 0.0;
  speed_samples_ = 0;
  update_us_sum_ = 0.0;
  control_steps_ = 0;
  decisions_ = 0;
  observe(world, false);
}

bool MetricsRecorder::checkKinematics(const AgentType& type, const Track& track,
                                      const AgentState& now, double dt) {
  const double tol = limits_.kinematic_tolerance;
  // Relative slack, absolute for limits below 1 so that zero-ish caps keep a floor.
  auto exceeds = [tol](double value, double cap) {
    return value > cap + tol * std::max(1.0, std::fabs(cap));
  };
  const bool car = type.motion == MotionModel::Car;
  bool any = false;
  auto count = [&any](bool broke, std::int64_t& counter) {
    if (broke) {
      ++counter;
      any = true;
    }
  };
  const double v_back = car ? type.v_reverse : 0.0;
  count(exceeds(now.v, type.v_max) || exceeds(-now.v, v_back), by_kind_.speed);
  if (car) count(exceeds(std::fabs(now.phi), type.phi_max), by_kind_.steer);
  if (!track.has_prev || !(dt > 0.0)) return any;

  const AgentState& prev = track.prev;
  const double dv = now.v - prev.v;
  count(exceeds(dv / dt, type.a_max), by_kind_.accel);
  count(exceeds(-dv / dt, type.b_max), by_kind_.brake);
  if (!car) return any;

  count(exceeds(std::fabs(now.phi - prev.phi) / dt, type.phi_rate_max), by_kind_.steer_rate);
  const double kappa_max = std::tan(type.phi_max) / type.wheelbase;
  const double chord = norm(now.p - prev.p);
  const double turn = std::fabs(wrapAngle(now.theta - prev.theta));
  bool bent;
  if (chord >= kMinChord) {
    // An arc of curvature k turning by dtheta has chord 2 sin(dtheta/2) / k.
    bent = exceeds(2.0 * std::sin(0.5 * turn) / chord, kappa_max);
  } else {
    // (Almost) no motion: any turn beyond what a max-curvature arc of kMinChord allows.
    bent = turn > kappa_max * kMinChord + tol;
  }
  count(bent, by_kind_.curvature);
  return any;
}

bool MetricsRecorder::goalCovered(const World& world, std::size_t i) {
  const Agent& a = world.agents()[i];
  const double half_width = 0.5 * world.types()[a.type_index].width;
  const std::vector<PlacedShape>& shapes = world.shapes();
  for (std::size_t k = 0; k < shapes.size(); ++k) {
    if (k == i) continue;
    const PlacedShape& other = shapes[k];
    if (norm(other.bound.c - a.goal) - other.bound.r >= half_width) continue;
    for (const Tuple& t : other.tuples)
      if (signedDistanceToTuple(t, a.goal) < half_width) return true;
  }
  return false;
}

void MetricsRecorder::observe(const World& world, bool advance) {
  const double dt = world.config().dt;
  for (std::size_t i = 0; i < world.agents().size(); ++i) {
    const Agent& a = world.agents()[i];
    const AgentType& type = world.types()[a.type_index];
    Track& track = tracks_[a.id];
    if (advance) {
      if (checkKinematics(type, track, a.state, dt)) ++violating_agent_steps_;
      speed_sum_ += std::fabs(a.state.v);
      ++speed_samples_;
    }
    const double goal_dist = norm(footprintCentreOf(type, a.state) - a.goal);
    track.at_goal = goal_dist <= a.goal_tolerance;
    if (track.type.empty()) track.type = type.name;
    if ((a.reached_goal || track.at_goal) && !track.reached) {
      track.reached = true;
      track.arrival_t = world.time() - start_time_;
    }
    if (advance) {
      if (std::fabs(a.state.v) < kStillSpeed && !track.reached) {
        // Counting whole steps keeps "more than T seconds" free of accumulated rounding.
        ++track.still_steps_any;
        if (static_cast<double>(track.still_steps_any) * dt > limits_.gridlock_time + 1e-9)
          track.stood_still = true;
        // A body on the goal: no way to it is open, so the wait is not counted (nor reset).
        if (!goalCovered(world, i)) {
          ++track.still_steps;
          if (static_cast<double>(track.still_steps) * dt > limits_.gridlock_time + 1e-9)
            track.gridlocked = true;
        }
      } else {
        track.still_steps = 0;
        track.still_steps_any = 0;
      }
      // Progress clock: reset whenever the agent gets stall_progress closer than its best.
      if (!track.has_best || goal_dist < track.best_goal_dist - limits_.stall_progress) {
        track.best_goal_dist = goal_dist;
        track.has_best = true;
        track.steps_without_progress = 0;
      } else if (!track.reached) {
        ++track.steps_without_progress;
        if (static_cast<double>(track.steps_without_progress) * dt > limits_.stall_time + 1e-9)
          track.stalled = true;
      }
    }
    track.prev = a.state;
    track.has_prev = true;
  }
}

void MetricsRecorder::afterStep(const World& now, const ContactReport& report) {
  ++steps_;
  sim_time_ = now.time() - start_time_;
  // World::step() decides when the step count before it was a multiple of the control period.
  const WorldConfig& cfg = now.config();
  const auto per_control = static_cast<std::uint64_t>(
      std::max(1L, std::lround(cfg.control_interval / cfg.dt)));
  if (now.stepCount() > 0 && (now.stepCount() - 1) % per_control == 0 && !now.agents().empty()) {
    update_us_sum_ += now.lastMeanDecisionMicros();
    ++control_steps_;
    decisions_ += static_cast<std::int64_t>(now.agents().size());
  }

  observe(now, true);

  const std::vector<Agent>& agents = now.agents();
  auto idAt = [&agents](int index, std::int64_t fallback) {
    return index >= 0 && static_cast<std::size_t>(index) < agents.size() ? agents[index].id
                                                                          : fallback;
  };
  for (const PairContact& c : report.agent_pairs) {
    max_penetration_ = std::max(max_penetration_, c.depth);
    if (c.depth > limits_.collision_depth) {
      AgentId a = idAt(c.a, c.id_a), b = idAt(c.b, c.id_b);
      if (b < a) std::swap(a, b);
      const auto it = collision_pairs_.try_emplace({a, b}, ContactEvent{sim_time_, 0.0}).first;
      it->second.max_depth = std::max(it->second.max_depth, c.depth);
    }
  }
  for (const ObstacleContact& c : report.obstacle_hits) {
    max_obstacle_penetration_ = std::max(max_obstacle_penetration_, c.depth);
    if (c.depth > limits_.collision_depth) {
      const auto it = obstacle_collisions_
                          .try_emplace({idAt(c.agent, c.agent_id), c.obstacle},
                                       ContactEvent{sim_time_, 0.0})
                          .first;
      it->second.max_depth = std::max(it->second.max_depth, c.depth);
    }
  }
  min_separation_ = std::min(min_separation_, report.min_separation);
}

nlohmann::json MetricsRecorder::result() const {
  std::int64_t reached = 0, at_goal = 0, gridlocked = 0, stood_still = 0, stalled = 0;
  for (const auto& [id, track] : tracks_) {
    (void)id;
    reached += track.reached ? 1 : 0;
    at_goal += track.at_goal ? 1 : 0;
    gridlocked += track.gridlocked ? 1 : 0;
    stood_still += track.stood_still ? 1 : 0;
    stalled += track.stalled ? 1 : 0;
  }
  nlohmann::json j;
  j["agents"] = tracks_.size();
  j["steps"] = steps_;
  j["sim_time_s"] = sim_time_;
  j["wall_s"] = wall_s_;
  j["collision_pairs"] = collision_pairs_.size();
  j["obstacle_collisions"] = obstacle_collisions_.size();
  nlohmann::json pairs = nlohmann::json::array();
  for (const auto& [ids, e] : collision_pairs_)
    pairs.push_back({{"a", ids.first}, {"b", ids.second}, {"first_t", e.first_t},
                     {"max_depth_m", e.max_depth}});
  j["collisions"] = std::move(pairs);
  nlohmann::json hits = nlohmann::json::array();
  for (const auto& [key, e] : obstacle_collisions_)
    hits.push_back({{"agent", key.first}, {"obstacle", key.second}, {"first_t", e.first_t},
                    {"max_depth_m", e.max_depth}});
  j["obstacle_contacts"] = std::move(hits);
  j["max_penetration_m"] = max_penetration_;
  j["max_obstacle_penetration_m"] = max_obstacle_penetration_;
  // JSON has no infinity: null means no pair ever came within the broad-phase margin.
  j["min_separation_m"] =
      std::isfinite(min_separation_) ? nlohmann::json(min_separation_) : nlohmann::json();
  j["reached_goal"] = at_goal;
  j["reached_goal_ever"] = reached;
  j["kinematic_violations"] = violating_agent_steps_;
  j["kinematic_violations_by_kind"] = {
      {"speed", by_kind_.speed},           {"accel", by_kind_.accel},
      {"brake", by_kind_.brake},           {"steer", by_kind_.steer},
      {"steer_rate", by_kind_.steer_rate}, {"curvature", by_kind_.curvature},
  };
  j["mean_update_us"] =
      control_steps_ > 0 ? update_us_sum_ / static_cast<double>(control_steps_) : 0.0;
  j["gridlocked"] = gridlocked;
  j["stood_still"] = stood_still;
  j["stalled"] = stalled;
  j["mean_speed_mps"] =
      speed_samples_ > 0 ? speed_sum_ / static_cast<double>(speed_samples_) : 0.0;
  j["decisions"] = decisions_;
  nlohmann::json arrivals = nlohmann::json::array();
  for (const auto& [id, track] : tracks_)
    arrivals.push_back({{"id", id}, {"type", track.type},
                        {"t", track.reached ? nlohmann::json(track.arrival_t) : nlohmann::json()}});
  j["arrivals"] = std::move(arrivals);
  return j;
}

}  // namespace arvo
