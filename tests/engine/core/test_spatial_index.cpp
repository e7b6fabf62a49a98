// SpatialIndex: grid queries must equal a brute-force scan exactly, in ascending order.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "engine/core/spatial_index.hpp"

using namespace arvo;

namespace {

// Same predicate as the documented contract: |c - centre| <= radius + r.
std::vector<int> bruteForce(const std::vector<Circle>& items, Vec2 centre, double radius) {
  std::vector<int> out;
  for (int i = 0; i < int(items.size()); ++i) {
    if (norm(items[std::size_t(i)].c - centre) <= radius + items[std::size_t(i)].r) {
      out.push_back(i);
    }
  }
  return out;
}

std::vector<Circle> randomCircles(std::mt19937_64& rng, int n, double extent, double max_r) {
  std::uniform_real_distribution<double> coord(-extent, extent), radius(0.0, max_r);
  std::vector<Circle> items(static_cast<std::size_t>(n));
  for (Circle& c : items) c = {{coord(rng), coord(rng)}, radius(rng)};
  return items;
}

// Runs `queries` random queries (centres spread beyond the items' area) and compares.
int compareRandomQueries(const SpatialIndex& index, const std::vector<Circle>& items,
                         std::mt19937_64& rng, int queries, double extent, double max_radius) {
  std::uniform_real_distribution<double> coord(-1.5 * extent, 1.5 * extent),
      radius(0.0, max_radius);
  std::vector<int> got;
  int nonempty = 0;
  for (int q = 0; q < queries; ++q) {
    const Vec2 centre{coord(rng), coord(rng)};
    const double r = radius(rng);
    index.query(centre, r, got);
    const std::vector<int> want = bruteForce(items, centre, r);
    CHECK(got == want);
    if (!want.empty()) ++nonempty;
  }
  return nonempty;
}

}  // namespace

TEST_CASE("query equals brute force on random sets") {
  std::mt19937_64 rng(1234);
  SpatialIndex index;
  struct Config {
    int n;
    double extent, max_r, cell, max_query;
  };
  // Dense and sparse sets, cells smaller and larger than the circles, small and large queries.
  const Config configs[] = {{500, 100.0, 2.5, 5.0, 15.0},  {2000, 50.0, 0.5, 2.0, 6.0},
                            {100, 500.0, 3.0, 10.0, 80.0}, {1, 10.0, 1.0, 5.0, 20.0},
                            {300, 20.0, 8.0, 0.7, 4.0},    {1000, 200.0, 2.4, 5.0, 400.0}};
  int total_queries = 0;
  for (const Config& cfg : configs) {
    CAPTURE(cfg.n);
    CAPTURE(cfg.cell);
    const std::vector<Circle> items = randomCircles(rng, cfg.n, cfg.extent, cfg.max_r);
    index.build(items, cfg.cell);
    CHECK(index.items().size() == items.size());
    const int nonempty = compareRandomQueries(index, items, rng, 400, cfg.extent, cfg.max_query);
    total_queries += 400;
    CHECK(nonempty > 0);  // the comparison is not vacuous
  }
  CHECK(total_queries >= 1000);
}

TEST_CASE("query results are exact at the boundary and sorted") {
  // Items on a line at integer spacing: a query radius that exactly touches an item includes it.
  std::vector<Circle> items;
  for (int i = 0; i < 20; ++i) items.push_back({{double(i), 0.0}, 0.0});
  SpatialIndex index;
  index.build(items, 3.0);
  std::vector<int> out;
  index.query({5.0, 0.0}, 2.0, out);
  CHECK(out == std::vector<int>{3, 4, 5, 6, 7});
  // Item radii count: a 0.5 m circle at 8.5 comes within 2 m of 5.0 only through its radius.
  items.push_back({{8.5, 0.0}, 1.5});
  index.build(items, 3.0);
  index.query({5.0, 0.0}, 2.0, out);
  CHECK(out == std::vector<int>{3, 4, 5, 6, 7, 20});
  // Duplicate positions are all returned, in index order.
  std::vector<Circle> dup(10, Circle{{1.0, 1.0}, 0.1});
  index.build(dup, 5.0);
  index.query({1.0, 1.0}, 0.0, out);
  CHECK(out == std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9});
}

TEST_CASE("empty sets and degenerate queries") {
  SpatialIndex index;
  std::vector<int> out{42};
  index.query({0.0, 0.0}, 10.0, out);  // never built
  CHECK(out.empty());
  index.build({}, 5.0);
  out = {7};
  index.query({0.0, 0.0}, 1e9, out);
  CHECK(out.empty());

  const std::vector<Circle> items = {{{0.0, 0.0}, 1.0}, {{3.0, 0.0}, 0.0}};
  index.build(items, 5.0);
  index.query({std::numeric_limits<double>::quiet_NaN(), 0.0}, 5.0, out);
  CHECK(out.empty());
  index.query({0.0, 0.0}, std::numeric_limits<double>::quiet_NaN(), out);
  CHECK(out.empty());
  // Negative radius: the circle must overlap the centre by that much.
  index.query({0.5, 0.0}, -0.4, out);
  CHECK(out == std::vector<int>{0});
  index.query({0.5, 0.0}, -0.6, out);
  CHECK(out.empty());
  index.query({0.0, 0.0}, -std::numeric_limits<double>::infinity(), out);
  CHECK(out.empty());
  // Invalid cell sizes fall back to a default instead of dividing by zero.
  for (const double cell : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN()}) {
    index.build(items, cell);
    index.query({0.0, 0.0}, 3.0, out);
    CHECK(out == std::vector<int>{0, 1});
  }
}

TEST_CASE("huge radii return everything and far-away queries return nothing") {
  std::mt19937_64 rng(5);
  const std::vector<Circle> items = randomCircles(rng, 800, 100.0, 2.0);
  SpatialIndex index;
  index.build(items, 5.0);
  std::vector<int> out;
  for (const double r : {1e4, 1e12, 1e300, std::numeric_limits<double>::infinity()}) {
    index.query({17.0, -3.0}, r, out);
    REQUIRE(out.size() == items.size());
    for (int i = 0; i < int(out.size()); ++i) CHECK(out[std::size_t(i)] == i);
  }
  for (const Vec2 far : {Vec2{1e6, 0.0}, Vec2{-1e15, 1e15}, Vec2{0.0, -1e300}}) {
    index.query(far, 50.0, out);
    CHECK(out.empty());
    index.query(far, 1e9, out);
    CHECK(out == bruteForce(items, far, 1e9));
  }
}

TEST_CASE("items far outside the main area stay exact and findable") {
  std::mt19937_64 rng(77);
  std::vector<Circle> items = randomCircles(rng, 1000, 60.0, 2.4);
  // Outliers at growing distances, including near the limits of double range.
  items.push_back({{1e5, 3.0}, 1.0});
  items.push_back({{-2e7, -5e6}, 2.0});
  items.push_back({{4e12, -4e12}, 0.5});
  items.push_back({{-1e300, 1e300}, 0.5});
  items.push_back({{1e300, -1e300}, 0.5});
  SpatialIndex index;
  index.build(items, 5.0);
  compareRandomQueries(index, items, rng, 1000, 60.0, 12.0);
  std::vector<int> out;
  for (int i = 1000; i < int(items.size()); ++i) {
    const Circle& outlier = items[std::size_t(i)];
    index.query(outlier.c, 0.0, out);
    CHECK(out == bruteForce(items, outlier.c, 0.0));
    CHECK(out == std::vector<int>{i});
  }
  // Non-finite items are never returned, and do not disturb the rest.
  items.push_back({{std::numeric_limits<double>::quiet_NaN(), 0.0}, 1.0});
  items.push_back({{std::numeric_limits<double>::infinity(), 0.0}, 1.0});
  index.build(items, 5.0);
  compareRandomQueries(index, items, rng, 200, 60.0, 12.0);
  index.query({0.0, 0.0}, std::numeric_limits<double>::infinity(), out);
  CHECK(out.size() == items.size() - 2);
}

TEST_CASE("rebuilding reuses the index and queries are deterministic") {
  std::mt19937_64 rng(9);
  SpatialIndex index;
  std::vector<int> first, second;
  for (int round = 0; round < 5; ++round) {
    const std::vector<Circle> items = randomCircles(rng, 200 + 150 * round, 80.0, 2.0);
    index.build(items, 4.0 + round);
    std::mt19937_64 query_rng(round);
    compareRandomQueries(index, items, query_rng, 200, 80.0, 20.0);
    index.query({1.0, 2.0}, 25.0, first);
    SpatialIndex copy;
    copy.build(items, 4.0 + round);
    copy.query({1.0, 2.0}, 25.0, second);
    CHECK(first == second);
  }
}
