// `autorvo suite report DIR`: every row's metrics.json and row.json aggregated per family x
// method/variant (engine/eval/suite.hpp) into report.md, report.csv, rows.csv, report.json and one
// matplotlib plot per family (headless/suite_plot.py, embedded). Column definitions: docs/suite.md.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>

#include "engine/core/io.hpp"
#include "engine/eval/suite.hpp"
#include "headless/cli.hpp"
#include "headless/csv_table.hpp"
#include "headless/plot_script.hpp"
#include "headless/suite_command.hpp"
#include "headless/suite_folder.hpp"


namespace fs = std::filesystem;
using ojson = nlohmann::ordered_json;

namespace arvo::cli {

extern const char* const kSuitePlotScript;  // headless/suite_plot.py, embedded at build time

namespace {

/// How far a row got.
enum class RowStatus { Ok, Failed, Stale, NotRun };
const char* statusName(RowStatus s) {
  switch (s) {
    case RowStatus::Ok: return "ok";
    case RowStatus::Failed: return "failed";
    case RowStatus::Stale: return "stale";
    case RowStatus::NotRun: break;
  }
  return "not run";
}

struct RowInfo {
  suite::RowOutcome outcome;
  RowStatus status = RowStatus::NotRun;
  std::string error, version, cpu_model, method;
  double load = -1.0;  ///< 1-minute load average as the row ended; < 0: not recorded
  int cores = 0;
};

ojson num(double v) { return std::isfinite(v) ? ojson(v) : ojson(); }

/// Reads DIR/rows/K; a row is counted only when its row.json belongs to this plan line.
RowInfo readRow(const SuiteFolder& f, std::size_t k) {
  const SuitePlanRow& p = f.rows[k];
  RowInfo info;
  suite::RowOutcome& o = info.outcome;
  o.row = p.plan.row;
  o.family = p.plan.family;
  o.label = p.plan.label;
  o.seed = p.plan.seed;
  o.scene_name = p.plan.scene.empty() ? p.plan.family : fs::path(p.plan.scene).stem().string();
  info.method = p.plan.method;
  const fs::path d = suiteRowDir(f.dir, p.plan.row);
  std::error_code ec;
  if (!fs::is_regular_file(d / "row.json", ec)) return info;
  ojson row;
  try {
    row = ojson::parse(readFile((d / "row.json").string()));
  } catch (const nlohmann::json::parse_error& e) {
    throw InputErrors({inputError((d / "row.json").string(), "", std::string("invalid JSON: ") + e.what())});
  }
  if (row.value("plan_line", std::string()) != f.lines[k]) {
    info.status = RowStatus::Stale;
    info.error = "rows/" + std::to_string(p.plan.row) + " was run for another plan line";
    return info;
  }
  info.version = row.value("version", std::string());
  info.cpu_model = row.value("cpu_model", std::string());
  info.cores = row.value("cores", 0);
  const std::string load = row.value("load_average", std::string());
  if (!load.empty()) info.load = std::strtod(load.c_str(), nullptr);
  info.error = row.value("error", std::string());
  if (row.value("exit_code", -1) != 0 || !fs::is_regular_file(d / "metrics.json", ec)) {
    info.status = RowStatus::Failed;
    if (info.error.empty()) info.error = "exit " + std::to_string(row.value("exit_code", -1));
    return info;
  }
  const std::string metrics_path = (d / "metrics.json").string();
  ojson m;
  try {
    m = ojson::parse(readFile(metrics_path));
  } catch (const nlohmann::json::parse_error& e) {
    throw InputErrors({inputError(metrics_path, "", std::string("invalid JSON: ") + e.what())});
  }
  auto count = [&](const char* key) -> std::int64_t {
    if (!m.contains(key) || !m[key].is_number_integer())
      throw InputErrors({inputError(metrics_path, std::string("/") + key, "expected an integer")});
    return m[key].get<std::int64_t>();
  };
  info.status = RowStatus::Ok;
  o.ok = true;
  o.agents = count("agents");
  o.at_goal = count("reached_goal_ever");
  o.collision_pairs = count("collision_pairs");
  o.obstacle_collisions = count("obstacle_collisions");
  o.kinematic_violations = count("kinematic_violations");
  o.stalled = count("stalled");
  o.gridlocked = count("gridlocked");
  o.decisions = count("decisions");
  o.wall_s = m.value("wall_s", 0.0);
  o.cpu_s = row.value("cpu_s", 0.0);
  o.has_obstacles = row.value("obstacles", 0) > 0;
  if (!row.value("scene_name", std::string()).empty()) o.scene_name = row.value("scene_name", std::string());
  for (const ojson& a : row.value("per_agent", ojson::array())) {
    suite::AgentOutcome ao;
    ao.free_flow_s = a.value("free_flow_s", 0.0);
    const ojson t = a.value("arrival_s", ojson());
    ao.arrival_s = t.is_number() ? t.get<double>() : -1.0;
    o.agent_outcomes.push_back(ao);
  }
  return info;
}

ojson spreadJson(const suite::Spread& s) {
  return {{"n", s.n},           {"min", num(s.min)}, {"p25", num(s.p25)},  {"median", num(s.median)},
          {"p75", num(s.p75)}, {"p90", num(s.p90)}, {"max", num(s.max)}, {"mean", num(s.mean)}};
}

ojson groupJson(const suite::GroupStats& g) {
  return {{"group", g.group},
          {"label", g.label},
          {"scenes", g.scenes},
          {"failed", g.failed},
          {"agents", g.agents},
          {"at_goal", g.at_goal},
          {"at_goal_pct", num(g.at_goal_pct)},
          {"scenes_95", g.scenes_95},
          {"scenes_95_pct", num(g.scenes_95_pct)},
          {"scene_at_goal_pct", spreadJson(g.scene_at_goal_pct)},
          {"collision_pairs", g.collision_pairs},
          {"obstacle_collisions", g.obstacle_collisions},
          {"kinematic_violations", g.kinematic_violations},
          {"stalled", g.stalled},
          {"gridlocked", g.gridlocked},
          {"scenes_with_contact", g.scenes_with_contact},
          {"not_arrived", g.not_arrived},
          {"scene_time_efficiency", spreadJson(g.scene_efficiency)},
          {"agent_time_efficiency", spreadJson(g.agent_efficiency)},
          {"decisions", g.decisions},
          {"cpu_s", g.cpu_s},
          {"wall_s", g.wall_s},
          {"decisions_per_cpu_s", g.decisions_per_cpu_s}};
}

std::string fmt(const char* f, double v) {
  if (!std::isfinite(v)) return "–";
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string csvNum(double v) { return std::isfinite(v) ? shortNumText(v) : ""; }

/// 12345 -> "12,345".
std::string thousands(std::int64_t v) {
  std::string s = std::to_string(v < 0 ? -v : v), out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (i > 0 && (s.size() - i) % 3 == 0) out += ',';
    out += s[i];
  }
  return (v < 0 ? "-" : "") + out;
}

std::string mdTable(const std::vector<const suite::GroupStats*>& groups, bool name_column) {
  std::string t = std::string("| ") + (name_column ? "group | " : "") +
                  "method | scenes | agents at goal | scenes ≥ 95 % at goal | colliding pairs | obstacle hits | "
                  "kinematic violations | stalled | gridlocked | not arrived | time efficiency, median [p25–p75] | "
                  "decisions / CPU s |\n|" +
                  std::string(name_column ? "---|" : "") + "---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const suite::GroupStats* g : groups) {
    t += "| ";
    if (name_column) t += g->group + " | ";
    t += "`" + g->label + "` | " + std::to_string(g->scenes) + (g->failed ? " (+" + std::to_string(g->failed) + " not done)" : "") +
         " | " + thousands(g->at_goal) + " / " + thousands(g->agents) + " (" + fmt("%.1f", g->at_goal_pct) + " %)" +
         " | " + std::to_string(g->scenes_95) + " / " + std::to_string(g->scenes) + " (" + fmt("%.1f", g->scenes_95_pct) +
         " %) | " + thousands(g->collision_pairs) + " | " + thousands(g->obstacle_collisions) + " | " +
         thousands(g->kinematic_violations) + " | " + thousands(g->stalled) + " | " + thousands(g->gridlocked) + " | " +
         thousands(g->not_arrived) + " | " + (g->scene_efficiency.n ? fmt("%.2f", g->scene_efficiency.median) + " [" + fmt("%.2f", g->scene_efficiency.p25) +
                                          "–" + fmt("%.2f", g->scene_efficiency.p75) + "]"
                                    : std::string("–")) +
         " | " +
         (g->cpu_s > 0 ? thousands(std::llround(g->decisions_per_cpu_s)) : std::string("–")) + " |\n";
  }
  return t;
}

/// Runs the embedded plot script; returns "" or why there are no plots.
std::string makePlots(const std::string& report_json, const std::string& out_dir) {
  return runPlotScript(kSuitePlotScript, {report_json, out_dir});
}

}  // namespace

int suiteReport(const std::string& dir, const std::string& out_arg, bool quiet) {
  const SuiteFolder f = loadSuiteFolder(dir);
  const std::string out = out_arg.empty() ? (fs::path(dir) / "report").string() : out_arg;
  const ojson& params = f.meta["parameters"];

  std::vector<RowInfo> infos;
  for (std::size_t k = 0; k < f.rows.size(); ++k) infos.push_back(readRow(f, k));
  std::vector<suite::RowOutcome> outcomes;
  for (const RowInfo& i : infos) outcomes.push_back(i.outcome);
  std::vector<std::string> families = params.value("families", std::vector<std::string>{});
  if (!params.value("scenes", std::vector<std::string>{}).empty()) families.push_back(suite::kFilesFamily);
  std::vector<std::string> labels;
  std::map<std::string, std::string> variant_text;
  for (const ojson& v : params["variants"]) {
    labels.push_back(v["label"].get<std::string>());
    std::string t = v["method"].get<std::string>();
    for (const ojson& s : v["sets"]) t += " + " + s.get<std::string>();
    variant_text[labels.back()] = t;
  }
  // Rows never run count as failed in the aggregates (left out of every figure, but counted).
  const std::vector<suite::GroupStats> groups = suite::aggregate(outcomes, families, labels);

  std::size_t n_ok = 0, n_failed = 0, n_not_run = 0;
  std::set<std::string> versions, cpus;
  double load_min = INFINITY, load_max = -INFINITY;
  int cores = 0;
  for (const RowInfo& i : infos) {
    if (i.load >= 0.0) {
      load_min = std::min(load_min, i.load);
      load_max = std::max(load_max, i.load);
    }
    cores = std::max(cores, i.cores);
    if (i.status == RowStatus::Ok) ++n_ok;
    else if (i.status == RowStatus::Failed) ++n_failed;
    else ++n_not_run;
    if (!i.version.empty()) versions.insert(i.version);
    if (!i.cpu_model.empty()) cpus.insert(i.cpu_model);
  }
  std::vector<std::uint64_t> seeds;
  for (const SuitePlanRow& r : f.rows)
    if (r.plan.seed > 0) seeds.push_back(r.plan.seed);
  const suite::SeedPolicy policy = suite::seedPolicy(seeds);
  const std::string seed_text = suite::formatSeedRanges(seeds);

  // Worst scenes per label.
  std::map<std::string, std::vector<const suite::RowOutcome*>> worst;
  for (const std::string& l : labels) {
    std::vector<const suite::RowOutcome*> sel;
    for (const suite::RowOutcome& o : outcomes)
      if (o.label == l) sel.push_back(&o);
    worst[l] = suite::worstRows(sel, 10);
  }

  // ---- report.json
  ojson rows_json = ojson::array();
  for (std::size_t k = 0; k < infos.size(); ++k) {
    const RowInfo& i = infos[k];
    const suite::RowOutcome& o = i.outcome;
    rows_json.push_back({{"row", o.row},
                         {"family", o.family},
                         {"scene", o.scene_name},
                         {"seed", o.seed > 0 ? ojson(o.seed) : ojson()},
                         {"label", o.label},
                         {"method", i.method},
                         {"status", statusName(i.status)},
                         {"error", i.error},
                         {"has_obstacles", o.has_obstacles},
                         {"agents", o.agents},
                         {"at_goal", o.at_goal},
                         {"at_goal_pct", o.ok ? num(100.0 * o.arrivalShare()) : ojson()},
                         {"collision_pairs", o.collision_pairs},
                         {"obstacle_collisions", o.obstacle_collisions},
                         {"kinematic_violations", o.kinematic_violations},
                         {"stalled", o.stalled},
                         {"gridlocked", o.gridlocked},
                         {"time_efficiency", o.ok ? num(o.timeEfficiency()) : ojson()},
                         {"decisions", o.decisions},
                         {"cpu_s", o.cpu_s},
                         {"wall_s", o.wall_s},
                         {"command", f.rows[k].command}});
  }
  ojson groups_json = ojson::array();
  for (const suite::GroupStats& g : groups) groups_json.push_back(groupJson(g));
  ojson worst_json = ojson::object();
  for (const auto& [l, ws] : worst) {
    worst_json[l] = ojson::array();
    for (const suite::RowOutcome* o : ws) worst_json[l].push_back(o->row);
  }
  const ojson report{{"format", "autorvo-suite-report"},
                     {"format_version", 1},
                     {"suite", {{"dir", dir},
                                {"command", f.meta.value("command", std::string())},
                                {"planned_by", f.meta.value("version", std::string())},
                                {"build_type", f.meta.value("build_type", std::string())},
                                {"parameters", params}}},
                     {"seeds", seed_text},
                     {"seed_policy", suite::seedPolicyName(policy)},
                     {"families", families},
                     {"labels", labels},
                     {"rows", {{"planned", infos.size()}, {"ok", n_ok}, {"failed", n_failed}, {"not_run", n_not_run}}},
                     {"builds", versions},
                     {"mixed_builds", versions.size() > 1},
                     {"cpu_models", cpus},
                     {"cores", cores},
                     {"load_average_1min", {{"min", num(load_min)}, {"max", num(load_max)}}},
                     {"groups", groups_json},
                     {"per_row", rows_json},
                     {"worst", worst_json}};
  fs::create_directories(out);
  const std::string report_json = (fs::path(out) / "report.json").string();
  writeFileAtomic(report_json, report.dump(2) + "\n");

  // ---- report.csv (one line per group x label) and rows.csv (one per row)
  std::string csv = csvLine({"group", "label", "scenes", "failed", "agents", "at_goal", "at_goal_pct", "scenes_95",
                             "scenes_95_pct", "scene_at_goal_pct_median", "scene_at_goal_pct_min", "collision_pairs",
                             "obstacle_collisions", "kinematic_violations", "stalled", "gridlocked",
                             "scenes_with_contact", "not_arrived", "time_efficiency_median", "time_efficiency_p25",
                             "time_efficiency_p75", "agent_time_efficiency_median", "agent_time_efficiency_p90",
                             "decisions", "cpu_s", "wall_s", "decisions_per_cpu_s"});
  for (const suite::GroupStats& g : groups)
    csv += csvLine({g.group, g.label, std::to_string(g.scenes), std::to_string(g.failed), std::to_string(g.agents),
                    std::to_string(g.at_goal), csvNum(g.at_goal_pct), std::to_string(g.scenes_95),
                    csvNum(g.scenes_95_pct), csvNum(g.scene_at_goal_pct.median), csvNum(g.scene_at_goal_pct.min),
                    std::to_string(g.collision_pairs), std::to_string(g.obstacle_collisions),
                    std::to_string(g.kinematic_violations), std::to_string(g.stalled), std::to_string(g.gridlocked),
                    std::to_string(g.scenes_with_contact), std::to_string(g.not_arrived),
                    csvNum(g.scene_efficiency.median), csvNum(g.scene_efficiency.p25), csvNum(g.scene_efficiency.p75),
                    csvNum(g.agent_efficiency.median), csvNum(g.agent_efficiency.p90), std::to_string(g.decisions),
                    csvNum(g.cpu_s), csvNum(g.wall_s), csvNum(g.decisions_per_cpu_s)});
  writeFileAtomic((fs::path(out) / "report.csv").string(), csv);
  std::string rows_csv = csvLine({"row", "family", "scene", "seed", "label", "method", "status", "agents", "at_goal",
                                  "at_goal_pct", "collision_pairs", "obstacle_collisions", "kinematic_violations",
                                  "stalled", "gridlocked", "time_efficiency", "decisions", "cpu_s", "wall_s"});
  for (std::size_t k = 0; k < infos.size(); ++k) {
    const suite::RowOutcome& o = infos[k].outcome;
    rows_csv += csvLine({std::to_string(o.row), o.family, o.scene_name, o.seed ? std::to_string(o.seed) : "", o.label,
                         infos[k].method, statusName(infos[k].status), std::to_string(o.agents),
                         std::to_string(o.at_goal), o.ok ? csvNum(100.0 * o.arrivalShare()) : "",
                         std::to_string(o.collision_pairs), std::to_string(o.obstacle_collisions),
                         std::to_string(o.kinematic_violations), std::to_string(o.stalled),
                         std::to_string(o.gridlocked), o.ok ? csvNum(o.timeEfficiency()) : "",
                         std::to_string(o.decisions), csvNum(o.cpu_s), csvNum(o.wall_s)});
  }
  writeFileAtomic((fs::path(out) / "rows.csv").string(), rows_csv);

  // ---- plots (old ones go first: what is there belongs to this report)
  for (const auto& e : fs::directory_iterator(out)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("plot-", 0) == 0 && e.path().extension() == ".png") fs::remove(e.path());
  }
  const std::string plot_problem = makePlots(report_json, out);
  if (!plot_problem.empty()) std::cerr << "autorvo: suite report: no plots: " << plot_problem << "\n";

  // ---- report.md
  std::string md = "# Benchmark suite report\n\n";
  if (policy == suite::SeedPolicy::Mixed)
    md += "> **Warning: this report mixes development seeds (1–999) and reporting seeds (≥ 1000).** Reporting seeds "
          "are held out: never choose or tune anything on them, and do not publish figures that pool them with "
          "development seeds.\n\n";
  if (versions.size() > 1)
    md += "> **Warning: the rows were run by " + std::to_string(versions.size()) +
          " different builds** (see report.json `builds`); rerun the suite in a new folder with one build.\n\n";
  if (n_ok < infos.size())
    md += "> **Incomplete: " + std::to_string(n_ok) + " of " + std::to_string(infos.size()) + " rows ran to the end (" +
          std::to_string(n_failed) + " failed, " + std::to_string(n_not_run) +
          " not run).** The figures below cover only the rows that did; the failed ones are listed under Worst "
          "scenes.\n\n";
  std::string seed_line;
  switch (policy) {
    case suite::SeedPolicy::Development:
      seed_line = seed_text + ": **development** seeds (1–999: for developing, choosing and tuning)";
      break;
    case suite::SeedPolicy::Reporting:
      seed_line = seed_text + ": **reporting** seeds (≥ 1000: held out, never used to choose or tune anything)";
      break;
    case suite::SeedPolicy::Mixed:
      seed_line = seed_text + ": **mixed** development and reporting seeds";
      break;
    case suite::SeedPolicy::None:
      seed_line = "the scene files' own seeds";
      break;
  }
  std::string methods_line;
  for (const std::string& l : labels)
    methods_line += (methods_line.empty() ? "" : "; ") + ("`" + l + "`" + (variant_text[l] != l ? " = " + variant_text[l] : ""));
  std::string gen_line;
  if (!params["agents"].is_null()) gen_line += std::to_string(params["agents"].get<int>()) + " agents per scene";
  else if (!params["density"].is_null()) gen_line += shortNumText(params["density"].get<double>()) + " agents per 100 m² of the conflict zone";
  else gen_line += "each family's default number of agents";
  if (!params.value("mix", std::string()).empty()) gen_line += "; mix " + params["mix"].get<std::string>();
  for (const auto& [k, v] : params["knobs"].items()) gen_line += "; " + k + " = " + shortNumText(v.get<double>());
  std::string sets_line;
  for (const ojson& s : params["sets"]) sets_line += (sets_line.empty() ? "" : ", ") + ("`" + s.get<std::string>() + "`");
  double cpu = 0, wall = 0;
  for (const suite::RowOutcome& o : outcomes) {
    cpu += o.cpu_s;
    wall += o.wall_s;
  }
  std::string fam_line;
  for (const std::string& fam : families) fam_line += (fam_line.empty() ? "" : ", ") + fam;
  std::string build_line;
  for (const std::string& v : versions) build_line += (build_line.empty() ? "" : ", ") + v;
  std::string cpu_line;
  for (const std::string& c : cpus) cpu_line += (cpu_line.empty() ? "" : "; ") + c;
  md += "| | |\n|---|---|\n";
  md += "| command | `" + f.meta.value("command", std::string()) + "` |\n";
  md += "| build | autorvo " + (build_line.empty() ? f.meta.value("version", std::string()) : build_line) + " (" +
        f.meta.value("build_type", std::string()) + ") |\n";
  md += "| machine | " + (cpu_line.empty() ? std::string("–") : cpu_line) +
        (cores > 0 ? ", " + std::to_string(cores) + " cores" : std::string()) +
        "; one process and one thread per row" +
        (load_max >= 0.0 ? "; 1-min load average as rows ended " + fmt("%.1f", load_min) + "–" + fmt("%.1f", load_max)
                         : std::string()) +
        " |\n";
  md += "| seeds | " + seed_line + " |\n";
  md += "| families | " + fam_line + " |\n";
  md += "| methods | " + methods_line + " |\n";
  if (!params.value("families", std::vector<std::string>{}).empty()) md += "| generator | " + gen_line + " |\n";
  if (!sets_line.empty()) md += "| overrides (every row) | " + sets_line + " |\n";
  md += "| duration | " + (params["duration"].is_null() ? std::string("each scene's") : shortNumText(params["duration"].get<double>()) + " s") + " |\n";
  md += "| rows | " + std::to_string(infos.size()) + " planned: " + std::to_string(n_ok) + " ran to the end, " +
        std::to_string(n_failed) + " failed, " + std::to_string(n_not_run) + " not run |\n";
  md += "| cost | " + fmt("%.1f", cpu) + " CPU s in all (" + fmt("%.2f", n_ok ? cpu / static_cast<double>(n_ok) : NAN) +
        " CPU s per row); simulation loops " + fmt("%.1f", wall) + " s wall in all |\n\n";
  md += "Definitions of every column: docs/suite.md. Time efficiency leaves out agents that never arrived "
        "(column *not arrived*). Decisions per second: agent decisions per CPU second of the whole run "
        "(simulation, contact check, metrics), one thread.\n\n";

  std::vector<const suite::GroupStats*> overall, classes;
  for (const suite::GroupStats& g : groups) {
    if (g.group == "all") overall.push_back(&g);
    if (g.group == "obstacle-free" || g.group == "with obstacles") classes.push_back(&g);
  }
  md += "## All families\n\n" + mdTable(overall, false) + "\n";
  if (!classes.empty()) md += "## Obstacle-free families and families with obstacles\n\n" + mdTable(classes, true) + "\n";
  md += "## Per family\n\n";
  for (const std::string& fam : families) {
    std::vector<const suite::GroupStats*> sel;
    for (const suite::GroupStats& g : groups)
      if (g.group == fam) sel.push_back(&g);
    md += "### " + fam + "\n\n" + mdTable(sel, false) + "\n";
    const std::string png = "plot-" + fam + ".png";
    if (plot_problem.empty() && fs::exists(fs::path(out) / png)) md += "![" + fam + "](" + png + ")\n\n";
  }
  if (!plot_problem.empty()) md += "(No plots: " + plot_problem + ".)\n\n";
  md += "## Worst scenes\n\nPer method: rows that failed, had a colliding pair or an obstacle hit, or brought fewer "
        "than 95 % of their agents to their goal; lowest share at goal first (at most 10). Each command reproduces "
        "the row alone; `autorvo suite row " + dir + " --row K --keep-trajectories` reruns it in place with "
        "trajectories.\n\n";
  for (const std::string& l : labels) {
    md += "### `" + l + "`\n\n";
    if (worst[l].empty()) {
      md += "None: every scene ran to the end with no colliding pair, no obstacle hit and at least 95 % at goal.\n\n";
      continue;
    }
    md += "| row | family | seed | at goal | pairs | obstacle hits | reproduce |\n|---:|---|---:|---:|---:|---:|---|\n";
    for (const suite::RowOutcome* o : worst[l]) {
      const RowInfo& i = infos[static_cast<std::size_t>(o->row)];
      const std::string goal = o->ok ? std::to_string(o->at_goal) + " / " + std::to_string(o->agents)
                                     : std::string("**") + statusName(i.status) + "**" +
                                           (i.error.empty() ? "" : ": " + i.error);
      md += "| " + std::to_string(o->row) + " | " + o->family + (o->family == suite::kFilesFamily ? " (" + o->scene_name + ")" : "") +
            " | " + (o->seed ? std::to_string(o->seed) : "–") + " | " + goal + " | " +
            std::to_string(o->collision_pairs) + " | " + std::to_string(o->obstacle_collisions) + " | `" +
            f.rows[static_cast<std::size_t>(o->row)].command + "` |\n";
    }
    md += "\n";
  }
  md += "Files: report.csv (this report's tables), rows.csv (one line per row), report.json (everything, with "
        "spreads).\n";
  writeFileAtomic((fs::path(out) / "report.md").string(), md);
  if (!quiet)
    std::printf("wrote %s/{report.md,report.csv,rows.csv,report.json%s}: %zu of %zu rows ok, seeds %s (%s)\n",
                out.c_str(), plot_problem.empty() ? ",plot-*.png" : "", n_ok, infos.size(),
                seed_text.empty() ? "of the scene files" : seed_text.c_str(), suite::seedPolicyName(policy));
  return kOk;
}

}  // namespace arvo::cli
