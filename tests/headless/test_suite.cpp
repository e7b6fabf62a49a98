// `autorvo suite plan | row | report` on committed scenes (the pseudo-family "files"): the plan,
// one row's outputs, bad input. The smoke run over generated families, resumption and the GNU
// parallel path are tests/headless/suite_smoke.sh (CTest label "suite").
#include <doctest/doctest.h>
#include <stdlib.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "../scratch_dirs.hpp"
#include "tests/hardening/cli_util.hpp"

namespace fs = std::filesystem;

namespace {

fs::path freshDir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("autorvo-suite-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  arvo::testing::removeAtExit(d);
  return d;
}

hardening::CliResult suite(const std::string& args) { return hardening::runCli("suite " + args); }

std::string text(const fs::path& p) { return hardening::slurp(p); }

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string l; std::getline(ss, l);) out.push_back(l);
  return out;
}

std::string scene(const char* stem) { return std::string(AUTORVO_SOURCE_DIR) + "/scenes/" + stem + ".json"; }

}  // namespace

TEST_CASE("suite plan: one row per scene x seed x method/variant, and suite.json") {
  const fs::path d = freshDir("plan");
  const hardening::CliResult r = suite("plan --scenes " + scene("head-on") + " --seeds 1-2 --methods autorvo,orca --variant "
                         "slow=autorvo,autorvo.pref_speed_factor=0.3 --set world.remove_at_goal=true --duration 2 --out " +
                         (d / "s").string());
  REQUIRE_MESSAGE(r.rc == 0, r.err);
  CHECK(r.out.find("6 rows (0..5), seeds 1-2 (development)") != std::string::npos);
  const auto l = lines(text(d / "s" / "plan.csv"));
  REQUIRE(l.size() == 7);
  CHECK(l[0] == "row,family,scene,scene_sha256,seed,label,method,sets,agents,density,mix,knobs,duration,command");
  CHECK(l[1].rfind("0,files," + scene("head-on") + ",", 0) == 0);
  CHECK(l[1].find(",1,autorvo,autorvo,world.remove_at_goal=true,") != std::string::npos);
  CHECK(l[3].find(",1,slow,autorvo,\"world.remove_at_goal=true,autorvo.pref_speed_factor=0.3\",") != std::string::npos);
  CHECK(l[4].find(",2,autorvo,autorvo,") != std::string::npos);
  // The command reproduces the row alone.
  CHECK(l[3].find("autorvo run " + scene("head-on") + " --method autorvo --seed 1 --set world.remove_at_goal=true "
                  "--set autorvo.pref_speed_factor=0.3 --duration 2 --out out/suite-row-2") != std::string::npos);
  const nlohmann::json meta = nlohmann::json::parse(text(d / "s" / "suite.json"));
  CHECK(meta["format"] == "autorvo-suite");
  CHECK(meta["rows"] == 6);
  CHECK(meta["seed_policy"] == "development");
  CHECK(meta["parameters"]["seeds"] == "1-2");
  CHECK(meta["parameters"]["variants"].size() == 3);
  CHECK(meta["parameters"]["variants"][2]["sets"][0] == "autorvo.pref_speed_factor=0.3");

  // Planning the same again keeps the folder; other parameters are refused.
  const std::string again = "plan --scenes " + scene("head-on") + " --seeds 1-2 --methods autorvo,orca --variant "
                            "slow=autorvo,autorvo.pref_speed_factor=0.3 --set world.remove_at_goal=true --duration 2 --out " +
                            (d / "s").string();
  const hardening::CliResult same = suite(again);
  CHECK_MESSAGE(same.rc == 0, same.err);
  CHECK(same.out.find("kept") != std::string::npos);
  const hardening::CliResult other = suite("plan --scenes " + scene("head-on") + " --seeds 1-3 --out " + (d / "s").string());
  CHECK(other.rc == 3);
  CHECK(other.err.find("/parameters/seeds") != std::string::npos);
  CHECK(other.err.find("planned differently") != std::string::npos);

  // Reporting seeds are named as such.
  const hardening::CliResult rep = suite("plan --scenes " + scene("head-on") + " --seeds 1000-1001 -q --out " + (d / "r").string());
  REQUIRE(rep.rc == 0);
  CHECK(nlohmann::json::parse(text(d / "r" / "suite.json"))["seed_policy"] == "reporting");
}

TEST_CASE("suite row: scene, metrics and per-agent free-flow and arrival times, report counts them") {
  const fs::path d = freshDir("row");
  const std::string s = (d / "s").string();
  REQUIRE(suite("plan --scenes " + scene("head-on") + " --methods orca -q --out " + s).rc == 0);
  const hardening::CliResult r = suite("row " + s + " --row 0 -q");
  REQUIRE_MESSAGE(r.rc == 0, r.err);
  const fs::path row = d / "s" / "rows" / "0";
  for (const char* f : {"scene.json", "run.json", "metrics.json", "row.json"}) CHECK(fs::exists(row / f));
  CHECK_FALSE(fs::exists(row / "trajectories.csv"));  // only with --keep-trajectories
  const nlohmann::json rj = nlohmann::json::parse(text(row / "row.json"));
  const nlohmann::json m = nlohmann::json::parse(text(row / "metrics.json"));
  CHECK(rj["exit_code"] == 0);
  CHECK(rj["cpu_s"].get<double>() > 0.0);
  REQUIRE(rj["per_agent"].size() == 2);
  for (const auto& a : rj["per_agent"]) {
    // Head-on: two cars 40 m apart from their goals (tolerance 1 m), half of 13.9 m/s.
    CHECK(a["path_m"].get<double>() == doctest::Approx(40.0));
    CHECK(a["free_flow_s"].get<double>() > 39.0 / 13.9);
    REQUIRE(a["arrival_s"].is_number());
  }
  CHECK(m["reached_goal_ever"] == 2);
  CHECK(m["decisions"].get<long>() > 0);

  const hardening::CliResult rep = suite("report " + s + " -q");
  REQUIRE_MESSAGE(rep.rc == 0, rep.err);
  const nlohmann::json report = nlohmann::json::parse(text(d / "s" / "report" / "report.json"));
  const nlohmann::json& g = report["groups"][0];
  CHECK(g["group"] == "files");
  CHECK(g["agents"] == 2);
  CHECK(g["at_goal"] == 2);
  const double travel = rj["per_agent"][0]["arrival_s"].get<double>() + rj["per_agent"][1]["arrival_s"].get<double>();
  const double free = rj["per_agent"][0]["free_flow_s"].get<double>() + rj["per_agent"][1]["free_flow_s"].get<double>();
  CHECK(g["scene_time_efficiency"]["median"].get<double>() == doctest::Approx(travel / free));
  CHECK(g["decisions_per_cpu_s"].get<double>() ==
        doctest::Approx(m["decisions"].get<double>() / rj["cpu_s"].get<double>()));
  for (const char* f : {"report.md", "report.csv", "rows.csv"}) CHECK(fs::exists(d / "s" / "report" / f));

  // Without matplotlib the report is still written, and says why it has no plots.
  std::ofstream(d / "no-matplotlib") << "#!/bin/sh\necho 'matplotlib is not installed' >&2\nexit 4\n";
  fs::permissions(d / "no-matplotlib", fs::perms::owner_all);
  ::setenv("PYTHON", (d / "no-matplotlib").c_str(), 1);
  const hardening::CliResult bare = suite("report " + s + " -q");
  ::unsetenv("PYTHON");
  CHECK(bare.rc == 0);
  CHECK(bare.err.find("has no matplotlib") != std::string::npos);
  CHECK(text(d / "s" / "report" / "report.md").find("(No plots: ") != std::string::npos);
  CHECK_FALSE(fs::exists(d / "s" / "report" / "plot-files.png"));

  CHECK(suite("row " + s + " --row 0 -q --keep-trajectories").rc == 0);
  CHECK(fs::exists(row / "trajectories.csv"));
}

TEST_CASE("suite row: a scene file edited after the plan is refused, and the row says why") {
  const fs::path d = freshDir("stale");
  fs::copy_file(scene("head-on"), d / "mine.json");
  const std::string s = (d / "s").string();
  REQUIRE(suite("plan --scenes " + (d / "mine.json").string() + " --methods orca -q --out " + s).rc == 0);
  std::string t = text(d / "mine.json");
  std::ofstream(d / "mine.json") << t << "\n";
  const hardening::CliResult r = suite("row " + s + " --row 0");
  CHECK(r.rc == 3);
  CHECK(r.err.find("changed since the suite was planned") != std::string::npos);
  const nlohmann::json rj = nlohmann::json::parse(text(d / "s" / "rows" / "0" / "row.json"));
  CHECK(rj["exit_code"] == 3);
  CHECK(rj["error"].get<std::string>().find("changed since") != std::string::npos);
  // The report counts the row as failed and says so.
  REQUIRE(suite("report " + s + " -q").rc == 0);
  const std::string md = text(d / "s" / "report" / "report.md");
  CHECK(md.find("Incomplete: 0 of 1 rows") != std::string::npos);
  CHECK(md.find("**failed**") != std::string::npos);
}

TEST_CASE("suite run: a row that cannot run is reported, the others run, the report says so, rerun resumes") {
  const fs::path d = freshDir("fail");
  const std::string s = (d / "s").string();
  const std::string args = "run --scenes " + scene("head-on") + " --methods orca,cnd --duration 1 --jobs 2 --out " + s;
  REQUIRE(suite("plan --scenes " + scene("head-on") + " --methods orca,cnd --duration 1 -q --out " + s).rc == 0);
  std::ofstream(d / "s" / "rows" / "1") << "in the way of the row's folder";
  const hardening::CliResult r = suite(args);
  CHECK(r.rc == 1);
  CHECK_MESSAGE(r.err.find("row 1 could not start") != std::string::npos, r.err);
  CHECK(r.err.find("1 of 2 rows failed: 1 (exit 127)") != std::string::npos);
  CHECK(fs::exists(d / "s" / "rows" / "0" / "row.json"));
  const std::string md = text(d / "s" / "report" / "report.md");
  CHECK(md.find("Incomplete: 1 of 2 rows ran to the end (0 failed, 1 not run)") != std::string::npos);
  fs::remove(d / "s" / "rows" / "1");
  const hardening::CliResult again = suite(args);
  CHECK_MESSAGE(again.rc == 0, again.err);
  CHECK(again.out.find("2 rows, 1 already done, 1 to run") != std::string::npos);
  CHECK(text(d / "s" / "report" / "report.md").find("Incomplete") == std::string::npos);

  // A scene file edited since the plan: the folder no longer holds this suite, and says why.
  fs::copy_file(scene("head-on"), d / "mine.json");
  const std::string mine = "run --scenes " + (d / "mine.json").string() + " --methods orca --duration 1 -q --out " +
                           (d / "m").string();
  REQUIRE(suite(mine).rc == 0);
  std::ofstream(d / "mine.json", std::ios::app) << "\n";
  const hardening::CliResult edited = suite(mine);
  CHECK(edited.rc == 3);
  CHECK_MESSAGE(edited.err.find("row 0 differs in scene_sha256") != std::string::npos, edited.err);
  CHECK(edited.err.find("the scene file changed since the suite was planned") != std::string::npos);
}

TEST_CASE("suite report: development and reporting seeds in one report are flagged") {
  const fs::path d = freshDir("mixed");
  const std::string s = (d / "s").string();
  const hardening::CliResult r =
      suite("run --scenes " + scene("head-on") + " --seeds 999-1000 --methods orca --duration 0.5 -q --out " + s);
  REQUIRE_MESSAGE(r.rc == 0, r.err);
  const std::string md = text(d / "s" / "report" / "report.md");
  CHECK(md.find("Warning: this report mixes development seeds (1–999) and reporting seeds (≥ 1000)") !=
        std::string::npos);
  CHECK(md.find("999-1000: **mixed**") != std::string::npos);
  CHECK(nlohmann::json::parse(text(d / "s" / "report" / "report.json"))["seed_policy"] == "mixed");
}

TEST_CASE("suite: bad input exits 3 (2 for usage) with a message naming the option") {
  const fs::path d = freshDir("bad");
  const std::string out = " --out " + (d / "s").string();
  struct Case {
    std::string args;
    int rc;
    std::vector<std::string> says;
  };
  const std::vector<Case> cases{
      {"plan --families no-such-family --seeds 1", 3, {"--families", "unknown family 'no-such-family'"}},
      {"plan --scenes " + scene("head-on") + " --seeds 3-1", 3, {"--seeds", "runs backwards"}},
      {"plan --scenes " + scene("head-on") + " --seeds 0", 3, {"seeds start at 1"}},
      {"plan --scenes " + scene("head-on") + " --methods autorvo,nope", 3, {"--methods", "unknown method 'nope'"}},
      {"plan --scenes " + scene("head-on") + " --variant x=autorvo,autorvo.no_such=1", 3,
       {"--variant x", "unknown parameter 'autorvo.no_such'"}},
      {"plan --scenes " + scene("head-on") + " --variant x=walk", 3, {"unknown method 'walk'"}},
      {"plan --scenes " + scene("head-on") + " --variant justalabel", 3, {"LABEL=METHOD"}},
      {"plan --scenes " + scene("head-on") + " --methods orca --variant orca=orca", 3, {"'orca' appears twice"}},
      {"plan --scenes " + scene("head-on") + " --set autorvo.kappa=-1", 3, {"--set", "out of range"}},
      {"plan --scenes " + (d / "none*.json").string(), 3, {"matches no file"}},
      {"plan --scenes " + scene("head-on") + " --duration -2", 3, {"--duration"}},
      {"plan --families all", 2, {"--seeds A-B is required"}},
      {"plan --seeds 1-2", 2, {"give --families"}},
      {"plan --families all --seeds 1 --agents 5 --density 2", 2, {"excludes"}},
  };
  for (const Case& c : cases) {
    const hardening::CliResult r = suite(c.args + out);
    CHECK_MESSAGE(r.rc == c.rc, c.args, "\n", r.err);
    for (const std::string& s : c.says) CHECK_MESSAGE(r.err.find(s) != std::string::npos, c.args, ": ", s, "\n", r.err);
    CHECK_FALSE(fs::exists(d / "s" / "suite.json"));
  }
  // Folders that are not suites.
  const hardening::CliResult row = suite("row " + d.string() + " --row 0");
  CHECK(row.rc == 3);
  CHECK(row.err.find("not a suite folder") != std::string::npos);
  CHECK(suite("report " + (d / "nothing").string()).rc == 3);
  fs::create_directories(d / "busy");
  std::ofstream(d / "busy" / "x.txt") << "not a suite";
  // A suite.json edited by hand: every missing or mistyped parameter is named.
  fs::create_directories(d / "broken");
  std::ofstream(d / "broken" / "suite.json")
      << R"({"format": "autorvo-suite", "format_version": 1, "parameters": {"families": [], "seeds": 7}})";
  const hardening::CliResult broken = suite("report " + (d / "broken").string());
  CHECK(broken.rc == 3);
  for (const char* p : {"/parameters/seeds: expected a string", "/parameters/variants", "/parameters/scenes"})
    CHECK_MESSAGE(broken.err.find(p) != std::string::npos, p, "\n", broken.err);
  const hardening::CliResult busy = suite("plan --scenes " + scene("head-on") + " --out " + (d / "busy").string());
  CHECK(busy.rc == 3);
  CHECK(busy.err.find("not a suite folder") != std::string::npos);
}
