// `autorvo calibrate`: NLopt over log-parameters, objective = mean entropy on the train windows.
#include "headless/calibrate_command.hpp"

#include <nlopt.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/core/io.hpp"
#include "engine/data/param_file.hpp"
#include "headless/cli.hpp"
#include "headless/evaluate_command.hpp"
#include "headless/progress.hpp"

namespace fs = std::filesystem;

namespace arvo::cli {

namespace {

struct WindowSet {
  std::vector<LoadedTracks> tracks;              ///< one per distinct file
  std::vector<std::pair<std::size_t, WindowRef>> windows;  ///< (index into tracks, window)
};

WindowSet loadWindowSet(const std::vector<std::string>& items, const std::string& where,
                        int frames, bool training) {
  WindowSet set;
  for (const std::string& item : items) {
    std::string path, spec;
    splitTracksSpec(item, where, path, spec);
    std::size_t idx = set.tracks.size();
    for (std::size_t i = 0; i < set.tracks.size(); ++i)
      if (set.tracks[i].path == path) idx = i;
    if (idx == set.tracks.size()) set.tracks.push_back(loadTracks(path));
    const LoadedTracks& t = set.tracks[idx];
    if (training) {
      // The held-out rule of ../shared/data/README.md, enforced rather than trusted.
      InputError e;
      e.file = path;
      e.pointer = where;
      if (!t.have_meta) {
        e.message = "train windows need the tracks' .meta.json sidecar (from `autorvo import`) to "
                    "check that they are not held-out data";
        throw InputErrors({e});
      }
      if (t.meta.dataset != "sdd" && t.meta.dataset != "citr") {
        e.message = "dataset '" + t.meta.dataset +
                    "' is not a training set: calibrate trains on sdd and citr only (dut is held out; "
                    "pass it with --test)";
        throw InputErrors({e});
      }
    }
    for (const WindowRef& w : parseWindowSpec(spec, t, frames, where)) set.windows.push_back({idx, w});
  }
  return set;
}

struct Objective {
  const WindowSet* train = nullptr;
  std::string method;
  std::vector<std::string> keys;
  ParamSet base;
  EvalSettings settings;
  bool open_loop = false;
  bool ade = false;  ///< objective = open-loop ADE (m) instead of H_B
  bool quiet = false;
  ProgressLine* progress = nullptr;  ///< windows of the evaluation under way (on a terminal)
  int evals = 0;
  double best = INFINITY;
  std::vector<double> best_x;
  nlohmann::ordered_json trace = nlohmann::ordered_json::array();

  ParamSet paramsAt(const double* x) const {
    ParamSet p = base;
    for (std::size_t i = 0; i < keys.size(); ++i) {
      const ParamSpec* s = ParamTable::instance().find(keys[i]);
      p.set(keys[i], std::clamp(std::exp(x[i]), s->min, s->max));
    }
    return p;
  }
  double value(const ParamSet& p, std::vector<double>* per_window = nullptr) const {
    double sum = 0.0;
    long done = 0;
    for (const auto& [idx, w] : train->windows) {
      if (progress)
        progress->draw("calibrate: evaluation " + std::to_string(evals + 1) + ", train window",
                       done++, static_cast<long>(train->windows.size()));
      const WindowResult r = evaluateWindow(train->tracks[idx], w, {method}, p, settings);
      const MethodScore& m = r.methods.front();
      const double h = open_loop ? (m.has_open_loop ? (ade ? m.ade : m.open_loop_entropy) : NAN)
                                 : (m.has_entropy ? m.entropy : NAN);
      if (per_window) per_window->push_back(h);
      sum += std::isfinite(h) ? h : 1e6;
    }
    if (progress) progress->clear();
    return sum / static_cast<double>(train->windows.size());
  }
};

double nloptObjective(unsigned n, const double* x, double* grad, void* data) {
  (void)grad;  // derivative-free algorithms only
  auto* o = static_cast<Objective*>(data);
  const auto t0 = std::chrono::steady_clock::now();
  const ParamSet p = o->paramsAt(x);
  const double f = o->value(p);
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ++o->evals;
  nlohmann::ordered_json row{{"eval", o->evals}, {"objective", f}, {"seconds", sec}};
  for (unsigned i = 0; i < n; ++i) row[o->keys[i]] = p.get(o->keys[i]);
  o->trace.push_back(row);
  if (f < o->best) {
    o->best = f;
    o->best_x.assign(x, x + n);
  }
  if (!o->quiet) {
    std::fprintf(stderr, "eval %3d  objective %.4f  best %.4f  (%.1f s) ", o->evals, f, o->best, sec);
    for (unsigned i = 0; i < n; ++i) std::fprintf(stderr, " %s=%.4g", o->keys[i].c_str(), p.get(o->keys[i]));
    std::fprintf(stderr, "\n");
  }
  return f;
}

nlopt_algorithm algorithmOf(const std::string& name) {
  if (name == "bobyqa") return NLOPT_LN_BOBYQA;
  if (name == "neldermead") return NLOPT_LN_NELDERMEAD;
  if (name == "sbplx") return NLOPT_LN_SBPLX;
  return NLOPT_LN_COBYLA;
}

std::vector<WindowResult> evaluateSet(const WindowSet& set, const std::string& method,
                                      const ParamSet& p, const EvalSettings& s,
                                      ProgressLine& progress, const std::string& what) {
  std::vector<WindowResult> out;
  for (const auto& [idx, w] : set.windows) {
    progress.draw("calibrate: report, " + what + " window", static_cast<long>(out.size()),
                  static_cast<long>(set.windows.size()));
    out.push_back(evaluateWindow(set.tracks[idx], w, {method}, p, s));
  }
  progress.clear();
  return out;
}

double meanOf(const std::vector<WindowResult>& rs, bool open_loop) {
  double sum = 0.0;
  for (const WindowResult& r : rs) {
    const MethodScore& m = r.methods[0];
    sum += open_loop ? (m.has_open_loop ? m.open_loop_entropy : NAN) : (m.has_entropy ? m.entropy : NAN);
  }
  return rs.empty() ? NAN : sum / static_cast<double>(rs.size());
}

std::string f3(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", v);
  return std::isfinite(v) ? b : "n/a";
}

}  // namespace

void CalibrateCommands::add(CLI::App& app, const std::string& line) {
  command_line = line;
  cmd = app.add_subcommand("calibrate",
                           "tune a method's parameters on train windows (NLopt), report train and test entropy");
  cmd->add_option("--train", opt.train, "TRACKS.csv@SPEC (repeatable; sdd and citr only), e.g. citr-front.csv@auto:2")
      ->required();
  cmd->add_option("--test", opt.test, "TRACKS.csv@SPEC (repeatable; held-out data welcome)")->required();
  cmd->add_option("--method", opt.method, "method whose parameters are tuned")->capture_default_str();
  cmd->add_option("--keys", opt.keys, "comma list of Real parameters to tune (log space)")->capture_default_str();
  cmd->add_flag("--extras", opt.extras,
                "also tune autorvo.kappa, autorvo.reaction_time, autorvo.sigma, autorvo.pref_speed_factor");
  cmd->add_option("--objective", opt.objective,
                  "joint (EnKS-EM entropy), open-loop (mode B H_B) or ade (mode B mean displacement error, m)")
      ->capture_default_str()->check(CLI::IsMember({"joint", "open-loop", "ade"}));
  cmd->add_option("--localisation", opt.localisation, "EnKS localisation: gaspari-cohn, per-agent, none")
      ->capture_default_str()->check(CLI::IsMember({"gaspari-cohn", "per-agent", "none"}));
  cmd->add_option("--ensemble", opt.ensemble, "objective's ensemble size")->capture_default_str()->check(CLI::Range(2, 100000));
  cmd->add_option("--iterations", opt.iterations, "objective's EM cap")->capture_default_str()->check(CLI::Range(1, 1000));
  cmd->add_option("--report-ensemble", opt.report_ensemble, "ensemble of the train/test report (0 = --ensemble)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  cmd->add_option("--report-iterations", opt.report_iterations, "EM cap of the report (0 = --iterations)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  cmd->add_option("--max-evals", opt.max_evals, "objective evaluations (NLopt maxeval)")
      ->capture_default_str()->check(CLI::Range(1, 100000));
  cmd->add_option("--algorithm", opt.algorithm, "NLopt local derivative-free algorithm")
      ->capture_default_str()->check(CLI::IsMember({"bobyqa", "neldermead", "sbplx", "cobyla"}));
  cmd->add_option("--step", opt.step, "initial step in ln(value)")->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--lower", opt.lower, "lower bound of tuned weights (never below the table minimum)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--upper", opt.upper, "upper bound of tuned weights (never above the table maximum)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--range", opt.ranges,
                  "KEY=LO:HI: search one tuned key in [LO, HI] (repeatable; 0 < LO < HI within its "
                  "table range; default a-e [--lower, --upper], other keys a decade either side of "
                  "the start value)");
  cmd->add_option("--params", opt.params_file, "start from this parameter file");
  cmd->add_option("--set", opt.sets, "override a parameter, key=value (repeatable)");
  cmd->add_option("--params-out", opt.params_out, "write the calibrated keys as a parameter file (--params)");
  cmd->add_option("--out", opt.out, "folder for calibration.md and calibration.json");
  cmd->add_option("--frames", opt.frames, "frames per window when SPEC gives none")->capture_default_str();
  cmd->add_option("--goal-after", opt.goal_after, "paper goal rule (frames)")->capture_default_str();
  cmd->add_option("--history", opt.history,
                  "s of observed motion before each agent's first frame that sets its preferred "
                  "speed and steering (as evaluate); 0 = the paper")
      ->capture_default_str()->check(CLI::Range(0.0, 60.0));
  cmd->add_option("--seed", opt.seed, "metric seed")->capture_default_str();
  cmd->add_option("--threads", opt.threads, "worker threads; 0 = all cores")->capture_default_str();
  cmd->add_flag("--quiet,-q", opt.quiet, "print nothing but errors");
}

int CalibrateCommands::dispatch() const {
  if (!cmd || !*cmd) return -1;
  const std::string method = parseMethodList(opt.method, "--method").front();
  std::vector<std::string> keys;
  {
    std::stringstream ss(opt.keys);
    std::string k;
    while (std::getline(ss, k, ','))
      if (!k.empty()) keys.push_back(k);
    if (opt.extras)
      for (const char* k2 : {"autorvo.kappa", "autorvo.reaction_time", "autorvo.sigma",
                             "autorvo.pref_speed_factor"})
        if (std::find(keys.begin(), keys.end(), k2) == keys.end()) keys.push_back(k2);
    std::vector<InputError> errors;
    for (const std::string& key : keys) {
      const ParamSpec* s = ParamTable::instance().find(key);
      InputError e;
      e.file = "command line";
      e.pointer = "--keys " + key;
      if (!s) e.message = "unknown parameter (did you mean '" + ParamTable::instance().nearest(key) + "'?)";
      else if (s->kind != ParamKind::Real) e.message = "only Real parameters can be tuned";
      else if (s->max <= 0) e.message = "its range has no positive values to search in log space";
      else continue;
      errors.push_back(e);
    }
    if (keys.empty()) throw UsageError("--keys is empty");
    if (!errors.empty()) throw InputErrors(std::move(errors));
  }
  const ParamSet base = resolveParams(opt.params_file, opt.sets);
  // Search ranges: the defaults, then --range for single keys. A weight a-e: [--lower,
  // --upper]; another key: a decade either side of its start value ([max / 10, max] when it
  // starts at 0), within its table range.
  std::vector<std::pair<double, double>> ranges(keys.size());
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const ParamSpec* s = ParamTable::instance().find(keys[i]);
    const bool weight = keys[i].size() == 9 && keys[i].rfind("autorvo.", 0) == 0;  // autorvo.a..e
    const double start = base.get(keys[i]);
    const double floor = std::max(s->min, 1e-3);
    if (weight) ranges[i] = {std::max(opt.lower, floor), std::min(opt.upper, s->max)};
    else if (start > 0.0) ranges[i] = {std::max(start / 10.0, floor), std::min(start * 10.0, s->max)};
    else ranges[i] = {std::max(0.1 * std::max(s->max, 1e-3), floor), s->max};
  }
  {
    std::vector<InputError> errors;
    for (const std::string& r : opt.ranges) {
      InputError e;
      e.file = "command line";
      const std::size_t eq = r.find('='), colon = r.find(':', eq == std::string::npos ? 0 : eq);
      const std::string key = r.substr(0, eq);
      e.pointer = "--range " + key;
      const auto it = std::find(keys.begin(), keys.end(), key);
      double lo = NAN, hi = NAN;
      if (eq != std::string::npos && colon != std::string::npos) {
        const std::string a = r.substr(eq + 1, colon - eq - 1), b = r.substr(colon + 1);
        char* end = nullptr;
        lo = std::strtod(a.c_str(), &end);
        if (a.empty() || *end) lo = NAN;
        hi = std::strtod(b.c_str(), &end);
        if (b.empty() || *end) hi = NAN;
      }
      const ParamSpec* s = ParamTable::instance().find(key);
      if (eq == std::string::npos || colon == std::string::npos)
        e.message = "expected KEY=LO:HI, got '" + r + "'";
      else if (it == keys.end())
        e.message = "not a tuned key (tuned: " + opt.keys + (opt.extras ? " and the --extras" : "") + ")";
      else if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo > 0.0) || !(lo < hi))
        e.message = "expected numbers 0 < LO < HI, got '" + r.substr(eq + 1) + "'";
      else if (lo < s->min || hi > s->max)
        e.message = "expected LO:HI within the parameter's range [" + f3(s->min) + ", " + f3(s->max) +
                    "], got '" + r.substr(eq + 1) + "'";
      else {
        ranges[static_cast<std::size_t>(it - keys.begin())] = {lo, hi};
        continue;
      }
      errors.push_back(e);
    }
    if (!errors.empty()) throw InputErrors(std::move(errors));
  }
  const WindowSet train = loadWindowSet(opt.train, "--train", opt.frames, true);
  const WindowSet test = loadWindowSet(opt.test, "--test", opt.frames, false);

  const bool open_loop = opt.objective == "open-loop" || opt.objective == "ade";
  Objective obj;
  obj.train = &train;
  obj.method = method;
  obj.keys = keys;
  obj.base = base;
  obj.open_loop = open_loop;
  obj.ade = opt.objective == "ade";
  obj.quiet = opt.quiet;
  ProgressLine progress(opt.quiet);
  obj.progress = &progress;
  obj.settings.ensemble = opt.ensemble;
  obj.settings.iterations = opt.iterations;
  obj.settings.seed = opt.seed;
  obj.settings.threads = opt.threads;
  obj.settings.localisation = parseLocalisation(opt.localisation);
  obj.settings.goal_after = opt.goal_after;
  obj.settings.history_seconds = opt.history;
  obj.settings.entropy = !open_loop;
  obj.settings.open_loop = open_loop;
  obj.settings.collisions = false;

  const unsigned n = static_cast<unsigned>(keys.size());
  std::vector<double> x(n), lb(n), ub(n), dx(n, opt.step);
  for (unsigned i = 0; i < n; ++i) {
    const auto [lo, hi] = ranges[i];
    lb[i] = std::log(lo);
    ub[i] = std::log(std::max(hi, lo * 1.0001));
    x[i] = std::clamp(std::log(std::max(base.get(keys[i]), 1e-12)), lb[i], ub[i]);
    // BOBYQA moves a start point nearer than its step to a bound; a smaller step keeps the
    // first evaluation at the start values, so "objective_default" is the default.
    const double room = std::min(x[i] - lb[i], ub[i] - x[i]);
    dx[i] = std::min(opt.step, room > 1e-3 ? 0.99 * room : 0.5 * (ub[i] - lb[i]));
  }
  nlopt_opt nl = nlopt_create(algorithmOf(opt.algorithm), n);
  nlopt_set_lower_bounds(nl, lb.data());
  nlopt_set_upper_bounds(nl, ub.data());
  nlopt_set_initial_step(nl, dx.data());
  nlopt_set_maxeval(nl, opt.max_evals);
  nlopt_set_xtol_abs1(nl, 1e-3);
  nlopt_set_min_objective(nl, nloptObjective, &obj);
  double fmin = 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  const nlopt_result rc = nlopt_optimize(nl, x.data(), &fmin);
  nlopt_destroy(nl);
  const double tune_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (rc < 0 && obj.best_x.empty()) throw std::runtime_error("NLopt failed with code " + std::to_string(rc));
  const ParamSet calibrated = obj.paramsAt(obj.best_x.data());

  EvalSettings rep = obj.settings;
  rep.ensemble = opt.report_ensemble > 0 ? opt.report_ensemble : opt.ensemble;
  rep.iterations = opt.report_iterations > 0 ? opt.report_iterations : opt.iterations;
  rep.entropy = true;
  rep.open_loop = true;
  rep.collisions = true;
  if (!opt.quiet) std::fprintf(stderr, "report: default and calibrated on train and test windows\n");
  const auto train_def = evaluateSet(train, method, base, rep, progress, "default, train");
  const auto train_cal = evaluateSet(train, method, calibrated, rep, progress, "calibrated, train");
  const auto test_def = evaluateSet(test, method, base, rep, progress, "default, test");
  const auto test_cal = evaluateSet(test, method, calibrated, rep, progress, "calibrated, test");

  std::ostringstream md;
  md << "## Calibration of " << method << "\n\n"
     << "Objective: mean "
     << (obj.ade ? "open-loop mode B ADE (m)" : open_loop ? "open-loop mode B entropy H_B" : "joint EnKS-EM entropy")
     << " over " << train.windows.size() << " train windows (ensemble " << opt.ensemble
     << ", at most " << opt.iterations << " EM iterations), NLopt " << opt.algorithm << " in ln(value), "
     << obj.evals << " evaluations, " << f3(tune_s) << " s. Report: joint entropy with ensemble "
     << rep.ensemble << ", at most " << rep.iterations << " EM iterations (nats, lower is better).\n\n"
     << "| parameter | searched | default | calibrated |\n|---|---|---:|---:|\n";
  for (std::size_t i = 0; i < keys.size(); ++i)
    md << "| " << keys[i] << " | [" << ranges[i].first << ", " << ranges[i].second << "] | "
       << base.get(keys[i]) << " | " << calibrated.get(keys[i]) << " |\n";
  md << "\n| set | scenario | window | H default | H calibrated | ADE default | ADE calibrated | "
        "collisions default | collisions calibrated |\n|---|---|---|---:|---:|---:|---:|---:|---:|\n";
  auto rows = [&](const char* name, const std::vector<WindowResult>& d, const std::vector<WindowResult>& c) {
    for (std::size_t i = 0; i < d.size(); ++i) {
      const MethodScore &a = d[i].methods[0], &b = c[i].methods[0];
      md << "| " << name << " | " << d[i].scenario << " | " << d[i].window.start << ":" << d[i].window.frames
         << " | " << f3(a.entropy) << " | " << f3(b.entropy) << " | " << f3(a.ade) << " | " << f3(b.ade)
         << " | " << a.collision_pairs << " | " << b.collision_pairs << " |\n";
    }
    md << "| " << name << " | **mean** | | **" << f3(meanOf(d, false)) << "** | **" << f3(meanOf(c, false))
       << "** | | | | |\n";
  };
  rows("train", train_def, train_cal);
  rows("test", test_def, test_cal);

  nlohmann::ordered_json j;
  j["format"] = "autorvo-calibration";
  j["version"] = 1;
  j["command"] = command_line;
  j["method"] = method;
  j["objective"] = opt.objective;
  j["algorithm"] = opt.algorithm;
  j["evaluations"] = obj.evals;
  j["nlopt_result"] = static_cast<int>(rc);
  j["tune_seconds"] = tune_s;
  j["objective_settings"] = {{"ensemble", opt.ensemble}, {"max_iterations", opt.iterations}, {"seed", opt.seed}};
  j["report_settings"] = {{"ensemble", rep.ensemble}, {"max_iterations", rep.iterations}};
  j["default"] = nlohmann::ordered_json::object();
  j["calibrated"] = nlohmann::ordered_json::object();
  j["searched"] = nlohmann::ordered_json::object();
  for (std::size_t i = 0; i < keys.size(); ++i) {
    j["default"][keys[i]] = base.get(keys[i]);
    j["calibrated"][keys[i]] = calibrated.get(keys[i]);
    j["searched"][keys[i]] = {ranges[i].first, ranges[i].second};
  }
  j["objective_default"] = obj.trace.empty() ? nlohmann::ordered_json() : obj.trace[0]["objective"];
  j["objective_calibrated"] = obj.best;
  j["mean_entropy"] = {{"train_default", meanOf(train_def, false)}, {"train_calibrated", meanOf(train_cal, false)},
                       {"test_default", meanOf(test_def, false)}, {"test_calibrated", meanOf(test_cal, false)}};
  auto winJson = [](const std::vector<WindowResult>& d, const std::vector<WindowResult>& c) {
    nlohmann::ordered_json a = nlohmann::ordered_json::array();
    for (std::size_t i = 0; i < d.size(); ++i)
      a.push_back({{"scenario", d[i].scenario}, {"tracks", d[i].tracks_path}, {"start", d[i].window.start},
                   {"frames", d[i].window.frames}, {"agents", d[i].agents},
                   {"entropy_default", d[i].methods[0].entropy}, {"entropy_calibrated", c[i].methods[0].entropy},
                   {"ade_default", d[i].methods[0].ade}, {"ade_calibrated", c[i].methods[0].ade},
                   {"collisions_default", d[i].methods[0].collision_pairs},
                   {"collisions_calibrated", c[i].methods[0].collision_pairs}});
    return a;
  };
  j["train"] = winJson(train_def, train_cal);
  j["test"] = winJson(test_def, test_cal);
  j["trace"] = obj.trace;

  if (!opt.params_out.empty()) {
    const std::string comment = "autorvo calibrate (" + opt.objective +
                                " objective, " + std::to_string(obj.evals) + " evaluations): " + command_line;
    writeFileAtomic(opt.params_out, paramFileJson(calibrated, keys, comment));
  }
  if (!opt.out.empty()) {
    fs::create_directories(opt.out);
    writeFileAtomic((fs::path(opt.out) / "calibration.md").string(), md.str());
    writeFileAtomic((fs::path(opt.out) / "calibration.json").string(), j.dump(2) + "\n");
  }
  if (!opt.quiet) {
    std::cout << md.str();
    if (!opt.params_out.empty()) std::cout << "\nwrote " << opt.params_out << "\n";
  }
  return kOk;
}

}  // namespace arvo::cli
