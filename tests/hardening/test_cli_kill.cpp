// `autorvo run` killed with SIGKILL mid-run and mid-write: the previous outputs stay intact (each
// file the old one or a complete new one) and no partial file appears under a final name.
#include <doctest/doctest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "engine/core/io.hpp"
#include "engine/data/trajectory_csv.hpp"
#include "tests/hardening/cli_util.hpp"

using namespace hardening;

namespace {

pid_t spawn(const std::vector<std::string>& args) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::vector<char*> argv;
    std::vector<std::string> copy = args;
    for (std::string& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::freopen("/dev/null", "w", stdout);
    ::freopen("/dev/null", "w", stderr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

}  // namespace

TEST_CASE("cli: autorvo run killed with SIGKILL mid-run and mid-write keeps the previous outputs") {
  const fs::path out = tempDir("run-kill");
  const std::string scene = kSourceDir + "/scenes/dense-mix.json";
  // The previous outputs: a short run.
  const CliResult first = runCli("run " + quoted(scene) + " --method orca --steps 5 --threads 1 -q --out " +
                                 quoted(out.string()));
  REQUIRE(first.rc == 0);
  const std::vector<std::string> names = {"trajectories.csv", "run.json", "metrics.json"};
  std::vector<std::string> before;
  for (const std::string& n : names) before.push_back(slurp(out / n));
  const std::int64_t steps = 150;
  int mid_write = 0;
  // Attempt 0 is killed mid-run (during the simulation); the others when the first output's
  // temporary file appears, i.e. in the middle of writing.
  for (int attempt = 0; attempt < 3; ++attempt) {
    const pid_t pid = spawn({AUTORVO_CLI, "run", scene, "--method", "orca", "--steps",
                             std::to_string(steps), "--threads", "1", "-q", "--out", out.string()});
    REQUIRE(pid > 0);
    const fs::path tmp = out / (".trajectories.csv.tmp." + std::to_string(pid));
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(attempt == 0 ? 1 : 300);
    bool saw_tmp = false;
    while (std::chrono::steady_clock::now() < deadline) {
      if (attempt > 0 && fs::exists(tmp)) {
        saw_tmp = true;
        break;
      }
      int status = 0;
      if (::waitpid(pid, &status, WNOHANG) == pid) break;  // finished before we caught it
      std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
    mid_write += saw_tmp ? 1 : 0;
    for (std::size_t i = 0; i < names.size(); ++i) {
      const std::string now = slurp(out / names[i]);
      INFO("attempt " << attempt << " " << names[i] << " (" << now.size() << " bytes)");
      if (now == before[i]) continue;
      // Not the old file: it must be a complete new one.
      if (names[i] == "trajectories.csv") {
        const auto rows = arvo::parseTrajectoryCsv(now, names[i]);
        REQUIRE(!rows.empty());
        CHECK(rows.back().frame == steps);
      } else {
        CHECK(nlohmann::json::accept(now));
      }
    }
    for (const std::string& name : visibleFiles(out))
      CHECK_MESSAGE((name == names[0] || name == names[1] || name == names[2]), name);
    // Restore the previous outputs for the next attempt.
    for (std::size_t i = 0; i < names.size(); ++i) arvo::writeFileAtomic((out / names[i]).string(), before[i]);
  }
  MESSAGE("caught `autorvo run` with its trajectories.csv temporary open in " << mid_write << "/2 attempts");
  CHECK(mid_write >= 1);
  fs::remove_all(out);
}
