// Replays every fuzzer finding (tests/data/fuzz_regressions/<target>/) and the kept fuzz corpora
// (fuzz/corpus/<target>/) through the very harnesses of fuzz/, compiled into this test under other
// entry names. A harness aborts on a broken invariant and lets unexpected exceptions escape; under
// the asan preset every input is also checked for memory errors and undefined behaviour.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "tests/hardening/hardening_util.hpp"

extern "C" int fuzz_scene_entry(const std::uint8_t*, std::size_t);
extern "C" int fuzz_trajectory_csv_entry(const std::uint8_t*, std::size_t);
extern "C" int fuzz_import_sdd_entry(const std::uint8_t*, std::size_t);
extern "C" int fuzz_import_citr_entry(const std::uint8_t*, std::size_t);
extern "C" int fuzz_import_dut_entry(const std::uint8_t*, std::size_t);

using namespace hardening;

namespace {

using Entry = int (*)(const std::uint8_t*, std::size_t);

int replay(const std::string& target, Entry entry, const fs::path& dir) {
  if (!fs::is_directory(dir)) return 0;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().filename() != "README.md") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const fs::path& f : files) {
    const std::string data = slurp(f);
    INFO(target << " input " << f.string());
    CHECK_NOTHROW(entry(reinterpret_cast<const std::uint8_t*>(data.data()), data.size()));
  }
  return static_cast<int>(files.size());
}

struct Target {
  const char* name;
  Entry entry;
};
const Target kTargets[] = {{"fuzz_scene", fuzz_scene_entry},
                           {"fuzz_trajectory_csv", fuzz_trajectory_csv_entry},
                           {"fuzz_import_sdd", fuzz_import_sdd_entry},
                           {"fuzz_import_citr", fuzz_import_citr_entry},
                           {"fuzz_import_dut", fuzz_import_dut_entry}};

}  // namespace

TEST_CASE("fuzz regressions: every saved finding runs clean through its harness") {
  int n = 0;
  for (const Target& t : kTargets)
    n += replay(t.name, t.entry, fs::path(kSourceDir) / "tests/data/fuzz_regressions" / t.name);
  MESSAGE(n << " regression inputs replayed");
}

TEST_CASE("fuzz corpora: every kept corpus input runs clean through its harness") {
  for (const Target& t : kTargets) {
    const int n = replay(t.name, t.entry, fs::path(kSourceDir) / "fuzz/corpus" / t.name);
    MESSAGE(std::string(t.name) << ": " << n << " corpus inputs replayed");
  }
}
