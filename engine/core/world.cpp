#include "engine/core/world.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <thread>

namespace arvo {

const char* behaviourName(Behaviour b) {
  switch (b) {
    case Behaviour::Ahead: return "ahead";
    case Behaviour::Left: return "left";
    case Behaviour::Right: return "right";
    case Behaviour::Wait: return "wait";
    case Behaviour::Reverse: return "reverse";
    case Behaviour::None: break;
  }
  return "none";
}

MethodRegistry& MethodRegistry::instance() {
  static MethodRegistry registry;
  return registry;
}

void MethodRegistry::add(Entry e) {
  if (find(e.name)) throw std::logic_error("method registered twice: " + e.name);
  entries_.push_back(std::move(e));
}

const MethodRegistry::Entry* MethodRegistry::find(const std::string& name) const {
  for (const Entry& e : entries_)
    if (e.name == name) return &e;
  return nullptr;
}

World::World(WorldConfig cfg, std::vector<AgentType> types, ParamSet params)
    : cfg_(cfg), types_(std::move(types)), params_(std::move(params)) {
  if (!(cfg_.dt > 0.0) || !(cfg_.control_interval > 0.0))
    throw std::invalid_argument("dt and control_interval must be > 0");
  const double ratio = cfg_.control_interval / cfg_.dt;
  steps_per_control_ = std::max(1, static_cast<int>(std::lround(ratio)));
  if (std::fabs(ratio - steps_per_control_) > 1e-6)
    throw std::invalid_argument("control_interval must be a whole multiple of dt");
  cfg_.threads = std::max(1, cfg_.threads);
}

int World::typeIndex(const std::string& name) const {
  for (std::size_t i = 0; i < types_.size(); ++i)
    if (types_[i].name == name) return static_cast<int>(i);
  return -1;
}

const Agent* World::find(AgentId id) const {
  auto it = std::lower_bound(agents_.begin(), agents_.end(), id,
                             [](const Agent& a, AgentId v) { return a.id < v; });
  return (it != agents_.end() && it->id == id) ? &*it : nullptr;
}

AgentId World::addAgent(const AgentDef& def) {
  const int ti = typeIndex(def.type);
  if (ti < 0) throw std::invalid_argument("unknown agent type '" + def.type + "'");
  AgentId id = def.id >= 0 ? def.id : next_id_;
  if (find(id)) throw std::invalid_argument("duplicate agent id " + std::to_string(id));
  next_id_ = std::max(next_id_, id + 1);

  const AgentType& type = types_[ti];
  Agent a;
  a.id = id;
  a.type_index = ti;
  a.state.theta = def.heading;
  // Files give the footprint centre; the state holds the body origin (rear axle for cars).
  a.state.p = def.position - rotate(type.footprintCentre(), def.heading);
  a.state.v = std::clamp(def.speed, -type.v_reverse, type.v_max);
  a.state.phi = type.motion == MotionModel::Car ? std::clamp(def.steer, -type.phi_max, type.phi_max)
                                                : 0.0;
  a.goal = def.goal;
  a.goal_tolerance = def.goal_tolerance;
  a.preferred_speed = def.preferred_speed;
  a.last_controls.heading = def.heading;

  auto it = std::lower_bound(agents_.begin(), agents_.end(), id,
                             [](const Agent& x, AgentId v) { return x.id < v; });
  const auto pos = it - agents_.begin();
  agents_.insert(it, a);
  shapes_.insert(shapes_.begin() + pos, placeShape(type.shape, poseOf(a.state)));
  return id;
}

bool World::removeAgent(AgentId id) {
  auto it = std::lower_bound(agents_.begin(), agents_.end(), id,
                             [](const Agent& a, AgentId v) { return a.id < v; });
  if (it == agents_.end() || it->id != id) return false;
  shapes_.erase(shapes_.begin() + (it - agents_.begin()));
  agents_.erase(it);
  return true;
}

bool World::setAgentDynamics(AgentId id, const AgentState& state, const Controls& last_controls,
                             bool reached_goal, const AgentMemory& memory) {
  auto it = std::lower_bound(agents_.begin(), agents_.end(), id,
                             [](const Agent& a, AgentId v) { return a.id < v; });
  if (it == agents_.end() || it->id != id) return false;
  it->state = state;
  it->last_controls = last_controls;
  it->reached_goal = reached_goal;
  it->memory = memory;
  const auto pos = static_cast<std::size_t>(it - agents_.begin());
  placeShapeInto(types_[it->type_index].shape, poseOf(state), shapes_[pos]);
  return true;
}

void World::addObstacle(Polygon poly) { obstacles_.push_back(std::move(poly)); }

void World::setMethod(std::unique_ptr<Method> m) { method_ = std::move(m); }

void World::refreshShapes() {
  shapes_.resize(agents_.size());
  for (std::size_t i = 0; i < agents_.size(); ++i)
    placeShapeInto(types_[agents_[i].type_index].shape, poseOf(agents_[i].state), shapes_[i]);
}

Snapshot World::snapshot() const {
  Snapshot s;
  s.time = time();
  s.dt = cfg_.dt;
  s.control_interval = cfg_.control_interval;
  s.types = &types_;
  s.agents = &agents_;
  s.shapes = &shapes_;
  s.obstacles = &obstacles_;
  // The neighbour index is rebuilt for every snapshot: between steps the shapes have moved and
  // sinks may have removed agents (the index holds positions into agents_), so an inspector's
  // snapshot with the index of the last decide found the wrong neighbours.
  std::vector<Circle> bounds(shapes_.size());
  for (std::size_t i = 0; i < shapes_.size(); ++i) bounds[i] = shapes_[i].bound;
  index_.build(bounds, WorldParams::from(params_).neighbour_cell);
  s.index = &index_;
  s.params = &params_;
  s.seed = cfg_.seed;
  s.step = step_count_;
  return s;
}

void World::decideAll() {
  decisions_.assign(agents_.size(), Decision{});
  if (!method_ || agents_.empty()) {
    last_decide_us_ = 0.0;
    return;
  }
  const Snapshot snap = snapshot();
  method_->prepare(snap);

  // Each agent's decision depends only on the snapshot, so any split over threads gives the
  // same results. Decision wall time is summed per thread, then over threads in fixed order.
  const int nthreads = std::min<int>(cfg_.threads, static_cast<int>(agents_.size()));
  std::vector<double> micros(nthreads, 0.0);
  // One clock reading per thread and step, not per decision: two readings cost as much as an
  // ORCA decision's neighbour search.
  auto work = [&](int t) {
    using clock = std::chrono::steady_clock;
    const auto t0 = clock::now();
    for (std::size_t i = t; i < agents_.size(); i += nthreads)
      decisions_[i] = method_->decide(snap, i, nullptr);
    micros[t] = std::chrono::duration<double, std::micro>(clock::now() - t0).count();
  };
  if (nthreads == 1) {
    work(0);
  } else {
    std::vector<std::thread> pool;
    for (int t = 1; t < nthreads; ++t) pool.emplace_back(work, t);
    work(0);
    for (auto& th : pool) th.join();
  }
  const auto r0 = std::chrono::steady_clock::now();
  method_->resolve(snap, decisions_);
  last_resolve_us_ =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - r0).count();
  double total = last_resolve_us_;
  for (double m : micros) total += m;
  for (const Decision& d : decisions_) safety_brakes_ += d.safety_brake ? 1 : 0;
  last_decide_us_ = total / static_cast<double>(agents_.size());
}

namespace {
// norm(d) <= limit, without the hypot where the squared length already says no: hypot is
// within an ulp of the exact length and d's squared length within a few, far inside the
// relative 1e-9 left here, so the answer is norm's (NaN, infinite and tiny values go to norm).
bool withinDistance(Vec2 d, double limit) {
  const double d2 = d.x * d.x + d.y * d.y;
  if (limit > 1e-100 && limit < 1e100 && d2 > limit * limit * (1.0 + 1e-9)) return false;
  return norm(d) <= limit;
}
}  // namespace

void World::step() {
  // Sinks: removed one step after arrival, so observers see every agent at its goal once.
  if (WorldParams::from(params_).remove_at_goal) {
    for (std::size_t i = agents_.size(); i-- > 0;) {
      if (!agents_[i].reached_goal) continue;
      // Decisions hold between control steps and are indexed like agents_.
      if (i < decisions_.size()) decisions_.erase(decisions_.begin() + static_cast<std::ptrdiff_t>(i));
      removeAgent(agents_[i].id);
    }
  }
  if (step_count_ % static_cast<std::uint64_t>(steps_per_control_) == 0) {
    decideAll();
    for (std::size_t i = 0; i < agents_.size(); ++i) {
      agents_[i].behaviour = decisions_[i].behaviour;
      agents_[i].memory = decisions_[i].memory;
      agents_[i].safety_brake = decisions_[i].safety_brake;
      if (!decisions_[i].holonomic) agents_[i].last_controls = decisions_[i].controls;
    }
  }
  // Each agent's shape is placed as soon as it has moved (refreshShapes' placement, agent by
  // agent), so a holonomic step hands its heading's sincos on to the placement.
  shapes_.resize(agents_.size());
  // Each type's body bound once per step, not once per agent (the same circle).
  type_bounds_.resize(types_.size());
  for (std::size_t t = 0; t < types_.size(); ++t) type_bounds_[t] = types_[t].shape.boundingCircle();
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    Agent& a = agents_[i];
    const AgentType& type = types_[a.type_index];
    const Decision& d = i < decisions_.size() ? decisions_[i] : Decision{};
    Vec2 heading;
    if (d.holonomic)
      a.state = stepHolonomic(type, a.state, d.command, cfg_.dt, &heading);
    else
      a.state = stepAgent(type, a.state, a.last_controls, cfg_.dt);
    if (!a.reached_goal && withinDistance(footprintCentreOf(type, a.state) - a.goal, a.goal_tolerance))
      a.reached_goal = true;
    placeShapeInto(type.shape, poseOf(a.state), shapes_[i], d.holonomic ? &heading : nullptr,
                   &type_bounds_[static_cast<std::size_t>(a.type_index)]);
  }
  ++step_count_;
}

std::uint64_t World::stateHash() const {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&h](const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) {
      h ^= p[i];
      h *= 1099511628211ull;
    }
  };
  for (const Agent& a : agents_) {
    mix(&a.id, sizeof a.id);
    const double v[5] = {a.state.p.x, a.state.p.y, a.state.theta, a.state.v, a.state.phi};
    mix(v, sizeof v);
  }
  return h;
}

}  // namespace arvo
