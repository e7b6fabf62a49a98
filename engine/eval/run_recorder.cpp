#include "engine/eval/run_recorder.hpp"

#include <cmath>

#include "engine/data/trajectory_csv.hpp"

namespace arvo {

bool allStatesFinite(const World& world) {
  for (const Agent& a : world.agents()) {
    const AgentState& s = a.state;
    if (!isFinite(s.p) || !std::isfinite(s.theta) || !std::isfinite(s.v) || !std::isfinite(s.phi))
      return false;
  }
  return true;
}

RunRecorder::RunRecorder(const World& world, bool write_trajectories)
    : write_trajectories_(write_trajectories),
      checker_(world.obstacles()),
      metrics_(world.params()),
      csv_(trajectoryCsvHeader(true) + "\n") {
  for (const Agent& a : world.agents()) ids_.push_back(a.id);
  metrics_.begin(world);
  if (write_trajectories_) appendTrajectoryRows(world, 0, true, csv_);
}

void RunRecorder::afterStep(const World& world, std::int64_t frame, bool record) {
  if (ids_.size() != world.agents().size()) {  // world.remove_at_goal took some out
    ids_.clear();
    for (const Agent& a : world.agents()) ids_.push_back(a.id);
  }
  checker_.check(world.shapes(), report_, &ids_, 0.0);
  metrics_.afterStep(world, report_);
  if (write_trajectories_ && record) appendTrajectoryRows(world, frame, true, csv_);
}

nlohmann::json RunRecorder::metricsJson(const World& world, double wall_s,
                                        int start_outside_guarantee) const {
  nlohmann::json m = metrics_.result();
  m["wall_s"] = wall_s;
  // Decisions the method's safety shield replaced by braking (AutoRVO; 0 for the baselines).
  m["safety_brakes"] = world.safetyBrakes();
  m["start_outside_guarantee"] = start_outside_guarantee;
  return m;
}

}  // namespace arvo
