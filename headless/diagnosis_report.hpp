// `autorvo evaluate --diagnose`: the open-loop error of every method broken down by agent type,
// observed speed, interaction and prediction horizon (engine/eval/open_loop_diagnosis.hpp), per
// window (diagnosis.csv) and pooled over windows (diagnosis.md, with where AutoRVO loses to cv),
// and, where the entropy ran, each method's entropy by agent type and its Q's diagonal.
#pragma once
#include <string>
#include <vector>

#include "headless/evaluate_command.hpp"

namespace arvo::cli {

extern const char* const kDiagnosePlotScript;  // headless/diagnose_plot.py, embedded at build time

/// scenario,clip,start,frames,method,group,label,samples,mean_error_m
std::string diagnosisCsv(const std::vector<WindowResult>& results);
/// Pooled over windows (error sums / sample counts): one table per group, a column per method,
/// and the labels where autorvo's mean error exceeds cv's (when both were evaluated).
std::string diagnosisMarkdown(const std::vector<WindowResult>& results,
                              const std::vector<std::string>& methods);
/// diagnosisMarkdown's entropy sections (windows with the metric only; "" without any): each
/// method's per-agent entropy averaged by agent type, and its Q's diagonal (median over windows).
std::string entropyByType(const std::vector<WindowResult>& results,
                          const std::vector<std::string>& methods);

}  // namespace arvo::cli
