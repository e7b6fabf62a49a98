// The simulator as the Entropy metric's one-frame transition function (spec 1.3-1.4).
//
// State per agent: footprint centre and its world velocity (x, y, vx, vy), metres and m/s.
// The simulator needs more (heading, speed, steering, held controls, goal latch); that rides
// along as the model's per-agent memory and is reconciled with the estimated state with the
// spec's noise-injection rule: a pedestrian takes the new velocity vector; a car keeps its
// steering, takes the change of velocity along its heading as speed (clamped to [0, v_max]) and
// the lateral change as a heading turn (delta . n) / max(v, 1 m/s), so it never reverses.
//
// Timing: the data frame interval need not be a multiple of the simulator's control interval
// (DUT runs at 23.98 fps, the simulator re-plans every 0.1 s). So one call = one data frame =
// ONE control decision of every agent, integrated over `substeps` equal steps of
// frame_dt / substeps. The method therefore re-plans at the data frame rate.
//
// Methods come from a factory (autorvo/registry.hpp makeMethod), so the engine does not link
// the methods library.
#pragma once
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "engine/eval/entropy.hpp"
#include "engine/core/scene.hpp"
#include "engine/core/world.hpp"

namespace arvo {

struct SimulatorTransitionOptions {
  int substeps = 1;  ///< integration steps per data frame (>= 1); one decision per frame
  /// Per window agent goal (m); empty = the scene agent with the same id, else the agent's last
  /// observed position in the window (where it disappears).
  std::vector<Vec2> goals;
  /// m/s: an entering agent whose mean speed is below this takes the data heading instead of
  /// its velocity direction (finite-difference directions of slow agents are noise).
  double heading_from_velocity_above = 0.5;
  /// Agents take the state their observed motion gives up to their first frame (never later):
  /// scene agents their scene's preferred speed and steering (sceneFromTracks'
  /// history_seconds), agents entering later their observed entry speed as preferred speed.
  /// false: every steering starts at 0 and entering agents keep the method's preferred speed.
  bool state_from_history = true;
  /// Goals of agents leaving before goal_after frames (WindowOptions::goal_carries_on).
  bool goal_carries_on = true;
};

/// Per-agent memory layout (doubles) of SimulatorTransition.
enum SimulatorAux : int {
  kAuxTheta = 0, kAuxSpeed, kAuxPhi, kAuxThrottle, kAuxSteer, kAuxHeadingCmd, kAuxReached,
  kAuxEmitX, kAuxEmitY, kAuxEmitVx, kAuxEmitVy,
  /// The method's per-agent memory (AgentMemory::store): part of each member's state.
  kAuxMemory,
  kAuxTurningRound = kAuxMemory,  ///< AgentMemory::turning_round (0 or 1)
  kAuxBestRoute,                  ///< AgentMemory::best_route (m, +inf: none yet)
    kAuxCount = kAuxMemory + AgentMemory::kDoubles
};

class SimulatorTransition : public TransitionModel {
 public:
  using MethodFactory = std::function<std::unique_ptr<Method>()>;
  /// The scene gives types, parameters, obstacles, bounds, seed and (by id) goals, goal
  /// tolerances and preferred speeds. Window agent types must exist in scene.types; data must be
  /// in metres. Throws std::invalid_argument otherwise.
  SimulatorTransition(const TrackWindow& window, const Scene& scene, std::string method_name,
                      MethodFactory make_method, SimulatorTransitionOptions options = {});

  std::string name() const override { return shared_->method_name; }
  int auxDim() const override { return kAuxCount; }
  void initAux(std::size_t agent, int k, const double* mean, double* aux) const override;
  void step(int k, const std::vector<int>& agents, const double* x, const double* aux,
            double* x_out, double* aux_out) override;
  std::unique_ptr<TransitionModel> clone() const override;

  /// Goal used for a window agent (m).
  Vec2 goal(std::size_t agent) const { return shared_->defs[agent].goal; }

 private:
  struct Shared {
    TrackWindow window;
    Scene scene;
    std::string method_name;
    MethodFactory make_method;
    SimulatorTransitionOptions options;
    std::vector<AgentDef> defs;   ///< per window agent: id, type, goal, tolerance, v_pref
    std::vector<int> type_index;  ///< per window agent, into scene.types
  };
  explicit SimulatorTransition(std::shared_ptr<const Shared> shared);
  void buildWorld();

  std::shared_ptr<const Shared> shared_;
  std::unique_ptr<World> world_;
};

/// One call for the `evaluate` command: the window [start_frame, start_frame + frames) of `rows`,
/// the method as its transition, and the metric. Agents of the scene keep the scene's goal; the
/// others get goalsFromTracks(rows, window, goal_after).
EntropyResult evaluateMethodEntropy(const std::vector<TrajectoryRow>& rows, std::int64_t start_frame,
                                    int frames, const Scene& scene, const std::string& method_name,
                                    SimulatorTransition::MethodFactory make_method,
                                    const EntropyOptions& options, int goal_after = 100,
                                    SimulatorTransitionOptions sim_options = {});

/// Goals by the paper's rule for each window agent: its position `goal_after` frames after the
/// window start, or where it disappears (its last row up to then), carried on at its last
/// velocity to that frame with `carry_on` (WindowOptions::goal_carries_on). `rows` may extend
/// past the window. Agents without rows keep their last window position.
std::vector<Vec2> goalsFromTracks(const std::vector<TrajectoryRow>& rows, const TrackWindow& window,
                                  int goal_after = 100, bool carry_on = true);

}  // namespace arvo
