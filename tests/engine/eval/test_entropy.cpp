// Entropy metric (spec 1.13): closed form, sampler, EnKF vs exact Kalman, known-noise recovery,
// true-vs-damped ranking, variable agent set, unit change; plus modes, determinism and the
// simulator adapter. All CPU-only with fixed seeds.
#include <doctest/doctest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "autorvo/registry.hpp"
#include "engine/eval/entropy.hpp"
#include "engine/eval/entropy_sim.hpp"
#include "engine/core/scene.hpp"
#include "../counts_in_memory.hpp"

using namespace arvo;

namespace {

const double kLn2PiE = std::log(2.0 * kPi) + 1.0;
constexpr double kDt = 1.0 / 30.0;

// Linear-Gaussian tracks: constant velocity (optionally damped) plus N(0, diag(sp, sp, sv, sv)^2)
// per frame, positions observed with N(0, sz^2). Agents start on a line `spacing` apart.
std::vector<TrajectoryRow> linearTracks(int agents, int frames, double sp, double sv, double sz,
                                        std::uint64_t seed, double spacing = 30.0,
                                        double scale = 1.0) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g;
  std::vector<TrajectoryRow> rows;
  for (int a = 0; a < agents; ++a) {
    double s[4] = {a * spacing, 0.3 * a, 1.0 + 0.2 * g(rng), 0.5 * g(rng)};
    for (int k = 0; k < frames; ++k) {
      if (k > 0) {
        s[0] += kDt * s[2] + sp * g(rng);
        s[1] += kDt * s[3] + sp * g(rng);
        s[2] += sv * g(rng);
        s[3] += sv * g(rng);
      }
      TrajectoryRow r;
      r.frame = 100 + k;
      r.t = (100 + k) * kDt;
      r.id = 10 + a;
      r.type = "pedestrian";
      r.x = (s[0] + sz * g(rng)) * scale;
      r.y = (s[1] + sz * g(rng)) * scale;
      rows.push_back(r);
    }
  }
  return rows;
}

double trueEntropy(double sp, double sv) {
  return 0.5 * (4 * kLn2PiE + 4 * std::log(sp) + 4 * std::log(sv));
}

EntropyOptions toyOptions(double sigma_z) {
  EntropyOptions o;
  o.sigma_z = sigma_z;
  o.ensemble_size = 100;
  o.max_iterations = 15;
  o.threads = 2;
  return o;
}

// ---- small dense matrices for the exact Kalman reference --------------------------------------
struct M {
  int r = 0, c = 0;
  std::vector<double> v;
  M(int rows, int cols) : r(rows), c(cols), v(static_cast<std::size_t>(rows) * cols, 0.0) {}
  double& operator()(int i, int j) { return v[i * c + j]; }
  double operator()(int i, int j) const { return v[i * c + j]; }
};
M mul(const M& a, const M& b) {
  M o(a.r, b.c);
  for (int i = 0; i < a.r; ++i)
    for (int k = 0; k < a.c; ++k)
      for (int j = 0; j < b.c; ++j) o(i, j) += a(i, k) * b(k, j);
  return o;
}
M tr(const M& a) {
  M o(a.c, a.r);
  for (int i = 0; i < a.r; ++i)
    for (int j = 0; j < a.c; ++j) o(j, i) = a(i, j);
  return o;
}
M add(const M& a, const M& b, double s = 1.0) {
  M o = a;
  for (std::size_t i = 0; i < o.v.size(); ++i) o.v[i] += s * b.v[i];
  return o;
}
M inverse(M a) {  // Gauss-Jordan with partial pivoting (small SPD matrices)
  const int n = a.r;
  M inv(n, n);
  for (int i = 0; i < n; ++i) inv(i, i) = 1.0;
  for (int col = 0; col < n; ++col) {
    int piv = col;
    for (int i = col + 1; i < n; ++i)
      if (std::fabs(a(i, col)) > std::fabs(a(piv, col))) piv = i;
    for (int j = 0; j < n; ++j) {
      std::swap(a(col, j), a(piv, j));
      std::swap(inv(col, j), inv(piv, j));
    }
    const double d = a(col, col);
    for (int j = 0; j < n; ++j) {
      a(col, j) /= d;
      inv(col, j) /= d;
    }
    for (int i = 0; i < n; ++i) {
      if (i == col) continue;
      const double f = a(i, col);
      for (int j = 0; j < n; ++j) {
        a(i, j) -= f * a(col, j);
        inv(i, j) -= f * inv(col, j);
      }
    }
  }
  return inv;
}

TrajectoryRow row(std::int64_t frame, AgentId id, double x, double y) {
  TrajectoryRow r;
  r.frame = frame;
  r.t = frame * kDt;
  r.id = id;
  r.type = "pedestrian";
  r.x = x;
  r.y = y;
  return r;
}

}  // namespace

// 1. -------------------------------------------------------------------------------------------
TEST_CASE("entropy: closed form table (spec 1.12a)") {
  auto diag = [](std::vector<double> sd) {
    const int d = static_cast<int>(sd.size());
    std::vector<double> q(d * d, 0.0);
    for (int i = 0; i < d; ++i) q[i * d + i] = sd[i] * sd[i];
    return q;
  };
  struct Row {
    std::vector<double> sd;
    double table;
  };
  const Row rows[] = {{{1.0, 1.0}, 2.8379},
                      {{0.5, 0.5}, 1.4516},
                      {{0.1, 0.1}, -1.7673},
                      {{0.1, 0.1, 0.5, 0.5}, -0.3157},
                      {{0.01, 0.01, 0.05, 0.05}, -9.5261}};
  for (const Row& r : rows) {
    const int d = static_cast<int>(r.sd.size());
    double exact = 0.5 * d * kLn2PiE;
    for (double s : r.sd) exact += std::log(s);
    bool floor = true;
    const double h = gaussianEntropy(diag(r.sd), d, 1e-12, &floor);
    CHECK(std::fabs(h - exact) < 1e-9);
    CHECK(std::fabs(h - r.table) < 5e-5);  // the table is rounded to 4 decimals
    CHECK_FALSE(floor);
  }
  // 4.0942 bits for d = 2, sigma = 1.
  CHECK(gaussianEntropy(diag({1, 1}), 2) / std::log(2.0) == doctest::Approx(4.0942).epsilon(1e-4));
  // A rotated (correlated) Q has the same determinant and so the same entropy.
  const double c = std::cos(0.7), s = std::sin(0.7), a = 0.04, b = 0.0025;
  const std::vector<double> rot = {c * c * a + s * s * b, c * s * (a - b), c * s * (a - b),
                                   s * s * a + c * c * b};
  CHECK(std::fabs(gaussianEntropy(rot, 2) - (kLn2PiE + 0.5 * std::log(a * b))) < 1e-9);
  // Degenerate Q is clamped to the floor and says so.
  bool floor = false;
  const double h0 = gaussianEntropy(std::vector<double>(16, 0.0), 4, 1e-12, &floor);
  CHECK(floor);
  CHECK(h0 == doctest::Approx(0.5 * (4 * kLn2PiE + 4 * std::log(1e-12))));
}

// 2. -------------------------------------------------------------------------------------------
TEST_CASE("entropy: Gaussian sampler reproduces Q within 3 percent (n = 1e5)") {
  const std::vector<double> q = {0.04,  0.01,  0.002, 0.0,    //
                                 0.01,  0.09,  0.0,   -0.01,  //
                                 0.002, 0.0,   0.25,  0.05,   //
                                 0.0,   -0.01, 0.05,  0.16};
  GaussianSampler sampler(q, 4);
  std::mt19937_64 rng(42);
  const int n = 100000;
  std::vector<double> sum(16, 0.0);
  double x[4];
  for (int i = 0; i < n; ++i) {
    sampler.sample(rng, x);
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) sum[r * 4 + c] += x[r] * x[c];
  }
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      const double est = sum[r * 4 + c] / n;
      const double scale = std::sqrt(q[r * 4 + r] * q[c * 4 + c]);
      INFO("entry " << r << "," << c << ": " << est << " vs " << q[r * 4 + c]);
      CHECK(std::fabs(est - q[r * 4 + c]) < 0.03 * scale);
    }
}

// 3. -------------------------------------------------------------------------------------------
TEST_CASE("entropy: ensemble smoother equals the exact Kalman smoother on a linear model") {
  // One agent, three frames: x0 ~ N(mu0, P0), x_{k+1} = A x_k + q, z_k = H x_k + r (k = 1, 2).
  const double z[3][2] = {{0.0, 0.0}, {0.09, -0.02}, {0.11, 0.06}};
  std::vector<TrajectoryRow> rows;
  for (int k = 0; k < 3; ++k) rows.push_back(row(k, 1, z[k][0], z[k][1]));
  const TrackWindow w = makeTrackWindow(rows, 0, 3);
  REQUIRE(w.frames == 3);
  REQUIRE(w.frame_dt == doctest::Approx(kDt));

  const double sz = 0.05, sv0 = 0.5;
  const std::vector<double> qv = {0.02 * 0.02, 0.02 * 0.02, 0.3 * 0.3, 0.3 * 0.3};
  EntropyOptions o;
  o.sigma_z = sz;
  o.sigma_v0 = sv0;
  o.ensemble_size = 5000;
  o.max_iterations = 1;
  o.localisation = Localisation::None;
  o.keep_moments = true;
  o.threads = 2;
  o.seed = 7;
  o.initial_q.assign(16, 0.0);
  for (int i = 0; i < 4; ++i) o.initial_q[i * 5] = qv[i];
  const EntropyResult res = evaluateEntropy(w, LinearAgentModel::constantVelocity(kDt), o);
  REQUIRE(res.moments.size() == 3);

  // Exact joint Gaussian of (x0, x1, x2) conditioned on z1, z2.
  M A(4, 4), Q(4, 4), P0(4, 4);
  for (int i = 0; i < 4; ++i) {
    A(i, i) = 1.0;
    Q(i, i) = qv[i];
  }
  A(0, 2) = A(1, 3) = kDt;
  P0(0, 0) = P0(1, 1) = sz * sz;
  P0(2, 2) = P0(3, 3) = sv0 * sv0;
  // The metric's entry mean: observed position and the least-squares slope of frames 0..2.
  M mu(12, 1);
  mu(2, 0) = (z[2][0] - z[0][0]) / (2 * kDt);
  mu(3, 0) = (z[2][1] - z[0][1]) / (2 * kDt);
  M m0(4, 1);
  for (int i = 0; i < 4; ++i) m0(i, 0) = mu(i, 0);
  const M m1 = mul(A, m0), m2 = mul(A, m1);
  for (int i = 0; i < 4; ++i) {
    mu(4 + i, 0) = m1(i, 0);
    mu(8 + i, 0) = m2(i, 0);
  }
  const M C00 = P0;
  const M C11 = add(mul(mul(A, P0), tr(A)), Q);
  const M C22 = add(mul(mul(A, C11), tr(A)), Q);
  const M C01 = mul(P0, tr(A));
  const M C02 = mul(P0, tr(mul(A, A)));
  const M C12 = mul(C11, tr(A));
  M C(12, 12);
  auto put = [&](const M& b, int bi, int bj) {
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) {
        C(4 * bi + i, 4 * bj + j) = b(i, j);
        C(4 * bj + j, 4 * bi + i) = b(i, j);
      }
  };
  put(C00, 0, 0);
  put(C11, 1, 1);
  put(C22, 2, 2);
  put(C01, 0, 1);
  put(C02, 0, 2);
  put(C12, 1, 2);
  M H(4, 12);
  H(0, 4) = H(1, 5) = H(2, 8) = H(3, 9) = 1.0;
  M R(4, 4);
  for (int i = 0; i < 4; ++i) R(i, i) = sz * sz;
  const M Sinv = inverse(add(mul(mul(H, C), tr(H)), R));
  const M K = mul(mul(C, tr(H)), Sinv);
  M innov(4, 1);
  innov(0, 0) = z[1][0];
  innov(1, 0) = z[1][1];
  innov(2, 0) = z[2][0];
  innov(3, 0) = z[2][1];
  innov = add(innov, mul(H, mu), -1.0);
  const M post_mean = add(mu, mul(K, innov));
  const M post_cov = add(C, mul(mul(K, H), C), -1.0);

  const double m = o.ensemble_size;
  for (const SmoothedMoment& sm : res.moments) {
    for (int i = 0; i < 4; ++i) {
      const int gi = 4 * sm.k + i;
      const double sd = std::sqrt(post_cov(gi, gi));
      INFO("frame " << sm.k << " component " << i << ": " << sm.mean[i] << " vs "
                    << post_mean(gi, 0) << " (sd " << sd << ")");
      CHECK(std::fabs(sm.mean[i] - post_mean(gi, 0)) < 5.0 * sd / std::sqrt(m));
      for (int j = 0; j < 4; ++j) {
        const int gj = 4 * sm.k + j;
        const double scale = std::sqrt(post_cov(gi, gi) * post_cov(gj, gj));
        INFO("cov " << i << "," << j << ": " << sm.cov[i * 4 + j] << " vs " << post_cov(gi, gj));
        CHECK(std::fabs(sm.cov[i * 4 + j] - post_cov(gi, gj)) < 0.1 * scale);
      }
    }
  }
}

// 4. -------------------------------------------------------------------------------------------
TEST_CASE("entropy: known noise is recovered within 1 nat (10 agents, K = 100, localised)") {
  const double sp = 0.01, sv = 0.1, sz = 0.02;
  const double h_true = trueEntropy(sp, sv);
  CHECK(h_true == doctest::Approx(-8.140).epsilon(1e-3));
  // 12 m apart: beyond the pedestrian taper's 10 m support, as in the spec's per-agent toy.
  const auto rows = linearTracks(10, 101, sp, sv, sz, 11, 12.0);
  const TrackWindow w = makeTrackWindow(rows, 100, 101);
  EntropyOptions o = toyOptions(sz);
  const EntropyResult r = evaluateEntropy(w, LinearAgentModel::constantVelocity(kDt), o);
  MESSAGE("H_est " << r.entropy << " vs H_true " << h_true << " after " << r.iterations
                   << " iterations");
  CHECK(r.d == 4);
  CHECK(r.iterations >= 1);
  CHECK(r.iterations <= 15);
  CHECK(r.entropy_trace.size() == static_cast<std::size_t>(r.iterations) + 1);
  CHECK(r.log_likelihood.size() == static_cast<std::size_t>(r.iterations));
  CHECK(std::fabs(r.entropy - h_true) < 1.0);
}

// 5. -------------------------------------------------------------------------------------------
TEST_CASE("entropy: the true model scores below the damped model on 5 seeds") {
  const double sp = 0.01, sv = 0.1, sz = 0.02;
  // Under AddressSanitizer (the asan preset, CI) the first 2 seeds: the 5 took 194 s there, the
  // longest unit test; the default preset still checks all 5.
#if defined(__SANITIZE_ADDRESS__)
  const std::vector<std::uint64_t> seeds = {21u, 22u};
#else
  const std::vector<std::uint64_t> seeds = {21u, 22u, 23u, 24u, 25u};
#endif
  for (std::uint64_t seed : seeds) {
    const auto rows = linearTracks(5, 51, sp, sv, sz, seed, 4.0);
    const TrackWindow w = makeTrackWindow(rows, 100, 51);
    EntropyOptions o = toyOptions(sz);
    o.seed = seed;
    const double h_true = evaluateEntropy(w, LinearAgentModel::constantVelocity(kDt), o).entropy;
    const double h_damped =
        evaluateEntropy(w, LinearAgentModel::dampedVelocity(kDt, 0.05), o).entropy;
    INFO("seed " << seed << ": true " << h_true << ", damped " << h_damped);
    CHECK(h_true < h_damped);
  }
}

// 6. -------------------------------------------------------------------------------------------
TEST_CASE("entropy: agents entering and leaving give a finite H and the right M-step pairs") {
  auto rows = linearTracks(5, 50, 0.01, 0.1, 0.02, 31, 4.0);
  // Agent 13 appears at k = 20, agent 14 leaves after k = 30.
  std::vector<TrajectoryRow> kept;
  for (const auto& r : rows) {
    const std::int64_t k = r.frame - 100;
    if (r.id == 13 && k < 20) continue;
    if (r.id == 14 && k > 30) continue;
    kept.push_back(r);
  }
  const TrackWindow w = makeTrackWindow(kept, 100, 50);
  REQUIRE(w.agentCount() == 5);
  CHECK(w.first[3] == 20);
  CHECK(w.last[4] == 30);
  for (EntropyMode mode : {EntropyMode::Joint, EntropyMode::AgentCentric, EntropyMode::OpenLoop}) {
    EntropyOptions o = toyOptions(0.02);
    o.mode = mode;
    o.max_iterations = mode == EntropyMode::Joint ? 15 : 5;
    const EntropyResult r = evaluateEntropy(w, LinearAgentModel::constantVelocity(kDt), o);
    INFO(entropyModeName(mode) << ": H " << r.entropy);
    CHECK(std::isfinite(r.entropy));
    CHECK(r.mode == mode);
    CHECK(r.mode_label == entropyModeLabel(mode));
    REQUIRE(r.per_agent.size() == 5);
    if (mode == EntropyMode::OpenLoop) {
      // Errors from each agent's second frame on: 3 * 49 + 29 + 30.
      CHECK(r.residual_pairs == 3 * 49 + 29 + 30);
      CHECK(r.d == 2);
    } else {
      // Transitions (k, k+1) with the agent present in both: 3 * 49 + 29 + 30.
      CHECK(r.residual_pairs == 3 * 49 + 29 + 30);
      CHECK(r.per_agent[3].pairs == 29);
      CHECK(r.per_agent[4].pairs == 30);
    }
    for (const auto& a : r.per_agent) CHECK(std::isfinite(a.entropy));
  }
  // A gap inside a track is predicted through: still alive, no observation rows.
  std::vector<TrajectoryRow> gappy;
  for (const auto& r : kept)
    if (!(r.id == 10 && r.frame >= 110 && r.frame < 115)) gappy.push_back(r);
  const TrackWindow wg = makeTrackWindow(gappy, 100, 50);
  CHECK(wg.alive(12, 0));
  CHECK_FALSE(wg.at(12, 0).seen);
  const EntropyResult rg =
      evaluateEntropy(wg, LinearAgentModel::constantVelocity(kDt), toyOptions(0.02));
  CHECK(std::isfinite(rg.entropy));
  CHECK(rg.residual_pairs == 3 * 49 + 29 + 30);
}

// 7. -------------------------------------------------------------------------------------------
TEST_CASE("entropy: metres to centimetres shifts H by d ln 100") {
  const auto rows_m = linearTracks(4, 40, 0.01, 0.1, 0.02, 41, 4.0, 1.0);
  const auto rows_cm = linearTracks(4, 40, 0.01, 0.1, 0.02, 41, 4.0, 100.0);
  const TrackWindow wm = makeTrackWindow(rows_m, 100, 40);
  const TrackWindow wc = makeTrackWindow(rows_cm, 100, 40);
  for (int d : {4, 2}) {
    EntropyOptions o = toyOptions(0.02);
    o.error_dim = d;
    const EntropyResult hm = evaluateEntropy(wm, LinearAgentModel::constantVelocity(kDt), o);
    o.length_scale = 100.0;
    const EntropyResult hc = evaluateEntropy(wc, LinearAgentModel::constantVelocity(kDt), o);
    INFO("d " << d << ": m " << hm.entropy << ", cm " << hc.entropy);
    CHECK(hm.iterations == hc.iterations);
    CHECK(std::fabs((hc.entropy - hm.entropy) - d * std::log(100.0)) < 1e-6);
  }
}

// ---- beyond the seven -------------------------------------------------------------------------

TEST_CASE("entropy: results do not depend on the thread count and follow the seed") {
  const auto rows = linearTracks(6, 30, 0.01, 0.1, 0.02, 51, 4.0);
  const TrackWindow w = makeTrackWindow(rows, 100, 30);
  EntropyOptions o = toyOptions(0.02);
  o.max_iterations = 4;
  o.threads = 1;
  const EntropyResult a = evaluateEntropy(w, LinearAgentModel::constantVelocity(kDt), o);
  o.threads = 2;
  const EntropyResult b = evaluateEntropy(w, LinearAgentModel::constantVelocity(kDt), o);
  CHECK(a.entropy == b.entropy);
  CHECK(a.entropy_trace == b.entropy_trace);
  o.seed = 2;
  const EntropyResult c = evaluateEntropy(w, LinearAgentModel::constantVelocity(kDt), o);
  CHECK(c.entropy != a.entropy);
  CHECK(c.seed == 2);
}

TEST_CASE("entropy: open-loop mode B is exact for a perfect model on noise-free data") {
  const auto rows = linearTracks(3, 20, 0.0, 0.0, 0.0, 61, 4.0);
  const TrackWindow w = makeTrackWindow(rows, 100, 20);
  EntropyOptions o;
  o.mode = EntropyMode::OpenLoop;
  const EntropyResult perfect = evaluateEntropy(w, LinearAgentModel::constantVelocity(kDt), o);
  CHECK(perfect.ade < 1e-9);
  CHECK(perfect.hit_floor);
  const EntropyResult damped =
      evaluateEntropy(w, LinearAgentModel::dampedVelocity(kDt, 0.05), o);
  CHECK(damped.ade > 0.01);
  CHECK(damped.fde > damped.ade);
  CHECK(damped.entropy > perfect.entropy + 10.0);
  CHECK(std::string(entropyModeName(damped.mode)) == "open-loop");
}

TEST_CASE("entropy: the agent-centric variant ranks the models like the joint one") {
  const auto rows = linearTracks(4, 51, 0.01, 0.1, 0.02, 71, 4.0);
  const TrackWindow w = makeTrackWindow(rows, 100, 51);
  EntropyOptions o = toyOptions(0.02);
  o.mode = EntropyMode::AgentCentric;
  const EntropyResult t = evaluateEntropy(w, LinearAgentModel::constantVelocity(kDt), o);
  const EntropyResult d = evaluateEntropy(w, LinearAgentModel::dampedVelocity(kDt, 0.05), o);
  CHECK(t.entropy < d.entropy);
  CHECK(std::fabs(t.entropy - trueEntropy(0.01, 0.1)) < 1.5);
  CHECK(t.per_agent.size() == 4);
}

TEST_CASE("entropy: bad inputs are rejected") {
  const auto rows = linearTracks(2, 10, 0.01, 0.1, 0.02, 81);
  const TrackWindow w = makeTrackWindow(rows, 100, 10);
  const auto f = LinearAgentModel::constantVelocity(kDt);
  EntropyOptions o;
  o.error_dim = 3;
  CHECK_THROWS_AS(evaluateEntropy(w, f, o), std::invalid_argument);
  o = EntropyOptions{};
  o.ensemble_size = 1;
  CHECK_THROWS_AS(evaluateEntropy(w, f, o), std::invalid_argument);
  o.ensemble_size = 4;  // 2 agents observed: 2|J_k| = 4 needs m > 4 without localisation
  o.localisation = Localisation::None;
  CHECK_THROWS_AS(evaluateEntropy(w, f, o), std::invalid_argument);
  o.ensemble_size = 5;
  o.max_iterations = 2;
  CHECK_NOTHROW(evaluateEntropy(w, f, o));
  CHECK_THROWS_AS(makeTrackWindow(rows, 500, 10), std::invalid_argument);
  auto dup = rows;
  dup.push_back(rows.front());
  CHECK_THROWS_AS(makeTrackWindow(dup, 100, 10), std::invalid_argument);
  CHECK(parseEntropyMode("agent-centric") == EntropyMode::AgentCentric);
  CHECK_THROWS_AS(parseEntropyMode("bogus"), std::invalid_argument);
  CHECK(gaspariCohn(0.0, 5.0) == doctest::Approx(1.0));
  CHECK(gaspariCohn(5.0, 5.0) == doctest::Approx(5.0 / 24.0));  // both branches meet at 5/24
  CHECK(gaspariCohn(5.0 - 1e-9, 5.0) == doctest::Approx(gaspariCohn(5.0 + 1e-9, 5.0)));
  CHECK(gaspariCohn(10.0, 5.0) == 0.0);
}

// ---- the simulator adapter ---------------------------------------------------------------------

namespace {

// A lane-free crossing: pedestrians walking right and up through a square, cars driving through.
Scene crossingScene(int pedestrians, int cars, double control_interval) {
  registerAll();
  Scene s;
  s.name = "entropy-crossing";
  s.types = builtinTypes();
  s.params = ParamSet::defaults();
  s.dt = kDt;
  s.control_interval = control_interval;
  s.bounds_min = {-60, -60};
  s.bounds_max = {60, 60};
  AgentId id = 0;
  for (int i = 0; i < pedestrians; ++i) {
    AgentDef d;
    d.id = id++;
    d.type = "pedestrian";
    const bool rightwards = i % 2 == 0;
    const double lane = -14.0 + 2.0 * (i / 2 % 15) + 0.37 * (i % 3);
    const double start = -12.0 - 1.7 * (i / 30);
    d.position = rightwards ? Vec2{start, lane} : Vec2{lane + 0.9, start};
    d.heading = rightwards ? 0.0 : kPi / 2;
    d.speed = 1.2;
    d.goal = rightwards ? Vec2{30.0, lane} : Vec2{lane + 0.9, 30.0};
    d.goal_tolerance = 0.5;
    s.agents.push_back(d);
  }
  for (int i = 0; i < cars; ++i) {
    AgentDef d;
    d.id = id++;
    d.type = "car";
    d.position = {-35.0 - 12.0 * i, 17.0 + 4.0 * (i % 2)};
    d.heading = 0.0;
    d.speed = 5.0;
    d.goal = {45.0, 17.0 + 4.0 * (i % 2)};
    d.goal_tolerance = 1.5;
    s.agents.push_back(d);
  }
  return s;
}

// Simulates the scene and returns `frames` frames of CSV rows after `warmup` steps, with
// N(0, noise^2) added to the positions (a tracker).
std::vector<TrajectoryRow> simulatedTracks(const Scene& scene, const std::string& method,
                                           int warmup, int frames, double noise,
                                           std::uint64_t seed) {
  World w = makeWorld(scene, 1);
  w.setMethod(makeMethod(method));
  for (int i = 0; i < warmup; ++i) w.step();
  std::string csv = trajectoryCsvHeader(false) + "\n";
  for (int k = 0; k < frames; ++k) {
    appendTrajectoryRows(w, warmup + k, false, csv);
    w.step();
  }
  auto rows = parseTrajectoryCsv(csv, "simulated");
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g;
  for (auto& r : rows) {
    r.x += noise * g(rng);
    r.y += noise * g(rng);
  }
  return rows;
}

// (c, c_dot) and the adapter memory of every agent of a world, in id order.
void readWorld(const World& w, std::vector<double>& x, std::vector<double>& aux) {
  x.clear();
  aux.clear();
  for (const Agent& a : w.agents()) {
    const AgentType& t = w.types()[a.type_index];
    const Vec2 c = footprintCentreOf(t, a.state);
    const Vec2 h = unitFromAngle(a.state.theta);
    Vec2 v = a.state.v * h;
    if (t.motion == MotionModel::Car)
      v += (a.state.v * std::tan(a.state.phi) / t.wheelbase * t.footprintCentre().x) * perp(h);
    const double s[4] = {c.x, c.y, v.x, v.y};
    x.insert(x.end(), s, s + 4);
    double m[kAuxCount];
    m[kAuxTheta] = a.state.theta;
    m[kAuxSpeed] = a.state.v;
    m[kAuxPhi] = a.state.phi;
    m[kAuxThrottle] = a.last_controls.u_t;
    m[kAuxSteer] = a.last_controls.u_phi;
    m[kAuxHeadingCmd] = a.last_controls.heading;
    m[kAuxReached] = a.reached_goal ? 1.0 : 0.0;
    for (int i = 0; i < 4; ++i) m[kAuxEmitX + i] = s[i];
    a.memory.store(m + kAuxMemory);
    aux.insert(aux.end(), m, m + kAuxCount);
  }
}

}  // namespace

TEST_CASE("entropy adapter: one transition equals one world step (autorvo, orca)") {
  for (const char* method : {"autorvo", "orca"}) {
    // One decision per frame in both, so the world and the adapter follow the same rule.
    const Scene scene = crossingScene(8, 2, kDt);
    World w = makeWorld(scene, 1);
    w.setMethod(makeMethod(method));
    for (int i = 0; i < 10; ++i) w.step();
    const auto rows = simulatedTracks(scene, method, 10, 12, 0.0, 1);
    const TrackWindow win = makeTrackWindow(rows, 10, 12);
    REQUIRE(win.agentCount() == 10);
    SimulatorTransition f(win, scene, method, [method] { return makeMethod(method); });
    std::vector<int> agents(win.agentCount());
    for (std::size_t a = 0; a < agents.size(); ++a) agents[a] = static_cast<int>(a);
    std::vector<double> x, aux, x_next, aux_next, fx(4 * agents.size()), faux(kAuxCount * agents.size());
    double worst = 0.0;
    bool steered = false;
    for (int k = 0; k < 10; ++k) {
      readWorld(w, x, aux);
      w.step();
      readWorld(w, x_next, aux_next);
      f.step(k, agents, x.data(), aux.data(), fx.data(), faux.data());
      for (std::size_t i = 0; i < x.size(); ++i) worst = std::max(worst, std::fabs(fx[i] - x_next[i]));
      for (std::size_t a = 0; a < agents.size(); ++a)
        steered = steered || std::fabs(faux[kAuxCount * a + kAuxPhi]) > 1e-6;
    }
    INFO(method << ": worst state difference " << worst);
    CHECK(worst < 1e-9);
    if (std::string(method) == "autorvo") CHECK(steered);  // the steering memory is exercised
  }
}

TEST_CASE("entropy adapter: a method's per-agent memory belongs to the ensemble member") {
  // All members share one world; without the memory in aux, a member would see the memory
  // the previous member left there, and results would depend on the order members run in.
  const Scene scene = crossingScene(3, 1, kDt);
  const auto rows = simulatedTracks(scene, "orca", 5, 4, 0.0, 1);
  const TrackWindow win = makeTrackWindow(rows, 5, 4);
  SimulatorTransition f(win, scene, "counts", [] { return std::make_unique<testing::CountsInMemory>(); });
  std::vector<int> agents(win.agentCount());
  for (std::size_t a = 0; a < agents.size(); ++a) agents[a] = static_cast<int>(a);
  std::vector<double> x(4 * agents.size()), aux(kAuxCount * agents.size());
  for (std::size_t a = 0; a < agents.size(); ++a) {
    const double mean[4] = {win.at(0, a).p.x, win.at(0, a).p.y, 0, 0};
    for (int d = 0; d < 4; ++d) x[4 * a + d] = mean[d];
    f.initAux(a, 0, mean, aux.data() + kAuxCount * a);
  }
  std::vector<double> fx(x.size()), faux(aux.size());
  // AgentMemory::yielded, the counter (the last double of the memory but boxed_in).
  constexpr int kAuxYielded = kAuxMemory + AgentMemory::kDoubles - 2;
  auto heldAfterStep = [&](double held_in) {
    std::vector<double> in = aux;
    for (std::size_t a = 0; a < agents.size(); ++a) in[kAuxCount * a + kAuxYielded] = held_in;
    f.step(0, agents, x.data(), in.data(), fx.data(), faux.data());
    return faux[kAuxYielded];
  };
  CHECK(heldAfterStep(0.0) == 1.0);
  CHECK(heldAfterStep(5.0) == 6.0);  // a member that had counted 5
  CHECK(heldAfterStep(0.0) == 1.0);  // not 7: nothing left over from the previous member
  // AgentMemory::best_route travels the same way; +inf is "none yet".
  auto backAfterStep = [&](double back_in) {
    std::vector<double> in = aux;
    for (std::size_t a = 0; a < agents.size(); ++a) in[kAuxCount * a + kAuxBestRoute] = back_in;
    f.step(0, agents, x.data(), in.data(), fx.data(), faux.data());
    return faux[kAuxBestRoute];
  };
  const double none = std::numeric_limits<double>::infinity();
  CHECK(std::isinf(aux[kAuxBestRoute]));  // initAux: no memory
  CHECK(backAfterStep(none) == -1.0);
  CHECK(backAfterStep(3.0) == 2.0);
  CHECK(backAfterStep(none) == -1.0);  // nothing left over from the previous member
  // AgentMemory::turning_round as 0 or 1.
  auto turningAfterStep = [&](double turning_in) {
    std::vector<double> in = aux;
    for (std::size_t a = 0; a < agents.size(); ++a) in[kAuxCount * a + kAuxTurningRound] = turning_in;
    f.step(0, agents, x.data(), in.data(), fx.data(), faux.data());
    return faux[kAuxTurningRound];
  };
  CHECK(aux[kAuxTurningRound] == 0.0);  // initAux: not turning round
  CHECK(turningAfterStep(0.0) == 1.0);
  CHECK(turningAfterStep(1.0) == 0.0);
  CHECK(turningAfterStep(0.0) == 1.0);
}

TEST_CASE("entropy adapter: the simulator scores its own tracks, deterministically") {
  const Scene scene = crossingScene(6, 1, 0.1);
  const auto rows = simulatedTracks(scene, "orca", 15, 20, 0.03, 3);
  const TrackWindow w = makeTrackWindow(rows, 15, 20);
  SimulatorTransition orca(w, scene, "orca", [] { return makeMethod("orca"); });
  EntropyOptions o;
  o.sigma_z = 0.03;
  o.ensemble_size = 20;
  o.max_iterations = 3;
  o.threads = 1;
  const EntropyResult a = evaluateEntropy(w, orca, o);
  o.threads = 2;
  const EntropyResult b = evaluateEntropy(w, orca, o);
  CHECK(std::isfinite(a.entropy));
  CHECK(a.entropy == b.entropy);
  CHECK(a.model == "orca");
  // Open loop: the simulator that made the tracks drifts less than constant velocity does.
  o.mode = EntropyMode::OpenLoop;
  const EntropyResult own = evaluateEntropy(w, orca, o);
  const EntropyResult cv = evaluateEntropy(w, LinearAgentModel::constantVelocity(w.frame_dt), o);
  MESSAGE("open-loop ADE: orca " << own.ade << " m, constant velocity " << cv.ade << " m");
  CHECK(std::isfinite(own.entropy));
  CHECK(own.ade > 0.0);
  CHECK(own.ade < cv.ade);
  CHECK(own.entropy < cv.entropy);
  // The one-call form used by `autorvo evaluate` gives the same numbers.
  const EntropyResult again =
      evaluateMethodEntropy(rows, 15, 20, scene, "orca", [] { return makeMethod("orca"); }, o);
  CHECK(again.entropy == own.entropy);
  CHECK(again.mode == EntropyMode::OpenLoop);
}

TEST_CASE("entropy adapter: goals by the paper's rule and unknown types") {
  std::vector<TrajectoryRow> rows;
  for (int k = 0; k < 150; ++k) {
    rows.push_back(row(k, 1, 0.1 * k, 0.0));                // tracked beyond frame 100
    if (k < 60) rows.push_back(row(k, 2, 0.0, 0.05 * k));  // disappears at frame 59
  }
  const TrackWindow w = makeTrackWindow(rows, 0, 50);
  const auto goals = goalsFromTracks(rows, w, 100, /*carry_on=*/false);
  REQUIRE(goals.size() == 2);
  CHECK(goals[0].x == doctest::Approx(10.0));   // position at frame 100
  CHECK(goals[1].y == doctest::Approx(2.95));   // last position, frame 59
  // Carried on (the default): 41 frames more at its last velocity, 0.05 m per frame.
  const auto carried = goalsFromTracks(rows, w, 100);
  CHECK(carried[0].x == doctest::Approx(10.0));
  CHECK(carried[1].x == doctest::Approx(0.0));
  CHECK(carried[1].y == doctest::Approx(2.95 + 41 * 0.05));
  Scene scene = crossingScene(0, 0, kDt);
  auto bad = rows;
  bad[0].type = "hovercraft";
  const TrackWindow wb = makeTrackWindow(bad, 0, 50);
  CHECK_THROWS_AS(SimulatorTransition(wb, scene, "orca", [] { return makeMethod("orca"); }),
                  std::invalid_argument);
}

// The speed figure of docs/entropy.md. By default this only checks that the 60-agent benchmark
// window builds and runs through a reduced configuration; the timed runs need
//   AUTORVO_ENTROPY_BENCH=1 build/bin/test_engine -sf='*test_entropy.cpp' -tc='*benchmark*'
// AUTORVO_ENTROPY_BENCH_ITERATIONS sets the EM iterations for the simulator runs (default 15),
// AUTORVO_ENTROPY_BENCH_THREADS their worker threads (default 2). Timing is printed, never asserted.
TEST_CASE("entropy benchmark: 60 agents, 50 frames, m = 100, 15 EM iterations") {
  const Scene scene = crossingScene(57, 3, 0.1);
  const auto rows = simulatedTracks(scene, "autorvo", 30, 50, 0.05, 9);
  const TrackWindow w = makeTrackWindow(rows, 30, 50);
  REQUIRE(w.agentCount() == 60);
  REQUIRE(w.frames == 50);
  EntropyOptions o;
  o.sigma_z = 0.05;
  o.ensemble_size = 100;
  o.max_iterations = 15;
  o.tolerance = 0.0;  // run all iterations
  auto report = [&](const TransitionModel& f, int iterations, int threads) {
    EntropyOptions oi = o;
    oi.max_iterations = iterations;
    oi.threads = threads;
    const EntropyResult r = evaluateEntropy(w, f, oi);
    std::printf("benchmark %-18s threads %d  iterations %2d  H %8.3f nats  %8.2f s  (%.2f s per EM "
                "iteration)\n",
                r.model.c_str(), threads, r.iterations, r.entropy, r.seconds,
                r.seconds / r.iterations);
    CHECK(std::isfinite(r.entropy));
    CHECK(r.iterations == iterations);
  };
  const char* on = std::getenv("AUTORVO_ENTROPY_BENCH");
  if (!on || std::string(on) != "1") {
    o.ensemble_size = 20;
    o.max_iterations = 2;
    const EntropyResult r = evaluateEntropy(w, LinearAgentModel::constantVelocity(w.frame_dt), o);
    CHECK(std::isfinite(r.entropy));
    CHECK(r.residual_pairs == 60 * 49);
    return;
  }
  report(LinearAgentModel::constantVelocity(w.frame_dt), 15, 1);
  report(LinearAgentModel::constantVelocity(w.frame_dt), 15, 2);
  int sim_iterations = 15;
  if (const char* it = std::getenv("AUTORVO_ENTROPY_BENCH_ITERATIONS")) sim_iterations = std::atoi(it);
  int sim_threads = 2;
  if (const char* t = std::getenv("AUTORVO_ENTROPY_BENCH_THREADS")) sim_threads = std::atoi(t);
  for (const char* method : {"orca", "autorvo"}) {
    SimulatorTransition f(w, scene, method, [method] { return makeMethod(method); });
    report(f, sim_iterations, sim_threads);
  }
}
