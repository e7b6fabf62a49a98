// The editor's simulation session: a World built from the edited scene, the method switch, live
// parameters (they take effect at the next control step), a timeline of recorded states that can
// be scrubbed, the stats panel's numbers, inspection of one agent, and the `autorvo run` command
// line that reproduces the run headlessly. Plain C++ (no GL, GLFW or ImGui).
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "autorvo/inspection.hpp"
#include "engine/core/contact_check.hpp"
#include "engine/core/scene.hpp"

namespace arvo::gui {

/// A method or parameter change of a run, in effect from `step` on (a run's first one: step 0).
struct RunChange {
  std::uint64_t step = 0;
  std::string method;
  ParamSet params;
};

/// Everything that reproduces an editor run exactly: the scene as simulated, the seed, the method
/// and parameter changes by step and the steps run. A copy, so File > Export run can replay it
/// on another thread while the editor goes on.
struct RunHistory {
  Scene scene;
  std::uint64_t seed = 1;
  std::vector<RunChange> changes;  ///< never empty; changes.front().step == 0
  std::uint64_t steps = 0;
};

/// A world rebuilt from a scene, a seed and the changes of a run, stepped with the changes applied
/// at their steps: the replay after a scrub and the export. Deterministic (docs/architecture.md:
/// results do not depend on agent order or thread count), so it goes through the states the
/// run went through.
class RunReplay {
 public:
  /// `changes` must outlive the replay. Throws std::invalid_argument when the world cannot be built.
  RunReplay(const Scene& scene, std::uint64_t seed, const std::vector<RunChange>& changes,
            int threads = 1);
  World& world() { return *world_; }
  /// Applies the changes due at the world's current step (method, parameters).
  void applyDue();
  /// applyDue(), then one World::step().
  void step();
  /// Changes applied so far (the first one, at construction, included).
  std::size_t applied() const { return next_; }
  std::unique_ptr<World> release() { return std::move(world_); }

 private:
  const std::vector<RunChange>* changes_;
  std::unique_ptr<World> world_;
  std::size_t next_ = 1;
};

/// `binary run SCENE --method M --seed S [--steps N] [--set k=v]...`, with a --set for every
/// parameter whose value differs from scene_params (the scene file's own); steps 0: none given.
std::string runCommandLine(const std::string& binary, const std::string& scene_path,
                           const std::string& method, std::uint64_t seed, std::uint64_t steps,
                           const ParamSet& params, const ParamSet& scene_params);

/// One recorded state of the timeline.
struct Frame {
  std::uint64_t step = 0;
  double time = 0.0;  ///< s
  std::vector<Agent> agents;
};

struct Stats {
  int agents = 0;
  int at_goal = 0;
  int collision_pairs = 0;       ///< agent pairs penetrating now
  int obstacle_hits = 0;         ///< agent-obstacle contacts now
  int collisions_total = 0;      ///< distinct colliding pairs seen since reset
  double min_separation = 0.0;   ///< m, smallest agent-agent separation now (+inf: none seen)
  double min_separation_run = 0.0;  ///< m, smallest since reset
  double step_ms = 0.0;          ///< wall time of the last world step (ms)
  double decide_us = 0.0;        ///< World::lastMeanDecisionMicros of the last step
};

class Simulation {
 public:
  Simulation();
  ~Simulation();

  /// Rebuilds the world from the scene (back exactly to the edited state, step 0) keeping the
  /// chosen method, seed override and live parameters. Throws std::invalid_argument when the
  /// scene cannot be built (unknown type...).
  void reset(const Scene& scene);
  /// Takes method, seed and parameters from the scene, then reset().
  void load(const Scene& scene);

  /// Advances one dt (after a scrub, first restores the scrubbed step exactly by replaying).
  void step();
  /// Advances n steps.
  void run(int n);

  // Method, seed, parameters.
  const std::string& method() const { return method_; }
  /// Switches the method for the following steps (the world keeps its state). false if unknown.
  bool setMethod(const std::string& name);
  std::uint64_t seed() const { return seed_; }
  void setSeed(std::uint64_t seed) { seed_ = seed; }  ///< applies at the next reset
  /// The seed the world was built with (seed() may have changed since, for the next reset).
  std::uint64_t runSeed() const { return run_seed_; }
  const ParamSet& params() const { return params_; }
  /// Sets one live parameter (range-checked); used from the next control step on. Returns the
  /// error message or "".
  std::string setParam(const std::string& name, double value);
  void setParams(const ParamSet& p);

  // Timeline.
  const std::vector<Frame>& timeline() const { return timeline_; }
  /// The frame being shown (the last one unless scrubbed).
  int cursor() const { return cursor_; }
  void scrub(int frame);
  bool atLiveEnd() const { return cursor_ == static_cast<int>(timeline_.size()) - 1; }
  const Frame& shown() const { return timeline_[static_cast<std::size_t>(cursor_)]; }
  /// Frames kept at most (older frames are thinned out: every other one dropped).
  void setTimelineLimit(int frames) { limit_ = frames; }

  const World& world() const { return *world_; }
  const Stats& stats() const { return stats_; }
  const Scene& scene() const { return scene_; }

  /// Re-decides agent `id` on the current state with an inspection (AutoRVO fills it; other
  /// methods leave agent == -1). Returns false if the id is unknown.
  bool inspect(AgentId id, Inspection& out) const;

  /// `autorvo run SCENE --method M --seed S --set k=v...` for the live parameters that differ
  /// from the scene's own (duration: the steps run so far when > 0, else the scene's).
  std::string cliCommand(const std::string& scene_path, const std::string& binary = "autorvo") const;

  /// The run so far, from step 0 to the world's step (the live end, also while the timeline is
  /// scrubbed back): what File > Export run replays (gui/run_export.hpp).
  RunHistory history() const;
  /// Method and parameter changes made after step 0 of the run (autorvo run cannot replay them).
  std::size_t liveChanges() const;

 private:
  void record();
  void updateStats(double step_ms);
  void replayTo(std::uint64_t step);

  Scene scene_;
  std::string method_ = "autorvo";
  std::uint64_t seed_ = 1;
  std::uint64_t run_seed_ = 1;  ///< seed_ at the last reset: the world's
  ParamSet params_;
  std::unique_ptr<World> world_;
  std::unique_ptr<Method> inspector_;
  std::unique_ptr<ContactChecker> checker_;
  std::vector<Frame> timeline_;
  int cursor_ = 0;
  int limit_ = 20000;
  int record_stride_ = 1;
  /// Parameter and method changes by step, so a replay after a scrub matches what was shown.
  std::vector<RunChange> changes_;
  Stats stats_;
  std::vector<std::pair<AgentId, AgentId>> seen_pairs_;
};

}  // namespace arvo::gui
