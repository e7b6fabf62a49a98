// Bad-input corpora through the library: every malformed trajectories CSV (tests/data/bad_csv) and
// importer input (tests/data/bad_import) fails with InputErrors naming the file and line and saying
// what was expected. The CLI side (exit 3) is tests/hardening/test_cli_inputs.cpp.
#include <doctest/doctest.h>

#include <functional>
#include <string>
#include <vector>

#include "engine/data/import.hpp"
#include "engine/core/scene.hpp"
#include "engine/data/tracks.hpp"
#include "engine/data/trajectory_csv.hpp"
#include "tests/hardening/hardening_util.hpp"

using namespace arvo;
using namespace hardening;

namespace {

std::vector<InputError> errorsOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputErrors& e) {
    return e.errors();
  }
  return {};
}

std::string listErrors(const std::vector<InputError>& errors) {
  std::string out;
  for (const InputError& e : errors) out += "  " + e.format() + "\n";
  return out;
}

bool anyMatches(const std::vector<InputError>& errors, const std::string& where,
                const std::string& text) {
  for (const InputError& e : errors) {
    const std::string f = e.format();
    // The location must come right before the message: "<path ending in where> <text>".
    const std::size_t at = f.find(where);
    if (at != std::string::npos && f.find(text, at) != std::string::npos) return true;
  }
  return false;
}

}  // namespace

TEST_CASE("bad trajectories CSV corpus: each file fails naming its line and column") {
  const std::string dir = kSourceDir + "/tests/data/bad_csv/";
  const auto cases = readManifest(dir + "expected.txt", 2);
  CHECK(cases.size() >= 30);
  for (const ManifestLine& c : cases) {
    const std::string& file = c.words[0];
    const std::vector<InputError> errors = errorsOf([&] {
      const std::vector<TrajectoryRow> rows = loadTrajectoryCsv(dir + file);
      (void)groupTracks(rows, dir + file);
    });
    INFO(file << " expects '" << c.words[1] << " " << c.rest << "', got:\n" << listErrors(errors));
    CHECK_MESSAGE(!errors.empty(), file << " loaded without errors");
    CHECK(anyMatches(errors, c.words[1] + " " , c.rest));
    // Bounded error lists: a file of garbage does not produce one error per byte.
    CHECK(errors.size() <= 21);
  }
}

TEST_CASE("bad importer input corpus: each file fails naming its file and line") {
  const std::string dir = kSourceDir + "/tests/data/bad_import/";
  const auto cases = readManifest(dir + "expected.txt", 3);
  CHECK(cases.size() >= 25);
  for (const ManifestLine& c : cases) {
    const std::string& dataset = c.words[0];
    const std::string path = dir + c.words[1];
    ImportOptions o;
    if (dataset == "sdd" && path.size() > 15 && path.substr(path.size() - 15) == "annotations.txt")
      o.scale = 0.05;
    std::size_t tracks = 0;
    const std::vector<InputError> errors =
        errorsOf([&] { tracks = importDataset(dataset, path, o).tracks.size(); });
    if (c.rest == "no tracks found") {
      // The library returns the empty import; `autorvo import` turns it into this error (exit 3).
      CHECK_MESSAGE((errors.empty() && tracks == 0), c.words[1]);
      continue;
    }
    INFO(dataset << " " << c.words[1] << " expects '" << c.words[2] << " " << c.rest
                 << "', got:\n" << listErrors(errors));
    CHECK_MESSAGE(!errors.empty(), c.words[1] << " imported without errors");
    CHECK(anyMatches(errors, c.words[2] + " ", c.rest));
    CHECK(errors.size() <= 21);
  }
}

TEST_CASE("trajectories CSV: ids below 0 and coordinates beyond 1e6 m are rejected, the limits load") {
  const std::string header = trajectoryCsvHeader(false) + "\n";
  CHECK_NOTHROW(parseTrajectoryCsv(header + "0,0,0,car,1e6,-1e6,0,0,0\n", "ok.csv"));
  // A UTF-8 byte-order mark (spreadsheet exports) is skipped, as the importers skip it.
  CHECK(parseTrajectoryCsv("\xEF\xBB\xBF" + header + "0,0,0,car,1,2,0,0,0\n", "bom.csv").size() == 1);
  const auto errors = errorsOf([&] {
    parseTrajectoryCsv(header + "0,0,-1,car,0,0,0,0,0\n1,0,2,car,0,-1000000.5,0,0,0\n", "bad.csv");
  });
  INFO(listErrors(errors));
  REQUIRE(errors.size() == 2);
  CHECK(errors[0].line == 2);
  CHECK(errors[0].message.find("'id'") != std::string::npos);
  CHECK(errors[1].line == 3);
  CHECK(errors[1].message.find("|y| <= 1e+06 m") != std::string::npos);
}
