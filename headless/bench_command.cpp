// `autorvo bench [--suite fig7|steps|orca|kernels|all]... [--csv FIG7.csv] [--json FILE]`
#include "engine/core/build_info.hpp"
#include "headless/bench_command.hpp"

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "autorvo/registry.hpp"
#include "engine/core/io.hpp"
#include "headless/bench_scenarios.hpp"
#include "headless/cli.hpp"


namespace arvo::cli {

namespace {

// Issue 22's targets for one AutoRVO update (Fig. 7, N = 5, M = 100, 1 s horizon).
constexpr double kFig7TargetUs = 15.0;            // CPU us on an idle machine
constexpr double kUpdateInOrcaStepsTarget = 5.0;  // ORCA agent-steps at 1,000 agents

}  // namespace

namespace {

using Json = nlohmann::ordered_json;
using bench::Timing;

struct Fit {
  double slope = 0.0, intercept = 0.0, r2 = 0.0;
};
Fit linearFit(const std::vector<double>& x, const std::vector<double>& y) {
  Fit f;
  const double n = static_cast<double>(x.size());
  if (x.size() < 2) return f;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    sx += x[k];
    sy += y[k];
    sxx += x[k] * x[k];
    sxy += x[k] * y[k];
  }
  const double den = n * sxx - sx * sx;
  if (den == 0.0) return f;
  f.slope = (n * sxy - sx * sy) / den;
  f.intercept = (sy - f.slope * sx) / n;
  const double mean = sy / n;
  double ss_tot = 0, ss_res = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    ss_tot += (y[k] - mean) * (y[k] - mean);
    const double r = y[k] - (f.intercept + f.slope * x[k]);
    ss_res += r * r;
  }
  f.r2 = ss_tot > 0.0 ? 1.0 - ss_res / ss_tot : 1.0;
  return f;
}

Json fitJson(const Fit& f, const char* slope_name) {
  return Json{{slope_name, f.slope}, {"intercept_us", f.intercept}, {"r2", f.r2}};
}

void ensureParent(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
}

// ---- Fig. 7
struct Fig7Row {
  const char* series;
  bench::Fig7Case c;
  Timing t;
  bench::Fig7Check check;
};

Json runFig7(const BenchCommands::Options& o, std::vector<Fig7Row>& rows) {
  const int repeats = o.quick ? 5 : o.repeats;
  const int inner = o.quick ? 5 : o.inner;
  auto measure = [&](const char* series, bench::Fig7Case c) {
    c.horizon = o.horizon;
    Fig7Row r{series, c, {}, {}};
    r.t = bench::timeFig7Update(c, repeats, inner, &r.check);
    rows.push_back(r);
    if (!o.quiet)
      std::printf("  %-2s N=%-2d M=%-3d (%2dx%-2d)  cpu %9.2f us [p10 %.2f, p90 %.2f]  wall %9.2f us  K=%d feasible %d/%d\n",
                  series, c.neighbours, c.samples(), c.grid_v, c.grid_phi, r.t.cpu_median,
                  r.t.cpu_p10, r.t.cpu_p90, r.t.median, r.check.neighbours_seen, r.check.feasible,
                  r.check.candidates);
  };
  if (!o.quiet)
    std::printf("Fig. 7: one AutoRVO update (us of thread CPU time and wall time, median of %d "
                "repeats of %d), horizon %.2g s\n", repeats, inner, o.horizon);
  for (int n = 1; n <= 10; ++n) measure("N", {n, 10, 10, o.horizon});
  const int grids[][2] = {{5, 5}, {5, 10}, {10, 10}, {10, 15}, {10, 20}, {15, 20}, {20, 20}};
  for (const auto& g : grids) measure("M", {5, g[0], g[1], o.horizon});

  std::vector<double> xn, yn, xm, ym;
  Json points = Json::array();
  for (const Fig7Row& r : rows) {
    (r.series[0] == 'N' ? xn : xm).push_back(r.series[0] == 'N' ? r.c.neighbours : r.c.samples());
    (r.series[0] == 'N' ? yn : ym).push_back(r.t.cpu_median);
    points.push_back(Json{{"series", r.series},
                          {"neighbours", r.c.neighbours},
                          {"samples", r.c.samples()},
                          {"grid_v", r.c.grid_v},
                          {"grid_phi", r.c.grid_phi},
                          {"candidates", r.check.candidates},
                          {"cpu_median_us", r.t.cpu_median},
                          {"cpu_p10_us", r.t.cpu_p10},
                          {"cpu_p90_us", r.t.cpu_p90},
                          {"median_us", r.t.median},
                          {"p10_us", r.t.p10},
                          {"p90_us", r.t.p90},
                          {"min_us", r.t.min},
                          {"neighbours_seen", r.check.neighbours_seen},
                          {"feasible", r.check.feasible}});
  }
  const Fit fn = linearFit(xn, yn), fm = linearFit(xm, ym);
  double at_target = 0.0;
  for (const Fig7Row& r : rows)
    if (r.series[0] == 'N' && r.c.neighbours == 5) at_target = r.t.cpu_median;
  if (!o.quiet) {
    std::printf("  fit vs N (M=100): %.3f us per neighbour + %.2f us (R^2 %.3f)\n", fn.slope,
                fn.intercept, fn.r2);
    std::printf("  fit vs M (N=5):   %.4f us per sample + %.2f us (R^2 %.3f)\n", fm.slope,
                fm.intercept, fm.r2);
    std::printf("  target N=5, M=100, 1 s: <= %.0f us (CPU, idle machine; issue 22) -> %.2f us (%s)\n",
                kFig7TargetUs, at_target, at_target <= kFig7TargetUs ? "met" : "not met");
  }
  return Json{{"horizon_s", o.horizon},
              {"repeats", repeats},
              {"updates_per_repeat", inner},
              {"points", points},
              {"fit_vs_neighbours", fitJson(fn, "us_per_neighbour")},
              {"fit_vs_samples", fitJson(fm, "us_per_sample")},
              {"update_us_at_N5_M100", at_target},
              {"target_us", kFig7TargetUs},
              {"target_met", at_target <= kFig7TargetUs}};
}

std::string fig7Csv(const std::vector<Fig7Row>& rows, double horizon) {
  std::ostringstream out;
  out << "series,neighbours,samples,grid_v,grid_phi,candidates,horizon_s,cpu_median_us,cpu_p10_us,"
         "cpu_p90_us,median_us,p10_us,p90_us,min_us,repeats,neighbours_seen,feasible\n";
  char buf[512];
  for (const Fig7Row& r : rows) {
    std::snprintf(buf, sizeof buf, "%s,%d,%d,%d,%d,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%zu,%d,%d\n",
                  r.series, r.c.neighbours, r.c.samples(), r.c.grid_v, r.c.grid_phi,
                  r.check.candidates, horizon, r.t.cpu_median, r.t.cpu_p10, r.t.cpu_p90,
                  r.t.median, r.t.p10, r.t.p90, r.t.min,
                  r.t.values.size(), r.check.neighbours_seen, r.check.feasible);
    out << buf;
  }
  return out.str();
}

// ---- Whole steps of dense mixed traffic
Json runSteps(const BenchCommands::Options& o) {
  const std::vector<int> agents = o.quick ? std::vector<int>{100, 400} : o.agents;
  const int steps = o.quick ? 2 : o.steps;
  const int warmup = o.quick ? 1 : o.warmup;
  if (!o.quiet)
    std::printf("Whole control steps (0.1 s = 3 integration steps), dense mixed traffic, autorvo\n");
  Json out = Json::array();
  for (int n : agents) {
    for (int th : o.threads) {
      const Scene scene = bench::denseMixScene(n, 1, "autorvo");
      World world = makeWorld(scene, th);
      world.setMethod(makeMethod("autorvo"));
      double decide_us = 0.0;
      const Timing t = bench::timeWorldSteps(world, warmup, steps, &decide_us);
      const double per_s = t.median > 0.0 ? 1000.0 / t.median : 0.0;
      const long rss = bench::residentKb();
      if (!o.quiet)
        std::printf("  %6d agents %d thread%s  wall %10.1f ms/step  %7.2f steps/s  cpu %10.1f ms/step  decision %8.1f us  shield %7.2f ms  RSS %.1f MB\n",
                    n, th, th == 1 ? " " : "s", t.median, per_s, t.cpu_median, decide_us,
                    world.lastResolveMicros() / 1000.0, rss / 1024.0);
      out.push_back(Json{{"agents", n},
                         {"threads", th},
                         {"timed_control_steps", steps},
                         {"median_ms_per_control_step", t.median},
                         {"p10_ms", t.p10},
                         {"p90_ms", t.p90},
                         {"cpu_median_ms_per_control_step", t.cpu_median},
                         {"control_steps_per_s", per_s},
                         {"realtime_factor", per_s * scene.control_interval},
                         {"mean_decision_us_last_step", decide_us},
                         // The safety shield's share of the last step (in the decision figure).
                         {"shield_ms_last_step", world.lastResolveMicros() / 1000.0},
                         {"rss_kb", rss}});
    }
  }
  return out;
}

// ---- ORCA on the cross scenario
Json runOrca(const BenchCommands::Options& o) {
  const std::vector<int> agents = o.quick ? std::vector<int>{100, 400} : o.orca_agents;
  const int steps = o.quick ? 50 : o.orca_steps;
  if (!o.quiet)
    std::printf("ORCA per agent-step, cross scenario (RVO2 Circle's radius, range, neighbours and "
                "horizons; preferred speed 2 m/s), %d steps, 1 thread (thread CPU time; wall time "
                "in the last column; the RVO2 marks are fixed figures from peers-performance.md: "
                "RVO2 itself side by side is scripts/rvo2_side_by_side)\n", steps);
  Json out = Json::array();
  for (int n : agents) {
    const Scene scene = bench::orcaCrossScene(n, 1);
    World world = makeWorld(scene, 1);
    world.setMethod(makeMethod("orca"));
    const Timing t = bench::timeWorldSteps(world, 0, steps, nullptr);
    double total_ms = 0.0, total_cpu_ms = 0.0;
    for (double v : t.values) total_ms += v;
    for (double v : t.cpu_values) total_cpu_ms += v;
    const double wall_us = 1000.0 * total_ms / (static_cast<double>(steps) * n);
    const double us = 1000.0 * total_cpu_ms / (static_cast<double>(steps) * n);
    const double median_us = 1000.0 * t.cpu_median / n;
    const double rvo2_hi = n <= 100 ? 1.1 : (n <= 1000 ? 1.6 : 2.0);
    if (!o.quiet)
      std::printf("  %6d agents  cpu %6.3f us/agent-step (mean), %6.3f (median step), wall %6.3f  RVO2 <= %.1f: %s\n",
                  n, us, median_us, wall_us, rvo2_hi, us <= rvo2_hi ? "met" : "not met");
    out.push_back(Json{{"agents", n},
                       {"steps", steps},
                       {"cpu_us_per_agent_step_mean", us},
                       {"cpu_us_per_agent_step_median_step", median_us},
                       {"wall_us_per_agent_step_mean", wall_us},
                       {"decision_us_last_step", world.lastMeanDecisionMicros()},
                       {"rvo2_us_upper", rvo2_hi},
                       {"target_met", us <= rvo2_hi}});
  }
  return out;
}

// ---- CTMAT kernels
template <class F>
double nsPerCall(F&& f, std::size_t calls_per_round, int rounds) {
  std::vector<double> v;
  for (int r = 0; r < rounds; ++r) {
    const double c0 = bench::threadCpuSeconds();
    f();
    v.push_back(1e9 * (bench::threadCpuSeconds() - c0) / static_cast<double>(calls_per_round));
  }
  return bench::summarise(v).median;
}

Json runKernels(const BenchCommands::Options& o) {
  const std::vector<AgentType> types = builtinTypes();
  const AgentType* car = nullptr;
  for (const AgentType& t : types)
    if (t.name == "car") car = &t;
  if (car == nullptr) throw std::runtime_error("bench: no built-in car type");
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> pos(-4.0, 4.0), ang(-kPi, kPi);
  constexpr std::size_t kPairs = 512;
  std::vector<PlacedShape> a(kPairs), b(kPairs);
  std::vector<PreparedShape> pa(kPairs), pb(kPairs);
  std::vector<Pose> poses(kPairs);
  const PreparedShape body = prepareShape(car->shape);
  for (std::size_t k = 0; k < kPairs; ++k) {
    const Pose p1{{pos(rng), pos(rng)}, ang(rng)}, p2{{pos(rng), pos(rng)}, ang(rng)};
    poses[k] = p1;
    a[k] = placeShape(car->shape, p1);
    b[k] = placeShape(car->shape, p2);
    placePrepared(body, p1, pa[k]);
    placePrepared(body, p2, pb[k]);
  }
  const int rounds = o.quick ? 5 : 31;
  volatile double sink = 0.0;
  Json out = Json::array();
  auto row = [&](const char* name, const char* what, double ns) {
    if (!o.quiet) std::printf("  %-34s %8.1f ns   %s\n", name, ns, what);
    out.push_back(Json{{"kernel", name}, {"ns_per_call", ns}, {"what", what}});
  };
  if (!o.quiet) std::printf("CTMAT kernels (ns of thread CPU time per call, median of %d rounds over %zu car pairs)\n",
                            rounds, kPairs);
  row("signedDistanceToTuple", "exact point-tuple, hypot",
      nsPerCall([&] { double s = 0; for (std::size_t k = 0; k < kPairs; ++k) s += signedDistanceToTuple(a[k].tuples[0], b[k].tuples[0].a.c); sink = s; }, kPairs, rounds));
  row("preparedSignedDistance", "prepared point-tuple, sqrt",
      nsPerCall([&] { double s = 0; for (std::size_t k = 0; k < kPairs; ++k) s += preparedSignedDistance(pa[k].t[0], pb[k].t[0].a); sink = s; }, kPairs, rounds));
  row("tupleSeparation", "exact tuple-tuple",
      nsPerCall([&] { double s = 0; for (std::size_t k = 0; k < kPairs; ++k) s += tupleSeparation(a[k].tuples[0], b[k].tuples[0]); sink = s; }, kPairs, rounds));
  row("preparedTupleSeparation", "prepared tuple-tuple",
      nsPerCall([&] { double s = 0; for (std::size_t k = 0; k < kPairs; ++k) s += preparedTupleSeparation(pa[k].t[0], pb[k].t[0]); sink = s; }, kPairs, rounds));
  row("tupleSignedDistance", "tuple-tuple with depth (hull of 4 discs)",
      nsPerCall([&] { double s = 0; for (std::size_t k = 0; k < kPairs; ++k) s += tupleSignedDistance(a[k].tuples[0], b[k].tuples[0]); sink = s; }, kPairs, rounds));
  row("shapeSeparation", "car-car, 5x5 tuples, broad phase",
      nsPerCall([&] { double s = 0; for (std::size_t k = 0; k < kPairs; ++k) s += shapeSeparation(a[k], b[k]); sink = s; }, kPairs, rounds));
  row("preparedShapeSeparation(need=inf)", "car-car, exact",
      nsPerCall([&] { double s = 0; for (std::size_t k = 0; k < kPairs; ++k) s += preparedShapeSeparation(pa[k], pb[k], 1e300); sink = s; }, kPairs, rounds));
  row("preparedShapeSeparation(need=0.05)", "car-car, filter query (margin 5 cm)",
      nsPerCall([&] { double s = 0; for (std::size_t k = 0; k < kPairs; ++k) s += preparedShapeSeparation(pa[k], pb[k], 0.05); sink = s; }, kPairs, rounds));
  PlacedShape tmp;
  row("placeShapeInto", "car, 5 tuples",
      nsPerCall([&] { for (std::size_t k = 0; k < kPairs; ++k) { placeShapeInto(car->shape, poses[k], tmp); } sink = tmp.bound.c.x; }, kPairs, rounds));
  PreparedShape ptmp;
  row("placePrepared", "car, 5 prepared tuples",
      nsPerCall([&] { for (std::size_t k = 0; k < kPairs; ++k) { placePrepared(body, poses[k], ptmp); } sink = ptmp.bound.c.x; }, kPairs, rounds));
  (void)sink;
  return out;
}

int benchRun(const BenchCommands::Options& o) {
  registerAll();
  std::set<std::string> suites;
  for (const std::string& s : o.suites) {
    if (s == "all") {
      suites.insert({"fig7", "steps", "orca", "kernels"});
    } else if (s == "fig7" || s == "steps" || s == "orca" || s == "kernels") {
      suites.insert(s);
    } else {
      throw UsageError("--suite: unknown suite '" + s + "' (expected fig7, steps, orca, kernels or all)");
    }
  }
  for (int n : o.agents)
    if (n < 1) throw UsageError("--agents: expected positive agent counts");
  for (int n : o.orca_agents)
    if (n < 1) throw UsageError("--orca-agents: expected positive agent counts");
  for (int t : o.threads)
    if (t < 1) throw UsageError("--threads: expected positive thread counts");
  if (!o.csv.empty() && !suites.count("fig7"))
    throw UsageError("--csv writes the Fig. 7 table: add --suite fig7");
  if (!o.orca_scenes.empty()) {
    std::filesystem::create_directories(o.orca_scenes);
    for (int n : o.orca_agents) {
      const std::string path = o.orca_scenes + "/orca-cross-" + std::to_string(n) + ".json";
      writeFileAtomic(path, sceneToJson(bench::orcaCrossScene(n, 1)));
      if (!o.quiet) std::printf("wrote %s\n", path.c_str());
    }
    return kOk;
  }

  Json root;
  root["machine"] = Json{{"cpu", cpuModel()},
                         {"hardware_threads", std::thread::hardware_concurrency()},
                         {"load_average_at_start", loadAverage()}};
  root["build"] = Json{{"version", buildVersion()},
                       {"build_type", buildType()},
                       {"compiler", __VERSION__}};
  root["quick"] = o.quick;
  if (!o.quiet)
    std::printf("autorvo bench  %s  build %s  %s, %u hardware threads, load %s\n",
                buildVersion(), buildType(), cpuModel().c_str(),
                std::thread::hardware_concurrency(), loadAverage().c_str());
  std::vector<Fig7Row> rows;
  if (suites.count("kernels")) root["kernels"] = runKernels(o);
  if (suites.count("fig7")) root["fig7"] = runFig7(o, rows);
  if (suites.count("orca")) root["orca_cross"] = runOrca(o);
  if (suites.count("steps")) root["steps"] = runSteps(o);
  // Issue 22's yardstick: one Fig. 7 update in ORCA agent-steps of the cross scenario at 1,000
  // agents, both from this run (the machine's load cancels out of the ratio).
  if (root.contains("fig7") && root.contains("orca_cross")) {
    for (const Json& row : root["orca_cross"]) {
      if (row["agents"].get<int>() != 1000) continue;
      const double orca_us = row["cpu_us_per_agent_step_mean"].get<double>();
      const double update_us = root["fig7"]["update_us_at_N5_M100"].get<double>();
      const double ratio = orca_us > 0.0 ? update_us / orca_us : 0.0;
      root["fig7_update_in_orca_agent_steps"] =
          Json{{"ratio", ratio}, {"orca_agents", 1000}, {"target", kUpdateInOrcaStepsTarget},
               {"target_met", ratio <= kUpdateInOrcaStepsTarget}};
      if (!o.quiet)
        std::printf("Fig. 7 update (N=5, M=100) / ORCA agent-step (1,000 agents), this run: %.1f "
                    "(target <= %.0f: %s)\n",
                    ratio, kUpdateInOrcaStepsTarget,
                    ratio <= kUpdateInOrcaStepsTarget ? "met" : "not met");
    }
  }
  root["peak_rss_kb"] = bench::peakResidentKb();

  const std::string json_path = o.json.empty() ? o.out_dir + "/bench.json" : o.json;
  ensureParent(json_path);
  writeFileAtomic(json_path, root.dump(2) + "\n");
  if (!o.quiet) std::printf("wrote %s\n", json_path.c_str());
  if (suites.count("fig7")) {
    const std::string csv_path = o.csv.empty() ? o.out_dir + "/fig7.csv" : o.csv;
    ensureParent(csv_path);
    writeFileAtomic(csv_path, fig7Csv(rows, o.horizon));
    if (!o.quiet) std::printf("wrote %s\n", csv_path.c_str());
  }
  return kOk;
}

}  // namespace

void BenchCommands::add(CLI::App& app) {
  cmd = app.add_subcommand(
      "bench", "measure update times (Fig. 7), whole steps, ORCA and kernels; table + JSON + CSV");
  cmd->add_option("--suite", opt.suites, "fig7, steps, orca, kernels or all (repeatable or comma list)")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--out", opt.out_dir, "folder for bench.json and fig7.csv")->capture_default_str();
  cmd->add_option("--json", opt.json, "JSON results file (default: OUT/bench.json)");
  cmd->add_option("--csv", opt.csv, "Fig. 7 CSV file (default: OUT/fig7.csv; needs --suite fig7)");
  cmd->add_option("--repeats", opt.repeats, "fig7: timed repeats per point")
      ->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--inner", opt.inner, "fig7: updates per repeat")
      ->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--horizon", opt.horizon, "fig7: autorvo.horizon (s)")
      ->capture_default_str()->check(CLI::Range(0.0, 10.0));
  cmd->add_option("--agents", opt.agents, "steps: dense-mix agent counts (comma list)")
      ->delimiter(',')->capture_default_str();
  cmd->add_option("--threads", opt.threads, "steps: decide-phase thread counts (comma list)")
      ->delimiter(',')->capture_default_str();
  cmd->add_option("--steps", opt.steps, "steps: timed control steps per case")
      ->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--warmup", opt.warmup, "steps: untimed control steps first")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  cmd->add_option("--orca-agents", opt.orca_agents, "orca: cross-scenario agent counts (comma list)")
      ->delimiter(',')->capture_default_str();
  cmd->add_option("--orca-steps", opt.orca_steps, "orca: timed steps")
      ->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--orca-scenes", opt.orca_scenes,
                  "write the cross scenes (orca-cross-N.json per --orca-agents) to this folder and "
                  "exit: the starts and goals RVO2 runs in scripts/rvo2_side_by_side");
  cmd->add_flag("--quick", opt.quick, "small sizes and few repeats (a smoke run, not a measurement)");
  cmd->add_flag("--quiet,-q", opt.quiet, "print nothing but errors");
}

int BenchCommands::dispatch() const {
  if (cmd == nullptr || !*cmd) return -1;
  return benchRun(opt);
}

}  // namespace arvo::cli
