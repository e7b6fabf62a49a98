// What `autorvo run` records while its world runs, shared with the editor's File > Export run so
// the two give the same files: the independent Box2D contact check of every step, the run metrics
// (MetricsRecorder) and the trajectories CSV. The caller owns the world and steps it.
#pragma once
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/core/contact_check.hpp"
#include "engine/core/world.hpp"
#include "engine/eval/metrics.hpp"

namespace arvo {

/// True when every agent's position, heading, speed and steering are finite.
bool allStatesFinite(const World& world);

class RunRecorder {
 public:
  /// Starts on the world's current state, frame 0 (its rows when write_trajectories). The metrics
  /// read their limits (metrics.*) from the world's parameters now.
  RunRecorder(const World& world, bool write_trajectories);

  /// After each World::step(): the contact check, the metrics, and the world's rows as `frame`
  /// when `record` (and trajectories are written).
  void afterStep(const World& world, std::int64_t frame, bool record);

  /// The trajectories CSV so far: header and rows (header only without write_trajectories).
  const std::string& trajectoriesCsv() const { return csv_; }
  /// metrics.json: MetricsRecorder::result() plus wall_s, safety_brakes (the world's) and
  /// start_outside_guarantee (autorvo::agentsOutsideGuarantee of the first state: a method
  /// matter, so the caller counts it).
  nlohmann::json metricsJson(const World& world, double wall_s, int start_outside_guarantee) const;

 private:
  bool write_trajectories_;
  ContactChecker checker_;
  ContactReport report_;
  std::vector<std::int64_t> ids_;
  MetricsRecorder metrics_;
  std::string csv_;
};

}  // namespace arvo
