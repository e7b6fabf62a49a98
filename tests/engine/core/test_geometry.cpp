// CTMAT geometry against brute force (autorvo-spec.md section 2).
//
// Brute-force references, independent of the closed forms under test:
// * union-of-discs form: min over the axis parameter(s) of |x - c(s)| - r(s), by a dense grid
//   (one-sided: a grid value is a real sample, so it can never be below the true minimum) and by
//   golden-section refinement, which is exact for these convex functions;
// * support form for convex sets: sd(x) = -min_u max_k ((c_k - x)·u + r_k), by a dense direction
//   sweep (Lipschitz bound L·dθ/2 with L = max_k |c_k - x|) refined around every grid local minimum;
// * polygons: per-edge golden-section distance and a winding-number (angle sum) inside test.
// Tolerances: 1e-9 m against the refined references, the stated grid bound against the raw grids.
// The maximum errors met are printed (MESSAGE) and quoted in docs/geometry.md.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "engine/core/geometry.hpp"

using namespace arvo;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kRefTol = 1e-9;   // closed form vs refined brute force (m)
constexpr double kBorder = 1e-7;   // |reference| below this: classification not asserted (m)
constexpr int kCases = 1000;

struct Rng {
  std::mt19937_64 engine;
  explicit Rng(unsigned long long seed) : engine(seed) {}
  double uni(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(engine); }
  int integer(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(engine); }
  Vec2 point(double half) { return {uni(-half, half), uni(-half, half)}; }
};

/// Largest absolute error seen, reported at the end of each test case.
struct MaxError {
  double value = 0.0;
  int samples = 0;
  void add(double err) {
    value = std::max(value, std::abs(err));
    ++samples;
  }
};

// ---------------------------------------------------------------------------------------------
// Brute-force helpers

/// Golden-section search for the minimum of a convex function on [lo, hi]; returns the smallest
/// value evaluated (endpoints included), so it is never below the true minimum.
template <class F>
double goldenMin(F&& f, double lo, double hi, int iterations = 80) {
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  double f1 = f(x1), f2 = f(x2);
  double best = std::min({f(lo), f(hi), f1, f2});
  for (int i = 0; i < iterations; ++i) {
    if (f1 <= f2) {
      hi = x2, x2 = x1, f2 = f1;
      x1 = hi - g * (hi - lo);
      f1 = f(x1);
    } else {
      lo = x1, x1 = x2, f1 = f2;
      x2 = lo + g * (hi - lo);
      f2 = f(x2);
    }
    best = std::min({best, f1, f2});
  }
  return best;
}

/// Minimum of a convex f(s, t) on the unit square (nested golden section: the partial minimum of
/// a jointly convex function is convex).
template <class F>
double convexMin2D(F&& f, int iterations = 70) {
  return goldenMin([&](double s) { return goldenMin([&](double t) { return f(s, t); }, 0.0, 1.0, iterations); },
                   0.0, 1.0, iterations);
}

template <class F>
double gridMin2D(F&& f, int n) {
  double best = kInf;
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; j <= n; ++j) best = std::min(best, f(double(i) / n, double(j) / n));
  }
  return best;
}

Vec2 lerp(Vec2 a, Vec2 b, double s) { return a + (b - a) * s; }
double lerp(double a, double b, double s) { return a + (b - a) * s; }

/// F(s, t) = |b(t) - a(s)| - beta(t) - alpha(s) (spec 2.5): its minimum over the unit square is
/// the tuple-tuple separation (<= 0 iff they overlap).
double pairGap(const Tuple& p, const Tuple& q, double s, double t) {
  return norm(lerp(q.a.c, q.b.c, t) - lerp(p.a.c, p.b.c, s)) - lerp(q.a.r, q.b.r, t) -
         lerp(p.a.r, p.b.r, s);
}

/// Signed distance of x to the hull of discs by a dense sweep of the support function.
struct SupportReference {
  double grid;      ///< -min over the grid directions (one-sided: <= true value)
  double refined;   ///< grid local minima refined by golden section
  double lipBound;  ///< grid error bound L·dθ/2
};
SupportReference supportReference(const Circle* discs, std::size_t n, Vec2 x, int directions = 3000) {
  const auto h = [&](double theta) {
    const Vec2 u{std::cos(theta), std::sin(theta)};
    double m = -kInf;
    for (std::size_t k = 0; k < n; ++k) m = std::max(m, dot(discs[k].c - x, u) + discs[k].r);
    return m;
  };
  const double step = kTwoPi / directions;
  std::vector<double> values(directions);
  for (int i = 0; i < directions; ++i) values[i] = h(i * step);
  double grid = kInf, refined = kInf;
  for (int i = 0; i < directions; ++i) {
    grid = std::min(grid, values[i]);
    const double prev = values[(i + directions - 1) % directions], next = values[(i + 1) % directions];
    if (values[i] <= prev && values[i] <= next) {
      refined = std::min(refined, goldenMin(h, (i - 1) * step, (i + 1) * step, 60));
    }
  }
  double lip = 0.0;
  for (std::size_t k = 0; k < n; ++k) lip = std::max(lip, norm(discs[k].c - x));
  return {-grid, -std::min(refined, grid), lip * step / 2.0};
}

/// The 4 discs of Q (+) (-P), built here from the definition (spec 2.4b).
std::array<Circle, 4> pairDiscs(const Tuple& p, const Tuple& q) {
  std::array<Circle, 4> out;
  int i = 0;
  for (const Circle* a : {&p.a, &p.b}) {
    for (const Circle* b : {&q.a, &q.b}) out[i++] = {b->c - a->c, b->r + a->r};
  }
  return out;
}

/// Winding number of the polygon around x (angle sum), independent of pointInPolygon.
int windingNumber(const Polygon& poly, Vec2 x) {
  double total = 0.0;
  const std::size_t n = poly.vertices.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 p = poly.vertices[i] - x, q = poly.vertices[(i + 1) % n] - x;
    total += std::atan2(cross(p, q), dot(p, q));
  }
  return static_cast<int>(std::lround(total / kTwoPi));
}

double segmentDistanceReference(Vec2 x, Vec2 a, Vec2 b) {
  return goldenMin([&](double t) { return norm(x - lerp(a, b, t)); }, 0.0, 1.0);
}

double polygonBoundaryDistanceReference(const Polygon& poly, Vec2 x) {
  double best = kInf;
  const std::size_t n = poly.vertices.size();
  for (std::size_t i = 0; i < n; ++i) {
    best = std::min(best, segmentDistanceReference(x, poly.vertices[i], poly.vertices[(i + 1) % n]));
  }
  return best;
}

// ---------------------------------------------------------------------------------------------
// Random data

/// Generic tapered capsules plus the degenerate kinds: zero length, one disc inside the other,
/// zero radii (a segment).
Tuple randomTuple(Rng& rng, Vec2 around = {}) {
  const int kind = rng.integer(0, 9);
  Tuple t;
  t.a.c = around + rng.point(2.5);
  if (kind == 0) {  // isolated circle
    t.a.r = rng.uni(0.0, 1.5);
    t.b = t.a;
  } else if (kind == 1) {  // nested discs
    t.a.r = rng.uni(0.3, 1.5);
    t.b.r = rng.uni(0.0, 0.8 * t.a.r);
    t.b.c = t.a.c + unitFromAngle(rng.uni(-kPi, kPi)) * rng.uni(0.0, 0.99 * (t.a.r - t.b.r));
    if (rng.integer(0, 1)) std::swap(t.a, t.b);
  } else if (kind == 2) {  // segment
    t.b.c = around + rng.point(2.5);
  } else {
    t.a.r = rng.uni(0.0, 1.5);
    t.b.c = around + rng.point(2.5);
    t.b.r = rng.uni(0.0, 1.5);
  }
  return t;
}

/// A small CTMAT: 1..maxCircles circles, random tree edges, some isolated circles.
CtmatShape randomShape(Rng& rng, int max_circles) {
  CtmatShape shape;
  const int n = rng.integer(1, max_circles);
  for (int i = 0; i < n; ++i) shape.circles.push_back({rng.point(1.5), rng.uni(0.05, 0.8)});
  for (int i = 1; i < n; ++i) {
    if (rng.uni(0.0, 1.0) < 0.75) shape.edges.push_back({rng.integer(0, i - 1), i});
  }
  return shape;
}

Pose randomPose(Rng& rng, double half) { return {rng.point(half), rng.uni(-kPi, kPi)}; }

/// Star-shaped (hence simple, usually non-convex) polygon, either winding.
Polygon randomPolygon(Rng& rng) {
  Polygon poly;
  const int n = rng.integer(3, 9);
  const Vec2 centre = rng.point(2.0);
  for (int i = 0; i < n; ++i) {
    const double angle = kTwoPi * (i + rng.uni(0.0, 0.8)) / n;
    poly.vertices.push_back(centre + unitFromAngle(angle) * rng.uni(0.5, 3.0));
  }
  if (rng.integer(0, 1)) std::reverse(poly.vertices.begin(), poly.vertices.end());
  return poly;
}

/// The car template of spec 2.3 (rounded 4.5 x 1.8 rectangle, origin at the rear axle).
CtmatShape carShape() {
  CtmatShape car;
  car.circles = {{{0.10, 0.0}, 0.90}, {{2.80, 0.0}, 0.90}, {{3.50, 0.70}, 0.20},
                 {{3.50, -0.70}, 0.20}, {{-0.60, 0.70}, 0.20}, {{-0.60, -0.70}, 0.20}};
  car.edges = {{0, 1}, {1, 2}, {1, 3}, {0, 4}, {0, 5}};
  return car;
}

PlacedShape circleShape(Vec2 c, double r) {
  CtmatShape s;
  s.circles = {{c, r}};
  return placeShape(s, Pose{});
}

/// Reference separation of two placed shapes: min over all tuple pairs of min F.
double shapeGapReference(const PlacedShape& a, const PlacedShape& b) {
  double best = kInf;
  for (const Tuple& p : a.tuples) {
    for (const Tuple& q : b.tuples) {
      best = std::min(best, convexMin2D([&](double s, double t) { return pairGap(p, q, s, t); }));
    }
  }
  return best;
}

double minOverPieces(const MinkowskiSum& sum, Vec2 y) {
  double best = kInf;
  for (const auto& piece : sum.pieces) best = std::min(best, hullOfDiscsSignedDistance(piece.data(), 4, y));
  return best;
}

void report(const char* what, const MaxError& e) {
  MESSAGE(std::string(what) << ": max |error| " << e.value << " over " << e.samples << " samples");
}

}  // namespace

// ---------------------------------------------------------------------------------------------

TEST_CASE("CtmatShape::tuples lists edges first, then isolated circles") {
  Rng rng(11);
  for (int c = 0; c < kCases; ++c) {
    const CtmatShape shape = randomShape(rng, 6);
    const std::vector<Tuple> tuples = shape.tuples();
    std::size_t expected = shape.edges.size();
    for (std::size_t e = 0; e < shape.edges.size(); ++e) {
      CHECK(tuples[e].a.c == shape.circles[shape.edges[e].first].c);
      CHECK(tuples[e].b.c == shape.circles[shape.edges[e].second].c);
    }
    for (int i = 0; i < static_cast<int>(shape.circles.size()); ++i) {
      const bool used = std::any_of(shape.edges.begin(), shape.edges.end(),
                                    [&](const auto& e) { return e.first == i || e.second == i; });
      if (used) continue;
      REQUIRE(expected < tuples.size());
      CHECK(tuples[expected].a.c == shape.circles[i].c);
      CHECK(tuples[expected].b.c == shape.circles[i].c);
      CHECK(tuples[expected].a.r == shape.circles[i].r);
      ++expected;
    }
    CHECK(tuples.size() == expected);
  }
}

TEST_CASE("CtmatShape::boundingCircle is the bbox-midpoint bound and is tight") {
  Rng rng(12);
  for (int c = 0; c < kCases; ++c) {
    const CtmatShape shape = randomShape(rng, 6);
    const Circle bound = shape.boundingCircle();
    double lo_x = kInf, hi_x = -kInf, lo_y = kInf, hi_y = -kInf, reach = 0.0;
    for (const Circle& ci : shape.circles) {
      lo_x = std::min(lo_x, ci.c.x), hi_x = std::max(hi_x, ci.c.x);
      lo_y = std::min(lo_y, ci.c.y), hi_y = std::max(hi_y, ci.c.y);
      CHECK(norm(ci.c - bound.c) + ci.r <= bound.r + 1e-12);
    }
    CHECK(bound.c.x == doctest::Approx(0.5 * (lo_x + hi_x)).epsilon(1e-14));
    CHECK(bound.c.y == doctest::Approx(0.5 * (lo_y + hi_y)).epsilon(1e-14));
    for (const Circle& ci : shape.circles) reach = std::max(reach, norm(ci.c - bound.c) + ci.r);
    CHECK(bound.r == doctest::Approx(reach).epsilon(1e-14));
    // Dense check of the whole shape: boundary points of every tuple lie inside the bound.
    for (const Tuple& t : shape.tuples()) {
      for (int k = 0; k <= 8; ++k) {
        const double s = k / 8.0;
        const Vec2 centre = lerp(t.a.c, t.b.c, s);
        CHECK(norm(centre - bound.c) + lerp(t.a.r, t.b.r, s) <= bound.r + 1e-12);
      }
    }
  }
  CHECK(CtmatShape{}.boundingCircle().r == 0.0);
}

TEST_CASE("placeShape / placeShapeInto apply the pose and reuse storage") {
  Rng rng(13);
  PlacedShape reused;
  for (int c = 0; c < kCases; ++c) {
    const CtmatShape shape = randomShape(rng, 6);
    const Pose pose = randomPose(rng, 50.0);
    const PlacedShape placed = placeShape(shape, pose);
    const std::vector<Tuple> body = shape.tuples();
    REQUIRE(placed.tuples.size() == body.size());
    for (std::size_t i = 0; i < body.size(); ++i) {
      for (const auto& [world, local] : {std::pair{placed.tuples[i].a, body[i].a},
                                         std::pair{placed.tuples[i].b, body[i].b}}) {
        const Vec2 expected = pose.p + Vec2{std::cos(pose.theta) * local.c.x - std::sin(pose.theta) * local.c.y,
                                            std::sin(pose.theta) * local.c.x + std::cos(pose.theta) * local.c.y};
        CHECK(norm(world.c - expected) < 1e-12);
        CHECK(world.r == local.r);
        CHECK(norm(world.c - placed.bound.c) + world.r <= placed.bound.r + 1e-9);
      }
    }
    // Storage reuse: once the capacity is enough, the buffer does not move.
    placeShapeInto(shape, pose, reused);
    const Tuple* buffer = reused.tuples.data();
    placeShapeInto(shape, randomPose(rng, 50.0), reused);
    CHECK(reused.tuples.data() == buffer);
    placeShapeInto(shape, pose, reused);
    REQUIRE(reused.tuples.size() == placed.tuples.size());
    for (std::size_t i = 0; i < placed.tuples.size(); ++i) {
      CHECK(reused.tuples[i].a.c == placed.tuples[i].a.c);
      CHECK(reused.tuples[i].b.c == placed.tuples[i].b.c);
    }
    CHECK(reused.bound.c == placed.bound.c);
    CHECK(reused.bound.r == placed.bound.r);
  }
}

TEST_CASE("signedDistanceToTuple matches the union of axis discs outside and the support form inside") {
  Rng rng(21);
  MaxError outside_err, inside_err;
  int inside_cases = 0, outside_cases = 0;
  for (int c = 0; c < 4 * kCases; ++c) {
    const Tuple t = randomTuple(rng);
    // Half the points near the tuple so that both sides are well covered.
    const Vec2 x = c % 2 ? rng.point(5.0) : lerp(t.a.c, t.b.c, rng.uni(0.0, 1.0)) + rng.point(1.5);
    const double closed = signedDistanceToTuple(t, x);
    const auto along = [&](double s) { return norm(x - lerp(t.a.c, t.b.c, s)) - lerp(t.a.r, t.b.r, s); };
    double grid = kInf;
    const int samples = 2000;
    for (int i = 0; i <= samples; ++i) grid = std::min(grid, along(double(i) / samples));
    const double axis_min = std::min(grid, goldenMin(along, 0.0, 1.0));
    if (axis_min > kBorder) {  // outside: the distance to the union of discs
      ++outside_cases;
      CHECK(closed > 0.0);
      CHECK(closed <= grid + 1e-12);
      CHECK(std::abs(closed - axis_min) <= kRefTol);
      outside_err.add(closed - axis_min);
    } else if (axis_min < -kBorder) {  // inside: minus the distance to the boundary
      ++inside_cases;
      const Circle discs[2] = {t.a, t.b};
      const SupportReference ref = supportReference(discs, 2, x);
      CHECK(closed < 0.0);
      CHECK(closed >= ref.grid - 1e-12);
      CHECK(closed <= ref.grid + ref.lipBound + 1e-12);
      CHECK(std::abs(closed - ref.refined) <= kRefTol);
      inside_err.add(closed - ref.refined);
    }
  }
  CHECK(inside_cases > 500);
  CHECK(outside_cases > 500);
  report("signedDistanceToTuple outside vs axis sweep", outside_err);
  report("signedDistanceToTuple inside vs support sweep", inside_err);

  SUBCASE("hand-computed") {
    const Tuple capsule{{{0.0, 0.0}, 1.0}, {{4.0, 0.0}, 1.0}};
    CHECK(signedDistanceToTuple(capsule, {2.0, 3.0}) == doctest::Approx(2.0));
    CHECK(signedDistanceToTuple(capsule, {2.0, 0.25}) == doctest::Approx(-0.75));
    CHECK(signedDistanceToTuple(capsule, {-3.0, 0.0}) == doctest::Approx(2.0));
    const Tuple circle{{{1.0, 1.0}, 0.5}, {{1.0, 1.0}, 0.5}};
    CHECK(signedDistanceToTuple(circle, {1.0, 1.0}) == doctest::Approx(-0.5));
    CHECK(signedDistanceToTuple(circle, {4.0, 5.0}) == doctest::Approx(4.5));
    const Tuple nested{{{0.0, 0.0}, 2.0}, {{0.5, 0.0}, 1.0}};  // small disc inside the big one
    CHECK(signedDistanceToTuple(nested, {5.0, 0.0}) == doctest::Approx(3.0));
    // Tapered: r 1 -> 0 over length 2; the tangent line makes 30 degrees with the axis.
    const Tuple cone{{{0.0, 0.0}, 1.0}, {{2.0, 0.0}, 0.0}};
    CHECK(signedDistanceToTuple(cone, {1.5, 0.5}) == doctest::Approx(1.5 * 0.5 + 0.5 * std::cos(degToRad(30.0)) - 1.0));
    CHECK(signedDistanceToTuple(cone, {3.0, 0.0}) == doctest::Approx(1.0));
  }
}

TEST_CASE("tupleSeparation matches the (s,t) brute force of spec 2.5") {
  Rng rng(22);
  MaxError gap_err;
  int apart = 0, overlapping = 0, border = 0;
  for (int c = 0; c < 2 * kCases; ++c) {
    const Tuple p = randomTuple(rng), q = randomTuple(rng, rng.point(2.0));
    const auto f = [&](double s, double t) { return pairGap(p, q, s, t); };
    const double grid = gridMin2D(f, 100);
    const double ref = std::min(grid, convexMin2D(f));
    const double sep = tupleSeparation(p, q);
    if (ref > kBorder) {
      ++apart;
      CHECK(sep > 0.0);
      CHECK(sep <= grid + 1e-12);
      CHECK(std::abs(sep - ref) <= kRefTol);
      gap_err.add(sep - ref);
    } else if (ref < -kBorder) {
      ++overlapping;
      CHECK(sep <= 0.0);
    } else {
      ++border;
    }
    CHECK(tupleSeparation(q, p) == doctest::Approx(sep).epsilon(1e-12));
  }
  CHECK(apart > 200);
  CHECK(overlapping > 200);
  CHECK(border < 5);
  MESSAGE("tupleSeparation: " << apart << " apart, " << overlapping << " overlapping, " << border
                              << " within 1e-7 of touching (not classified)");
  report("tupleSeparation vs (s,t) brute force", gap_err);

  SUBCASE("hand-computed") {
    const Tuple c1{{{0.0, 0.0}, 1.0}, {{0.0, 0.0}, 1.0}};
    const Tuple c2{{{1.9, 0.0}, 1.0}, {{1.9, 0.0}, 1.0}};
    const Tuple c3{{{2.5, 0.0}, 1.0}, {{2.5, 0.0}, 1.0}};
    CHECK(tupleSeparation(c1, c2) == doctest::Approx(-0.1).epsilon(1e-12));
    CHECK(tupleSeparation(c1, c3) == doctest::Approx(0.5).epsilon(1e-12));
    // Crossing segments of zero radius overlap (touching counts).
    const Tuple s1{{{-1.0, 0.0}, 0.0}, {{1.0, 0.0}, 0.0}}, s2{{{0.0, -1.0}, 0.0}, {{0.0, 1.0}, 0.0}};
    CHECK(tupleSeparation(s1, s2) <= 0.0);
    // Long thin crossing capsules: every end circle is far away, yet they overlap.
    const Tuple l1{{{-5.0, 0.0}, 0.1}, {{5.0, 0.0}, 0.1}}, l2{{{0.0, -5.0}, 0.1}, {{0.0, 5.0}, 0.1}};
    CHECK(tupleSeparation(l1, l2) <= -0.2 + 1e-12);
    // Parallel capsules 3 apart with radii 1: gap 1.
    const Tuple p1{{{0.0, 0.0}, 1.0}, {{4.0, 0.0}, 1.0}}, p2{{{1.0, 3.0}, 1.0}, {{6.0, 3.0}, 1.0}};
    CHECK(tupleSeparation(p1, p2) == doctest::Approx(1.0).epsilon(1e-12));
  }
}

TEST_CASE("tupleSignedDistance / tuplePenetrationDepth: exact gap and minimum translation distance") {
  Rng rng(23);
  MaxError gap_err, depth_err;
  int overlapping = 0;
  for (int c = 0; c < 2 * kCases; ++c) {
    const Tuple p = randomTuple(rng), q = randomTuple(rng, rng.point(1.5));
    const double ref_gap = convexMin2D([&](double s, double t) { return pairGap(p, q, s, t); });
    const double sd = tupleSignedDistance(p, q);
    const double depth = tuplePenetrationDepth(p, q);
    if (ref_gap > kBorder) {
      CHECK(std::abs(sd - ref_gap) <= kRefTol);
      CHECK(depth == 0.0);
      gap_err.add(sd - ref_gap);
    } else if (ref_gap < -kBorder) {
      ++overlapping;
      const std::array<Circle, 4> discs = pairDiscs(p, q);
      const SupportReference ref = supportReference(discs.data(), 4, Vec2{});
      CHECK(sd <= 0.0);
      CHECK(sd >= ref.grid - 1e-12);
      CHECK(sd <= ref.grid + ref.lipBound + 1e-12);
      CHECK(std::abs(sd - ref.refined) <= kRefTol);
      CHECK(depth == doctest::Approx(-sd).epsilon(1e-14));
      depth_err.add(sd - ref.refined);
      // Depth = minimum translation distance: any shorter move of P keeps the overlap.
      for (int k = 0; k < 8; ++k) {
        const Vec2 move = unitFromAngle(rng.uni(-kPi, kPi)) * (depth * (1.0 - 1e-6));
        const Tuple moved{{p.a.c + move, p.a.r}, {p.b.c + move, p.b.r}};
        CHECK(convexMin2D([&](double s, double t) { return pairGap(moved, q, s, t); }, 50) <= 1e-9);
      }
    }
  }
  CHECK(overlapping > 200);
  report("tupleSignedDistance gap vs (s,t) brute force", gap_err);
  report("tupleSignedDistance depth vs support sweep", depth_err);

  SUBCASE("hand-computed") {
    const Tuple c1{{{0.0, 0.0}, 1.0}, {{0.0, 0.0}, 1.0}};
    const Tuple c2{{{1.9, 0.0}, 1.0}, {{1.9, 0.0}, 1.0}};
    CHECK(tupleSignedDistance(c1, c2) == doctest::Approx(-0.1).epsilon(1e-12));
    CHECK(tuplePenetrationDepth(c1, c2) == doctest::Approx(0.1).epsilon(1e-12));
    // Capsule lying across a circle centred 0.5 above its axis: pushing the circle up by 1 frees it.
    const Tuple bar{{{-3.0, 0.0}, 0.5}, {{3.0, 0.0}, 0.5}};
    const Tuple disc{{{0.0, 0.5}, 1.0}, {{0.0, 0.5}, 1.0}};
    CHECK(tuplePenetrationDepth(bar, disc) == doctest::Approx(1.0).epsilon(1e-12));
  }
}

TEST_CASE("hullOfDiscsSignedDistance matches a dense support sweep (inside and outside)") {
  Rng rng(24);
  MaxError err;
  int inside = 0;
  std::vector<Circle> discs;
  for (int c = 0; c < kCases; ++c) {
    discs.clear();
    const int n = rng.integer(1, 8);
    for (int k = 0; k < n; ++k) {
      const int kind = rng.integer(0, 9);
      if (kind == 0 && k > 0) {
        discs.push_back({discs[0].c, rng.uni(0.0, 1.5)});  // concentric with another disc
      } else {
        discs.push_back({rng.point(3.0), kind == 1 ? 0.0 : rng.uni(0.0, 1.5)});
      }
    }
    // Points: random, near a disc, or exactly on a disc centre (an undefined single-disc direction).
    Vec2 x = rng.point(5.0);
    if (c % 3 == 1) x = discs[rng.integer(0, n - 1)].c + rng.point(1.0);
    if (c % 50 == 0) x = discs[rng.integer(0, n - 1)].c;
    const double closed = hullOfDiscsSignedDistance(discs.data(), discs.size(), x);
    const SupportReference ref = supportReference(discs.data(), discs.size(), x, 4000);
    CHECK(closed >= ref.grid - 1e-12);
    CHECK(closed <= ref.grid + ref.lipBound + 1e-12);
    CHECK(std::abs(closed - ref.refined) <= kRefTol);
    err.add(closed - ref.refined);
    inside += closed < 0.0;
    // Translation invariance: hull moved by -x queried at the origin.
    std::vector<Circle> moved = discs;
    for (Circle& d : moved) d.c -= x;
    CHECK(hullOfDiscsSignedDistance(moved.data(), moved.size(), Vec2{}) == doctest::Approx(closed).epsilon(1e-9));
  }
  CHECK(inside > 200);
  CHECK(hullOfDiscsSignedDistance(nullptr, 0, Vec2{}) == kInf);
  report("hullOfDiscsSignedDistance vs support sweep", err);

  SUBCASE("hand-computed") {
    // Hull of two unit discs at (+-2, 0) is a capsule: at (0, 0.5) the depth is 0.5.
    const Circle two[2] = {{{-2.0, 0.0}, 1.0}, {{2.0, 0.0}, 1.0}};
    CHECK(hullOfDiscsSignedDistance(two, 2, {0.0, 0.5}) == doctest::Approx(-0.5));
    CHECK(hullOfDiscsSignedDistance(two, 2, {5.0, 4.0}) == doctest::Approx(4.0));
    // Zero-radius square [-1,1]^2: distance from the centre is -1, from (3, 0) is 2.
    const Circle square[4] = {{{-1, -1}, 0}, {{1, -1}, 0}, {{1, 1}, 0}, {{-1, 1}, 0}};
    CHECK(hullOfDiscsSignedDistance(square, 4, {0.0, 0.0}) == doctest::Approx(-1.0));
    CHECK(hullOfDiscsSignedDistance(square, 4, {3.0, 0.0}) == doctest::Approx(2.0));
    CHECK(hullOfDiscsSignedDistance(square, 4, {2.0, 2.0}) == doctest::Approx(std::sqrt(2.0)));
  }
}

TEST_CASE("shapeSeparation / shapePenetrationDepth match all-pairs brute force") {
  Rng rng(25);
  MaxError gap_err, depth_err;
  int apart = 0, overlapping = 0;
  for (int c = 0; c < 2 * kCases; ++c) {
    const PlacedShape a = placeShape(randomShape(rng, 4), randomPose(rng, 2.5));
    const PlacedShape b = placeShape(randomShape(rng, 4), randomPose(rng, 2.5));
    const double sep = shapeSeparation(a, b);
    const double depth = shapePenetrationDepth(a, b);
    // Broad phase never changes the minimum: compare with the plain loop.
    double all_pairs = kInf;
    for (const Tuple& p : a.tuples) {
      for (const Tuple& q : b.tuples) all_pairs = std::min(all_pairs, tupleSeparation(p, q));
    }
    CHECK(sep == doctest::Approx(all_pairs).epsilon(1e-12));
    // References: exact gap (min F over all pairs), depth = max support-sweep depth over the
    // overlapping pairs.
    double ref_gap = kInf, ref_depth = 0.0;
    bool border = false;
    for (const Tuple& p : a.tuples) {
      for (const Tuple& q : b.tuples) {
        const double g = convexMin2D([&](double s, double t) { return pairGap(p, q, s, t); });
        ref_gap = std::min(ref_gap, g);
        border = border || std::abs(g) <= kBorder;
        if (g < 0.0) {
          const std::array<Circle, 4> discs = pairDiscs(p, q);
          ref_depth = std::max(ref_depth, -supportReference(discs.data(), 4, Vec2{}, 2000).refined);
        }
      }
    }
    if (border) continue;
    if (ref_gap > 0.0) {
      ++apart;
      CHECK(std::abs(sep - ref_gap) <= kRefTol);
      CHECK(depth == 0.0);
      gap_err.add(sep - ref_gap);
    } else {
      ++overlapping;
      CHECK(sep <= 0.0);
      CHECK(std::abs(depth - ref_depth) <= kRefTol);
      depth_err.add(depth - ref_depth);
    }
  }
  CHECK(apart > 200);
  CHECK(overlapping > 200);
  report("shapeSeparation vs all-pairs brute force", gap_err);
  report("shapePenetrationDepth vs all-pairs support sweep", depth_err);

  SUBCASE("hand-computed") {
    CHECK(shapeSeparation(circleShape({0, 0}, 1.0), circleShape({1.9, 0}, 1.0)) == doctest::Approx(-0.1));
    CHECK(shapePenetrationDepth(circleShape({0, 0}, 1.0), circleShape({1.9, 0}, 1.0)) == doctest::Approx(0.1));
    const CtmatShape car = carShape();
    const PlacedShape ego = placeShape(car, Pose{});
    // Side by side, lateral offset 2.5: gap 2.5 - 1.8 = 0.7.
    CHECK(shapeSeparation(ego, placeShape(car, Pose{{0.0, 2.5}, 0.0})) == doctest::Approx(0.7).epsilon(1e-12));
    // Side by side, offset 1.6: 0.2 overlap, pushed apart sideways.
    const PlacedShape squeezed = placeShape(car, Pose{{0.0, 1.6}, 0.0});
    CHECK(shapeSeparation(ego, squeezed) <= 0.0);
    CHECK(shapePenetrationDepth(ego, squeezed) == doctest::Approx(0.2).epsilon(1e-12));
    // Nose to tail 6 m apart: gap 6 - 4.5 = 1.5 (flat front face against flat rear face).
    CHECK(shapeSeparation(ego, placeShape(car, Pose{{6.0, 0.3}, 0.0})) == doctest::Approx(1.5).epsilon(1e-12));
    // T configuration: the other car's flat rear 0.5 m beside ego's flat left side.
    CHECK(shapeSeparation(ego, placeShape(car, Pose{{1.45, 2.2}, kPi / 2})) == doctest::Approx(0.5).epsilon(1e-12));
  }
}

TEST_CASE("minkowskiSum / originSignedDistance: the origin test of spec 2.4") {
  Rng rng(26);
  MaxError gap_err, depth_err;
  int overlapping = 0;
  for (int c = 0; c < 2 * kCases; ++c) {
    const PlacedShape a = placeShape(randomShape(rng, 3), randomPose(rng, 2.0));
    const PlacedShape b = placeShape(randomShape(rng, 3), randomPose(rng, 2.0));
    const MinkowskiSum sum = minkowskiSum(a, b);
    REQUIRE(sum.pieces.size() == a.tuples.size() * b.tuples.size());
    const auto& first = sum.pieces.front();
    CHECK(first[0].c == b.tuples[0].a.c - a.tuples[0].a.c);
    CHECK(first[3].r == b.tuples[0].b.r + a.tuples[0].b.r);
    const double sd = originSignedDistance(sum);
    double ref_union = kInf;  // min over pieces of the support-sweep signed distance
    for (const auto& piece : sum.pieces) ref_union = std::min(ref_union, supportReference(piece.data(), 4, Vec2{}, 2000).refined);
    CHECK(std::abs(sd - ref_union) <= kRefTol);
    const double ref_gap = shapeGapReference(a, b);
    if (ref_gap > kBorder) {  // origin outside <=> apart, at distance = separation
      CHECK(std::abs(sd - ref_gap) <= kRefTol);
      gap_err.add(sd - ref_gap);
    } else if (ref_gap < -kBorder) {
      ++overlapping;
      CHECK(sd < 0.0);
      CHECK(-sd == doctest::Approx(shapePenetrationDepth(a, b)).epsilon(1e-9));
      depth_err.add(sd - ref_union);
    }
  }
  CHECK(overlapping > 200);
  report("originSignedDistance vs shape separation", gap_err);
  report("originSignedDistance inside vs support sweep", depth_err);

  SUBCASE("hand-computed") {
    const MinkowskiSum sum = minkowskiSum(circleShape({0, 0}, 1.0), circleShape({1.9, 0}, 1.0));
    CHECK(originSignedDistance(sum) == doctest::Approx(-0.1));
    CHECK(originSignedDistance(MinkowskiSum{}) == kInf);
  }
}

TEST_CASE("rayEntryTime matches fine marching with the exact inside test") {
  Rng rng(27);
  int agree = 0, grazing = 0, hits = 0, misses = 0, already = 0;
  MaxError err;
  for (int c = 0; c < 3 * kCases; ++c) {
    MinkowskiSum sum;
    if (c % 2 == 0) {  // arbitrary hulls of 4 discs
      const int pieces = rng.integer(1, 3);
      for (int k = 0; k < pieces; ++k) {
        const Vec2 at = rng.point(6.0);
        std::array<Circle, 4> piece;
        for (Circle& d : piece) d = {at + rng.point(1.5), rng.integer(0, 4) == 0 ? 0.0 : rng.uni(0.0, 1.2)};
        sum.pieces.push_back(piece);
      }
    } else {  // sums of real shape pairs
      sum = minkowskiSum(placeShape(randomShape(rng, 3), randomPose(rng, 5.0)),
                         placeShape(randomShape(rng, 3), randomPose(rng, 5.0)));
    }
    // Mostly aimed roughly at a disc of the set, so that hits and misses are both common.
    const Circle& target = sum.pieces[rng.integer(0, int(sum.pieces.size()) - 1)][rng.integer(0, 3)];
    const double heading = c % 3 == 0 ? rng.uni(-kPi, kPi) : angleOf(target.c) + rng.uni(-0.6, 0.6);
    const Vec2 w = c % 100 == 0 ? Vec2{} : unitFromAngle(heading) * rng.uni(0.2, 3.0);
    const double closed = rayEntryTime(sum, w);
    const double origin_sd = minOverPieces(sum, Vec2{});
    if (origin_sd <= 0.0) {
      ++already;
      CHECK(closed == 0.0);
      continue;
    }
    if (normSq(w) == 0.0) {
      CHECK(closed == kInf);
      continue;
    }
    // March s in [0, s_max] with 20000 steps. The signed distance is 1-Lipschitz, so samples
    // within sd/|w| of a sampled point are certified outside without evaluation.
    double reach = 0.0;
    for (const auto& piece : sum.pieces) {
      for (const Circle& d : piece) reach = std::max(reach, norm(d.c) + d.r);
    }
    const double s_max = 2.0 * reach / norm(w), step = s_max / 20000;
    int first_inside = -1;
    for (int i = 0; i <= 20000;) {
      const double v = minOverPieces(sum, w * (i * step));
      if (v <= 0.0) {
        first_inside = i;
        break;
      }
      i += std::max(1, static_cast<int>(std::floor(v / (step * norm(w)) * (1.0 - 1e-9))));
    }
    if (std::isfinite(closed)) {
      // closed*w lies on the boundary, and no marched point before it is inside.
      CHECK(std::abs(minOverPieces(sum, w * closed)) <= 1e-9 * (1.0 + closed * norm(w)));
      if (first_inside >= 0) CHECK(first_inside * step >= closed - 1e-9);
    }
    if (first_inside < 0) {
      ++misses;
      // Never entered, or only a chord shorter than one march step (tangential graze).
      if (std::isfinite(closed)) ++grazing;
      continue;
    }
    ++hits;
    REQUIRE(first_inside > 0);
    double lo = (first_inside - 1) * step, hi = first_inside * step;  // bisect the crossing
    for (int it = 0; it < 100; ++it) {
      const double mid = 0.5 * (lo + hi);
      (minOverPieces(sum, w * mid) <= 0.0 ? hi : lo) = mid;
    }
    if (std::abs(hi - closed) <= kRefTol) {
      ++agree;
      err.add(hi - closed);
    } else {
      ++grazing;  // an earlier chord thinner than one step was missed by the march
      CHECK(closed < hi);
    }
  }
  CHECK(hits > 200);
  CHECK(misses > 100);
  CHECK(already > 50);
  CHECK(grazing <= 5);
  CHECK(agree + grazing >= hits);
  MESSAGE("rayEntryTime: " << agree << " of " << hits << " marched hits agree, " << grazing << " grazing");
  report("rayEntryTime vs marching + bisection", err);

  SUBCASE("hand-computed") {
    // B at distance 5, radii 1 + 1: entry when A has moved 3 towards B.
    const MinkowskiSum sum = minkowskiSum(circleShape({0, 0}, 1.0), circleShape({5.0, 0.0}, 1.0));
    CHECK(rayEntryTime(sum, {1.0, 0.0}) == doctest::Approx(3.0));
    CHECK(rayEntryTime(sum, {2.0, 0.0}) == doctest::Approx(1.5));
    CHECK(rayEntryTime(sum, {-1.0, 0.0}) == kInf);
    CHECK(rayEntryTime(sum, {0.0, 0.0}) == kInf);
    CHECK(rayEntryTime(sum, {1.0, 2.0}) == kInf);  // passes by: closest approach 5 sin > 2
    const MinkowskiSum touching = minkowskiSum(circleShape({0, 0}, 1.0), circleShape({1.9, 0.0}, 1.0));
    CHECK(rayEntryTime(touching, {-1.0, 0.0}) == 0.0);
    // Car following a car 10 m ahead (rear axle to rear axle) at a relative 2 m/s: gap 5.5 m.
    const CtmatShape car = carShape();
    const MinkowskiSum cars = minkowskiSum(placeShape(car, Pose{}), placeShape(car, Pose{{10.0, 0.0}, 0.0}));
    CHECK(rayEntryTime(cars, {2.0, 0.0}) == doctest::Approx(2.75).epsilon(1e-12));
  }
}

TEST_CASE("segmentsIntersect agrees with the segment-segment distance") {
  Rng rng(31);
  int crossing = 0;
  for (int c = 0; c < 2 * kCases; ++c) {
    // Half on a small integer grid: many exactly collinear, touching and degenerate cases.
    const bool lattice = c % 2 == 0;
    const auto pick = [&]() { return lattice ? Vec2(rng.integer(-3, 3), rng.integer(-3, 3)) : rng.point(3.0); };
    const Vec2 a1 = pick(), a2 = c % 10 == 0 ? a1 : pick(), b1 = pick(), b2 = pick();
    const double dist = convexMin2D([&](double s, double t) { return norm(lerp(a1, a2, s) - lerp(b1, b2, t)); });
    const bool hit = segmentsIntersect(a1, a2, b1, b2);
    // Disjoint lattice segments are at least 1/sqrt(72) apart; random ones are rarely near.
    if (dist <= 1e-10) {
      CHECK(hit);
      ++crossing;
    } else if (dist > kBorder) {
      CHECK_FALSE(hit);
    }
    CHECK(segmentsIntersect(b1, b2, a1, a2) == hit);
    CHECK(segmentsIntersect(a2, a1, b2, b1) == hit);
  }
  CHECK(crossing > 300);
  CHECK(segmentsIntersect({0, 0}, {2, 0}, {1, 0}, {3, 0}));      // collinear overlap
  CHECK_FALSE(segmentsIntersect({0, 0}, {1, 0}, {2, 0}, {3, 0}));  // collinear disjoint
  CHECK(segmentsIntersect({0, 0}, {1, 0}, {1, 0}, {1, 5}));      // shared end point
  CHECK(segmentsIntersect({0, 0}, {2, 0}, {1, 0}, {1, 5}));      // T junction
  CHECK_FALSE(segmentsIntersect({0, 0}, {2, 0}, {0, 1}, {2, 1}));  // parallel
  CHECK(segmentsIntersect({1, 0}, {1, 0}, {0, 0}, {2, 0}));      // point on segment
  CHECK_FALSE(segmentsIntersect({1, 1}, {1, 1}, {0, 0}, {2, 0}));  // point off segment
}

TEST_CASE("pointSegmentDistance matches dense sampling") {
  Rng rng(32);
  MaxError err;
  for (int c = 0; c < kCases; ++c) {
    const Vec2 a = rng.point(3.0), b = c % 20 == 0 ? a : rng.point(3.0), x = rng.point(5.0);
    const auto f = [&](double t) { return norm(x - lerp(a, b, t)); };
    double grid = kInf;
    for (int i = 0; i <= 1000; ++i) grid = std::min(grid, f(i / 1000.0));
    const double ref = std::min(grid, goldenMin(f, 0.0, 1.0));
    const double closed = pointSegmentDistance(x, a, b);
    CHECK(closed <= grid + 1e-12);
    CHECK(std::abs(closed - ref) <= kRefTol);
    err.add(closed - ref);
  }
  CHECK(pointSegmentDistance({1, 1}, {0, 0}, {2, 0}) == doctest::Approx(1.0));
  CHECK(pointSegmentDistance({5, 4}, {0, 0}, {2, 0}) == doctest::Approx(5.0));
  report("pointSegmentDistance vs sampling", err);
}

TEST_CASE("pointInPolygon / polygonSignedDistance match winding number and per-edge distance") {
  Rng rng(33);
  MaxError err;
  int inside = 0;
  for (int c = 0; c < kCases; ++c) {
    const Polygon poly = randomPolygon(rng);
    Vec2 centroid;
    for (const Vec2& v : poly.vertices) centroid += v / double(poly.vertices.size());
    for (int k = 0; k < 4; ++k) {
      const Vec2 x = k % 2 ? rng.point(5.0) : centroid + rng.point(2.0);
      const double boundary = polygonBoundaryDistanceReference(poly, x);
      if (boundary < kBorder) continue;
      const bool ref_inside = windingNumber(poly, x) != 0;
      CHECK(pointInPolygon(poly, x) == ref_inside);
      const double ref = ref_inside ? -boundary : boundary;
      const double sd = polygonSignedDistance(poly, x);
      CHECK(std::abs(sd - ref) <= kRefTol);
      err.add(sd - ref);
      inside += ref_inside;
    }
  }
  CHECK(inside > 800);
  report("polygonSignedDistance vs per-edge brute force", err);

  const Polygon square{{{0, 0}, {2, 0}, {2, 2}, {0, 2}}};
  CHECK(pointInPolygon(square, {1, 1}));
  CHECK_FALSE(pointInPolygon(square, {3, 1}));
  CHECK(polygonSignedDistance(square, {1, 1}) == doctest::Approx(-1.0));
  CHECK(polygonSignedDistance(square, {1.5, 1.0}) == doctest::Approx(-0.5));
  CHECK(polygonSignedDistance(square, {3, 1}) == doctest::Approx(1.0));
  CHECK(polygonSignedDistance(square, {3, 3}) == doctest::Approx(std::sqrt(2.0)));
  const Polygon clockwise{{{0, 2}, {2, 2}, {2, 0}, {0, 0}}};
  CHECK(polygonSignedDistance(clockwise, {1.5, 1.0}) == doctest::Approx(-0.5));
}

TEST_CASE("shapePolygonSignedDistance: exact gap apart, documented depth estimate when overlapping") {
  Rng rng(34);
  MaxError gap_err, depth_err;
  int apart = 0, overlapping = 0, contained = 0;
  for (int c = 0; c < 2 * kCases; ++c) {
    const PlacedShape shape = placeShape(randomShape(rng, 4), randomPose(rng, 4.0));
    const Polygon poly = randomPolygon(rng);
    const std::size_t n = poly.vertices.size();
    const double value = shapePolygonSignedDistance(shape, poly);
    // Reference gap between the tuples and the boundary edges (edges as zero-radius tuples).
    double ref_gap = kInf, edge_depth = 0.0;
    for (const Tuple& t : shape.tuples) {
      for (std::size_t i = 0; i < n; ++i) {
        const Tuple e{{poly.vertices[i], 0.0}, {poly.vertices[(i + 1) % n], 0.0}};
        const double g = convexMin2D([&](double s, double u) { return pairGap(t, e, s, u); });
        ref_gap = std::min(ref_gap, g);
        if (g < 0.0) {
          const std::array<Circle, 4> discs = pairDiscs(t, e);
          edge_depth = std::max(edge_depth, -supportReference(discs.data(), 4, Vec2{}, 2000).refined);
        }
      }
    }
    bool centre_inside = false;
    double circle_depth = 0.0;
    for (const Tuple& t : shape.tuples) {
      for (const Circle& ci : {t.a, t.b}) {
        const bool in = windingNumber(poly, ci.c) != 0;
        centre_inside = centre_inside || in;
        const double boundary = polygonBoundaryDistanceReference(poly, ci.c);
        circle_depth = std::max(circle_depth, ci.r - (in ? -boundary : boundary));
      }
    }
    if (std::abs(ref_gap) <= kBorder) continue;
    if (ref_gap > 0.0 && !centre_inside) {
      ++apart;
      CHECK(std::abs(value - ref_gap) <= kRefTol);
      gap_err.add(value - ref_gap);
      continue;
    }
    ++overlapping;
    contained += ref_gap > 0.0;  // shape inside the polygon without touching an edge
    const double ref_depth = std::max(edge_depth, circle_depth);
    CHECK(value < 0.0);
    CHECK(std::abs(-value - ref_depth) <= kRefTol);
    depth_err.add(-value - ref_depth);
    // The estimate never exceeds the true depth: any shorter translation keeps an overlap.
    for (int k = 0; k < 4; ++k) {
      const Vec2 move = unitFromAngle(rng.uni(-kPi, kPi)) * (-value * (1.0 - 1e-6));
      PlacedShape moved = shape;
      for (Tuple& t : moved.tuples) t.a.c += move, t.b.c += move;
      CHECK(shapePolygonSignedDistance(moved, poly) <= 1e-9);
    }
  }
  CHECK(apart > 200);
  CHECK(overlapping > 200);
  CHECK(contained > 10);
  report("shapePolygonSignedDistance gap vs brute force", gap_err);
  report("shapePolygonSignedDistance depth estimate vs brute force", depth_err);

  SUBCASE("hand-computed: car beside a wall") {
    const Polygon wall{{{-10, 2}, {10, 2}, {10, 3}, {-10, 3}}};
    const CtmatShape car = carShape();
    CHECK(shapePolygonSignedDistance(placeShape(car, Pose{}), wall) == doctest::Approx(1.1).epsilon(1e-12));
    CHECK(shapePolygonSignedDistance(placeShape(car, Pose{{0.0, 1.5}, 0.0}), wall) == doctest::Approx(-0.4).epsilon(1e-12));
    // Fully inside a big room polygon counts as overlap (the obstacle is solid).
    const Polygon block{{{-20, -20}, {20, -20}, {20, 20}, {-20, 20}}};
    CHECK(shapePolygonSignedDistance(placeShape(car, Pose{}), block) < -19.0);
  }
}

TEST_CASE("prepared tuple kernels agree with the exact kernels") {
  Rng rng(71);
  MaxError sd_err, sep_err;
  for (int c = 0; c < kCases; ++c) {
    const Tuple t = randomTuple(rng);
    const PreparedTuple pt = prepareTuple(t.a, t.b);
    for (int k = 0; k < 4; ++k) {
      const Vec2 x = rng.point(4.0);
      const double exact = signedDistanceToTuple(t, x);
      const double fast = preparedSignedDistance(pt, x);
      CHECK(std::abs(fast - exact) <= 1e-12);
      sd_err.add(fast - exact);
    }
    const Tuple q = randomTuple(rng, rng.point(3.0));
    const PreparedTuple pq = prepareTuple(q.a, q.b);
    const double exact = tupleSeparation(t, q);
    const double fast = preparedTupleSeparation(pt, pq);
    // Same sign (overlap iff overlap) and the same gap when apart.
    if (std::abs(exact) > kBorder) CHECK((fast > 0.0) == (exact > 0.0));
    if (exact > 0.0) {
      CHECK(std::abs(fast - exact) <= 1e-12);
      sep_err.add(fast - exact);
    }
  }
  report("preparedSignedDistance vs signedDistanceToTuple", sd_err);
  report("preparedTupleSeparation vs tupleSeparation (apart)", sep_err);
}

TEST_CASE("preparedShapeSeparation is exact up to need and above need beyond it") {
  Rng rng(72);
  int exact_cases = 0, bounded_cases = 0;
  for (int c = 0; c < kCases; ++c) {
    const CtmatShape sa = randomShape(rng, 4), sb = randomShape(rng, 4);
    const Pose pa = randomPose(rng, 3.0), pb = randomPose(rng, 3.0);
    PreparedShape a, b;
    placePrepared(prepareShape(sa), pa, a);
    placePrepared(prepareShape(sb), pb, b);
    const PlacedShape ea = placeShape(sa, pa), eb = placeShape(sb, pb);
    // Placement matches the engine's: same tuples, same bound.
    REQUIRE(a.t.size() == ea.tuples.size());
    CHECK(norm(a.bound.c - ea.bound.c) <= 1e-12);
    CHECK(a.bound.r == doctest::Approx(ea.bound.r).epsilon(1e-12));
    const double exact = shapeSeparation(ea, eb);
    const double need = rng.uni(-0.5, 2.0);
    const double fast = preparedShapeSeparation(a, b, need);
    if (std::abs(exact) <= kBorder) continue;
    if (exact <= need) {
      ++exact_cases;
      if (exact > 0.0) CHECK(std::abs(fast - exact) <= 1e-12);
      else CHECK(fast <= 0.0);
    } else {
      ++bounded_cases;
      CHECK(fast > need);
      CHECK(fast <= exact + 1e-12);  // a lower bound of the true separation
    }
    // Unlimited need: exact everywhere.
    const double full = preparedShapeSeparation(a, b, kInf);
    if (exact > 0.0) CHECK(std::abs(full - exact) <= 1e-12);
  }
  CHECK(exact_cases > 200);
  CHECK(bounded_cases > 200);
}

TEST_CASE("preparedPolygonSeparation matches shapePolygonSignedDistance in sign and gap") {
  Rng rng(73);
  int apart = 0, inside = 0;
  for (int c = 0; c < kCases; ++c) {
    const Polygon poly = randomPolygon(rng);
    // Connected shapes (the inside test looks at one tuple): a tapered capsule or the car.
    CtmatShape s = carShape();
    if (rng.integer(0, 1)) {
      const Tuple t = randomTuple(rng);
      s.circles = {t.a, t.b};
      s.edges = {{0, 1}};
    }
    const Pose pose = randomPose(rng, 4.0);
    PreparedShape a;
    placePrepared(prepareShape(s), pose, a);
    const PreparedShape edges = preparePolygonEdges(poly);
    const double exact = shapePolygonSignedDistance(placeShape(s, pose), poly);
    const double fast = preparedPolygonSeparation(a, edges, poly, kInf);
    if (std::abs(exact) <= kBorder) continue;
    CHECK((fast > 0.0) == (exact > 0.0));
    if (exact > 0.0) {
      ++apart;
      CHECK(std::abs(fast - exact) <= 1e-9);
    } else {
      ++inside;
    }
  }
  CHECK(apart > 100);
  CHECK(inside > 50);
}
