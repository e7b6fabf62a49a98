// Google Benchmark suite of issue 7 (docs/performance.md):
//  (a) one AutoRVO update vs neighbours N = 1..10 (M = 100) and vs samples M = 25..400 (N = 5),
//  (b) whole control steps of dense mixed traffic, 100 / 1,000 / 10,000 agents, 1 and 2 threads,
//  (c) ORCA per agent-step on the "cross" scenario (RVO2 Circle parameters),
//  (d) the CTMAT kernels of engine/core/geometry.
// Run: build-X/bin/bench_autorvo [--benchmark_filter=Fig7]   (see docs/performance.md)
#include <benchmark/benchmark.h>

#include <random>

#include "autorvo/registry.hpp"
#include "autorvo/safety_shield.hpp"
#include "engine/core/geometry.hpp"
#include "headless/bench_scenarios.hpp"

using namespace arvo;

namespace {

void runUpdate(benchmark::State& state, const bench::Fig7Case& c) {
  World world = makeWorld(bench::fig7Scene(c), 1);
  std::unique_ptr<Method> method = makeMethod("autorvo");
  const Snapshot snap = world.snapshot();
  method->prepare(snap);
  for (int k = 0; k < 3; ++k) method->decide(snap, 0, nullptr);
  for (auto _ : state) {
    Decision d = method->decide(snap, 0, nullptr);
    benchmark::DoNotOptimize(d);
  }
  state.counters["N"] = c.neighbours;
  state.counters["M"] = c.samples();
}

// (a) Fig. 7, left: N = 1..10 at M = 100 (10 x 10), horizon 1 s.
void BM_Fig7_Neighbours(benchmark::State& state) {
  runUpdate(state, {static_cast<int>(state.range(0)), 10, 10, 1.0});
}
BENCHMARK(BM_Fig7_Neighbours)->DenseRange(1, 10)->Unit(benchmark::kMicrosecond);

// (a) Fig. 7, right: M = grid_v x grid_phi = 25..400 at N = 5.
void BM_Fig7_Samples(benchmark::State& state) {
  runUpdate(state, {5, static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), 1.0});
}
BENCHMARK(BM_Fig7_Samples)
    ->Args({5, 5})->Args({5, 10})->Args({10, 10})->Args({10, 15})->Args({10, 20})
    ->Args({15, 20})->Args({20, 20})
    ->Unit(benchmark::kMicrosecond);

// (b) One control step (decide + 3 integration steps) of dense mixed traffic.
void BM_DenseMixControlStep(benchmark::State& state) {
  const int agents = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  World world = makeWorld(bench::denseMixScene(agents, 1, "autorvo"), threads);
  world.setMethod(makeMethod("autorvo"));
  const int per_control = 3;
  for (auto _ : state)
    for (int k = 0; k < per_control; ++k) world.step();
  state.counters["agents"] = agents;
  state.counters["threads"] = threads;
  state.counters["rss_MB"] = static_cast<double>(bench::residentKb()) / 1024.0;
}
BENCHMARK(BM_DenseMixControlStep)
    ->Args({100, 1})->Args({100, 2})->Args({1000, 1})->Args({1000, 2})
    ->Args({10000, 1})->Args({10000, 2})
    ->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);

// (b') The safety shield alone (autorvo/safety_shield.hpp) on one control step's decisions of the
// same traffic after 3 s: its share of a control step is BM_SafetyShield / BM_DenseMixControlStep.
void BM_SafetyShield(benchmark::State& state) {
  const int agents = static_cast<int>(state.range(0));
  World world = makeWorld(bench::denseMixScene(agents, 1, "autorvo"), 1);
  world.setMethod(makeMethod("autorvo"));
  for (int k = 0; k < 90; ++k) world.step();
  const Snapshot snap = world.snapshot();
  std::unique_ptr<Method> method = makeMethod("autorvo");
  method->prepare(snap);
  std::vector<Decision> decisions(snap.agents->size());
  for (std::size_t i = 0; i < decisions.size(); ++i) decisions[i] = method->decide(snap, i, nullptr);
  std::vector<PreparedShape> bodies, edges;
  for (const AgentType& t : *snap.types) bodies.push_back(prepareShape(t.shape));
  for (const Polygon& p : *snap.obstacles) edges.push_back(preparePolygonEdges(p));
  autorvo::ShieldStats stats;
  for (auto _ : state) {
    std::vector<Decision> copy = decisions;
    stats = autorvo::shieldDecisions(snap, bodies, edges, copy);
    benchmark::DoNotOptimize(copy.data());
  }
  state.counters["agents"] = agents;
  state.counters["pairs"] = static_cast<double>(stats.pairs);
  state.counters["overridden"] = stats.overridden;
}
BENCHMARK(BM_SafetyShield)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// (c) ORCA: one world step (dt = 0.25 s) of the cross scenario; agent_step = time per agent-step.
void BM_OrcaCross(benchmark::State& state) {
  const int agents = static_cast<int>(state.range(0));
  World world = makeWorld(bench::orcaCrossScene(agents, 1), 1);
  world.setMethod(makeMethod("orca"));
  for (auto _ : state) world.step();
  state.counters["agent_step"] = benchmark::Counter(
      static_cast<double>(agents),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_OrcaCross)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond)
    ->UseRealTime()->Iterations(500);

// (d) Kernels over 512 random car pairs within 8 m.
struct KernelData {
  std::vector<PlacedShape> a, b;
  std::vector<PreparedShape> pa, pb;
  std::vector<Pose> poses;
  CtmatShape car;
  PreparedShape body;
  KernelData() {
    for (const AgentType& t : builtinTypes())
      if (t.name == "car") car = t.shape;
    body = prepareShape(car);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> pos(-4.0, 4.0), ang(-kPi, kPi);
    for (int k = 0; k < 512; ++k) {
      const Pose p1{{pos(rng), pos(rng)}, ang(rng)}, p2{{pos(rng), pos(rng)}, ang(rng)};
      poses.push_back(p1);
      a.push_back(placeShape(car, p1));
      b.push_back(placeShape(car, p2));
      pa.emplace_back();
      pb.emplace_back();
      placePrepared(body, p1, pa.back());
      placePrepared(body, p2, pb.back());
    }
  }
};
const KernelData& kernelData() {
  static const KernelData d;
  return d;
}

template <class F>
void kernelLoop(benchmark::State& state, F&& f) {
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(f(k));
    k = (k + 1) & 511;
  }
}

void BM_Kernel_SignedDistanceToTuple(benchmark::State& s) {
  const auto& d = kernelData();
  kernelLoop(s, [&](std::size_t k) { return signedDistanceToTuple(d.a[k].tuples[0], d.b[k].tuples[0].a.c); });
}
void BM_Kernel_PreparedSignedDistance(benchmark::State& s) {
  const auto& d = kernelData();
  kernelLoop(s, [&](std::size_t k) { return preparedSignedDistance(d.pa[k].t[0], d.pb[k].t[0].a); });
}
void BM_Kernel_TupleSeparation(benchmark::State& s) {
  const auto& d = kernelData();
  kernelLoop(s, [&](std::size_t k) { return tupleSeparation(d.a[k].tuples[0], d.b[k].tuples[0]); });
}
void BM_Kernel_PreparedTupleSeparation(benchmark::State& s) {
  const auto& d = kernelData();
  kernelLoop(s, [&](std::size_t k) { return preparedTupleSeparation(d.pa[k].t[0], d.pb[k].t[0]); });
}
void BM_Kernel_TupleSignedDistance(benchmark::State& s) {
  const auto& d = kernelData();
  kernelLoop(s, [&](std::size_t k) { return tupleSignedDistance(d.a[k].tuples[0], d.b[k].tuples[0]); });
}
void BM_Kernel_ShapeSeparation(benchmark::State& s) {
  const auto& d = kernelData();
  kernelLoop(s, [&](std::size_t k) { return shapeSeparation(d.a[k], d.b[k]); });
}
void BM_Kernel_PreparedShapeSeparationExact(benchmark::State& s) {
  const auto& d = kernelData();
  kernelLoop(s, [&](std::size_t k) { return preparedShapeSeparation(d.pa[k], d.pb[k], 1e300); });
}
void BM_Kernel_PreparedShapeSeparationMargin(benchmark::State& s) {
  const auto& d = kernelData();
  kernelLoop(s, [&](std::size_t k) { return preparedShapeSeparation(d.pa[k], d.pb[k], 0.05); });
}
void BM_Kernel_PlaceShapeInto(benchmark::State& s) {
  const auto& d = kernelData();
  PlacedShape out;
  kernelLoop(s, [&](std::size_t k) { placeShapeInto(d.car, d.poses[k], out); return out.bound.c.x; });
}
void BM_Kernel_PlacePrepared(benchmark::State& s) {
  const auto& d = kernelData();
  PreparedShape out;
  kernelLoop(s, [&](std::size_t k) { placePrepared(d.body, d.poses[k], out); return out.bound.c.x; });
}
BENCHMARK(BM_Kernel_SignedDistanceToTuple);
BENCHMARK(BM_Kernel_PreparedSignedDistance);
BENCHMARK(BM_Kernel_TupleSeparation);
BENCHMARK(BM_Kernel_PreparedTupleSeparation);
BENCHMARK(BM_Kernel_TupleSignedDistance);
BENCHMARK(BM_Kernel_ShapeSeparation);
BENCHMARK(BM_Kernel_PreparedShapeSeparationExact);
BENCHMARK(BM_Kernel_PreparedShapeSeparationMargin);
BENCHMARK(BM_Kernel_PlaceShapeInto);
BENCHMARK(BM_Kernel_PlacePrepared);

}  // namespace

int main(int argc, char** argv) {
  registerAll();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
