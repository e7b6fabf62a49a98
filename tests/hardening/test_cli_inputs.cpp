// Bad-input corpora through the CLI as a user meets them: `autorvo scene-from-tracks` on every
// malformed trajectories CSV and `autorvo import` on every malformed importer input exit 3, name
// the file and line, and write nothing. (Scenes: tests/headless/test_cli.cpp, `validate`.)
#include <doctest/doctest.h>

#include "tests/hardening/cli_util.hpp"

using namespace hardening;

TEST_CASE("cli: every malformed trajectories CSV exits 3 naming its line, nothing written") {
  const std::string dir = kSourceDir + "/tests/data/bad_csv/";
  const fs::path out = tempDir("badcsv");
  int n = 0;
  for (const ManifestLine& c : readManifest(dir + "expected.txt", 2)) {
    const fs::path scene = out / (c.words[0] + ".json");
    const CliResult r = runCli("scene-from-tracks " + quoted(dir + c.words[0]) +
                               " --start 0 --frames 2 --goal-after 1 --fps 30 --out " +
                               quoted(scene.string()));
    INFO(c.words[0] << ": expected '" << c.words[1] << " " << c.rest << "' in: " << r.err);
    CHECK(r.rc == 3);
    const std::size_t at = r.err.find(c.words[1] + " ");
    CHECK(at != std::string::npos);
    CHECK(r.err.find(c.rest, at == std::string::npos ? 0 : at) != std::string::npos);
    ++n;
  }
  CHECK(n >= 30);
  CHECK(visibleFiles(out).empty());
  fs::remove_all(out);
}

TEST_CASE("cli: every malformed importer input exits 3 naming its file and line, nothing written") {
  const std::string dir = kSourceDir + "/tests/data/bad_import/";
  const fs::path out = tempDir("badimport");
  int n = 0;
  for (const ManifestLine& c : readManifest(dir + "expected.txt", 3)) {
    const std::string& src = c.words[1];
    const bool sdd_file = c.words[0] == "sdd" && src.size() > 15 &&
                          src.substr(src.size() - 15) == "annotations.txt";
    const CliResult r = runCli("import " + c.words[0] + " " + quoted(dir + src) +
                               (sdd_file ? " --scale 0.05" : "") + " --out " +
                               quoted((out / "tracks.csv").string()));
    INFO(src << ": expected '" << c.words[2] << " " << c.rest << "' in: " << r.err);
    CHECK(r.rc == 3);
    const std::size_t at = r.err.find(c.words[2] + " ");
    CHECK(at != std::string::npos);
    CHECK(r.err.find(c.rest, at == std::string::npos ? 0 : at) != std::string::npos);
    ++n;
  }
  CHECK(n >= 25);
  CHECK(visibleFiles(out).empty());
  fs::remove_all(out);
}
