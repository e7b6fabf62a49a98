// The held-out benchmark suite's core (`autorvo suite`, docs/suite.md): seed ranges and their
// policy, variants, the plan of rows, free-flow travel times and the aggregation its report
// prints. Pure functions; the command (headless/suite_command.cpp) does the files and processes.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/scene.hpp"

namespace arvo::suite {

/// Seeds 1..999 are for development; seeds from this one on are for reporting only.
constexpr std::uint64_t kFirstReportingSeed = 1000;
/// More seeds than this in one range list is taken for a typo.
constexpr std::size_t kMaxSeeds = 100000;

/// Parses "A-B[,C-D|,E]..." (inclusive ranges, seeds >= 1) into the seeds in the order given.
/// Throws std::invalid_argument saying what is wrong (empty, not a number, A > B, 0, repeated
/// seed, more than kMaxSeeds).
std::vector<std::uint64_t> parseSeedRanges(const std::string& text);
/// The seeds as compact ranges, sorted: {3,1,2,7} -> "1-3,7".
std::string formatSeedRanges(std::vector<std::uint64_t> seeds);

enum class SeedPolicy { None, Development, Reporting, Mixed };
/// None for an empty list (scene files run at their own seeds).
SeedPolicy seedPolicy(const std::vector<std::uint64_t>& seeds);
const char* seedPolicyName(SeedPolicy p);  ///< "none", "development", "reporting", "mixed"

/// A labelled method with parameter overrides; reported as its own column.
struct Variant {
  std::string label;              ///< [A-Za-z0-9._-]+, unique within a suite
  std::string method;             ///< a registered method name (checked by the caller)
  std::vector<std::string> sets;  ///< key=value, applied after the suite's --set
};
/// "LABEL=METHOD[,key=value...]". Throws std::invalid_argument naming the bad part; method and
/// parameter names are the caller's to check.
Variant parseVariant(const std::string& text);
/// True for a label of [A-Za-z0-9._-]+.
bool validLabel(const std::string& label);

/// The pseudo-family of rows that run scene files (`--scenes`).
inline const char* const kFilesFamily = "files";

struct PlanRequest {
  std::vector<std::string> families;     ///< generator families, in order
  std::vector<std::string> scene_files;  ///< the "files" pseudo-family, in order
  std::vector<std::uint64_t> seeds;      ///< empty: scene files at their own seeds (no families)
  std::vector<Variant> variants;         ///< methods are variants without sets
};

struct PlanRow {
  long row = 0;
  std::string family;          ///< generator family or kFilesFamily
  std::string scene;           ///< kFilesFamily: the scene file; else ""
  std::uint64_t seed = 0;      ///< 0: the scene file's own seed
  std::string label, method;
  std::vector<std::string> sets;  ///< the variant's key=value overrides
};

/// One row per family x seed x variant (variants fastest, so the methods of one scene sit
/// together), then per scene file x seed x variant. Throws std::invalid_argument when a list
/// the plan needs is empty or a label repeats.
std::vector<PlanRow> buildPlan(const PlanRequest& req);

/// An agent's free-flow travel: the shortest path round the static obstacles with its half width
/// as clearance (engine/core/roadmap.hpp), less its goal tolerance, driven from its initial speed at
/// its type's a_max up to its reference speed: the agent's preferred_speed (capped at v_max) if
/// set, else 0.5 x v_max. Independent of the method and its parameters.
struct FreeFlow {
  AgentId id = -1;         ///< the id the world gives the agent (the scene's, else the next free)
  double path_m = 0.0;     ///< shortest path length, footprint centre to goal (m)
  double speed_mps = 0.0;  ///< reference speed (m/s)
  double time_s = 0.0;     ///< free-flow travel time (s); 0 when the agent starts at its goal
};
/// One entry per scene agent, in the scene's order. Throws std::invalid_argument on an agent whose
/// type the scene does not have.
std::vector<FreeFlow> freeFlowTimes(const Scene& scene);
/// The time (s) to cover `distance` (m) from speed v0 accelerating at `accel` to `speed`.
double freeFlowTime(double distance, double v0, double speed, double accel);

/// One agent of one row.
struct AgentOutcome {
  double free_flow_s = 0.0;
  double arrival_s = -1.0;  ///< s since the start; < 0: never at its goal
};

/// What the report reads from one row's folder.
struct RowOutcome {
  long row = 0;
  std::string family, label, scene_name;
  std::uint64_t seed = 0;
  bool ok = false;                 ///< the row ran to the end (exit 0)
  bool has_obstacles = false;      ///< the scene has static obstacles
  std::int64_t agents = 0;
  std::int64_t at_goal = 0;        ///< reached_goal_ever
  std::int64_t collision_pairs = 0, obstacle_collisions = 0, kinematic_violations = 0;
  std::int64_t stalled = 0, gridlocked = 0;
  std::int64_t decisions = 0;
  double cpu_s = 0.0;              ///< CPU seconds of the row's run (one thread)
  double wall_s = 0.0;             ///< wall seconds of its simulation loop
  std::vector<AgentOutcome> agent_outcomes;

  /// at_goal / agents (1 for a row without agents).
  double arrivalShare() const;
  /// Sum of travel times / sum of free-flow times over the agents that arrived with a free-flow
  /// time > 0; NaN when there are none.
  double timeEfficiency() const;
};

/// Median and spread of a sample; NaN everywhere when it is empty.
struct Spread {
  std::size_t n = 0;
  double min = 0, p25 = 0, median = 0, p75 = 0, p90 = 0, max = 0, mean = 0;
};
/// Percentiles by linear interpolation between order statistics (Hyndman-Fan type 7).
Spread spread(std::vector<double> values);

/// One report line: a family (or a class of rows) x a variant label.
struct GroupStats {
  std::string group;   ///< family name, or "all", "obstacle-free", "with obstacles"
  std::string label;
  int scenes = 0;      ///< rows that ran to the end
  int failed = 0;      ///< rows that did not (left out of every figure below)
  std::int64_t agents = 0, at_goal = 0;
  double at_goal_pct = 0;          ///< 100 x at_goal / agents
  int scenes_95 = 0;               ///< scenes with >= 95 % of their agents at goal
  double scenes_95_pct = 0;        ///< 100 x scenes_95 / scenes
  Spread scene_at_goal_pct;        ///< per scene, %
  std::int64_t collision_pairs = 0, obstacle_collisions = 0, kinematic_violations = 0;
  std::int64_t stalled = 0, gridlocked = 0;
  int scenes_with_contact = 0;     ///< scenes with a colliding pair or an obstacle hit
  std::int64_t not_arrived = 0;    ///< agents never at goal (not in the efficiency figures)
  Spread scene_efficiency;         ///< per scene: RowOutcome::timeEfficiency()
  Spread agent_efficiency;         ///< per arrived agent: travel / free-flow time
  std::int64_t decisions = 0;
  double cpu_s = 0, wall_s = 0;    ///< summed over the rows
  double decisions_per_cpu_s = 0;  ///< decisions / cpu_s (0 without CPU time)
};

/// Groups in report order: per family (in `families` order) x label (in `labels` order), then
/// "all" x label, then "obstacle-free" and "with obstacles" x label when the rows have both.
std::vector<GroupStats> aggregate(const std::vector<RowOutcome>& rows,
                                  const std::vector<std::string>& families,
                                  const std::vector<std::string>& labels);
/// Stats of the given rows under one name (failed rows counted, not aggregated).
GroupStats groupStats(const std::string& group, const std::string& label,
                      const std::vector<const RowOutcome*>& rows);

/// The rows a reader should look at first: failed rows, then rows with a colliding pair, an
/// obstacle hit or under 95 % at goal; ordered failed first, then by share at goal (lowest
/// first), then by contacts (most first), then row number. At most `limit`.
std::vector<const RowOutcome*> worstRows(const std::vector<const RowOutcome*>& rows, std::size_t limit);

}  // namespace arvo::suite
