// The `autorvo` binary as a user runs it: exit codes, messages and the files it writes.
#include <doctest/doctest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "engine/core/io.hpp"
#include "engine/data/trajectory_csv.hpp"

namespace fs = std::filesystem;

namespace {

struct CliResult {
  int rc = -1;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path tempDir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("autorvo-cli-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

CliResult runCli(const std::string& args) {
  static int counter = 0;
  const fs::path dir = tempDir("io" + std::to_string(counter++));
  const std::string cmd = std::string(AUTORVO_CLI) + " " + args + " >" + (dir / "out").string() +
                          " 2>" + (dir / "err").string() + " </dev/null";
  const int status = std::system(cmd.c_str());
  CliResult r;
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(dir / "out");
  r.err = slurp(dir / "err");
  fs::remove_all(dir);
  return r;
}

std::string scene(const std::string& name) {
  return std::string(AUTORVO_SOURCE_DIR) + "/scenes/" + name;
}

}  // namespace

TEST_CASE("run: direct on the head-on scene collides and keeps the dynamic limits") {
  const fs::path out = tempDir("headon");
  const CliResult r = runCli("run " + scene("head-on.json") + " --method direct --out " +
                             out.string() + " --quiet");
  REQUIRE_MESSAGE(r.rc == 0, r.err);
  const auto metrics = nlohmann::json::parse(slurp(out / "metrics.json"));
  for (const char* key : {"agents", "steps", "sim_time_s", "wall_s", "collision_pairs",
                          "obstacle_collisions", "max_penetration_m", "min_separation_m",
                          "reached_goal", "kinematic_violations", "mean_update_us"})
    CHECK_MESSAGE(metrics.contains(key), key);
  CHECK(metrics["collision_pairs"].get<int>() >= 1);
  CHECK(metrics["kinematic_violations"].get<int>() == 0);
  CHECK(metrics["agents"].get<int>() == 2);
  CHECK(metrics["max_penetration_m"].get<double>() > 0.5);

  const auto run = nlohmann::json::parse(slurp(out / "run.json"));
  CHECK(run["method"] == "direct");
  CHECK(run["scene_sha256"] == arvo::sha256Hex(slurp(scene("head-on.json"))));
  CHECK(run["params"].contains("autorvo.a"));
  CHECK(run["steps"].get<int>() == metrics["steps"].get<int>());

  const auto rows = arvo::loadTrajectoryCsv((out / "trajectories.csv").string());
  // frame 0 plus every step, two agents each.
  CHECK(rows.size() == 2u * (metrics["steps"].get<std::size_t>() + 1));
  CHECK(rows.front().type == "car");
  CHECK(rows.front().x == doctest::Approx(-20.0));
  fs::remove_all(out);
}

TEST_CASE("run: a start inside an inevitable collision is reported before the run") {
  // head-on.json with the cars 7 m apart at 5 m/s (2.5 m of road between them, 2 x 2.1 m to
  // brake): braking at once they still meet.
  const fs::path out = tempDir("unsafe-start");
  auto doc = nlohmann::json::parse(slurp(scene("head-on.json")));
  doc["agents"][0]["position"] = {-3.5, 0.0};
  doc["agents"][1]["position"] = {3.5, 0.0};
  const fs::path file = out / "close.json";
  std::ofstream(file) << doc.dump();
  CliResult r = runCli("run " + file.string() + " --steps 3 --out " + (out / "run").string());
  REQUIRE_MESSAGE(r.rc == 0, r.err);
  CHECK(r.err.find("2 agents") != std::string::npos);
  CHECK(r.err.find("inevitable collision") != std::string::npos);
  CHECK(nlohmann::json::parse(slurp(out / "run" / "metrics.json"))["start_outside_guarantee"] == 2);
  // The committed scene itself starts safe: no warning, 0.
  r = runCli("run " + scene("head-on.json") + " --steps 3 --out " + (out / "run2").string());
  REQUIRE_MESSAGE(r.rc == 0, r.err);
  CHECK(r.err.find("inevitable") == std::string::npos);
  CHECK(nlohmann::json::parse(slurp(out / "run2" / "metrics.json"))["start_outside_guarantee"] == 0);
  fs::remove_all(out);
}

TEST_CASE("run: --set changes the resolved parameters and --steps the length") {
  const fs::path out = tempDir("set");
  const CliResult r = runCli("run " + scene("head-on.json") +
                             " --method autorvo --set autorvo.a=2.5 --steps 30 --seed 9 --out " +
                             out.string() + " --quiet");
  REQUIRE_MESSAGE(r.rc == 0, r.err);
  const auto run = nlohmann::json::parse(slurp(out / "run.json"));
  CHECK(run["params"]["autorvo.a"].get<double>() == doctest::Approx(2.5));
  CHECK(run["seed"].get<int>() == 9);
  CHECK(run["steps"].get<int>() == 30);
  fs::remove_all(out);
}

TEST_CASE("bench --orca-scenes: the cross scenes RVO2 runs side by side, valid and as timed") {
  const fs::path out = tempDir("orca-scenes");
  const CliResult r = runCli("bench --orca-scenes " + out.string() + " --orca-agents 10,40 --quiet");
  REQUIRE_MESSAGE(r.rc == 0, r.err);
  for (int n : {10, 40}) {
    const fs::path f = out / ("orca-cross-" + std::to_string(n) + ".json");
    REQUIRE(fs::exists(f));
    const auto j = nlohmann::json::parse(slurp(f));
    CHECK(j["agents"].size() == static_cast<std::size_t>(n));
    CHECK(j["dt"].get<double>() == 0.25);
    CHECK(j["types"].contains("rvo_disk"));
    // The file is a scene `validate` accepts and `run` runs with ORCA.
    CHECK_MESSAGE(runCli("validate " + f.string()).rc == 0, f.string());
    CHECK(runCli("run " + f.string() + " --method orca --steps 4 --quiet --out " + (out / "run").string()).rc == 0);
  }
  fs::remove_all(out);
}

TEST_CASE("bench: one Fig. 7 update in ORCA agent-steps of the same run") {
  const fs::path out = tempDir("bench-ratio");
  const CliResult r = runCli("bench --suite fig7,orca --orca-agents 1000 --orca-steps 3 --repeats 1 "
                             "--inner 1 --out " + out.string());
  REQUIRE_MESSAGE(r.rc == 0, r.err);
  const auto j = nlohmann::json::parse(slurp(out / "bench.json"));
  REQUIRE(j.contains("fig7_update_in_orca_agent_steps"));
  const double update = j["fig7"]["update_us_at_N5_M100"].get<double>();
  const double orca = j["orca_cross"][0]["cpu_us_per_agent_step_mean"].get<double>();
  REQUIRE(orca > 0.0);
  const auto& ratio = j["fig7_update_in_orca_agent_steps"];
  CHECK(ratio["ratio"].get<double>() == doctest::Approx(update / orca));
  CHECK(ratio["target"].get<double>() == 5.0);
  CHECK(ratio["target_met"].get<bool>() == (update / orca <= 5.0));
  CHECK(r.out.find("ORCA agent-step (1,000 agents), this run") != std::string::npos);
  fs::remove_all(out);
}

TEST_CASE("run: invalid input exits 3, names the problem and writes nothing") {
  const fs::path out = tempDir("bad");
  fs::remove_all(out);
  SUBCASE("unknown parameter") {
    const CliResult r = runCli("run " + scene("head-on.json") + " --set autorvo.aa=1 --out " +
                               out.string());
    CHECK(r.rc == 3);
    CHECK(r.err.find("autorvo.aa") != std::string::npos);
    CHECK(r.err.find("autorvo.a") != std::string::npos);
  }
  SUBCASE("parameter out of range") {
    const CliResult r = runCli("run " + scene("head-on.json") + " --set autorvo.sigma=-4 --out " +
                               out.string());
    CHECK(r.rc == 3);
    CHECK(r.err.find("autorvo.sigma") != std::string::npos);
  }
  SUBCASE("NaN parameter") {
    const CliResult r = runCli("run " + scene("head-on.json") + " --set autorvo.kappa=nan --out " +
                               out.string());
    CHECK(r.rc == 3);
  }
  SUBCASE("unknown method") {
    const CliResult r = runCli("run " + scene("head-on.json") + " --method rvo9 --out " +
                               out.string());
    CHECK(r.rc == 3);
    CHECK(r.err.find("rvo9") != std::string::npos);
    CHECK(r.err.find("autorvo") != std::string::npos);
  }
  SUBCASE("missing scene file") {
    const CliResult r = runCli("run /nonexistent/scene.json --out " + out.string());
    CHECK(r.rc == 3);
    CHECK(r.err.find("/nonexistent/scene.json") != std::string::npos);
  }
  CHECK_FALSE(fs::exists(out));
}

TEST_CASE("validate: every malformed scene in the corpus exits 3 with its pointer") {
  const fs::path dir = fs::path(AUTORVO_SOURCE_DIR) / "tests/data/bad_scenes";
  std::ifstream manifest(dir / "expected.txt");
  REQUIRE(manifest.good());
  std::string line;
  int checked = 0;
  while (std::getline(manifest, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    // <file> <JSON pointer or location> <text the message contains>
    std::string file, where, text;
    ls >> file >> where;
    std::getline(ls >> std::ws, text);
    const CliResult r = runCli("validate " + (dir / file).string());
    CHECK_MESSAGE(r.rc == 3, file);
    const std::string context = file + ": expected '" + where + "' and '" + text + "' in: " + r.err;
    CHECK_MESSAGE(r.err.find(where) != std::string::npos, context);
    CHECK_MESSAGE(r.err.find(text) != std::string::npos, context);
    ++checked;
  }
  CHECK(checked >= 25);
}

TEST_CASE("validate: every committed scene is valid") {
  for (const auto& entry : fs::directory_iterator(fs::path(AUTORVO_SOURCE_DIR) / "scenes")) {
    if (entry.path().extension() != ".json") continue;
    const CliResult r = runCli("validate " + entry.path().string());
    const std::string what = entry.path().string() + ": " + r.err;
    CHECK_MESSAGE(r.rc == 0, what);
  }
}

TEST_CASE("usage errors exit 2, --help lists the flags") {
  CHECK(runCli("").rc == 2);
  CHECK(runCli("frobnicate").rc == 2);
  CHECK(runCli("run").rc == 2);
  CHECK(runCli("run " + scene("head-on.json") + " --set novalue").rc == 2);
  const CliResult help = runCli("run --help");
  CHECK(help.rc == 0);
  for (const char* flag : {"--method", "--duration", "--steps", "--seed", "--set", "--out"})
    CHECK_MESSAGE(help.out.find(flag) != std::string::npos, flag);
}

TEST_CASE("list-methods and list-params print the registry and the table") {
  const CliResult m = runCli("list-methods");
  CHECK(m.rc == 0);
  for (const char* name : {"autorvo", "cnd", "orca", "direct", "cv"})
    CHECK(m.out.find(name) != std::string::npos);
  const CliResult p = runCli("list-params --json");
  REQUIRE(p.rc == 0);
  const auto table = nlohmann::json::parse(p.out);
  bool found = false;
  for (const auto& e : table)
    if (e["name"] == "autorvo.sigma") {
      found = true;
      CHECK(e["default"] == "1.5");
      CHECK(e.contains("doc"));
      CHECK(e.contains("units"));
    }
  CHECK(found);
}

TEST_CASE("schema: the printed schema is the committed docs/scene.schema.json") {
  const CliResult r = runCli("schema");
  REQUIRE(r.rc == 0);
  const auto printed = nlohmann::json::parse(r.out);
  const auto committed =
      nlohmann::json::parse(slurp(fs::path(AUTORVO_SOURCE_DIR) / "docs/scene.schema.json"));
  CHECK(printed == committed);
}

TEST_CASE("scene-from-run: the scene at t = 10 s continues the recorded run from there") {
  // The trajectories hold no method memory, so the cut scene starts every liveness clock afresh:
  // compared with liveness off, the continuation is exact.
  const fs::path dir = tempDir("from-run");
  const fs::path first = dir / "first", second = dir / "second", cut = dir / "cut.json";
  REQUIRE(runCli("run " + scene("narrow-street.json") +
                 " --duration 20 --set autorvo.d=0.6 --set autorvo.liveness=false -q --out " +
                 first.string()).rc == 0);
  // 10.05 s is frame 301; the last control step at or before it is frame 300 (t = 10 s).
  const CliResult cut_run = runCli("scene-from-run " + first.string() + " --at 10.05 --out " + cut.string());
  REQUIRE_MESSAGE(cut_run.rc == 0, cut_run.err);
  CHECK(cut_run.out.find("frame 300") != std::string::npos);
  const auto cut_json = nlohmann::json::parse(slurp(cut));
  CHECK(cut_json["duration"].get<double>() == doctest::Approx(10.0));
  CHECK(cut_json["params"]["autorvo.d"] == 0.6);  // the run's --set travels with the state
  CHECK(cut_json["name"] == "narrow-street-t10");
  REQUIRE(runCli("run " + cut.string() + " -q --out " + second.string()).rc == 0);

  const std::vector<arvo::TrajectoryRow> a = arvo::loadTrajectoryCsv((first / "trajectories.csv").string());
  const std::vector<arvo::TrajectoryRow> b = arvo::loadTrajectoryCsv((second / "trajectories.csv").string());
  std::map<std::pair<std::int64_t, arvo::AgentId>, const arvo::TrajectoryRow*> later;
  for (const arvo::TrajectoryRow& r : a)
    if (r.frame >= 300) later[{r.frame - 300, r.id}] = &r;
  std::size_t compared = 0, steered = 0;
  double worst = 0.0;
  for (const arvo::TrajectoryRow& r : b) {
    const auto it = later.find({r.frame, r.id});
    REQUIRE_MESSAGE(it != later.end(), "agent " << r.id << " at frame " << r.frame);
    worst = std::max({worst, std::abs(r.x - it->second->x), std::abs(r.y - it->second->y),
                      std::abs(r.speed - it->second->speed), std::abs(r.steer - it->second->steer)});
    ++compared;
    if (r.frame == 0 && r.steer != 0.0) ++steered;
  }
  CHECK(compared == later.size());  // the same agents, the same frames
  CHECK(steered > 0);               // some wheels were turned at the cut: steer_deg carried them
  CHECK(worst < 1e-9);              // not bit-identical: the footprint centre round-trips in ulps
  CHECK(nlohmann::json::parse(slurp(second / "run.json"))["params"] ==
        nlohmann::json::parse(slurp(first / "run.json"))["params"]);
  fs::remove_all(dir);
}

TEST_CASE("scene-from-run: a folder that is not a run, or a broken run.json, exits 3 and writes nothing") {
  const fs::path dir = tempDir("from-run-bad");
  const fs::path out = dir / "cut.json";
  const CliResult none = runCli("scene-from-run " + dir.string() + " --at 1 --out " + out.string());
  CHECK(none.rc == 3);
  CHECK(none.err.find((dir / "run.json").string()) != std::string::npos);
  CHECK(none.err.find("written by `autorvo run`") != std::string::npos);
  {
    std::ofstream(dir / "run.json") << "{\"dt\": 0.1,";
  }
  const CliResult broken = runCli("scene-from-run " + dir.string() + " --at 1 --out " + out.string());
  CHECK(broken.rc == 3);
  CHECK(broken.err.find("not valid JSON") != std::string::npos);
  {
    std::ofstream(dir / "run.json") << R"({"dt": -1, "control_interval": 0.1, "duration": 5})";
  }
  const CliResult negative = runCli("scene-from-run " + dir.string() + " --at 1 --out " + out.string());
  CHECK(negative.rc == 3);
  CHECK(negative.err.find("/dt") != std::string::npos);
  {
    std::ofstream(dir / "run.json") << R"({"dt": 0.1, "control_interval": 0.01, "duration": 5})";
  }
  const CliResult ratio = runCli("scene-from-run " + dir.string() + " --at 1 --out " + out.string());
  CHECK(ratio.rc == 3);
  CHECK(ratio.err.find("/control_interval") != std::string::npos);
  CHECK(runCli("scene-from-run " + dir.string() + " --at -1 --out " + out.string()).rc == 2);
  CHECK_FALSE(fs::exists(out));
  fs::remove_all(dir);
}

TEST_CASE("run: the summary counts the scene's agents, those at goal and those removed at it") {
  // Three cars on parallel lanes with sinks: two reach their goals (and leave the world), one
  // drives away from a goal far behind it and is still in the world at the end.
  const fs::path dir = tempDir("sinks");
  nlohmann::json s = {{"schema_version", 1}, {"name", "sinks"}, {"seed", 1}, {"duration", 6},
                      {"bounds", {{"min", {-60, -60}}, {"max", {60, 60}}}}, {"method", "direct"},
                      {"obstacles", nlohmann::json::array()},
                      {"params", {{"world.remove_at_goal", true}}}};
  s["agents"] = {
      {{"id", 0}, {"type", "car"}, {"position", {0, 0}}, {"heading_deg", 0}, {"speed", 5.0},
       {"goal", {12, 0}}, {"goal_tolerance", 1.5}},
      {{"id", 1}, {"type", "car"}, {"position", {0, 10}}, {"heading_deg", 0}, {"speed", 5.0},
       {"goal", {12, 10}}, {"goal_tolerance", 1.5}},
      {{"id", 2}, {"type", "car"}, {"position", {0, -25}}, {"heading_deg", 0}, {"speed", 5.0},
       {"goal", {-55, -25}}, {"goal_tolerance", 1.5}}};
  std::ofstream(dir / "sinks.json") << s.dump(1);
  const CliResult r = runCli("run " + (dir / "sinks.json").string() + " --out " +
                             (dir / "out").string());
  REQUIRE_MESSAGE(r.rc == 0, r.err);
  INFO(r.out);
  CHECK(r.out.find(", 3 agents, ") != std::string::npos);
  CHECK(r.out.find("agents 3: at goal 0 + removed at goal 2 + elsewhere 1") != std::string::npos);
  CHECK(r.out.find("reached_goal_ever 2/3") != std::string::npos);
  const auto metrics = nlohmann::json::parse(slurp(dir / "out" / "metrics.json"));
  CHECK(metrics["agents"].get<int>() == 3);
  CHECK(metrics["reached_goal_ever"].get<int>() == 2);
  fs::remove_all(dir);
}
