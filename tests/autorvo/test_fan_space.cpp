#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "autorvo/fan_space.hpp"

using namespace arvo;

namespace {

FanFrame carFan() {
  FanFrame f;
  f.apex = {0, 0};
  f.heading = 0.0;
  f.span = 0.61;
  f.range = 10.0;
  return f;
}

}  // namespace

TEST_CASE("one disc dead ahead: two symmetric gaps, widths w1 + w2, detour to the right") {
  const FanFrame f = carFan();
  std::vector<Occlusion> occ;
  addCircleOcclusion(f, Circle{{5, 0}, 1.0}, 7, occ);
  std::vector<FanGap> gaps;
  const double free_width = 1.5 * 1.8;
  buildFanGaps(f, occ, free_width, gaps);

  const double beta = std::asin(1.0 / 5.0);        // half-width of the disc seen from the apex
  const double tangent = std::sqrt(25.0 - 1.0);    // apex to tangent point
  REQUIRE(occ.size() == 1);
  CHECK(occ[0].lo == doctest::Approx(-beta));
  CHECK(occ[0].hi == doctest::Approx(beta));
  CHECK(occ[0].source == 7);
  CHECK(norm(occ[0].hi_point - f.apex) == doctest::Approx(tangent));

  REQUIRE(gaps.size() == 2);
  // Right gap: the steering limit (fan vertex at D_n) and the tangent point at -beta.
  const double half = 0.5 * (0.61 - beta);
  const double width = (10.0 + tangent) * std::sin(half);
  CHECK(gaps[0].lo == doctest::Approx(-0.61));
  CHECK(gaps[0].hi == doctest::Approx(-beta));
  CHECK(gaps[0].lo_limit);
  CHECK_FALSE(gaps[0].hi_limit);
  CHECK(gaps[0].width == doctest::Approx(width));
  CHECK(gaps[1].width == doctest::Approx(width));
  CHECK(gaps[0].free);  // 3.02 m > 2.7 m
  CHECK(gaps[1].free);

  // Goal straight ahead is occluded; both gaps are equally near, so the right one is taken, and
  // d° passes the tangent point at half the agent's width (0.9 m).
  const PreferredDirection pd = choosePreferredDirection(f, gaps, 0.0, 1.8);
  CHECK(pd.detour);
  CHECK_FALSE(pd.goal_free);
  CHECK(pd.gap == 0);
  CHECK(pd.rel == doctest::Approx(-beta - std::asin(0.9 / tangent)));
  CHECK(pd.rel == doctest::Approx(-0.3861188).epsilon(1e-6));
  // The ray apex + s d° really passes 0.9 m from the tangent point.
  const Vec2 dir = unitFromAngle(pd.rel);
  CHECK(std::abs(cross(dir, occ[0].lo_point - f.apex)) == doctest::Approx(0.9));
}

TEST_CASE("goal direction inside a free gap: d° = h") {
  const FanFrame f = carFan();
  std::vector<Occlusion> occ;
  addCircleOcclusion(f, Circle{{5, 0}, 1.0}, 0, occ);
  std::vector<FanGap> gaps;
  buildFanGaps(f, occ, 2.7, gaps);
  const PreferredDirection pd = choosePreferredDirection(f, gaps, 0.4, 1.8);
  CHECK(pd.goal_free);
  CHECK_FALSE(pd.detour);
  CHECK(pd.rel == 0.4);
  CHECK(pd.gap == 1);
  // A goal outside the fan is tested at the nearest steering limit but d° stays h itself.
  const PreferredDirection behind = choosePreferredDirection(f, gaps, 2.5, 1.8);
  CHECK(behind.goal_free);
  CHECK(behind.rel == 2.5);
  CHECK(goalDirectionFree(f, gaps, -2.5, 1.8));
}

TEST_CASE("goal direction in a free gap but too close to its side: detour within that gap") {
  const FanFrame f = carFan();
  std::vector<Occlusion> occ;
  addCircleOcclusion(f, Circle{{5, 0}, 1.0}, 0, occ);
  std::vector<FanGap> gaps;
  buildFanGaps(f, occ, 2.7, gaps);
  const double beta = std::asin(0.2), tangent = std::sqrt(24.0);
  // 0.05 rad past the tangent ray the tangent point is only 0.24 m from the ray: no room for
  // half of a 1.8 m body.
  const double goal = beta + 0.05;
  CHECK(gapContaining(gaps, goal) == 1);
  CHECK_FALSE(fitsInGap(f, gaps[1], goal, 1.8));
  CHECK_FALSE(goalDirectionFree(f, gaps, goal, 1.8));
  CHECK(goalDirectionFree(f, gaps, goal, 0.4));  // a narrow agent fits
  const PreferredDirection pd = choosePreferredDirection(f, gaps, goal, 1.8);
  CHECK(pd.detour);
  CHECK(pd.gap == 1);
  CHECK(pd.rel == doctest::Approx(beta + std::asin(0.9 / tangent)));
  CHECK(fitsInGap(f, gaps[1], pd.rel + 1e-9, 1.8));
  // Next to a steering limit no room is needed: the limit is not an obstacle.
  CHECK(fitsInGap(f, gaps[1], 0.61, 1.8));
}

TEST_CASE("no free gap: d° = h") {
  const FanFrame f = carFan();
  std::vector<Occlusion> occ;
  addCircleOcclusion(f, Circle{{5, 0}, 1.0}, 0, occ);
  std::vector<FanGap> gaps;
  buildFanGaps(f, occ, 4.0, gaps);  // both gaps are 3.02 m wide: not free
  REQUIRE(gaps.size() == 2);
  CHECK_FALSE(gaps[0].free);
  CHECK_FALSE(gaps[1].free);
  const PreferredDirection pd = choosePreferredDirection(f, gaps, 0.1, 1.8);
  CHECK_FALSE(pd.detour);
  CHECK_FALSE(pd.goal_free);
  CHECK(pd.rel == 0.1);
  CHECK(pd.gap == -1);
}

TEST_CASE("empty fan: one gap between the steering limits, width 2 D_n sin(span)") {
  const FanFrame f = carFan();
  std::vector<Occlusion> occ;
  std::vector<FanGap> gaps;
  buildFanGaps(f, occ, 2.7, gaps);
  REQUIRE(gaps.size() == 1);
  CHECK(gaps[0].lo_limit);
  CHECK(gaps[0].hi_limit);
  CHECK(gaps[0].width == doctest::Approx(20.0 * std::sin(0.61)));
}

TEST_CASE("nearest free gap wins over a tie-break, the detour enters from the side nearer h") {
  FanFrame f = carFan();
  f.heading = 1.0;  // relative angles do not depend on the world heading
  std::vector<Occlusion> occ;
  // Disc right of centre at relative angle -0.1: the left gap is nearer the goal (rel 0).
  const double a = -0.1;
  addCircleOcclusion(f, Circle{f.apex + unitFromAngle(1.0 + a) * 5.0, 1.0}, 0, occ);
  std::vector<FanGap> gaps;
  buildFanGaps(f, occ, 2.7, gaps);
  REQUIRE(gaps.size() == 2);
  const double beta = std::asin(0.2);
  CHECK(gaps[1].lo == doctest::Approx(a + beta));
  const PreferredDirection pd = choosePreferredDirection(f, gaps, -0.05, 1.8);
  REQUIRE(pd.gap == 1);
  CHECK(pd.rel == doctest::Approx(a + beta + std::asin(0.9 / std::sqrt(24.0))));
}

TEST_CASE("merging overlapping discs and the width of a gap between two occluders") {
  FanFrame f;
  f.apex = {0, 0};
  f.heading = 0.0;
  f.span = kPi / 2;  // pedestrian fan
  f.range = 4.0;
  std::vector<Occlusion> occ;
  // Two overlapping discs on the right merge into one occlusion; one disc on the left.
  addCircleOcclusion(f, Circle{{2, -2}, 0.5}, 0, occ);
  addCircleOcclusion(f, Circle{{2, -1.6}, 0.5}, 1, occ);
  addCircleOcclusion(f, Circle{{2, 1.5}, 0.5}, 2, occ);
  std::vector<FanGap> gaps;
  buildFanGaps(f, occ, 0.75, gaps);
  REQUIRE(occ.size() == 2);
  REQUIRE(gaps.size() == 3);
  const FanGap& mid = gaps[1];
  // Boundary points: tangent point of disc 1 (upper edge of the merged pair) and of disc 2.
  const double d1 = std::hypot(2.0, 1.6), d2 = std::hypot(2.0, 1.5);
  const double hi1 = std::atan2(-1.6, 2.0) + std::asin(0.5 / d1);
  const double lo2 = std::atan2(1.5, 2.0) - std::asin(0.5 / d2);
  CHECK(mid.lo == doctest::Approx(hi1));
  CHECK(mid.hi == doctest::Approx(lo2));
  const double half = 0.5 * (lo2 - hi1);
  const double w = std::sqrt(d1 * d1 - 0.25) * std::sin(half) + std::sqrt(d2 * d2 - 0.25) * std::sin(half);
  CHECK(mid.width == doctest::Approx(w));
  CHECK(mid.free);
  CHECK(gapContaining(gaps, 0.0) == 1);
  CHECK(gapContaining(gaps, -0.7) == -1);
}

TEST_CASE("a disc behind the apex wraps correctly, an apex inside an occluder blocks all") {
  FanFrame f;
  f.apex = {0, 0};
  f.heading = 0.0;
  f.span = kPi / 2;
  f.range = 4.0;
  std::vector<Occlusion> occ;
  // Centre at 170 deg, half-width 60 deg: only [110, 180] and [-180, -170] of it exist, all
  // outside +-90 deg, so nothing is occluded.
  addCircleOcclusion(f, Circle{unitFromAngle(170.0 * kPi / 180.0) * 2.0, 2.0 * std::sin(kPi / 3)},
                     0, occ);
  CHECK(occ.empty());
  // Centre at 150 deg with half-width 70 deg reaches 80 deg.
  addCircleOcclusion(f, Circle{unitFromAngle(150.0 * kPi / 180.0) * 2.0, 2.0 * std::sin(70.0 * kPi / 180.0)},
                     0, occ);
  REQUIRE(occ.size() == 1);
  CHECK(occ[0].lo == doctest::Approx(80.0 * kPi / 180.0));
  CHECK(occ[0].hi == doctest::Approx(kPi / 2));
  occ.clear();
  addCircleOcclusion(f, Circle{{0.1, 0}, 0.5}, 0, occ);
  std::vector<FanGap> gaps;
  buildFanGaps(f, occ, 0.1, gaps);
  CHECK(gaps.empty());
}

TEST_CASE("tuples occlude their angular hull, segments are clipped to the fan radius") {
  const FanFrame f = carFan();
  std::vector<Occlusion> occ;
  // A capsule across the road 6 m ahead from y = -1 to y = 1, radius 0.3.
  addTupleOcclusion(f, Tuple{{{6, -1}, 0.3}, {{6, 1}, 0.3}}, 0, occ);
  REQUIRE(occ.size() == 1);
  const double d = std::hypot(6.0, 1.0);
  CHECK(occ[0].hi == doctest::Approx(std::atan2(1.0, 6.0) + std::asin(0.3 / d)));
  CHECK(occ[0].lo == doctest::Approx(-occ[0].hi));

  // A wall x = 8 from y = -20 to 20: clipped to radius 10 it spans +-acos(0.8) > span.
  occ.clear();
  addSegmentOcclusion(f, {8, -20}, {8, 20}, 0, occ);
  REQUIRE(occ.size() == 1);
  CHECK(occ[0].lo == doctest::Approx(-0.61));
  CHECK(occ[0].hi == doctest::Approx(0.61));
  // With the radius cut at 8.5 m (goal closer than the wall's ends) it spans +-acos(8/8.5).
  FanFrame g = f;
  g.cut = 8.5;
  occ.clear();
  addSegmentOcclusion(g, {8, -20}, {8, 20}, 0, occ);
  REQUIRE(occ.size() == 1);
  CHECK(occ[0].hi == doctest::Approx(std::acos(8.0 / 8.5)));
  // Entirely beyond the cut: ignored.
  g.cut = 7.0;
  occ.clear();
  addSegmentOcclusion(g, {8, -20}, {8, 20}, 0, occ);
  addCircleOcclusion(g, Circle{{9, 0}, 1.0}, 0, occ);
  CHECK(occ.empty());

  // A square polygon obstacle ahead occludes the angular hull of its near part.
  occ.clear();
  Polygon box;
  box.vertices = {{4, -1}, {6, -1}, {6, 1}, {4, 1}};
  addPolygonOcclusions(f, box, 3, occ);
  std::vector<FanGap> gaps;
  buildFanGaps(f, occ, 2.7, gaps);
  REQUIRE(occ.size() == 1);
  CHECK(occ[0].lo == doctest::Approx(-std::atan2(1.0, 4.0)));
  CHECK(occ[0].hi == doctest::Approx(std::atan2(1.0, 4.0)));
  CHECK(norm(occ[0].hi_point - Vec2{4, 1}) < 1e-12);
}
