#include <doctest/doctest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <stdexcept>
#include <string>

#include "engine/data/gzip.hpp"
#include "engine/core/io.hpp"
#include "engine/data/trajectory_csv.hpp"

using namespace arvo;
namespace fs = std::filesystem;

TEST_CASE("gzip: compress and gunzip round-trip, empty and incompressible data included") {
  std::mt19937 rng(7);
  std::string noise(300000, '\0');
  for (char& c : noise) c = static_cast<char>(rng());
  std::string csv;
  for (int i = 0; i < 20000; ++i) csv += std::to_string(i) + ",0.1,3,car,1.5,2.5,0,1,0,ahead\n";
  for (const std::string* data : {&noise, &csv}) {
    const std::string z = gzipCompress(*data);
    CHECK(isGzip(z));
    CHECK(gunzip(z, "test") == *data);
  }
  CHECK(gzipCompress(csv).size() * 10 < csv.size());  // CSV compresses well
  CHECK(gunzip(gzipCompress(""), "test").empty());
  // Concatenated members are one valid gzip file (as `cat a.gz b.gz`).
  CHECK(gunzip(gzipCompress("ab") + gzipCompress("cd"), "test") == "abcd");
  CHECK_FALSE(isGzip(csv));
}

TEST_CASE("gzip: truncated or corrupt data are errors naming the file") {
  const std::string z = gzipCompress(std::string(100000, 'x') + "tail");
  CHECK_THROWS_WITH_AS(gunzip(z.substr(0, z.size() / 2), "t.csv.gz"),
                       doctest::Contains("t.csv.gz: truncated"), std::runtime_error);
  std::string bad = z;
  bad[12] = static_cast<char>(bad[12] ^ 0x55);
  CHECK_THROWS_WITH_AS(gunzip(bad, "t.csv.gz"), doctest::Contains("t.csv.gz"), std::runtime_error);
}

TEST_CASE("gzip: system gzip reads ours, we read system gzip's, the trajectory reader takes .gz") {
  const fs::path dir = fs::temp_directory_path() / ("arvo-gzip-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string csv = "frame,t,id,type,x,y,heading,speed,steer\n0,0,1,car,1,2,0,3,0\n"
                          "1,0.1,1,car,1.3,2,0,3,0\n";
  writeFileAtomic((dir / "a.csv.gz").string(), gzipCompress(csv));
  CHECK(existingPlainOrGz((dir / "a.csv").string()) == (dir / "a.csv.gz").string());
  const auto rows = loadTrajectoryCsv(existingPlainOrGz((dir / "a.csv").string()));
  REQUIRE(rows.size() == 2);
  CHECK(rows[1].x == doctest::Approx(1.3));
  if (std::system("command -v gzip >/dev/null 2>&1") == 0) {
    CHECK(std::system(("gzip -t " + (dir / "a.csv.gz").string()).c_str()) == 0);
    writeFileAtomic((dir / "b.csv").string(), csv);
    REQUIRE(std::system(("gzip -9 " + (dir / "b.csv").string()).c_str()) == 0);
    CHECK(loadTrajectoryCsv((dir / "b.csv.gz").string()).size() == 2);
  }
  fs::remove_all(dir);
}
