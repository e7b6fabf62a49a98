// The world: agents, obstacles, a fixed-dt step in two phases (decide from a read-only snapshot,
// then integrate), and the Method interface navigation methods implement.
#pragma once
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "engine/core/agent_type.hpp"
#include "engine/core/geometry.hpp"
#include "engine/core/kinematics.hpp"
#include "engine/core/params.hpp"
#include "engine/core/spatial_index.hpp"

namespace arvo {

using AgentId = std::int64_t;  ///< stable id, never reused within a world

/// Behaviour label recorded per agent per control step (AutoRVO's b).
/// Reverse (backing out of a jam) is beyond the paper's four labels.
enum class Behaviour : std::uint8_t { Ahead = 0, Left, Right, Wait, None, Reverse };
const char* behaviourName(Behaviour b);

/// How an agent is created (scene files map 1:1 onto this). Defaults are documented per field.
struct AgentDef {
  AgentId id = -1;             ///< -1: assigned by the world (next free id)
  std::string type = "car";    ///< agent type name
  Vec2 position;               ///< footprint centre (m)
  double heading = 0.0;        ///< rad, 0 = +x, counter-clockwise
  double speed = 0.0;          ///< initial speed along the heading (m/s), in [-v_reverse, v_max]
  double steer = 0.0;          ///< initial steering angle (rad), |steer| <= phi_max; 0 for pedestrians
  Vec2 goal;                   ///< goal for the footprint centre (m)
  double goal_tolerance = 1.0; ///< m, > 0: the agent is "at goal" within this distance
  /// Speed the agent would like when unobstructed (m/s); <= 0 means "type default"
  /// (the method's own rule, e.g. v_max/2 for AutoRVO).
  double preferred_speed = 0.0;
};

/// Per-agent memory a method carries from one control step to the next. decide() returns the
/// new value in Decision::memory and the world stores it on the agent together with the controls
/// (integrate phase), so it is deterministic and independent of agent order and thread count.
/// Methods that do not use it return the default, which resets it. AutoRVO keeps its turning
/// round and liveness state here (docs/autorvo-method.md).
struct AgentMemory {
  /// The vehicle is turning round with f5 left out (autorvo.turn_round_standing_angle): it goes
  /// on until its target is within that angle, moving or not.
  bool turning_round = false;
  // Liveness (autorvo.liveness; docs/autorvo-method.md, "Liveness"). Other agents read these
  // from the snapshot, so a wait-for relation is one control step old, the same for everyone.
  double best_route = std::numeric_limits<double>::infinity();  ///< least route to goal seen (m)
  double since_progress = 0.0;  ///< s since best_route last shrank by the progress step
  AgentId waits_for = -1;       ///< stuck: the agent in its way (-1: none, or not stuck)
  AgentId makes_way_for = -1;   ///< it is making way for this agent (-1: not)
  double yielded = 0.0;         ///< s spent making way while stuck (bounded by yield_limit)
  bool boxed_in = false;        ///< asked to make way, it has no room to move in any direction

  /// Number of doubles store() writes (the Entropy ensemble carries memory per member).
  static constexpr int kDoubles = 7;
  void store(double* out) const {
    const double v[kDoubles] = {turning_round ? 1.0 : 0.0, best_route,
                                since_progress, static_cast<double>(waits_for),
                                static_cast<double>(makes_way_for), yielded,
                                boxed_in ? 1.0 : 0.0};
    for (int k = 0; k < kDoubles; ++k) out[k] = v[k];
  }
  static AgentMemory load(const double* in) {
    AgentMemory m;
    m.turning_round = in[0] != 0.0;
    m.best_route = in[1];
    m.since_progress = in[2];
    m.waits_for = static_cast<AgentId>(in[3]);
    m.makes_way_for = static_cast<AgentId>(in[4]);
    m.yielded = in[5];
    m.boxed_in = in[6] != 0.0;
    return m;
  }
};

/// One agent as the world stores it. The type is a resolved copy (scene overrides applied).
struct Agent {
  AgentId id = -1;
  int type_index = 0;          ///< index into World::types()
  AgentState state;
  Vec2 goal;
  double goal_tolerance = 1.0;
  double preferred_speed = 0.0;
  bool reached_goal = false;   ///< latched once within tolerance
  Controls last_controls;
  Behaviour behaviour = Behaviour::None;
  AgentMemory memory;          ///< the method's memory from the last control step
  /// The last control step's choice was replaced by braking (Decision::safety_brake).
  bool safety_brake = false;
};

/// What a method returns for one agent: car-like controls, or a holonomic velocity.
struct Decision {
  bool holonomic = false;
  Controls controls;
  HolonomicCommand command;
  Behaviour behaviour = Behaviour::None;
  AgentMemory memory;          ///< stored on the agent for the next control step
  /// The method's own choice was replaced by braking in Method::resolve (AutoRVO's safety
  /// shield, docs/autorvo-method.md "The safety guarantee").
  bool safety_brake = false;
};

/// Read-only view of the world at the start of a control step. Methods see only this.
struct Snapshot {
  double time = 0.0;                      ///< s
  double dt = 1.0 / 30.0;                 ///< integration step (s)
  double control_interval = 0.1;          ///< tau (s)
  const std::vector<AgentType>* types = nullptr;
  const std::vector<Agent>* agents = nullptr;       ///< dense, ordered by id
  const std::vector<PlacedShape>* shapes = nullptr; ///< agents' world shapes, same order
  const std::vector<Polygon>* obstacles = nullptr;
  const SpatialIndex* index = nullptr;    ///< over footprint bounding circles
  const ParamSet* params = nullptr;
  std::uint64_t seed = 0;
  std::uint64_t step = 0;

  const AgentType& typeOf(const Agent& a) const { return (*types)[a.type_index]; }
};

/// Optional per-decision inspection record (GUI inspector); methods fill it when non-null.
struct Inspection;

/// A navigation method: decides one agent's controls from the snapshot. decide() must be
/// thread-safe and depend only on its arguments (determinism across thread counts).
class Method {
 public:
  virtual ~Method() = default;
  virtual std::string name() const = 0;
  /// Called once per control step, before any decide(), single-threaded: cache parameters here.
  virtual void prepare(const Snapshot& snap) { (void)snap; }
  virtual Decision decide(const Snapshot& snap, std::size_t agent_index,
                          Inspection* inspect) const = 0;
  /// Called once per control step after every decide(), single-threaded, with all decisions
  /// (indexed like snap.agents): a method may revise them jointly here (AutoRVO's safety
  /// shield). Must depend only on its arguments.
  virtual void resolve(const Snapshot& snap, std::vector<Decision>& decisions) {
    (void)snap;
    (void)decisions;
  }
};

/// Factory registry of methods by name.
class MethodRegistry {
 public:
  using Factory = std::unique_ptr<Method> (*)();
  struct Entry {
    std::string name;
    std::string description;
    Factory make;
  };
  static MethodRegistry& instance();
  void add(Entry e);
  const Entry* find(const std::string& name) const;
  const std::vector<Entry>& all() const { return entries_; }

 private:
  std::vector<Entry> entries_;
};

struct WorldConfig {
  double dt = 1.0 / 30.0;        ///< integration step (s)
  double control_interval = 0.1; ///< tau (s), a whole multiple of dt
  std::uint64_t seed = 1;
  Vec2 bounds_min{-50, -50};     ///< world rectangle (m)
  Vec2 bounds_max{50, 50};
  int threads = 1;               ///< decide-phase threads (results do not depend on it)
};

class World {
 public:
  World(WorldConfig cfg, std::vector<AgentType> types, ParamSet params);

  /// Adds an agent; throws std::invalid_argument on unknown type or duplicate id.
  AgentId addAgent(const AgentDef& def);
  bool removeAgent(AgentId id);
  /// Overwrites an agent's dynamic state, held controls, goal latch and method memory (id, type
  /// and goal stay). State estimators write ensemble members into the world this way (Entropy
  /// metric, spec 1.4), so each member carries its own memory. Returns false if the id is unknown.
  bool setAgentDynamics(AgentId id, const AgentState& state, const Controls& last_controls,
                        bool reached_goal, const AgentMemory& memory = {});
  void addObstacle(Polygon poly);
  void setMethod(std::unique_ptr<Method> m);
  void setParams(ParamSet p) { params_ = std::move(p); }

  /// Advances one dt. Every control interval, all agents decide from one snapshot first.
  void step();

  const std::vector<Agent>& agents() const { return agents_; }
  const std::vector<AgentType>& types() const { return types_; }
  const std::vector<Polygon>& obstacles() const { return obstacles_; }
  const std::vector<PlacedShape>& shapes() const { return shapes_; }
  const Agent* find(AgentId id) const;
  int typeIndex(const std::string& name) const;  ///< -1 if unknown
  const WorldConfig& config() const { return cfg_; }
  const ParamSet& params() const { return params_; }
  const Method* method() const { return method_.get(); }
  double time() const { return static_cast<double>(step_count_) * cfg_.dt; }
  std::uint64_t stepCount() const { return step_count_; }
  /// Builds a snapshot of the current state (used by step() and by inspectors), with a neighbour
  /// index of the current shapes. Not thread-safe: call from one thread, between steps.
  Snapshot snapshot() const;
  /// FNV-1a hash of all agents' ids and state bits (determinism tests).
  std::uint64_t stateHash() const;
  /// Wall time of the last decide phase divided by the agents that decided (us); 0 if none.
  /// The joint resolve phase (Method::resolve) is included, shared out over the agents.
  double lastMeanDecisionMicros() const { return last_decide_us_; }
  /// Wall time of the last joint resolve phase alone (Method::resolve; us).
  double lastResolveMicros() const { return last_resolve_us_; }
  /// Decisions the method's resolve phase replaced by braking since the world was made.
  std::uint64_t safetyBrakes() const { return safety_brakes_; }

 private:
  void refreshShapes();
  void decideAll();

  WorldConfig cfg_;
  std::vector<AgentType> types_;
  ParamSet params_;
  std::vector<Agent> agents_;            ///< ordered by id
  std::vector<PlacedShape> shapes_;
  std::vector<Circle> type_bounds_;  ///< step(): each type's shape.boundingCircle()
  std::vector<Polygon> obstacles_;
  mutable SpatialIndex index_;  ///< rebuilt by snapshot()
  std::unique_ptr<Method> method_;
  std::vector<Decision> decisions_;
  std::uint64_t step_count_ = 0;
  AgentId next_id_ = 0;
  int steps_per_control_ = 3;
  double last_decide_us_ = 0.0;
  std::uint64_t safety_brakes_ = 0;
  double last_resolve_us_ = 0.0;
};

}  // namespace arvo
