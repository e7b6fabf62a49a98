// Running the real `autorvo` binary from the hardening tests.
#pragma once
#include <sys/wait.h>

#include <cstdlib>
#include <string>

#include "tests/hardening/hardening_util.hpp"

namespace hardening {

struct CliResult {
  int rc = -1;
  std::string out, err;
};

/// Runs `autorvo ARGS` through the shell; stdout/stderr captured.
inline CliResult runCli(const std::string& args) {
  static int counter = 0;
  const fs::path dir = tempDir("cli" + std::to_string(counter++));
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

inline std::string quoted(const std::string& s) { return "'" + s + "'"; }

}  // namespace hardening
