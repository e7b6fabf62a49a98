// Parameter sweeps: plan (grid -> jobs.csv), run (one row, one process), collect (-> results.csv).
#include "headless/sweep_command.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "engine/core/io.hpp"
#include "engine/data/param_file.hpp"
#include "engine/core/scene.hpp"
#include "headless/cli.hpp"
#include "headless/csv_table.hpp"
#include "headless/evaluate_command.hpp"

namespace fs = std::filesystem;
using ojson = nlohmann::ordered_json;

namespace arvo::cli {

namespace {

// Fixed columns of jobs.csv; the grid's parameter names follow them.
const std::vector<std::string> kFixed{"row", "command", "target", "windows", "method", "seed",
                                      "duration", "ensemble", "iterations", "params"};

InputError err(const std::string& file, const std::string& pointer, const std::string& msg, int line = 0) {
  return inputError(file, pointer, msg, line);
}

/// Paths in the grid are relative to the grid file.
std::string relTo(const fs::path& base_dir, const std::string& p) {
  if (p.empty() || fs::path(p).is_absolute()) return p;
  return (base_dir / p).lexically_normal().string();
}

int planRun(const SweepCommands::Plan& o) {
  const std::string text = readFile(o.grid);
  ojson g;
  try {
    g = ojson::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputErrors({err(o.grid, "", std::string("invalid JSON: ") + e.what())});
  }
  std::vector<InputError> errors;
  if (!g.is_object()) throw InputErrors({err(o.grid, "", "expected a JSON object")});
  static const std::set<std::string> known{"$comment", "command", "scene", "tracks", "windows",
                                           "method", "seeds", "duration", "ensemble", "iterations",
                                           "params", "grid"};
  for (const auto& [k, v] : g.items())
    if (!known.count(k))
      errors.push_back(err(o.grid, "/" + k, "unknown key (expected one of: command, scene, tracks, "
                                            "windows, method, seeds, duration, ensemble, iterations, params, grid)"));
  const std::string command = g.value("command", std::string(g.contains("tracks") ? "evaluate" : "run"));
  if (command != "run" && command != "evaluate")
    errors.push_back(err(o.grid, "/command", "expected \"run\" or \"evaluate\""));
  const fs::path dir = fs::path(o.grid).parent_path();
  auto str = [&](const char* key, const std::string& def) -> std::string {
    if (!g.contains(key)) return def;
    if (!g[key].is_string()) {
      errors.push_back(err(o.grid, std::string("/") + key, "expected a string"));
      return def;
    }
    return g[key].get<std::string>();
  };
  auto num = [&](const char* key, double lo) -> std::string {
    if (!g.contains(key)) return "";
    if (!g[key].is_number() || g[key].get<double>() < lo) {
      errors.push_back(err(o.grid, std::string("/") + key, "expected a number >= " + numText(lo)));
      return "";
    }
    return numText(g[key].get<double>());
  };
  const std::string target = relTo(dir, command == "run" ? str("scene", "") : str("tracks", ""));
  if (target.empty())
    errors.push_back(err(o.grid, command == "run" ? "/scene" : "/tracks",
                         command == "run" ? "a run sweep needs \"scene\": a scene JSON file"
                                          : "an evaluate sweep needs \"tracks\": a tracks CSV"));
  const std::string windows = command == "evaluate" ? str("windows", "auto:1") : "";
  const std::string method = str("method", command == "evaluate" ? "autorvo" : "");
  const std::string duration = num("duration", 0.0);
  const std::string ensemble = num("ensemble", 2.0), iterations = num("iterations", 1.0);
  const std::string params = relTo(dir, str("params", ""));
  std::vector<std::string> seeds;
  if (g.contains("seeds")) {
    if (!g["seeds"].is_array() || g["seeds"].empty())
      errors.push_back(err(o.grid, "/seeds", "expected a non-empty array of seeds"));
    else
      for (std::size_t i = 0; i < g["seeds"].size(); ++i) {
        const ojson& s = g["seeds"][i];
        if (!s.is_number_unsigned())
          errors.push_back(err(o.grid, "/seeds/" + std::to_string(i), "expected a non-negative integer"));
        else
          seeds.push_back(std::to_string(s.get<std::uint64_t>()));
      }
  } else {
    seeds.push_back("1");
  }
  std::vector<std::string> keys;
  std::vector<std::vector<std::string>> values;
  if (!g.contains("grid") || !g["grid"].is_object()) {
    errors.push_back(err(o.grid, "/grid", "expected an object: parameter name -> array of values"));
  } else {
    ParamSet probe = ParamSet::defaults();
    for (const auto& [k, arr] : g["grid"].items()) {
      const std::string ptr = "/grid/" + k;
      if (!ParamTable::instance().find(k)) {
        errors.push_back(err(o.grid, ptr, "unknown parameter (did you mean '" + ParamTable::instance().nearest(k) + "'?)"));
        continue;
      }
      if (!arr.is_array() || arr.empty()) {
        errors.push_back(err(o.grid, ptr, "expected a non-empty array of values"));
        continue;
      }
      std::vector<std::string> vs;
      for (std::size_t i = 0; i < arr.size(); ++i) {
        const ojson& v = arr[i];
        const std::string t = v.is_string() ? v.get<std::string>()
                              : v.is_boolean() ? std::string(v.get<bool>() ? "true" : "false")
                              : v.is_number() ? numText(v.get<double>()) : std::string();
        if (t.empty()) {
          errors.push_back(err(o.grid, ptr + "/" + std::to_string(i), "expected a number, boolean or string"));
          continue;
        }
        if (auto e = probe.setFromString(k, t)) errors.push_back(err(o.grid, ptr + "/" + std::to_string(i), *e));
        vs.push_back(t);
      }
      keys.push_back(k);
      values.push_back(vs);
    }
  }
  if (!errors.empty()) throw InputErrors(std::move(errors));

  std::vector<std::string> header = kFixed;
  header.insert(header.end(), keys.begin(), keys.end());
  std::string csv = csvLine(header);
  std::vector<std::size_t> idx(keys.size(), 0);
  long row = 0;
  for (bool done = false; !done;) {
    for (const std::string& seed : seeds) {
      std::vector<std::string> f{std::to_string(row++), command, target, windows, method, seed,
                                 duration, ensemble, iterations, params};
      for (std::size_t i = 0; i < keys.size(); ++i) f.push_back(values[i][idx[i]]);
      csv += csvLine(f);
    }
    // Odometer over the grid, last key fastest.
    done = true;
    for (std::size_t i = keys.size(); i-- > 0;) {
      if (++idx[i] < values[i].size()) {
        done = false;
        break;
      }
      idx[i] = 0;
    }
  }
  writeFileAtomic(o.out, csv);
  if (!o.quiet)
    std::printf("wrote %s: %ld jobs (rows 0..%ld), %zu grid parameters x %zu seeds\n", o.out.c_str(), row,
                row - 1, keys.size(), seeds.size());
  return kOk;
}

using JobsFile = CsvTable;

JobsFile readJobs(const std::string& path) {
  return readCsvTable(path, kFixed, "a jobs file from `autorvo sweep plan`");
}

int runRow(const SweepCommands::Run& o, const std::string& command_line) {
  const JobsFile jobs = readJobs(o.jobs);
  const std::vector<std::string>* f = nullptr;
  for (const auto& r : jobs.rows)
    if (r[0] == std::to_string(o.row)) f = &r;
  if (!f)
    throw InputErrors({err(o.jobs, "", "no row " + std::to_string(o.row) + " (the file has rows 0.." +
                                           std::to_string(static_cast<long>(jobs.rows.size()) - 1) + ")")});
  const auto& r = *f;
  std::vector<std::string> sets;
  ojson values = ojson::object();
  for (std::size_t i = kFixed.size(); i < jobs.header.size(); ++i) {
    sets.push_back(jobs.header[i] + "=" + r[i]);
    values[jobs.header[i]] = r[i];
  }
  fs::create_directories(o.out);
  int rc = kOk;
  if (r[1] == "run") {
    RunOptions ro;
    ro.scene.scene_path = r[2];
    ro.scene.method = r[4];
    ro.scene.seed = std::stoull(r[5]);
    if (!r[6].empty()) ro.scene.duration = std::stod(r[6]);
    ro.scene.sets = sets;
    ro.scene.params_file = r[9];
    ro.scene.threads = std::max(1, o.threads);
    ro.out_dir = o.out;
    ro.quiet = true;
    ro.progress = !o.quiet;
    rc = runCommand(ro, command_line);
  } else if (r[1] == "evaluate") {
    EvaluateCommands::Options eo;
    eo.tracks = {r[2]};
    eo.windows = r[3];
    eo.methods = r[4];
    eo.seed = std::stoull(r[5]);
    if (!r[7].empty()) eo.ensemble = static_cast<int>(std::stod(r[7]));
    if (!r[8].empty()) eo.iterations = static_cast<int>(std::stod(r[8]));
    eo.params_file = r[9];
    eo.sets = sets;
    eo.threads = std::max(1, o.threads);
    eo.out = o.out;
    eo.quiet = true;
    eo.progress = !o.quiet;
    rc = evaluateRun(eo, command_line);
  } else {
    throw InputErrors({err(o.jobs, "", "row " + r[0] + ": unknown command '" + r[1] + "'")});
  }
  const ojson job{{"format", "autorvo-sweep-job"}, {"row", o.row},  {"command", r[1]},
                  {"target", r[2]},               {"seed", r[5]},   {"values", values},
                  {"exit_code", rc},              {"cli", command_line}};
  writeFileAtomic((fs::path(o.out) / "job.json").string(), job.dump(2) + "\n");
  if (!o.quiet) std::printf("row %ld: %s %s -> %s (exit %d)\n", o.row, r[1].c_str(), r[2].c_str(), o.out.c_str(), rc);
  return rc;
}

int collectRun(const SweepCommands::Collect& o) {
  std::error_code ec;
  if (!fs::is_directory(o.dir, ec)) throw InputErrors({err(o.dir, "", "not a directory")});
  struct Item {
    long row;
    std::map<std::string, std::string> cols;
  };
  std::vector<Item> items;
  std::vector<std::string> param_cols, metric_cols;
  auto addCol = [](std::vector<std::string>& cols, const std::string& c) {
    if (std::find(cols.begin(), cols.end(), c) == cols.end()) cols.push_back(c);
  };
  int missing = 0;
  for (const auto& entry : fs::directory_iterator(o.dir)) {
    if (!entry.is_directory()) continue;
    const fs::path job_path = entry.path() / "job.json";
    Item it;
    try {
      it.row = std::stol(entry.path().filename().string());
    } catch (const std::exception&) {
      continue;  // not a row folder
    }
    if (!fs::is_regular_file(job_path)) {
      it.cols["status"] = "missing";
      ++missing;
      items.push_back(it);
      continue;
    }
    ojson job;
    try {
      job = ojson::parse(readFile(job_path.string()));
    } catch (const nlohmann::json::parse_error& e) {
      throw InputErrors({err(job_path.string(), "", std::string("invalid JSON: ") + e.what())});
    }
    it.cols["status"] = job.value("exit_code", -1) == 0 ? "ok" : "failed";
    it.cols["seed"] = job.value("seed", std::string());
    for (const auto& [k, v] : job["values"].items()) {
      it.cols[k] = v.get<std::string>();
      addCol(param_cols, k);
    }
    auto put = [&](const std::string& k, const ojson& v) {
      if (v.is_null()) return;
      it.cols[k] = v.is_number_float() ? numText(v.get<double>()) : v.dump();
      addCol(metric_cols, k);
    };
    if (job.value("command", std::string()) == "run") {
      const fs::path mp = entry.path() / "metrics.json";
      if (fs::is_regular_file(mp)) {
        const ojson m = ojson::parse(readFile(mp.string()));
        for (const char* k : {"agents", "collision_pairs", "obstacle_collisions", "max_penetration_m",
                              "min_separation_m", "reached_goal", "reached_goal_ever", "gridlocked",
                              "kinematic_violations", "mean_update_us", "wall_s"})
          if (m.contains(k)) put(k, m[k]);
      }
    } else {
      const fs::path ep = entry.path() / "evaluation.json";
      if (fs::is_regular_file(ep)) {
        const ojson e = ojson::parse(readFile(ep.string()));
        std::map<std::string, std::array<double, 5>> acc;  // entropy, ade, fde, collisions, count
        for (const ojson& w : e["windows"])
          for (const auto& [m, s] : w["methods"].items()) {
            auto& a = acc[m];
            if (s.contains("entropy")) a[0] += s["entropy"]["nats"].get<double>();
            if (s.contains("open_loop")) {
              a[1] += s["open_loop"]["ade_m"].get<double>();
              a[2] += s["open_loop"]["fde_m"].get<double>();
            }
            if (s.contains("free_run")) a[3] += s["free_run"]["collision_pairs"].get<double>();
            a[4] += 1;
          }
        for (const auto& [m, a] : acc) {
          put(m + ".entropy", a[0] / a[4]);
          put(m + ".ade_m", a[1] / a[4]);
          put(m + ".fde_m", a[2] / a[4]);
          put(m + ".collision_pairs", a[3]);
        }
      }
    }
    items.push_back(it);
  }
  std::sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.row < b.row; });
  std::vector<std::string> header{"row", "status", "seed"};
  header.insert(header.end(), param_cols.begin(), param_cols.end());
  header.insert(header.end(), metric_cols.begin(), metric_cols.end());
  std::string csv = csvLine(header);
  for (const Item& it : items) {
    std::vector<std::string> f{std::to_string(it.row)};
    for (std::size_t i = 1; i < header.size(); ++i) {
      const auto p = it.cols.find(header[i]);
      f.push_back(p == it.cols.end() ? "" : p->second);
    }
    csv += csvLine(f);
  }
  writeFileAtomic(o.out, csv);
  if (!o.quiet)
    std::printf("wrote %s: %zu rows (%d without job.json)\n", o.out.c_str(), items.size(), missing);
  return kOk;
}

}  // namespace

void SweepCommands::add(CLI::App& app, const std::string& line) {
  command_line = line;
  sweep_cmd = app.add_subcommand("sweep", "parameter sweeps: plan a grid, run one row per process, collect");
  sweep_cmd->require_subcommand(1);
  plan_cmd = sweep_cmd->add_subcommand("plan", "expand GRID.json into jobs.csv (one row per job)");
  plan_cmd->add_option("grid", plan.grid, "grid JSON (docs in README.md)")->required();
  plan_cmd->add_option("--out", plan.out, "jobs CSV")->required();
  plan_cmd->add_flag("--quiet,-q", plan.quiet, "print nothing but errors");
  run_cmd = sweep_cmd->add_subcommand("run", "run one row of jobs.csv into its own folder");
  run_cmd->add_option("jobs", run.jobs, "jobs CSV from `sweep plan`")->required();
  run_cmd->add_option("--row", run.row, "row number (0-based; $SLURM_ARRAY_TASK_ID or {} of GNU parallel)")
      ->required()->check(CLI::NonNegativeNumber);
  run_cmd->add_option("--out", run.out, "folder of this row, e.g. DIR/N")->required();
  run_cmd->add_option("--threads", run.threads, "threads inside this process")->capture_default_str()
      ->check(CLI::PositiveNumber);
  run_cmd->add_flag("--quiet,-q", run.quiet, "print nothing but errors");
  collect_cmd = sweep_cmd->add_subcommand("collect", "gather every DIR/N into one results CSV");
  collect_cmd->add_option("dir", collect.dir, "folder holding the row folders")->required();
  collect_cmd->add_option("--out", collect.out, "results CSV")->required();
  collect_cmd->add_flag("--quiet,-q", collect.quiet, "print nothing but errors");
}

int SweepCommands::dispatch() const {
  if (!sweep_cmd || !*sweep_cmd) return -1;
  if (*plan_cmd) return planRun(plan);
  if (*run_cmd) return runRow(run, command_line);
  if (*collect_cmd) return collectRun(collect);
  return kUsage;
}

}  // namespace arvo::cli
