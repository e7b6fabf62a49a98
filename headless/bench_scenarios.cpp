#include "headless/bench_scenarios.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <stdexcept>
#include <time.h>

#include "autorvo/inspection.hpp"
#include "autorvo/registry.hpp"

namespace arvo::bench {

namespace {

// splitmix64: a fixed generator, so scenes are the same with any standard library.
struct Rng {
  std::uint64_t s;
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(next() >> 11) * 0x1.0p-53;
  }
  std::size_t below(std::size_t n) { return static_cast<std::size_t>(next() % n); }
};

const char* const kTypes[4] = {"car", "tricycle", "bicycle", "pedestrian"};
double cruiseSpeed(const std::string& t) {
  if (t == "car") return 4.0;
  if (t == "tricycle") return 3.0;
  if (t == "bicycle") return 2.5;
  return 1.2;
}
double goalTolerance(const std::string& t) { return t == "pedestrian" ? 0.5 : 1.5; }

Scene baseScene(const std::string& name, const std::string& method) {
  registerAll();
  Scene s;
  s.name = name;
  s.method = method;
  s.types = builtinTypes();
  s.params = ParamSet::defaults();
  return s;
}

void setParam(Scene& s, const std::string& key, double value) {
  if (auto err = s.params.set(key, value))
    throw std::logic_error("bench scene: " + key + ": " + *err);
}

// Start positions on a square grid of `cell` m, jittered by +-jitter, centred on the origin.
std::vector<Vec2> jitteredGrid(int n, double cell, double jitter, Rng& rng) {
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  const double half = 0.5 * (side - 1) * cell;
  std::vector<Vec2> out;
  out.reserve(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const int row = k / side, col = k % side;
    out.push_back({col * cell - half + rng.uniform(-jitter, jitter),
                   row * cell - half + rng.uniform(-jitter, jitter)});
  }
  return out;
}

// A random permutation of 0..n-1 without fixed points where n > 1 (everyone moves).
std::vector<std::size_t> derangement(std::size_t n, Rng& rng) {
  std::vector<std::size_t> p(n);
  for (std::size_t k = 0; k < n; ++k) p[k] = k;
  for (std::size_t k = n; k > 1; --k) std::swap(p[k - 1], p[rng.below(k)]);
  if (n > 1)
    for (std::size_t k = 0; k < n; ++k)
      if (p[k] == k) std::swap(p[k], p[(k + 1) % n]);
  return p;
}

void fitBounds(Scene& s, double margin) {
  Vec2 lo{0, 0}, hi{0, 0};
  for (const AgentDef& a : s.agents) {
    for (Vec2 q : {a.position, a.goal}) {
      lo = {std::min(lo.x, q.x), std::min(lo.y, q.y)};
      hi = {std::max(hi.x, q.x), std::max(hi.y, q.y)};
    }
  }
  s.bounds_min = lo - Vec2{margin, margin};
  s.bounds_max = hi + Vec2{margin, margin};
}

}  // namespace

Scene fig7Scene(const Fig7Case& c) {
  if (c.neighbours < 0 || c.neighbours > 12)
    throw std::invalid_argument("fig7: neighbours must be 0..12");
  Scene s = baseScene("fig7", "autorvo");
  setParam(s, "autorvo.grid_v", c.grid_v);
  setParam(s, "autorvo.grid_phi", c.grid_phi);
  setParam(s, "autorvo.horizon", c.horizon);
  setParam(s, "autorvo.k_max", 12);
  AgentDef ego;
  ego.id = 0;
  ego.type = "car";
  ego.position = {0.0, 0.0};
  ego.heading = 0.0;
  ego.speed = 5.0;
  ego.goal = {60.0, 0.0};
  ego.goal_tolerance = 1.5;
  s.agents.push_back(ego);
  // Inner ring of up to 6 at 7 m, outer ring of up to 6 at 10 m (offset by half a slot), so no
  // two bodies touch; all within the ego's neighbour range (about 14 m at 5 m/s).
  const int inner = std::min(c.neighbours, 6);
  const int outer = c.neighbours - inner;
  int id = 1;
  for (int ring = 0; ring < 2; ++ring) {
    const int count = ring == 0 ? inner : outer;
    const double radius = ring == 0 ? 7.0 : 10.0;
    for (int k = 0; k < count; ++k) {
      const double ang = 2.0 * kPi * (k + 0.5 * ring) / 6.0 + 0.3;
      AgentDef a;
      a.id = id;
      a.type = kTypes[id % 4];
      a.position = radius * unitFromAngle(ang);
      // Headings spread over the circle: some cross the ego's path, some follow, some oncoming.
      a.heading = wrapAngle(ang + kPi * 0.5 + 0.9 * id);
      a.speed = cruiseSpeed(a.type);
      a.goal = a.position + 40.0 * unitFromAngle(a.heading);
      a.goal_tolerance = goalTolerance(a.type);
      s.agents.push_back(a);
      ++id;
    }
  }
  fitBounds(s, 20.0);
  return s;
}

Scene denseMixScene(int agents, std::uint64_t seed, const std::string& method) {
  if (agents < 1) throw std::invalid_argument("dense mix: agents must be >= 1");
  Scene s = baseScene("dense-mix-" + std::to_string(agents), method);
  s.seed = seed;
  Rng rng{seed * 0x2545F4914F6CDD1Dull + 11};
  // 6.5 m cells, +-0.8 m jitter: two car bounding disks (2.42 m) never overlap at the start.
  const std::vector<Vec2> starts = jitteredGrid(agents, 6.5, 0.8, rng);
  const std::vector<std::size_t> goal_of = derangement(starts.size(), rng);
  for (std::size_t k = 0; k < starts.size(); ++k) {
    AgentDef a;
    a.id = static_cast<AgentId>(k);
    a.type = kTypes[k % 4];
    a.position = starts[k];
    a.goal = starts[goal_of[k]];
    a.heading = angleOf(a.goal - a.position);
    a.speed = cruiseSpeed(a.type);
    a.goal_tolerance = goalTolerance(a.type);
    s.agents.push_back(a);
  }
  fitBounds(s, 10.0);
  return s;
}

Scene orcaCrossScene(int agents, std::uint64_t seed) {
  if (agents < 1) throw std::invalid_argument("orca cross: agents must be >= 1");
  Scene s = baseScene("orca-cross-" + std::to_string(agents), "orca");
  s.seed = seed;
  s.dt = 0.25;
  s.control_interval = 0.25;
  AgentType disk;
  disk.name = "rvo_disk";
  disk.motion = MotionModel::Pedestrian;
  disk.shape.circles = {Circle{{0.0, 0.0}, 1.5}};
  disk.wheelbase = 0.0;
  disk.width = 3.0;
  disk.body_x_min = -1.5;
  disk.body_x_max = 1.5;
  disk.bounding_radius = 1.5;
  disk.v_max = 2.0;
  disk.a_max = 1e3;  // RVO2 sets velocities directly
  disk.b_max = 1e3;
  disk.phi_max = 0.0;
  disk.phi_rate_max = 0.0;
  disk.type_code = 1;
  s.types.push_back(disk);
  // neighbour_dist here is the bounding-circle gap: RVO2's 15 m centre distance minus 2 r.
  setParam(s, "orca.neighbour_dist", 15.0 - 3.0);
  setParam(s, "orca.max_neighbours", 10);
  setParam(s, "orca.time_horizon", 10.0);
  setParam(s, "orca.obstacle_time_horizon", 10.0);
  setParam(s, "orca.speed_factor", 1.0);
  // RVO2's Circle normalises the goal vector only beyond 1 m: a linear slow-down over 1 m.
  setParam(s, "orca.slowdown_distance", 1.0);
  Rng rng{seed * 0x9E3779B97F4A7C15ull + 5};
  const std::vector<Vec2> starts = jitteredGrid(agents, 5.0, 0.5, rng);
  const std::vector<std::size_t> goal_of = derangement(starts.size(), rng);
  for (std::size_t k = 0; k < starts.size(); ++k) {
    AgentDef a;
    a.id = static_cast<AgentId>(k);
    a.type = "rvo_disk";
    a.position = starts[k];
    a.goal = starts[goal_of[k]];
    a.heading = angleOf(a.goal - a.position);
    a.goal_tolerance = 0.5;
    s.agents.push_back(a);
  }
  fitBounds(s, 10.0);
  return s;
}

namespace {
void quantiles(std::vector<double> v, double& median, double& p10, double& p90, double& mn) {
  if (v.empty()) return;
  std::sort(v.begin(), v.end());
  auto at = [&](double q) {
    const double pos = q * static_cast<double>(v.size() - 1);
    const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(v.size() - 1, lo + 1);
    return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
  };
  median = at(0.5);
  p10 = at(0.1);
  p90 = at(0.9);
  mn = v.front();
}
double clockSeconds(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
}  // namespace

double threadCpuSeconds() { return clockSeconds(CLOCK_THREAD_CPUTIME_ID); }
double processCpuSeconds() { return clockSeconds(CLOCK_PROCESS_CPUTIME_ID); }

Timing summarise(std::vector<double> values, std::vector<double> cpu_values) {
  Timing t;
  quantiles(values, t.median, t.p10, t.p90, t.min);
  quantiles(cpu_values, t.cpu_median, t.cpu_p10, t.cpu_p90, t.cpu_min);
  t.values = std::move(values);
  t.cpu_values = std::move(cpu_values);
  return t;
}

Timing timeFig7Update(const Fig7Case& c, int repeats, int inner, Fig7Check* check) {
  using clock = std::chrono::steady_clock;
  const Scene scene = fig7Scene(c);
  World world = makeWorld(scene, 1);
  std::unique_ptr<Method> method = makeMethod("autorvo");
  const Snapshot snap = world.snapshot();
  method->prepare(snap);
  if (check != nullptr) {
    Inspection ins;
    method->decide(snap, 0, &ins);
    check->neighbours_seen = 0;
    for (const InspectedNeighbour& n : ins.neighbours) check->neighbours_seen += n.obstacle ? 0 : 1;
    check->candidates = static_cast<int>(ins.candidates.size());
    check->feasible = ins.feasible_count;
  }
  // Warm the per-thread scratch buffers (the steady state of a running world).
  for (int k = 0; k < 3; ++k) method->decide(snap, 0, nullptr);
  std::vector<double> values, cpu;
  double sink = 0.0;
  for (int r = 0; r < repeats; ++r) {
    const double c0 = threadCpuSeconds();
    const auto t0 = clock::now();
    for (int k = 0; k < inner; ++k) sink += method->decide(snap, 0, nullptr).controls.u_t;
    values.push_back(std::chrono::duration<double, std::micro>(clock::now() - t0).count() / inner);
    cpu.push_back(1e6 * (threadCpuSeconds() - c0) / inner);
  }
  if (sink == 12345.678) values.push_back(0.0);  // keeps the calls observable
  return summarise(std::move(values), std::move(cpu));
}

Timing timeWorldSteps(World& world, int warmup, int steps, double* decide_us) {
  using clock = std::chrono::steady_clock;
  const int per_control = std::max(
      1, static_cast<int>(std::lround(world.config().control_interval / world.config().dt)));
  for (int k = 0; k < warmup * per_control; ++k) world.step();
  const bool threaded = world.config().threads > 1;
  std::vector<double> values, cpu;
  for (int s = 0; s < steps; ++s) {
    const double c0 = threaded ? processCpuSeconds() : threadCpuSeconds();
    const auto t0 = clock::now();
    for (int k = 0; k < per_control; ++k) world.step();
    values.push_back(std::chrono::duration<double, std::milli>(clock::now() - t0).count());
    cpu.push_back(1e3 * ((threaded ? processCpuSeconds() : threadCpuSeconds()) - c0));
  }
  if (decide_us != nullptr) *decide_us = world.lastMeanDecisionMicros();
  return summarise(std::move(values), std::move(cpu));
}

namespace {
long statusKb(const char* key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  const std::string k = key;
  while (std::getline(in, line))
    if (line.compare(0, k.size(), k) == 0) return std::stol(line.substr(k.size()));
  return -1;
}
}  // namespace

long residentKb() { return statusKb("VmRSS:"); }
long peakResidentKb() { return statusKb("VmHWM:"); }

}  // namespace arvo::bench
