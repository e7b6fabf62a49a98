#include "autorvo/fan_space.hpp"

#include <algorithm>
#include <cmath>

namespace arvo {

namespace {

// Gaps narrower than this (rad) are rounding artefacts between touching occlusions.
constexpr double kMinGapAngle = 1e-12;
// Ties between candidate gaps closer than this (rad) go to the right-hand gap.
constexpr double kTieAngle = 1e-9;

void pushFullBlock(const FanFrame& f, int source, std::vector<Occlusion>& out) {
  out.push_back({-f.span, f.span, fanVertex(f, -f.span), fanVertex(f, f.span), source});
}

// Appends [lo, hi] (relative, possibly beyond +-pi) clipped to [-span, span]. The interval is
// shifted by -2pi, 0, +2pi so a wrapped interval contributes every piece that falls in the fan.
void pushClipped(const FanFrame& f, double lo, double hi, Vec2 lo_point, Vec2 hi_point,
                 int source, std::vector<Occlusion>& out) {
  for (int k = -1; k <= 1; ++k) {
    const double l = lo + kTwoPi * k;
    const double h = hi + kTwoPi * k;
    const double L = std::max(l, -f.span);
    const double H = std::min(h, f.span);
    if (L > H) continue;
    out.push_back({L, H, L == l ? lo_point : fanVertex(f, L), H == h ? hi_point : fanVertex(f, H),
                   source});
  }
}

// Relative direction and angular half-width of a disc seen from the apex (apex outside).
struct DiscView {
  double alpha;    // relative angle of the centre
  double beta;     // half-width asin(r / d)
  double tangent;  // apex-to-tangent-point distance sqrt(d^2 - r^2)
};
DiscView viewDisc(const FanFrame& f, const Circle& c) {
  const Vec2 o = c.c - f.apex;
  const double d = norm(o);
  DiscView v;
  v.alpha = wrapAngle(angleOf(o) - f.heading);
  v.beta = std::asin(std::min(1.0, c.r / d));
  v.tangent = std::sqrt(std::max(0.0, d * d - c.r * c.r));
  return v;
}

Vec2 pointAt(const FanFrame& f, double rel, double dist) {
  return f.apex + unitFromAngle(f.heading + rel) * dist;
}

}  // namespace

Vec2 fanVertex(const FanFrame& f, double rel) { return pointAt(f, rel, f.range); }

void addCircleOcclusion(const FanFrame& f, const Circle& c, int source,
                        std::vector<Occlusion>& out) {
  const double d = norm(c.c - f.apex);
  if (d <= c.r) {
    pushFullBlock(f, source, out);
    return;
  }
  if (d - c.r > f.cut) return;
  const DiscView v = viewDisc(f, c);
  pushClipped(f, v.alpha - v.beta, v.alpha + v.beta, pointAt(f, v.alpha - v.beta, v.tangent),
              pointAt(f, v.alpha + v.beta, v.tangent), source, out);
}

void addTupleOcclusion(const FanFrame& f, const Tuple& t, int source, std::vector<Occlusion>& out) {
  const double len = norm(t.b.c - t.a.c);
  if (len <= std::abs(t.a.r - t.b.r)) {  // one disc contains the other (or an isolated circle)
    addCircleOcclusion(f, t.a.r >= t.b.r ? t.a : t.b, source, out);
    return;
  }
  const double sd = signedDistanceToTuple(t, f.apex);
  if (sd <= 0.0) {
    pushFullBlock(f, source, out);
    return;
  }
  if (sd > f.cut) return;
  // A convex set seen from outside spans less than pi: its interval is the angular hull of the
  // two discs' intervals, with b's direction unwrapped next to a's.
  const DiscView va = viewDisc(f, t.a);
  DiscView vb = viewDisc(f, t.b);
  vb.alpha = va.alpha + wrapAngle(vb.alpha - va.alpha);
  const bool lo_a = va.alpha - va.beta <= vb.alpha - vb.beta;
  const bool hi_a = va.alpha + va.beta >= vb.alpha + vb.beta;
  const DiscView& lo_v = lo_a ? va : vb;
  const DiscView& hi_v = hi_a ? va : vb;
  const double lo = lo_v.alpha - lo_v.beta;
  const double hi = hi_v.alpha + hi_v.beta;
  pushClipped(f, lo, hi, pointAt(f, lo, lo_v.tangent), pointAt(f, hi, hi_v.tangent), source, out);
}

void addSegmentOcclusion(const FanFrame& f, Vec2 a, Vec2 b, int source,
                         std::vector<Occlusion>& out) {
  // Clip the segment to the disc |x - apex| <= R.
  const double R = std::min(f.range, f.cut);
  const Vec2 e = b - a;
  const Vec2 r0 = a - f.apex;
  const double qa = dot(e, e);
  if (qa <= 0.0) return;  // a point casts no angular interval
  const double qb = 2.0 * dot(r0, e);
  const double qc = dot(r0, r0) - R * R;
  const double disc = qb * qb - 4.0 * qa * qc;
  if (disc < 0.0) return;
  const double root = std::sqrt(disc);
  const double s_lo = std::max(0.0, (-qb - root) / (2.0 * qa));
  const double s_hi = std::min(1.0, (-qb + root) / (2.0 * qa));
  if (s_lo > s_hi) return;
  const Vec2 p = a + e * s_lo;
  const Vec2 q = a + e * s_hi;
  if (pointSegmentDistance(f.apex, p, q) < 1e-9) {
    pushFullBlock(f, source, out);
    return;
  }
  const double ap = wrapAngle(angleOf(p - f.apex) - f.heading);
  const double delta = wrapAngle(angleOf(q - f.apex) - angleOf(p - f.apex));
  if (delta >= 0.0)
    pushClipped(f, ap, ap + delta, p, q, source, out);
  else
    pushClipped(f, ap + delta, ap, q, p, source, out);
}

void addShapeOcclusions(const FanFrame& f, const PlacedShape& s, int source,
                        std::vector<Occlusion>& out) {
  for (const Tuple& t : s.tuples) addTupleOcclusion(f, t, source, out);
}

void addPolygonOcclusions(const FanFrame& f, const Polygon& poly, int source,
                          std::vector<Occlusion>& out) {
  const std::size_t n = poly.vertices.size();
  if (n < 2) return;
  if (n >= 3 && pointInPolygon(poly, f.apex)) {
    pushFullBlock(f, source, out);
    return;
  }
  const std::size_t edges = n >= 3 ? n : 1;
  for (std::size_t k = 0; k < edges; ++k)
    addSegmentOcclusion(f, poly.vertices[k], poly.vertices[(k + 1) % n], source, out);
}

void buildFanGaps(const FanFrame& f, std::vector<Occlusion>& occ, double free_width,
                  std::vector<FanGap>& gaps) {
  gaps.clear();
  // Total order (points last) so the merge does not depend on insertion order.
  std::sort(occ.begin(), occ.end(), [](const Occlusion& x, const Occlusion& y) {
    if (x.lo != y.lo) return x.lo < y.lo;
    if (x.hi != y.hi) return x.hi < y.hi;
    if (x.source != y.source) return x.source < y.source;
    if (x.lo_point.x != y.lo_point.x) return x.lo_point.x < y.lo_point.x;
    if (x.lo_point.y != y.lo_point.y) return x.lo_point.y < y.lo_point.y;
    if (x.hi_point.x != y.hi_point.x) return x.hi_point.x < y.hi_point.x;
    return x.hi_point.y < y.hi_point.y;
  });
  std::size_t merged = 0;
  for (std::size_t k = 0; k < occ.size(); ++k) {
    if (merged > 0 && occ[k].lo <= occ[merged - 1].hi) {
      Occlusion& cur = occ[merged - 1];
      if (occ[k].hi > cur.hi) {
        cur.hi = occ[k].hi;
        cur.hi_point = occ[k].hi_point;
      }
    } else {
      occ[merged++] = occ[k];
    }
  }
  occ.resize(merged);

  auto emit = [&](double lo, Vec2 lo_point, bool lo_limit, double hi, Vec2 hi_point,
                  bool hi_limit) {
    if (hi - lo <= kMinGapAngle) return;
    FanGap g;
    g.lo = lo;
    g.hi = hi;
    g.lo_point = lo_point;
    g.hi_point = hi_point;
    g.lo_limit = lo_limit;
    g.hi_limit = hi_limit;
    // w1 + w2: distances of the two boundary points from the bisector line through the apex.
    const Vec2 u = unitFromAngle(f.heading + 0.5 * (lo + hi));
    g.width = std::abs(cross(u, lo_point - f.apex)) + std::abs(cross(u, hi_point - f.apex));
    g.free = g.width > free_width;
    gaps.push_back(g);
  };

  double prev = -f.span;
  Vec2 prev_point = fanVertex(f, -f.span);
  bool prev_limit = true;
  for (const Occlusion& o : occ) {
    if (o.lo > prev) emit(prev, prev_point, prev_limit, o.lo, o.lo_point, false);
    if (o.hi > prev || prev_limit) {
      prev = std::max(prev, o.hi);
      prev_point = o.hi_point;
      prev_limit = false;
    }
  }
  emit(prev, prev_point, prev_limit, f.span, fanVertex(f, f.span), true);
}

int gapContaining(const std::vector<FanGap>& gaps, double rel) {
  for (std::size_t k = 0; k < gaps.size(); ++k)
    if (gaps[k].lo <= rel && rel <= gaps[k].hi) return static_cast<int>(k);
  return -1;
}

namespace {

// Perpendicular distance from the ray apex + s dir(rel) to a side's boundary point, seen at
// angular offset `delta` (>= 0) from the ray; beyond a right angle the point is behind the apex
// side of the ray, so the distance to the apex itself counts.
double sideClearance(const FanFrame& f, Vec2 point, double delta) {
  const double dist = norm(point - f.apex);
  return delta >= 0.5 * kPi ? dist : dist * std::sin(std::max(0.0, delta));
}

// Rotation away from a side that puts its boundary point at half_width from the ray.
double entryTurn(const FanFrame& f, Vec2 point, double half_width) {
  const double dist = norm(point - f.apex);
  return dist > half_width ? std::asin(half_width / dist) : 0.5 * kPi;
}

}  // namespace

bool fitsInGap(const FanFrame& f, const FanGap& g, double rel, double agent_width) {
  const double half = 0.5 * agent_width;
  const bool lo_ok = g.lo_limit || sideClearance(f, g.lo_point, rel - g.lo) >= half;
  const bool hi_ok = g.hi_limit || sideClearance(f, g.hi_point, g.hi - rel) >= half;
  return lo_ok && hi_ok;
}

bool goalDirectionFree(const FanFrame& f, const std::vector<FanGap>& gaps, double goal_rel,
                       double agent_width) {
  const double goal_c = std::clamp(goal_rel, -f.span, f.span);
  const int g = gapContaining(gaps, goal_c);
  if (g < 0) return false;
  const FanGap& gap = gaps[static_cast<std::size_t>(g)];
  return gap.free && fitsInGap(f, gap, goal_c, agent_width);
}

PreferredDirection choosePreferredDirection(const FanFrame& f, const std::vector<FanGap>& gaps,
                                            double goal_rel, double agent_width,
                                            double right_bias) {
  PreferredDirection out;
  out.rel = goal_rel;
  const double goal_c = std::clamp(goal_rel, -f.span, f.span);
  const int containing = gapContaining(gaps, goal_c);
  if (goalDirectionFree(f, gaps, goal_rel, agent_width)) {
    out.goal_free = true;
    out.gap = containing;
    return out;
  }
  // Nearest free gap; iterating right to left and replacing only when strictly nearer keeps the
  // right-hand gap on ties.
  int best = -1;
  double best_dist = 0.0;
  for (std::size_t k = 0; k < gaps.size(); ++k) {
    if (!gaps[k].free) continue;
    // Gaps to the left of the goal direction pay the keep-right bias.
    const double d = goal_c < gaps[k].lo ? gaps[k].lo - goal_c + std::max(0.0, right_bias)
                                         : (goal_c > gaps[k].hi ? goal_c - gaps[k].hi : 0.0);
    if (best < 0 || d < best_dist - kTieAngle) {
      best = static_cast<int>(k);
      best_dist = d;
    }
  }
  if (best < 0) return out;  // nothing free: keep the goal direction

  const FanGap& g = gaps[static_cast<std::size_t>(best)];
  const double mid = 0.5 * (g.lo + g.hi);
  const double half_width = 0.5 * agent_width;
  if (best == containing) {
    // The goal's own gap is free but too tight at the goal direction: move off the side(s) it
    // is too close to, by the least rotation that fits (the bisector if both are too close).
    const bool lo_tight = !g.lo_limit && sideClearance(f, g.lo_point, goal_c - g.lo) < half_width;
    const bool hi_tight = !g.hi_limit && sideClearance(f, g.hi_point, g.hi - goal_c) < half_width;
    if (lo_tight && hi_tight)
      out.rel = mid;
    else if (lo_tight)
      out.rel = std::min(g.lo + entryTurn(f, g.lo_point, half_width), mid);
    else
      out.rel = std::max(g.hi - entryTurn(f, g.hi_point, half_width), mid);
  } else if (g.hi <= goal_c) {
    // Gap to the right of the goal direction: enter past its left side, rotating clockwise.
    out.rel = std::max(g.hi - entryTurn(f, g.hi_point, half_width), mid);
  } else {
    out.rel = std::min(g.lo + entryTurn(f, g.lo_point, half_width), mid);
  }
  out.detour = true;
  out.gap = best;
  return out;
}

}  // namespace arvo
