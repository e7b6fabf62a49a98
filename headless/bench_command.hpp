// `autorvo bench`: the performance measurements of docs/performance.md without Google Benchmark
// (Fig. 7 update times, whole steps of dense mixed traffic, ORCA per agent-step, CTMAT kernels).
#pragma once
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace arvo::cli {

struct BenchCommands {
  struct Options {
    std::vector<std::string> suites{"all"};  ///< fig7, steps, orca, kernels, all
    std::string out_dir = "out/bench";       ///< bench.json and fig7.csv go here by default
    std::string json;                        ///< "" = <out_dir>/bench.json
    std::string csv;                         ///< "" = <out_dir>/fig7.csv (when fig7 runs)
    int repeats = 51;                        ///< fig7: timed repeats per point (median reported)
    int inner = 1;                           ///< fig7: updates per repeat (short windows dodge preemption)
    double horizon = 1.0;                    ///< fig7: autorvo.horizon (s)
    std::vector<int> agents{100, 1000, 10000};   ///< steps: dense-mix sizes
    std::vector<int> threads{1, 2};              ///< steps: thread counts
    int steps = 5;                               ///< steps: timed control steps per case
    int warmup = 1;                              ///< steps: untimed control steps first
    std::vector<int> orca_agents{100, 1000, 10000};  ///< orca: cross sizes
    int orca_steps = 500;                        ///< orca: timed steps (RVO2's run length)
    /// Writes orca-cross-N.json per --orca-agents here and exits (scripts/rvo2_side_by_side).
    std::string orca_scenes;
    bool quick = false;                          ///< small sizes, few repeats (smoke test)
    bool quiet = false;
  } opt;
  CLI::App* cmd = nullptr;
  void add(CLI::App& app);
  /// Runs the parsed subcommand; returns -1 when it was not given.
  int dispatch() const;
};

}  // namespace arvo::cli
