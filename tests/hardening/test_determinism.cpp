// Determinism as a user checks it: `autorvo run --threads N` writes byte-identical trajectories.csv
// across two runs and across 1, 2 and 4 decide threads, for each navigation method. Scope: the same
// binary on the same platform (README, "Determinism").
#include <doctest/doctest.h>

#include <string>

#include "engine/core/io.hpp"
#include "tests/hardening/cli_util.hpp"

using namespace hardening;

namespace {

// dense-mix: 48 cars, bicycles and pedestrians in one square, so agents interact within the first
// control steps; 60 steps = 2 s, 20 decision rounds.
std::string trajectoriesHash(const std::string& method, int threads, const fs::path& out) {
  const std::string scene = kSourceDir + "/scenes/dense-mix.json";
  const CliResult r = runCli("run " + quoted(scene) + " --method " + method + " --steps 60 --threads " +
                             std::to_string(threads) + " -q --out " + quoted(out.string()));
  INFO(method << " --threads " << threads << ": " << r.err);
  REQUIRE(r.rc == 0);
  const std::string csv = slurp(out / "trajectories.csv");
  REQUIRE(csv.size() > 1000);
  return arvo::sha256Hex(csv);
}

void checkMethod(const std::string& method) {
  const fs::path dir = tempDir("det-" + method);
  const std::string first = trajectoriesHash(method, 1, dir / "t1a");
  CHECK(trajectoriesHash(method, 1, dir / "t1b") == first);
  CHECK(trajectoriesHash(method, 2, dir / "t2") == first);
  CHECK(trajectoriesHash(method, 4, dir / "t4") == first);
  MESSAGE(method << " trajectories.csv sha256 " << first);
  fs::remove_all(dir);
}

}  // namespace

TEST_CASE("determinism: autorvo trajectories hash identically across runs and 1, 2, 4 threads") {
  checkMethod("autorvo");
}

TEST_CASE("determinism: cnd trajectories hash identically across runs and 1, 2, 4 threads") {
  checkMethod("cnd");
}

TEST_CASE("determinism: orca trajectories hash identically across runs and 1, 2, 4 threads") {
  checkMethod("orca");
}
