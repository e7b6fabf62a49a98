// No lost data: a writer killed with SIGKILL mid-write leaves the previous file intact and nothing
// partial under the final name. writeFileAtomic (engine/core/io.hpp) is killed inside its write and
// fsync; `autorvo run` (tests/hardening/test_cli_kill.cpp) is killed mid-run and mid-write.
#include <doctest/doctest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>

#include "engine/core/io.hpp"
#include "tests/hardening/hardening_util.hpp"

using namespace hardening;

namespace {

/// Size of `path` or -1 when it does not exist.
long long fileSize(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 ? static_cast<long long>(st.st_size) : -1;
}

}  // namespace

TEST_CASE("writeFileAtomic killed with SIGKILL mid-write keeps the previous file whole") {
  const fs::path dir = tempDir("atomic-kill");
  const std::string path = (dir / "out.bin").string();
  const std::string previous(1 << 20, 'A');
  arvo::writeFileAtomic(path, previous);
  // 48 MiB: the write and fsync take long enough to be caught in the middle.
  const std::size_t big = std::size_t(48) << 20;
  int caught_mid_write = 0, completed_before_kill = 0;
  for (int attempt = 0; attempt < 4; ++attempt) {
    const pid_t pid = ::fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
      const std::string next(big, static_cast<char>('B' + attempt));
      for (;;) arvo::writeFileAtomic(path, next);  // until killed
    }
    const std::string tmp = (dir / ("." + std::string("out.bin") + ".tmp." + std::to_string(pid))).string();
    // Kill while the temporary file exists and is not yet complete (or after 20 s regardless).
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    bool mid = false;
    while (std::chrono::steady_clock::now() < deadline) {
      const long long n = fileSize(tmp);
      if (n > 0 && n < static_cast<long long>(big)) {
        mid = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    CHECK(WIFSIGNALED(status));
    caught_mid_write += mid ? 1 : 0;
    // The final name holds the previous content or a complete new one, never a prefix.
    const std::string now = slurp(path);
    const bool old_whole = now == previous;
    const bool new_whole = now.size() == big && now.find_first_not_of(static_cast<char>('B' + attempt)) == std::string::npos;
    CHECK_MESSAGE((old_whole || new_whole), "attempt " << attempt << ": " << now.size() << " bytes");
    completed_before_kill += new_whole ? 1 : 0;
    // Only hidden temporaries may be left behind; the next write replaces the file as usual.
    for (const std::string& name : visibleFiles(dir)) CHECK(name == "out.bin");
    arvo::writeFileAtomic(path, previous);
    CHECK(slurp(path) == previous);
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().filename() != "out.bin") fs::remove(e.path());
  }
  MESSAGE("killed mid-write " << caught_mid_write << "/4 times, after a completed rename "
                              << completed_before_kill << "/4");
  CHECK(caught_mid_write >= 1);
  fs::remove_all(dir);
}
