// `autorvo inspect` as a user runs it: one agent's decision record in text and JSON, and the
// errors for an agent that is not there, a method without a record and a bad time.
#include <doctest/doctest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "../scratch_dirs.hpp"
#include "tests/hardening/cli_util.hpp"

namespace fs = std::filesystem;
using hardening::CliResult;
using hardening::slurp;

namespace {

CliResult inspect(const std::string& args) { return hardening::runCli("inspect " + args); }

fs::path scratchDir(const std::string& name) {
  const fs::path d = hardening::tempDir("inspect-" + name);
  arvo::testing::removeAtExit(d);
  return d;
}

const std::string kWallEnd = std::string(AUTORVO_SOURCE_DIR) + "/docs/cases/bottleneck-wall-end.json";

}  // namespace

TEST_CASE("inspect: the car at the bottleneck's wall end backs out, in text and in JSON") {
  // docs/cases/bottleneck-wall-end.json: car 9 stopped with its nose at the wall end; with
  // liveness off it is boxed in and backs out (docs/autorvo-method.md, "Backing out of a jam").
  const fs::path dir = scratchDir("record");
  const std::string json = (dir / "record.json").string();
  const CliResult r = inspect(kWallEnd + " --at 2 --agent 9 --set autorvo.liveness=0 --json " + json);
  REQUIRE(r.rc == 0);
  CHECK(r.err.empty());
  CHECK(r.out.find("agent 9 (car) at t = 2.000 s") != std::string::npos);
  CHECK(r.out.find("(backing out)") != std::string::npos);
  CHECK(r.out.find("behaviour reverse") != std::string::npos);
  const nlohmann::json j = nlohmann::json::parse(slurp(json));
  CHECK(j["agent"] == 9);
  CHECK(j["type"] == "car");
  CHECK(j["method"] == "autorvo");
  CHECK(j["time_s"].get<double>() == doctest::Approx(2.0));
  CHECK(j["reversing"] == true);
  CHECK(j["behaviour"] == "reverse");
  // The JSON holds every candidate; the chosen one is among them, kept by the filter.
  REQUIRE(j["candidates"].size() == j["candidate_count"].get<std::size_t>());
  const int chosen = j["chosen"];
  REQUIRE(chosen >= 0);
  REQUIRE(static_cast<std::size_t>(chosen) < j["candidates"].size());
  const nlohmann::json& c = j["candidates"][static_cast<std::size_t>(chosen)];
  CHECK(c["feasible"] == true);
  CHECK(c["v_mps"] == j["chosen_candidate"]["v_mps"]);
  CHECK(c["steer_rad"] == j["chosen_candidate"]["steer_rad"]);
  CHECK(c["v_mps"].get<double>() <= 0.0);  // backing or standing, never forward into the wall
  int feasible = 0;
  for (const nlohmann::json& k : j["candidates"]) feasible += k["feasible"].get<bool>();
  CHECK(feasible == j["feasible_count"].get<int>());
  // The same command gives the same record (seeds come from the scene).
  const std::string again = (dir / "again.json").string();
  REQUIRE(inspect(kWallEnd + " --at 2 --agent 9 --set autorvo.liveness=0 -q --json " + again).rc == 0);
  CHECK(slurp(again) == slurp(json));
  fs::remove_all(dir);
}

TEST_CASE("inspect: a time between control steps inspects the last control step before it") {
  // dt 1/30 s, control interval 0.1 s: t = 2.08 s is inside the control step of t = 2.0 s.
  const fs::path dir = scratchDir("grid");
  const std::string json = (dir / "r.json").string();
  REQUIRE(inspect(kWallEnd + " --at 2.08 --agent 4 -q --json " + json).rc == 0);
  const nlohmann::json j = nlohmann::json::parse(slurp(json));
  CHECK(j["time_s"].get<double>() == doctest::Approx(2.0));
  CHECK(j["pedestrian"] == true);
  fs::remove_all(dir);
}

TEST_CASE("inspect: no such agent or one gone to its goal exits 3, no record method or bad time exits 2") {
  const fs::path dir = scratchDir("errors");
  const std::string json = (dir / "r.json").string();
  const CliResult unknown = inspect(kWallEnd + " --at 1 --agent 77 --json " + json);
  CHECK(unknown.rc == 3);
  CHECK(unknown.err.find("bottleneck-wall-end.json:/agents: no agent with id 77") != std::string::npos);
  // Tricycle 5 reaches its goal at 11.6 s and the scene removes agents there.
  const CliResult gone = inspect(kWallEnd + " --at 20 --agent 5 --json " + json);
  CHECK(gone.rc == 3);
  CHECK(gone.err.find("agent 5 left the world") != std::string::npos);
  const CliResult orca = inspect(kWallEnd + " --at 1 --agent 9 --method orca --json " + json);
  CHECK(orca.rc == 2);
  CHECK(orca.err.find("method 'orca' keeps no decision record") != std::string::npos);
  const CliResult negative = inspect(kWallEnd + " --at -1 --agent 9 --json " + json);
  CHECK(negative.rc == 2);
  CHECK(negative.err.find("--at must be a time >= 0") != std::string::npos);
  CHECK_FALSE(fs::exists(json));  // nothing written on any error
  fs::remove_all(dir);
}
