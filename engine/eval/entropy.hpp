// The Entropy metric (Guy et al. 2012; spec docs: autorvo-spec.md section 1, docs/entropy.md):
// how well a one-frame transition function f explains real tracks. The tracks are treated as
// f plus Gaussian prediction error q ~ N(0, Q) per agent and frame; EM (stochastic ensemble
// Kalman smoother E-step, zero-mean maximum-likelihood M-step) estimates Q, and the metric is
// the differential entropy H = 1/2 ln((2 pi e)^d det Q) of one agent's one-frame error.
//
// Independent of any simulator: f is a TransitionModel over the joint state of the agents alive
// in a frame, each agent carrying (x, y, vx, vy) = footprint centre and its velocity in the data
// units. engine/eval/entropy_sim.hpp turns the simulator into a TransitionModel.
#pragma once
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "engine/data/trajectory_csv.hpp"
#include "engine/core/vec2.hpp"

namespace arvo {

/// Per-agent estimated state: (x, y, vx, vy) in data units (m, m/s unless length_scale != 1).
constexpr int kEntropyStateDim = 4;

/// Real tracks over consecutive frames k = 0..frames-1, indexed by agent a (ascending id).
struct TrackWindow {
  struct Observation {
    bool seen = false;     ///< tracked in this frame
    Vec2 p;                ///< footprint centre (data units)
    double heading = 0.0;  ///< rad, from the data (used only to orient stationary agents)
    double speed = 0.0;    ///< data units per second, from the data
  };
  double frame_dt = 1.0 / 30.0;   ///< s between frames (> 0), from the t column
  std::int64_t first_frame = 0;   ///< data frame number of k = 0
  int frames = 0;                 ///< K + 1 (>= 2)
  std::vector<AgentId> ids;       ///< ascending
  std::vector<std::string> types; ///< agent type names, per agent
  std::vector<int> first, last;   ///< first / last k with an observation, per agent
  std::vector<Observation> obs;   ///< frames x agents, row-major: obs[k * agentCount() + a]

  std::size_t agentCount() const { return ids.size(); }
  const Observation& at(int k, std::size_t a) const { return obs[k * ids.size() + a]; }
  /// Between first and last observation (gaps inside are predicted through).
  bool alive(int k, std::size_t a) const { return k >= first[a] && k <= last[a]; }
};

/// Collects rows of frames [start_frame, start_frame + frames) into a window. frame_dt is the
/// median of (t difference / frame difference) over consecutive observations of each agent.
/// Throws std::invalid_argument when fewer than 2 frames have rows, an (id, frame) pair repeats
/// or the rows give no usable frame interval.
TrackWindow makeTrackWindow(const std::vector<TrajectoryRow>& rows, std::int64_t start_frame,
                            int frames);

/// The simulator (or a toy model) as a deterministic one-frame transition x_{k+1} = f(x_k).
class TransitionModel {
 public:
  virtual ~TransitionModel() = default;
  virtual std::string name() const = 0;
  /// Doubles of per-agent memory f carries besides the estimated state (heading, steering,
  /// held controls...). Noise and Kalman updates never touch it; f reconciles it with the
  /// (possibly updated) state it receives.
  virtual int auxDim() const { return 0; }
  /// Memory of agent `agent` entering at frame k with mean state `mean` (4 doubles).
  virtual void initAux(std::size_t agent, int k, const double* mean, double* aux) const {
    (void)agent, (void)k, (void)mean, (void)aux;
  }
  /// Advances frame k -> k + 1. `agents`: window agent indices (ascending) present at frame k;
  /// x / x_out: 4 doubles per listed agent; aux / aux_out: auxDim() doubles per listed agent.
  /// Must be deterministic. Called from one thread per instance (see clone()).
  virtual void step(int k, const std::vector<int>& agents, const double* x, const double* aux,
                    double* x_out, double* aux_out) = 0;
  /// An independent instance with the same behaviour, for another worker thread.
  virtual std::unique_ptr<TransitionModel> clone() const = 0;
};

/// Toy transition: the same 4x4 linear map per agent, no interaction (tests, benchmarks).
class LinearAgentModel : public TransitionModel {
 public:
  LinearAgentModel(std::string name, const double (&matrix)[16]);  ///< row-major
  /// x' = x + dt v, v' = v.
  static LinearAgentModel constantVelocity(double dt);
  /// x' = x + dt v, v' = (1 - decay) v  (decay 0.05 = the spec's deliberately wrong model).
  static LinearAgentModel dampedVelocity(double dt, double decay);
  std::string name() const override { return name_; }
  void step(int k, const std::vector<int>& agents, const double* x, const double* aux,
            double* x_out, double* aux_out) override;
  std::unique_ptr<TransitionModel> clone() const override;

 private:
  std::string name_;
  double a_[16];
};

/// Which estimator (all reported with their label; only Joint is Guy et al.'s metric).
enum class EntropyMode {
  Joint,         ///< spec 1.5-1.9 option 2: one EnKS-EM over the joint state of all agents
  AgentCentric,  ///< spec 1.9 option 3: EnKS-EM per agent, neighbours replayed from the data
  OpenLoop,      ///< spec 1.10 "mode B": open-loop simulation vs data, d = 2 (not Guy's metric)
};
const char* entropyModeName(EntropyMode m);   ///< "joint" | "agent-centric" | "open-loop"
const char* entropyModeLabel(EntropyMode m);  ///< one-line description for reports
/// Parses entropyModeName() spellings; throws std::invalid_argument otherwise.
EntropyMode parseEntropyMode(const std::string& s);

enum class Localisation {
  None,         ///< full sample covariances
  PerAgent,     ///< an agent's state sees only its own observation
  GaspariCohn,  ///< Gaspari-Cohn taper of the distance between the two agents (spec 1.5)
};

/// Metric settings. Lengths are given in metres and multiplied by length_scale.
struct EntropyOptions {
  EntropyMode mode = EntropyMode::Joint;
  int error_dim = 4;            ///< d: 4 = position and velocity (default), 2 = position only
  int ensemble_size = 100;      ///< m >= 2
  int max_iterations = 15;      ///< I_max >= 1 EM iterations
  double tolerance = 1e-3;      ///< nats: stop once |H(Q^it) - H(Q^it-1)| < tolerance
  double sigma_z = 0.10;        ///< m: observation noise std per coordinate (R = sigma_z^2 I)
  double sigma_v0 = 0.5;        ///< m/s: initial velocity spread of an entering agent
  int smoother_lag = -1;        ///< frames a new observation reaches back; -1 = whole window,
                                ///< 0 = filter only (SteerSuite)
  Localisation localisation = Localisation::GaspariCohn;
  double halfwidth_pedestrian = 5.0;  ///< m: Gaspari-Cohn half-width c (support 2c)
  double halfwidth_vehicle = 10.0;    ///< m: used for every type not in pedestrian_types
  std::vector<std::string> pedestrian_types{"pedestrian"};
  double length_scale = 1.0;    ///< data length unit per metre (100 for centimetres)
  std::vector<double> initial_q;  ///< d x d row-major Q^0; empty = spec 1.7 rule from the data
  std::uint64_t seed = 1;       ///< all randomness comes from std::mt19937_64(seed)
  /// Same random numbers in every EM iteration, so EM is a deterministic fixed-point map.
  bool common_random_numbers = true;
  int threads = 0;              ///< workers evaluating f; 0 = hardware threads. Results do not
                                ///< depend on it.
  bool keep_moments = false;    ///< store the last E-step's smoothed means and covariances
};

struct AgentEntropy {
  AgentId id = 0;
  std::string type;
  double entropy = 0.0;   ///< nats: H of this agent's own residual second moment Q_j
  long pairs = 0;         ///< transitions (k, k+1) of this agent in the M-step (per member)
};

/// Smoothed ensemble moments of one agent in one frame (keep_moments).
struct SmoothedMoment {
  int k = 0;
  std::size_t agent = 0;  ///< window agent index
  double mean[4];         ///< (x, y, vx, vy)
  double cov[16];         ///< row-major 4x4
};

/// One open-loop displacement error: agent (window index) at frame k (data units).
struct OpenLoopError {
  int agent = 0;
  int k = 0;
  double error = 0.0;
};

struct EntropyResult {
  EntropyMode mode = EntropyMode::Joint;
  std::string mode_label;
  std::string model;          ///< TransitionModel::name()
  double entropy = 0.0;       ///< nats, per agent and frame: 1/2 ln((2 pi e)^d det Q)
  double entropy_bits = 0.0;  ///< entropy / ln 2
  int d = 4;
  std::vector<double> q;      ///< final Q, d x d row-major (data units^2 per frame)
  bool hit_floor = false;     ///< an eigenvalue of Q was clamped to 1e-12 (length_scale^2)
  std::vector<AgentEntropy> per_agent;
  int iterations = 0;         ///< EM iterations run
  bool converged = false;     ///< stopped by the tolerance before max_iterations
  std::vector<double> entropy_trace;   ///< H(Q^0), H(Q^1), ..., one per EM iteration + 1
  /// Per EM iteration: ensemble-filter estimate of ln p(z_1..K | Q) (nats).
  std::vector<double> log_likelihood;
  long residual_pairs = 0;    ///< sum over k of |A_k and A_k+1| used by the M-step
  int ensemble_size = 0;
  std::uint64_t seed = 0;
  double frame_dt = 0.0;      ///< s
  std::size_t agents = 0;
  int frames = 0;
  double ade = 0.0, fde = 0.0;  ///< open-loop only: mean / final displacement error (data units)
  /// Open-loop only: every error that ADE averages, in frame order (evaluate --diagnose).
  std::vector<OpenLoopError> open_loop_errors;
  double seconds = 0.0;       ///< wall time (informational only)
  std::vector<SmoothedMoment> moments;  ///< keep_moments only
};

/// Evaluates f on the window. Throws std::invalid_argument on bad options.
EntropyResult evaluateEntropy(const TrackWindow& window, const TransitionModel& f,
                              const EntropyOptions& options);

/// H = 1/2 ln((2 pi e)^d det Q) for a symmetric d x d row-major Q; eigenvalues below `floor`
/// are clamped to it (and *hit_floor set). Nats.
double gaussianEntropy(const std::vector<double>& q, int d, double floor = 1e-12,
                       bool* hit_floor = nullptr);

/// Draws zero-mean Gaussian vectors with covariance Q (symmetric positive semi-definite): L xi
/// with the Cholesky factor L (an eigen square root when Q is only semi-definite). The E-step
/// draws its process noise with it.
class GaussianSampler {
 public:
  GaussianSampler(const std::vector<double>& q, int d);  ///< q: d x d row-major
  int dim() const { return d_; }
  /// Writes one sample (d doubles) to out, drawing d standard normals from `normal`.
  void sample(std::mt19937_64& rng, std::normal_distribution<double>& normal, double* out);
  /// Same with the sampler's own normal distribution.
  void sample(std::mt19937_64& rng, double* out) { sample(rng, normal_, out); }

 private:
  int d_;
  std::vector<double> l_;  ///< d x d row-major factor, Q = L L^T
  std::normal_distribution<double> normal_;
  std::vector<double> xi_;
};

/// Gaspari-Cohn fifth-order taper of distance r with half-width c: 1 at r = 0, 0 for r >= 2c.
double gaspariCohn(double r, double c);

}  // namespace arvo
