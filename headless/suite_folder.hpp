// A suite folder on disk (docs/suite.md): suite.json (what was planned), plan.csv (one line per
// row, enough to rerun it alone) and rows/K/ (scene.json, run.json, metrics.json, row.json).
#pragma once
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/data/scene_generator.hpp"
#include "engine/eval/suite.hpp"
#include "headless/csv_table.hpp"

namespace arvo::cli {

/// plan.csv's columns, in order.
const std::vector<std::string>& suitePlanColumns();

/// One line of plan.csv.
struct SuitePlanRow {
  suite::PlanRow plan;
  std::string scene_sha256;       ///< files: SHA-256 of the scene file when planned
  int agents = 0;                 ///< generator request; 0 = density or the family default
  double density = 0.0;           ///< agents per 100 m^2 of the conflict zone; 0 = unused
  std::string mix;                ///< type=share,... ("" = the family's)
  std::string knobs;              ///< name=value,... (only knobs this family has)
  std::vector<std::string> sets;  ///< the suite's --set, then the variant's
  std::optional<double> duration; ///< s
  std::string command;            ///< shell commands that reproduce the row outside the suite
  std::vector<std::string> fields() const;  ///< as written to plan.csv
};

struct SuiteFolder {
  std::string dir;
  nlohmann::ordered_json meta;      ///< suite.json
  std::vector<SuitePlanRow> rows;   ///< plan.csv, in row order
  std::vector<std::string> lines;   ///< each row's plan.csv line, as written (staleness check)
};

/// Reads DIR/suite.json and DIR/plan.csv; InputErrors when DIR is not a suite folder.
SuiteFolder loadSuiteFolder(const std::string& dir);

/// "a=1,b=2" -> {{"a", 1}, {"b", 2}}; throws std::invalid_argument naming the bad entry.
std::vector<std::pair<std::string, double>> parseNumberAssignments(const std::string& text);
/// The generator request of a generated row.
GeneratorRequest suiteGeneratorRequest(const SuitePlanRow& r);
/// The shell commands that reproduce a row alone (generate + run, or run for a scene file).
std::string suiteReproduceCommand(const SuitePlanRow& r);

/// DIR/rows/K.
std::string suiteRowDir(const std::string& dir, long row);

}  // namespace arvo::cli
