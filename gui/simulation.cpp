#include "gui/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "autorvo/registry.hpp"
#include "gui/editor_model.hpp"

namespace arvo::gui {

namespace {

std::string shellQuote(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                        "0123456789_-./=,:+") == std::string::npos)
    return s;
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace

Simulation::Simulation() {
  initialiseRegistry();
  params_ = ParamSet::defaults();
}

Simulation::~Simulation() = default;

void Simulation::load(const Scene& scene) {
  method_ = makeMethod(scene.method) ? scene.method : "autorvo";
  seed_ = scene.seed;
  params_ = scene.params;
  reset(scene);
}

void Simulation::reset(const Scene& scene) {
  scene_ = scene;
  run_seed_ = seed_;
  Scene s = scene;
  s.seed = seed_;
  s.params = params_;
  auto w = std::make_unique<World>(makeWorld(s));  // throws std::invalid_argument
  std::unique_ptr<Method> m = makeMethod(method_);
  if (!m) throw std::invalid_argument("unknown method '" + method_ + "'");
  w->setMethod(std::move(m));
  world_ = std::move(w);
  inspector_ = makeMethod(method_);
  checker_ = std::make_unique<ContactChecker>(world_->obstacles());
  timeline_.clear();
  changes_.clear();
  changes_.push_back({0, method_, params_});
  record_stride_ = 1;
  seen_pairs_.clear();
  stats_ = Stats{};
  stats_.min_separation_run = std::numeric_limits<double>::infinity();
  updateStats(0.0);
  record();
}

RunReplay::RunReplay(const Scene& scene, std::uint64_t seed, const std::vector<RunChange>& changes,
                     int threads)
    : changes_(&changes) {
  Scene s = scene;
  s.seed = seed;
  s.params = changes.front().params;
  world_ = std::make_unique<World>(makeWorld(s, threads));  // throws std::invalid_argument
  std::unique_ptr<Method> m = makeMethod(changes.front().method);
  if (!m) throw std::invalid_argument("unknown method '" + changes.front().method + "'");
  world_->setMethod(std::move(m));
}

void RunReplay::applyDue() {
  const std::vector<RunChange>& c = *changes_;
  while (next_ < c.size() && c[next_].step <= world_->stepCount()) {
    world_->setParams(c[next_].params);
    world_->setMethod(makeMethod(c[next_].method));
    ++next_;
  }
}

void RunReplay::step() {
  applyDue();
  world_->step();
}

void Simulation::replayTo(std::uint64_t target) {
  // Deterministic world: rebuild and step again with the same method/parameter changes.
  RunReplay replay(scene_, run_seed_, changes_);
  while (replay.world().stepCount() < target) replay.step();
  replay.applyDue();
  const std::size_t next = replay.applied();
  world_ = replay.release();
  // The changes after the target are undone by the replay: keep the live values of the target.
  changes_.erase(changes_.begin() + static_cast<std::ptrdiff_t>(next), changes_.end());
  method_ = changes_.back().method;
  params_ = changes_.back().params;
  inspector_ = makeMethod(method_);
}

void Simulation::step() {
  if (!atLiveEnd()) {
    const std::uint64_t target = shown().step;
    timeline_.resize(static_cast<std::size_t>(cursor_) + 1);
    if (world_->stepCount() != target) replayTo(target);
  }
  const auto t0 = std::chrono::steady_clock::now();
  world_->step();
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  updateStats(ms);
  if (world_->stepCount() % static_cast<std::uint64_t>(record_stride_) == 0) record();
}

void Simulation::run(int n) {
  for (int i = 0; i < n; ++i) step();
}

void Simulation::record() {
  Frame f;
  f.step = world_->stepCount();
  f.time = world_->time();
  f.agents = world_->agents();
  timeline_.push_back(std::move(f));
  if (limit_ > 2 && static_cast<int>(timeline_.size()) > limit_) {
    // Thin out: keep every other frame (the first and the last always stay).
    std::vector<Frame> kept;
    for (std::size_t i = 0; i < timeline_.size(); i += 2) kept.push_back(std::move(timeline_[i]));
    if (kept.back().step != timeline_.back().step) kept.push_back(std::move(timeline_.back()));
    timeline_ = std::move(kept);
    record_stride_ *= 2;
  }
  cursor_ = static_cast<int>(timeline_.size()) - 1;
}

void Simulation::scrub(int frame) {
  cursor_ = std::clamp(frame, 0, static_cast<int>(timeline_.size()) - 1);
}

bool Simulation::setMethod(const std::string& name) {
  std::unique_ptr<Method> m = makeMethod(name);
  if (!m) return false;
  method_ = name;
  world_->setMethod(std::move(m));
  inspector_ = makeMethod(name);
  changes_.push_back({world_->stepCount(), method_, params_});
  return true;
}

std::string Simulation::setParam(const std::string& name, double value) {
  if (auto e = params_.set(name, value)) return *e;
  world_->setParams(params_);
  changes_.push_back({world_->stepCount(), method_, params_});
  return "";
}

void Simulation::setParams(const ParamSet& p) {
  params_ = p;
  world_->setParams(params_);
  changes_.push_back({world_->stepCount(), method_, params_});
}

void Simulation::updateStats(double step_ms) {
  const World& w = *world_;
  std::vector<std::int64_t> ids;
  for (const Agent& a : w.agents()) ids.push_back(a.id);
  ContactReport report;
  checker_->check(w.shapes(), report, &ids, 0.0);
  stats_.agents = static_cast<int>(w.agents().size());
  stats_.at_goal = 0;
  for (const Agent& a : w.agents()) stats_.at_goal += a.reached_goal;
  // Agents only leave the simulated world at their goal (world.remove_at_goal).
  stats_.at_goal += std::max(0, static_cast<int>(scene_.agents.size()) - stats_.agents);
  stats_.collision_pairs = static_cast<int>(report.agent_pairs.size());
  stats_.obstacle_hits = static_cast<int>(report.obstacle_hits.size());
  for (const PairContact& c : report.agent_pairs) {
    const std::pair<AgentId, AgentId> key{c.id_a, c.id_b};
    if (std::find(seen_pairs_.begin(), seen_pairs_.end(), key) == seen_pairs_.end())
      seen_pairs_.push_back(key);
  }
  stats_.collisions_total = static_cast<int>(seen_pairs_.size());
  stats_.min_separation = report.min_separation;
  stats_.min_separation_run = std::min(stats_.min_separation_run, report.min_separation);
  stats_.step_ms = step_ms;
  stats_.decide_us = w.lastMeanDecisionMicros();
}

bool Simulation::inspect(AgentId id, Inspection& out) const {
  out = Inspection{};
  const std::vector<Agent>& agents = world_->agents();
  for (std::size_t i = 0; i < agents.size(); ++i) {
    if (agents[i].id != id) continue;
    const Snapshot snap = world_->snapshot();
    inspector_->prepare(snap);
    inspector_->decide(snap, i, &out);
    return true;
  }
  return false;
}

std::string runCommandLine(const std::string& binary, const std::string& scene_path,
                           const std::string& method, std::uint64_t seed, std::uint64_t steps,
                           const ParamSet& params, const ParamSet& scene_params) {
  std::ostringstream os;
  os << binary << " run " << shellQuote(scene_path.empty() ? "SCENE.json" : scene_path)
     << " --method " << method << " --seed " << seed;
  if (steps > 0) os << " --steps " << steps;
  for (const ParamSpec& spec : ParamTable::instance().all()) {
    const double live = params.get(spec.name);
    const auto it = scene_params.values().find(spec.name);
    if (it != scene_params.values().end() && it->second == live) continue;
    os << " --set " << shellQuote(spec.name + "=" + params.toString(spec.name));
  }
  return os.str();
}

std::string Simulation::cliCommand(const std::string& scene_path, const std::string& binary) const {
  const std::uint64_t steps = world_ ? world_->stepCount() : 0;
  return runCommandLine(binary, scene_path, method_, seed_, steps, params_, scene_.params);
}

RunHistory Simulation::history() const {
  RunHistory h;
  h.scene = scene_;
  h.seed = run_seed_;
  h.changes = changes_;
  h.steps = world_ ? world_->stepCount() : 0;
  return h;
}

std::size_t Simulation::liveChanges() const {
  return static_cast<std::size_t>(std::count_if(changes_.begin(), changes_.end(),
                                                [](const RunChange& c) { return c.step > 0; }));
}

}  // namespace arvo::gui
