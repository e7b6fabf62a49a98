// CTMAT geometry kernels (autorvo-spec.md section 2). Closed forms only: no iteration, no allocation
// in the per-query functions. Derivations and measured accuracy: docs/geometry.md.
#include "engine/core/geometry.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace arvo {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool circleInAnyEdge(const CtmatShape& shape, int index) {
  for (const auto& e : shape.edges) {
    if (e.first == index || e.second == index) return true;
  }
  return false;
}

std::size_t tupleCount(const CtmatShape& shape) {
  std::size_t count = shape.edges.size();
  for (int i = 0; i < static_cast<int>(shape.circles.size()); ++i) {
    if (!circleInAnyEdge(shape, i)) ++count;
  }
  return count;
}

/// A disc containing the whole tuple: centred on the axis midpoint (used by the broad phases).
Circle tupleBound(const Tuple& t) {
  return {(t.a.c + t.b.c) * 0.5, 0.5 * norm(t.b.c - t.a.c) + std::max(t.a.r, t.b.r)};
}

/// Lower bound of the gap between anything inside two discs (may be negative).
double boundGap(const Circle& p, const Circle& q) { return norm(q.c - p.c) - p.r - q.r; }

/// Support function of a hull of discs translated by -x: max_k ((c_k - x)·u + r_k).
double hullSupport(const Circle* discs, std::size_t n, Vec2 x, Vec2 u) {
  double h = -kInf;
  for (std::size_t k = 0; k < n; ++k) h = std::max(h, dot(discs[k].c - x, u) + discs[k].r);
  return h;
}

/// Calls visit(u) for every candidate minimiser u of the support function on the unit circle
/// (spec 2.5 "general convex S"): the single-disc minima and the two-disc tie directions.
/// visit returns false to stop early.
template <class Visit>
void forEachSupportCandidate(const Circle* discs, std::size_t n, Vec2 x, Visit&& visit) {
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 o = discs[k].c - x;
    const double len = norm(o);
    // A disc centred on x has a constant support term: any direction is a candidate for it.
    if (!visit(len > 0.0 ? o * (-1.0 / len) : Vec2{1.0, 0.0})) return;
  }
  for (std::size_t k = 0; k < n; ++k) {
    for (std::size_t l = k + 1; l < n; ++l) {
      // Ties: (o_k - o_l)·u = r_l - r_k.
      const Vec2 d = discs[k].c - discs[l].c;
      const double len = norm(d);
      if (len == 0.0) continue;  // concentric: one term dominates everywhere, no crossing
      const double q = (discs[l].r - discs[k].r) / len;
      if (std::abs(q) > 1.0) continue;
      const Vec2 dh = d / len;
      const double side = std::sqrt(std::max(0.0, 1.0 - q * q));
      if (!visit(dh * q + perp(dh) * side)) return;
      if (!visit(dh * q - perp(dh) * side)) return;
    }
  }
}

/// True when x lies in the closed hull of the discs (min over directions of the support >= 0).
/// Stops at the first direction that separates, which is the common outside case.
bool hullContains(const Circle* discs, std::size_t n, Vec2 x) {
  if (n == 0) return false;
  bool inside = true;
  forEachSupportCandidate(discs, n, x, [&](Vec2 u) {
    if (hullSupport(discs, n, x, u) < 0.0) inside = false;
    return inside;
  });
  return inside;
}

/// Smallest s >= 0 with s*w on the circle boundary, for the origin outside the disc; +inf if none.
double rayDiscHit(const Circle& disc, Vec2 w, double wSq) {
  const double half_b = dot(w, disc.c);
  const double c = normSq(disc.c) - disc.r * disc.r;
  if (half_b <= 0.0 || c < 0.0) return kInf;  // disc behind the ray (origin-inside handled earlier)
  const double disc_q = half_b * half_b - wSq * c;
  if (disc_q < 0.0) return kInf;
  return c / (half_b + std::sqrt(disc_q));  // smaller root, cancellation-free form
}

/// Smallest s >= 0 with s*w on the closed segment [p0, p1]; +inf if none (parallel counts as none:
/// the end discs catch those hits).
double raySegmentHit(Vec2 p0, Vec2 p1, Vec2 w) {
  const Vec2 d = p1 - p0;
  const double den = cross(w, d);
  if (den == 0.0) return kInf;
  const double s = cross(p0, d) / den;
  const double t = cross(p0, w) / den;
  return (s >= 0.0 && t >= 0.0 && t <= 1.0) ? s : kInf;
}

/// Ray entry into one hull of discs whose interior does not contain the origin.
double rayEntryHull(const Circle* discs, std::size_t n, Vec2 w, double wSq) {
  double best = kInf;
  for (std::size_t k = 0; k < n; ++k) best = std::min(best, rayDiscHit(discs[k], w, wSq));
  for (std::size_t k = 0; k < n; ++k) {
    for (std::size_t l = k + 1; l < n; ++l) {
      const Vec2 d = discs[l].c - discs[k].c;
      const double len = norm(d);
      if (len <= std::abs(discs[k].r - discs[l].r)) continue;  // one disc contains the other
      const Vec2 u = d / len;
      const double sin_b = (discs[k].r - discs[l].r) / len;
      const double cos_b = std::sqrt(std::max(0.0, 1.0 - sin_b * sin_b));
      for (const double side : {1.0, -1.0}) {
        const Vec2 normal = u * sin_b + perp(u) * (side * cos_b);
        best = std::min(best, raySegmentHit(discs[k].c + normal * discs[k].r,
                                            discs[l].c + normal * discs[l].r, w));
      }
    }
  }
  return best;
}

double orientation(Vec2 a, Vec2 b, Vec2 c) { return cross(b - a, c - a); }

/// c is inside the bounding box of [a, b] (used only when a, b, c are collinear).
bool withinBox(Vec2 a, Vec2 b, Vec2 c) {
  return std::min(a.x, b.x) <= c.x && c.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= c.y &&
         c.y <= std::max(a.y, b.y);
}

std::size_t polygonEdgeCount(const Polygon& poly) {
  const std::size_t n = poly.vertices.size();
  return n >= 3 ? n : (n == 2 ? 1 : 0);
}

Tuple polygonEdge(const Polygon& poly, std::size_t i) {
  const std::size_t n = poly.vertices.size();
  return {{poly.vertices[i], 0.0}, {poly.vertices[(i + 1) % n], 0.0}};
}

}  // namespace

std::vector<Tuple> CtmatShape::tuples() const {
  std::vector<Tuple> out;
  out.reserve(tupleCount(*this));
  for (const auto& e : edges) {
    assert(e.first >= 0 && e.first < static_cast<int>(circles.size()));
    assert(e.second >= 0 && e.second < static_cast<int>(circles.size()));
    out.push_back({circles[e.first], circles[e.second]});
  }
  for (int i = 0; i < static_cast<int>(circles.size()); ++i) {
    if (!circleInAnyEdge(*this, i)) out.push_back({circles[i], circles[i]});
  }
  return out;
}

Circle CtmatShape::boundingCircle() const {
  if (circles.empty()) return {};
  Vec2 lo = circles[0].c, hi = circles[0].c;
  for (const auto& c : circles) {
    lo = {std::min(lo.x, c.c.x), std::min(lo.y, c.c.y)};
    hi = {std::max(hi.x, c.c.x), std::max(hi.y, c.c.y)};
  }
  const Vec2 centre = (lo + hi) * 0.5;
  double radius = 0.0;
  for (const auto& c : circles) radius = std::max(radius, norm(c.c - centre) + c.r);
  return {centre, radius};
}

PlacedShape placeShape(const CtmatShape& shape, const Pose& pose) {
  PlacedShape out;
  placeShapeInto(shape, pose, out);
  return out;
}

void placeShapeInto(const CtmatShape& shape, const Pose& pose, PlacedShape& out,
                    const Vec2* heading, const Circle* body_bound) {
  out.tuples.resize(tupleCount(shape));  // no reallocation once the capacity is there
  // pose.apply per circle, with cos and sin taken once (the same operations, so the same bits).
  const Vec2 u = heading != nullptr ? *heading : unitFromAngle(pose.theta);
  const double cos_t = u.x, sin_t = u.y;
  out.theta = pose.theta;
  out.heading = u;
  const auto apply = [&](Vec2 b) {
    return pose.p + Vec2{cos_t * b.x - sin_t * b.y, sin_t * b.x + cos_t * b.y};
  };
  const auto place = [&](const Circle& c) { return Circle{apply(c.c), c.r}; };
  std::size_t next = 0;
  for (const auto& e : shape.edges) {
    assert(e.first >= 0 && e.first < static_cast<int>(shape.circles.size()));
    assert(e.second >= 0 && e.second < static_cast<int>(shape.circles.size()));
    out.tuples[next++] = {place(shape.circles[e.first]), place(shape.circles[e.second])};
  }
  for (int i = 0; i < static_cast<int>(shape.circles.size()); ++i) {
    if (circleInAnyEdge(shape, i)) continue;
    const Circle c = place(shape.circles[i]);
    out.tuples[next++] = {c, c};
  }
  const Circle bound = body_bound != nullptr ? *body_bound : shape.boundingCircle();
  out.bound = {apply(bound.c), bound.r};
}

double signedDistanceToTuple(const Tuple& t, Vec2 x) {
  const Vec2 axis = t.b.c - t.a.c;
  const double len = norm(axis);
  const double r1 = t.a.r, r2 = t.b.r;
  if (len <= std::abs(r1 - r2)) {  // one disc contains the other (also zero-length tuples)
    const Circle& big = r1 >= r2 ? t.a : t.b;
    return norm(x - big.c) - big.r;
  }
  const Vec2 u = axis / len;
  const Vec2 rel = x - t.a.c;
  const double a = dot(rel, u);
  const double b = std::abs(cross(u, rel));
  const double sin_b = (r1 - r2) / len;
  const double cos_b = std::sqrt(std::max(0.0, 1.0 - sin_b * sin_b));
  const double k = a * cos_b - b * sin_b;  // position along the tangent line
  if (k < 0.0) return std::hypot(a, b) - r1;
  if (k > len * cos_b) return std::hypot(a - len, b) - r2;
  return a * sin_b + b * cos_b - r1;
}

double tupleSeparation(const Tuple& p, const Tuple& q) {
  const double d = std::min(
      std::min(signedDistanceToTuple(p, q.a.c) - q.a.r, signedDistanceToTuple(p, q.b.c) - q.b.r),
      std::min(signedDistanceToTuple(q, p.a.c) - p.a.r, signedDistanceToTuple(q, p.b.c) - p.b.r));
  if (!segmentsIntersect(p.a.c, p.b.c, q.a.c, q.b.c)) return d;
  // Axes cross: the tuples overlap. Report min(d, F at the crossing), which is <= 0; for parallel
  // (collinear) axes an end point lies on the other axis, so d <= 0 already.
  const Vec2 dp = p.b.c - p.a.c, dq = q.b.c - q.a.c;
  const double den = cross(dp, dq);
  if (den == 0.0) return std::min(d, 0.0);
  const Vec2 r = q.a.c - p.a.c;
  const double s = std::clamp(cross(r, dq) / den, 0.0, 1.0);
  const double t = std::clamp(cross(r, dp) / den, 0.0, 1.0);
  const double crossing = -(p.a.r + s * (p.b.r - p.a.r)) - (q.a.r + t * (q.b.r - q.a.r));
  return std::min(d, crossing);
}

double hullOfDiscsSignedDistance(const Circle* discs, std::size_t n, Vec2 x) {
  if (n == 0) return kInf;
  double min_support = kInf;
  forEachSupportCandidate(discs, n, x, [&](Vec2 u) {
    min_support = std::min(min_support, hullSupport(discs, n, x, u));
    return true;
  });
  return -min_support;
}

namespace {
/// The 4 discs of Q (+) (-P) (spec 2.4b), in the order used by MinkowskiSum pieces.
std::array<Circle, 4> tuplePairDiscs(const Tuple& p, const Tuple& q) {
  return {Circle{q.a.c - p.a.c, q.a.r + p.a.r}, Circle{q.b.c - p.a.c, q.b.r + p.a.r},
          Circle{q.a.c - p.b.c, q.a.r + p.b.r}, Circle{q.b.c - p.b.c, q.b.r + p.b.r}};
}
}  // namespace

double tupleSignedDistance(const Tuple& p, const Tuple& q) {
  const double gap = tupleSeparation(p, q);
  if (gap > 0.0) return gap;  // exact and cheaper than the hull form
  const std::array<Circle, 4> discs = tuplePairDiscs(p, q);
  // The hull value is <= 0 here up to rounding; never report a positive value for an overlap.
  return std::min(0.0, hullOfDiscsSignedDistance(discs.data(), discs.size(), Vec2{}));
}

double tuplePenetrationDepth(const Tuple& p, const Tuple& q) {
  return std::max(0.0, -tupleSignedDistance(p, q));
}

double shapeSeparation(const PlacedShape& a, const PlacedShape& b) {
  double best = kInf;
  for (const Tuple& p : a.tuples) {
    const Circle bound_p = tupleBound(p);
    for (const Tuple& q : b.tuples) {
      // tupleSeparation(p, q) >= boundGap, so this skip never changes the minimum.
      if (boundGap(bound_p, tupleBound(q)) >= best) continue;
      best = std::min(best, tupleSeparation(p, q));
    }
  }
  return best;
}

double shapePenetrationDepth(const PlacedShape& a, const PlacedShape& b) {
  double depth = 0.0;
  for (const Tuple& p : a.tuples) {
    const Circle bound_p = tupleBound(p);
    for (const Tuple& q : b.tuples) {
      if (boundGap(bound_p, tupleBound(q)) > 0.0) continue;
      depth = std::max(depth, tuplePenetrationDepth(p, q));
    }
  }
  return depth;
}

MinkowskiSum minkowskiSum(const PlacedShape& a, const PlacedShape& b) {
  MinkowskiSum sum;
  sum.pieces.reserve(a.tuples.size() * b.tuples.size());
  for (const Tuple& p : a.tuples) {
    for (const Tuple& q : b.tuples) sum.pieces.push_back(tuplePairDiscs(p, q));
  }
  return sum;
}

double originSignedDistance(const MinkowskiSum& s) {
  double best = kInf;
  for (const auto& piece : s.pieces) {
    best = std::min(best, hullOfDiscsSignedDistance(piece.data(), piece.size(), Vec2{}));
  }
  return best;
}

double rayEntryTime(const MinkowskiSum& s, Vec2 w) {
  for (const auto& piece : s.pieces) {
    if (hullContains(piece.data(), piece.size(), Vec2{})) return 0.0;
  }
  const double w_sq = normSq(w);
  if (w_sq == 0.0) return kInf;
  double best = kInf;
  for (const auto& piece : s.pieces) {
    best = std::min(best, rayEntryHull(piece.data(), piece.size(), w, w_sq));
  }
  return best;
}

bool segmentsIntersect(Vec2 a1, Vec2 a2, Vec2 b1, Vec2 b2) {
  const double d1 = orientation(b1, b2, a1), d2 = orientation(b1, b2, a2);
  const double d3 = orientation(a1, a2, b1), d4 = orientation(a1, a2, b2);
  if (((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0)) &&
      ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))) {
    return true;
  }
  return (d1 == 0.0 && withinBox(b1, b2, a1)) || (d2 == 0.0 && withinBox(b1, b2, a2)) ||
         (d3 == 0.0 && withinBox(a1, a2, b1)) || (d4 == 0.0 && withinBox(a1, a2, b2));
}

double pointSegmentDistance(Vec2 x, Vec2 a, Vec2 b) {
  const Vec2 ab = b - a;
  const double len_sq = normSq(ab);
  const double t = len_sq > 0.0 ? std::clamp(dot(x - a, ab) / len_sq, 0.0, 1.0) : 0.0;
  return norm(x - (a + ab * t));
}

bool pointInPolygon(const Polygon& poly, Vec2 x) {
  const std::size_t n = poly.vertices.size();
  if (n < 3) return false;
  bool inside = false;  // even-odd crossing rule, half-open in y so vertices count once
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2 p = poly.vertices[i], q = poly.vertices[j];
    if ((p.y > x.y) != (q.y > x.y)) {
      const double x_cross = p.x + (x.y - p.y) * (q.x - p.x) / (q.y - p.y);
      if (x.x < x_cross) inside = !inside;
    }
  }
  return inside;
}

double polygonSignedDistance(const Polygon& poly, Vec2 x) {
  const std::size_t edges = polygonEdgeCount(poly);
  if (edges == 0) return poly.vertices.empty() ? kInf : norm(x - poly.vertices[0]);
  double dist = kInf;
  for (std::size_t i = 0; i < edges; ++i) {
    const Tuple e = polygonEdge(poly, i);
    dist = std::min(dist, pointSegmentDistance(x, e.a.c, e.b.c));
  }
  return pointInPolygon(poly, x) ? -dist : dist;
}

double shapePolygonSignedDistance(const PlacedShape& a, const Polygon& poly) {
  const std::size_t edges = polygonEdgeCount(poly);
  if (edges == 0) return kInf;
  double gap = kInf;
  double edge_depth = 0.0;
  bool overlap = false;
  for (const Tuple& t : a.tuples) {
    const Circle bound = tupleBound(t);
    for (std::size_t i = 0; i < edges; ++i) {
      const Tuple e = polygonEdge(poly, i);
      const double lower = pointSegmentDistance(bound.c, e.a.c, e.b.c) - bound.r;
      // Skip only edges that can neither lower the gap nor overlap the tuple.
      if (lower > 0.0 && lower >= gap) continue;
      const double sep = tupleSeparation(t, e);
      if (sep > 0.0) {
        gap = std::min(gap, sep);
      } else {
        overlap = true;
        edge_depth = std::max(edge_depth, tuplePenetrationDepth(t, e));
      }
    }
    // A tuple that touches no edge is either fully inside or fully outside: its centre tells.
    if (!overlap && pointInPolygon(poly, t.a.c)) overlap = true;
  }
  if (!overlap) return gap;
  // Depth estimate: deepest end circle (r - signed distance of its centre) or edge-tuple depth.
  double depth = edge_depth;
  for (const Tuple& t : a.tuples) {
    for (const Circle* c : {&t.a, &t.b}) {
      depth = std::max(depth, c->r - polygonSignedDistance(poly, c->c));
    }
  }
  return -depth;
}

// ---------------------------------------------------------------------------------------------
// Prepared tuples (per-query kernels are inline in geometry.hpp).

PreparedTuple prepareTuple(const Circle& c1, const Circle& c2) {
  PreparedTuple f;
  const double len = norm(c2.c - c1.c);
  if (len <= std::abs(c1.r - c2.r)) {
    const Circle& big = c1.r >= c2.r ? c1 : c2;
    f.a = f.b = f.mid = big.c;
    f.ra = f.rb = f.bound_r = big.r;
    f.disc = true;
    return f;
  }
  f.a = c1.c;
  f.b = c2.c;
  f.ra = c1.r;
  f.rb = c2.r;
  f.len = len;
  f.u = (c2.c - c1.c) / len;
  f.sinb = (c1.r - c2.r) / len;
  f.cosb = std::sqrt(std::max(0.0, 1.0 - f.sinb * f.sinb));
  f.mid = (c1.c + c2.c) * 0.5;
  f.bound_r = 0.5 * len + std::max(c1.r, c2.r);
  return f;
}

PreparedShape prepareShape(const CtmatShape& shape) {
  PreparedShape out;
  for (const Tuple& t : shape.tuples()) out.t.push_back(prepareTuple(t.a, t.b));
  out.bound = shape.boundingCircle();
  return out;
}

PreparedShape preparePolygonEdges(const Polygon& poly) {
  PreparedShape out;
  const std::size_t n = poly.vertices.size();
  const std::size_t edges = n >= 3 ? n : (n == 2 ? 1 : 0);
  Vec2 lo = n ? poly.vertices[0] : Vec2{}, hi = lo;
  for (std::size_t k = 0; k < edges; ++k)
    out.t.push_back(prepareTuple({poly.vertices[k], 0.0}, {poly.vertices[(k + 1) % n], 0.0}));
  for (const Vec2& v : poly.vertices) {
    lo = {std::min(lo.x, v.x), std::min(lo.y, v.y)};
    hi = {std::max(hi.x, v.x), std::max(hi.y, v.y)};
  }
  out.bound.c = (lo + hi) * 0.5;
  for (const Vec2& v : poly.vertices) out.bound.r = std::max(out.bound.r, norm(v - out.bound.c));
  return out;
}

void placePrepared(const PreparedShape& body, const Pose& pose, PreparedShape& out) {
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  const auto rot = [c, s](Vec2 v) { return Vec2{c * v.x - s * v.y, s * v.x + c * v.y}; };
  out.t.resize(body.t.size());
  for (std::size_t k = 0; k < body.t.size(); ++k) {
    const PreparedTuple& f = body.t[k];
    PreparedTuple& g = out.t[k];
    g = f;
    g.a = pose.p + rot(f.a);
    g.b = pose.p + rot(f.b);
    g.u = rot(f.u);
    g.mid = pose.p + rot(f.mid);
  }
  out.bound = {pose.p + rot(body.bound.c), body.bound.r};
}

}  // namespace arvo
