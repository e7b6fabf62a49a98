// evaluate --diagnose's labels: type, observed speed, interaction (closest approach within 2 s at
// the observed velocities), horizon since the agent's first frame; cells pool the errors.
#include <doctest/doctest.h>

#include "engine/eval/open_loop_diagnosis.hpp"

using namespace arvo;

namespace {

// Agents moving at constant velocity from p0, observed every frame of a 10 fps window.
TrackWindow window(const std::vector<std::pair<Vec2, Vec2>>& starts_and_velocities,
                   const std::vector<std::string>& types, int frames = 30) {
  TrackWindow w;
  w.frame_dt = 0.1;
  w.frames = frames;
  const std::size_t n = starts_and_velocities.size();
  for (std::size_t a = 0; a < n; ++a) {
    w.ids.push_back(static_cast<AgentId>(a + 1));
    w.types.push_back(types[a]);
    w.first.push_back(0);
    w.last.push_back(frames - 1);
  }
  w.obs.resize(static_cast<std::size_t>(frames) * n);
  for (int k = 0; k < frames; ++k)
    for (std::size_t a = 0; a < n; ++a) {
      auto& o = w.obs[k * n + a];
      o.seen = true;
      o.p = starts_and_velocities[a].first + (k * w.frame_dt) * starts_and_velocities[a].second;
    }
  return w;
}

std::string label(const std::vector<std::pair<std::string, std::string>>& ls, const std::string& g) {
  for (const auto& [group, l] : ls)
    if (group == g) return l;
  return "";
}

}  // namespace

TEST_CASE("diagnosisLabels: speed bins, horizon, and interaction by closest approach") {
  // 1 and 2 walk towards each other 10 m apart at 1.2 m/s each: they meet within 2 s only once
  // closer than 2 + 2 x 2.4 m. 3 drives away from everyone at 5 m/s; 4 stands far off.
  const TrackWindow w = window({{{0, 0}, {1.2, 0}}, {{10, 0}, {-1.2, 0}}, {{0, 50}, {5, 0}}, {{-40, -40}, {0, 0}}},
                               {"pedestrian", "pedestrian", "car", "pedestrian"});
  CHECK(label(diagnosisLabels(w, 0, 5), "type") == "pedestrian");
  CHECK(label(diagnosisLabels(w, 0, 5), "speed") == "0.5-1.5");
  CHECK(label(diagnosisLabels(w, 2, 5), "speed") == ">=3");
  CHECK(label(diagnosisLabels(w, 3, 5), "speed") == "<0.5");
  // Frame 1: 9.52 m apart, closing at 2.4 m/s: after 2 s still 4.7 m apart -> free.
  CHECK(label(diagnosisLabels(w, 0, 1), "interaction") == "free");
  // Frame 15: 6.4 m apart: within 2 s they pass -> interaction.
  CHECK(label(diagnosisLabels(w, 0, 15), "interaction") == "interaction");
  CHECK(label(diagnosisLabels(w, 2, 15), "interaction") == "free");
  CHECK(label(diagnosisLabels(w, 3, 15), "interaction") == "free");
  CHECK(label(diagnosisLabels(w, 0, 2), "horizon") == "<0.5");
  CHECK(label(diagnosisLabels(w, 0, 7), "horizon") == "0.5-1");
  CHECK(label(diagnosisLabels(w, 0, 15), "horizon") == "1-2");
  CHECK(label(diagnosisLabels(w, 0, 25), "horizon") == ">=2");
}

TEST_CASE("diagnoseOpenLoop: every error lands once in each group, labels in reading order") {
  const TrackWindow w = window({{{0, 0}, {1.2, 0}}, {{0, 50}, {5, 0}}}, {"pedestrian", "car"});
  std::vector<OpenLoopError> errors;
  for (int k = 1; k < w.frames; ++k) {
    errors.push_back({0, k, 0.1});
    errors.push_back({1, k, 0.5});
  }
  const std::vector<DiagnosisCell> cells = diagnoseOpenLoop(w, errors);
  for (const char* g : {"type", "speed", "interaction", "horizon"}) {
    long samples = 0;
    double sum = 0.0;
    for (const DiagnosisCell& c : cells)
      if (c.group == g) {
        samples += c.samples;
        sum += c.error_sum;
      }
    CAPTURE(g);
    CHECK(samples == static_cast<long>(errors.size()));
    CHECK(sum == doctest::Approx(29 * 0.6));
  }
  std::vector<std::string> horizon;
  for (const DiagnosisCell& c : cells)
    if (c.group == "horizon") horizon.push_back(c.label);
  CHECK(horizon == std::vector<std::string>{"<0.5", "0.5-1", "1-2", ">=2"});
  for (const DiagnosisCell& c : cells)
    if (c.group == "type") CHECK(c.mean() == doctest::Approx(c.label == "car" ? 0.5 : 0.1));
}
