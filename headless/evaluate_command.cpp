// `autorvo evaluate tracks.csv --windows SPEC --method autorvo,cnd,orca [--out DIR]`.
#include "headless/evaluate_command.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "autorvo/registry.hpp"
#include "engine/core/contact_check.hpp"
#include "engine/eval/entropy_sim.hpp"
#include "engine/core/io.hpp"
#include "engine/eval/metrics.hpp"
#include "engine/data/param_file.hpp"
#include "headless/cli.hpp"
#include "headless/diagnosis_report.hpp"
#include "headless/plot_script.hpp"
#include "headless/progress.hpp"

namespace fs = std::filesystem;

namespace arvo::cli {

namespace {

InputErrors oneError(const std::string& file, const std::string& pointer, const std::string& msg) {
  InputError e;
  e.file = file;
  e.pointer = pointer;
  e.message = msg;
  return InputErrors({e});
}

bool parseInt64(const std::string& s, std::int64_t& out) {
  if (s.empty()) return false;
  std::size_t pos = 0;
  try {
    out = std::stoll(s, &pos);
  } catch (const std::exception&) {
    return false;
  }
  return pos == s.size();
}

std::vector<std::string> splitOn(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else if (c != ' ') {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

std::string fmt(double v, int prec = 3) {
  if (!std::isfinite(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", prec, v);
  return buf;
}

std::string windowLabel(const WindowRef& w) {
  return std::to_string(w.start) + ":" + std::to_string(w.frames);
}

/// Free run of the window scene: collisions, arrivals, gridlock of the agents present at start.
void freeRun(const Scene& scene, const std::string& method, int threads, MethodScore& out) {
  World world = makeWorld(scene, threads);
  world.setMethod(makeMethod(method));
  const auto steps = static_cast<std::int64_t>(std::llround(scene.duration / scene.dt));
  ContactChecker checker(world.obstacles());
  ContactReport report;
  std::vector<std::int64_t> ids;
  for (const Agent& a : world.agents()) ids.push_back(a.id);
  MetricsRecorder metrics(world.params());
  metrics.begin(world);
  for (std::int64_t k = 1; k <= steps; ++k) {
    world.step();
    checker.check(world.shapes(), report, &ids, 0.0);
    metrics.afterStep(world, report);
  }
  const nlohmann::json m = metrics.result();
  out.has_collisions = true;
  out.collision_pairs = m.value("collision_pairs", 0);
  out.obstacle_collisions = m.value("obstacle_collisions", 0);
  out.reached_goal_ever = m.value("reached_goal_ever", 0);
  out.gridlocked = m.value("gridlocked", 0);
  out.scene_agents = static_cast<int>(world.agents().size());
}

}  // namespace

std::string LoadedTracks::scenario() const {
  if (have_meta && !meta.dataset.empty()) return meta.dataset + " " + meta.clip;
  return fs::path(path).stem().string();
}

LoadedTracks loadTracks(const std::string& path) {
  LoadedTracks t;
  t.path = path;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw oneError(path, "", "no such tracks CSV file");
  t.rows = loadTrajectoryCsv(path);
  if (t.rows.empty()) throw oneError(path, "", "the tracks CSV has no rows");
  t.tracks = groupTracks(t.rows, path);
  const std::string meta_path = tracksMetaPath(path);
  if (fs::is_regular_file(meta_path, ec)) {
    t.meta = loadTracksMeta(meta_path);
    t.have_meta = true;
  }
  t.first_frame = t.rows.front().frame;
  t.last_frame = t.rows.front().frame;
  for (const TrajectoryRow& r : t.rows) {
    t.first_frame = std::min(t.first_frame, r.frame);
    t.last_frame = std::max(t.last_frame, r.frame);
  }
  return t;
}

std::vector<WindowRef> parseWindowSpec(const std::string& spec, const LoadedTracks& tracks,
                                       int default_frames, const std::string& where) {
  const std::string range = "frames " + std::to_string(tracks.first_frame) + ".." +
                            std::to_string(tracks.last_frame);
  const std::string expected =
      "expected START[:FRAMES][,START[:FRAMES]...] or auto:N[:FRAMES] (FRAMES >= 2)";
  std::vector<WindowRef> out;
  if (spec.rfind("auto:", 0) == 0) {
    const std::vector<std::string> parts = splitOn(spec.substr(5), ':');
    std::int64_t n = 0, frames = default_frames;
    if (parts.size() > 2 || !parseInt64(parts[0], n) || n < 1 ||
        (parts.size() == 2 && (!parseInt64(parts[1], frames) || frames < 2)))
      throw oneError("command line", where, "'" + spec + "': " + expected);
    const std::int64_t lo = tracks.first_frame, hi = tracks.last_frame - frames + 1;
    if (hi < lo)
      throw oneError(tracks.path, where,
                     "'" + spec + "': a " + std::to_string(frames) + "-frame window does not fit in " + range);
    for (std::int64_t i = 0; i < n; ++i) {
      // Evenly spaced over [lo, hi]; one window sits in the middle.
      const std::int64_t s = n == 1 ? lo + (hi - lo) / 2 : lo + (hi - lo) * i / (n - 1);
      if (!out.empty() && out.back().start == s) continue;
      out.push_back({s, static_cast<int>(frames)});
    }
    return out;
  }
  for (const std::string& item : splitOn(spec, ',')) {
    const std::vector<std::string> parts = splitOn(item, ':');
    std::int64_t start = 0, frames = default_frames;
    if (parts.size() > 2 || !parseInt64(parts[0], start) ||
        (parts.size() == 2 && (!parseInt64(parts[1], frames) || frames < 2)))
      throw oneError("command line", where, "'" + item + "' in '" + spec + "': " + expected);
    if (start < tracks.first_frame || start + frames - 1 > tracks.last_frame)
      throw oneError(tracks.path, where,
                     "window " + item + " (frames " + std::to_string(start) + ".." +
                         std::to_string(start + frames - 1) + ") is outside the data, " + range);
    out.push_back({start, static_cast<int>(frames)});
  }
  return out;
}

void splitTracksSpec(const std::string& item, const std::string& where, std::string& tracks,
                     std::string& spec) {
  const auto at = item.rfind('@');
  if (at == std::string::npos || at == 0 || at + 1 == item.size())
    throw oneError("command line", where,
                   "'" + item + "': expected TRACKS.csv@SPEC, e.g. citr-front.csv@129:50 or dc2.csv@auto:2");
  tracks = item.substr(0, at);
  spec = item.substr(at + 1);
}

ParamSet resolveParams(const std::string& params_file, const std::vector<std::string>& sets) {
  ParamSet params = ParamSet::defaults();
  if (!params_file.empty()) applyParamFile(params_file, params);
  std::vector<InputError> errors;
  for (const std::string& kv : sets) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) throw UsageError("--set expects key=value, got '" + kv + "'");
    const std::string key = kv.substr(0, eq), value = kv.substr(eq + 1);
    InputError e;
    e.file = "command line";
    e.pointer = "--set " + key;
    if (!ParamTable::instance().find(key)) {
      e.message = "unknown parameter (did you mean '" + ParamTable::instance().nearest(key) + "'?)";
      errors.push_back(e);
    } else if (auto err = params.setFromString(key, value)) {
      e.message = *err;
      errors.push_back(e);
    }
  }
  if (!errors.empty()) throw InputErrors(std::move(errors));
  return params;
}

Localisation parseLocalisation(const std::string& s) {
  if (s == "per-agent") return Localisation::PerAgent;
  if (s == "none") return Localisation::None;
  return Localisation::GaspariCohn;
}

const char* localisationName(Localisation l) {
  return l == Localisation::PerAgent ? "per-agent" : l == Localisation::None ? "none" : "gaspari-cohn";
}

std::vector<std::string> parseMethodList(const std::string& list, const std::string& where) {
  std::vector<std::string> out;
  std::string known;
  for (const auto& m : MethodRegistry::instance().all()) known += (known.empty() ? "" : ", ") + m.name;
  for (const std::string& m : splitOn(list, ',')) {
    if (!MethodRegistry::instance().find(m))
      throw oneError("command line", where, "unknown method '" + m + "' (expected one of: " + known + ")");
    if (std::find(out.begin(), out.end(), m) == out.end()) out.push_back(m);
  }
  return out;
}

WindowResult evaluateWindow(const LoadedTracks& tracks, const WindowRef& window,
                            const std::vector<std::string>& methods, const ParamSet& params,
                            const EvalSettings& s) {
  WindowResult res;
  res.scenario = tracks.scenario();
  res.dataset = tracks.have_meta ? tracks.meta.dataset : "";
  res.clip = tracks.have_meta ? tracks.meta.clip : fs::path(tracks.path).stem().string();
  res.tracks_path = tracks.path;
  res.window = window;
  const std::string where = "--windows " + windowLabel(window);

  TrackWindow tw;
  try {
    tw = makeTrackWindow(tracks.rows, window.start, window.frames);
  } catch (const std::invalid_argument& e) {
    throw oneError(tracks.path, where, e.what());
  }
  std::set<std::string> types;
  for (std::size_t a = 0; a < tw.agentCount(); ++a) {
    types.insert(tw.types[a]);
    (tw.types[a] == "pedestrian" ? res.pedestrians : res.vehicles)++;
    if (tw.first[a] > 0) ++res.entering;
  }
  res.agents = static_cast<int>(tw.agentCount());
  for (const std::string& t : types) res.types += (res.types.empty() ? "" : ", ") + t;

  WindowOptions wo;
  wo.start = window.start;
  wo.frames = window.frames;
  wo.goal_after = s.goal_after;
  wo.history_seconds = s.history_seconds;
  wo.goal_carries_on = s.goal_carries_on;
  SceneWindow sw;
  try {
    sw = sceneFromTracks(tracks.tracks, tracks.have_meta ? &tracks.meta : nullptr, wo,
                         builtinTypes(), tracks.path);
  } catch (const std::invalid_argument& e) {
    throw oneError(tracks.path, where, e.what());
  }
  Scene scene = sw.scene;
  scene.params = params;
  scene.seed = s.seed;

  for (const std::string& method : methods) {
    MethodScore ms;
    ms.method = method;
    const auto t0 = std::chrono::steady_clock::now();
    scene.method = method;
    auto factory = [method] { return makeMethod(method); };
    SimulatorTransitionOptions sim;
    sim.state_from_history = s.history_seconds > 0.0;
    sim.goal_carries_on = s.goal_carries_on;
    EntropyOptions eo;
    eo.error_dim = s.error_dim;
    eo.localisation = s.localisation;
    eo.ensemble_size = s.ensemble;
    eo.max_iterations = s.iterations;
    eo.seed = s.seed;
    eo.threads = s.threads;
    // A metric failure (e.g. a tiny ensemble's innovation covariance losing definiteness) is
    // reported in the table for this method and window; the rest of the report goes on.
    if (s.entropy) {
      eo.mode = s.mode;
      try {
        const EntropyResult r = evaluateMethodEntropy(tracks.rows, window.start, window.frames, scene,
                                                      method, factory, eo, s.goal_after, sim);
        ms.has_entropy = true;
        ms.entropy = r.entropy;
        ms.em_iterations = r.iterations;
        ms.converged = r.converged;
        ms.hit_floor = r.hit_floor;
        ms.q = r.q;
        ms.per_agent = r.per_agent;
      } catch (const std::runtime_error& e) {
        ms.error = e.what();
      }
    }
    if (s.open_loop) {
      eo.mode = EntropyMode::OpenLoop;
      try {
        const EntropyResult r = evaluateMethodEntropy(tracks.rows, window.start, window.frames, scene,
                                                      method, factory, eo, s.goal_after, sim);
        ms.has_open_loop = true;
        ms.open_loop_entropy = r.entropy;
        ms.ade = r.ade;
        ms.fde = r.fde;
        if (s.diagnose) ms.diagnosis = diagnoseOpenLoop(tw, r.open_loop_errors);
      } catch (const std::runtime_error& e) {
        ms.error += (ms.error.empty() ? "" : "; ") + std::string("open loop: ") + e.what();
      }
    }
    if (s.collisions) freeRun(scene, method, s.threads, ms);
    ms.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    res.methods.push_back(ms);
  }
  return res;
}

std::string evaluationMarkdown(const std::vector<WindowResult>& results,
                               const std::vector<std::string>& methods, const EvalSettings& s,
                               const std::string& title) {
  std::ostringstream md;
  md << "## " << title << "\n\n";
  md << "Entropy: " << entropyModeLabel(s.mode) << ", d = " << s.error_dim << ", ensemble "
     << s.ensemble << ", at most " << s.iterations << " EM iterations, localisation "
     << localisationName(s.localisation) << ", seed " << s.seed
     << "; nats per agent and frame, lower is better (best in bold).\n\n";
  md << "| scenario | window | vehicles | pedestrians | types |";
  for (const auto& m : methods) md << " H " << m << " |";
  md << "\n|---|---|---:|---:|---|";
  for (std::size_t i = 0; i < methods.size(); ++i) md << "---:|";
  md << "\n";
  std::map<std::string, int> wins;
  int scored = 0;
  for (const WindowResult& r : results) {
    md << "| " << r.scenario << " | " << windowLabel(r.window) << " | " << r.vehicles << " | "
       << r.pedestrians << " | " << r.types << " |";
    double best = INFINITY;
    for (const MethodScore& m : r.methods)
      if (m.has_entropy) best = std::min(best, m.entropy);
    if (std::isfinite(best)) {
      ++scored;
      for (const MethodScore& m : r.methods)
        if (m.has_entropy && m.entropy == best) ++wins[m.method];
    }
    for (const MethodScore& m : r.methods) {
      if (!m.has_entropy) {
        md << (m.error.empty() ? " – |" : " failed |");
        continue;
      }
      const bool b = m.entropy == best;
      md << " " << (b ? "**" : "") << fmt(m.entropy) << (b ? "**" : "")
         << (m.converged || m.em_iterations == 0 ? "" : "") << " |";
    }
    md << "\n";
  }
  for (const WindowResult& r : results)
    for (const MethodScore& m : r.methods)
      if (!m.error.empty())
        md << "\n" << r.scenario << " " << windowLabel(r.window) << " " << m.method
           << " failed: " << m.error << "\n";
  if (scored > 0) {
    md << "\nLowest entropy:";
    for (const auto& m : methods) md << " " << m << " " << wins[m] << "/" << scored << ";";
    md << "\n";
  }
  md << "\nFree run of each window scene (agents present at the first frame, paper goal rule) "
        "and open-loop mode B against the data (all agents, entering ones from their first "
        "frame): collisions = distinct agent pairs in contact, ADE/FDE in m, H_B in nats (d = 2).\n\n";
  md << "| scenario | window | method | collisions | obstacle hits | at goal | gridlocked | ADE | "
        "FDE | H_B | wall s |\n|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const WindowResult& r : results)
    for (const MethodScore& m : r.methods) {
      md << "| " << r.scenario << " | " << windowLabel(r.window) << " | " << m.method << " | ";
      if (m.has_collisions)
        md << m.collision_pairs << " | " << m.obstacle_collisions << " | " << m.reached_goal_ever
           << "/" << m.scene_agents << " | " << m.gridlocked << " | ";
      else
        md << "– | – | – | – | ";
      if (m.has_open_loop)
        md << fmt(m.ade) << " | " << fmt(m.fde) << " | " << fmt(m.open_loop_entropy) << " | ";
      else
        md << "– | – | – | ";
      md << fmt(m.seconds, 1) << " |\n";
    }
  return md.str();
}

std::string evaluationCsv(const std::vector<WindowResult>& results) {
  std::ostringstream c;
  c << "scenario,dataset,clip,start,frames,agents,vehicles,pedestrians,entering,types,method,"
       "entropy,em_iterations,converged,hit_floor,open_loop_entropy,ade,fde,collision_pairs,"
       "obstacle_collisions,reached_goal_ever,scene_agents,gridlocked,seconds\n";
  auto num = [](bool has, double v) { return has ? fmt(v, 6) : std::string(); };
  for (const WindowResult& r : results)
    for (const MethodScore& m : r.methods) {
      c << '"' << r.scenario << "\"," << r.dataset << ',' << r.clip << ',' << r.window.start << ','
        << r.window.frames << ',' << r.agents << ',' << r.vehicles << ',' << r.pedestrians << ','
        << r.entering << ",\"" << r.types << "\"," << m.method << ',' << num(m.has_entropy, m.entropy)
        << ',' << m.em_iterations << ',' << (m.converged ? 1 : 0) << ',' << (m.hit_floor ? 1 : 0)
        << ',' << num(m.has_open_loop, m.open_loop_entropy) << ',' << num(m.has_open_loop, m.ade)
        << ',' << num(m.has_open_loop, m.fde) << ',';
      if (m.has_collisions)
        c << m.collision_pairs << ',' << m.obstacle_collisions << ',' << m.reached_goal_ever << ','
          << m.scene_agents << ',' << m.gridlocked;
      else
        c << ",,,,";
      c << ',' << fmt(m.seconds, 2) << "\n";
    }
  return c.str();
}

std::string evaluationJson(const std::vector<WindowResult>& results,
                           const std::vector<std::string>& methods, const EvalSettings& s,
                           const ParamSet& params, const std::string& command_line) {
  nlohmann::ordered_json j;
  j["format"] = "autorvo-evaluation";
  j["version"] = 1;
  j["command"] = command_line;
  j["methods"] = methods;
  j["settings"] = {{"mode", entropyModeName(s.mode)},   {"mode_label", entropyModeLabel(s.mode)},
                   {"error_dim", s.error_dim}, {"localisation", localisationName(s.localisation)},          {"ensemble", s.ensemble},
                   {"max_iterations", s.iterations},    {"seed", s.seed},
                   {"goal_after", s.goal_after},        {"history_s", s.history_seconds},
                   {"goal_carries_on", s.goal_carries_on},
                   {"entropy", s.entropy},
                   {"open_loop", s.open_loop},          {"collisions", s.collisions}};
  nlohmann::ordered_json changed = nlohmann::ordered_json::object();
  const ParamSet defaults = ParamSet::defaults();
  for (const ParamSpec& p : ParamTable::instance().all())
    if (params.get(p.name) != defaults.get(p.name)) changed[p.name] = params.toString(p.name);
  j["params_changed"] = changed;
  j["windows"] = nlohmann::ordered_json::array();
  for (const WindowResult& r : results) {
    nlohmann::ordered_json w{{"scenario", r.scenario}, {"dataset", r.dataset}, {"clip", r.clip},
                             {"tracks", r.tracks_path}, {"start", r.window.start},
                             {"frames", r.window.frames}, {"agents", r.agents},
                             {"vehicles", r.vehicles}, {"pedestrians", r.pedestrians},
                             {"entering", r.entering}, {"types", r.types}};
    w["methods"] = nlohmann::ordered_json::object();
    for (const MethodScore& m : r.methods) {
      nlohmann::ordered_json o;
      if (m.has_entropy) {
        o["entropy"] = {{"nats", m.entropy}, {"bits", m.entropy / std::log(2.0)},
                        {"em_iterations", m.em_iterations}, {"converged", m.converged},
                        {"hit_floor", m.hit_floor}};
        o["entropy"]["q"] = m.q;  // nlohmann writes a non-finite number as null
        nlohmann::ordered_json agents = nlohmann::ordered_json::array();
        for (const AgentEntropy& a : m.per_agent)
          agents.push_back({{"id", a.id}, {"type", a.type}, {"nats", a.entropy},
                            {"pairs", a.pairs}});
        o["entropy"]["per_agent"] = std::move(agents);
      }
      if (m.has_open_loop)
        o["open_loop"] = {{"entropy", m.open_loop_entropy}, {"ade_m", m.ade}, {"fde_m", m.fde}};
      if (m.has_collisions)
        o["free_run"] = {{"collision_pairs", m.collision_pairs},
                         {"obstacle_collisions", m.obstacle_collisions},
                         {"reached_goal_ever", m.reached_goal_ever},
                         {"gridlocked", m.gridlocked}, {"agents", m.scene_agents}};
      if (!m.error.empty()) o["error"] = m.error;
      o["seconds"] = m.seconds;
      w["methods"][m.method] = o;
    }
    j["windows"].push_back(w);
  }
  return j.dump(2) + "\n";
}

void EvaluateCommands::add(CLI::App& app, const std::string& line) {
  command_line = line;
  cmd = app.add_subcommand("evaluate",
                           "score methods against real tracks: Entropy (Table 1), collisions, open-loop ADE/FDE");
  cmd->add_option("tracks", opt.tracks, "tracks CSV(s) from `autorvo import` (sidecar next to it)")
      ->required();
  cmd->add_option("--windows", opt.windows,
                  "START[:FRAMES][,START[:FRAMES]...] or auto:N[:FRAMES] (N evenly spaced windows)")
      ->capture_default_str();
  cmd->add_option("--method", opt.methods, "comma list of methods")->capture_default_str();
  cmd->add_option("--out", opt.out, "folder for evaluation.md, evaluation.csv, evaluation.json");
  cmd->add_option("--params", opt.params_file, "JSON parameter file (name -> value), applied before --set");
  cmd->add_option("--set", opt.sets, "override a parameter, key=value (repeatable)");
  cmd->add_option("--frames", opt.frames, "frames per window when SPEC gives none")
      ->capture_default_str()->check(CLI::Range(2, 100000));
  cmd->add_option("--ensemble", opt.ensemble, "ensemble size m")->capture_default_str()->check(CLI::Range(2, 100000));
  cmd->add_option("--iterations", opt.iterations, "EM iteration cap")->capture_default_str()->check(CLI::Range(1, 10000));
  cmd->add_option("--mode", opt.mode, "joint | agent-centric")->capture_default_str()
      ->check(CLI::IsMember({"joint", "agent-centric"}));
  cmd->add_option("--localisation", opt.localisation,
                  "EnKS localisation: gaspari-cohn (metric default), per-agent, none")
      ->capture_default_str()->check(CLI::IsMember({"gaspari-cohn", "per-agent", "none"}));
  cmd->add_option("--error-dim", opt.error_dim, "d: 4 (position, velocity) or 2")->capture_default_str()
      ->check(CLI::IsMember({2, 4}));
  cmd->add_option("--seed", opt.seed, "metric and scene seed")->capture_default_str();
  cmd->add_option("--threads", opt.threads, "worker threads; 0 = all cores (results do not depend on it)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  cmd->add_option("--goal-after", opt.goal_after, "paper goal rule: position this many frames after the start")
      ->capture_default_str()->check(CLI::Range(1, 1000000));
  cmd->add_option("--history", opt.history,
                  "s of each agent's observed motion before its first frame (never after) that sets "
                  "its preferred speed and steering; 0 = the paper (method defaults, steering 0)")
      ->capture_default_str()->check(CLI::Range(0.0, 60.0));
  cmd->add_flag("--goal-at-last-seen", opt.goal_at_last_seen,
                "an agent that leaves before --goal-after frames gets its last position as its goal "
                "(the paper's rule; default: that position carried on at its last 0.5 s velocity)");
  cmd->add_flag("--diagnose", opt.diagnose,
                "also write diagnosis.{md,csv} (+ plots with matplotlib): each method's open-loop "
                "error by agent type, speed, interaction and prediction horizon");
  cmd->add_flag("--no-entropy", opt.no_entropy, "skip the EnKS-EM entropy (collisions and open loop only)");
  cmd->add_flag("--quiet,-q", opt.quiet, "print nothing but errors");
}

int EvaluateCommands::dispatch() const {
  if (!cmd || !*cmd) return -1;
  return evaluateRun(opt, command_line);
}

int evaluateRun(const EvaluateCommands::Options& opt, const std::string& command_line) {
  const std::vector<std::string> methods = parseMethodList(opt.methods, "--method");
  const ParamSet params = resolveParams(opt.params_file, opt.sets);
  EvalSettings s;
  s.ensemble = opt.ensemble;
  s.iterations = opt.iterations;
  s.mode = parseEntropyMode(opt.mode);
  s.error_dim = opt.error_dim;
  s.localisation = parseLocalisation(opt.localisation);
  s.seed = opt.seed;
  s.threads = opt.threads;
  s.goal_after = opt.goal_after;
  s.history_seconds = opt.history;
  s.goal_carries_on = !opt.goal_at_last_seen;
  s.entropy = !opt.no_entropy;
  s.diagnose = opt.diagnose;
  // Load and check every input before the long computation starts.
  std::vector<LoadedTracks> loaded;
  std::vector<std::vector<WindowRef>> windows;
  for (const std::string& path : opt.tracks) {
    loaded.push_back(loadTracks(path));
    windows.push_back(parseWindowSpec(opt.windows, loaded.back(), opt.frames, "--windows"));
  }
  std::vector<WindowResult> results;
  long total = 0;
  for (const auto& ws : windows) total += static_cast<long>(ws.size());
  ProgressLine progress(opt.quiet && !opt.progress);
  for (std::size_t i = 0; i < loaded.size(); ++i)
    for (const WindowRef& w : windows[i]) {
      progress.draw("evaluate: " + loaded[i].scenario() + " " + windowLabel(w) + ", window",
                    static_cast<long>(results.size()), total);
      results.push_back(evaluateWindow(loaded[i], w, methods, params, s));
      progress.clear();
      if (!opt.quiet) {
        const WindowResult& r = results.back();
        std::fprintf(stderr, "%s %s: %d agents", r.scenario.c_str(), windowLabel(w).c_str(), r.agents);
        for (const MethodScore& m : r.methods)
          std::fprintf(stderr, "  %s H=%s ADE=%s coll=%d (%.1f s)", m.method.c_str(),
                       m.has_entropy ? fmt(m.entropy).c_str() : "-", fmt(m.ade).c_str(),
                       m.collision_pairs, m.seconds);
        std::fprintf(stderr, "\n");
      }
    }
  progress.draw("evaluate: windows", total, total);
  progress.finish();
  const std::string md = evaluationMarkdown(results, methods, s, "Evaluation");
  if (!opt.out.empty()) {
    fs::create_directories(opt.out);
    writeFileAtomic((fs::path(opt.out) / "evaluation.md").string(), md);
    writeFileAtomic((fs::path(opt.out) / "evaluation.csv").string(), evaluationCsv(results));
    writeFileAtomic((fs::path(opt.out) / "evaluation.json").string(),
                    evaluationJson(results, methods, s, params, command_line));
    if (s.diagnose) {
      const fs::path csv = fs::path(opt.out) / "diagnosis.csv";
      writeFileAtomic(csv.string(), diagnosisCsv(results));
      writeFileAtomic((fs::path(opt.out) / "diagnosis.md").string(), diagnosisMarkdown(results, methods));
      const std::string why = runPlotScript(kDiagnosePlotScript, {csv.string(), opt.out});
      if (!why.empty() && !opt.quiet) std::fprintf(stderr, "evaluate: no diagnosis plots: %s\n", why.c_str());
    }
  }
  if (!opt.quiet) {
    std::cout << md;
    if (!opt.out.empty()) std::cout << "\nwrote " << opt.out << "/evaluation.{md,csv,json}\n";
  }
  return kOk;
}

}  // namespace arvo::cli
