// `autorvo evaluate`, `autorvo calibrate` and `--params FILE` as a user runs them, on a real CITR
// clip (../shared/data; the cases are skipped with a message when it is absent).
#include <doctest/doctest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "../scratch_dirs.hpp"

namespace fs = std::filesystem;

namespace {

struct Result {
  int rc = -1;
  std::string out, err;
};

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path scratch(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("autorvo-eval-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  arvo::testing::removeAtExit(d);
  return d;
}

Result cli(const std::string& args) {
  static int n = 0;
  const fs::path d = scratch("io" + std::to_string(n++));
  const std::string cmd = std::string(AUTORVO_CLI) + " " + args + " >" + (d / "out").string() + " 2>" +
                          (d / "err").string() + " </dev/null";
  const int status = std::system(cmd.c_str());
  Result r;
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = readText(d / "out");
  r.err = readText(d / "err");
  fs::remove_all(d);
  return r;
}

const std::string kData = AUTORVO_SOURCE_DIR "/../shared/data";

/// The CITR front clip imported once per process (frames 129..334, 9 agents: 8 pedestrians, a cart).
std::string citrTracks() {
  static std::string path;
  if (!path.empty()) return path;
  const fs::path d = scratch("citr");
  const Result r = cli("import citr " + kData + "/citr --clip front_interaction_01 --out " +
                       (d / "citr-front.csv").string() + " --quiet");
  REQUIRE_MESSAGE(r.rc == 0, r.err);
  path = (d / "citr-front.csv").string();
  return path;
}

bool haveData() {
  if (fs::is_directory(kData + "/citr")) return true;
  MESSAGE("skipped: ../shared/data/citr is not present");
  return false;
}

}  // namespace

TEST_CASE("evaluate: a Table-1 report on a real window in Markdown, CSV and JSON") {
  if (!haveData()) return;
  const fs::path out = scratch("report");
  const Result r = cli("evaluate " + citrTracks() + " --windows 150:12 --method orca,cnd --ensemble 4 "
                       "--iterations 2 --threads 1 --out " + out.string());
  REQUIRE_MESSAGE(r.rc == 0, r.err);
  const auto j = nlohmann::json::parse(readText(out / "evaluation.json"));
  REQUIRE(j["windows"].size() == 1);
  const auto& w = j["windows"][0];
  CHECK(w["scenario"] == "citr vci_front/front_interaction_01");
  CHECK(w["start"] == 150);
  CHECK(w["frames"] == 12);
  CHECK(w["vehicles"] == 1);
  CHECK(w["pedestrians"] == 8);
  CHECK(w["types"] == "golf_cart, pedestrian");
  for (const char* m : {"orca", "cnd"}) {
    CAPTURE(m);
    const auto& s = w["methods"][m];
    CHECK(std::isfinite(s["entropy"]["nats"].get<double>()));
    CHECK(s["entropy"]["em_iterations"].get<int>() >= 1);
    // Q (4 x 4, symmetric, positive variances) and one entropy per window agent.
    const auto& q = s["entropy"]["q"];
    REQUIRE(q.size() == 16);
    for (int a = 0; a < 4; ++a) {
      CHECK(q[a * 5].get<double>() > 0.0);
      for (int b = 0; b < 4; ++b) CHECK(q[a * 4 + b].get<double>() == q[b * 4 + a].get<double>());
    }
    REQUIRE(s["entropy"]["per_agent"].size() == w["agents"].get<std::size_t>());
    for (const auto& a : s["entropy"]["per_agent"]) {
      CHECK(std::isfinite(a["nats"].get<double>()));
      CHECK(a["pairs"].get<long>() > 0);
    }
    CHECK(s["open_loop"]["ade_m"].get<double>() > 0.0);
    CHECK(s["open_loop"]["fde_m"].get<double>() >= 0.0);
    CHECK(s["free_run"]["agents"] == 9);
    CHECK(s["free_run"]["collision_pairs"].get<int>() >= 0);
  }
  CHECK(j["settings"]["ensemble"] == 4);
  CHECK(j["settings"]["mode"] == "joint");
  const std::string md = readText(out / "evaluation.md");
  CHECK(md.find("| H orca | H cnd |") != std::string::npos);
  CHECK(md.find("| citr vci_front/front_interaction_01 | 150:12 | 1 | 8 | golf_cart, pedestrian |") !=
        std::string::npos);
  CHECK(md.find("**") != std::string::npos);  // the best entropy is marked
  const std::string csv = readText(out / "evaluation.csv");
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 3);  // header + 2 methods
  CHECK(csv.rfind("scenario,dataset,clip,start,frames", 0) == 0);
  CHECK(r.out.find("Lowest entropy:") != std::string::npos);
}

TEST_CASE("evaluate: auto:N spaces windows over the clip and --no-entropy skips the metric") {
  if (!haveData()) return;
  const fs::path out = scratch("auto");
  const Result r = cli("evaluate " + citrTracks() + " --windows auto:3:10 --method orca --no-entropy "
                       "--threads 1 --quiet --out " + out.string());
  REQUIRE_MESSAGE(r.rc == 0, r.err);
  const auto j = nlohmann::json::parse(readText(out / "evaluation.json"));
  REQUIRE(j["windows"].size() == 3);
  CHECK(j["windows"][0]["start"] == 129);        // first frame
  CHECK(j["windows"][2]["start"] == 334 - 10 + 1);  // the last window ends on the last frame
  CHECK(j["windows"][1]["start"] == 129 + (325 - 129) / 2);
  CHECK_FALSE(j["windows"][0]["methods"]["orca"].contains("entropy"));
  CHECK(j["windows"][0]["methods"]["orca"].contains("open_loop"));
}

TEST_CASE("evaluate --diagnose: the open-loop error by type, speed, interaction and horizon") {
  if (!haveData()) return;
  const fs::path out = scratch("diagnose");
  const Result r = cli("evaluate " + citrTracks() + " --windows auto:2 --method autorvo,cv --no-entropy "
                       "--diagnose --threads 1 --quiet --out " + out.string());
  REQUIRE_MESSAGE(r.rc == 0, r.err);
  const std::string md = readText(out / "diagnosis.md");
  for (const char* part : {"## type", "| pedestrian |", "| golf_cart |", "## speed", "## interaction",
                           "| free |", "## horizon", "| <0.5 |", "autorvo - cv", "## Where AutoRVO loses to cv"})
    CHECK_MESSAGE(md.find(part) != std::string::npos, part);
  CHECK(md.find("## Entropy by agent type") == std::string::npos);  // --no-entropy
  // The CSV's samples of one group add up, per window and method, to the agent-frames ADE averages.
  std::istringstream csv(readText(out / "diagnosis.csv"));
  std::string line;
  std::getline(csv, line);
  CHECK(line == "scenario,clip,start,frames,method,group,label,samples,mean_error_m");
  std::map<std::string, long> per_group;
  int rows = 0;
  while (std::getline(csv, line)) {
    ++rows;
    std::vector<std::string> f;
    std::string cell;
    std::istringstream ls(line);
    while (std::getline(ls, cell, ',')) f.push_back(cell);
    REQUIRE(f.size() == 9);
    if (f[4] == "autorvo" && f[2] == std::to_string(129)) per_group[f[5]] += std::stol(f[7]);
  }
  CHECK(rows > 8);
  REQUIRE(per_group.size() == 4);
  CHECK(per_group["type"] == per_group["speed"]);
  CHECK(per_group["type"] == per_group["interaction"]);
  CHECK(per_group["type"] == per_group["horizon"]);
  CHECK(per_group["type"] > 0);
}

TEST_CASE("evaluate --diagnose with the metric: entropy by agent type and Q's diagonal, from the JSON's") {
  if (!haveData()) return;
  const fs::path out = scratch("diagnose-entropy");
  const Result r = cli("evaluate " + citrTracks() + " --windows 150:12 --method orca,cv --ensemble 4 "
                       "--iterations 1 --diagnose --threads 1 --quiet --out " + out.string());
  REQUIRE_MESSAGE(r.rc == 0, r.err);
  const std::string md = readText(out / "diagnosis.md");
  const auto j = nlohmann::json::parse(readText(out / "evaluation.json"));
  const auto& cv = j["windows"][0]["methods"]["cv"]["entropy"];
  double walkers = 0.0;
  int n = 0;
  for (const auto& a : cv["per_agent"])
    if (a["type"] == "pedestrian") walkers += a["nats"].get<double>(), ++n;
  REQUIRE(n == 8);
  char mean[32];
  std::snprintf(mean, sizeof mean, "%.3f", walkers / n);
  const auto row = md.find("| pedestrian | 8 |", md.find("## Entropy by agent type"));
  REQUIRE(row != std::string::npos);
  CHECK(md.substr(row, md.find('\n', row) - row).find(mean) != std::string::npos);
  char vx[32];
  std::snprintf(vx, sizeof vx, "%.3g", cv["q"][10].get<double>());
  const auto q = md.find("| cv | 1 |", md.find("## One-frame error variances"));
  REQUIRE(q != std::string::npos);
  CHECK(md.substr(q, md.find('\n', q) - q).find(vx) != std::string::npos);
}

TEST_CASE("evaluate --history: 0 leaves preferred speed and steering to the method (the paper)") {
  if (!haveData()) return;
  const fs::path out = scratch("history");
  const Result with = cli("scene-from-tracks " + citrTracks() + " --start 200 --frames 20 --out " +
                          (out / "h2.json").string());
  REQUIRE_MESSAGE(with.rc == 0, with.err);
  const Result paper = cli("scene-from-tracks " + citrTracks() + " --start 200 --frames 20 --history 0 --out " +
                           (out / "h0.json").string());
  REQUIRE_MESSAGE(paper.rc == 0, paper.err);
  const auto h2 = nlohmann::json::parse(readText(out / "h2.json"));
  const auto h0 = nlohmann::json::parse(readText(out / "h0.json"));
  REQUIRE(h2["agents"].size() == h0["agents"].size());
  int with_speed = 0;
  for (std::size_t i = 0; i < h0["agents"].size(); ++i) {
    CHECK(h0["agents"][i].value("preferred_speed", 0.0) == 0.0);
    if (h2["agents"][i].value("preferred_speed", 0.0) > 0.0) ++with_speed;
    CHECK(h2["agents"][i]["position"] == h0["agents"][i]["position"]);
  }
  CHECK(with_speed > 0);
}

TEST_CASE("evaluate: bad input exits 3 naming the file, the option or the pointer") {
  if (!haveData()) return;
  const std::string t = citrTracks();
  struct Case {
    std::string args, expect;
  };
  const fs::path d = scratch("bad");
  std::ofstream(d / "bad-params.json") << R"({"autorvo.a": -1, "orca.tau": 2})";
  std::ofstream(d / "broken.csv") << "frame,t,id,type,x,y,heading,speed,steer\n0,0,1,pedestrian,abc,0,0,0,0\n";
  const Case cases[] = {
      {"evaluate /nonexistent/tracks.csv --windows 0", "/nonexistent/tracks.csv"},
      {"evaluate " + (d / "broken.csv").string() + " --windows 0", "broken.csv"},
      {"evaluate " + t + " --windows 10:50", "outside the data"},
      {"evaluate " + t + " --windows 150:1", "FRAMES >= 2"},
      {"evaluate " + t + " --windows abc", "expected START[:FRAMES]"},
      {"evaluate " + t + " --windows auto:0", "auto:N"},
      {"evaluate " + t + " --windows 150:12 --method autorvo,orcaa", "unknown method 'orcaa'"},
      {"evaluate " + t + " --windows 150:12 --params " + (d / "bad-params.json").string(), "/autorvo.a"},
      {"evaluate " + t + " --windows 150:12 --params " + (d / "bad-params.json").string(),
       "/orca.tau: unknown parameter"},
      {"evaluate " + t + " --windows 150:12 --set autorvo.zz=1", "--set autorvo.zz"},
  };
  for (const Case& c : cases) {
    CAPTURE(c.args);
    const Result r = cli(c.args + " --threads 1 --no-entropy");
    CHECK(r.rc == 3);
    CHECK_MESSAGE(r.err.find(c.expect) != std::string::npos, r.err);
  }
}

TEST_CASE("--params: run and evaluate load a parameter file, --set still wins") {
  const fs::path d = scratch("params");
  std::ofstream(d / "p.json") << R"({"$comment": "test", "autorvo.a": 2.5, "autorvo.e": 0.25})";
  const std::string scene = std::string(AUTORVO_SOURCE_DIR) + "/scenes/head-on.json";
  const Result r = cli("run " + scene + " --method direct --steps 3 --quiet --params " +
                       (d / "p.json").string() + " --set autorvo.e=0.5 --out " + (d / "run").string());
  REQUIRE_MESSAGE(r.rc == 0, r.err);
  const auto run = nlohmann::json::parse(readText(d / "run" / "run.json"));
  CHECK(run["params"]["autorvo.a"] == 2.5);
  CHECK(run["params"]["autorvo.e"] == 0.5);
  std::ofstream(d / "bad.json") << "{\"autorvo.a\": 1e9}";
  const Result bad = cli("run " + scene + " --steps 3 --quiet --params " + (d / "bad.json").string());
  CHECK(bad.rc == 3);
  CHECK(bad.err.find("bad.json") != std::string::npos);
  CHECK(bad.err.find("/autorvo.a") != std::string::npos);
  if (!haveData()) return;
  const Result e = cli("evaluate " + citrTracks() + " --windows 150:8 --method orca --no-entropy --quiet "
                       "--threads 1 --params " + (d / "p.json").string() + " --out " + (d / "ev").string());
  REQUIRE_MESSAGE(e.rc == 0, e.err);
  const auto j = nlohmann::json::parse(readText(d / "ev" / "evaluation.json"));
  CHECK(j["params_changed"]["autorvo.a"] == "2.5");
}

TEST_CASE("calibrate: refuses held-out DUT windows for training") {
  if (!haveData() || !fs::is_directory(kData + "/dut")) return;
  const fs::path d = scratch("dut");
  const std::string dut = (d / "dut-i14.csv").string();
  REQUIRE(cli("import dut " + kData + "/dut --clip intersection_14 --out " + dut + " --quiet").rc == 0);
  const Result r = cli("calibrate --train " + dut + "@20:10 --test " + citrTracks() + "@150:10 --threads 1");
  CHECK(r.rc == 3);
  CHECK(r.err.find("dut") != std::string::npos);
  CHECK(r.err.find("held out") != std::string::npos);
  const Result no_at = cli("calibrate --train " + citrTracks() + " --test " + dut + "@20:10");
  CHECK(no_at.rc == 3);
  CHECK(no_at.err.find("TRACKS.csv@SPEC") != std::string::npos);
}

TEST_CASE("calibrate: improves the train objective and writes a parameter file run accepts") {
  if (!haveData()) return;
  const fs::path d = scratch("cal");
  const std::string t = citrTracks();
  const Result r = cli("calibrate --train " + t + "@150:10 --test " + t + "@250:10 --objective open-loop "
                       "--keys autorvo.a,autorvo.e --max-evals 5 --ensemble 3 --iterations 1 --threads 1 "
                       "--params-out " + (d / "cal.json").string() + " --out " + (d / "out").string());
  REQUIRE_MESSAGE(r.rc == 0, r.err);
  const auto j = nlohmann::json::parse(readText(d / "out" / "calibration.json"));
  CHECK(j["evaluations"].get<int>() >= 2);
  CHECK(j["objective_calibrated"].get<double>() <= j["objective_default"].get<double>());
  CHECK(j["train"].size() == 1);
  CHECK(j["test"].size() == 1);
  CHECK(std::isfinite(j["mean_entropy"]["test_calibrated"].get<double>()));
  CHECK(readText(d / "out" / "calibration.md").find("| test |") != std::string::npos);
  const auto p = nlohmann::json::parse(readText(d / "cal.json"));
  CHECK(p.contains("autorvo.a"));
  CHECK(p.contains("$comment"));
  const Result run = cli("run " + std::string(AUTORVO_SOURCE_DIR) + "/scenes/head-on.json --method direct "
                         "--steps 2 --quiet --params " + (d / "cal.json").string() + " --out " + (d / "run").string());
  CHECK_MESSAGE(run.rc == 0, run.err);
}

TEST_CASE("calibrate --range: a key is searched in the range given, and the report says so") {
  if (!haveData()) return;
  const fs::path d = scratch("cal-range");
  const std::string t = citrTracks();
  const Result r = cli("calibrate --train " + t + "@150:10 --test " + t + "@250:10 --objective ade "
                       "--keys autorvo.a,autorvo.ped_relaxation_time,autorvo.reaction_time "
                       "--range autorvo.ped_relaxation_time=0.2:0.4 "
                       "--set autorvo.ped_turn=accel --max-evals 4 --ensemble 3 --iterations 1 --threads 1 "
                       "--quiet --out " + (d / "out").string());
  REQUIRE_MESSAGE(r.rc == 0, r.err);
  const auto j = nlohmann::json::parse(readText(d / "out" / "calibration.json"));
  CHECK(j["searched"]["autorvo.ped_relaxation_time"] == nlohmann::json::array({0.2, 0.4}));
  CHECK(j["searched"]["autorvo.a"] == nlohmann::json::array({0.01, 100.0}));  // --lower, --upper
  // Without --range: a decade either side of the start (1.5 s), within the table's [0, 5] s.
  CHECK(j["searched"]["autorvo.reaction_time"][0].get<double>() == doctest::Approx(0.15));
  CHECK(j["searched"]["autorvo.reaction_time"][1].get<double>() == 5.0);
  const double T = j["calibrated"]["autorvo.ped_relaxation_time"].get<double>();
  CHECK(T >= 0.2 - 1e-12);
  CHECK(T <= 0.4 + 1e-12);
  CHECK(readText(d / "out" / "calibration.md").find("| autorvo.ped_relaxation_time | [0.2, 0.4] |") !=
        std::string::npos);

  // Bad ranges: exit 3, each named, nothing written.
  const std::string base = "calibrate --train " + t + "@150:10 --test " + t + "@250:10 --keys autorvo.a "
                           "--threads 1 --quiet --out " + (d / "bad").string();
  const Result bad = cli(base + " --range autorvo.b=1:2 --range autorvo.a=2:1 --range autorvo.a=0.5:500"
                                " --range autorvo.a");
  CHECK(bad.rc == 3);
  CHECK(bad.err.find("--range autorvo.b: not a tuned key") != std::string::npos);
  CHECK(bad.err.find("expected numbers 0 < LO < HI, got '2:1'") != std::string::npos);
  CHECK(bad.err.find("within the parameter's range") != std::string::npos);
  CHECK(bad.err.find("expected KEY=LO:HI, got 'autorvo.a'") != std::string::npos);
  CHECK_FALSE(fs::exists(d / "bad"));
}

TEST_CASE("calibrate --objective ade --extras: the new keys round-trip through --params") {
  if (!haveData()) return;
  const fs::path d = scratch("cal-ade");
  const std::string t = citrTracks();
  const Result r = cli("calibrate --train " + t + "@150:10 --test " + t + "@250:10 --objective ade --extras "
                       "--keys autorvo.a --max-evals 4 --ensemble 3 --iterations 1 --threads 1 "
                       "--params-out " + (d / "cal.json").string() + " --out " + (d / "out").string());
  REQUIRE_MESSAGE(r.rc == 0, r.err);
  const auto j = nlohmann::json::parse(readText(d / "out" / "calibration.json"));
  CHECK(j["objective"] == "ade");
  // The ADE objective is the train windows' open-loop ADE at the start point.
  CHECK(j["objective_default"].get<double>() == doctest::Approx(j["train"][0]["ade_default"].get<double>()));
  CHECK(readText(d / "out" / "calibration.md").find("open-loop mode B ADE") != std::string::npos);
  const auto p = nlohmann::json::parse(readText(d / "cal.json"));
  for (const char* k : {"autorvo.a", "autorvo.kappa", "autorvo.reaction_time", "autorvo.sigma",
                        "autorvo.pref_speed_factor"})
    CHECK_MESSAGE(p.contains(k), k);
  // evaluate reads the file back; each key moved off its default (0.9 x the calibrated value)
  // is listed at the file's value (the text form reads back exactly).
  nlohmann::json moved = p;
  for (auto it = moved.begin(); it != moved.end(); ++it)
    if (it.key()[0] != '$') it.value() = 0.9 * it.value().get<double>();
  { std::ofstream(d / "moved.json") << moved.dump(2); }
  const Result ev = cli("evaluate " + t + " --windows 250:10 --method autorvo --no-entropy --threads 1 --quiet "
                        "--params " + (d / "moved.json").string() + " --out " + (d / "ev").string());
  REQUIRE_MESSAGE(ev.rc == 0, ev.err);
  const auto e = nlohmann::json::parse(readText(d / "ev" / "evaluation.json"));
  for (auto it = moved.begin(); it != moved.end(); ++it) {
    if (it.key()[0] == '$') continue;
    CAPTURE(it.key());
    REQUIRE(e["params_changed"].contains(it.key()));
    CHECK(std::stod(e["params_changed"][it.key()].get<std::string>()) == it.value().get<double>());
  }
}

namespace {

/// Runs the CLI with stdout and stderr on a pseudo-terminal (util-linux `script`); returns what
/// the terminal showed, or nullopt-like "" with ok = false when `script` is missing.
struct TtyResult {
  bool ok = false;
  int rc = -1;
  std::string screen;
};
TtyResult cliOnTty(const std::string& args) {
  TtyResult t;
  if (std::system("command -v script >/dev/null 2>&1") != 0) return t;
  static int n = 0;
  const fs::path d = scratch("tty" + std::to_string(n++));
  const std::string inner = std::string(AUTORVO_CLI) + " " + args;
  const std::string cmd = "script -q -e -c '" + inner + "' " + (d / "screen").string() +
                          " </dev/null >/dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  t.ok = true;
  t.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  t.screen = readText(d / "screen");
  return t;
}

}  // namespace

TEST_CASE("docs/params/walkers-joint-calibrated.json loads in run: walkers' dynamics on, no contact") {
  const fs::path d = scratch("walkers-params");
  const Result r = cli("run " + std::string(AUTORVO_SOURCE_DIR) + "/scenes/dense-mix.json --params " +
                       std::string(AUTORVO_SOURCE_DIR) + "/docs/params/walkers-joint-calibrated.json "
                       "--duration 4 --out " + (d / "run").string() + " --quiet");
  REQUIRE_MESSAGE(r.rc == 0, r.err);
  const auto run = nlohmann::json::parse(readText(d / "run" / "run.json"));
  CHECK(run["params"]["autorvo.ped_turn"] == "accel");
  // Every key of the file is the run's value.
  const auto file = nlohmann::json::parse(
      readText(fs::path(AUTORVO_SOURCE_DIR) / "docs/params/walkers-joint-calibrated.json"));
  for (auto it = file.begin(); it != file.end(); ++it)
    if (it.key()[0] != '$') CHECK_MESSAGE(run["params"][it.key()] == it.value(), it.key());
  const auto m = nlohmann::json::parse(readText(d / "run" / "metrics.json"));
  CHECK(m["collision_pairs"].get<int>() == 0);
}

TEST_CASE("progress: evaluate, calibrate and sweep run draw a line on a terminal only, not with --quiet") {
  if (!haveData()) return;
  const std::string t = citrTracks();
  const std::string eval = "evaluate " + t + " --windows auto:3:8 --method orca --no-entropy --threads 1";
  const TtyResult tty = cliOnTty(eval);
  if (!tty.ok) {
    MESSAGE("skipped: util-linux `script` is not installed");
    return;
  }
  REQUIRE_MESSAGE(tty.rc == 0, tty.screen);
  CHECK(tty.screen.find("evaluate: ") != std::string::npos);
  CHECK(tty.screen.find(", window 1/3") != std::string::npos);
  CHECK(tty.screen.find("\r\033[K") != std::string::npos);  // redrawn in place
  const Result piped = cli(eval);  // stderr to a file: the per-window lines, no progress line
  REQUIRE_MESSAGE(piped.rc == 0, piped.err);
  CHECK(piped.err.find(", window 1/3") == std::string::npos);
  CHECK(piped.err.find('\r') == std::string::npos);
  const TtyResult quiet = cliOnTty(eval + " --quiet");
  REQUIRE(quiet.rc == 0);
  CHECK(quiet.screen.find(", window 1/3") == std::string::npos);

  const fs::path d = scratch("progress");
  const TtyResult cal = cliOnTty("calibrate --train " + t + "@150:10 --test " + t + "@250:10 " +
                                 "--objective open-loop --keys autorvo.a --max-evals 2 --ensemble 3 "
                                 "--iterations 1 --threads 1 --out " + (d / "cal").string());
  REQUIRE_MESSAGE(cal.rc == 0, cal.screen);
  CHECK(cal.screen.find("calibrate: evaluation 1, train window 0/1") != std::string::npos);
  CHECK(cal.screen.find("calibrate: report, calibrated, test window 0/1") != std::string::npos);

  std::ofstream(d / "grid.json") << R"({"command": "run", "scene": ")" AUTORVO_SOURCE_DIR
                                    R"(/scenes/head-on.json", "method": "direct", "duration": 2,
                                    "seeds": [1], "grid": {"direct.speed_factor": [0.5]}})";
  REQUIRE(cli("sweep plan " + (d / "grid.json").string() + " --out " + (d / "jobs.csv").string() +
              " -q").rc == 0);
  const std::string row = "sweep run " + (d / "jobs.csv").string() + " --row 0 --out " +
                          (d / "row").string();
  const TtyResult sw = cliOnTty(row);
  REQUIRE_MESSAGE(sw.rc == 0, sw.screen);
  CHECK(sw.screen.find("step 60/60") != std::string::npos);  // the run's own progress line
  const TtyResult swq = cliOnTty(row + " -q");
  CHECK(swq.screen.find("step ") == std::string::npos);
}
