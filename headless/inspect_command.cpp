// `autorvo inspect SCENE --at T --agent ID`: the decision record of one agent at one instant,
// as the GUI's inspector shows it (autorvo/inspection.hpp), printed step by step and written as
// JSON. It runs the scene to the last control step at or before T, then asks the method to
// decide for that agent from that snapshot with an inspection record: the decision the world
// takes there.
// So a knot on a server (an agent standing, backing, waiting) can be explained without the GUI.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "autorvo/inspection.hpp"
#include "autorvo/registry.hpp"
#include "engine/core/io.hpp"
#include "engine/core/kinematics.hpp"
#include "headless/cli.hpp"

namespace arvo::cli {

namespace {

constexpr double kDeg = 180.0 / 3.14159265358979323846;

// JSON has no infinity or NaN: null stands for both (as in metrics.json and the suite report).
nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

nlohmann::json windowJson(const Window& w) { return {{"lo", num(w.lo)}, {"hi", num(w.hi)}}; }

nlohmann::json gapsJson(const std::vector<FanGap>& gaps) {
  nlohmann::json out = nlohmann::json::array();
  for (const FanGap& g : gaps)
    out.push_back({{"lo", num(g.lo)}, {"hi", num(g.hi)}, {"width", num(g.width)}, {"free", g.free}});
  return out;
}

nlohmann::json inspectionJson(const Inspection& in) {
  nlohmann::json neighbours = nlohmann::json::array();
  for (const InspectedNeighbour& n : in.neighbours)
    neighbours.push_back({{"obstacle", n.obstacle}, {"index", n.index}, {"id", n.id},
                          {"gap_m", num(n.gap)}, {"margin_m", num(n.margin)},
                          {"buffer_m", num(n.buffer)}, {"type_weight", num(n.type_weight)}});
  nlohmann::json j = {
      {"agent", in.agent},
      {"pedestrian", in.pedestrian},
      {"neighbour_range_m", num(in.neighbour_range)},
      {"neighbours", neighbours},
      {"goal_direction_rad", num(in.goal_direction)},
      {"target", {num(in.target.x), num(in.target.y)}},
      {"path_remaining_m", num(in.path_remaining)},
      {"goal_free_now", in.goal_free_now},
      {"detour", in.detour},
      {"gaps", gapsJson(in.gaps)},
      {"chosen_gap", in.chosen_gap},
      {"preferred_direction_rad", num(in.preferred_direction)},
      {"orbit_breaker", in.orbit_breaker},
      {"reversing", in.reversing},
      {"liveness",
       {{"stuck", in.stuck},
        {"since_progress_s", num(in.since_progress)},
        {"waits_for", in.waits_for},
        {"makes_way_for", in.makes_way_for},
        {"boxed_in", in.boxed_in}}},
      {"unwind_steer_rad", num(in.unwind_steer)},
      {"preferred_steer_rad", num(in.preferred_steer)},
      {"free_distance_m", num(in.free_distance)},
      {"free_distance_heading_m", num(in.free_distance_heading)},
      {"v_max1_mps", num(in.v_max1)},
      {"v_max2_mps", num(in.v_max2)},
      {"v_max3_mps", num(in.v_max3)},
      {"v_max_mps", num(in.v_max)},
      {"preferred_speed_mps", num(in.preferred_speed)},
      {"goal_free_later", in.goal_free_later},
      {"gaps_later", gapsJson(in.gaps_later)},
      {"waited", in.waited},
      {"sped_up", in.sped_up},
      {"fell_in_behind", in.fell_in_behind},
      {"escaped", in.escaped},
      {"stepped_back", in.stepped_back},
      {"speed_window_mps", windowJson(in.speed_window)},
      {"steer_window_rad", windowJson(in.steer_window)},
      {"horizon_s", num(in.horizon)},
      {"candidate_count", in.candidates.size()},
      {"feasible_count", in.feasible_count},
      {"chosen", in.chosen},
      {"relaxed", in.relaxed},
      {"fallback", in.fallback},
      {"controls",
       {{"u_t", num(in.controls.u_t)},
        {"u_phi", num(in.controls.u_phi)},
        {"heading_rad", num(in.controls.heading)},
        {"reverse", in.controls.reverse}}},
      {"behaviour", behaviourName(in.behaviour)}};
  if (in.chosen >= 0 && static_cast<std::size_t>(in.chosen) < in.candidates.size()) {
    const InspectedCandidate& c = in.candidates[static_cast<std::size_t>(in.chosen)];
    j["chosen_candidate"] = {{"v_mps", num(c.v)}, {"steer_rad", num(c.steer)},
                             {"min_clearance_m", num(c.min_clearance)}, {"cost", num(c.cost)}};
  }
  nlohmann::json cands = nlohmann::json::array();
  for (const InspectedCandidate& c : in.candidates) {
    nlohmann::json f = nlohmann::json::array(), fn = nlohmann::json::array();
    for (int k = 0; k < 5; ++k) {
      f.push_back(num(c.f[static_cast<std::size_t>(k)]));
      fn.push_back(num(c.f_norm[static_cast<std::size_t>(k)]));
    }
    cands.push_back({{"v_mps", num(c.v)}, {"steer_rad", num(c.steer)},
                     {"v_limit_mps", num(c.v_limit)}, {"feasible", c.feasible},
                     {"reason", rejectReasonName(c.reason)},
                     {"min_clearance_m", num(c.min_clearance)}, {"f", f}, {"f_weighted", fn},
                     {"cost", num(c.cost)}});
  }
  j["candidates"] = cands;
  return j;
}

const char* yes(bool b) { return b ? "yes" : "no"; }

std::string idOrNone(AgentId id) { return id < 0 ? std::string("-") : std::to_string(id); }

void printInspection(const Inspection& in, const Agent& a, const AgentType& type, double time,
                     bool with_candidates) {
  const Vec2 centre = footprintCentreOf(type, a.state);
  const bool ped = in.pedestrian;
  const char* steer_name = ped ? "theta" : "phi";
  std::printf("agent %lld (%s) at t = %.3f s: centre (%.2f, %.2f) m, heading %.1f deg, v %.2f m/s",
              static_cast<long long>(a.id), type.name.c_str(), time, centre.x, centre.y,
              a.state.theta * kDeg, a.state.v);
  if (!ped) std::printf(", phi %.1f deg", a.state.phi * kDeg);
  std::printf("; goal (%.2f, %.2f), %.2f m away\n", a.goal.x, a.goal.y, norm(a.goal - centre));
  std::size_t obstacles = 0;
  const InspectedNeighbour* nearest = nullptr;
  for (const InspectedNeighbour& n : in.neighbours) {
    obstacles += n.obstacle;
    if (!n.obstacle && (nearest == nullptr || n.gap < nearest->gap)) nearest = &n;
  }
  std::printf("1 neighbours  %zu agents and %zu obstacles within %.1f m",
              in.neighbours.size() - obstacles, obstacles, in.neighbour_range);
  if (nearest != nullptr)
    std::printf("; nearest agent %lld, bounding-circle gap %.3f m", static_cast<long long>(nearest->id), nearest->gap);
  std::printf("\n");
  std::size_t free_gaps = 0;
  for (const FanGap& g : in.gaps) free_gaps += g.free;
  std::printf("2 fan spaces  %zu gaps (%zu free); goal direction h %.1f deg, %s; d° %.1f deg%s; "
              "target (%.2f, %.2f)",
              in.gaps.size(), free_gaps, in.goal_direction * kDeg,
              in.goal_free_now ? "free" : "blocked", in.preferred_direction * kDeg,
              in.detour ? " (detour)" : "", in.target.x, in.target.y);
  if (in.path_remaining > 0.0) std::printf(", route %.1f m beyond it", in.path_remaining);
  std::printf("\n  liveness    stuck %s (%.1f s without progress), waits for %s, makes way for %s, "
              "boxed in %s\n",
              yes(in.stuck), in.since_progress, idOrNone(in.waits_for).c_str(),
              idOrNone(in.makes_way_for).c_str(), yes(in.boxed_in));
  std::printf("3 steering    %s° %.1f deg%s%s\n", steer_name, in.preferred_steer * kDeg,
              in.orbit_breaker ? " (orbit breaker: straight)" : "",
              in.reversing ? " (backing out)" : "");
  std::printf("4 speed       l %.2f m (heading %.2f m); v_max1 %.2f, v_max2 %.2f, v_max3 %.2f, "
              "v_max %.2f m/s; v° %.2f m/s\n",
              in.free_distance, in.free_distance_heading, in.v_max1, in.v_max2, in.v_max3, in.v_max,
              in.preferred_speed);
  std::printf("5 kappa       goal direction later %s; waited %s, sped up %s, fell in behind %s",
              in.goal_free_later ? "free" : "blocked", yes(in.waited), yes(in.sped_up),
              yes(in.fell_in_behind));
  if (ped) std::printf(", escaped %s, stepped back %s", yes(in.escaped), yes(in.stepped_back));
  std::printf("\n6 sampling    v in [%.2f, %.2f] m/s, %s in [%.1f, %.1f] deg, %zu candidates\n",
              in.speed_window.lo, in.speed_window.hi, steer_name, in.steer_window.lo * kDeg,
              in.steer_window.hi * kDeg, in.candidates.size());
  std::printf("7 filter      %d feasible over %.2f s%s%s\n", in.feasible_count, in.horizon,
              in.relaxed ? " (relaxed: margin only)" : "",
              in.fallback ? " (none: the safest candidate, a fallback)" : "");
  if (in.chosen >= 0 && static_cast<std::size_t>(in.chosen) < in.candidates.size()) {
    const InspectedCandidate& c = in.candidates[static_cast<std::size_t>(in.chosen)];
    std::printf("8 cost        chosen #%d: v %.2f m/s, %s %.1f deg, F %.4g, min clearance %.3f m\n",
                in.chosen, c.v, steer_name, c.steer * kDeg, c.cost, c.min_clearance);
  } else {
    std::printf("8 cost        nothing chosen\n");
  }
  std::printf("9 controls    behaviour %s; u_t %.2f", behaviourName(in.behaviour), in.controls.u_t);
  if (ped)
    std::printf(", heading %.1f deg\n", in.controls.heading * kDeg);
  else
    std::printf(", u_phi %.2f%s\n", in.controls.u_phi, in.controls.reverse ? ", reverse gear" : "");
  if (!with_candidates) return;
  std::printf("\n  #    v (m/s)  %s (deg)  v_limit  kept  why          clearance (m)   f1..f5 (weighted)                         F\n",
              steer_name);
  for (std::size_t k = 0; k < in.candidates.size(); ++k) {
    const InspectedCandidate& c = in.candidates[k];
    std::printf("%c %3zu  %7.2f  %9.1f  %7.2f  %4s  %-11s  %13.3f  ",
                static_cast<int>(k) == in.chosen ? '*' : ' ', k, c.v, c.steer * kDeg, c.v_limit,
                yes(c.feasible), rejectReasonName(c.reason), c.min_clearance);
    for (double f : c.f_norm) std::printf(" %7.3f", f);
    std::printf("  %9.4g\n", c.cost);
  }
}

int inspect(const InspectCommand& opt) {
  if (!std::isfinite(opt.at) || opt.at < 0.0) throw UsageError("--at must be a time >= 0 (s)");
  std::vector<AgentType> base_types;
  const Scene scene = loadSceneWithOverrides(opt.scene, base_types);
  World world = makeWorld(scene, 1);
  world.setMethod(makeMethod(scene.method));
  // Every agent the scene names must exist at the start; one may leave at its goal on the way.
  bool in_scene = false;
  for (const Agent& a : world.agents()) in_scene = in_scene || a.id == opt.agent;
  const auto agentError = [&](const std::string& message) {
    InputError e;
    e.file = scene.path;
    e.pointer = "/agents";
    e.message = message;
    throw InputErrors({e});
  };
  if (!in_scene) agentError("no agent with id " + std::to_string(opt.agent) + " (--agent)");
  // To the last control step at or before T: the record is then the decision the world takes
  // there (the world decides when its step count is a multiple of the steps per control).
  const long long per_control = std::max(1LL, std::llround(scene.control_interval / scene.dt));
  const long long target_step =
      static_cast<long long>(std::floor(opt.at / scene.dt + 1e-9)) / per_control * per_control;
  for (long long k = 0; k < target_step; ++k) world.step();
  std::size_t index = world.agents().size();
  for (std::size_t i = 0; i < world.agents().size(); ++i)
    if (world.agents()[i].id == opt.agent) index = i;
  if (index == world.agents().size())
    agentError("agent " + std::to_string(opt.agent) + " left the world before t = " +
               std::to_string(opt.at) + " s (it reached its goal; world.remove_at_goal)");
  const Snapshot snap = world.snapshot();
  std::unique_ptr<Method> method = makeMethod(scene.method);
  method->prepare(snap);
  Inspection record;
  method->decide(snap, index, &record);
  if (record.agent != opt.agent)
    throw UsageError("method '" + scene.method +
                     "' keeps no decision record; inspect needs one that does (autorvo)");
  const Agent& a = world.agents()[index];
  const AgentType& type = world.types()[static_cast<std::size_t>(a.type_index)];
  if (!opt.quiet) printInspection(record, a, type, world.time(), opt.candidates);
  if (!opt.json_out.empty()) {
    nlohmann::json j = inspectionJson(record);
    j["scene"] = scene.path;
    j["method"] = scene.method;
    j["time_s"] = world.time();
    j["type"] = type.name;
    j["state"] = {{"x", a.state.p.x}, {"y", a.state.p.y}, {"theta_rad", a.state.theta},
                  {"v_mps", a.state.v}, {"phi_rad", a.state.phi}};
    j["goal"] = {a.goal.x, a.goal.y};
    writeFileAtomic(opt.json_out, j.dump(1) + "\n");
  }
  return kOk;
}

}  // namespace

void InspectCommand::add(CLI::App& app, void (*add_scene_options)(CLI::App*, SceneOptions&)) {
  cmd = app.add_subcommand(
      "inspect",
      "explain one agent's decision at time T step by step (the GUI inspector's record; autorvo)");
  add_scene_options(cmd, scene);
  cmd->add_option("--at", at, "time (s): the scene runs to its last control step at or before it, where the agent decides")->required();
  cmd->add_option("--agent", agent, "agent id")->required();
  cmd->add_flag("--candidates", candidates, "also print every sampled candidate and its cost terms");
  cmd->add_option("--json", json_out, "write the whole record (every candidate) as JSON to FILE");
  cmd->add_flag("--quiet,-q", quiet, "print nothing but errors");
}

int InspectCommand::dispatch() const {
  if (cmd == nullptr || !*cmd) return -1;
  return inspect(*this);
}

}  // namespace arvo::cli
