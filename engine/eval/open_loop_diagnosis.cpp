#include "engine/eval/open_loop_diagnosis.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

namespace arvo {

namespace {

// Observed velocity at k: backward difference of the observed positions (forward at an
// agent's first frame); zero when no neighbouring frame is seen.
Vec2 observedVelocity(const TrackWindow& w, std::size_t a, int k) {
  const auto& o = w.at(k, a);
  if (k > 0 && w.at(k - 1, a).seen) return (o.p - w.at(k - 1, a).p) / w.frame_dt;
  if (k + 1 < w.frames && w.at(k + 1, a).seen) return (w.at(k + 1, a).p - o.p) / w.frame_dt;
  return {0.0, 0.0};
}

// Closest approach of two bodies moving at their observed velocities within kReachSeconds.
double closestApproach(Vec2 d, Vec2 rel_v) {
  const double vv = dot(rel_v, rel_v);
  const double t = vv > 0.0 ? std::clamp(-dot(d, rel_v) / vv, 0.0, kReachSeconds) : 0.0;
  return norm(d + t * rel_v);
}

std::string bin(double x, const std::vector<std::pair<double, const char*>>& upper, const char* last) {
  for (const auto& [limit, label] : upper)
    if (x < limit) return label;
  return last;
}

const std::vector<std::pair<double, const char*>> kSpeedBins = {{0.5, "<0.5"}, {1.5, "0.5-1.5"}, {3.0, "1.5-3"}};
const std::vector<std::pair<double, const char*>> kHorizonBins = {{0.5, "<0.5"}, {1.0, "0.5-1"}, {2.0, "1-2"}};

}  // namespace

int diagnosisLabelRank(const std::string& group, const std::string& label) {
  const auto* bins = group == "speed" ? &kSpeedBins : group == "horizon" ? &kHorizonBins : nullptr;
  if (bins != nullptr) {
    for (std::size_t i = 0; i < bins->size(); ++i)
      if (label == (*bins)[i].second) return static_cast<int>(i);
    return static_cast<int>(bins->size());
  }
  return group == "interaction" && label == "interaction" ? 1 : 0;
}

namespace {

const char* const kGroups[] = {"type", "speed", "interaction", "horizon"};

}  // namespace

std::vector<std::pair<std::string, std::string>> diagnosisLabels(const TrackWindow& w,
                                                                 std::size_t a, int k) {
  const Vec2 v = observedVelocity(w, a, k);
  bool near = false;
  for (std::size_t b = 0; b < w.agentCount() && !near; ++b) {
    if (b == a || !w.at(k, b).seen) continue;
    near = closestApproach(w.at(k, b).p - w.at(k, a).p, observedVelocity(w, b, k) - v) <= kReachBase;
  }
  const double t = (k - w.first[a]) * w.frame_dt;
  return {{"type", w.types[a]},
          {"speed", bin(norm(v), kSpeedBins, ">=3")},
          {"interaction", near ? "interaction" : "free"},
          {"horizon", bin(t, kHorizonBins, ">=2")}};
}

std::vector<DiagnosisCell> diagnoseOpenLoop(const TrackWindow& w,
                                            const std::vector<OpenLoopError>& errors) {
  std::map<std::pair<std::string, std::string>, DiagnosisCell> cells;
  for (const OpenLoopError& e : errors) {
    for (auto& [group, label] : diagnosisLabels(w, static_cast<std::size_t>(e.agent), e.k)) {
      DiagnosisCell& c = cells[{group, label}];
      c.group = group;
      c.label = label;
      ++c.samples;
      c.error_sum += e.error;
    }
  }
  std::vector<DiagnosisCell> out;
  for (const char* g : kGroups) {
    const std::size_t from = out.size();
    for (const auto& [key, cell] : cells)
      if (key.first == g) out.push_back(cell);
    std::stable_sort(out.begin() + static_cast<long>(from), out.end(),
                     [](const DiagnosisCell& x, const DiagnosisCell& y) {
                       return diagnosisLabelRank(x.group, x.label) < diagnosisLabelRank(y.group, y.label);
                     });
  }
  return out;
}

}  // namespace arvo
