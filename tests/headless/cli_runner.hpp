// Running the real `autorvo` binary from a CLI test: its exit code and both output streams.
// (The older tests/headless/test_*.cpp files each carry a copy of this; new ones include it.)
#pragma once
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "../scratch_dirs.hpp"

namespace arvo::testing {

struct CliResult {
  int rc = -1;  ///< exit code, -1 when the process did not exit normally
  std::string out, err;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// A fresh directory under the system temp folder, removed when the test binary exits.
inline std::filesystem::path scratchDir(const std::string& name) {
  const std::filesystem::path d = std::filesystem::temp_directory_path() /
                                  ("autorvo-cli-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  removeAtExit(d);
  return d;
}

/// `autorvo ARGS` (AUTORVO_CLI), stdin empty.
inline CliResult runCli(const std::string& args) {
  static int counter = 0;
  const std::filesystem::path dir = scratchDir("io" + std::to_string(counter++));
  const std::string cmd = std::string(AUTORVO_CLI) + " " + args + " >" + (dir / "out").string() +
                          " 2>" + (dir / "err").string() + " </dev/null";
  const int status = std::system(cmd.c_str());
  CliResult r;
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(dir / "out");
  r.err = slurp(dir / "err");
  std::filesystem::remove_all(dir);
  return r;
}

}  // namespace arvo::testing
