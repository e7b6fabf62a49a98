// Scratch directories of a test binary, removed when it exits (ctest runs every test case in
// its own process, so each would otherwise leave one behind per case in /tmp).
// AUTORVO_KEEP_TEST_DIRS=1 keeps them for a look after a failure.
#pragma once
#include <cstdlib>
#include <filesystem>
#include <vector>

namespace arvo::testing {

inline void removeAtExit(const std::filesystem::path& dir) {
  struct Registry {
    std::vector<std::filesystem::path> dirs;
    ~Registry() {
      if (const char* keep = std::getenv("AUTORVO_KEEP_TEST_DIRS"); keep != nullptr && *keep == '1')
        return;
      for (const std::filesystem::path& d : dirs) {
        std::error_code ec;
        std::filesystem::remove_all(d, ec);
      }
    }
  };
  static Registry registry;
  for (const std::filesystem::path& d : registry.dirs)
    if (d == dir) return;
  registry.dirs.push_back(dir);
}

}  // namespace arvo::testing
