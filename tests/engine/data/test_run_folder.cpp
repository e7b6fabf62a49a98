// engine/data/run_folder: the one writer of a run folder (autorvo run, the editor's export).
#include <doctest/doctest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "engine/core/build_info.hpp"
#include "engine/core/io.hpp"
#include "engine/data/gzip.hpp"
#include "engine/data/run_folder.hpp"
#include "engine/data/trajectory_csv.hpp"
#include "../../scratch_dirs.hpp"

using namespace arvo;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() /
                     ("arvo-run-folder-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  arvo::testing::removeAtExit(d);
  return d;
}

std::vector<std::string> names(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

RunFolder sampleFolder() {
  registerEngineParams();
  RunMetadata meta;
  meta.scene = "scenes/head-on.json";
  meta.scene_sha256 = sha256Hex("{}");
  meta.scene_name = "head-on";
  meta.seed = 7;
  meta.method = "direct";
  meta.params = ParamSet::defaults();
  meta.dt = 1.0 / 30.0;
  meta.control_interval = 0.1;
  meta.steps = 2;
  meta.duration = 2.0 / 30.0;
  meta.threads = 2;
  meta.command = "autorvo run scenes/head-on.json --steps 2";
  RunFolder f;
  f.trajectories_csv = trajectoryCsvHeader(true) + "\n0,0,1,car,1,2,0,3,0,ahead\n";
  f.run = runJson(meta);
  f.metrics = nlohmann::json{{"agents", 1}, {"steps", 2}, {"collision_pairs", 0}};
  return f;
}

}  // namespace

TEST_CASE("run folder: run.json holds the metadata, every parameter, the version and build type") {
  const RunFolder f = sampleFolder();
  const nlohmann::json& j = f.run;
  CHECK(j["seed"] == 7);
  CHECK(j["scene"] == "scenes/head-on.json");
  CHECK(j["scene_sha256"] == sha256Hex("{}"));
  CHECK(j["method"] == "direct");
  CHECK(j["steps"] == 2);
  CHECK(j["threads"] == 2);
  CHECK(j["record_every"] == 1);
  CHECK(j["assets"] == "built-in");
  CHECK(j["version"] == buildVersion());
  CHECK(j["build_type"] == buildType());
  CHECK(j["params"].size() == ParamTable::instance().all().size());
  for (const ParamSpec& s : ParamTable::instance().all()) CHECK(j["params"].contains(s.name));
}

TEST_CASE("run folder: plain, then compressed, then plain again, each form replaces the other") {
  const fs::path d = scratch("forms") / "run";  // created by the writer, parents too
  RunFolder f = sampleFolder();
  writeRunFolder(d.string(), f);
  CHECK(names(d) == std::vector<std::string>{"metrics.json", "run.json", "trajectories.csv"});
  CHECK(readFile((d / "trajectories.csv").string()) == f.trajectories_csv);
  CHECK(readFile((d / "run.json").string()) == f.run.dump(2) + "\n");
  CHECK(readFile((d / "metrics.json").string()) == f.metrics.dump(2) + "\n");
  CHECK(loadTrajectoryCsv((d / "trajectories.csv").string()).size() == 1);

  f.compress = true;
  writeRunFolder(d.string(), f);
  CHECK(names(d) == std::vector<std::string>{"metrics.json", "run.json", "trajectories.csv.gz"});
  CHECK(gunzip(readFile((d / "trajectories.csv.gz").string()), "t") == f.trajectories_csv);
  CHECK(loadTrajectoryCsv(existingPlainOrGz((d / "trajectories.csv").string())).size() == 1);

  f.compress = false;
  f.scene_json = "{\"schema_version\": 1}\n";
  writeRunFolder(d.string(), f);
  CHECK(names(d) ==
        std::vector<std::string>{"metrics.json", "run.json", "scene.json", "trajectories.csv"});
  CHECK(readFile((d / "scene.json").string()) == f.scene_json);

  const fs::path e = scratch("no-trajectories");
  f.write_trajectories = false;
  f.scene_json.clear();
  writeRunFolder(e.string(), f);
  CHECK(names(e) == std::vector<std::string>{"metrics.json", "run.json"});
}

TEST_CASE("run folder: a folder that cannot be created is an error naming it, nothing is written") {
  const fs::path d = scratch("unwritable");
  std::ofstream(d / "file") << "a regular file, not a folder\n";
  const RunFolder f = sampleFolder();
  // Under a regular file (also for root, whom permissions do not stop) and onto one.
  for (const fs::path& target : {d / "file" / "run", d / "file"}) {
    const std::string expected = "cannot create the run folder '" + target.string() + "'";
    CHECK_THROWS_WITH_AS(writeRunFolder(target.string(), f), doctest::Contains(expected.c_str()),
                         std::runtime_error);
  }
  CHECK(names(d) == std::vector<std::string>{"file"});
  CHECK(readFile((d / "file").string()) == "a regular file, not a folder\n");
}

TEST_CASE("run folder: a file that cannot be written leaves the others complete, no temporaries") {
  const fs::path d = scratch("blocked");
  fs::create_directories(d / "metrics.json");  // a folder where metrics.json goes
  const RunFolder f = sampleFolder();
  CHECK_THROWS_WITH_AS(writeRunFolder(d.string(), f), doctest::Contains("metrics.json"),
                       std::runtime_error);
  CHECK(names(d) == std::vector<std::string>{"metrics.json", "run.json", "trajectories.csv"});
  CHECK(fs::is_directory(d / "metrics.json"));
  CHECK(readFile((d / "run.json").string()) == f.run.dump(2) + "\n");
}
