// `autorvo sweep plan | run | collect`: the grid expands into rows, each row runs on its own,
// collect gathers them (the GNU parallel run is tests/headless/sweep_parallel.sh).
#include <doctest/doctest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "../scratch_dirs.hpp"
#include <vector>

namespace fs = std::filesystem;

namespace {

struct Result {
  int rc = -1;
  std::string out, err;
};

std::string text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path freshDir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("autorvo-sweep-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  arvo::testing::removeAtExit(d);
  return d;
}

Result sweep(const std::string& args) {
  static int n = 0;
  const fs::path d = freshDir("io" + std::to_string(n++));
  const std::string cmd = std::string(AUTORVO_CLI) + " sweep " + args + " >" + (d / "out").string() +
                          " 2>" + (d / "err").string() + " </dev/null";
  const int status = std::system(cmd.c_str());
  Result r;
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = text(d / "out");
  r.err = text(d / "err");
  fs::remove_all(d);
  return r;
}

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string l; std::getline(ss, l);) out.push_back(l);
  return out;
}

fs::path writeGrid(const fs::path& dir) {
  const std::string scene = std::string(AUTORVO_SOURCE_DIR) + "/scenes/head-on.json";
  std::ofstream(dir / "grid.json") << "{\"command\": \"run\", \"scene\": \"" << scene
                                   << "\", \"method\": \"direct\", \"duration\": 0.5, \"seeds\": [1, 2],"
                                      " \"grid\": {\"direct.speed_factor\": [0.2, 0.9], \"world.neighbour_cell\": [5]}}";
  return dir / "grid.json";
}

}  // namespace

TEST_CASE("sweep plan: the grid times the seeds, one row each, last key fastest") {
  const fs::path d = freshDir("plan");
  const Result r = sweep("plan " + writeGrid(d).string() + " --out " + (d / "jobs.csv").string());
  REQUIRE_MESSAGE(r.rc == 0, r.err);
  const auto l = lines(text(d / "jobs.csv"));
  REQUIRE(l.size() == 5);  // header + 2 x 1 values x 2 seeds
  CHECK(l[0] == "row,command,target,windows,method,seed,duration,ensemble,iterations,params,"
                "direct.speed_factor,world.neighbour_cell");
  CHECK(l[1].rfind("0,run,", 0) == 0);
  CHECK(l[1].find(",direct,1,0.5,") != std::string::npos);
  CHECK(l[2].find(",direct,2,0.5,") != std::string::npos);
  CHECK(l[1].find(",0.20000000000000001,5") != std::string::npos);
  CHECK(l[4].find(",0.90000000000000002,5") != std::string::npos);
  CHECK(r.out.find("4 jobs") != std::string::npos);
}

TEST_CASE("sweep plan: a bad grid exits 3 with its pointers") {
  const fs::path d = freshDir("badplan");
  std::ofstream(d / "g.json") << R"({"scene": "x.json", "seeds": [-1], "colour": 1,
                                     "grid": {"direct.speed_factr": [1], "direct.speed_factor": [5], "world.neighbour_cell": []}})";
  const Result r = sweep("plan " + (d / "g.json").string() + " --out " + (d / "jobs.csv").string());
  CHECK(r.rc == 3);
  for (const char* p : {"/grid/direct.speed_factr", "did you mean 'direct.speed_factor'", "/grid/direct.speed_factor/0",
                        "/grid/world.neighbour_cell", "/seeds/0", "/colour"})
    CHECK_MESSAGE(r.err.find(p) != std::string::npos, p, "\n", r.err);
  CHECK_FALSE(fs::exists(d / "jobs.csv"));
}

TEST_CASE("sweep run and collect: each row in its own folder, missing rows reported") {
  const fs::path d = freshDir("runcollect");
  REQUIRE(sweep("plan " + writeGrid(d).string() + " --out " + (d / "jobs.csv").string() + " -q").rc == 0);
  for (int row : {0, 1, 3}) {
    const Result r = sweep("run " + (d / "jobs.csv").string() + " --row " + std::to_string(row) + " --out " +
                           (d / "out" / std::to_string(row)).string() + " -q");
    REQUIRE_MESSAGE(r.rc == 0, r.err);
    CHECK(fs::exists(d / "out" / std::to_string(row) / "metrics.json"));
    CHECK(fs::exists(d / "out" / std::to_string(row) / "job.json"));
  }
  fs::create_directories(d / "out" / "2");  // started, never finished
  const Result c = sweep("collect " + (d / "out").string() + " --out " + (d / "results.csv").string());
  REQUIRE_MESSAGE(c.rc == 0, c.err);
  const auto l = lines(text(d / "results.csv"));
  REQUIRE(l.size() == 5);
  CHECK(l[0].rfind("row,status,seed,direct.speed_factor,world.neighbour_cell,agents,collision_pairs", 0) == 0);
  CHECK(l[1].rfind("0,ok,1,", 0) == 0);
  CHECK(l[3].rfind("2,missing", 0) == 0);
  CHECK(l[4].rfind("3,ok,2,", 0) == 0);
  // The rows really ran with their values: run.json of row 3 holds speed_factor 0.9.
  CHECK(text(d / "out" / "3" / "run.json").find("\"direct.speed_factor\": 0.9") != std::string::npos);
  const Result bad = sweep("run " + (d / "jobs.csv").string() + " --row 9 --out " + (d / "x").string());
  CHECK(bad.rc == 3);
  CHECK(bad.err.find("no row 9") != std::string::npos);
}
