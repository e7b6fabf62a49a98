#include "engine/eval/entropy_sim.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "engine/data/tracks.hpp"

namespace arvo {

namespace {

// Heading of the nearest frame to k where the agent was observed.
double dataHeading(const TrackWindow& w, std::size_t a, int k) {
  for (int r = 0; r < w.frames; ++r) {
    if (k - r >= 0 && w.at(k - r, a).seen) return w.at(k - r, a).heading;
    if (k + r < w.frames && w.at(k + r, a).seen) return w.at(k + r, a).heading;
  }
  return 0.0;
}

// World velocity of the footprint centre: v h + theta_dot l_c n for cars (spec 1.3).
Vec2 centreVelocity(const AgentType& t, const AgentState& s) {
  const Vec2 h = unitFromAngle(s.theta);
  Vec2 vel = s.v * h;
  if (t.motion == MotionModel::Car && t.wheelbase > 0.0) {
    const double theta_dot = s.v * std::tan(s.phi) / t.wheelbase;
    vel += (theta_dot * t.footprintCentre().x) * perp(h);
  }
  return vel;
}

}  // namespace

SimulatorTransition::SimulatorTransition(const TrackWindow& window, const Scene& scene,
                                         std::string method_name, MethodFactory make_method,
                                         SimulatorTransitionOptions options) {
  if (!make_method) throw std::invalid_argument("simulator transition: no method factory");
  if (options.substeps < 1) throw std::invalid_argument("simulator transition: substeps < 1");
  if (!options.goals.empty() && options.goals.size() != window.agentCount())
    throw std::invalid_argument("simulator transition: need one goal per window agent");
  auto sh = std::make_shared<Shared>();
  sh->window = window;
  sh->scene = scene;
  sh->method_name = std::move(method_name);
  sh->make_method = std::move(make_method);
  sh->options = std::move(options);
  const std::size_t n = window.agentCount();
  sh->defs.resize(n);
  sh->type_index.resize(n);
  for (std::size_t a = 0; a < n; ++a) {
    int ti = -1;
    for (std::size_t i = 0; i < scene.types.size(); ++i)
      if (scene.types[i].name == window.types[a]) ti = static_cast<int>(i);
    if (ti < 0)
      throw std::invalid_argument("simulator transition: agent " + std::to_string(window.ids[a]) +
                                  " has type '" + window.types[a] + "', unknown to the scene");
    sh->type_index[a] = ti;
    AgentDef& def = sh->defs[a];
    def.id = window.ids[a];
    def.type = window.types[a];
    const auto it = std::find_if(scene.agents.begin(), scene.agents.end(),
                                 [&](const AgentDef& d) { return d.id == window.ids[a]; });
    if (it != scene.agents.end()) {
      def.goal = it->goal;
      def.goal_tolerance = it->goal_tolerance;
      def.preferred_speed = it->preferred_speed;
      def.steer = sh->options.state_from_history ? it->steer : 0.0;
    } else {
      def.goal = window.at(window.last[a], a).p;
      const double entry_speed = std::abs(window.at(window.first[a], a).speed);
      if (sh->options.state_from_history && entry_speed >= kHistoryMovingSpeed)
        def.preferred_speed = entry_speed;
    }
    if (!sh->options.goals.empty()) def.goal = sh->options.goals[a];
  }
  // The world must contain the data: grow the scene rectangle to the tracks plus a margin.
  for (const auto& o : window.obs) {
    if (!o.seen) continue;
    sh->scene.bounds_min = {std::min(sh->scene.bounds_min.x, o.p.x - 20.0),
                            std::min(sh->scene.bounds_min.y, o.p.y - 20.0)};
    sh->scene.bounds_max = {std::max(sh->scene.bounds_max.x, o.p.x + 20.0),
                            std::max(sh->scene.bounds_max.y, o.p.y + 20.0)};
  }
  shared_ = std::move(sh);
  buildWorld();
}

SimulatorTransition::SimulatorTransition(std::shared_ptr<const Shared> shared)
    : shared_(std::move(shared)) {
  buildWorld();
}

void SimulatorTransition::buildWorld() {
  const Shared& sh = *shared_;
  WorldConfig cfg;
  cfg.dt = sh.window.frame_dt / sh.options.substeps;
  cfg.control_interval = sh.window.frame_dt;  // one decision per data frame
  cfg.seed = sh.scene.seed;
  cfg.bounds_min = sh.scene.bounds_min;
  cfg.bounds_max = sh.scene.bounds_max;
  cfg.threads = 1;  // the metric parallelises over ensemble members instead
  world_ = std::make_unique<World>(cfg, sh.scene.types, sh.scene.params);
  for (const Polygon& poly : sh.scene.obstacles) world_->addObstacle(poly);
  world_->setMethod(sh.make_method());
  if (!world_->method())
    throw std::invalid_argument("simulator transition: unknown method '" + sh.method_name + "'");
}

std::unique_ptr<TransitionModel> SimulatorTransition::clone() const {
  return std::unique_ptr<TransitionModel>(new SimulatorTransition(shared_));
}

void SimulatorTransition::initAux(std::size_t agent, int k, const double* mean,
                                  double* aux) const {
  const Shared& sh = *shared_;
  const AgentType& type = sh.scene.types[sh.type_index[agent]];
  const Vec2 c{mean[0], mean[1]}, vel{mean[2], mean[3]};
  const double speed = norm(vel);
  const double theta = speed >= sh.options.heading_from_velocity_above
                           ? angleOf(vel)
                           : dataHeading(sh.window, agent, k);
  const double along = dot(vel, unitFromAngle(theta));
  const double v = type.motion == MotionModel::Car ? std::clamp(along, 0.0, type.v_max)
                                                   : std::min(speed, type.v_max);
  const AgentDef& def = sh.defs[agent];
  aux[kAuxTheta] = theta;
  aux[kAuxSpeed] = v;
  // A scene agent starts with the steering its observed motion gives (sceneFromTracks).
  aux[kAuxPhi] = k == 0 ? sh.defs[agent].steer : 0.0;
  aux[kAuxThrottle] = 0.0;
  aux[kAuxSteer] = 0.0;
  aux[kAuxHeadingCmd] = theta;
  aux[kAuxReached] = norm(c - def.goal) <= def.goal_tolerance ? 1.0 : 0.0;
  for (int i = 0; i < 4; ++i) aux[kAuxEmitX + i] = mean[i];
  AgentMemory{}.store(aux + kAuxMemory);
}

void SimulatorTransition::step(int, const std::vector<int>& agents, const double* x,
                               const double* aux, double* x_out, double* aux_out) {
  const Shared& sh = *shared_;
  World& world = *world_;
  // Make the world hold exactly the listed agents (both sorted by id).
  {
    std::vector<AgentId> remove;
    std::size_t j = 0;
    for (const Agent& a : world.agents()) {
      while (j < agents.size() && sh.defs[agents[j]].id < a.id) ++j;
      if (j >= agents.size() || sh.defs[agents[j]].id != a.id) remove.push_back(a.id);
    }
    for (AgentId id : remove) world.removeAgent(id);
    for (std::size_t i = 0; i < agents.size(); ++i) {
      const AgentDef& def = sh.defs[agents[i]];
      if (!world.find(def.id)) {
        AgentDef d = def;
        d.position = {x[4 * i], x[4 * i + 1]};
        d.heading = aux[kAuxCount * i + kAuxTheta];
        world.addAgent(d);
      }
    }
  }
  // Write every member state in, reconciling the memory with the estimated (c, c_dot).
  for (std::size_t i = 0; i < agents.size(); ++i) {
    const int a = agents[i];
    const AgentType& type = sh.scene.types[sh.type_index[a]];
    const double* s = x + 4 * i;
    const double* m = aux + kAuxCount * i;
    const Vec2 c{s[0], s[1]}, vel{s[2], s[3]};
    AgentState st;
    st.phi = m[kAuxPhi];
    if (type.motion == MotionModel::Pedestrian) {
      const double speed = norm(vel);
      st.theta = speed > 1e-3 ? angleOf(vel) : m[kAuxTheta];
      st.v = std::min(speed, type.v_max);
    } else {
      const Vec2 delta = vel - Vec2{m[kAuxEmitVx], m[kAuxEmitVy]};
      const Vec2 h = unitFromAngle(m[kAuxTheta]);
      st.v = std::clamp(m[kAuxSpeed] + dot(delta, h), 0.0, type.v_max);
      st.theta = wrapAngle(m[kAuxTheta] + dot(delta, perp(h)) / std::max(st.v, 1.0));
    }
    st.p = c - rotate(type.footprintCentre(), st.theta);
    Controls u;
    u.u_t = m[kAuxThrottle];
    u.u_phi = m[kAuxSteer];
    u.heading = m[kAuxHeadingCmd];
    // The method's memory belongs to the member: the world is shared by all members.
    const AgentMemory memory = AgentMemory::load(m + kAuxMemory);
    world.setAgentDynamics(sh.defs[a].id, st, u, m[kAuxReached] > 0.5, memory);
  }
  for (int i = 0; i < sh.options.substeps; ++i) world.step();
  const auto& out = world.agents();
  for (std::size_t i = 0; i < agents.size(); ++i) {
    const Agent& ag = out[i];
    const AgentType& type = world.types()[ag.type_index];
    const Vec2 c = footprintCentreOf(type, ag.state);
    const Vec2 vel = centreVelocity(type, ag.state);
    double* s = x_out + 4 * i;
    double* m = aux_out + kAuxCount * i;
    s[0] = c.x;
    s[1] = c.y;
    s[2] = vel.x;
    s[3] = vel.y;
    m[kAuxTheta] = ag.state.theta;
    m[kAuxSpeed] = ag.state.v;
    m[kAuxPhi] = ag.state.phi;
    m[kAuxThrottle] = ag.last_controls.u_t;
    m[kAuxSteer] = ag.last_controls.u_phi;
    m[kAuxHeadingCmd] = ag.last_controls.heading;
    m[kAuxReached] = ag.reached_goal ? 1.0 : 0.0;
    ag.memory.store(m + kAuxMemory);
    for (int j = 0; j < 4; ++j) m[kAuxEmitX + j] = s[j];
  }
}

std::vector<Vec2> goalsFromTracks(const std::vector<TrajectoryRow>& rows, const TrackWindow& w,
                                  int goal_after, bool carry_on) {
  const std::size_t n = w.agentCount();
  std::vector<Vec2> goals(n);
  std::vector<const TrajectoryRow*> last(n, nullptr);
  std::vector<std::vector<const TrajectoryRow*>> seen(n);  // rows in [first_frame, target]
  const std::int64_t target = w.first_frame + goal_after;
  for (std::size_t a = 0; a < n; ++a) goals[a] = w.at(w.last[a], a).p;
  for (const TrajectoryRow& r : rows) {
    if (r.frame > target || r.frame < w.first_frame) continue;
    const auto it = std::lower_bound(w.ids.begin(), w.ids.end(), r.id);
    if (it == w.ids.end() || *it != r.id) continue;
    const std::size_t a = static_cast<std::size_t>(it - w.ids.begin());
    seen[a].push_back(&r);
    if (!last[a] || r.frame > last[a]->frame) {
      last[a] = &r;
      goals[a] = {r.x, r.y};
    }
  }
  if (!carry_on) return goals;
  // WindowOptions::goal_carries_on: one that leaves before the goal frame carries on.
  for (std::size_t a = 0; a < n; ++a) {
    const TrajectoryRow* e = last[a];
    if (!e || e->frame >= target) continue;
    const TrajectoryRow* b = e;
    for (const TrajectoryRow* r : seen[a])
      if (r->t < b->t && e->t - r->t <= kGoalCarrySeconds + 1e-9) b = r;
    goals[a] = carriedGoal({b->x, b->y}, b->t, {e->x, e->y}, e->t,
                           static_cast<double>(target - e->frame) * w.frame_dt);
  }
  return goals;
}

EntropyResult evaluateMethodEntropy(const std::vector<TrajectoryRow>& rows, std::int64_t start_frame,
                                    int frames, const Scene& scene, const std::string& method_name,
                                    SimulatorTransition::MethodFactory make_method,
                                    const EntropyOptions& options, int goal_after,
                                    SimulatorTransitionOptions sim_options) {
  const TrackWindow window = makeTrackWindow(rows, start_frame, frames);
  if (sim_options.goals.empty()) {
    sim_options.goals = goalsFromTracks(rows, window, goal_after, sim_options.goal_carries_on);
    for (std::size_t a = 0; a < window.agentCount(); ++a)
      for (const AgentDef& d : scene.agents)
        if (d.id == window.ids[a]) sim_options.goals[a] = d.goal;
  }
  const SimulatorTransition f(window, scene, method_name, std::move(make_method),
                              std::move(sim_options));
  return evaluateEntropy(window, f, options);
}

}  // namespace arvo
