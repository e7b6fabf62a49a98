// `autorvo suite plan|run|row|report`: the held-out benchmark suite (docs/suite.md). `plan` writes
// DIR/plan.csv (one row per family x seed x method/variant) and DIR/suite.json; `row` runs one row
// in its own process (what `run --jobs N`, GNU parallel or a Slurm array call); `run` = plan, the
// rows not yet done, report; `report` aggregates DIR/rows/K into Markdown, CSV, JSON and plots.
#pragma once
#include <optional>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace arvo::cli {

struct SuiteCommands {
  /// What `plan` and `run` plan; recorded in suite.json (a resumed run must plan the same).
  struct Plan {
    std::string families;              ///< "all" or a comma list of generator families
    std::vector<std::string> scenes;   ///< scene files or globs: the pseudo-family "files"
    std::string seeds;                 ///< "A-B[,C-D]"; optional with --scenes only
    std::string methods;               ///< comma list; default autorvo,cnd,orca without --variant
    std::vector<std::string> variants; ///< LABEL=METHOD[,key=value...]
    std::vector<std::string> sets;     ///< key=value for every row
    std::optional<int> agents;         ///< generator: agents per scene
    std::optional<double> density;     ///< generator: agents per 100 m^2 of the conflict zone
    std::string mix;                   ///< generator: type=share,...
    std::vector<std::string> knobs;    ///< generator: name=value (families that have the knob)
    std::optional<double> duration;    ///< s; default each scene's
    bool keep_trajectories = false;    ///< write each row's trajectories.csv
    std::string out;
    bool quiet = false;
  } plan;
  struct Run {
    int jobs = 0;                      ///< rows at once; 0 = all cores
    bool no_report = false;
  } run;
  struct Row {
    std::string dir;
    long row = -1;
    bool keep_trajectories = false;    ///< also when the suite does not keep them
    bool quiet = false;
  } row;
  struct Report {
    std::string dir;
    std::string out;                   ///< "" = DIR/report
    bool quiet = false;
  } report;
  std::string command_line;
  CLI::App* suite_cmd = nullptr;
  CLI::App* plan_cmd = nullptr;
  CLI::App* run_cmd = nullptr;
  CLI::App* row_cmd = nullptr;
  CLI::App* report_cmd = nullptr;
  void add(CLI::App& app, const std::string& command_line);
  /// Runs the parsed subcommand; returns -1 when none of these was given.
  int dispatch() const;
};

/// `suite report DIR --out OUT` (headless/suite_report.cpp). Returns the exit code.
int suiteReport(const std::string& dir, const std::string& out, bool quiet);

}  // namespace arvo::cli
