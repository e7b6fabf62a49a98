// CND baseline (spec 2.6): CTMAT shapes, no dynamics, holonomic velocities chosen by sampling
// velocity obstacles built from the exact CTMAT Minkowski sums (a "sampling VO" in the style of
// the original RVO library). See docs/baselines.md for every choice made here.
#pragma once
#include <cstddef>
#include <memory>
#include <vector>

#include "engine/core/geometry.hpp"
#include "engine/core/params.hpp"
#include "engine/core/world.hpp"

namespace arvo {

/// Everything the sampler needs besides the shapes.
struct CndSettings {
  double time_horizon = 2.0;           ///< tau for agents (s), > 0: TTC <= tau rejects
  double obstacle_time_horizon = 1.0;  ///< tau for static obstacles (s), > 0
  double time_step = 0.1;              ///< time a velocity is held (s), > 0 (overlap escape test)
  double max_speed = 2.0;              ///< largest sampled speed (m/s), >= 0
  int directions = 16;                 ///< headings sampled, >= 1, evenly spaced from v_pref's
  int speeds = 6;                      ///< speeds per heading, >= 1: max_speed (k / speeds)^2
  double ttc_weight = 0.1;             ///< m: cost = |v - v_pref| + ttc_weight / TTC_min
  bool reciprocal = true;              ///< agents: test 2v - v_A - v_B (RVO) instead of v - v_B
  /// Largest heading change per decision (rad); < 0 or >= pi: any heading. The world turns a
  /// holonomic agent to face its velocity at once, so this limits the sampled directions to
  /// [theta - max_turn, theta + max_turn] (spec 2.6's "rotate at most omega_max dt").
  double max_turn = -1.0;
};

/// Another body the agent must avoid: an agent's placed CTMAT moving at constant velocity, or a
/// static obstacle given as a placed shape of zero-radius segment tuples.
struct CndBody {
  const PlacedShape* shape = nullptr;
  Vec2 velocity;           ///< m/s (ignored when is_static)
  bool is_static = false;  ///< obstacle: own horizon, never reciprocal
};

/// One evaluated candidate (for tests and inspection).
struct CndCandidate {
  Vec2 velocity;         ///< m/s
  /// Smallest time to collision over the bodies (s), +inf if none. Exact up to the horizon;
  /// beyond it a lower bound may stand in (bounding-circle gap / relative speed).
  double min_ttc = 0.0;
  bool safe = false;     ///< every body's TTC exceeds its horizon
  double cost = 0.0;     ///< |v - v_pref| + ttc_weight / min_ttc (+inf when min_ttc == 0)
};

/// Optional record of a decision.
struct CndTrace {
  std::vector<CndCandidate> candidates;  ///< zero, v_pref (if non-zero), then the grid
  int chosen = -1;                       ///< index into candidates
  bool fallback = false;                 ///< no safe candidate: the least urgent one was taken
};

/// Reusable buffers for cndVelocity (no allocation once warm).
struct CndScratch {
  PlacedShape placed;
  std::vector<MinkowskiSum> sums;
  std::vector<double> origin_distance;
  std::vector<double> bound_gap;
  std::vector<unsigned char> overlapping_now;  ///< per body: overlapping at the current heading
  std::vector<double> distance_now;            ///< per body: signed distance at that heading (m)
};

/// The Minkowski sum B (+) (-A) exactly as minkowskiSum() builds it, into reused storage.
void minkowskiSumInto(const PlacedShape& a, const PlacedShape& b, MinkowskiSum& out);

/// Time until the agent, moving with relative velocity w, first touches the body whose
/// Minkowski sum with the agent is `sum` (s): 0 if overlapping, +inf if never.
double cndTimeToCollision(const MinkowskiSum& sum, Vec2 w);

/// Chooses the agent's velocity. The agent's body-frame shape is placed at (pose.p, heading of
/// the candidate) for each sampled heading, because the world turns a holonomic agent to face
/// its velocity; the zero candidate keeps the current heading. A heading that would create an
/// overlap is rejected; an overlap present now only accepts velocities that shrink it within
/// time_step. Candidates: zero, v_pref (if non-zero, clipped to max_speed), then
/// `directions` x `speeds` (heading k = angle(v_pref) + 2 pi k / directions). With a turn
/// limit, v_pref's direction is clamped into the window, the directions span the window
/// evenly, ends included, and each heading also gets a creeping speed (1 % of max_speed) first
/// so a stopped agent can still turn away. Among safe candidates the
/// cheapest wins (first on ties). If none is safe, candidates rank by: the smallest gain in
/// signed distance over the bodies they overlap (largest first), then min over bodies of
/// TTC / horizon (largest first), then cost.
Vec2 cndVelocity(const CtmatShape& body_shape, const Pose& pose, Vec2 current_velocity,
                 Vec2 preferred_velocity, const CndSettings& settings, const CndBody* bodies,
                 std::size_t body_count, CndScratch& scratch, CndTrace* trace = nullptr);

/// Replaces `out` by the edges of `poly` that come within `range` of `centre`, as zero-radius
/// tuples, with a bounding circle over them. Returns false (and leaves out empty) if none do.
bool obstacleEdgesShape(const Polygon& poly, Vec2 centre, double range, PlacedShape& out);

/// Parameter table entries "cnd.*".
std::vector<ParamSpec> cndParamSpecs();
/// The "cnd" method: holonomic velocities from CTMAT velocity-obstacle sampling.
std::unique_ptr<Method> makeCnd();

}  // namespace arvo
