// engine/eval/run_recorder: what `autorvo run` (and the editor's export) records per step.
#include <doctest/doctest.h>

#include <string>

#include "autorvo/registry.hpp"
#include "engine/core/contact_check.hpp"
#include "engine/core/scene.hpp"
#include "engine/data/trajectory_csv.hpp"
#include "engine/eval/metrics.hpp"
#include "engine/eval/run_recorder.hpp"

using namespace arvo;

TEST_CASE("run recorder: rows of the recorded steps, metrics as a hand-fed MetricsRecorder's") {
  registerAll();
  const Scene scene =
      loadScene(std::string(AUTORVO_SOURCE_DIR) + "/scenes/bottleneck.json", builtinTypes());
  World a = makeWorld(scene, 1), b = makeWorld(scene, 1);
  a.setMethod(makeMethod("autorvo"));
  b.setMethod(makeMethod("autorvo"));

  RunRecorder rec(a, true);
  MetricsRecorder by_hand(b.params());
  by_hand.begin(b);
  ContactChecker checker(b.obstacles());
  ContactReport report;
  std::vector<std::int64_t> ids;
  for (const Agent& x : b.agents()) ids.push_back(x.id);
  std::string csv = trajectoryCsvHeader(true) + "\n";
  appendTrajectoryRows(b, 0, true, csv);
  const int steps = 60;
  for (int k = 1; k <= steps; ++k) {
    a.step();
    rec.afterStep(a, k, k % 4 == 0 || k == steps);
    b.step();
    checker.check(b.shapes(), report, &ids, 0.0);
    by_hand.afterStep(b, report);
    if (k % 4 == 0 || k == steps) appendTrajectoryRows(b, k, true, csv);
  }
  CHECK(allStatesFinite(a));
  CHECK(rec.trajectoriesCsv() == csv);
  const std::vector<TrajectoryRow> rows = parseTrajectoryCsv(rec.trajectoriesCsv(), "rec");
  CHECK(rows.size() == a.agents().size() * (1 + steps / 4));
  nlohmann::json expected = by_hand.result();
  expected["wall_s"] = 1.5;
  expected["safety_brakes"] = b.safetyBrakes();
  expected["start_outside_guarantee"] = 2;
  nlohmann::json got = rec.metricsJson(a, 1.5, 2);
  // Decision times are wall-clock measurements: equal runs differ there only.
  got.erase("mean_update_us");
  expected.erase("mean_update_us");
  CHECK(got == expected);
  CHECK(got["steps"] == steps);

  // Without trajectories the CSV is the header alone.
  World c = makeWorld(scene, 1);
  RunRecorder none(c, false);
  c.setMethod(makeMethod("direct"));
  c.step();
  none.afterStep(c, 1, true);
  CHECK(none.trajectoriesCsv() == trajectoryCsvHeader(true) + "\n");
}
