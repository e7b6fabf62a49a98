// The held-out benchmark suite: plan (suite.json + plan.csv), one row per process, a local pool
// of row processes with progress, and the CLI of all four subcommands. Report: suite_report.cpp.
#include "headless/suite_command.hpp"

#include <fcntl.h>
#include <glob.h>
#include <spawn.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>
#include <thread>

#include "autorvo/registry.hpp"
#include "engine/core/build_info.hpp"
#include "engine/core/io.hpp"
#include "engine/data/scene_generator.hpp"
#include "engine/eval/suite.hpp"
#include "headless/cli.hpp"
#include "headless/csv_table.hpp"
#include "headless/suite_folder.hpp"

extern char** environ;

namespace fs = std::filesystem;
using ojson = nlohmann::ordered_json;

namespace arvo::cli {

namespace {

const char* const kCommandLine = "command line";

std::string joinComma(const std::vector<std::string>& v) {
  std::string out;
  for (const std::string& s : v) out += (out.empty() ? "" : ", ") + s;
  return out;
}

/// Checks key=value against the parameter table; appends an error naming `where` otherwise.
void checkSet(const std::string& kv, const std::string& where, std::vector<InputError>& errors) {
  const auto eq = kv.find('=');
  if (eq == std::string::npos || eq == 0) {
    errors.push_back(inputError(kCommandLine, where, "'" + kv + "' is not key=value"));
    return;
  }
  const std::string key = kv.substr(0, eq);
  if (!ParamTable::instance().find(key)) {
    errors.push_back(inputError(kCommandLine, where, "unknown parameter '" + key + "' (did you mean '" +
                                                         ParamTable::instance().nearest(key) + "'?)"));
    return;
  }
  ParamSet probe = ParamSet::defaults();
  if (auto e = probe.setFromString(key, kv.substr(eq + 1)))
    errors.push_back(inputError(kCommandLine, where, key + ": " + *e));
}

std::string knownMethods() {
  std::vector<std::string> names;
  for (const auto& m : MethodRegistry::instance().all()) names.push_back(m.name);
  return joinComma(names);
}

std::string knownFamilies() {
  std::vector<std::string> names;
  for (const GeneratorFamily& f : generatorFamilies()) names.push_back(f.name);
  return joinComma(names);
}

const GeneratorFamily* familyNamed(const std::string& name) {
  for (const GeneratorFamily& f : generatorFamilies())
    if (f.name == name) return &f;
  return nullptr;
}

/// Scene files named by paths or glob patterns, in the order given (each pattern sorted).
std::vector<std::string> expandScenes(const std::vector<std::string>& patterns, std::vector<InputError>& errors) {
  std::vector<std::string> files;
  std::set<std::string> seen;
  for (const std::string& pat : patterns) {
    glob_t g{};
    const int rc = ::glob(pat.c_str(), 0, nullptr, &g);
    std::vector<std::string> found;
    if (rc == 0)
      for (std::size_t i = 0; i < g.gl_pathc; ++i) found.emplace_back(g.gl_pathv[i]);
    globfree(&g);
    if (found.empty()) {
      errors.push_back(inputError(kCommandLine, "--scenes", "'" + pat + "' matches no file"));
      continue;
    }
    for (const std::string& f : found) {
      const std::string abs = fs::absolute(f).lexically_normal().string();
      if (seen.insert(abs).second) files.push_back(abs);
    }
  }
  return files;
}

/// The suite a Plan asks for: suite.json's parameters and the plan rows.
struct PlannedSuite {
  ojson parameters;
  std::vector<SuitePlanRow> rows;
  std::vector<std::uint64_t> seeds;
};

PlannedSuite planSuite(const SuiteCommands::Plan& o) {
  std::vector<InputError> errors;
  std::vector<std::string> families;
  if (o.families == "all") {
    for (const GeneratorFamily& f : generatorFamilies()) families.push_back(f.name);
  } else {
    for (const std::string& f : splitList(o.families)) {
      if (!familyNamed(f))
        errors.push_back(inputError(kCommandLine, "--families", "unknown family '" + f +
                                                                    "' (expected all or some of: " + knownFamilies() + ")"));
      else
        families.push_back(f);
    }
  }
  if (o.families.empty() && o.scenes.empty())
    throw UsageError("suite: give --families (all or a comma list; `autorvo generate --list`) and/or --scenes");
  const std::vector<std::string> scenes = expandScenes(o.scenes, errors);

  std::vector<std::uint64_t> seeds;
  if (!o.seeds.empty()) {
    try {
      seeds = suite::parseSeedRanges(o.seeds);
      std::sort(seeds.begin(), seeds.end());
    } catch (const std::invalid_argument& e) {
      errors.push_back(inputError(kCommandLine, "--seeds", e.what()));
    }
  } else if (!o.families.empty()) {
    throw UsageError("suite: --seeds A-B is required with --families (1-999 development, >= 1000 reporting)");
  }

  std::vector<suite::Variant> variants;
  const std::string methods = o.methods.empty() && o.variants.empty() ? "autorvo,cnd,orca" : o.methods;
  for (const std::string& m : splitList(methods)) {
    if (!MethodRegistry::instance().find(m))
      errors.push_back(inputError(kCommandLine, "--methods", "unknown method '" + m + "' (expected one of: " +
                                                                 knownMethods() + ")"));
    variants.push_back({m, m, {}});
  }
  for (const std::string& text : o.variants) {
    suite::Variant v;
    try {
      v = suite::parseVariant(text);
    } catch (const std::invalid_argument& e) {
      errors.push_back(inputError(kCommandLine, "--variant", e.what()));
      continue;
    }
    if (!MethodRegistry::instance().find(v.method))
      errors.push_back(inputError(kCommandLine, "--variant " + v.label,
                                  "unknown method '" + v.method + "' (expected one of: " + knownMethods() + ")"));
    for (const std::string& kv : v.sets) checkSet(kv, "--variant " + v.label, errors);
    variants.push_back(v);
  }
  for (const std::string& kv : o.sets) checkSet(kv, "--set", errors);
  if (o.density && !(std::isfinite(*o.density) && *o.density > 0.0))
    errors.push_back(inputError(kCommandLine, "--density", "expected a positive number of agents per 100 m^2"));
  if (o.duration && !(std::isfinite(*o.duration) && *o.duration > 0.0))
    errors.push_back(inputError(kCommandLine, "--duration", "expected a positive number of seconds"));
  try {
    parseNumberAssignments(o.mix);
  } catch (const std::invalid_argument& e) {
    errors.push_back(inputError(kCommandLine, "--mix", e.what()));
  }
  std::vector<std::pair<std::string, double>> knobs;
  for (const std::string& k : o.knobs) {
    try {
      const auto kv = parseNumberAssignments(k);
      knobs.insert(knobs.end(), kv.begin(), kv.end());
    } catch (const std::invalid_argument& e) {
      errors.push_back(inputError(kCommandLine, "--knob", e.what()));
    }
  }
  for (const auto& [name, value] : knobs) {
    (void)value;
    bool found = false;
    for (const std::string& f : families)
      for (const GeneratorKnob& kn : familyNamed(f)->knobs) found = found || kn.name == name;
    if (!found)
      errors.push_back(inputError(kCommandLine, "--knob", "no family of this suite has a knob '" + name +
                                                              "' (see `autorvo generate --list`)"));
  }
  if (!errors.empty()) throw InputErrors(std::move(errors));

  // Scene files: each must load now, and is fingerprinted so a row notices later edits.
  std::map<std::string, std::string> sha;
  for (const std::string& f : scenes) {
    const std::string text = readFile(f);
    parseScene(text, f, builtinTypes());
    sha[f] = sha256Hex(text);
  }

  suite::PlanRequest req;
  req.families = families;
  req.scene_files = scenes;
  req.seeds = seeds;
  req.variants = variants;
  std::vector<suite::PlanRow> plan;
  try {
    plan = suite::buildPlan(req);
  } catch (const std::invalid_argument& e) {
    throw InputErrors({inputError(kCommandLine, "--methods/--variant", e.what())});
  }

  PlannedSuite out;
  out.seeds = seeds;
  std::map<std::string, bool> checked;  // family -> its request was tried
  for (const suite::PlanRow& p : plan) {
    SuitePlanRow r;
    r.plan = p;
    if (p.family == suite::kFilesFamily) {
      r.scene_sha256 = sha[p.scene];
    } else {
      r.agents = o.agents.value_or(0);
      r.density = o.agents ? 0.0 : o.density.value_or(0.0);
      r.mix = o.mix;
      std::string ks;
      for (const auto& [name, value] : knobs)
        for (const GeneratorKnob& kn : familyNamed(p.family)->knobs)
          if (kn.name == name) ks += (ks.empty() ? "" : ",") + name + "=" + shortNumText(value);
      r.knobs = ks;
    }
    r.sets = o.sets;
    r.sets.insert(r.sets.end(), p.sets.begin(), p.sets.end());
    r.duration = o.duration;
    r.command = suiteReproduceCommand(r);
    // One generated scene per family proves the request (agents, density, mix, knobs) valid.
    if (p.family != suite::kFilesFamily && !checked[p.family]) {
      checked[p.family] = true;
      generateSceneJson(suiteGeneratorRequest(r));
    }
    out.rows.push_back(std::move(r));
  }

  ojson vs = ojson::array();
  for (const suite::Variant& v : variants) vs.push_back({{"label", v.label}, {"method", v.method}, {"sets", v.sets}});
  ojson ks = ojson::object();
  for (const auto& [name, value] : knobs) ks[name] = value;
  out.parameters = {{"families", families},
                    {"scenes", scenes},
                    {"seeds", suite::formatSeedRanges(seeds)},
                    {"variants", vs},
                    {"sets", o.sets},
                    {"agents", o.agents ? ojson(*o.agents) : ojson()},
                    {"density", o.density && !o.agents ? ojson(*o.density) : ojson()},
                    {"mix", o.mix},
                    {"knobs", ks},
                    {"duration", o.duration ? ojson(*o.duration) : ojson()},
                    {"keep_trajectories", o.keep_trajectories}};
  return out;
}

std::string planText(const PlannedSuite& s) {
  std::string csv = csvLine(suitePlanColumns());
  for (const SuitePlanRow& r : s.rows) csv += csvLine(r.fields());
  return csv;
}

/// First path at which two JSON values differ ("" when equal).
std::string firstDifference(const ojson& a, const ojson& b, const std::string& at = "") {
  if (a.is_object() && b.is_object()) {
    for (const auto& [k, v] : a.items()) {
      if (!b.contains(k)) return at + "/" + k;
      const std::string d = firstDifference(v, b[k], at + "/" + k);
      if (!d.empty()) return d;
    }
    for (const auto& [k, v] : b.items())
      if (!a.contains(k)) return at + "/" + k;
    return "";
  }
  return a == b ? "" : (at.empty() ? "/" : at);
}

/// Writes DIR/plan.csv and DIR/suite.json, or checks that DIR already holds this very suite.
/// Returns true when DIR held it already (a resumed run).
bool writePlan(const SuiteCommands::Plan& o, const PlannedSuite& s, const std::string& command_line) {
  const std::string text = planText(s);
  const fs::path dir(o.out);
  const fs::path meta_path = dir / "suite.json";
  std::error_code ec;
  if (fs::exists(meta_path, ec)) {
    const SuiteFolder old = loadSuiteFolder(o.out);
    const std::string diff = firstDifference(old.meta.value("parameters", ojson()), s.parameters);
    if (!diff.empty()) {
      const ojson was = old.meta["parameters"].contains(ojson::json_pointer(diff))
                            ? old.meta["parameters"][ojson::json_pointer(diff)] : ojson();
      const ojson now = s.parameters.contains(ojson::json_pointer(diff)) ? s.parameters[ojson::json_pointer(diff)]
                                                                        : ojson();
      throw InputErrors({inputError(meta_path.string(), "/parameters" + diff,
                                    "this folder holds a suite planned differently (was " + was.dump() + ", now " +
                                        now.dump() + "); use another --out, or remove the folder")});
    }
    for (std::size_t k = 0; k < s.rows.size() || k < old.rows.size(); ++k) {
      if (k < s.rows.size() && k < old.rows.size() && old.lines[k] == csvLine(s.rows[k].fields())) continue;
      std::string what = "has " + std::to_string(old.rows.size()) + " rows, this build plans " +
                         std::to_string(s.rows.size());
      if (k < s.rows.size() && k < old.rows.size()) {
        const std::vector<std::string> a = old.rows[k].fields(), b = s.rows[k].fields();
        std::size_t c = 0;
        while (c < a.size() && a[c] == b[c]) ++c;
        const std::string col = suitePlanColumns()[c];
        what = "row " + std::to_string(k) + " differs in " + col + " (was '" + a[c] + "', now '" + b[c] + "')" +
               (col == "scene_sha256" ? ": the scene file changed since the suite was planned"
                                      : ": the generator or the plan format changed");
      }
      throw InputErrors({inputError((dir / "plan.csv").string(), "", what + "; use another --out")});
    }
    if (old.meta.value("version", std::string()) != buildVersion())
      std::cerr << "autorvo: warning: " << o.out << " was planned by autorvo " << old.meta.value("version", std::string("?"))
                << ", this is " << buildVersion() << "; rows already done are kept (the report flags mixed builds)\n";
    return true;
  }
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw InputErrors({inputError(o.out, "", "exists and is not a folder")});
  if (fs::is_directory(dir, ec) && !fs::is_empty(dir, ec))
    throw InputErrors({inputError(o.out, "", "is not a suite folder (no suite.json) and not empty; use an empty "
                                             "or new folder")});
  fs::create_directories(dir / "rows");
  const ojson meta = {{"format", "autorvo-suite"},
                      {"format_version", 1},
                      {"parameters", s.parameters},
                      {"seed_policy", suite::seedPolicyName(suite::seedPolicy(s.seeds))},
                      {"rows", s.rows.size()},
                      {"plan_sha256", sha256Hex(text)},
                      {"version", buildVersion()},
                      {"build_type", buildType()},
                      {"command", command_line}};
  writeFileAtomic((dir / "plan.csv").string(), text);
  writeFileAtomic(meta_path.string(), meta.dump(2) + "\n");
  return false;
}

double processCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// True when DIR/rows/K holds a finished run of exactly this plan line.
bool rowDone(const SuiteFolder& f, long k) {
  const fs::path d = suiteRowDir(f.dir, k);
  std::error_code ec;
  if (!fs::is_regular_file(d / "row.json", ec) || !fs::is_regular_file(d / "metrics.json", ec)) return false;
  try {
    const ojson r = ojson::parse(readFile((d / "row.json").string()));
    return r.value("exit_code", -1) == 0 && r.value("plan_line", std::string()) == f.lines[static_cast<std::size_t>(k)];
  } catch (const std::exception&) {
    return false;
  }
}

int suiteRow(const SuiteCommands::Row& o, const std::string& command_line) {
  const SuiteFolder f = loadSuiteFolder(o.dir);
  if (o.row < 0 || o.row >= static_cast<long>(f.rows.size()))
    throw InputErrors({inputError((fs::path(o.dir) / "plan.csv").string(), "",
                                  "no row " + std::to_string(o.row) + " (the plan has rows 0.." +
                                      std::to_string(static_cast<long>(f.rows.size()) - 1) + ")")});
  const SuitePlanRow& r = f.rows[static_cast<std::size_t>(o.row)];
  const fs::path dir = suiteRowDir(o.dir, o.row);
  fs::create_directories(dir);
  fs::remove(dir / "row.json");  // not done until it is written again
  const bool keep = o.keep_trajectories || f.meta["parameters"].value("keep_trajectories", false);
  if (!keep) fs::remove(dir / "trajectories.csv");

  ojson row{{"format", "autorvo-suite-row"},
            {"format_version", 1},
            {"row", o.row},
            {"family", r.plan.family},
            {"scene_file", r.plan.scene},
            {"seed", r.plan.seed},
            {"label", r.plan.label},
            {"method", r.plan.method},
            {"sets", r.sets},
            {"plan_line", f.lines[static_cast<std::size_t>(o.row)]},
            {"version", buildVersion()},
            {"build_type", buildType()},
            {"cpu_model", cpuModel()},
            {"cores", std::thread::hardware_concurrency()},
            {"threads", 1},
            {"command", command_line}};
  auto finish = [&](int rc, const std::string& error) {
    row["exit_code"] = rc;
    row["error"] = error;
    writeFileAtomic((dir / "row.json").string(), row.dump(2) + "\n");
  };
  int rc = kOk;
  try {
    const std::string scene_path = (dir / "scene.json").string();
    std::string text;
    if (r.plan.family == suite::kFilesFamily) {
      text = readFile(r.plan.scene);
      if (sha256Hex(text) != r.scene_sha256)
        throw InputErrors({inputError(r.plan.scene, "", "changed since the suite was planned (SHA-256 differs); "
                                                        "plan a new suite to run the new version")});
    } else {
      text = generateSceneJson(suiteGeneratorRequest(r));
    }
    writeFileAtomic(scene_path, text);

    RunOptions ro;
    ro.scene.scene_path = scene_path;
    ro.scene.method = r.plan.method;
    if (r.plan.family == suite::kFilesFamily && r.plan.seed > 0) ro.scene.seed = r.plan.seed;
    ro.scene.duration = r.duration;
    ro.scene.sets = r.sets;
    ro.scene.threads = 1;  // the suite's parallelism is one process per row
    ro.out_dir = dir.string();
    ro.write_trajectories = keep;
    ro.quiet = true;
    ro.progress = !o.quiet;  // `suite run` starts its rows with --quiet: its own line only
    const double cpu0 = processCpuSeconds();
    rc = runCommand(ro, command_line);
    row["cpu_s"] = processCpuSeconds() - cpu0;
    row["load_average"] = loadAverage();  // the machine's, as the row ends: wall times depend on it

    const ojson metrics = ojson::parse(readFile((dir / "metrics.json").string()));
    std::map<AgentId, ojson> arrival;
    for (const ojson& a : metrics.value("arrivals", ojson::array())) arrival[a.value("id", AgentId{-1})] = a.value("t", ojson());
    const Scene scene = loadScene(scene_path, builtinTypes());
    row["scene_name"] = scene.name;
    row["obstacles"] = scene.obstacles.size();
    ojson agents = ojson::array();
    const std::vector<suite::FreeFlow> free = suite::freeFlowTimes(scene);
    for (std::size_t i = 0; i < free.size(); ++i)
      agents.push_back({{"id", free[i].id},
                        {"type", scene.agents[i].type},
                        {"path_m", free[i].path_m},
                        {"free_flow_s", free[i].time_s},
                        {"arrival_s", arrival.count(free[i].id) ? arrival[free[i].id] : ojson()}});
    row["per_agent"] = std::move(agents);
    finish(rc, rc == kOk ? "" : "autorvo run exited " + std::to_string(rc) + " (non-finite state; outputs kept)");
  } catch (const InputErrors& e) {
    std::string msg;
    for (const InputError& err : e.errors()) msg += (msg.empty() ? "" : "; ") + err.format();
    finish(kInvalidInput, msg);
    throw;
  } catch (const std::exception& e) {
    finish(kRuntimeFailure, e.what());
    throw;
  }
  if (!o.quiet)
    std::printf("row %ld: %s seed %s %s -> %s (exit %d)\n", o.row, r.plan.family.c_str(),
                r.plan.seed ? std::to_string(r.plan.seed).c_str() : "(scene's)", r.plan.label.c_str(),
                dir.string().c_str(), rc);
  return rc;
}

std::string selfExe() {
  char buf[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) throw std::runtime_error("cannot find this executable (/proc/self/exe)");
  buf[n] = '\0';
  return buf;
}

std::string minutes(double s) {
  char b[32];
  if (!std::isfinite(s) || s < 0) return "?";
  const long t = std::lround(s);
  if (t >= 3600)
    std::snprintf(b, sizeof b, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  else
    std::snprintf(b, sizeof b, "%ldm%02lds", t / 60, t % 60);
  return b;
}

/// Runs the rows not done yet, at most `jobs` processes at once; returns the rows that failed.
std::vector<std::pair<long, int>> runRows(const SuiteFolder& f, int jobs, bool quiet, int& skipped) {
  const std::string exe = selfExe();
  std::vector<long> todo;
  skipped = 0;
  for (long k = 0; k < static_cast<long>(f.rows.size()); ++k) {
    if (rowDone(f, k))
      ++skipped;
    else
      todo.push_back(k);
  }
  const bool progress = !quiet && isatty(STDOUT_FILENO) && isatty(STDERR_FILENO);
  const std::size_t total = f.rows.size();
  const auto t0 = std::chrono::steady_clock::now();
  std::map<pid_t, long> running;
  std::vector<std::pair<long, int>> failed;
  std::size_t next = 0, finished = 0;
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  auto draw = [&] {
    if (!progress) return;
    const double el = elapsed();
    const double eta = finished > 0 ? el / static_cast<double>(finished) * static_cast<double>(todo.size() - finished)
                                    : std::nan("");
    std::fprintf(stderr, "\rsuite: %zu/%zu rows done (%d skipped, %zu failed), %zu running, %s elapsed, ETA %s   ",
                 static_cast<std::size_t>(skipped) + finished, total, skipped, failed.size(), running.size(),
                 minutes(el).c_str(), minutes(eta).c_str());
    std::fflush(stderr);
  };
  if (!quiet)
    std::printf("suite: %zu rows, %d already done, %zu to run, %d at once\n", total, skipped, todo.size(), jobs);
  std::fflush(stdout);
  auto last_draw = std::chrono::steady_clock::now();
  bool redraw = true;
  while (next < todo.size() || !running.empty()) {
    while (next < todo.size() && static_cast<int>(running.size()) < jobs) {
      const long k = todo[next++];
      const fs::path d = suiteRowDir(f.dir, k);
      std::error_code ec;
      fs::create_directories(d, ec);
      const std::string log = (d / "log.txt").string();
      const std::string row_text = std::to_string(k);
      std::vector<std::string> args{exe, "suite", "row", f.dir, "--row", row_text, "--quiet"};
      std::vector<char*> argv;
      for (std::string& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      posix_spawn_file_actions_t fa;
      posix_spawn_file_actions_init(&fa);
      posix_spawn_file_actions_addopen(&fa, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
      posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
      pid_t pid = 0;
      const int err = ec ? ec.value() : posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ);
      posix_spawn_file_actions_destroy(&fa);
      if (err != 0) {  // this row cannot even start (its folder or log): the others still run
        failed.emplace_back(k, 127);
        ++finished;
        redraw = true;
        if (!quiet)
          std::fprintf(stderr, "%ssuite: row %ld could not start (%s: %s)\n", progress ? "\n" : "", k,
                       d.string().c_str(), std::strerror(err));
        continue;
      }
      running[pid] = k;
    }
    if (redraw) {  // after the refill, so "running" counts the rows just started
      draw();
      redraw = false;
      last_draw = std::chrono::steady_clock::now();
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid > 0 && running.count(pid)) {
      const long k = running[pid];
      running.erase(pid);
      ++finished;
      const int rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
      if (rc != 0) {
        failed.emplace_back(k, rc);
        if (!quiet) {
          if (progress) std::fprintf(stderr, "\n");
          std::fprintf(stderr, "suite: row %ld failed (exit %d); see %s\n", k, rc,
                       (fs::path(suiteRowDir(f.dir, k)) / "log.txt").string().c_str());
        }
      }
      redraw = true;
      continue;
    }
    if (pid < 0 && running.empty()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (std::chrono::steady_clock::now() - last_draw > std::chrono::seconds(1)) {
      draw();
      last_draw = std::chrono::steady_clock::now();
    }
  }
  if (redraw) draw();
  if (progress) std::fprintf(stderr, "\n");
  if (!quiet)
    std::printf("suite: ran %zu rows in %s wall (%zu failed)\n", finished, minutes(elapsed()).c_str(), failed.size());
  return failed;
}

void printPlanned(const SuiteCommands::Plan& o, const PlannedSuite& s, bool resumed) {
  if (o.quiet) return;
  const long n = static_cast<long>(s.rows.size());
  std::printf("%s %s/plan.csv: %ld rows (0..%ld), seeds %s (%s)\n", resumed ? "kept" : "wrote", o.out.c_str(), n,
              n - 1, s.seeds.empty() ? "of the scene files" : suite::formatSeedRanges(s.seeds).c_str(),
              suite::seedPolicyName(suite::seedPolicy(s.seeds)));
}

int suitePlan(const SuiteCommands::Plan& o, const std::string& command_line) {
  const PlannedSuite s = planSuite(o);
  const bool resumed = writePlan(o, s, command_line);
  printPlanned(o, s, resumed);
  if (!o.quiet)
    std::printf("run the rows: autorvo suite row %s --row K (K = 0..%zu; GNU parallel or a Slurm array, README.md), "
                "then autorvo suite report %s\n",
                o.out.c_str(), s.rows.size() - 1, o.out.c_str());
  return kOk;
}

int suiteRun(const SuiteCommands& c) {
  const SuiteCommands::Plan& o = c.plan;
  const PlannedSuite s = planSuite(o);
  const bool resumed = writePlan(o, s, c.command_line);
  printPlanned(o, s, resumed);
  const SuiteFolder f = loadSuiteFolder(o.out);
  const int jobs = c.run.jobs > 0 ? c.run.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  int skipped = 0;
  const auto failed = runRows(f, jobs, o.quiet, skipped);
  int rc = kOk;
  if (!c.run.no_report) rc = suiteReport(o.out, "", o.quiet);
  if (!failed.empty()) {
    std::string list;
    for (const auto& [k, code] : failed) list += (list.empty() ? "" : ", ") + std::to_string(k) + " (exit " + std::to_string(code) + ")";
    std::fprintf(stderr, "suite: %zu of %zu rows failed: %s; rerun the same command to retry them\n", failed.size(),
                 f.rows.size(), list.c_str());
    return kRuntimeFailure;
  }
  return rc;
}

void addPlanOptions(CLI::App* cmd, SuiteCommands::Plan& p) {
  cmd->add_option("--families", p.families, "all, or a comma list of generator families (autorvo generate --list)");
  cmd->add_option("--scenes", p.scenes, "scene files or glob patterns: the pseudo-family \"files\"")->expected(1, -1);
  cmd->add_option("--seeds", p.seeds, "seed ranges A-B[,C-D]: 1-999 development, >= 1000 reporting only");
  cmd->add_option("--methods", p.methods, "comma list of methods (default autorvo,cnd,orca unless --variant)");
  cmd->add_option("--variant", p.variants, "LABEL=METHOD[,key=value...]: a labelled method with overrides (repeatable)");
  cmd->add_option("--set", p.sets, "override a parameter in every row, key=value (repeatable)");
  auto* agents = cmd->add_option("--agents", p.agents, "agents per generated scene")->check(CLI::Range(1, 100000));
  auto* density = cmd->add_option("--density", p.density, "agents per 100 m^2 of the conflict zone of generated scenes");
  agents->excludes(density);
  cmd->add_option("--mix", p.mix, "type shares of generated scenes, e.g. car=0.3,tricycle=0.2,bicycle=0.2,pedestrian=0.3");
  cmd->add_option("--knob", p.knobs, "generator knob name=value for the families that have it (repeatable)");
  cmd->add_option("--duration", p.duration, "simulated seconds of every row; default: each scene's");
  cmd->add_flag("--keep-trajectories", p.keep_trajectories, "keep each row's trajectories.csv (disk: MBs per row)");
  cmd->add_option("--out", p.out, "suite folder")->required();
  cmd->add_flag("--quiet,-q", p.quiet, "print nothing but errors");
}

}  // namespace

void SuiteCommands::add(CLI::App& app, const std::string& line) {
  command_line = line;
  suite_cmd = app.add_subcommand("suite", "held-out benchmark suite: plan, run rows in parallel, report (docs/suite.md)");
  suite_cmd->require_subcommand(1);
  plan_cmd = suite_cmd->add_subcommand("plan", "write DIR/plan.csv and DIR/suite.json (rows for GNU parallel or Slurm)");
  addPlanOptions(plan_cmd, plan);
  run_cmd = suite_cmd->add_subcommand("run", "plan, run every row not yet done (one process each), report");
  addPlanOptions(run_cmd, plan);
  run_cmd->add_option("--jobs,-j", run.jobs, "rows at once; 0 = all cores")->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  run_cmd->add_flag("--no-report", run.no_report, "leave out `suite report` at the end");
  row_cmd = suite_cmd->add_subcommand("row", "run one row of a suite folder into DIR/rows/K");
  row_cmd->add_option("dir", row.dir, "suite folder")->required();
  row_cmd->add_option("--row", row.row, "row number (0-based; $SLURM_ARRAY_TASK_ID or {} of GNU parallel)")
      ->required()->check(CLI::NonNegativeNumber);
  row_cmd->add_flag("--keep-trajectories", row.keep_trajectories, "write trajectories.csv for this row");
  row_cmd->add_flag("--quiet,-q", row.quiet, "print nothing but errors");
  report_cmd = suite_cmd->add_subcommand("report", "aggregate DIR/rows into report.md, report.csv, report.json, plots");
  report_cmd->add_option("dir", report.dir, "suite folder")->required();
  report_cmd->add_option("--out", report.out, "report folder; default DIR/report");
  report_cmd->add_flag("--quiet,-q", report.quiet, "print nothing but errors");
}

int SuiteCommands::dispatch() const {
  if (!suite_cmd || !*suite_cmd) return -1;
  if (*plan_cmd) return suitePlan(plan, command_line);
  if (*run_cmd) return suiteRun(*this);
  if (*row_cmd) return suiteRow(row, command_line);
  if (*report_cmd) return suiteReport(report.dir, report.out, report.quiet);
  return kUsage;
}

}  // namespace arvo::cli
