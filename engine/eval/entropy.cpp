#include "engine/eval/entropy.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <stdexcept>
#include <thread>

namespace arvo {

namespace {

using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;
constexpr int S = kEntropyStateDim;
const double kLn2PiE = std::log(2.0 * kPi) + 1.0;

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// Runs fn(worker, i) for i in [0, n) on `workers` threads, contiguous blocks. Every item writes
// its own output, so results never depend on the worker count.
void parallelFor(int workers, int n, const std::function<void(int, int)>& fn) {
  workers = std::max(1, std::min(workers, n));
  if (workers == 1) {
    for (int i = 0; i < n; ++i) fn(0, i);
    return;
  }
  auto run = [&](int w) {
    const int lo = static_cast<int>(static_cast<long>(n) * w / workers);
    const int hi = static_cast<int>(static_cast<long>(n) * (w + 1) / workers);
    for (int i = lo; i < hi; ++i) fn(w, i);
  };
  std::vector<std::thread> pool;
  pool.reserve(workers - 1);
  for (int w = 1; w < workers; ++w) pool.emplace_back(run, w);
  run(0);
  for (auto& t : pool) t.join();
}

// Least-squares slope of the observed positions of agent a over frames [k-2, k+2] (a smoothed
// finite difference); falls back to the two observations nearest k; zero for a single one.
Vec2 dataVelocity(const TrackWindow& w, std::size_t a, int k) {
  auto slope = [&](int lo, int hi, Vec2& out) {
    double n = 0, st = 0, stt = 0;
    Vec2 sp, stp;
    for (int j = std::max(lo, w.first[a]); j <= std::min(hi, w.last[a]); ++j) {
      const auto& o = w.at(j, a);
      if (!o.seen) continue;
      const double t = j * w.frame_dt;
      n += 1;
      st += t;
      stt += t * t;
      sp += o.p;
      stp += t * o.p;
    }
    const double den = n * stt - st * st;
    if (n < 2 || !(den > 0)) return false;
    out = (n * stp - st * sp) / den;
    return true;
  };
  Vec2 v;
  if (slope(k - 2, k + 2, v)) return v;
  // Widen until two observations are included (sparse or gappy tracks).
  for (int r = 3; r <= w.frames; ++r)
    if (slope(k - r, k + r, v)) return v;
  return {0.0, 0.0};
}

// Mean state (position, velocity) of an agent entering at frame k: observed position and a
// smoothed finite-difference velocity (spec 1.5 init).
void entryMean(const TrackWindow& w, std::size_t a, int k, double* mean) {
  const auto& o = w.at(k, a);
  const Vec2 v = dataVelocity(w, a, k);
  mean[0] = o.p.x;
  mean[1] = o.p.y;
  mean[2] = v.x;
  mean[3] = v.y;
}

// Data states x~ (spec 1.7): positions linearly interpolated over gaps and smoothed by a 5-frame
// moving average; velocities are centred differences (one-sided at the ends) of the smoothed
// positions, or of the raw ones when raw_velocity. smoothed[k * n + a].
std::vector<std::array<double, 4>> smoothedData(const TrackWindow& w, bool raw_velocity) {
  const std::size_t n = w.agentCount();
  std::vector<std::array<double, 4>> out(static_cast<std::size_t>(w.frames) * n,
                                         std::array<double, 4>{0, 0, 0, 0});
  std::vector<Vec2> raw(w.frames), avg(w.frames);
  for (std::size_t a = 0; a < n; ++a) {
    const int f0 = w.first[a], f1 = w.last[a];
    int prev = f0;
    for (int k = f0; k <= f1; ++k) {
      if (!w.at(k, a).seen) continue;
      raw[k] = w.at(k, a).p;
      for (int j = prev + 1; j < k; ++j) {  // fill a gap linearly
        const double u = static_cast<double>(j - prev) / (k - prev);
        raw[j] = raw[prev] + u * (raw[k] - raw[prev]);
      }
      prev = k;
    }
    for (int k = f0; k <= f1; ++k) {
      Vec2 s;
      int c = 0;
      for (int j = std::max(f0, k - 2); j <= std::min(f1, k + 2); ++j, ++c) s += raw[j];
      avg[k] = s / c;
    }
    for (int k = f0; k <= f1; ++k) {
      Vec2 v;
      if (f1 > f0) {
        const int lo = std::max(f0, k - 1), hi = std::min(f1, k + 1);
        v = raw_velocity ? (raw[hi] - raw[lo]) / ((hi - lo) * w.frame_dt)
                         : (avg[hi] - avg[lo]) / ((hi - lo) * w.frame_dt);
      }
      out[k * n + a] = {avg[k].x, avg[k].y, v.x, v.y};
    }
  }
  return out;
}

double logDetAndFactor(const Mat& q, Eigen::LLT<Mat>& llt) {
  llt.compute(q);
  if (llt.info() != Eigen::Success) return std::numeric_limits<double>::quiet_NaN();
  const Mat& l = llt.matrixLLT();
  double s = 0;
  for (int i = 0; i < l.rows(); ++i) s += std::log(l(i, i));
  return 2.0 * s;
}

double entropyOf(const Mat& q, double floor, bool* hit) {
  std::vector<double> v(q.data(), q.data() + q.size());
  return gaussianEntropy(v, static_cast<int>(q.rows()), floor, hit);
}

// ---------------------------------------------------------------------------------------------
// The EnKS-EM engine over a generic problem: frames [k0, k1], the agents estimated per frame,
// and a transition over exactly those agents.

struct Problem {
  const TrackWindow* w = nullptr;
  int k0 = 0, k1 = 0;
  std::vector<std::vector<int>> est;  ///< est[k - k0]: estimated agents at k (ascending)
  int aux_dim = 0;
  /// f over est[k]: (worker, k, x, aux, x_out, aux_out).
  std::function<void(int, int, const double*, const double*, double*, double*)> f;
  std::function<void(std::size_t, int, const double*, double*)> init_aux;
};

struct Settings {
  int d = 4, m = 100, max_it = 15;
  double tol = 1e-3;
  double r_var = 0.01;                  ///< sigma_z^2
  double p0_pos = 0.1, p0_vel = 0.5;    ///< initial stds
  int lag = -1;
  Localisation loc = Localisation::GaspariCohn;
  std::vector<double> halfwidth;        ///< per window agent
  double floor = 1e-12;
  std::uint64_t seed = 1;
  bool crn = true;
  int workers = 1;
  bool keep_moments = false;
};

struct EmOutcome {
  Mat q;
  std::vector<double> trace, loglik;
  int iterations = 0;
  bool converged = false;
  long pairs = 0;
  std::vector<Mat> agent_s;             ///< per window agent: sum of e e^T (all members)
  std::vector<long> agent_pairs;
  std::vector<SmoothedMoment> moments;
};

class Engine {
 public:
  Engine(const Problem& p, const Settings& s) : p_(p), s_(s), w_(*p.w) {
    const int nk = p_.k1 - p_.k0 + 1;
    x_.resize(nk);
    aux_.resize(nk);
    idx_.assign(nk, {});
    for (int t = 0; t < nk; ++t) {
      const auto& e = p_.est[t];
      x_[t].resize(S * static_cast<int>(e.size()), s_.m);
      aux_[t].resize(p_.aux_dim * static_cast<int>(e.size()), s_.m);
      idx_[t].assign(w_.agentCount(), -1);
      for (std::size_t j = 0; j < e.size(); ++j) idx_[t][e[j]] = static_cast<int>(j);
    }
    last_pos_.assign(w_.agentCount(), Vec2{});
    scratch_.resize(std::max(1, s_.workers));
  }

  EmOutcome run(Mat q) {
    EmOutcome out;
    out.trace.push_back(entropyOf(q, s_.floor, nullptr));
    int it = 0;
    // One EM map evaluation q -> M(E(q)); converged when it moves H by less than tol.
    auto em = [&](const Mat& from) {
      ++it;
      const std::uint64_t stream = s_.crn ? s_.seed : s_.seed + static_cast<std::uint64_t>(it);
      rng_.seed(splitmix64(stream));
      normal_.reset();
      out.loglik.push_back(eStep(from));
      Mat qn;
      mStep(qn, out);
      out.iterations = it;
      const double h = entropyOf(qn, s_.floor, nullptr);
      const double prev = entropyOf(from, s_.floor, nullptr);
      out.trace.push_back(h);
      out.converged = std::isfinite(h) && std::isfinite(prev) && std::fabs(h - prev) < s_.tol;
      return qn;
    };
    while (it < s_.max_it && !out.converged) q = em(q);
    out.q = q;
    if (s_.keep_moments) collectMoments(out);
    return out;
  }

 private:
  double gauss() { return normal_(rng_); }

  void drawEntry(std::size_t a, int k, double* x, double* aux) {
    double mean[4];
    entryMean(w_, a, k, mean);
    if (p_.aux_dim > 0) p_.init_aux(a, k, mean, aux);
    const double sd[4] = {s_.p0_pos, s_.p0_pos, s_.p0_vel, s_.p0_vel};
    for (int c = 0; c < S; ++c) x[c] = mean[c] + sd[c] * gauss();
  }

  double eStep(const Mat& q) {
    GaussianSampler process_noise(std::vector<double>(q.data(), q.data() + q.size()), s_.d);
    const int d = s_.d;
    const int m = s_.m;
    double loglik = 0.0;

    // k0: every estimated agent enters.
    {
      const auto& e = p_.est[0];
      for (int i = 0; i < m; ++i)
        for (std::size_t j = 0; j < e.size(); ++j)
          drawEntry(e[j], p_.k0, &x_[0](S * j, i),
                    p_.aux_dim ? &aux_[0](p_.aux_dim * j, i) : nullptr);
      updateLastPositions(0);
    }

    Mat fx, faux;
    std::vector<double> xi(d);
    for (int k = p_.k0 + 1; k <= p_.k1; ++k) {
      const int t = k - p_.k0;
      const auto& prev = p_.est[t - 1];
      const auto& cur = p_.est[t];
      fx.resize(S * static_cast<int>(prev.size()), m);
      faux.resize(p_.aux_dim * static_cast<int>(prev.size()), m);
      if (!prev.empty()) {
        parallelFor(s_.workers, m, [&](int worker, int i) {
          p_.f(worker, k - 1, x_[t - 1].col(i).data(),
               p_.aux_dim ? aux_[t - 1].col(i).data() : nullptr, fx.col(i).data(),
               p_.aux_dim ? faux.col(i).data() : nullptr);
        });
      }
      // Forecast plus process noise; entering agents drawn from their prior.
      for (int i = 0; i < m; ++i) {
        for (std::size_t j = 0; j < cur.size(); ++j) {
          const int a = cur[j];
          const int pj = idx_[t - 1][a];
          double* xo = &x_[t](S * j, i);
          double* ao = p_.aux_dim ? &aux_[t](p_.aux_dim * j, i) : nullptr;
          if (pj < 0) {
            drawEntry(a, k, xo, ao);
            continue;
          }
          for (int c = 0; c < S; ++c) xo[c] = fx(S * pj + c, i);
          for (int c = 0; c < p_.aux_dim; ++c) ao[c] = faux(p_.aux_dim * pj + c, i);
          process_noise.sample(rng_, normal_, xi.data());
          for (int c = 0; c < d; ++c) xo[c] += xi[c];
        }
      }
      loglik += analyse(k);
      updateLastPositions(t);
    }
    return loglik;
  }

  // Position of every agent for the localisation taper: the observation when seen at k, else
  // the last ensemble mean.
  void updateLastPositions(int t) {
    const int k = p_.k0 + t;
    const auto& e = p_.est[t];
    for (std::size_t j = 0; j < e.size(); ++j) {
      const int a = e[j];
      if (w_.at(k, a).seen) {
        last_pos_[a] = w_.at(k, a).p;
      } else {
        last_pos_[a] = {x_[t].row(S * j).mean(), x_[t].row(S * j + 1).mean()};
      }
    }
  }

  double taper(int a, int b) const {
    switch (s_.loc) {
      case Localisation::None: return 1.0;
      case Localisation::PerAgent: return a == b ? 1.0 : 0.0;
      case Localisation::GaspariCohn: break;
    }
    if (a == b) return 1.0;
    const double c = std::max(s_.halfwidth[a], s_.halfwidth[b]);
    return gaspariCohn(norm(last_pos_[a] - last_pos_[b]), c);
  }

  // Stochastic EnKF analysis at k and smoother updates of frames back to k - lag. Returns the
  // innovation log-likelihood ln N(z; mean h(x), P_zz).
  double analyse(int k) {
    const int t = k - p_.k0;
    const int m = s_.m;
    const auto& cur = p_.est[t];
    // Observed this frame, and not entering now (an entering agent's prior already holds z_k).
    std::vector<int> obs_agents, obs_rows;
    for (std::size_t j = 0; j < cur.size(); ++j) {
      const int a = cur[j];
      const bool entering = t == 0 || idx_[t - 1][a] < 0;
      if (!w_.at(k, a).seen || entering) continue;
      obs_agents.push_back(a);
      obs_rows.push_back(static_cast<int>(j));
    }
    const int no = static_cast<int>(obs_agents.size());
    if (no == 0) return 0.0;
    const int p = 2 * no;
    // Taper positions: current observations for observed agents, forecast means otherwise.
    for (std::size_t j = 0; j < cur.size(); ++j) {
      const int a = cur[j];
      last_pos_[a] = w_.at(k, a).seen ? w_.at(k, a).p
                                      : Vec2{x_[t].row(S * j).mean(), x_[t].row(S * j + 1).mean()};
    }

    Mat y(p, m);
    Vec z(p);
    for (int o = 0; o < no; ++o) {
      y.row(2 * o) = x_[t].row(S * obs_rows[o]);
      y.row(2 * o + 1) = x_[t].row(S * obs_rows[o] + 1);
      z(2 * o) = w_.at(k, obs_agents[o]).p.x;
      z(2 * o + 1) = w_.at(k, obs_agents[o]).p.y;
    }
    const Vec ybar = y.rowwise().mean();
    const Mat yhat = y.colwise() - ybar;
    const double inv = 1.0 / (m - 1);
    Mat pzz = (yhat * yhat.transpose()) * inv;
    if (s_.loc != Localisation::None) {
      for (int r = 0; r < p; ++r)
        for (int c = 0; c < p; ++c) pzz(r, c) *= taper(obs_agents[r / 2], obs_agents[c / 2]);
    }
    pzz.diagonal().array() += s_.r_var;
    Eigen::LLT<Mat> llt;
    double logdet = logDetAndFactor(pzz, llt);
    if (!std::isfinite(logdet)) {
      const double eps = 1e-9 * pzz.trace() / p;
      pzz.diagonal().array() += eps;
      logdet = logDetAndFactor(pzz, llt);
      if (!std::isfinite(logdet)) throw std::runtime_error("entropy: P_zz is not positive definite");
    }
    // Perturbed observations (stochastic EnKF): member i assimilates z + r_i.
    // P_zz above uses the exact R and the noise-free predicted observations: full rank even
    // when 2|J_k| >= m, and closer to the exact smoother than the sampled-noise form.
    const double r_sd = std::sqrt(s_.r_var);
    Mat innov(p, m);
    for (int i = 0; i < m; ++i)
      for (int r = 0; r < p; ++r) innov(r, i) = z(r) + r_sd * gauss() - y(r, i);
    const Mat delta = llt.solve(innov);
    const Vec dz = z - ybar;
    const double maha = dz.dot(llt.solve(dz));
    const double ll = -0.5 * (p * std::log(2.0 * kPi) + logdet + maha);

    // Filter (l = k) and smoother (l < k) updates. Localisation scales the cross-covariance of
    // agent a's state with agent o's observation by rho(a, o), so agent a's rows of frame l move
    // by A_l[a] T_a with the m x m ensemble transform T_a = sum_o rho(a, o) Yhat_o^T delta_o /
    // (m - 1), the same for every frame l: (rho o (A_l Yhat^T)) delta, computed per agent with
    // each transform packed once.
    const int lo = s_.lag < 0 ? p_.k0 : std::max(p_.k0, k - s_.lag);
    const std::size_t n = w_.agentCount();
    std::vector<char> in_range(n, 0);
    for (int l = lo; l <= k; ++l)
      for (int a : p_.est[l - p_.k0]) in_range[a] = 1;
    std::vector<int> targets;
    for (std::size_t a = 0; a < n; ++a)
      if (in_range[a]) targets.push_back(static_cast<int>(a));
    const Mat delta_scaled = delta * inv;
    parallelFor(s_.workers, static_cast<int>(targets.size()), [&](int worker, int ti) {
      const int a = targets[ti];
      Scratch& sc = scratch_[worker];
      sc.neighbours.clear();
      sc.weights.clear();
      for (int o = 0; o < no; ++o) {
        const double r = taper(a, obs_agents[o]);
        if (r > 0.0) {
          sc.neighbours.push_back(o);
          sc.weights.push_back(r);
        }
      }
      if (sc.neighbours.empty()) return;
      const int nn = static_cast<int>(sc.neighbours.size());
      sc.y_near.resize(2 * nn, m);
      sc.d_near.resize(2 * nn, m);
      for (int q = 0; q < nn; ++q) {
        const int o = sc.neighbours[q];
        sc.y_near.middleRows(2 * q, 2) = sc.weights[q] * yhat.middleRows(2 * o, 2);
        sc.d_near.middleRows(2 * q, 2) = delta_scaled.middleRows(2 * o, 2);
      }
      int rows_used = 0;
      sc.anomaly.resize(S * (k - lo + 1), m);
      for (int l = lo; l <= k; ++l) {
        const int j = idx_[l - p_.k0][a];
        if (j < 0) continue;
        auto rows = x_[l - p_.k0].middleRows(S * j, S);
        sc.anomaly.middleRows(rows_used, S) = rows.colwise() - rows.rowwise().mean();
        rows_used += S;
      }
      // T_a has rank <= 2 nn: multiply through the thin factors unless they are wide.
      sc.update.resize(rows_used, m);
      if (4 * nn < m) {
        sc.thin.resize(rows_used, 2 * nn);
        sc.thin.noalias() = sc.anomaly.topRows(rows_used) * sc.y_near.transpose();
        sc.update.noalias() = sc.thin * sc.d_near;
      } else {
        sc.transform.resize(m, m);
        sc.transform.noalias() = sc.y_near.transpose() * sc.d_near;
        sc.update.noalias() = sc.anomaly.topRows(rows_used) * sc.transform;
      }
      rows_used = 0;
      for (int l = lo; l <= k; ++l) {
        const int j = idx_[l - p_.k0][a];
        if (j < 0) continue;
        x_[l - p_.k0].middleRows(S * j, S) += sc.update.middleRows(rows_used, S);
        rows_used += S;
      }
    });
    return ll;
  }

  void mStep(Mat& q, EmOutcome& out) {
    const int d = s_.d;
    const int m = s_.m;
    const std::size_t n = w_.agentCount();
    // Per member, per agent sums of e e^T; summed over members in order afterwards.
    std::vector<Mat> member_s(static_cast<std::size_t>(m) * n);
    std::vector<char> touched(n, 0);
    long pairs = 0;
    std::vector<long> agent_pairs(n, 0);
    for (int k = p_.k0; k < p_.k1; ++k) {
      const int t = k - p_.k0;
      for (int a : p_.est[t])
        if (idx_[t + 1][a] >= 0) {
          ++pairs;
          ++agent_pairs[a];
          touched[a] = 1;
        }
    }
    for (std::size_t a = 0; a < n; ++a)
      if (touched[a])
        for (int i = 0; i < m; ++i) member_s[i * n + a] = Mat::Zero(d, d);

    const int workers = std::max(1, std::min(s_.workers, m));
    std::vector<Mat> fx_buf(workers), faux_buf(workers);
    parallelFor(workers, m, [&](int worker, int i) {
      Mat& fx = fx_buf[worker];
      Mat& faux = faux_buf[worker];
      Eigen::VectorXd e(d);
      for (int k = p_.k0; k < p_.k1; ++k) {
        const int t = k - p_.k0;
        const auto& cur = p_.est[t];
        if (cur.empty()) continue;
        fx.resize(S * static_cast<int>(cur.size()), 1);
        faux.resize(std::max(1, p_.aux_dim * static_cast<int>(cur.size())), 1);
        p_.f(worker, k, x_[t].col(i).data(), p_.aux_dim ? aux_[t].col(i).data() : nullptr,
             fx.data(), p_.aux_dim ? faux.data() : nullptr);
        for (std::size_t j = 0; j < cur.size(); ++j) {
          const int a = cur[j];
          const int nj = idx_[t + 1][a];
          if (nj < 0) continue;
          for (int c = 0; c < d; ++c) e(c) = x_[t + 1](S * nj + c, i) - fx(S * j + c);
          member_s[i * n + a].noalias() += e * e.transpose();
        }
      }
    });
    Mat total = Mat::Zero(d, d);
    out.agent_s.assign(n, Mat::Zero(d, d));
    for (std::size_t a = 0; a < n; ++a) {
      if (!touched[a]) continue;
      for (int i = 0; i < m; ++i) out.agent_s[a] += member_s[i * n + a];
      total += out.agent_s[a];
    }
    out.agent_pairs = agent_pairs;
    out.pairs = pairs;
    if (pairs == 0) throw std::invalid_argument("entropy: no agent is present in two consecutive frames");
    q = total / (static_cast<double>(m) * static_cast<double>(pairs));
    q = 0.5 * (q + q.transpose());
  }

  void collectMoments(EmOutcome& out) const {
    const double inv = 1.0 / (s_.m - 1);
    for (int k = p_.k0; k <= p_.k1; ++k) {
      const int t = k - p_.k0;
      const auto& e = p_.est[t];
      for (std::size_t j = 0; j < e.size(); ++j) {
        const Mat block = x_[t].middleRows(S * j, S);
        const Vec mean = block.rowwise().mean();
        const Mat an = block.colwise() - mean;
        const Mat cov = an * an.transpose() * inv;
        SmoothedMoment sm;
        sm.k = k;
        sm.agent = e[j];
        for (int r = 0; r < S; ++r) {
          sm.mean[r] = mean(r);
          for (int c = 0; c < S; ++c) sm.cov[r * S + c] = cov(r, c);
        }
        out.moments.push_back(sm);
      }
    }
  }

  const Problem& p_;
  const Settings& s_;
  const TrackWindow& w_;
  std::vector<Mat> x_, aux_;            ///< per frame: members in columns
  std::vector<std::vector<int>> idx_;   ///< per frame: window agent -> row block, or -1
  std::vector<Vec2> last_pos_;
  struct Scratch {
    std::vector<int> neighbours;
    std::vector<double> weights;
    Mat y_near, d_near, transform, anomaly, thin, update;
  };
  std::vector<Scratch> scratch_;           ///< per worker, reused across frames
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_;
};

// Q^0 (spec 1.7): residuals of f on the data states x~, over agents present in both frames.
// Velocities are centred differences of the raw positions: their observation noise puts Q^0
// above the optimum, and EM descends from there much faster than it climbs from below (the
// smoothed-velocity reading starts below and stays there for tens of iterations; docs/entropy.md).
Mat initialQ(const TrackWindow& w, TransitionModel& f, int d, double scale) {
  const std::size_t n = w.agentCount();
  const double jitter = 1e-8 * scale * scale;
  const auto sm = smoothedData(w, /*raw_velocity=*/true);
  const int ad = f.auxDim();
  Mat sum = Mat::Zero(d, d);
  long pairs = 0;
  std::vector<double> x, aux, xo, auxo;
  for (int k = 0; k + 1 < w.frames; ++k) {
    std::vector<int> agents;
    for (std::size_t a = 0; a < n; ++a)
      if (w.alive(k, a)) agents.push_back(static_cast<int>(a));
    if (agents.empty()) continue;
    x.assign(S * agents.size(), 0.0);
    aux.assign(std::max<std::size_t>(1, ad * agents.size()), 0.0);
    xo.assign(x.size(), 0.0);
    auxo.assign(aux.size(), 0.0);
    for (std::size_t j = 0; j < agents.size(); ++j) {
      std::copy(sm[k * n + agents[j]].begin(), sm[k * n + agents[j]].end(), &x[S * j]);
      if (ad) f.initAux(agents[j], k, &x[S * j], &aux[ad * j]);
    }
    f.step(k, agents, x.data(), ad ? aux.data() : nullptr, xo.data(), ad ? auxo.data() : nullptr);
    for (std::size_t j = 0; j < agents.size(); ++j) {
      const int a = agents[j];
      if (!w.alive(k + 1, a)) continue;
      Vec e(d);
      for (int c = 0; c < d; ++c) e(c) = sm[(k + 1) * n + a][c] - xo[S * j + c];
      sum += e * e.transpose();
      ++pairs;
    }
  }
  Mat q;
  if (pairs > 0) q = sum / static_cast<double>(pairs);
  if (pairs > 0) q.diagonal().array() += jitter;
  Eigen::LLT<Mat> llt;
  if (pairs == 0 || !q.allFinite() || (llt.compute(q), llt.info() != Eigen::Success)) {
    const double fb[4] = {0.05, 0.05, 0.5, 0.5};
    q = Mat::Zero(d, d);
    for (int c = 0; c < d; ++c) q(c, c) = fb[c] * fb[c] * scale * scale;
  }
  return q;
}

Settings settingsFrom(const TrackWindow& w, const EntropyOptions& o) {
  Settings s;
  s.d = o.error_dim;
  s.m = o.ensemble_size;
  s.max_it = o.max_iterations;
  s.tol = o.tolerance;
  const double L = o.length_scale;
  s.r_var = (o.sigma_z * L) * (o.sigma_z * L);
  s.p0_pos = o.sigma_z * L;
  s.p0_vel = o.sigma_v0 * L;
  s.lag = o.smoother_lag;
  s.loc = o.localisation;
  s.halfwidth.resize(w.agentCount());
  for (std::size_t a = 0; a < w.agentCount(); ++a) {
    const bool ped = std::find(o.pedestrian_types.begin(), o.pedestrian_types.end(),
                               w.types[a]) != o.pedestrian_types.end();
    s.halfwidth[a] = (ped ? o.halfwidth_pedestrian : o.halfwidth_vehicle) * L;
  }
  s.floor = 1e-12 * L * L;
  s.seed = o.seed;
  s.crn = o.common_random_numbers;
  s.workers = o.threads > 0 ? o.threads
                            : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  s.keep_moments = o.keep_moments;
  return s;
}

void validate(const TrackWindow& w, const TransitionModel& f, const EntropyOptions& o) {
  auto bad = [](const std::string& what) { throw std::invalid_argument("entropy: " + what); };
  if (o.error_dim != 2 && o.error_dim != 4) bad("error_dim must be 2 or 4");
  if (o.ensemble_size < 2) bad("ensemble_size must be >= 2");
  if (o.max_iterations < 1) bad("max_iterations must be >= 1");
  if (!(o.tolerance >= 0)) bad("tolerance must be >= 0");
  if (!(o.sigma_z > 0) || !(o.sigma_v0 > 0)) bad("sigma_z and sigma_v0 must be > 0");
  if (!(o.length_scale > 0)) bad("length_scale must be > 0");
  if (!(o.halfwidth_pedestrian > 0) || !(o.halfwidth_vehicle > 0)) bad("half-widths must be > 0");
  if (!o.initial_q.empty() && o.initial_q.size() != static_cast<std::size_t>(o.error_dim * o.error_dim))
    bad("initial_q must hold d*d values");
  if (w.frames < 2 || w.agentCount() == 0) bad("the window needs >= 2 frames and >= 1 agent");
  if (f.auxDim() < 0) bad("auxDim must be >= 0");
  if (o.localisation == Localisation::None && o.mode == EntropyMode::Joint) {
    // Without localisation the gain lives in the ensemble span: it needs m > 2 |J_k| (spec 1.5).
    std::size_t most = 0;
    for (int k = 0; k < w.frames; ++k) {
      std::size_t seen = 0;
      for (std::size_t a = 0; a < w.agentCount(); ++a) seen += w.at(k, a).seen ? 1 : 0;
      most = std::max(most, seen);
    }
    if (static_cast<std::size_t>(o.ensemble_size) <= 2 * most)
      bad("without localisation the ensemble must exceed the observation dimension (m = " +
          std::to_string(o.ensemble_size) + ", 2|J_k| = " + std::to_string(2 * most) + ")");
  }
}

AgentEntropy agentEntry(const TrackWindow& w, std::size_t a, const Mat& s, long pairs, int m,
                        double floor) {
  AgentEntropy ae;
  ae.id = w.ids[a];
  ae.type = w.types[a];
  ae.pairs = pairs;
  ae.entropy = pairs > 0 ? entropyOf(s / (static_cast<double>(m) * pairs), floor, nullptr)
                         : std::numeric_limits<double>::quiet_NaN();
  return ae;
}

void finish(EntropyResult& r, const Mat& q, double floor) {
  r.d = static_cast<int>(q.rows());
  r.q.assign(q.data(), q.data() + q.size());  // symmetric: column-major == row-major
  r.entropy = entropyOf(q, floor, &r.hit_floor);
  r.entropy_bits = r.entropy / std::log(2.0);
}

std::vector<std::unique_ptr<TransitionModel>> cloneModels(const TransitionModel& f, int n) {
  std::vector<std::unique_ptr<TransitionModel>> v;
  for (int i = 0; i < n; ++i) v.push_back(f.clone());
  return v;
}

EntropyResult runJoint(const TrackWindow& w, const TransitionModel& f, const EntropyOptions& o,
                       const Settings& s, EntropyResult r) {
  auto models = cloneModels(f, s.workers);
  Problem p;
  p.w = &w;
  p.k0 = 0;
  p.k1 = w.frames - 1;
  p.est.resize(w.frames);
  for (int k = 0; k < w.frames; ++k)
    for (std::size_t a = 0; a < w.agentCount(); ++a)
      if (w.alive(k, a)) p.est[k].push_back(static_cast<int>(a));
  p.aux_dim = f.auxDim();
  p.f = [&](int worker, int k, const double* x, const double* aux, double* xo, double* auxo) {
    models[worker]->step(k, p.est[k], x, aux, xo, auxo);
  };
  p.init_aux = [&](std::size_t a, int k, const double* mean, double* aux) {
    models[0]->initAux(a, k, mean, aux);
  };
  Mat q0;
  if (!o.initial_q.empty()) {
    q0 = Eigen::Map<const Mat>(o.initial_q.data(), s.d, s.d);
    q0 = 0.5 * (q0 + q0.transpose());
  } else {
    q0 = initialQ(w, *models[0], s.d, o.length_scale);
  }
  Engine engine(p, s);
  EmOutcome em = engine.run(q0);
  finish(r, em.q, s.floor);
  r.iterations = em.iterations;
  r.converged = em.converged;
  r.entropy_trace = em.trace;
  r.log_likelihood = em.loglik;
  r.residual_pairs = em.pairs;
  for (std::size_t a = 0; a < w.agentCount(); ++a)
    r.per_agent.push_back(agentEntry(w, a, em.agent_s[a], em.agent_pairs[a], s.m, s.floor));
  r.moments = std::move(em.moments);
  return r;
}

EntropyResult runAgentCentric(const TrackWindow& w, const TransitionModel& f,
                              const EntropyOptions& o, const Settings& s0, EntropyResult r) {
  auto models = cloneModels(f, s0.workers);
  const std::size_t n = w.agentCount();
  const int ad = f.auxDim();
  const auto sm = smoothedData(w, /*raw_velocity=*/false);
  // Neighbours are replayed from the smoothed data, with their memory initialised from it.
  std::vector<std::vector<int>> alive(w.frames);
  for (int k = 0; k < w.frames; ++k)
    for (std::size_t a = 0; a < n; ++a)
      if (w.alive(k, a)) alive[k].push_back(static_cast<int>(a));
  std::vector<double> sm_aux(static_cast<std::size_t>(w.frames) * n * std::max(ad, 1), 0.0);
  if (ad)
    for (int k = 0; k < w.frames; ++k)
      for (int a : alive[k]) models[0]->initAux(a, k, sm[k * n + a].data(), &sm_aux[(k * n + a) * ad]);

  Mat q0;
  if (!o.initial_q.empty()) {
    q0 = Eigen::Map<const Mat>(o.initial_q.data(), s0.d, s0.d);
    q0 = 0.5 * (q0 + q0.transpose());
  } else {
    q0 = initialQ(w, *models[0], s0.d, o.length_scale);
  }

  struct Scratch {
    std::vector<double> x, aux, xo, auxo;
  };
  std::vector<Scratch> scratch(s0.workers);
  Mat q_mean = Mat::Zero(s0.d, s0.d);
  int agents_used = 0;
  r.per_agent.clear();
  for (std::size_t j = 0; j < n; ++j) {
    AgentEntropy ae;
    ae.id = w.ids[j];
    ae.type = w.types[j];
    ae.entropy = std::numeric_limits<double>::quiet_NaN();
    if (w.last[j] <= w.first[j]) {
      r.per_agent.push_back(ae);
      continue;
    }
    Problem p;
    p.w = &w;
    p.k0 = w.first[j];
    p.k1 = w.last[j];
    p.est.assign(p.k1 - p.k0 + 1, std::vector<int>{static_cast<int>(j)});
    p.aux_dim = ad;
    p.f = [&, j](int worker, int k, const double* x, const double* aux, double* xo, double* auxo) {
      Scratch& sc = scratch[worker];
      const auto& ag = alive[k];
      sc.x.resize(S * ag.size());
      sc.xo.resize(S * ag.size());
      sc.aux.resize(std::max<std::size_t>(1, ad * ag.size()));
      sc.auxo.resize(sc.aux.size());
      std::size_t self = 0;
      for (std::size_t i = 0; i < ag.size(); ++i) {
        const int a = ag[i];
        if (a == static_cast<int>(j)) {
          self = i;
          std::copy(x, x + S, &sc.x[S * i]);
          if (ad) std::copy(aux, aux + ad, &sc.aux[ad * i]);
        } else {
          std::copy(sm[k * n + a].begin(), sm[k * n + a].end(), &sc.x[S * i]);
          if (ad) std::copy(&sm_aux[(k * n + a) * ad], &sm_aux[(k * n + a) * ad] + ad, &sc.aux[ad * i]);
        }
      }
      models[worker]->step(k, ag, sc.x.data(), ad ? sc.aux.data() : nullptr, sc.xo.data(),
                           ad ? sc.auxo.data() : nullptr);
      std::copy(&sc.xo[S * self], &sc.xo[S * self] + S, xo);
      if (ad) std::copy(&sc.auxo[ad * self], &sc.auxo[ad * self] + ad, auxo);
    };
    p.init_aux = [&](std::size_t a, int k, const double* mean, double* aux) {
      models[0]->initAux(a, k, mean, aux);
    };
    Settings s = s0;
    s.seed = splitmix64(s0.seed ^ (0x5851f42d4c957f2dull * (j + 1)));
    s.keep_moments = false;
    Engine engine(p, s);
    EmOutcome em = engine.run(q0);
    ae.pairs = em.pairs;
    ae.entropy = entropyOf(em.q, s.floor, nullptr);
    q_mean += em.q;
    ++agents_used;
    r.iterations = std::max(r.iterations, em.iterations);
    r.residual_pairs += em.pairs;
    if (r.log_likelihood.size() < em.loglik.size()) r.log_likelihood.resize(em.loglik.size(), 0.0);
    for (std::size_t i = 0; i < em.loglik.size(); ++i) r.log_likelihood[i] += em.loglik[i];
    if (r.entropy_trace.size() < em.trace.size()) r.entropy_trace.resize(em.trace.size(), 0.0);
    for (std::size_t i = 0; i < em.trace.size(); ++i) r.entropy_trace[i] += em.trace[i];
    r.per_agent.push_back(ae);
    r.converged = (agents_used == 1 ? true : r.converged) && em.converged;
  }
  if (agents_used == 0)
    throw std::invalid_argument("entropy: no agent is present in two consecutive frames");
  // The trace is the mean over agents of each agent's own trace (agents stopping early count
  // only while they ran).
  for (double& v : r.entropy_trace) v /= agents_used;
  finish(r, q_mean / agents_used, s0.floor);
  return r;
}

EntropyResult runOpenLoop(const TrackWindow& w, const TransitionModel& f, const EntropyOptions& o,
                          EntropyResult r) {
  auto model = f.clone();
  const std::size_t n = w.agentCount();
  const int ad = model->auxDim();
  std::vector<double> x(S * n, 0.0), aux(std::max<std::size_t>(1, ad * n), 0.0);
  std::vector<char> present(n, 0);
  Eigen::Matrix2d sum = Eigen::Matrix2d::Zero();
  std::vector<Eigen::Matrix2d> agent_sum(n, Eigen::Matrix2d::Zero());
  std::vector<long> agent_pairs(n, 0);
  std::vector<double> final_err(n, -1.0);
  double err_sum = 0.0;
  long count = 0;
  std::vector<double> xi, auxi, xo, auxo;
  for (int k = 0; k < w.frames; ++k) {
    if (k > 0) {
      std::vector<int> agents;
      for (std::size_t a = 0; a < n; ++a)
        if (present[a]) agents.push_back(static_cast<int>(a));
      if (!agents.empty()) {
        xi.resize(S * agents.size());
        xo.resize(xi.size());
        auxi.resize(std::max<std::size_t>(1, ad * agents.size()));
        auxo.resize(auxi.size());
        for (std::size_t j = 0; j < agents.size(); ++j) {
          std::copy(&x[S * agents[j]], &x[S * agents[j]] + S, &xi[S * j]);
          if (ad) std::copy(&aux[ad * agents[j]], &aux[ad * agents[j]] + ad, &auxi[ad * j]);
        }
        model->step(k - 1, agents, xi.data(), ad ? auxi.data() : nullptr, xo.data(),
                    ad ? auxo.data() : nullptr);
        for (std::size_t j = 0; j < agents.size(); ++j) {
          std::copy(&xo[S * j], &xo[S * j] + S, &x[S * agents[j]]);
          if (ad) std::copy(&auxo[ad * j], &auxo[ad * j] + ad, &aux[ad * agents[j]]);
        }
      }
    }
    for (std::size_t a = 0; a < n; ++a) {
      if (present[a] && !w.alive(k, a)) present[a] = 0;  // left
      if (!present[a] && w.first[a] == k) {              // enters from the data, no noise
        present[a] = 1;
        entryMean(w, a, k, &x[S * a]);
        if (ad) model->initAux(a, k, &x[S * a], &aux[ad * a]);
        continue;
      }
      if (present[a] && w.at(k, a).seen) {
        const Eigen::Vector2d e(x[S * a] - w.at(k, a).p.x, x[S * a + 1] - w.at(k, a).p.y);
        sum += e * e.transpose();
        agent_sum[a] += e * e.transpose();
        ++agent_pairs[a];
        err_sum += e.norm();
        ++count;
        r.open_loop_errors.push_back({static_cast<int>(a), k, e.norm()});
        if (k == w.last[a]) final_err[a] = e.norm();
      }
    }
  }
  if (count == 0) throw std::invalid_argument("entropy: no agent is tracked beyond its first frame");
  const double floor = 1e-12 * o.length_scale * o.length_scale;
  finish(r, Mat(sum / static_cast<double>(count)), floor);
  r.residual_pairs = count;
  r.ade = err_sum / count;
  double fde = 0.0;
  int fn = 0;
  for (std::size_t a = 0; a < n; ++a) {
    if (final_err[a] >= 0) {
      fde += final_err[a];
      ++fn;
    }
    AgentEntropy ae;
    ae.id = w.ids[a];
    ae.type = w.types[a];
    ae.pairs = agent_pairs[a];
    ae.entropy = agent_pairs[a] > 0
                     ? entropyOf(Mat(agent_sum[a] / static_cast<double>(agent_pairs[a])), floor, nullptr)
                     : std::numeric_limits<double>::quiet_NaN();
    r.per_agent.push_back(ae);
  }
  r.fde = fn ? fde / fn : 0.0;
  r.iterations = 0;
  r.converged = true;
  r.ensemble_size = 1;
  return r;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

TrackWindow makeTrackWindow(const std::vector<TrajectoryRow>& rows, std::int64_t start_frame,
                            int frames) {
  if (frames < 2) throw std::invalid_argument("track window: need >= 2 frames");
  const std::int64_t end_frame = start_frame + frames;  // exclusive
  std::map<AgentId, std::string> types;
  std::map<std::int64_t, double> frame_time;
  std::int64_t last_frame = start_frame - 1;
  for (const TrajectoryRow& r : rows) {
    if (r.frame < start_frame || r.frame >= end_frame) continue;
    types.emplace(r.id, r.type);
    frame_time.emplace(r.frame, r.t);
    last_frame = std::max(last_frame, r.frame);
  }
  TrackWindow w;
  w.first_frame = start_frame;
  w.frames = static_cast<int>(last_frame - start_frame + 1);
  if (w.frames < 2)
    throw std::invalid_argument("track window: rows cover fewer than 2 frames from frame " +
                                std::to_string(start_frame));
  for (const auto& [id, type] : types) {
    w.ids.push_back(id);
    w.types.push_back(type);
  }
  const std::size_t n = w.ids.size();
  w.obs.assign(static_cast<std::size_t>(w.frames) * n, TrackWindow::Observation{});
  w.first.assign(n, w.frames);
  w.last.assign(n, -1);
  for (const TrajectoryRow& r : rows) {
    if (r.frame < start_frame || r.frame >= end_frame) continue;
    const std::size_t a =
        static_cast<std::size_t>(std::lower_bound(w.ids.begin(), w.ids.end(), r.id) - w.ids.begin());
    const int k = static_cast<int>(r.frame - start_frame);
    auto& o = w.obs[k * n + a];
    if (o.seen)
      throw std::invalid_argument("track window: agent " + std::to_string(r.id) +
                                  " appears twice in frame " + std::to_string(r.frame));
    o.seen = true;
    o.p = {r.x, r.y};
    o.heading = r.heading;
    o.speed = r.speed;
    w.first[a] = std::min(w.first[a], k);
    w.last[a] = std::max(w.last[a], k);
  }
  std::vector<double> dts;
  for (auto it = frame_time.begin(); std::next(it) != frame_time.end(); ++it) {
    const auto nx = std::next(it);
    const double dt = (nx->second - it->second) / static_cast<double>(nx->first - it->first);
    if (dt > 0 && std::isfinite(dt)) dts.push_back(dt);
  }
  if (dts.empty()) throw std::invalid_argument("track window: the t column gives no frame interval");
  std::sort(dts.begin(), dts.end());
  w.frame_dt = dts[dts.size() / 2];
  return w;
}

LinearAgentModel::LinearAgentModel(std::string name, const double (&matrix)[16])
    : name_(std::move(name)) {
  std::copy(matrix, matrix + 16, a_);
}

LinearAgentModel LinearAgentModel::constantVelocity(double dt) {
  const double a[16] = {1, 0, dt, 0, 0, 1, 0, dt, 0, 0, 1, 0, 0, 0, 0, 1};
  return LinearAgentModel("constant-velocity", a);
}

LinearAgentModel LinearAgentModel::dampedVelocity(double dt, double decay) {
  const double g = 1.0 - decay;
  const double a[16] = {1, 0, dt, 0, 0, 1, 0, dt, 0, 0, g, 0, 0, 0, 0, g};
  return LinearAgentModel("damped-velocity", a);
}

void LinearAgentModel::step(int, const std::vector<int>& agents, const double* x, const double*,
                            double* x_out, double*) {
  for (std::size_t j = 0; j < agents.size(); ++j) {
    const double* s = x + S * j;
    double* o = x_out + S * j;
    for (int r = 0; r < S; ++r)
      o[r] = a_[r * S] * s[0] + a_[r * S + 1] * s[1] + a_[r * S + 2] * s[2] + a_[r * S + 3] * s[3];
  }
}

std::unique_ptr<TransitionModel> LinearAgentModel::clone() const {
  return std::make_unique<LinearAgentModel>(*this);
}

const char* entropyModeName(EntropyMode m) {
  switch (m) {
    case EntropyMode::Joint: return "joint";
    case EntropyMode::AgentCentric: return "agent-centric";
    case EntropyMode::OpenLoop: return "open-loop";
  }
  return "joint";
}

const char* entropyModeLabel(EntropyMode m) {
  switch (m) {
    case EntropyMode::Joint:
      return "joint EnKS-EM entropy (Guy et al. 2012; one shared per-agent Q)";
    case EntropyMode::AgentCentric:
      return "agent-centric EnKS-EM entropy (per-agent Q_j averaged; neighbours replayed from data)";
    case EntropyMode::OpenLoop:
      return "open-loop mode B (d = 2 position drift vs data; not Guy et al.'s metric)";
  }
  return "";
}

EntropyMode parseEntropyMode(const std::string& s) {
  for (EntropyMode m : {EntropyMode::Joint, EntropyMode::AgentCentric, EntropyMode::OpenLoop})
    if (s == entropyModeName(m)) return m;
  throw std::invalid_argument("unknown entropy mode '" + s +
                              "' (expected joint, agent-centric or open-loop)");
}

double gaussianEntropy(const std::vector<double>& q, int d, double floor, bool* hit_floor) {
  if (d <= 0 || q.size() != static_cast<std::size_t>(d * d))
    throw std::invalid_argument("gaussianEntropy: q must hold d*d values");
  const Mat m = Eigen::Map<const Mat>(q.data(), d, d);
  bool finite = m.allFinite();
  if (!finite) return std::numeric_limits<double>::quiet_NaN();
  const Mat sym = 0.5 * (m + m.transpose());
  // Cholesky when comfortably positive definite (exact for the closed forms), else eigenvalues.
  Eigen::LLT<Mat> llt(sym);
  bool clamped = false;
  double logdet = 0.0;
  bool done = false;
  if (llt.info() == Eigen::Success) {
    const Mat& l = llt.matrixLLT();
    double mn = std::numeric_limits<double>::infinity();
    for (int i = 0; i < d; ++i) {
      logdet += 2.0 * std::log(l(i, i));
      mn = std::min(mn, l(i, i) * l(i, i));
    }
    done = mn > 1e3 * floor;
  }
  if (!done) {
    logdet = 0.0;
    Eigen::SelfAdjointEigenSolver<Mat> es(sym, Eigen::EigenvaluesOnly);
    for (int i = 0; i < d; ++i) {
      double ev = es.eigenvalues()(i);
      if (ev < floor) {
        ev = floor;
        clamped = true;
      }
      logdet += std::log(ev);
    }
  }
  if (hit_floor) *hit_floor = clamped;
  return 0.5 * (d * kLn2PiE + logdet);
}

GaussianSampler::GaussianSampler(const std::vector<double>& q, int d) : d_(d), xi_(d) {
  if (d <= 0 || q.size() != static_cast<std::size_t>(d * d))
    throw std::invalid_argument("GaussianSampler: q must hold d*d values");
  const Mat m = Eigen::Map<const Mat>(q.data(), d, d).transpose();
  Eigen::LLT<Mat> llt(m);
  Mat l;
  if (llt.info() == Eigen::Success) {
    l = llt.matrixL();
  } else {
    Eigen::SelfAdjointEigenSolver<Mat> es(0.5 * (m + m.transpose()));
    l = es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  }
  l_.resize(d * d);
  for (int r = 0; r < d; ++r)
    for (int c = 0; c < d; ++c) l_[r * d + c] = l(r, c);
}

void GaussianSampler::sample(std::mt19937_64& rng, std::normal_distribution<double>& normal,
                             double* out) {
  for (int c = 0; c < d_; ++c) xi_[c] = normal(rng);
  for (int r = 0; r < d_; ++r) {
    double v = 0.0;
    for (int c = 0; c < d_; ++c) v += l_[r * d_ + c] * xi_[c];
    out[r] = v;
  }
}

double gaspariCohn(double r, double c) {
  if (!(c > 0)) return r <= 0 ? 1.0 : 0.0;
  const double z = std::fabs(r) / c;
  if (z >= 2.0) return 0.0;
  if (z <= 1.0)
    return (((-0.25 * z + 0.5) * z + 0.625) * z - 5.0 / 3.0) * z * z + 1.0;
  return ((((z / 12.0 - 0.5) * z + 0.625) * z + 5.0 / 3.0) * z - 5.0) * z + 4.0 - 2.0 / (3.0 * z);
}

EntropyResult evaluateEntropy(const TrackWindow& window, const TransitionModel& f,
                              const EntropyOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  validate(window, f, options);
  EntropyResult r;
  r.mode = options.mode;
  r.mode_label = entropyModeLabel(options.mode);
  r.model = f.name();
  r.ensemble_size = options.ensemble_size;
  r.seed = options.seed;
  r.frame_dt = window.frame_dt;
  r.agents = window.agentCount();
  r.frames = window.frames;
  r.d = options.error_dim;
  const Settings s = settingsFrom(window, options);
  switch (options.mode) {
    case EntropyMode::Joint: r = runJoint(window, f, options, s, std::move(r)); break;
    case EntropyMode::AgentCentric: r = runAgentCentric(window, f, options, s, std::move(r)); break;
    case EntropyMode::OpenLoop: r = runOpenLoop(window, f, options, std::move(r)); break;
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace arvo
