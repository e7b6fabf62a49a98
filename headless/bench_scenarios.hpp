// Constructed worlds and timing loops shared by `autorvo bench` (headless/bench_command.cpp) and
// the Google Benchmark suite (bench/). Everything is built through the public API (Scene,
// makeWorld, makeMethod), so the measured code is the code `autorvo run` executes.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/scene.hpp"
#include "engine/core/world.hpp"

namespace arvo::bench {

/// One point of the paper's Fig. 7: a single AutoRVO update of an ego car among `neighbours`
/// moving agents, sampling grid_v x grid_phi (+ 2: preferred and hold/brake) candidates.
struct Fig7Case {
  int neighbours = 5;    ///< agents around the ego within its neighbour range, 0..12
  int grid_v = 10;       ///< autorvo.grid_v
  int grid_phi = 10;     ///< autorvo.grid_phi
  double horizon = 1.0;  ///< autorvo.horizon (s)
  int samples() const { return grid_v * grid_phi; }
};

/// The Fig. 7 world: agent 0 is a car at the origin heading +x at 5 m/s (goal 60 m ahead);
/// neighbours of all four types sit on two rings (7 and 10 m) around it, spaced evenly, moving
/// at their cruising speeds along headings spread over the circle. Deterministic.
Scene fig7Scene(const Fig7Case& c);

/// Dense mixed traffic of `agents` agents (cars, tricycles, bicycles, pedestrians in turn) on a
/// jittered 6.5 m grid (about 42 m^2 per agent, the density of scenes/dense-200.json), each
/// heading for another agent's start (a random permutation): everyone crosses at once.
Scene denseMixScene(int agents, std::uint64_t seed = 1, const std::string& method = "autorvo");

/// The "cross" scenario of peers-performance.md with RVO2's Circle parameters: disks of radius
/// 1.5 m, max speed 2 m/s, dt = control interval = 0.25 s, neighbour distance 15 m (centre to
/// centre), 10 neighbours, time horizon 10 s; agents on a 5 m grid jittered by +-0.5 m, goals a
/// random permutation of the starts. Method "orca".
Scene orcaCrossScene(int agents, std::uint64_t seed = 1);

/// Timing of one measurement: per-repeat values and their summary (same units as `values`).
/// `cpu` is the same measured in CPU time of the measuring thread (1-thread runs) or of the
/// process (multi-threaded runs): on a shared machine it leaves out the time other processes
/// held the core, so it is the figure to compare against single-core references.
struct Timing {
  std::vector<double> values;
  double median = 0.0, p10 = 0.0, p90 = 0.0, min = 0.0;
  std::vector<double> cpu_values;
  double cpu_median = 0.0, cpu_p10 = 0.0, cpu_p90 = 0.0, cpu_min = 0.0;
};
Timing summarise(std::vector<double> values, std::vector<double> cpu_values = {});

/// CPU seconds used so far by the calling thread / by the whole process.
double threadCpuSeconds();
double processCpuSeconds();

/// What one Fig. 7 update looked like (from the method's inspection record).
struct Fig7Check {
  int neighbours_seen = 0;  ///< K neighbours the update used
  int candidates = 0;
  int feasible = 0;
};

/// Times AutoRVO's decide() for agent 0 of fig7Scene(c): `repeats` medians of `inner` calls
/// each (us per update). Fills `check` when non-null.
Timing timeFig7Update(const Fig7Case& c, int repeats, int inner, Fig7Check* check = nullptr);

/// Runs `warmup` control steps, then times `steps` control steps (each = control_interval / dt
/// World::step() calls: one decide phase plus its integration steps); values are wall ms per
/// control step. `decide_us` (optional) receives the world's mean decision time (us), last step.
Timing timeWorldSteps(World& world, int warmup, int steps, double* decide_us = nullptr);

/// Resident set size of this process now and at its peak (kB), from /proc/self/status.
long residentKb();
long peakResidentKb();

}  // namespace arvo::bench
