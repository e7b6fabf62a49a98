// `autorvo generate` as a user runs it: files validate accepts, exit codes, messages naming the
// option, atomic output, --list and --list --json.
#include <doctest/doctest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

struct Result {
  int rc = -1;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path scratch(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("autorvo-generate-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

Result cli(const std::string& args) {
  static int counter = 0;
  const fs::path dir = scratch("io" + std::to_string(counter++));
  const std::string cmd = std::string(AUTORVO_CLI) + " " + args + " >" + (dir / "out").string() +
                          " 2>" + (dir / "err").string() + " </dev/null";
  const int status = std::system(cmd.c_str());
  Result r;
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(dir / "out");
  r.err = slurp(dir / "err");
  fs::remove_all(dir);
  return r;
}

}  // namespace

TEST_CASE("generate: every family writes a scene that validate accepts, the same on a rerun") {
  const fs::path dir = scratch("families");
  const Result list = cli("generate --list --json");
  REQUIRE_MESSAGE(list.rc == 0, list.err);
  const auto families = nlohmann::json::parse(list.out);
  REQUIRE(families.is_array());
  REQUIRE(families.size() >= 2);
  for (const auto& f : families) {
    const std::string name = f["name"];
    CAPTURE(name);
    CHECK(f["doc"].get<std::string>().size() > 40);
    CHECK(f["has_obstacles"].is_boolean());
    CHECK(f["default_agents"].get<int>() > 0);
    CHECK(f["default_mix"].is_object());
    for (const auto& k : f["knobs"]) {
      CHECK(k["min"].get<double>() <= k["default"].get<double>());
      CHECK(k["default"].get<double>() <= k["max"].get<double>());
      CHECK(k["integer"].is_boolean());
      CHECK(!k["doc"].get<std::string>().empty());
    }
    const fs::path a = dir / (name + "-a.json"), b = dir / (name + "-b.json");
    const Result g = cli("generate " + name + " --seed 42 --density 4 --out " + a.string());
    REQUIRE_MESSAGE(g.rc == 0, g.err);
    CHECK(g.out.find("wrote") != std::string::npos);
    REQUIRE(cli("generate " + name + " --seed 42 --density 4 -q --out " + b.string()).rc == 0);
    CHECK(slurp(a) == slurp(b));
    const Result v = cli("validate " + a.string());
    CHECK_MESSAGE(v.rc == 0, v.err);
    const auto scene = nlohmann::json::parse(slurp(a));
    CHECK(scene["name"] == name + "-s42");
    CHECK(scene["seed"] == 42);
    CHECK(scene["params"]["world.remove_at_goal"] == true);
    CHECK(scene["description"].get<std::string>().find("autorvo generate " + name +
                                                       " --seed 42 --density 4") !=
          std::string::npos);
  }
  // --method goes into the scene; the human-readable list names every family.
  const fs::path m = dir / "orca.json";
  REQUIRE(cli("generate open-square --seed 1 --method orca -q --out " + m.string()).rc == 0);
  CHECK(nlohmann::json::parse(slurp(m))["method"] == "orca");
  const Result text = cli("generate --list");
  REQUIRE(text.rc == 0);
  for (const auto& f : families) CHECK(text.out.find(f["name"].get<std::string>()) != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("generate: bad family, knob, mix, NaN or method exit 3 naming the option and write nothing") {
  const fs::path dir = scratch("bad");
  const std::string out = (dir / "x.json").string();
  struct Case {
    std::string args, expect;
  };
  const Case cases[] = {
      {"open-squar --seed 1", "FAMILY: unknown family 'open-squar'"},
      {"open-square --seed 1 --knob directions=7", "--knob directions: expected an integer in [2, 4]"},
      {"open-square --seed 1 --knob speed=1", "--knob speed: unknown knob 'speed'"},
      {"open-square --seed 1 --knob turn_share=nan", "--knob turn_share: expected a number"},
      {"open-square --seed 1 --knob turn_share=abc", "--knob turn_share: expected a number, got 'abc'"},
      {"open-square --seed 1 --mix car=0.5,lorry=0.5", "--mix lorry: unknown type 'lorry'"},
      {"open-square --seed 1 --mix car=nan", "--mix car: expected a share >= 0"},
      {"open-square --seed 1 --density nan", "--density: expected agents per 100 m^2"},
      {"open-square --seed 1 --agents 100000", "--agents: expected 1 to"},
      {"open-square --seed 1 --method fast", "--method: unknown method 'fast'"},
  };
  for (const Case& c : cases) {
    CAPTURE(c.args);
    const Result r = cli("generate " + c.args + " --out " + out);
    CHECK(r.rc == 3);
    CHECK_MESSAGE(r.err.find(c.expect) != std::string::npos, r.err);
    CHECK_FALSE(fs::exists(out));
  }
  // Usage errors exit 2: no seed, no --out, a knob without '='.
  CHECK(cli("generate open-square --out " + out).rc == 2);
  CHECK(cli("generate open-square --seed 1").rc == 2);
  CHECK(cli("generate open-square --seed 1 --knob directions --out " + out).rc == 2);
  CHECK(cli("generate --seed 1 --out " + out).rc == 2);
  CHECK_FALSE(fs::exists(out));
  // An unwritable output is a runtime failure and leaves no partial file behind.
  const Result w = cli("generate open-square --seed 1 --out " + (dir / "no/such/dir/x.json").string());
  CHECK(w.rc == 1);
  CHECK(fs::directory_iterator(dir) == fs::directory_iterator());
  fs::remove_all(dir);
}
