#include "headless/plot_script.hpp"

#include <spawn.h>
#include <sys/wait.h>

#include <cstdlib>

extern char** environ;

namespace arvo::cli {

std::string runPlotScript(const char* script, const std::vector<std::string>& args) {
  const char* env = std::getenv("PYTHON");
  const std::string python = env && *env ? env : "/usr/bin/python3";
  std::vector<std::string> all{python, "-c", script};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, python.c_str(), nullptr, nullptr, argv.data(), environ) != 0)
    return "cannot run " + python + " (set $PYTHON to a python3 with matplotlib)";
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return "";
  if (WIFEXITED(status) && WEXITSTATUS(status) == 4)
    return python + " has no matplotlib (Debian: apt-get install python3-matplotlib; or set $PYTHON)";
  return python + " failed while plotting (exit " +
         std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")";
}

}  // namespace arvo::cli
