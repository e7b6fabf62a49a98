// File > Export run without a window (gui/run_export.hpp): the editor's run written as the run
// folder `autorvo run` writes, read back, compared with autorvo run's own, and refused cleanly.
#include <doctest/doctest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "engine/core/io.hpp"
#include "engine/data/gzip.hpp"
#include "engine/data/run_folder.hpp"
#include "engine/data/trajectory_csv.hpp"
#include "gui/editor_model.hpp"
#include "gui/run_export.hpp"
#include "gui/simulation.hpp"
#include "../scratch_dirs.hpp"

namespace fs = std::filesystem;
using namespace arvo;
using namespace arvo::gui;

namespace {

std::string scenePath(const std::string& name) {
  return std::string(AUTORVO_SOURCE_DIR) + "/scenes/" + name;
}

fs::path tempDir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("autorvo-gui-export-" + name + "-" + std::to_string(::getpid()));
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

nlohmann::json readJson(const fs::path& p) { return nlohmann::json::parse(readFile(p.string())); }

/// metrics.json without its wall-clock fields (as scripts/check_metrics_identical compares).
nlohmann::json withoutTiming(nlohmann::json m) {
  for (const char* k : {"wall_s", "mean_update_us"}) m.erase(k);
  return m;
}

/// Every timeline frame's agents, as trajectory rows, equal the rows of that frame in the CSV.
void checkRowsAreTheTimeline(const Simulation& sim, const std::vector<TrajectoryRow>& rows) {
  std::map<std::int64_t, std::vector<const TrajectoryRow*>> by_frame;
  for (const TrajectoryRow& r : rows) by_frame[r.frame].push_back(&r);
  REQUIRE(by_frame.size() == sim.world().stepCount() + 1);  // every step, frame 0 included
  for (const Frame& f : sim.timeline()) {
    const auto it = by_frame.find(static_cast<std::int64_t>(f.step));
    REQUIRE(it != by_frame.end());
    REQUIRE(it->second.size() == f.agents.size());
    for (std::size_t i = 0; i < f.agents.size(); ++i) {
      const Agent& a = f.agents[i];
      const TrajectoryRow& r = *it->second[i];
      const AgentType& type = sim.world().types()[a.type_index];
      const Vec2 c = footprintCentreOf(type, a.state);
      CHECK(r.id == a.id);
      CHECK(r.type == type.name);
      CHECK(r.t == f.time);
      CHECK(r.x == c.x);  // exact: the CSV holds 17 significant digits
      CHECK(r.y == c.y);
      CHECK(r.heading == a.state.theta);
      CHECK(r.speed == a.state.v);
      CHECK(r.steer == a.state.phi);
    }
  }
}

}  // namespace

TEST_CASE("export: the run reads back as the simulated states, plain and gzip, with run.json") {
  Editor ed;
  ed.open(scenePath("bottleneck.json"));
  Simulation sim;
  sim.load(ed.scene());
  sim.run(75);
  sim.scrub(10);  // scrubbed back: the export is still the whole run
  const fs::path d = tempDir("read-back");

  RunExportOptions o;
  o.dir = (d / "plain").string();
  const RunExportResult plain = exportRun(sim.history(), o);
  INFO(plain.message);
  REQUIRE(plain.ok);
  CHECK(plain.steps == 75);
  CHECK_FALSE(plain.scene_copied);
  CHECK(plain.scene == scenePath("bottleneck.json"));  // saved and unchanged: its own file
  CHECK(names(d / "plain") ==
        std::vector<std::string>{"metrics.json", "run.json", "trajectories.csv"});
  checkRowsAreTheTimeline(sim, loadTrajectoryCsv((d / "plain" / "trajectories.csv").string()));

  o.dir = (d / "gz").string();
  o.compress = true;
  const RunExportResult gz = exportRun(sim.history(), o);
  REQUIRE(gz.ok);
  CHECK(gz.message.find("trajectories.csv.gz") != std::string::npos);
  CHECK(names(d / "gz") ==
        std::vector<std::string>{"metrics.json", "run.json", "trajectories.csv.gz"});
  const std::string csv = readFile((d / "plain" / "trajectories.csv").string());
  CHECK(gunzip(readFile((d / "gz" / "trajectories.csv.gz").string()), "gz") == csv);
  // The reader every command uses takes the .gz by the plain name.
  checkRowsAreTheTimeline(
      sim, loadTrajectoryCsv(existingPlainOrGz((d / "gz" / "trajectories.csv").string())));

  const nlohmann::json run = readJson(d / "plain" / "run.json");
  CHECK(run["scene"] == scenePath("bottleneck.json"));
  CHECK(run["scene_sha256"] == sha256Hex(readFile(scenePath("bottleneck.json"))));
  CHECK(run["scene_name"] == ed.scene().name);
  CHECK(run["method"] == sim.method());
  CHECK(run["seed"] == sim.runSeed());
  CHECK(run["steps"] == 75);
  CHECK(run["duration"].get<double>() == sim.world().time());
  CHECK(run["record_every"] == 1);
  CHECK(run["params"] == resolvedParamsJson(sim.params()));
  CHECK(run["command"].get<std::string>().rfind(
            "autorvo run " + scenePath("bottleneck.json") + " --method autorvo --seed 1 --steps 75",
            0) == 0);
  CHECK(run["command"].get<std::string>().find("--out " + (d / "plain").string()) !=
        std::string::npos);
  CHECK_FALSE(run.contains("live_changes"));
  const nlohmann::json m = readJson(d / "plain" / "metrics.json");
  CHECK(m["agents"] == ed.scene().agents.size());
  CHECK(m["steps"] == 75);
  CHECK(m["collision_pairs"] == sim.stats().collisions_total);
  CHECK(withoutTiming(readJson(d / "gz" / "metrics.json")) == withoutTiming(m));

  // Plain again into the .gz folder: the other form goes, as with autorvo run.
  o.compress = false;
  REQUIRE(exportRun(sim.history(), o).ok);
  CHECK(names(d / "gz") == std::vector<std::string>{"metrics.json", "run.json", "trajectories.csv"});
}

TEST_CASE("export: unsaved edits go to DIR/scene.json, live changes to run.json's live_changes") {
  Editor ed;
  ed.open(scenePath("head-on.json"));
  ed.selectAgent(0);
  ed.moveSelected({0.0, 0.5});  // unsaved
  REQUIRE(ed.dirty());
  Simulation sim;
  sim.load(ed.scene());
  sim.run(20);
  REQUIRE(sim.setParam("autorvo.a", 4.0) == "");
  REQUIRE(sim.setMethod("cnd"));
  sim.run(25);
  const fs::path d = tempDir("unsaved");
  RunExportOptions o;
  o.dir = (d / "run").string();
  const RunExportResult r = exportRun(sim.history(), o);
  INFO(r.message);
  REQUIRE(r.ok);
  CHECK(r.scene_copied);
  CHECK(r.scene == (d / "run" / "scene.json").string());
  CHECK(r.live_changes == 2);
  CHECK(r.message.find("live_changes") != std::string::npos);
  const Scene copy = loadScene(r.scene, builtinTypes());
  CHECK(sceneToJson(copy) == sceneToJson(ed.scene()));
  const nlohmann::json run = readJson(d / "run" / "run.json");
  CHECK(run["scene"] == r.scene);
  CHECK(run["scene_sha256"] == sha256Hex(readFile(r.scene)));
  CHECK(run["method"] == "autorvo");  // the run's start; the switch is a live change
  CHECK(run["params"]["autorvo.a"] == ed.scene().params.get("autorvo.a"));
  REQUIRE(run["live_changes"].size() == 2);
  CHECK(run["live_changes"][0]["step"] == 20);
  CHECK(run["live_changes"][0]["set"] == nlohmann::json{{"autorvo.a", 4.0}});
  CHECK_FALSE(run["live_changes"][0].contains("method"));
  CHECK(run["live_changes"][1]["method"] == "cnd");
  CHECK(run["live_changes"][1]["set"].empty());
  // With the changes replayed at their steps the rows are still the states shown.
  checkRowsAreTheTimeline(sim, loadTrajectoryCsv((d / "run" / "trajectories.csv").string()));

  // Saved after the run started: the simulated scene has no path, the editor's file holds it.
  const fs::path saved = d / "saved.json";
  ed.save(saved.string());
  REQUIRE(sim.history().scene.path != saved.string());
  o.dir = (d / "saved").string();
  o.scene_file = saved.string();
  const RunExportResult sv = exportRun(sim.history(), o);
  REQUIRE(sv.ok);
  CHECK_FALSE(sv.scene_copied);
  CHECK(sv.scene == saved.string());
  CHECK(readJson(d / "saved" / "run.json")["scene_sha256"] == sha256Hex(readFile(saved.string())));
  // A file that no longer holds the simulated scene is not named: the copy is.
  ed.moveSelected({0.0, 0.5});
  ed.save(saved.string());
  const RunExportResult edited = exportRun(sim.history(), o);
  REQUIRE(edited.ok);
  CHECK(edited.scene_copied);
  o.scene_file.clear();

  // A parameter changed at t = 0, before the first step, is the run's setting, not a change.
  Simulation s0;
  s0.load(ed.scene());
  REQUIRE(s0.setParam("autorvo.a", 2.5) == "");
  s0.run(5);
  o.dir = (d / "at-zero").string();
  const RunExportResult z = exportRun(s0.history(), o);
  REQUIRE(z.ok);
  CHECK(z.live_changes == 0);
  const nlohmann::json run0 = readJson(d / "at-zero" / "run.json");
  CHECK(run0["params"]["autorvo.a"] == 2.5);
  CHECK(run0["command"].get<std::string>().find("--set autorvo.a=2.5") != std::string::npos);
}

TEST_CASE("export: a folder that cannot be written gives a message and leaves nothing behind") {
  Editor ed;
  ed.open(scenePath("head-on.json"));
  Simulation sim;
  sim.load(ed.scene());
  sim.run(10);
  const fs::path d = tempDir("unwritable");
  std::ofstream(d / "file") << "not a folder\n";
  // Under a regular file and onto one (root is not stopped by permissions; these stop everyone).
  for (const fs::path& target : {d / "file" / "run", d / "file"}) {
    RunExportOptions o;
    o.dir = target.string();
    const RunExportResult r = exportRun(sim.history(), o);
    CHECK_FALSE(r.ok);
    CHECK(r.message.find("cannot create the run folder '" + target.string() + "'") !=
          std::string::npos);
  }
  CHECK(names(d) == std::vector<std::string>{"file"});
  CHECK(readFile((d / "file").string()) == "not a folder\n");

  // A file of the folder that cannot be written: the error names it, the files written before
  // it are complete, and no temporary is left.
  fs::create_directories(d / "blocked" / "metrics.json");
  RunExportOptions o;
  o.dir = (d / "blocked").string();
  const RunExportResult r = exportRun(sim.history(), o);
  CHECK_FALSE(r.ok);
  CHECK(r.message.find("export failed") != std::string::npos);
  CHECK(r.message.find("metrics.json") != std::string::npos);
  CHECK(names(d / "blocked") ==
        std::vector<std::string>{"metrics.json", "run.json", "trajectories.csv"});
  CHECK(loadTrajectoryCsv((d / "blocked" / "trajectories.csv").string()).size() ==
        11 * ed.scene().agents.size());
  CHECK_NOTHROW((void)readJson(d / "blocked" / "run.json"));

  // No folder given, and a cancelled export: nothing written, no folder made.
  CHECK_FALSE(exportRun(sim.history(), RunExportOptions{}).ok);
  o.dir = (d / "cancelled" / "deep" / "run").string();
  sim.run(50);
  const RunExportResult c =
      exportRun(sim.history(), o, [](std::uint64_t done, std::uint64_t) { return done < 30; });
  CHECK(c.cancelled);
  CHECK_FALSE(c.ok);
  CHECK_FALSE(fs::exists(d / "cancelled"));  // the folders it made are gone again
  // Cancelled into a folder that was there: the folder and what it holds stay.
  o.dir = (d / "blocked").string();
  CHECK(exportRun(sim.history(), o, [](std::uint64_t, std::uint64_t) { return false; }).cancelled);
  CHECK(names(d / "blocked") ==
        std::vector<std::string>{"metrics.json", "run.json", "trajectories.csv"});
}

TEST_CASE("export: the default folder is the one autorvo run picks, out/STEM-METHOD") {
  Scene s = emptyScene();
  s.path = "scenes/head-on.json";
  CHECK(defaultExportDir(s, "cnd") == "out/head-on-cnd");
  s.path.clear();
  s.name = "knot";
  CHECK(defaultExportDir(s, "autorvo") == "out/knot-autorvo");
  s.name.clear();
  CHECK(defaultExportDir(s, "orca") == "out/untitled-orca");
}

#ifdef AUTORVO_CLI
namespace {
int sh(const std::string& cmd) { return std::system(cmd.c_str()); }
}  // namespace

TEST_CASE("export: trajectories byte for byte and metrics.json as autorvo run of the same steps gives") {
  Editor ed;
  ed.open(scenePath("dense-mix.json"));
  Simulation sim;
  sim.load(ed.scene());
  sim.run(120);
  const fs::path d = tempDir("vs-cli");
  RunExportOptions o;
  o.dir = (d / "gui").string();
  o.compress = true;
  const RunExportResult r = exportRun(sim.history(), o);
  INFO(r.message);
  REQUIRE(r.ok);
  REQUIRE(sh(std::string(AUTORVO_CLI) + " run " + scenePath("dense-mix.json") +
             " --steps 120 --compress --quiet --out " + (d / "cli").string()) == 0);
  CHECK(readFile((d / "gui" / "trajectories.csv.gz").string()) ==
        readFile((d / "cli" / "trajectories.csv.gz").string()));
  const nlohmann::json mg = readJson(d / "gui" / "metrics.json");
  const nlohmann::json mc = readJson(d / "cli" / "metrics.json");
  CHECK(withoutTiming(mg) == withoutTiming(mc));
  CHECK(mg["agents"] == 48);
  nlohmann::json rg = readJson(d / "gui" / "run.json"), rc = readJson(d / "cli" / "run.json");
  CHECK(rg["command"].get<std::string>() ==
        "autorvo run " + scenePath("dense-mix.json") + " --method autorvo --seed 1 --steps 120" +
            " --out " + (d / "gui").string() + " --compress");
  rg.erase("command");
  rc.erase("command");
  CHECK(rg == rc);  // scene, sha256, method, seed, every parameter, steps, version...

  // An export with a scene.json copy is a run folder the CLI reads back.
  ed.selectAgent(0);
  ed.moveSelected({0.0, 0.25});
  sim.reset(ed.scene());
  sim.run(30);
  o.dir = (d / "edited").string();
  const RunExportResult e = exportRun(sim.history(), o);
  REQUIRE(e.ok);
  REQUIRE(e.scene_copied);
  CHECK(sh(std::string(AUTORVO_CLI) + " scene-from-run " + o.dir + " --at 0.5 --out " +
           (d / "knot.json").string() + " --quiet") == 0);
  const Scene knot = loadScene((d / "knot.json").string(), builtinTypes());
  CHECK(knot.agents.size() == ed.scene().agents.size());
  // ... and `autorvo run` of that copy gives the export's trajectories again.
  REQUIRE(sh(std::string(AUTORVO_CLI) + " run " + e.scene + " --steps 30 --compress --quiet --out " +
             (d / "edited-cli").string()) == 0);
  CHECK(readFile((d / "edited" / "trajectories.csv.gz").string()) ==
        readFile((d / "edited-cli" / "trajectories.csv.gz").string()));
}
#endif
