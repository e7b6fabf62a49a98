// `autorvo sweep plan GRID.json --out jobs.csv`, `sweep run jobs.csv --row N --out DIR/N`,
// `sweep collect DIR --out results.csv`: parameter sweeps as independent processes (one per
// row, nothing shared between rows), for GNU parallel or a Slurm job array. See README.md.
#pragma once
#include <string>

namespace CLI {
class App;
}

namespace arvo::cli {

struct SweepCommands {
  struct Plan {
    std::string grid;
    std::string out;
    bool quiet = false;
  } plan;
  struct Run {
    std::string jobs;
    long row = -1;
    std::string out;
    int threads = 1;  ///< one per process: the sweep itself is the parallelism
    bool quiet = false;
  } run;
  struct Collect {
    std::string dir;
    std::string out;
    bool quiet = false;
  } collect;
  std::string command_line;
  CLI::App* sweep_cmd = nullptr;
  CLI::App* plan_cmd = nullptr;
  CLI::App* run_cmd = nullptr;
  CLI::App* collect_cmd = nullptr;
  void add(CLI::App& app, const std::string& command_line);
  /// Runs the parsed subcommand; returns -1 when none of these was given.
  int dispatch() const;
};

}  // namespace arvo::cli
