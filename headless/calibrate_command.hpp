// `autorvo calibrate --train WINDOWS --test WINDOWS [--params-out FILE]`: tunes a method's
// parameters (AutoRVO's a-e, optionally kappa, sigma, the v° factor) with NLopt (derivative-free,
// bounded, in log space) to minimise the mean entropy over the train windows, then reports
// default and calibrated entropy on train and test windows. See docs/validation.md.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace arvo::cli {

struct CalibrateCommands {
  struct Options {
    std::vector<std::string> train;   ///< TRACKS.csv@SPEC, repeatable; sdd/ and citr/ only
    std::vector<std::string> test;    ///< TRACKS.csv@SPEC, repeatable (held-out data allowed)
    std::string method = "autorvo";
    std::string keys = "autorvo.a,autorvo.b,autorvo.c,autorvo.d,autorvo.e";
    bool extras = false;              ///< also autorvo.kappa, autorvo.sigma, autorvo.pref_speed_factor
    std::string objective = "joint";  ///< joint | open-loop (H_B) | ade (open-loop ADE, m)
    std::string localisation = "gaspari-cohn";
    int ensemble = 20;                ///< objective's ensemble (small: the machine is shared)
    int iterations = 5;               ///< objective's EM cap
    int report_ensemble = 0;          ///< 0 = same as --ensemble
    int report_iterations = 0;        ///< 0 = same as --iterations
    int max_evals = 30;
    std::string algorithm = "bobyqa"; ///< bobyqa | neldermead | sbplx | cobyla
    double step = 0.5;                ///< initial step in ln(value)
    double lower = 0.01, upper = 100.0;  ///< bounds of the a-e weights
    /// KEY=LO:HI search ranges of single keys (0 < LO < HI, within the key's table range);
    /// without one: a-e [lower, upper], other keys [start / 10, start x 10] within the table.
    std::vector<std::string> ranges;
    std::string params_file;          ///< start point (default: table defaults)
    std::vector<std::string> sets;
    std::string params_out;
    std::string out;                  ///< folder for calibration.{md,json}
    int frames = 50;
    int goal_after = 100;
    double history = 2.0;             ///< s (evaluate --history)
    std::uint64_t seed = 1;
    int threads = 0;
    bool quiet = false;
  } opt;
  std::string command_line;
  CLI::App* cmd = nullptr;
  void add(CLI::App& app, const std::string& command_line);
  /// Runs the parsed subcommand; returns -1 when it was not given.
  int dispatch() const;
};

}  // namespace arvo::cli
