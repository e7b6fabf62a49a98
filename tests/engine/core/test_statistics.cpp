// engine/core/statistics.hpp.
#include <doctest/doctest.h>

#include "engine/core/statistics.hpp"

using namespace arvo;

TEST_CASE("median: the middle of an odd count, the mean of the middle two of an even one") {
  CHECK(median({3.0, 1.0, 2.0}) == 2.0);
  CHECK(median({4.0, 1.0, 3.0, 2.0}) == 2.5);
  CHECK(median({7.0}) == 7.0);
  CHECK(median({}) == 0.0);
  CHECK(median({1.0, 100.0, 2.0}) == 2.0);  // one outlier does not move it
}
