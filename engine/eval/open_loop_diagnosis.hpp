// Where a model's open-loop error comes from (`autorvo evaluate --diagnose`, docs/validation.md):
// each error of the open-loop run (EntropyResult::open_loop_errors) labelled from the data
// alone by the agent's type, its observed speed, whether another agent was within reach, and
// the time since the prediction started; then averaged per label.
#pragma once
#include <string>
#include <vector>

#include "engine/eval/entropy.hpp"

namespace arvo {

/// The groups an error is labelled in, and their labels.
///   type:        the agent's type name
///   speed:       observed speed at k: "<0.5", "0.5-1.5", "1.5-3", ">=3" (m/s)
///   interaction: "interaction" when another agent observed at k comes within kReachBase of it
///                (centre distance) in the next kReachSeconds, both moving at their observed
///                velocities (backward differences), else "free"
///   horizon:     time since the agent's prediction started: "<0.5", "0.5-1", "1-2", ">=2" (s)
struct DiagnosisCell {
  std::string group;
  std::string label;
  long samples = 0;
  double error_sum = 0.0;  ///< data units
  double mean() const { return samples > 0 ? error_sum / static_cast<double>(samples) : 0.0; }
};

constexpr double kReachBase = 2.0;     ///< m: centres closer than this interact
constexpr double kReachSeconds = 2.0;  ///< s looked ahead at constant velocity

/// Reading order of a label within its group: bins ascending, "free" before "interaction".
int diagnosisLabelRank(const std::string& group, const std::string& label);

/// Labels of agent a at frame k of w (the groups above, in that order).
std::vector<std::pair<std::string, std::string>> diagnosisLabels(const TrackWindow& w,
                                                                 std::size_t a, int k);

/// One cell per (group, label) that has samples, groups in the order above, labels sorted.
std::vector<DiagnosisCell> diagnoseOpenLoop(const TrackWindow& w,
                                            const std::vector<OpenLoopError>& errors);

}  // namespace arvo
